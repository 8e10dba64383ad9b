"""Helpers for integration tests that talk over DDS between real processes.

- `pick_domain_id`: a ROS_DOMAIN_ID per test, disjoint between the pytest-xdist workers of a run.
- `ros_environment`: the variables every process of a test gets (domain, LOCALHOST discovery).
- `ChildProcess` / `start_child`: a Python subprocess running `module:function(**kwargs)` in that
  environment, stopped with SIGINT, then SIGTERM, then SIGKILL.
- `ShmTracker` (coadapt.dds_shm, shared with the runner): removes the `/dev/shm/fastrtps_*`
  files a test's processes left behind (a SIGKILLed participant leaves them), and only those.
- `RosTest`: one test's domain, environment, children and shm tracker (the `ros` fixture).
- `Spinner`: an executor spinning in a thread of the test process, shut down and joined cleanly.

This module imports rclpy only where it is used, so that child processes and conftest can import
it cheaply; the child side is `child_main`, run as `python -c` by `start_child`.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
import zlib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from coadapt.dds_shm import SHM_DIR, ShmTracker, shm_in_use, shm_stem, shm_users

__all__ = ["SHM_DIR", "ShmTracker", "shm_in_use", "shm_stem", "shm_users"]  # re-exported for the tests

if TYPE_CHECKING:
    from rclpy.context import Context
    from rclpy.executors import Executor
    from rclpy.node import Node

REPO_ROOT = Path(__file__).resolve().parents[2]

# ROS 2 keeps domain ids in 0..101 so that Fast DDS ports stay below the ephemeral range; 0 is
# everybody's default, so tests never use it.
DOMAIN_MIN = 1
DOMAIN_MAX = 101

# What marks our subprocesses on their command line (so `ps aux | grep -i coadapt` finds them).
CHILD_MARKER = "coadapt-test-child"


def missing_ros() -> str | None:
    """Why ROS integration tests cannot run here, or None when they can."""
    try:
        import rclpy  # noqa: F401
    except ImportError as exc:
        return f"rclpy cannot be imported ({exc}); run scripts/install_ros.sh"
    try:
        import coadapt_msgs.msg
        import coadapt_msgs.srv  # noqa: F401
    except ImportError as exc:
        return f"coadapt_msgs cannot be imported ({exc}); run scripts/install_ros.sh"
    return None


# --- domains and environment -------------------------------------------------------------------

def _worker_index(worker_id: str) -> int:
    """0 for 'master' (no xdist) and N for xdist's 'gwN'."""
    digits = worker_id.removeprefix("gw")
    return int(digits) if digits.isdigit() else 0


