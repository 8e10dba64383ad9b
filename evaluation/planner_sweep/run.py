"""One task's runs: plan each mission from its start configuration (the initial plan), let
the perturbation strike where it bites, and re-plan in each mode.

Where it strikes: at waypoint j of the initial plan's path (j = floor(strike x its edges),
drawn per mission), as the robot is about to take edge j. Lights go off on that edge and the
obstacle lands on it; a sensor fails or a localization node dies there too. The robot then
runs the initial plan's configuration if the plan reconfigured at or before waypoint j, its
start configuration otherwise, and has a full battery (on CP3 a mission never comes near
binding it). Arch-only keeps the rest of the initial path; co-adaptation may change both.

Identical planner queries are planned once (`SweepPlanner`, an LRU memo per worker): a
query is a PlanRequest, a frozen value, and the planner is a pure function of it. A reused
answer keeps the stage times of the query that computed it, so Table 3 reports what the
planner takes per query, not how often the sweep asked it.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, replace

from adaptation_manager.planning.plan import Plan
from adaptation_manager.planning.planner import Planner, PlanRequest
from evaluation.planner_sweep.space import PERTURBATIONS, PREFERENCES, SWEEP_MODES, Task, run_key

STAGES = ("configuration_synthesis", "reconfiguration_planning", "path_finding", "task_planning", "total")
MEMO_ENTRIES = 20_000
CANDIDATE_PATHS = 10  # k, as `coadapt plan` and the benchmark use


@dataclass(frozen=True)
class Answer:
    """What a run keeps of a plan (a Plan holds models and graphs a sweep does not need)."""

    status: str  # ok | no_solution | error
    configuration: str
    path: tuple[str, ...]
    reconfigure_at: str
    time_s: float
    consumed_mwh: float
    safety: float
    utility: float
    timing_s: tuple[float, ...]  # STAGES
    reason: str = ""


def answer_of(plan: Plan) -> Answer:
    p = plan.predicted
    return Answer(
        status=plan.status, configuration=plan.configuration or "", path=tuple(plan.path),
        reconfigure_at=plan.reconfigure_at or "",
        time_s=p.time_s if p else math.nan, consumed_mwh=p.consumed_mwh if p else math.nan,
        safety=p.safety if p else math.nan, utility=plan.utility if plan.utility is not None else math.nan,
        timing_s=tuple(plan.timing_s.get(s, 0.0) for s in STAGES), reason=plan.reason,
    )


@dataclass
class SweepPlanner:
    """A warm planner and the memo of the queries it answered."""

    planner: Planner
    memo_entries: int = MEMO_ENTRIES

    def __post_init__(self) -> None:
        self._memo: OrderedDict[PlanRequest, Answer] = OrderedDict()
        self.asked = 0
        self.planned = 0

    def answer(self, request: PlanRequest) -> tuple[Answer, bool]:
        """The answer to `request` and whether it was reused; a planner failure is an answer
        with status `error` (a sweep reports it instead of stopping)."""
        self.asked += 1
        found = self._memo.get(request)
        if found is not None:
            self._memo.move_to_end(request)
            return found, True
        self.planned += 1
        try:
            found = answer_of(self.planner.plan(request))
        except Exception as exc:  # reported in the run's row and counted
            found = Answer("error", "", (), "", math.nan, math.nan, math.nan, math.nan,
                           (0.0,) * len(STAGES), f"{type(exc).__name__}: {exc}")
        self._memo[request] = found
        if len(self._memo) > self.memo_entries:
            self._memo.popitem(last=False)
        return found, False


@dataclass(frozen=True)
class Strike:
    """Where the perturbation meets the robot: the waypoint, the edge ahead, what it runs."""

    at: str
    edge: tuple[str, str]
    configuration: str
    remaining_path: tuple[str, ...]


def strike_of(initial: Answer, strike: float, start_configuration: str) -> Strike:
    path = initial.path
    j = min(int(strike * (len(path) - 1)), len(path) - 2)
    reconfigured = bool(initial.reconfigure_at) and path.index(initial.reconfigure_at) <= j
    return Strike(path[j], (path[j], path[j + 1]), initial.configuration if reconfigured else start_configuration,
                  path[j:])


def perturbed_request(base: PlanRequest, perturbation: str, strike: Strike, mode: str) -> PlanRequest:
    """The re-plan query: from the strike point, in the robot's configuration, with the
    perturbation in force (arch-only keeps the rest of the path)."""
    request = replace(base, start=strike.at, configuration=strike.configuration, mode=mode,
                      current_path=strike.remaining_path if mode == "arch-only" else ())
    kind, _, what = perturbation.partition(":")
    if kind == "lights-off":
        return replace(request, dark=(strike.edge,))
    if kind == "obstacle":
        return replace(request, obstacles=(strike.edge,))
    return replace(request, offline=(what,))  # a failed sensor, a killed node: offline


def run_task(sweep: SweepPlanner, task: Task) -> list[dict[str, object]]:
    """The task's rows, in a fixed order (start configuration, preference, perturbation, mode)."""
    rows: list[dict[str, object]] = []
    for configuration in task.configurations:
        for preference in PREFERENCES:
            rows.extend(_condition_rows(sweep, task, configuration, preference))
    return rows


def _condition_rows(sweep: SweepPlanner, task: Task, start_configuration: str,
                    preference: str) -> list[dict[str, object]]:
    """The runs of one starting condition's perturbations and modes, after one initial plan."""
    mission = task.mission
    base = PlanRequest(start=mission.start, target=mission.target, configuration=start_configuration,
                       preference=preference, paths=CANDIDATE_PATHS)
    initial, _ = sweep.answer(base)
    strike = strike_of(initial, task.strike, start_configuration) if initial.status == "ok" else None
    rows: list[dict[str, object]] = []
    for perturbation in PERTURBATIONS:
        for mode in SWEEP_MODES:
            row: dict[str, object] = {
                "key": run_key(mission, start_configuration, preference, perturbation, mode),
                "mission": task.index, "start": mission.start, "target": mission.target,
                "start_configuration": start_configuration, "preference": preference,
                "perturbation": perturbation, "mode": mode,
                "initial_status": initial.status, "initial_configuration": initial.configuration,
                "initial_path": " ".join(initial.path),
            }
            if strike is None:
                rows.append({**row, "status": "no_initial_plan", "reason": initial.reason})
                continue
            answer, reused = sweep.answer(perturbed_request(base, perturbation, strike, mode))
            rows.append({
                **row, "strike_at": strike.at, "perturbed_edge": "-".join(strike.edge),
                "current_configuration": strike.configuration,
                "status": answer.status, "final_configuration": answer.configuration,
                "path": " ".join(answer.path), "reconfigure_at": answer.reconfigure_at,
                "time_s": answer.time_s, "consumed_mwh": answer.consumed_mwh, "safety": answer.safety,
                "utility": answer.utility, "reused": int(reused), "reason": answer.reason,
                **{f"t_{stage}": t for stage, t in zip(STAGES, answer.timing_s, strict=True)},
            })
    return rows
