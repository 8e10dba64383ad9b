"""The figures of docs/simulator-fidelity.md, computed on a hand-made map."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from evaluation.calibration.reference_evidence import boxed_edges, camera_delay, median_spreads, report
from world_description.model import Edge, EdgeStatistics, Obstacle, Point, Waypoint, WorldMap

CHECKOUT = Path(__file__).resolve().parents[2]


def stats(time: float, stdev: float, success: float = 1.0, hit: float = 0.0) -> EdgeStatistics:
    return EdgeStatistics(time, stdev, success, hit)


WORLD = WorldMap(
    name="hand-made",
    source="",
    waypoints={w: Waypoint(w, Point(x, 0.0)) for w, x in (("a", 0.0), ("b", 10.0), ("c", 20.0))},
    edges=(Edge("a", "b", 10.0), Edge("b", "c", 10.0)),
    obstacles=(Obstacle("near", Point(4.0, -0.5)), Obstacle("far", Point(6.0, 2.0)),
               Obstacle("past the end", Point(21.0, 0.1))),
    statistics={
        (frozenset("ab"), "amcl-lidar-35"): stats(30.0, 0.5, 0.6, 0.4),
        (frozenset("ab"), "aruco-camera-35"): stats(50.0, 12.0, 0.9),  # fails too often to compare
        (frozenset("bc"), "amcl-lidar-35"): stats(30.0, 0.4),
        (frozenset("bc"), "aruco-camera-35"): stats(41.0, 9.0),
        (frozenset("bc"), "aruco-camera-headlamp-35"): stats(33.0, 6.0),
    },
)


def test_only_boxes_beside_the_line_between_the_ends_count() -> None:
    found = boxed_edges(WORLD, ["amcl-lidar-35", "amcl-kinect-35"])
    assert len(found) == 1
    assert (found[0].a, found[0].b, found[0].offsets_m) == ("a", "b", (0.5,))
    assert found[0].hit_rates == {"amcl-lidar-35": 0.4}  # no kinect figures in this map


def test_the_camera_delay_uses_the_edges_both_pass() -> None:
    delay = camera_delay(WORLD, "aruco-camera-35", "amcl-lidar-35", ("aruco-camera-headlamp-35",))
    assert delay is not None
    assert delay.edges == 1 and delay.median_extra_s == pytest.approx(11.0)
    assert delay.spread_edges == {"aruco-camera-35": 1, "amcl-lidar-35": 0, "aruco-camera-headlamp-35": 1}
    assert camera_delay(WORLD, "aruco-camera-68", "amcl-lidar-35") is None


def test_median_spreads_pair_the_cells_both_sides_pass() -> None:
    ours = {(frozenset("ab"), "amcl-lidar-35"): stats(31.0, 0.2),  # the reference fails too often here
            (frozenset("bc"), "amcl-lidar-35"): stats(31.0, 0.1),
            (frozenset("bc"), "aruco-camera-35"): stats(31.0, 0.3)}
    assert median_spreads(ours, WORLD.statistics) == {"amcl-lidar-35": (0.1, 0.4), "aruco-camera-35": (0.3, 9.0)}
    text = report(WORLD, ours)
    assert "| a–b | 0.50 | 0.40 |" in text and "| aruco-camera-35 | 0.30 | 9.00 |" in text


def test_the_script_names_a_missing_map(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.json"
    done = subprocess.run([sys.executable, str(CHECKOUT / "scripts" / "cp3_evidence.py"), "--map", str(missing)],
                          capture_output=True, text=True, cwd=CHECKOUT, check=False)
    assert done.returncode == 2 and str(missing) in done.stderr and "Traceback" not in done.stderr
