"""The runner's supervisor with real child processes (small `python -c` loops): ordered stop with
escalation, restarts with back-off, kill without restart, the environment, and no orphans even
when the supervising process is SIGKILLed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from coadapt import supervisor as supervisor_module
from coadapt.supervisor import ExitReport, ProcessSpec, Supervisor, read_log, supervised_environment

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT_S = 15.0

# A child that says it is ready and then waits; SIGINT ends it (Python's KeyboardInterrupt).
LOOP = "import time; print('ready', flush=True)\nwhile True: time.sleep(0.05)"
IGNORES_SIGINT = ("import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); print('ready', flush=True)\n"
                  "while True: time.sleep(0.05)")
IGNORES_SIGINT_AND_SIGTERM = ("import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                              "signal.signal(signal.SIGTERM, signal.SIG_IGN); print('ready', flush=True)\n"
                              "while True: time.sleep(0.05)")


def python(name: str, code: str, restartable: bool = False) -> ProcessSpec:
    return ProcessSpec(name, (sys.executable, "-c", code), restartable=restartable)


def wait_until(predicate: Callable[[], bool], timeout: float = TIMEOUT_S) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


def gone(pid: int) -> bool:
    """The process no longer runs (exited, or a zombie nobody reaped yet)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return True
    return state in ("Z", "X")


@pytest.fixture
def reports() -> list[ExitReport]:
    """What the supervisor's on_exit callback was given."""
    return []


@pytest.fixture
def supervisor(tmp_path: Path, reports: list[ExitReport]) -> Iterator[Supervisor]:
    sup = Supervisor(tmp_path / "logs", supervised_environment(7), on_exit=reports.append,
                     backoff_s=(0.05, 0.1, 0.15))
    yield sup
    sup.stop_all()


def ready(sup: Supervisor, name: str) -> bool:
    return "ready" in read_log(sup.log_path(name))


def test_children_stop_in_reverse_start_order_and_leave_no_process(supervisor: Supervisor) -> None:
    order_file = supervisor.log_dir.parent / "order"
    code = ("import signal, sys, time\n"
            "def bye(*_):\n"
            f"    open({str(order_file)!r}, 'a').write(sys.argv[1] + '\\n'); sys.exit(0)\n"
            "signal.signal(signal.SIGINT, bye); print('ready', flush=True)\n"
            "while True: time.sleep(0.05)")
    names = ["first", "second", "third"]
    for name in names:
        supervisor.start(ProcessSpec(name, (sys.executable, "-c", code, name)))
    supervisor.start_monitor()
    assert wait_until(lambda: all(ready(supervisor, n) for n in names))
    pids = list(supervisor.pids().values())
    supervisor.stop_all()
    assert order_file.read_text().split() == list(reversed(names))
    assert all(gone(pid) for pid in pids)


def test_a_child_ignoring_sigint_gets_sigterm_after_three_seconds(supervisor: Supervisor) -> None:
    supervisor.start(python("stubborn", IGNORES_SIGINT))
    assert wait_until(lambda: ready(supervisor, "stubborn"))
    began = time.monotonic()
    supervisor.stop_all()
    took = time.monotonic() - began
    assert 2.9 <= took < 4.5, took
    assert not supervisor.pids()


