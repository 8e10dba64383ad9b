"""`coadapt traverse`: per-trial outcomes and the summary, and its input errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from coadapt.cli import main


def test_traverse_reports_trials_and_summary(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    png = tmp_path / "runs.png"
    code = main(["traverse", "--from", "w4", "--to", "w5", "--config", "amcl-lidar-35", "--trials", "2",
                 "--seed", "3", "--json", "--render", str(png)])
    report = json.loads(capsys.readouterr().out)
    assert code == 0
    assert report["path"] == ["w4", "w5"] and report["configuration"] == "amcl-lidar-35"
    assert [t["seed"] for t in report["trials"]] == [3, 4]
    summary = report["summary"]
    assert summary["trials"] == 2
    assert summary["collision_rate"] == 1.0  # three boxes on w4-w5, and a lidar cannot see them
    outcomes = [t["outcome"] for t in report["trials"]]
    # it bumps the fixed boxes, harmfully, and stays stuck against one until move_base gives up
    assert outcomes == ["aborted", "aborted"]
    assert summary["success_rate"] == outcomes.count("success") / len(outcomes)
    assert summary["mean_energy_mwh"] > 0
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_traverse_follows_the_shortest_path_between_far_waypoints(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["traverse", "--from", "w28", "--to", "w12", "--config", "mrpt-lidar-68", "--trials", "1"])
    out = capsys.readouterr().out
    assert code == 0
    assert "w28 -> w8 -> w11 -> w12" in out and "success rate 1.00" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--from", "w4", "--to", "w5", "--config", "amcl-sonar-35"], "config: unknown configuration"),
        (["--from", "w99", "--to", "w5", "--config", "amcl-lidar-35"], "from: unknown waypoint 'w99'"),
        (["--from", "w4", "--to", "w4", "--config", "amcl-lidar-35"], "to: the robot is already at 'w4'"),
        (["--from", "w4", "--to", "w5", "--config", "amcl-lidar-35", "--trials", "0"], "trials: must be at least 1"),
        (["--from", "w4", "--to", "w5", "--config", "amcl-lidar-35", "--dark", "w4", "w9"],
         "dark: no edge between 'w4' and 'w9'"),
        (["--from", "w4", "--to", "w5", "--config", "amcl-lidar-35", "--lights-off", "sun"],
         "lights_off: unknown light 'sun'"),
    ],
)
def test_traverse_input_errors_exit_2(capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    code = main(["traverse", *argv])
    _, err = capsys.readouterr()
    assert code == 2 and message in err


def test_exported_statistics_load_into_a_map(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """Simulated ground truth in the map format: a map carrying it plans with it, measured."""
    out = tmp_path / "w2-w3.json"
    assert main(["traverse", "--from", "w2", "--to", "w3", "--config", "amcl-lidar-68", "--trials", "2",
                 "--export-statistics", str(out)]) == 0
    row = json.loads(out.read_text())
    assert row["from"] == "w2" and row["to"] == "w3" and row["configuration"] == "amcl-lidar-68"
    assert row["success_rate"] == 1.0 and row["hit_rate"] == 0.0
    assert 14.0 / 0.68 < row["time_mean_s"] < 1.5 * 14.0 / 0.68
    from world_description import load_map
    from world_description.loader import parse_map
    from world_description.resources import default_map_path
    data = json.loads(default_map_path().read_text())
    data["statistics"] = [row]
    world = parse_map(data, "with-statistics")
    assert world.statistics[(frozenset(("w2", "w3")), "amcl-lidar-68")].time_mean_s == row["time_mean_s"]
    shipped = load_map(default_map_path())  # calibrated on this simulator: every edge measured
    assert {key for key, _ in shipped.statistics} == {edge.key for edge in shipped.edges}
    capsys.readouterr()
    code = main(["traverse", "--from", "w2", "--to", "w4", "--config", "amcl-lidar-68", "--trials", "1",
                 "--export-statistics", str(tmp_path / "path.json")])
    assert code == 2 and "needs a single edge" in capsys.readouterr().err
    assert not (tmp_path / "path.json").exists()
