"""Whole missions over DDS: `coadapt run` starts the node stack as processes (simulator, nine
lifecycle components, navigation, probes, planner, executor, manager), injects a perturbation
by topic at a simulated time, and the managed robot adapts and arrives; the same mission with
adaptation off fails or does worse. One domain per test (the `ros` fixture)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from tests.integration.ros_env import REPO_ROOT, RosTest
from world_description.resources import shared_cp3_dir

# The whole stack is 16 processes: scripts/test.sh runs these tests alone, one at a time, after
# the rest of the suite, so a stack never shares the two cores with other tests.
pytestmark = pytest.mark.whole_stack
RUN_TIMEOUT_S = 420.0  # wall, per mission (start-up included)
# A short mission on the shipped building: the dock w28, along the west corridor to w24.
START, TARGET = "w28", "w24"
RTF = "3"  # below the default 5: the tests share two cores with whatever else CI runs


def run_mission(ros: RosTest, out: Path, *args: str, time_limit: str = "400") -> tuple[int, dict[str, Any]]:
    """`coadapt run ... --json`: its exit code and the summary it printed."""
    done = subprocess.run(
        [sys.executable, "-m", "coadapt.cli", "run", "--domain-id", str(ros.domain_id), "--out", str(out),
         "--rtf", RTF, "--time-limit", time_limit, "--json", *args],
        cwd=REPO_ROOT, env=ros.env, capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert done.returncode in (0, 1), f"exit {done.returncode}\n{done.stderr}\n{done.stdout[-2000:]}"
    summary = json.loads(done.stdout)
    assert (out / "trajectory.png").stat().st_size > 0
    return done.returncode, summary


def adaptations(summary: dict[str, Any]) -> list[dict[str, Any]]:
    return [a for a in summary["outcome"]["adaptations"] if a["trigger"] != "initial"]


def explain(summary: dict[str, Any]) -> str:
    outcome = summary["outcome"]
    return json.dumps({k: outcome[k] for k in ("reached", "message", "stop_reason", "adaptations")}, indent=1)


def test_kinect_failure_in_amcl_kinect_switches_to_a_lidar_configuration(ros: RosTest, tmp_path: Path) -> None:
    code, summary = run_mission(ros, tmp_path / "run", "--start", START, "--target", TARGET,
                                "--config", "amcl-kinect-35", "--perturb", "8 sensor-fail kinect")
    outcome = summary["outcome"]
    assert code == 0 and outcome["reached"], explain(summary)
    after = [a for a in adaptations(summary) if a["trigger"] == "component_offline"]
    assert after, explain(summary)
    assert "lidar" in after[-1]["new_configuration"], explain(summary)
    assert all("kinect" not in a["new_configuration"] for a in after), explain(summary)
    assert outcome["final_position_error_m"] <= 1.0


def test_the_same_kinect_failure_without_adaptation_does_worse(ros: RosTest, tmp_path: Path) -> None:
    code, summary = run_mission(ros, tmp_path / "run", "--start", START, "--target", TARGET,
                                "--config", "amcl-kinect-35", "--adaptation", "none",
                                "--perturb", "8 sensor-fail kinect", time_limit="250")
    assert code == 1 and not summary["outcome"]["reached"], explain(summary)
    assert adaptations(summary) == []


def test_killing_amcl_mid_mission_moves_to_another_localization(ros: RosTest, tmp_path: Path) -> None:
    code, summary = run_mission(ros, tmp_path / "run", "--start", START, "--target", TARGET,
                                "--config", "amcl-lidar-35", "--perturb", "10 kill amcl")
    outcome = summary["outcome"]
    assert code == 0 and outcome["reached"], explain(summary)
    offline = [a for a in adaptations(summary) if a["trigger"] == "component_offline"]
    assert offline and "amcl" not in offline[0]["new_configuration"], explain(summary)
    assert offline[0]["detection_latency_s"] is not None
    # the runner saw the process exit and said goodbye for the instance it last heard (how much
    # sooner that is known than after the probe's 1 s of silence is scripts/bench_stack.py's to
    # measure: a wall-clock bound here failed on two loaded cores)
    runner_log = (tmp_path / "run" / "logs" / "mission_runner.log").read_text()
    assert "amcl exited (status -9): goodbye sent for instance " in runner_log


def test_lights_out_ahead_of_a_camera_robot(ros: RosTest, tmp_path: Path) -> None:
    """aruco-camera at w28; 10 s into the mission the corridor w1-w2 ahead goes dark: the robot takes the
    headlamp, another sensor or another path, and arrives."""
    code, summary = run_mission(ros, tmp_path / "run", "--start", START, "--target", TARGET,
                                "--config", "aruco-camera-35", "--perturb", "10 lights-off w1 w2")
    outcome = summary["outcome"]
    assert code == 0 and outcome["reached"], explain(summary)
    dark = adaptations(summary)
    assert dark, explain(summary)
    last = dark[-1]
    assert ("headlamp" in last["new_configuration"] or not last["new_configuration"].startswith("aruco-camera")
            or ["w1", "w2"] not in [last["new_path"][i:i + 2] for i in range(len(last["new_path"]))]), \
        explain(summary)


def test_a_malformed_perturbation_is_rejected_and_the_mission_goes_on(ros: RosTest, tmp_path: Path) -> None:
    """A perturbation the simulator cannot apply (removing a box that is not there) is refused
    with an event naming it; the robot carries on and arrives."""
    code, summary = run_mission(ros, tmp_path / "run", "--start", START, "--target", TARGET,
                                "--config", "amcl-lidar-35", "--perturb", "5 obstacle-remove no-such-box")
    outcome = summary["outcome"]
    assert code == 0 and outcome["reached"], explain(summary)
    rejected = [p for p in outcome["perturbations"] if not p["accepted"]]
    assert rejected and "no-such-box" in rejected[0]["message"], outcome["perturbations"]


def test_the_executor_killed_mid_mission_is_restarted_and_the_mission_completes(ros: RosTest,
                                                                                tmp_path: Path) -> None:
    code, summary = run_mission(ros, tmp_path / "run", "--start", START, "--target", TARGET,
                                "--config", "amcl-lidar-35", "--perturb", "10 kill executor")
    outcome = summary["outcome"]
    assert code == 0 and outcome["reached"], explain(summary)
    assert outcome["restarts"].get("executor") == 1, outcome["restarts"]


@pytest.mark.skipif(not (shared_cp3_dir() / "instruction_graph_format.json").exists(),
                    reason="CP3 reference data (../shared/data/cp3) not present")
def test_an_original_cp3_instruction_graph_runs(ros: RosTest, tmp_path: Path) -> None:
    """CP3's own l1 -> l5 program from its instruction database, on the CP3 map."""
    examples = json.loads((shared_cp3_dir() / "instruction_graph_format.json").read_text())["examples"]
    graph = tmp_path / "l1_to_l5.ig"
    graph.write_text(examples["cp3_path_l1_to_l5_from_instruction_db"]["instructions"])
    code, summary = run_mission(ros, tmp_path / "run", "--map", str(shared_cp3_dir() / "cp3_base_cp3.json"),
                                "--start", "l1", "--target", "l5", "--config", "amcl-lidar-35",
                                "--instructions", str(graph))
    assert code == 0 and summary["outcome"]["reached"], explain(summary)
