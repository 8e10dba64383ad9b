"""The optimality gap of divide and conquer: co-adaptation's re-plan against the whole-map
(monolithic) MDP on the same query, on a seeded sample of the sweep's runs, each within a
budget (the whole-map model can take seconds where co-adaptation takes milliseconds)."""

from __future__ import annotations

import math
import random
import statistics
from dataclasses import dataclass

from adaptation_manager.planning.budget import PlanningBudgetExceeded
from adaptation_manager.planning.planner import Planner, PlanRequest
from evaluation.planner_sweep.results import Row
from evaluation.planner_sweep.run import CANDIDATE_PATHS, Strike, perturbed_request


@dataclass(frozen=True)
class GapRun:
    key: str
    status: str  # the monolithic plan's: ok | no_solution | budget | error
    coadapt_utility: float
    monolithic_utility: float
    same_plan: bool  # same final configuration and path
    time_s: float
    concern_gap: float = math.nan  # the preferred concern (what both MDPs optimise), see below


    @property
    def gap(self) -> float:
        """utility(monolithic) - utility(co-adaptation): > 0 where divide and conquer lost."""
        return self.monolithic_utility - self.coadapt_utility


# the profile's preferred concern and how the row records it: (column, lower is better)
CONCERN = {"timeliness": ("time_s", True), "efficiency": ("consumed_mwh", True), "safety": ("safety", False)}


def concern_gap(preference: str, coadapt: float, monolithic: float) -> float:
    """How much better the whole-map plan is in the preferred concern, relative to
    co-adaptation's (> 0: divide and conquer lost; 0: the same optimum)."""
    lower_better = CONCERN[preference][1]
    if coadapt == 0:
        return 0.0 if monolithic == 0 else math.nan
    return (coadapt - monolithic) / coadapt if lower_better else (monolithic - coadapt) / coadapt


def sample(rows: list[Row], count: int, seed: int) -> list[Row]:
    """`count` co-adaptation runs that found a plan, drawn by the seed from the sorted runs."""
    ok = sorted((r for r in rows if r["mode"] == "coadapt" and r["status"] == "ok"), key=lambda r: r["key"])
    return random.Random(f"monolithic:{seed}").sample(ok, min(count, len(ok)))


def request_of(row: Row, mode: str, timeout_s: float | None) -> PlanRequest:
    """The re-plan query a run's row records (what `run._condition_rows` asked)."""
    a, b = row["perturbed_edge"].split("-", 1)
    base = PlanRequest(start=row["start"], target=row["target"], configuration=row["start_configuration"],
                       preference=row["preference"], paths=CANDIDATE_PATHS, timeout_s=timeout_s)
    strike = Strike(row["strike_at"], (a, b), row["current_configuration"], ())
    return perturbed_request(base, row["perturbation"], strike, mode)


def monolithic_run(planner: Planner, row: Row, budget_s: float) -> GapRun:
    request = request_of(row, "monolithic", budget_s)
    coadapt = float(row["utility"])
    try:
        plan = planner.plan(request)
    except PlanningBudgetExceeded:
        return GapRun(row["key"], "budget", coadapt, math.nan, False, budget_s)
    except Exception as exc:  # counted and shown, the sample goes on
        return GapRun(row["key"], f"error: {type(exc).__name__}", coadapt, math.nan, False, math.nan)
    utility = plan.utility if plan.status == "ok" and plan.utility is not None else math.nan
    same = plan.status == "ok" and plan.configuration == row["final_configuration"] \
        and " ".join(plan.path) == row["path"]
    concern = math.nan
    if plan.status == "ok" and plan.predicted is not None:
        column = CONCERN[row["preference"]][0]
        ours = {"time_s": plan.predicted.time_s, "consumed_mwh": plan.predicted.consumed_mwh,
                "safety": plan.predicted.safety}[column]
        concern = concern_gap(row["preference"], float(row[column]), ours)
    return GapRun(row["key"], plan.status, coadapt, utility, same, plan.timing_s.get("total", math.nan), concern)


def gap_csv(runs: list[GapRun]) -> str:
    lines = ["key,status,coadapt_utility,monolithic_utility,gap,concern_gap,same_plan,monolithic_time_s"]
    for r in sorted(runs, key=lambda r: r.key):
        lines.append(f"{r.key},{r.status},{_num(r.coadapt_utility)},{_num(r.monolithic_utility)},"
                     f"{_num(r.gap)},{_num(r.concern_gap)},{int(r.same_plan)},{_num(r.time_s)}")
    return "\n".join(lines) + "\n"


def gap_md(runs: list[GapRun], budget_s: float, title: str) -> str:
    gaps = [r.gap for r in runs if r.status == "ok" and not math.isnan(r.gap)]
    lines = [f"# Optimality gap: co-adaptation vs the whole-map MDP ({title})", "",
             f"{len(runs)} co-adaptation re-plans drawn from the sweep, each planned again in monolithic "
             f"mode within {budget_s:g} s. gap = utility(monolithic) - utility(co-adaptation); concern gap = how "
             "much better the whole-map plan is in the preferred concern (time, energy used or P(safe)), "
             "relative to co-adaptation's: the objective both optimise (utility breaks their near-ties "
             "differently: co-adaptation by utility, the whole-map model by time).", "",
             "| | value |", "|---|---:|",
             f"| runs sampled | {len(runs)} |",
             f"| monolithic found a plan | {len(gaps)} |",
             f"| out of budget | {sum(r.status == 'budget' for r in runs)} |",
             f"| no plan / error | {sum(r.status not in ('ok', 'budget') for r in runs)} |",
             f"| same configuration and path | {sum(r.same_plan for r in runs)} |"]
    if gaps:
        lines += [f"| gap mean | {statistics.fmean(gaps):+.6f} |",
                  f"| gap median | {statistics.median(gaps):+.6f} |",
                  f"| gap min / max | {min(gaps):+.6f} / {max(gaps):+.6f} |",
                  f"| monolithic better by > 1e-6 | {sum(g > 1e-6 for g in gaps)} |",
                  f"| co-adaptation better by > 1e-6 | {sum(g < -1e-6 for g in gaps)} |"]
    concern = [r.concern_gap for r in runs if not math.isnan(r.concern_gap)]
    if concern:
        lines += [f"| concern gap min / median / max | {min(concern):+.2e} / {statistics.median(concern):+.2e} / "
                  f"{max(concern):+.2e} |",
                  f"| whole-map plan better in the concern by > 0.1 % | {sum(c > 1e-3 for c in concern)} |"]
    return "\n".join(lines) + "\n"


def _num(value: float) -> str:
    return "" if math.isnan(value) else f"{value:.6f}"
