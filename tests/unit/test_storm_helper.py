"""The Storm helper a cold `coadapt plan` forks: the work it runs comes back as if run here
(results, exceptions, replies asked for out of order), a lost helper costs nothing but time
(the work runs here instead), it writes nothing to the command's terminal, it ends with its
command, and a plan made with it equals the plan made without it.

Each case runs in a fresh interpreter, as the command does: forking this test process, whose
test runner may hold threads, could copy a lock another thread holds."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from coadapt.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[2]
HELPER = """
import json, os, signal, sys
from adaptation_manager.planning import background
from adaptation_manager.planning.storm_helper import StormHelper
helper = StormHelper.start(preload=("adaptation_manager.planning.reconfiguration",))
background.use_helper(helper)
"""


def _python(code: str, *argv: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COADAPT_TRACEBACK": "1"}
    return subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=300,
                          env=env, cwd=ROOT)


def _json_of(done: subprocess.CompletedProcess[str]) -> Any:
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_work_comes_back_from_the_helper_in_any_order() -> None:
    done = _python(HELPER + """
first = helper.submit(os.getpid, ())
second = helper.submit(divmod, (17, 5))
print(json.dumps({"second": helper.result(second), "first": helper.result(first), "me": os.getpid(),
                  "helper": helper.pid}))
""")
    answer = _json_of(done)
    assert answer["second"] == [3, 2]
    assert answer["first"] == answer["helper"] != answer["me"]  # it ran in the helper


def test_an_exception_in_the_helper_is_raised_in_the_command() -> None:
    done = _python(HELPER + """
from adaptation_manager.planning.storm import SparseMdp
mdp = SparseMdp(("time",))
a, b = mdp.add_state(), mdp.add_state()
mdp.add_choice(a, [(a, 0.5), (b, 0.5)], (1.0,))
mdp.label(b, "there")
try:
    mdp.minimum_runs("time", ["there"], a)  # a run needs one successor per choice
except Exception as exc:
    print(json.dumps({"type": type(exc).__name__, "message": str(exc)}))
""")
    answer = _json_of(done)
    assert answer == {"type": "ModelCheckingError", "message": "state 0: choice 0 has 2 successors, not one"}


def test_a_killed_helper_is_replaced_by_this_process() -> None:
    done = _python(HELPER + """
from adaptation_manager.planning.background import in_background
os.kill(helper.pid, signal.SIGKILL)
os.waitpid(helper.pid, 0)
ran_in = in_background(os.getpid).result()
again = in_background(os.getpid).result()
print(json.dumps({"ran_in": ran_in, "again": again, "me": os.getpid()}))
""")
    answer = _json_of(done)
    assert answer["ran_in"] == answer["again"] == answer["me"]


def test_the_helper_writes_nothing_to_the_terminal_and_ends_with_its_command() -> None:
    done = _python(HELPER + """
helper.result(helper.submit(print, ("from the helper",)))
helper.result(helper.submit(os.write, (2, b"to stderr from the helper")))
print(json.dumps({"helper": helper.pid}))
""")
    helper = _json_of(done)["helper"]
    assert "from the helper" not in done.stdout + done.stderr
    for _ in range(600):  # it exits when the request pipe closes, at once; allow for a slow machine
        if not _alive(helper):
            break
        time.sleep(0.05)
    assert not _alive(helper)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    status = Path(f"/proc/{pid}/stat")
    return not (status.exists() and status.read_text().split(")")[-1].split()[0] == "Z")


MISSIONS = [
    ["--start", "w1", "--target", "w14", "--config", "amcl-lidar-35", "--offline", "lidar"],
    ["--start", "w28", "--target", "w26", "--preference", "efficiency"],
    ["--start", "w5", "--target", "w30", "--config", "aruco-camera-24", "--preference", "safety",
     "--offline", "kinect"],
    ["--start", "w14", "--target", "w2", "--battery", "400", "--mode", "arch-only"],
]


@pytest.mark.parametrize("mission", MISSIONS, ids=lambda m: " ".join(m[:4]))
def test_a_plan_made_with_the_helper_equals_the_plan_made_without(capsys: Any, mission: list[str]) -> None:
    """The command as bin/coadapt runs it (helper forked, reconfigurations planned ahead in it,
    the exit without teardown) against the command line called in this process (everything
    here), on the shipped map."""
    argv = ["plan", *mission, "--json"]
    done = _python("from coadapt.entry import run; run()", *argv)
    assert done.returncode in (0, 1), done.stderr
    with_helper = json.loads(done.stdout)
    assert cli_main(argv) == done.returncode
    here = json.loads(capsys.readouterr().out)
    for plan in (with_helper, here):
        plan.pop("timing_s")
    assert with_helper == here


def test_the_helper_ignores_ctrl_c() -> None:
    done = _python(HELPER + """
helper.result(helper.submit(os.getpid, ()))  # up and serving
os.kill(helper.pid, signal.SIGINT)
print(json.dumps({"pid": helper.result(helper.submit(os.getpid, ())), "helper": helper.pid}))
""")
    answer = _json_of(done)
    assert answer["pid"] == answer["helper"]


def test_a_plan_without_solution_exits_1_with_its_whole_report() -> None:
    done = _python("from coadapt.entry import run; run()", "plan", "--start", "w1", "--target", "w14",
                   "--offline", "amcl", "mrpt", "aruco", "--json")
    assert done.returncode == 1, done.stderr
    assert json.loads(done.stdout)["status"] == "no_solution"
