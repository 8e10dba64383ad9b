"""The comparison with a reference's statistics, on hand-made numbers."""

from __future__ import annotations

import pytest

from evaluation.calibration.comparison import Measured, compare
from evaluation.calibration.report import markdown, scatter_png
from world_description.model import EdgeStatistics


def key(a: str, b: str, config: str) -> tuple[frozenset[str], str]:
    return frozenset((a, b)), config


REFERENCE = {
    key("a", "b", "amcl-lidar-35"): EdgeStatistics(20.0, 1.0, 1.0, 0.0),
    key("b", "c", "amcl-lidar-35"): EdgeStatistics(40.0, 1.0, 0.8, 0.3),  # an effect: boxes
    key("c", "d", "amcl-lidar-35"): EdgeStatistics(60.0, 1.0, 1.0, 0.0),
    key("a", "b", "aruco-camera-35"): EdgeStatistics(25.0, 1.0, 0.6, 0.4),  # hit = 1 - success: failures counted
    key("b", "c", "aruco-camera-35"): EdgeStatistics(0.0, 0.0, 0.0, 1.0),  # never arrived: no time
    key("a", "b", "amcl-lidar-68"): EdgeStatistics(10.0, 1.0, 1.0, 0.0),
}
OURS = {
    key("a", "b", "amcl-lidar-35"): Measured(1.0, 0.0, 0.0, 22.0),
    key("b", "c", "amcl-lidar-35"): Measured(1.0, 0.0, 0.0, 44.0),
    key("c", "d", "amcl-lidar-35"): Measured(0.9, 0.1, 0.2, 66.0),
    key("a", "b", "aruco-camera-35"): Measured(0.5, 0.0, 0.5, 30.0),
    key("b", "c", "aruco-camera-35"): Measured(0.0, 0.0, 1.0, None),
    key("a", "b", "amcl-lidar-68"): Measured(1.0, 0.0, 0.0, 20.0),
    key("x", "y", "amcl-lidar-35"): Measured(1.0, 0.0, 0.0, 5.0),  # the reference never measured it
}


def test_per_configuration_agreement() -> None:
    comparison = compare(OURS, REFERENCE, {"amcl-lidar-35", "aruco-camera-35"})
    assert comparison.unmatched == 1 and len(comparison.pairs) == 6
    lidar = next(c for c in comparison.configurations if c.configuration == "amcl-lidar-35")
    assert lidar.all_cells.cells == 3
    assert lidar.all_cells.mean_abs_success == pytest.approx((0 + 0.2 + 0.1) / 3)
    assert lidar.all_cells.mean_abs_hit == pytest.approx((0 + 0.3 + 0.1) / 3)
    assert lidar.all_cells.time_ratio == pytest.approx(132.0 / 120.0)
    assert lidar.all_cells.time_correlation == pytest.approx(1.0)  # ours are the reference's times x 1.1
    assert lidar.effect_cells.cells == 1 and lidar.effect_cells.mean_abs_hit == pytest.approx(0.3)
    camera = next(c for c in comparison.configurations if c.configuration == "aruco-camera-35")
    # both camera cells count failures as hits: ours is the failed-or-hit share (0.5 and 1.0)
    assert all(p.reference_counts_failures for p in comparison.pairs if p.configuration == "aruco-camera-35")
    assert camera.all_cells.mean_abs_hit == pytest.approx((0.1 + 0.0) / 2)
    assert camera.all_cells.mean_abs_success == pytest.approx((0.1 + 0.0) / 2)
    assert camera.all_cells.timed_cells == 1 and camera.all_cells.time_ratio == pytest.approx(30 / 25)
    assert camera.all_cells.time_correlation is None  # one timed cell
    fast = next(c for c in comparison.configurations if c.configuration == "amcl-lidar-68")
    assert not fast.time_target and fast.effect_cells.cells == 0 and fast.effect_cells.mean_abs_hit is None
    assert comparison.overall_effect.cells == 3  # b-c lidar, both camera cells


def test_targets() -> None:
    comparison = compare(OURS, REFERENCE, {"amcl-lidar-35", "aruco-camera-35"})
    targets = {t.text.split(":")[0]: t for t in comparison.targets()}
    assert targets["mean |Δ success| ≤ 0.1 per configuration over all edges"].met is True
    assert targets["mean |Δ hit| ≤ 0.1 per configuration over all edges"].met is False  # lidar-35: 0.133
    assert "(not: amcl-lidar-35)" in targets["mean |Δ hit| ≤ 0.1 per configuration over all edges"].text
    effect = targets["mean |Δ success| ≤ 0.1 per configuration over the cells where the reference saw an effect"]
    assert effect.met is False and "(not: amcl-lidar-35)" in effect.text and "1/2 configurations" in effect.text
    timing = targets["mean time within ±25% of the reference's, every 0.35 m/s configuration"]
    assert timing.met is True and "2/2" in timing.text  # 1.10 and 1.20; the 0.68 one (2.0) is not held to it
    slow_ratio = compare(OURS, REFERENCE, {"amcl-lidar-68"}).targets()[-1]
    assert slow_ratio.met is False and "(not: amcl-lidar-68)" in slow_ratio.text
    assert compare({}, REFERENCE, set()).targets()[0].verdict == "n/a"


def test_report_page_and_picture() -> None:
    comparison = compare(OURS, REFERENCE, {"amcl-lidar-35", "aruco-camera-35"})
    page = markdown(comparison, "Calibration on test", ["measured by hand"])
    assert page.startswith("# Calibration on test\n\nmeasured by hand\n")
    assert "| amcl-lidar-35 | 3 | 0.100 | 0.133 | 3 | 1.00 | 1.10 |" in page
    assert "- NOT met: mean |Δ hit| ≤ 0.1 per configuration over all edges" in page
    assert "| b–c | aruco-camera-35 | 0.00 / 0.00 | 1.00 / 1.00 | – / – |" in page
    assert "On 2 cells the reference's hit rate equals 1 − its success rate" in page
    png = scatter_png(comparison, "test")
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
