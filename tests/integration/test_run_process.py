"""`coadapt run` as a real process: Ctrl-C stops the whole stack cleanly (one line, exit 130), and
neither a Ctrl-C nor a SIGKILL of the runner leaves a process or a shared-memory file behind."""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from coadapt.dds_shm import SHM_DIR, shm_in_use, shm_stem
from coadapt.graph_spec import StackSettings, stack_processes
from tests.integration.ros_env import REPO_ROOT, RosTest, wait_until
from tests.unit.processes import interrupt_group

TIMEOUT_S = 60.0


def _stack() -> list[str]:
    """The modules of the stack's processes."""
    settings = StackSettings(map_path="", start="", target="", configuration="", preference="", adaptation="",
                             seed=0, real_time_factor=1.0, initial_pose=(0.0, 0.0, 0.0))
    return [spec.argv[2] for spec in stack_processes(settings)]


def _missing_modules() -> list[str]:
    modules = set(_stack())
    return sorted(m for m in modules if importlib.util.find_spec(m) is None)


# With part of the stack missing, its managing processes die at once and the runner ends the run
# itself ("planner kept dying") within seconds, racing the test's Ctrl-C.
pytestmark = [pytest.mark.whole_stack, pytest.mark.skipif(bool(_missing_modules()),
                                reason=f"the node stack is incomplete here: {', '.join(_missing_modules())}")]


def children_of(pid: int) -> set[int]:
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.add(int(entry.name))
    return found


def gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return True
    return state in ("Z", "X")


def shm_files() -> set[str]:
    return {p.name for p in SHM_DIR.iterdir() if p.name.startswith(("fastrtps_", "sem.fastrtps_"))}


def unused_new_shm(before: set[str]) -> set[str]:
    """Files that appeared since `before` and that no live process uses: leftovers."""
    in_use: set[str] = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            in_use |= {shm_stem(name) for name in shm_in_use(entry.name)}
    return {name for name in shm_files() - before if shm_stem(name) not in in_use}


def start_run(ros: RosTest, out: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "coadapt.cli", "run", "--start", "w28", "--target", "w26", "--domain-id",
         str(ros.domain_id), "--out", str(out), "--time-limit", "600"],
        cwd=REPO_ROOT, env=ros.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True)


def wait_for_the_stack(runner: subprocess.Popen[str], out: Path) -> set[int]:
    """Every child seen until the stack runs: all its processes have started and the simulator
    has joined DDS (its shared-memory segment is mapped)."""
    seen: set[int] = set()
    count = len(_stack())

    def running() -> bool:
        children = children_of(runner.pid)
        seen.update(children)
        return len(children) >= count and any(shm_in_use(pid) for pid in children)

    log = out / "logs" / "robot_sim.log"
    assert wait_until(running, TIMEOUT_S), log.read_text() if log.exists() else "no simulator log"
    return seen


def test_ctrl_c_stops_the_stack_in_one_line(ros: RosTest, tmp_path: Path) -> None:
    before = shm_files()
    runner = start_run(ros, tmp_path / "out")
    try:
        children = wait_for_the_stack(runner, tmp_path / "out")
        stdout, stderr = interrupt_group(runner, TIMEOUT_S)
        assert runner.returncode == 130, (stdout, stderr)
        assert stderr == "coadapt run: interrupted\n", stderr
        assert wait_until(lambda: all(gone(pid) for pid in children), 10.0), [pid for pid in children if not gone(pid)]
        assert unused_new_shm(before) == set()
    finally:
        if runner.poll() is None:
            os.killpg(runner.pid, signal.SIGKILL)
            runner.communicate()


def test_a_sigkilled_runner_leaves_no_process(ros: RosTest, tmp_path: Path) -> None:
    runner = start_run(ros, tmp_path / "out")
    children: set[int] = set()
    try:
        children = wait_for_the_stack(runner, tmp_path / "out")
        runner.kill()
        runner.communicate()
        assert wait_until(lambda: all(gone(pid) for pid in children), TIMEOUT_S), \
            [pid for pid in children if not gone(pid)]
    finally:
        if runner.poll() is None:
            os.killpg(runner.pid, signal.SIGKILL)
            runner.communicate()
        for pid in children:
            if not gone(pid):
                os.kill(pid, signal.SIGKILL)
        # the ros fixture cannot know these processes: note nothing, remove what they left
        ros.shm.ours |= {shm_stem(name) for name in shm_files()}
