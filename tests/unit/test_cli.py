"""The command-line contract: JSON shape, exit codes 0/1/2, error messages, PRISM export."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
import stormpy

from coadapt.cli import main
from world_description.resources import config_dir

PLAN_KEYS = {"status", "mode", "configuration", "reconfiguration", "path", "predicted", "utility",
             "candidates", "timing_s", "instruction_graph"}


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, dict[str, Any]]:
    code, out, _ = run(capsys, *argv, "--json")
    return code, json.loads(out)


def test_configs_lists_18_and_fewer_when_offline(capsys: pytest.CaptureFixture[str]) -> None:
    code, data = run_json(capsys, "configs")
    assert code == 0 and data["count"] == 18
    code, data = run_json(capsys, "configs", "--offline", "lidar", "headlamp")
    assert code == 0 and data["count"] == 9
    assert all("lidar" not in c["components"] for c in data["configurations"])


def test_configs_marks_light_sensitive_ones_unusable_in_the_dark(capsys: pytest.CaptureFixture[str]) -> None:
    _code, data = run_json(capsys, "configs", "--dark", "w1", "w2")
    unusable = {c["id"] for c in data["configurations"] if not c["usable_on_dark_edges"]}
    assert unusable == {"aruco-camera-24", "aruco-camera-35", "aruco-camera-68"}


def test_configs_with_everything_offline_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    code, data = run_json(capsys, "configs", "--offline", "amcl", "mrpt", "aruco")
    assert code == 1 and data["count"] == 0 and data["reason"].startswith("no legal configuration")


def test_plan_prints_the_documented_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, data = run_json(capsys, "plan", "--start", "w28", "--target", "w33", "--config", "amcl-kinect-68",
                          "--paths", "3")
    assert code == 0
    assert set(data) >= PLAN_KEYS
    assert data["status"] == "ok" and data["mode"] == "coadapt"
    assert data["path"][0] == "w28" and data["path"][-1] == "w33"
    assert set(data["predicted"]) >= {"time_s", "energy_mwh", "safety"}
    assert 0 < data["predicted"]["safety"] <= 1
    assert len(data["candidates"]) == 3
    assert set(data["timing_s"]) == {"configuration_synthesis", "reconfiguration_planning", "path_finding",
                                     "task_planning", "total"}
    assert data["instruction_graph"]["cp3"].startswith("P(V(1, do ")


def test_plan_from_a_scenario_file(capsys: pytest.CaptureFixture[str]) -> None:
    scenario = config_dir() / "scenarios" / "kinect_failure.json"
    code, data = run_json(capsys, "plan", "--scenario", str(scenario))
    assert code == 0
    assert data["start_configuration"] == "amcl-kinect-68"
    assert "kinect" not in data["configuration"]
    # keeping the path, no configuration without the kinect gets past the fixed boxes of w4-w5
    code, arch = run_json(capsys, "plan", "--scenario", str(scenario), "--mode", "arch-only")
    assert (code, arch["status"]) == (1, "no_solution")
    assert "some edge of each can be taken by no legal configuration" in arch["reason"]
    assert [c["path"] for c in arch["candidates"]] == [json.loads(scenario.read_text())["current_path"]]


def test_human_readable_plan(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "plan", "--start", "w28", "--target", "w33", "--paths", "2")
    assert code == 0
    assert "plan: configuration" in out and "path: w28 ->" in out and "planning time:" in out


def test_no_legal_plan_exits_1_with_json_and_reason(capsys: pytest.CaptureFixture[str]) -> None:
    code, data = run_json(capsys, "plan", "--start", "w28", "--target", "w33", "--battery", "10")
    assert code == 1
    assert data["status"] == "no_solution" and data["reason"]
    assert data["instruction_graph"] is None


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan", "--start", "nowhere", "--target", "w33"], "start: unknown waypoint 'nowhere'"),
        (["plan", "--start", "w28", "--target", "w99"], "target: unknown waypoint 'w99'"),
        (["plan", "--start", "w28", "--target", "w33", "--offline", "sonar"], "offline: unknown component 'sonar'"),
        (["plan", "--start", "w28", "--target", "w33", "--config", "amcl-sonar-35"],
         "config: unknown configuration 'amcl-sonar-35'"),
        (["plan", "--start", "w28", "--target", "w33", "--dark", "w1", "w33"], "dark: no edge between 'w1' and 'w33'"),
        (["plan", "--start", "w28", "--target", "w33", "--battery", "-5"], "battery: must be between 0 and"),
        (["plan", "--start", "w28", "--target", "w33", "--paths", "0"], "paths: must be at least 1"),
        (["plan", "--start", "w28", "--target", "w33", "--lights-off", "lamp9"], "lights_off: unknown light 'lamp9'"),
        (["plan", "--target", "w33"], "--start: required"),
        (["plan", "--start", "w33", "--target", "w33"], "target: the robot is already at 'w33'"),
        (["configs", "--offline", "sonar"], "offline: unknown component 'sonar'"),
    ],
)
def test_invalid_input_exits_2_naming_the_problem(
        capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert out == ""


def test_unreachable_target_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    world = {"format": "coadapt-map", "version": 1,
             "waypoints": [{"id": w, "x": x, "y": 0} for w, x in (("a", 0), ("b", 5), ("c", 20), ("d", 25))],
             "edges": [{"from": "a", "to": "b"}, {"from": "c", "to": "d"}]}
    path = tmp_path / "islands.json"
    path.write_text(json.dumps(world))
    code, _out, err = run(capsys, "plan", "--map", str(path), "--start", "a", "--target", "d")
    assert code == 2 and "target: 'd' is unreachable from 'a'" in err


def test_bad_map_and_scenario_files_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad_map = tmp_path / "map.json"
    bad_map.write_text('{"format": "coadapt-map", "version": 1, "waypoints": "many"}')
    code, _, err = run(capsys, "plan", "--map", str(bad_map), "--start", "a", "--target", "b")
    assert code == 2 and "map.json: waypoints: must be a list" in err
    scenario = tmp_path / "scenario.json"
    scenario.write_text('{"start": "w28", "target": "w33", "darkness": []}')
    code, _, err = run(capsys, "plan", "--scenario", str(scenario))
    assert code == 2 and "scenario.json: unknown field(s) darkness" in err
    scenario.write_text('{"start": "w28", "target": "w33", "obstacles": ["w1"]}')
    code, _, err = run(capsys, "plan", "--scenario", str(scenario))
    assert code == 2 and "obstacles: must be a list of [waypoint, waypoint] pairs" in err
    scenario.write_text('{"start": ')
    code, _, err = run(capsys, "plan", "--scenario", str(scenario))
    assert code == 2 and "scenario is not valid JSON" in err


def test_exported_models_recheck_to_the_same_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Every exported model parses as PRISM on its own and Storm gives back the stored values."""
    out = tmp_path / "models"
    code, _data = run_json(capsys, "plan", "--start", "w28", "--target", "w33", "--paths", "2",
                          "--export-prism", str(out))
    assert code == 0
    prisms = sorted(out.glob("*.prism"))
    assert [p.stem for p in prisms] == ["reconfiguration", "task_candidates"]
    assert not list(out.glob(".export-*")), "the staging folder is gone"
    for model in prisms:
        program = stormpy.parse_prism_program(str(model))
        props_text = model.with_suffix(".props").read_text()
        stored = json.loads(model.with_suffix(".values.json").read_text())["storm_values"]
        formulas = [line for line in props_text.splitlines() if line and not line.startswith("//")]
        assert formulas
        if model.stem == "reconfiguration":
            properties = stormpy.parse_properties(";".join(formulas), program)
            built = stormpy.build_model(program, properties)
            names = [line[3:] for line in props_text.splitlines() if line.startswith("// ")]
            assert len(names) == 18
            for name, prop in zip(names, properties, strict=True):
                value = stormpy.model_checking(built, prop).get_value(built.initial_states[0])
                if stored[name] is None:
                    assert math.isinf(value)
                else:
                    assert value == pytest.approx(stored[name])
        else:
            # the first-route optimum: check the preferred (time) property from the route's first state
            properties = stormpy.parse_properties(formulas[0], program)
            built = stormpy.build_model(program, properties)
            result = stormpy.model_checking(built, properties[0])
            best = min(stored[k] for k in stored if k.endswith(".optimum") and stored[k] is not None)
            assert result.get_value(built.initial_states[0]) == pytest.approx(best, rel=1e-6)
