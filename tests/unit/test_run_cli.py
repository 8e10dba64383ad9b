"""`coadapt run` and `coadapt perturb` under bad input: exit 2 with one line naming the problem,
and nothing started (the run is refused before any process exists). Plus the pure parts of the
run's set-up: the process table, the scenario's perturbations, the instruction files."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.knowledge.architecture import load_style
from adaptation_manager.planning.configuration_synthesis import synthesize
from coadapt import run as run_module
from coadapt import run_setup
from coadapt.cli import main
from coadapt.graph_spec import RESTARTABLE, StackSettings, ros_value, stack_processes
from coadapt.perturbation_syntax import PerturbationSpec
from coadapt.run_setup import KILLABLE, bring_up, domain_id, read_instructions, standing_perturbations
from coadapt.scenario import Scenario, load_scenario
from world_description import load_map
from world_description.resources import default_map_path

RUN = ["run", "--start", "w28", "--target", "w26"]


@pytest.fixture(autouse=True)
def nothing_starts(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every case here must be refused before the stack would start."""
    def refuse(*_: object) -> int:
        raise AssertionError("the stack was started")
    monkeypatch.setattr(run_module, "run_mission", refuse)


def _scenario(tmp: Path, **fields: object) -> str:
    path = tmp / "scenario.json"
    path.write_text(json.dumps({"start": "w28", "target": "w26", **fields}))
    return str(path)


def message_lines(err: str) -> list[str]:
    """stderr without argparse's usage block (printed before its one error line)."""
    lines = err.strip().splitlines()
    if lines and lines[0].startswith("usage:"):
        lines = [line for line in lines if line.startswith("coadapt")]
    return lines


BAD_RUNS: list[tuple[list[str] | None, str]] = [
    (["run", "--target", "w26"], "--start: required"),
    (["run", "--start", "w28"], "--target: required"),
    (["run", "--start", "nowhere", "--target", "w26"], "--start: unknown waypoint 'nowhere'"),
    (["run", "--start", "w28", "--target", "w28"], "already is at 'w28'"),
    ([*RUN, "--config", "amcl-sonar-35"], "--config: unknown configuration 'amcl-sonar-35'"),
    ([*RUN, "--preference", "speed"], "--preference: unknown preference 'speed'"),
    ([*RUN, "--adaptation", "maybe"], "invalid choice: 'maybe'"),
    ([*RUN, "--perturb", "soon kill amcl"], "--perturb: 'soon kill amcl': T: 'soon' is not a number"),
    ([*RUN, "--perturb", "5 explode"], "'explode': unknown perturbation"),
    ([*RUN, "--perturb", "5 kill robot_sim"], "kill 'robot_sim': not a node the runner can kill"),
    ([*RUN, "--perturb", "5 kill probes"], "kill 'probes': not a node the runner can kill"),
    ([*RUN, "--perturb", "5 lights-off w1 w26"], "w1-w26 is not an edge"),
    ([*RUN, "--perturb", "5 obstacle w1 zz"], "unknown waypoint 'zz'"),
    ([*RUN, "--perturb", "5 battery -3"], "must be at least 0"),
    ([*RUN, "--rtf", "0"], "--rtf: must be within 0..1000"),
    ([*RUN, "--rtf", "5000"], "--rtf: must be within 0..1000"),
    ([*RUN, "--rtf", "nan"], "must be a finite number"),
    ([*RUN, "--seed", "-1"], "must be at least 0"),
    ([*RUN, "--domain-id", "300"], "--domain-id: must be within 0..232, got 300"),
    ([*RUN, "--time-limit", "0"], "--time-limit: must be positive"),
    ([*RUN, "--instructions", "missing.ig"], "missing.ig: cannot read instruction graph"),
    ([*RUN, "--instructions", "x.ig", "--adaptation", "none"], "--adaptation: not used with --instructions"),
    ([*RUN, "--map", "missing.json"], "missing.json"),
]


