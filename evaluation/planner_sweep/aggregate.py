"""The paper's tables from the runs: Figure 5 (per start configuration x final configuration:
how often the modes end in different configurations, by how much utility, how often
arch-only finds nothing) and Table 3 (per-stage planning time per mode).

A pair is one starting condition (mission, start configuration, preference, perturbation)
run in both modes. Figure 5's column is co-adaptation's final configuration (`none` where it
found no plan). Rows are read as the result file holds them (text), so tables computed from a
resumed file equal those of an uninterrupted sweep.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass

from evaluation.planner_sweep.results import Row
from evaluation.planner_sweep.run import STAGES
from evaluation.planner_sweep.space import SWEEP_MODES

NO_PLAN = "none"
PLANNED = ("ok", "no_solution")  # runs whose planner answered (not an error, not without initial plan)


@dataclass(frozen=True)
class Cell:
    start_configuration: str
    final_configuration: str  # co-adaptation's
    pairs: int
    both_ok: int
    differs: int  # of both_ok, final configurations differ
    utility_difference_mean: float  # co-adaptation minus arch-only, over both_ok; NaN without
    arch_only_no_solution: int  # of pairs

    @property
    def differs_pct(self) -> float:
        return 100.0 * self.differs / self.both_ok if self.both_ok else math.nan

    @property
    def arch_only_no_solution_pct(self) -> float:
        return 100.0 * self.arch_only_no_solution / self.pairs if self.pairs else math.nan


@dataclass(frozen=True)
class StageTime:
    mode: str
    stage: str
    runs: int
    mean_s: float
    stdev_s: float


def pairs(rows: Iterable[Row]) -> list[tuple[Row, Row]]:
    """(co-adaptation, arch-only) rows of each starting condition both modes answered,
    sorted by the condition's key."""
    by_condition: dict[str, dict[str, Row]] = defaultdict(dict)
    for row in rows:
        if row["status"] in PLANNED:
            by_condition[row["key"].rsplit("|", 1)[0]][row["mode"]] = row
    return [(modes["coadapt"], modes["arch-only"]) for _, modes in sorted(by_condition.items())
            if len(modes) == len(SWEEP_MODES)]


def figure5(rows: Iterable[Row]) -> list[Cell]:
    groups: dict[tuple[str, str], list[tuple[Row, Row]]] = defaultdict(list)
    for co, arch in pairs(rows):
        final = co["final_configuration"] if co["status"] == "ok" else NO_PLAN
        groups[(co["start_configuration"], final)].append((co, arch))
    cells = []
    for (start, final), members in sorted(groups.items()):
        both = [(co, arch) for co, arch in members if co["status"] == "ok" and arch["status"] == "ok"]
        differences = [float(co["utility"]) - float(arch["utility"]) for co, arch in both]
        cells.append(Cell(
            start_configuration=start, final_configuration=final, pairs=len(members), both_ok=len(both),
            differs=sum(co["final_configuration"] != arch["final_configuration"] for co, arch in both),
            utility_difference_mean=statistics.fmean(differences) if differences else math.nan,
            arch_only_no_solution=sum(arch["status"] == "no_solution" for _, arch in members),
        ))
    return cells


def overall(cells: list[Cell]) -> Cell:
    """All cells together (the utility mean weighted by each cell's pairs with both plans)."""
    both = sum(c.both_ok for c in cells)
    weighted = sum(c.utility_difference_mean * c.both_ok for c in cells if c.both_ok)
    return Cell("all", "all", sum(c.pairs for c in cells), both, sum(c.differs for c in cells),
                weighted / both if both else math.nan, sum(c.arch_only_no_solution for c in cells))


def table3(rows: Iterable[Row]) -> list[StageTime]:
    """Mean and standard deviation of each stage's time per mode, over the runs the planner
    answered (a reused answer counts with the times of the query that computed it)."""
    times: dict[tuple[str, str], list[float]] = defaultdict(list)
    for row in rows:
        if row["status"] in PLANNED:
            for stage in STAGES:
                times[(row["mode"], stage)].append(float(row[f"t_{stage}"]))
    table = []
    for mode in SWEEP_MODES:
        for stage in STAGES:
            values = times.get((mode, stage), [])
            table.append(StageTime(mode, stage, len(values), statistics.fmean(values) if values else math.nan,
                                   statistics.stdev(values) if len(values) > 1 else math.nan))
    return table


def figure5_csv(cells: list[Cell]) -> str:
    lines = ["start_configuration,final_configuration,pairs,both_ok,differs,differs_pct,"
             "utility_difference_mean,arch_only_no_solution,arch_only_no_solution_pct"]
    for c in [*cells, overall(cells)]:
        lines.append(f"{c.start_configuration},{c.final_configuration},{c.pairs},{c.both_ok},{c.differs},"
                     f"{_num(c.differs_pct, 2)},{_num(c.utility_difference_mean, 6)},{c.arch_only_no_solution},"
                     f"{_num(c.arch_only_no_solution_pct, 2)}")
    return "\n".join(lines) + "\n"


def figure5_md(cells: list[Cell], title: str) -> str:
    lines = [f"# Figure 5: co-adaptation vs architecture-only ({title})", "",
             "Per start configuration x co-adaptation's final configuration: pairs (one starting "
             "condition in both modes), % of pairs with both plans whose final configurations differ, "
             "mean utility of co-adaptation minus arch-only, % of pairs where arch-only found no plan.", "",
             "| start configuration | final (co-adaptation) | pairs | differs % | utility diff | "
             "arch-only no plan % |", "|---|---|---:|---:|---:|---:|"]
    for c in [*cells, overall(cells)]:
        lines.append(f"| {c.start_configuration} | {c.final_configuration} | {c.pairs} | "
                     f"{_num(c.differs_pct, 1)} | {_num(c.utility_difference_mean, 4)} | "
                     f"{_num(c.arch_only_no_solution_pct, 1)} |")
    return "\n".join(lines) + "\n"


def table3_csv(table: list[StageTime]) -> str:
    lines = ["mode,stage,runs,mean_s,stdev_s"]
    lines += [f"{t.mode},{t.stage},{t.runs},{_num(t.mean_s, 6)},{_num(t.stdev_s, 6)}" for t in table]
    return "\n".join(lines) + "\n"


def table3_md(table: list[StageTime], title: str, paper_s: dict[str, float]) -> str:
    lines = [f"# Table 3: planning time per stage ({title})", "",
             "| mode | stage | runs | mean (ms) | stdev (ms) | paper (s, dual-core i7) |",
             "|---|---|---:|---:|---:|---:|"]
    for t in table:
        paper = f"{paper_s[t.stage]:g}" if t.stage in paper_s else "-"
        lines.append(f"| {t.mode} | {t.stage} | {t.runs} | {_num(t.mean_s * 1000, 2)} | "
                     f"{_num(t.stdev_s * 1000, 2)} | {paper} |")
    return "\n".join(lines) + "\n"


def _num(value: float, digits: int) -> str:
    return "" if math.isnan(value) else f"{value:.{digits}f}"
