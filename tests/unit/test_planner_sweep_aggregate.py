"""Figure 5 and Table 3 from hand-made rows, where every figure can be worked out by hand."""

from __future__ import annotations

import math

import pytest

from evaluation.planner_sweep.aggregate import figure5, figure5_csv, overall, table3
from evaluation.planner_sweep.results import COLUMNS, Row
from evaluation.planner_sweep.run import STAGES


def row(condition: str, mode: str, status: str, final: str, utility: float, total_s: float = 0.01,
        start: str = "amcl-lidar-35") -> Row:
    values = {c: "" for c in COLUMNS}
    values.update(key=f"w1|w2|{start}|timeliness|{condition}|{mode}", mode=mode, status=status,
                  start_configuration=start, final_configuration=final if status == "ok" else "",
                  utility=repr(utility) if status == "ok" else "")
    values.update({f"t_{s}": "0.0" for s in STAGES})
    values["t_total"] = repr(total_s)
    return values


ROWS = [
    # both ok, same final configuration, co-adaptation 0.1 better
    row("lights-off", "coadapt", "ok", "amcl-kinect-35", 0.7),
    row("lights-off", "arch-only", "ok", "amcl-kinect-35", 0.6),
    # both ok, different final configurations, 0.3 better
    row("obstacle", "coadapt", "ok", "amcl-kinect-35", 0.8),
    row("obstacle", "arch-only", "ok", "mrpt-kinect-24", 0.5),
    # arch-only finds nothing
    row("kill:amcl", "coadapt", "ok", "amcl-kinect-35", 0.9),
    row("kill:amcl", "arch-only", "no_solution", "", 0.0),
    # co-adaptation finds nothing either: column "none"
    row("kill:mrpt", "coadapt", "no_solution", "", 0.0),
    row("kill:mrpt", "arch-only", "no_solution", "", 0.0),
    # an unpaired run (its partner errored) is left out
    row("kill:aruco", "coadapt", "ok", "amcl-kinect-35", 0.9),
    row("kill:aruco", "arch-only", "error", "", 0.0),
]


def test_figure5_cells_by_start_and_final_configuration() -> None:
    cells = {(c.start_configuration, c.final_configuration): c for c in figure5(ROWS)}
    assert set(cells) == {("amcl-lidar-35", "amcl-kinect-35"), ("amcl-lidar-35", "none")}
    kinect = cells[("amcl-lidar-35", "amcl-kinect-35")]
    assert (kinect.pairs, kinect.both_ok, kinect.differs, kinect.arch_only_no_solution) == (3, 2, 1, 1)
    assert kinect.differs_pct == pytest.approx(50.0)
    assert kinect.utility_difference_mean == pytest.approx((0.1 + 0.3) / 2)
    assert kinect.arch_only_no_solution_pct == pytest.approx(100 / 3)
    none = cells[("amcl-lidar-35", "none")]
    assert (none.pairs, none.both_ok, none.arch_only_no_solution) == (1, 0, 1)
    assert math.isnan(none.utility_difference_mean) and math.isnan(none.differs_pct)
    total = overall(list(cells.values()))
    assert (total.pairs, total.both_ok, total.differs, total.arch_only_no_solution) == (4, 2, 1, 2)
    assert total.utility_difference_mean == pytest.approx(0.2)


def test_figure5_does_not_depend_on_row_order() -> None:
    assert figure5_csv(figure5(ROWS)) == figure5_csv(figure5(list(reversed(ROWS))))


def test_table3_mean_and_stdev_per_mode_and_stage() -> None:
    rows = [row("lights-off", "coadapt", "ok", "a", 0.5, total_s=t) for t in (0.01, 0.03)]
    rows += [row("obstacle", "arch-only", "no_solution", "", 0.0, total_s=0.002)]
    rows += [row("kill:amcl", "arch-only", "error", "", 0.0, total_s=9.0)]  # not planned: left out
    table = {(t.mode, t.stage): t for t in table3(rows)}
    co = table[("coadapt", "total")]
    assert co.runs == 2 and co.mean_s == pytest.approx(0.02)
    assert co.stdev_s == pytest.approx(math.sqrt(2) * 0.01)
    arch = table[("arch-only", "total")]
    assert arch.runs == 1 and arch.mean_s == pytest.approx(0.002) and math.isnan(arch.stdev_s)
    assert len(table) == 2 * len(STAGES)


def test_the_concern_gap_is_how_much_better_the_whole_map_plan_is() -> None:
    from evaluation.planner_sweep.gap import concern_gap
    assert concern_gap("timeliness", 100.0, 90.0) == pytest.approx(0.1)  # 10 % faster
    assert concern_gap("efficiency", 200.0, 220.0) == pytest.approx(-0.1)  # uses 10 % more
    assert concern_gap("safety", 0.8, 0.88) == pytest.approx(0.1)  # P(safe) 10 % higher
    assert concern_gap("timeliness", 50.0, 50.0) == 0.0
