"""The planner as a service: a query in the plain fields of coadapt_msgs/srv/PlanMission, an answer
with a status the caller can act on (ok | no_solution | bad_request | budget | error) and the
plan's instruction graph as text vertices. A bad query is an answer, never an exception, so the
node serving it stays up."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from decimal import Decimal

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.execution.instruction_graph import InstructionGraph
from adaptation_manager.planning.budget import PlanningBudgetExceeded
from adaptation_manager.planning.plan import MODES, Plan
from adaptation_manager.planning.planner import Planner, PlanRequest

OK, NO_SOLUTION, BAD_REQUEST, BUDGET, ERROR = "ok", "no_solution", "bad_request", "budget", "error"
PREFERENCE_PREFIX = "favor-"
DEFAULT_PREFERENCE = "timeliness"
DEFAULT_MODE = "coadapt"
MAX_MESSAGE_CHARS = 500


@dataclass(frozen=True)
class InstructionRecord:
    """One vertex as coadapt_msgs/Instruction carries it: args as text, next 0 for End."""

    id: int
    action: str
    args: tuple[str, ...]
    next: int

    @property
    def waypoint(self) -> str:
        """The waypoint a MoveAbsH drives to ("" for any other instruction)."""
        return self.args[4] if self.action == "MoveAbsH" and len(self.args) > 4 else ""


@dataclass(frozen=True)
class PlanQuery:
    """What PlanMission asks: preference `favor-x` or `x` ("" = timeliness), mode "" = coadapt,
    battery NaN = does not bind, timeout 0 = no budget, edges as (a, b)."""

    start: str
    target: str
    configuration: str = ""
    preference: str = ""
    mode: str = ""
    offline: tuple[str, ...] = ()
    dark_edges: tuple[tuple[str, str], ...] = ()
    blocked_edges: tuple[tuple[str, str], ...] = ()
    current_path: tuple[str, ...] = ()
    battery_mwh: float = math.nan
    timeout_s: float = 0.0


@dataclass(frozen=True)
class PlanAnswer:
    status: str
    message: str = ""
    configuration: str = ""
    start_configuration: str = ""
    path: tuple[str, ...] = ()
    reconfigure_at: str = ""
    instructions: tuple[InstructionRecord, ...] = ()
    cp3_text: str = ""
    time_s: float = math.nan
    energy_mwh: float = math.nan  # charge left at the end, as the plan's JSON says
    consumed_mwh: float = math.nan  # not a PlanMission field: read back from plan_json
    safety: float = math.nan
    utility: float = math.nan
    planning_time_s: float = 0.0
    plan_json: str = ""


def preference_of(text: str) -> str:
    """`favor-timeliness` and `timeliness` both mean the profile `timeliness`."""
    return text.removeprefix(PREFERENCE_PREFIX) or DEFAULT_PREFERENCE


def to_plan_request(query: PlanQuery, planner: Planner) -> PlanRequest:
    """The planner's request; InvalidInputError naming the service's field for what the planner
    would name otherwise (configuration, preference, battery, timeout)."""
    preference = preference_of(query.preference)
    if preference not in planner.profiles:
        known = ", ".join(f"{PREFERENCE_PREFIX}{p}" for p in planner.profiles)
        raise InvalidInputError(f"preference: unknown preference {query.preference!r} (known: {known})")
    mode = query.mode or DEFAULT_MODE
    if mode not in MODES:
        raise InvalidInputError(f"mode: unknown mode {query.mode!r} (known: {', '.join(MODES)})")
    if query.configuration:
        planner.configuration(query.configuration, "configuration")
    if math.isinf(query.battery_mwh):
        raise InvalidInputError(f"battery_mwh: must be a finite charge or NaN, got {query.battery_mwh}")
    if not math.isfinite(query.timeout_s) or query.timeout_s < 0:
        raise InvalidInputError(f"timeout_s: must be 0 (none) or a positive number of seconds, got {query.timeout_s}")
    for field_name, edges in (("dark_edges", query.dark_edges), ("blocked_edges", query.blocked_edges)):
        for a, b in edges:
            if not a or not b:
                raise InvalidInputError(f"{field_name}: an edge names two waypoints, got {a!r}-{b!r}")
    return PlanRequest(
        start=query.start,
        target=query.target,
        configuration=query.configuration or None,
        preference=preference,
        battery_mwh=None if math.isnan(query.battery_mwh) else query.battery_mwh,
        offline=tuple(query.offline),
        dark=tuple(query.dark_edges),
        obstacles=tuple(query.blocked_edges),
        mode=mode,
        current_path=tuple(query.current_path),
        timeout_s=query.timeout_s or None,
    )


def answer(planner: Planner, query: PlanQuery) -> PlanAnswer:
    """Plan `query`; every outcome, a bad query and a planner bug included, is an answer."""
    started = time.perf_counter()
    try:
        request = to_plan_request(query, planner)
        plan = planner.plan(request)
    except InvalidInputError as exc:
        return PlanAnswer(BAD_REQUEST, _short(str(exc)), planning_time_s=time.perf_counter() - started)
    except PlanningBudgetExceeded as exc:
        return PlanAnswer(BUDGET, _short(str(exc)), planning_time_s=time.perf_counter() - started)
    except Exception as exc:  # a planner bug: the node answers it and stays up
        return PlanAnswer(ERROR, _short(f"{type(exc).__name__}: {exc}"), planning_time_s=time.perf_counter() - started)
    return from_plan(plan, planner.world.name, time.perf_counter() - started)


def from_plan(plan: Plan, map_name: str, planning_time_s: float) -> PlanAnswer:
    data = plan.to_json()
    data["map"] = map_name  # as `coadapt plan --json` prints it
    predicted = plan.predicted
    graph = plan.instruction_graph
    return PlanAnswer(
        status=OK if plan.status == "ok" else NO_SOLUTION,
        message=plan.reason or "; ".join(plan.notes),
        configuration=plan.configuration or "",
        start_configuration=plan.start_configuration,
        path=tuple(plan.path),
        reconfigure_at=plan.reconfigure_at or "",
        instructions=instructions_of(graph) if graph is not None else (),
        cp3_text=graph.to_cp3_text() if graph is not None else "",
        time_s=predicted.time_s if predicted else math.nan,
        energy_mwh=predicted.energy_mwh if predicted else math.nan,
        consumed_mwh=predicted.consumed_mwh if predicted else math.nan,
        safety=predicted.safety if predicted else math.nan,
        utility=plan.utility if plan.utility is not None else math.nan,
        planning_time_s=planning_time_s,
        plan_json=json.dumps(data),
    )


def instructions_of(graph: InstructionGraph) -> tuple[InstructionRecord, ...]:
    return tuple(InstructionRecord(v.id, v.action, tuple(arg_text(a) for a in v.args), v.next or 0)
                 for v in graph.vertices)


def arg_text(value: object) -> str:
    """An instruction argument as text: numbers in plain decimal (never 1e-05), names as they are."""
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"instruction argument is not a finite number: {value!r}")
        return format(Decimal(repr(value + 0.0)), "f")  # + 0.0: -0.0 is 0.0
    return str(value)


def consumed_from_json(plan_json: str) -> float:
    """The plan's predicted consumption (mWh) from its JSON; NaN when it has none."""
    try:
        value = json.loads(plan_json)["predicted"]["consumed_mwh"]
    except (ValueError, KeyError, TypeError):
        return math.nan
    return float(value) if isinstance(value, (int, float)) else math.nan


def _short(message: str) -> str:
    return message if len(message) <= MAX_MESSAGE_CHARS else f"{message[:MAX_MESSAGE_CHARS]}..."