@pytest.mark.parametrize(("argv", "named"), BAD_RUNS, ids=[n for _, n in BAD_RUNS])
def test_a_bad_run_exits_2_with_one_line(argv: list[str], named: str, capsys: pytest.CaptureFixture[str],
                                         tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert argv is not None
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert len(message_lines(err)) == 1, err
    assert named in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("fields", "named"), [
    ({"perturbations": ["later kill amcl"]}, "perturbations[0]: 'later kill amcl': T: 'later' is not a number"),
    ({"perturbations": ["3 kill robot_sim"]}, "not a node the runner can kill"),
    ({"offline": ["sonar"]}, "scenario offline: unknown component 'sonar'"),
    ({"dark": [["w1", "w26"]]}, "w1-w26 is not an edge"),
])
def test_a_bad_scenario_exits_2_with_one_line(fields: dict[str, object], named: str, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--scenario", _scenario(tmp_path, **fields), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and named in err, err


def test_an_output_folder_that_cannot_be_written_is_refused_first(tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main([*RUN, "--out", str(blocker)]) == 2
    assert "--out:" in capsys.readouterr().err


def test_a_bad_ros_domain_in_the_environment_is_named(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "seven")
    assert main([*RUN, "--out", str(tmp_path / "out")]) == 2
    assert "ROS_DOMAIN_ID: not an integer: 'seven'" in capsys.readouterr().err


BAD_PERTURBS = [
    (["perturb", "lights-of", "w1", "w2"], "'lights-of': unknown perturbation"),
    (["perturb", "lights-off"], "lights-off: takes 1 or 2 argument(s), got 0"),
    (["perturb", "sensor-fail", "sonar"], "'sonar' is not a sensor"),
    (["perturb", "kill"], "kill: takes 1"),
    (["perturb", "kill", "a/b"], "'a/b' is not a node name"),
    (["perturb", "obstacle", "1"], "obstacle: takes 2"),
    (["perturb", "obstacle", "w1", "2"], "two waypoints or two coordinates"),
    (["perturb", "battery", "full"], "battery MWH: 'full' is not a number"),
    (["perturb", "battery", "-5"], "must be at least 0"),
    (["perturb", "kill", "amcl", "--domain-id", "999"], "--domain-id: must be within 0..232"),
    (["perturb"], "the following arguments are required"),
]


@pytest.mark.parametrize(("argv", "named"), BAD_PERTURBS, ids=[n for _, n in BAD_PERTURBS])
def test_a_bad_perturbation_exits_2_with_one_line(argv: list[str], named: str,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = message_lines(err)
    assert len(lines) == 1 and named in lines[0], err
    assert "Traceback" not in err


# ---- the set-up, pure ------------------------------------------------------------------------

def _settings(**changes: object) -> StackSettings:
    values: dict[str, object] = dict(map_path="/maps/b.json", start="12", target="w26", configuration="amcl-kinect-35",
                                     preference="favor-safety", adaptation="coadapt", seed=3, real_time_factor=10.0,
                                     initial_pose=(1.0, 2.0, 0.5), python="python3")
    values.update(changes)
    return StackSettings(**values)  # type: ignore[arg-type]


def test_the_stack_starts_world_first_and_managing_system_last() -> None:
    names = [p.name for p in stack_processes(_settings())]
    assert names[0] == "robot_sim"
    assert names[-4:] == ["probes", "planner", "executor", "adaptation_manager"]
    assert set(names[1:-4]) == {*load_style().component_names, "navigation"}
    assert names.index("navigation") == len(names) - 5
    assert {p.name for p in stack_processes(_settings()) if p.restartable} == RESTARTABLE


def test_every_node_process_is_named_and_on_sim_time_except_the_simulator_and_the_planner() -> None:
    """The simulator publishes /clock; the planner reads no time, and /clock would cost it CPU."""
    for spec in stack_processes(_settings()):
        argv = list(spec.argv)
        assert argv[:2] == ["python3", "-m"] and "--ros-args" in argv
        if spec.name != "probes":  # one process, several nodes: no __node remapping
            assert f"__node:={spec.name}" in argv
        assert ("use_sim_time:=true" in argv) == (spec.name not in ("robot_sim", "planner"))
    simulator = list(stack_processes(_settings())[0].argv)
    assert 'start_waypoint:="12"' in simulator and "perturbations_enabled:=true" in simulator


def test_instructions_mode_starts_no_planner_and_no_manager() -> None:
    names = [p.name for p in stack_processes(_settings(managing=False))]
    assert "planner" not in names and "adaptation_manager" not in names and "executor" in names


def test_parameter_values_keep_their_types() -> None:
    assert ros_value("12") == '"12"'
    assert ros_value(10.0) == "10.000000000"
    assert ros_value(True) == "true"
    assert ros_value(3) == "3"


def test_the_scenarios_standing_perturbations_strike_at_t0() -> None:
    scenario = Scenario(offline=("kinect", "headlamp"), dark=(("w13", "w3"),), lights_off=("L1",),
                        obstacles=(("w2", "w3"),))
    found = {(p.at_s, p.perturbation) for p in standing_perturbations(scenario, load_style())}
    assert found == {(0.0, PerturbationSpec("sensor_fail", "kinect")), (0.0, PerturbationSpec("node_kill", "headlamp")),
                     (0.0, PerturbationSpec("lights_off", "w13|w3")), (0.0, PerturbationSpec("lights_off", "L1")),
                     (0.0, PerturbationSpec("obstacle_place", "w2|w3"))}


def test_a_shipped_scenario_gives_its_schedule() -> None:
    from world_description.resources import config_dir

    scenario = load_scenario(config_dir() / "scenarios" / "kinect_failure.json")
    style = load_style()
    world = load_map(default_map_path())
    schedule = run_setup.schedule(["30 battery 5000"], scenario, style, world)
    assert [p.describe() for p in schedule] == ["0 obstacle w2 w3", "0 sensor-fail kinect", "30 battery 5000"]


def test_scenario_files_may_schedule_perturbations(tmp_path: Path) -> None:
    scenario = load_scenario(_scenario(tmp_path, perturbations=["12 kill amcl", "30 lights-off w13 w3"]))
    assert [p.describe() for p in scenario.perturbations] == ["12 kill amcl", "30 lights-off w13 w3"]


def test_the_domain_comes_from_the_option_then_the_environment() -> None:
    assert domain_id(5, {"ROS_DOMAIN_ID": "9"}) == 5
    assert domain_id(None, {"ROS_DOMAIN_ID": "9"}) == 9
    assert domain_id(None, {}) == 0


def test_the_start_pose_faces_the_first_neighbour() -> None:
    world = load_map(default_map_path())
    x, y, theta = run_setup.start_pose(world, "w28")
    here = world.waypoints["w28"].position
    assert (x, y) == (here.x, here.y) and math.isfinite(theta)


def test_bring_up_enables_navigation_then_producers_first_then_sets_the_speed() -> None:
    style = load_style()
    configuration = next(c for c in synthesize(style) if c.id == "aruco-camera-headlamp-35")
    steps = bring_up(configuration, style)
    enabled = [args[0] for action, args in steps if action == "Enable"]
    assert enabled[0] == "navigation"
    assert set(enabled[1:]) == {"camera", "marker_recognizer", "aruco", "headlamp"}
    assert enabled.index("camera") < enabled.index("marker_recognizer") < enabled.index("aruco")
    assert steps[-1] == ("SetSpeed", ("0.35",))


def test_instruction_files_in_both_forms(tmp_path: Path) -> None:
    style = load_style()
    configuration = next(c for c in synthesize(style) if c.id == style.default_configuration)
    cp3 = tmp_path / "plan.ig"
    cp3.write_text("P(V(1, do MoveAbsH(19.8,69.0, 0.7,3.14) then 2),\nV(2, end)::nil)\n")
    assert read_instructions(cp3, configuration, style).cp3_text.startswith("P(V(1, do MoveAbsH")
    ours = tmp_path / "plan.json"
    ours.write_text(json.dumps({"vertices": [{"id": 1, "action": "MoveAbsH", "args": [1.5, 2, 0.35, 0], "next": 2},
                                             {"id": 2, "action": "End", "args": [], "next": None}]}))
    plan = read_instructions(ours, configuration, style)
    assert plan.vertices == ((1, "MoveAbsH", ("1.5", "2", "0.35", "0"), 2), (2, "End", (), 0))
    assert plan.bring_up == bring_up(configuration, style)


@pytest.mark.parametrize(("content", "named"), [
    ("P(V(1, do MoveAbsH(1, 2, 0.3, 0) then 2)", "bad.ig"),
    ("hello", "bad.ig"),
    ('{"vertices": []}', "at least one vertex"),
    ("P(V(1, do Say(%hello%) then 2),\nV(2, end)::nil)", "vertex 1"),
])
def test_bad_instruction_files_are_named(content: str, named: str, tmp_path: Path) -> None:
    style = load_style()
    configuration = next(c for c in synthesize(style) if c.id == style.default_configuration)
    path = tmp_path / "bad.ig"
    path.write_text(content)
    with pytest.raises(InvalidInputError, match=named.replace("[", r"\[").replace("(", r"\(")
                       .replace(")", r"\)")):
        read_instructions(path, configuration, style)


def test_every_component_of_the_style_is_killable() -> None:
    assert set(load_style().component_names) <= set(KILLABLE)
    assert "robot_sim" not in KILLABLE


def test_runner_modules_that_must_stay_pure_import_no_ros() -> None:
    from tests.unit.test_layering import ROS_MODULES, imports_of

    pure = {"coadapt/supervisor.py", "coadapt/dds_shm.py", "coadapt/perturbation_syntax.py",
            "coadapt/mission_outcome.py", "coadapt/graph_spec.py", "coadapt/run_setup.py", "coadapt/scenario.py",
            "coadapt/run_plot.py", "coadapt/run.py"}
    found = imports_of("coadapt")
    assert {m for m in pure if found[m] & set(ROS_MODULES)} == set()
    assert os.path.exists(default_map_path())


def test_the_default_output_folder_is_fresh(tmp_path: Path) -> None:
    import datetime

    now = datetime.datetime(2026, 1, 2, 3, 4, 5, tzinfo=datetime.UTC)
    first = run_module.default_out_dir(now, tmp_path)
    assert first.name == "coadapt-run-20260102-030405" and not first.exists()
    first.mkdir()
    assert run_module.default_out_dir(now, tmp_path).name == "coadapt-run-20260102-030405-2"
