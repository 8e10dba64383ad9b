"""The planner demo (`coadapt plan-demo`): plan, perturb, re-plan and simulate headless."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from coadapt.cli import main
from coadapt.demo import default_scenario_path
from tests.unit.processes import interrupt_group

COADAPT = Path(sys.executable).with_name("coadapt")


def test_demo_shows_co_adaptation_beating_the_baseline_in_plan_and_simulation(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan-demo"]) == 0
    out = capsys.readouterr().out
    simulated = re.findall(r"simulated \(3 seeded runs: ([a-z, ]+)\): mean time ([\d.]+ s|-)", out)
    # before the perturbation, and co-adapted: both plans arrive in every run
    assert len(simulated) >= 2 and all(set(runs.split(", ")) == {"success"} for runs, _ in simulated[:2]), out
    baseline = out[out.index("architecture-only baseline"):]
    if "\n  no plan: " in baseline:  # keeping the path, nothing gets past the fixed boxes without the kinect
        assert len(simulated) == 2
        return
    utilities = re.search(r"utility (\d\.\d+) vs (\d\.\d+)", out)
    assert utilities is not None
    assert float(utilities.group(1)) > float(utilities.group(2))
    assert len(simulated) == 3, out
    adapted = float(simulated[1][1].removesuffix(" s"))
    baseline_runs, baseline_time = simulated[2]
    # The baseline keeps the path the box landed on, with a lidar that cannot see it: it
    # arrives later than the co-adapted plan, or (stuck against the fixed box) not at all.
    assert baseline_time == "-" or "success" not in baseline_runs or adapted < float(baseline_time[:-2])


def test_a_scenario_without_start_and_target_is_bad_input(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    scenario = json.loads(default_scenario_path().read_text(encoding="utf-8"))
    del scenario["target"]
    path = tmp_path / "no_target.json"
    path.write_text(json.dumps(scenario), encoding="utf-8")
    assert main(["plan-demo", "--scenario", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == f"coadapt plan-demo: error: {path}: scenario 'kinect-failure' needs 'start' and 'target'\n"


def test_ctrl_c_exits_130_with_one_line() -> None:
    """SIGINT to the process group, as a terminal sends it, while the demo plans and simulates
    (it takes seconds): one line, exit 130, at once."""
    process = subprocess.Popen([str(COADAPT), "plan-demo"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    time.sleep(3.0)  # past the imports: planning or simulating
    assert process.poll() is None, "the demo finished before it could be interrupted"
    out, err = interrupt_group(process, 10)
    assert (process.returncode, err, out) == (130, "coadapt plan-demo: interrupted\n", "")
