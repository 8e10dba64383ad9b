"""A `coadapt plan` process imports only what planning needs: networkx (big maps only), the
PRISM-rules checker (export only), the process pool (monolithic mode's worker), the
simulator, plotting, the demo, the benchmark and ROS load when something uses them. Each
costs a cold start milliseconds."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

NOT_FOR_A_PLAN = (
    "networkx",  # ~0.1 s; the planner's path searches read a plain road map
    "adaptation_manager.planning.prism_rules",
    "adaptation_manager.planning.prism",  # the PRISM model classes: rendered for export only
    "coadapt.prism_export",
    "multiprocessing",
    "concurrent.futures",
    "coadapt.bench",
    "coadapt.demo",
    "coadapt.traverse",
    "coadapt.calibrate_command",  # ~40 ms; the parser needs only coadapt.calibrate_options
    "evaluation",
    "robot_sim",
    "pymunk",
    "matplotlib",
    "scipy",
    "numpy",
    "rclpy",
)

PLAN_AND_LIST_MODULES = """
import contextlib, io, json, sys
sys.argv[1:] = ["plan", "--start", "w28", "--target", "w26"]
from coadapt.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    code = main()
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""
# the same plan through the entry point, as bin/coadapt runs it (its Storm helper forked)
PLAN_WITH_HELPER = PLAN_AND_LIST_MODULES.replace("from coadapt.cli import main", "from coadapt.entry import main")


def _modules_of_a_plan(code: str) -> set[str]:
    """The modules loaded by the plan `code` runs, which must succeed."""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    result = json.loads(done.stdout)
    assert result["code"] == 0
    return set(result["modules"])


def test_a_plan_imports_nothing_it_does_not_use() -> None:
    modules = _modules_of_a_plan(PLAN_AND_LIST_MODULES)
    assert "stormpy" in modules and "clingo" in modules, "the plan really ran"
    assert sorted(m for m in NOT_FOR_A_PLAN if m in modules) == []


def test_a_plan_through_the_entry_leaves_storm_to_its_helper() -> None:
    """The command, as bin/coadapt runs it, forks its Storm helper and never imports Storm."""
    modules = _modules_of_a_plan(PLAN_WITH_HELPER)
    assert "clingo" in modules and "adaptation_manager.planning.storm_helper" in modules
    assert "stormpy" not in modules
    assert sorted(m for m in NOT_FOR_A_PLAN if m in modules) == []


def test_export_still_loads_the_prism_rules_checker(tmp_path: Path) -> None:
    code = PLAN_AND_LIST_MODULES.replace('"w26"]', f'"w26", "--export-prism", {str(tmp_path)!r}]')
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    result = json.loads(done.stdout)
    assert result["code"] == 0
    assert "adaptation_manager.planning.prism_rules" in result["modules"]