def test_a_child_ignoring_sigint_and_sigterm_is_killed(supervisor: Supervisor, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(supervisor_module, "STOP_SIGINT_WAIT_S", 0.3)
    monkeypatch.setattr(supervisor_module, "STOP_SIGTERM_WAIT_S", 0.3)
    supervisor.start(python("deaf", IGNORES_SIGINT_AND_SIGTERM))
    assert wait_until(lambda: ready(supervisor, "deaf"))
    pid = supervisor.pids()["deaf"]
    supervisor.stop_all()
    assert gone(pid)


def test_the_process_group_is_stopped_with_its_leader(supervisor: Supervisor) -> None:
    """A grandchild (say, a worker a node forked) goes with its parent."""
    code = ("import subprocess, sys, time\n"
            "p = subprocess.Popen([sys.executable, '-c', 'import time\\nwhile True: time.sleep(0.05)'])\n"
            "print('ready', p.pid, flush=True)\n"
            "while True: time.sleep(0.05)")
    supervisor.start(python("parent", code))
    assert wait_until(lambda: ready(supervisor, "parent"))
    grandchild = int(read_log(supervisor.log_path("parent")).split()[1])
    supervisor.stop_all()
    assert wait_until(lambda: gone(grandchild), 5.0)


def test_a_grandchild_that_survives_the_ctrl_c_is_not_left_behind(supervisor: Supervisor) -> None:
    """The leader exits on the Ctrl-C, so the escalation never comes; a grandchild that ignores
    it (or was still starting) must not be left running."""
    code = ("import subprocess, sys, time\n"
            "p = subprocess.Popen([sys.executable, '-c', 'import signal, time\\n"
            "signal.signal(signal.SIGINT, signal.SIG_IGN)\\nprint(\\'ignoring\\', flush=True)\\n"
            "while True: time.sleep(0.05)'])\n"
            "print('ready', p.pid, flush=True)\n"
            "while True: time.sleep(0.05)")
    supervisor.start(python("parent", code))
    assert wait_until(lambda: "ignoring" in read_log(supervisor.log_path("parent")))
    grandchild = int(read_log(supervisor.log_path("parent")).split()[1])
    supervisor.stop_all()
    assert wait_until(lambda: gone(grandchild), 5.0)


def test_a_restartable_child_that_exits_is_restarted_at_most_three_times(supervisor: Supervisor,
                                                                           reports: list[ExitReport]) -> None:
    supervisor.start(python("flaky", "import sys; print('ready', flush=True); sys.exit(3)", restartable=True))
    supervisor.start_monitor()
    assert wait_until(lambda: len(reports) == 4)
    time.sleep(0.5)  # long enough for a fourth restart, were there one
    assert len(reports) == 4
    assert [r.returncode for r in reports] == [3, 3, 3, 3]
    assert [r.restart_in_s for r in reports] == [0.05, 0.1, 0.15, None]
    assert supervisor.restarts("flaky") == 3
    assert read_log(supervisor.log_path("flaky")).count("ready") == 4


def test_a_restarted_child_runs_again_with_a_new_pid(supervisor: Supervisor, reports: list[ExitReport]) -> None:
    supervisor.start(python("manager", LOOP, restartable=True))
    supervisor.start_monitor()
    assert wait_until(lambda: ready(supervisor, "manager"))
    first = supervisor.pids()["manager"]
    os.kill(first, signal.SIGKILL)  # a crash, not the supervisor's kill()
    assert wait_until(lambda: supervisor.pids().get("manager", first) != first)
    assert supervisor.restarts("manager") == 1
    report = reports[0]
    assert (report.name, report.returncode, report.killed) == ("manager", -signal.SIGKILL, False)


def test_a_killed_component_stays_dead_and_a_killed_manager_comes_back(supervisor: Supervisor,
                                                                      reports: list[ExitReport]) -> None:
    supervisor.start(python("amcl", LOOP))
    supervisor.start(python("executor", LOOP, restartable=True))
    supervisor.start_monitor()
    assert wait_until(lambda: ready(supervisor, "amcl"))
    assert supervisor.kill("amcl")
    assert wait_until(lambda: len(reports) == 1)
    time.sleep(0.3)
    assert not supervisor.alive("amcl")
    assert reports[0].killed and reports[0].restart_in_s is None and reports[0].returncode == -signal.SIGKILL
    assert not supervisor.kill("amcl")  # nothing left to kill
    assert not supervisor.kill("nobody")
    assert wait_until(lambda: ready(supervisor, "executor"))
    first = supervisor.pids()["executor"]
    assert supervisor.kill("executor")
    assert wait_until(lambda: supervisor.pids().get("executor", first) != first)
    executor_exit = reports[-1]
    assert executor_exit.name == "executor" and executor_exit.killed and executor_exit.restart_in_s is not None


def test_children_get_the_domain_and_localhost_discovery(tmp_path: Path) -> None:
    code = ("import json, os; print(json.dumps({k: os.environ.get(k) for k in "
            "('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}), flush=True)")
    env = supervised_environment(42, base={"PATH": os.environ.get("PATH", "")})
    sup = Supervisor(tmp_path, env)
    sup.start(python("env", code))
    assert wait_until(lambda: "{" in read_log(sup.log_path("env")))
    sup.stop_all()
    seen = json.loads(read_log(sup.log_path("env")).splitlines()[0])
    assert seen == {"ROS_DOMAIN_ID": "42", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def test_the_users_discovery_range_wins() -> None:
    env = supervised_environment(None, base={"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "ROS_DOMAIN_ID": "9"})
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert env["ROS_DOMAIN_ID"] == "9"


def test_each_child_writes_its_own_log(supervisor: Supervisor) -> None:
    supervisor.start(python("one", "print('from one')"))
    supervisor.start(python("two", "print('from two')"))
    assert wait_until(lambda: "from two" in read_log(supervisor.log_path("two")))
    assert wait_until(lambda: "from one" in read_log(supervisor.log_path("one")))
    assert "two" not in read_log(supervisor.log_path("one"))


def test_a_name_is_started_once(supervisor: Supervisor) -> None:
    supervisor.start(python("solo", LOOP))
    with pytest.raises(ValueError, match="solo"):
        supervisor.start(python("solo", LOOP))


# A supervising process of its own, so that the test can SIGKILL it or Ctrl-C it.
_RUNNER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from coadapt.supervisor import ProcessSpec, Supervisor, supervised_environment
    loop = "import time\\nwhile True: time.sleep(0.05)"
    crash_once = ("import os, sys, time\\nif not os.path.exists(sys.argv[1]):\\n"
                  "    open(sys.argv[1], 'w').close(); sys.exit(1)\\nwhile True: time.sleep(0.05)")
    sup = Supervisor(Path(sys.argv[1]), supervised_environment(None), backoff_s=(0.05,))
    try:
        sup.start(ProcessSpec("plain", (sys.executable, "-c", loop)))
        sup.start(ProcessSpec("restarted", (sys.executable, "-c", crash_once, sys.argv[1] + "/crashed"),
                              restartable=True))
        sup.start_monitor()
        while sup.restarts("restarted") < 1 or len(sup.pids()) < 2:
            time.sleep(0.02)
        print(" ".join(str(p) for p in sup.pids().values()), flush=True)
        while True:
            time.sleep(0.05)
    except KeyboardInterrupt:
        sup.stop_all()
        print("stopped", flush=True)
        sys.exit(130)
""")


def _start_runner(tmp_path: Path) -> tuple[subprocess.Popen[str], list[int]]:
    runner = subprocess.Popen([sys.executable, "-c", _RUNNER, str(tmp_path)], cwd=ROOT, stdout=subprocess.PIPE,
                              text=True, start_new_session=True)
    assert runner.stdout is not None
    line = runner.stdout.readline()
    pids = [int(p) for p in line.split()]
    assert len(pids) == 2, line
    return runner, pids


def test_a_sigkilled_supervisor_leaves_no_orphan(tmp_path: Path) -> None:
    """PR_SET_PDEATHSIG: the children started from the main thread and the one the monitor
    thread restarted both die with the supervising process."""
    runner, pids = _start_runner(tmp_path)
    try:
        runner.kill()
        runner.wait()
        assert wait_until(lambda: all(gone(pid) for pid in pids), 5.0), pids
    finally:
        for pid in pids:
            if not gone(pid):
                os.kill(pid, signal.SIGKILL)


def test_ctrl_c_of_the_supervisor_stops_its_children(tmp_path: Path) -> None:
    runner, pids = _start_runner(tmp_path)
    try:
        os.kill(runner.pid, signal.SIGINT)
        assert runner.wait(TIMEOUT_S) == 130
        assert runner.stdout is not None and runner.stdout.read().strip() == "stopped"
        assert all(gone(pid) for pid in pids)
    finally:
        if runner.poll() is None:
            runner.kill()
        for pid in pids:
            if not gone(pid):
                os.kill(pid, signal.SIGKILL)


SIGNAL_STATE = ("import signal; blocked = signal.pthread_sigmask(signal.SIG_BLOCK, []); "
                "print('blocked', sorted(int(s) for s in blocked), "
                "'handler', signal.getsignal(signal.SIGINT) is signal.default_int_handler, flush=True)")


def test_a_child_forked_with_sigint_blocked_gets_it_back(supervisor: Supervisor, tmp_path: Path) -> None:
    """Children are forked with SIGINT blocked (a Ctrl-C between fork and setsid would raise in
    the child's Python): the program a child becomes has SIGINT unblocked and its usual handler,
    and the spawning thread has its mask back."""
    before = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    supervisor.start(python("probe", SIGNAL_STATE))
    assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == before
    assert wait_until(lambda: "handler" in read_log(supervisor.log_path("probe")))
    assert "blocked [] handler True" in read_log(supervisor.log_path("probe"))


def test_a_ctrl_c_while_a_child_is_forked_takes_effect_after_the_fork() -> None:
    """Inside sigint_held Python code runs (as fork's at-fork hooks do) and a SIGINT arrives:
    it raises nothing there, where it would be lost, and KeyboardInterrupt once the fork is done."""
    ran_after_the_signal = False
    with pytest.raises(KeyboardInterrupt), supervisor_module.sigint_held():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)  # the handler has had its chance to run here
        ran_after_the_signal = True
    assert ran_after_the_signal
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