def pick_domain_id(worker_id: str, worker_count: int, run_key: str, test_index: int) -> int:
    """A domain id in DOMAIN_MIN..DOMAIN_MAX.

    The range is cut into one slice per xdist worker, so workers of one run never share a domain;
    within its slice a worker moves to the next domain for every test. The whole layout is shifted
    by a hash of `run_key` (xdist's test-run uid, or the pid without xdist), so that concurrent
    pytest runs on the same machine most likely use different domains as well."""
    span = DOMAIN_MAX - DOMAIN_MIN + 1
    workers = max(1, worker_count)
    per_worker = max(1, span // workers)
    slot = (_worker_index(worker_id) % workers) * per_worker + test_index % per_worker
    offset = zlib.crc32(run_key.encode()) % span
    return DOMAIN_MIN + (offset + slot) % span


def ros_environment(domain_id: int, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """`base` (default: os.environ) with the variables every process of a test must have."""
    env = dict(os.environ if base is None else base)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    # Nothing that could widen discovery beyond this machine.
    env.pop("ROS_STATIC_PEERS", None)
    env.pop("ROS_LOCALHOST_ONLY", None)
    env["PYTHONUNBUFFERED"] = "1"
    return env


# --- child processes ---------------------------------------------------------------------------

_CHILD_CODE = "import sys; from tests.integration.ros_env import child_main; sys.exit(child_main(sys.argv[1:]))"


class ChildProcess:
    """A Python subprocess of a test, its output in a log file."""

    def __init__(self, name: str, popen: subprocess.Popen[bytes], log_path: Path) -> None:
        self.name = name
        self.popen = popen
        self.log_path = log_path

    @property
    def pid(self) -> int:
        return self.popen.pid

    def alive(self) -> bool:
        return self.popen.poll() is None

    def output(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except FileNotFoundError:
            return ""

    def wait_for_output(self, text: str, timeout: float) -> bool:
        """Wait until `text` appears in the child's output (False on timeout or early exit)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in self.output():
                return True
            if not self.alive():
                return text in self.output()
            time.sleep(0.05)
        return False

    def stop(self, timeout: float = 10.0) -> int:
        """SIGINT, then SIGTERM and SIGKILL if it has not exited within `timeout` (then 5 s).

        Signals go to the child's process group (its own session), and only while the child is
        unreaped, so its pid cannot have been reused. Returns the exit code (negative: signal)."""
        for sig, wait_s in ((signal.SIGINT, timeout), (signal.SIGTERM, 5.0), (signal.SIGKILL, 10.0)):
            if self.popen.poll() is not None:
                break
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(self.popen.pid, sig)
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.popen.wait(wait_s)
        return self.popen.wait()

    def kill(self) -> int:
        """SIGKILL the child's process group at once (as a crash would); the exit code."""
        if self.popen.poll() is None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(self.popen.pid, signal.SIGKILL)
        return self.popen.wait()

    def describe(self) -> str:
        return f"--- {self.name} (pid {self.pid}, exit {self.popen.poll()}) ---\n{self.output()}"


def start_child(target: str, kwargs: Mapping[str, Any], env: Mapping[str, str], log_path: Path,
                name: str | None = None, max_lifetime_s: float = 120.0) -> ChildProcess:
    """Start `python -c` running `target` ('package.module:function') with JSON-able `kwargs`.

    The child runs from the repository root (so `tests.…` modules import), in `env`, in its own
    process group; it stops itself when its parent dies or after `max_lifetime_s`."""
    spec = json.dumps({"target": target, "kwargs": dict(kwargs), "parent": os.getpid(),
                       "max_lifetime_s": max_lifetime_s})
    name = name or target.rpartition(":")[2]
    log_path.parent.mkdir(parents=True, exist_ok=True)
    with log_path.open("wb") as log:
        popen = subprocess.Popen(
            [sys.executable, "-c", _CHILD_CODE, CHILD_MARKER, name, spec],
            cwd=REPO_ROOT, env=dict(env), stdin=subprocess.DEVNULL, stdout=log,
            stderr=subprocess.STDOUT, start_new_session=True)
    return ChildProcess(name, popen, log_path)


def _watch_parent(parent: int, max_lifetime_s: float) -> None:
    """In the child: SIGINT ourselves when the test process is gone or the lifetime is up; if
    that does not end us within 10 s, exit hard."""
    deadline = time.monotonic() + max_lifetime_s
    while os.getppid() == parent and time.monotonic() < deadline:
        time.sleep(0.2)
    print(f"{CHILD_MARKER}: parent gone or lifetime over, stopping", flush=True)
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(10.0)
    os._exit(3)


def child_main(argv: list[str]) -> int:
    """Entry point of a child: argv is [CHILD_MARKER, name, spec-json]."""
    spec = json.loads(argv[2])
    threading.Thread(target=_watch_parent, args=(spec["parent"], spec["max_lifetime_s"]),
                     daemon=True, name="parent-watch").start()
    module_name, _, func_name = spec["target"].partition(":")
    func: Callable[..., int | None] = getattr(importlib.import_module(module_name), func_name)
    rc = func(**spec["kwargs"])
    return int(rc or 0)


# --- one test's setting -------------------------------------------------------------------------

class RosTest:
    """One test's ROS setting: its domain, the environment for its processes, its children."""

    def __init__(self, domain_id: int, env: Mapping[str, str], log_dir: Path) -> None:
        self.domain_id = domain_id
        self.env = dict(env)
        self.log_dir = log_dir
        self.shm = ShmTracker()
        self.children: list[ChildProcess] = []

    def start(self, target: str, name: str | None = None, max_lifetime_s: float = 120.0,
              **kwargs: Any) -> ChildProcess:
        """Start `python -c` running `target` ('module:function') with `kwargs`, in this test's
        environment. It is stopped at teardown if the test has not stopped it."""
        label = name or target.rpartition(":")[2]
        safe = re.sub(r"[^A-Za-z0-9_.-]", "_", label)
        child = start_child(target, kwargs, self.env, self.log_dir / f"{len(self.children)}-{safe}.log",
                            name=label, max_lifetime_s=max_lifetime_s)
        self.children.append(child)
        return child

    def stop(self, child: ChildProcess, timeout: float = 10.0) -> int:
        """Stop a child (SIGINT, then SIGTERM/SIGKILL after `timeout`); its exit code."""
        if child.alive():
            self.shm.note([child.pid])
        return child.stop(timeout)

    def kill(self, child: ChildProcess) -> int:
        """SIGKILL a child at once (as a crash would); its exit code."""
        if child.alive():
            self.shm.note([child.pid])
        return child.kill()

    def logs(self) -> str:
        return "\n".join(child.describe() for child in self.children)


# --- spinning in the test process --------------------------------------------------------------

class Spinner:
    """Nodes of the test process served by an executor in a background thread.

    `close()` (or leaving the `with` block) shuts the executor down, joins the thread, destroys
    the nodes: a thread still spinning at interpreter exit would abort the process (code 134)."""

    def __init__(self, context: Context, executor: Executor | None = None) -> None:
        from rclpy.executors import SingleThreadedExecutor

        self.context = context
        self.executor = executor or SingleThreadedExecutor(context=context)
        self.nodes: list[Node] = []
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.error: BaseException | None = None

    def add_node(self, node: Node) -> Node:
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def start(self) -> Spinner:
        self._thread = threading.Thread(target=self._spin, name="rclpy-spin", daemon=True)
        self._thread.start()
        return self

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException, ShutdownException

        try:
            while not self._stop.is_set() and self.context.ok():
                self.executor.spin_once(timeout_sec=0.1)
        except (ExternalShutdownException, ShutdownException):
            pass
        except BaseException as exc:  # reported by close()
            self.error = exc

    def close(self) -> None:
        # Stop our loop and join it before Executor.shutdown(): rclpy 7.1.6's shutdown destroys
        # the executor's guard condition without waiting for a thread still in wait_for_ready.
        self._stop.set()
        if self._thread is not None:
            with contextlib.suppress(Exception):
                self.executor.wake()
            self._thread.join(timeout=10.0)
            if self._thread.is_alive():
                raise RuntimeError("rclpy spin thread did not stop")
        self.executor.shutdown(timeout_sec=5.0)
        for node in self.nodes:
            with contextlib.suppress(Exception):
                node.destroy_node()
        self.nodes.clear()
        if self.error is not None:
            raise RuntimeError("rclpy spin thread failed") from self.error

    def __enter__(self) -> Spinner:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()


def wait_until(predicate: Callable[[], bool], timeout: float, interval: float = 0.02) -> bool:
    """Poll `predicate` until it holds or `timeout` seconds pass."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return predicate()
