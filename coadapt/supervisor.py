"""The runner's process supervisor: starts the stack's processes, watches them, restarts the
restartable ones, kills one on request and stops them all, leaving nothing behind.

No rclpy here: it supervises any command. What it guarantees (Linux):
- every child runs in its own session (so a Ctrl-C at the terminal reaches only the runner, which
  then stops the children in order) with PR_SET_PDEATHSIG=SIGTERM, so even a SIGKILLed runner
  leaves no orphan. The signal fires when the *thread* that started the child ends, so children
  are started only from the caller's thread and from the monitor thread, and the monitor thread
  outlives every child (it is joined after they are stopped);
- every child gets ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (the user's own
  settings win) and writes its output to its own log file;
- `poll()` every 50 ms: a restartable child that exits is started again after 0.5, 1, 2 s, at most
  3 times; every exit is reported to the `on_exit` callback;
- `kill(name)` SIGKILLs a child's process group (a crash on purpose) and never restarts it;
- `stop_all()` stops them in reverse start order, each with SIGINT, SIGTERM after 3 s, SIGKILL
  after 2 s more, then removes the /dev/shm/fastrtps_* files their DDS participants left.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from coadapt.dds_shm import ShmTracker

POLL_PERIOD_S = 0.05
RESTART_BACKOFF_S = (0.5, 1.0, 2.0)  # the delay before the 1st, 2nd, 3rd restart; no 4th
STOP_SIGINT_WAIT_S = 3.0
STOP_SIGTERM_WAIT_S = 2.0
SHM_NOTE_PERIOD_S = 1.0  # how often the DDS segments of live children are noted
PR_SET_PDEATHSIG = 1
SIG_DFL, SIG_IGN = 0, 1  # as libc's signal() takes them


@dataclass(frozen=True)
class ProcessSpec:
    """One process to supervise: its name (unique), its command line, whether it is restarted
    when it dies, and environment variables of its own."""

    name: str
    argv: tuple[str, ...]
    restartable: bool = False
    env: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class ExitReport:
    """A child that exited: how, and what the supervisor does about it."""

    name: str
    returncode: int
    killed: bool  # by kill(): on purpose (a restartable process still comes back, as after a crash)
    restart_in_s: float | None  # None: it stays down
    restarts: int  # restarts so far (before this one)


@dataclass
class _Child:
    spec: ProcessSpec
    log_path: Path
    popen: subprocess.Popen[bytes] | None = None
    restarts: int = 0
    killed: bool = False
    restart_at: float | None = None  # monotonic time of a scheduled restart
    returncode: int | None = None
    start_count: int = 0


def supervised_environment(domain_id: int | None, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """`base` (default os.environ) with what every child needs: unbuffered output, LOCALHOST
    discovery unless the user chose otherwise, and `domain_id` (None: leave ROS_DOMAIN_ID as
    it is)."""
    env = dict(os.environ if base is None else base)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env["PYTHONUNBUFFERED"] = "1"
    return env


@contextlib.contextmanager
def sigint_held() -> Iterator[None]:
    """A Ctrl-C while a child is forked takes effect once the fork is done. Python runs at-fork
    hooks (logging's, threading's) in both processes: a KeyboardInterrupt raised inside one is
    printed as "Exception ignored" and lost, so the runner went on as if never interrupted, and
    the child printed a traceback. SIGINT is blocked in the forking thread (the child inherits
    the mask until its preexec), and in the main thread its handler only notes the signal."""
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    noted: list[int] = []
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, lambda signum, _frame: noted.append(signum)) if main else None
    try:
        yield
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        if noted and callable(previous):
            previous(signal.SIGINT, None)  # Python's default raises KeyboardInterrupt here


def _death_signal_setter() -> Callable[[], None]:
    """A preexec_fn that asks the kernel to SIGTERM the child when its parent thread dies. libc is
    looked up here, in the parent, so the forked child only makes the call; if the parent died
    before the call took effect, the child ends itself."""
    libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
    parent = os.getpid()

    def set_death_signal() -> None:
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
        if os.getppid() != parent:
            os.kill(os.getpid(), signal.SIGTERM)
        # Forked with SIGINT blocked (_spawn): drop a Ctrl-C meant for the runner's group, which
        # the child was in until its setsid, then let the program it becomes have SIGINT again.
        libc.signal(signal.SIGINT, SIG_IGN)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
        libc.signal(signal.SIGINT, SIG_DFL)

    return set_death_signal


class Supervisor:
    """The children of one run. Use start_all() (or start()), then start_monitor(); stop_all() at
    the end, also after an error or Ctrl-C (it is idempotent)."""

    def __init__(self, log_dir: Path, env: Mapping[str, str],
                 on_exit: Callable[[ExitReport], None] | None = None,
                 backoff_s: Sequence[float] = RESTART_BACKOFF_S) -> None:
        self.log_dir = log_dir
        self.env = dict(env)
        self.on_exit = on_exit
        self.backoff_s = tuple(backoff_s)
        self.shm = ShmTracker()
        self._children: dict[str, _Child] = {}
        self._lock = threading.RLock()
        self._stopping = threading.Event()
        self._monitor_done = threading.Event()
        self._monitor: threading.Thread | None = None
        self._preexec = _death_signal_setter()
        self._next_shm_note = 0.0
        self.removed_shm: list[str] = []

    # ---- starting ---------------------------------------------------------------------------

    def start(self, spec: ProcessSpec) -> int:
        """Start one process now; its pid. ValueError for a name already used."""
        with self._lock:
            if spec.name in self._children:
                raise ValueError(f"process {spec.name!r} is started twice")
            if self._stopping.is_set():
                raise RuntimeError("the supervisor is stopping")
            child = _Child(spec, self.log_dir / f"{spec.name}.log")
            self._children[spec.name] = child
            self._spawn(child)
            assert child.popen is not None
            return child.popen.pid

    def start_all(self, specs: Sequence[ProcessSpec]) -> None:
        for spec in specs:
            self.start(spec)

    def _spawn(self, child: _Child) -> None:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        env = {**self.env, **child.spec.env}
        child.start_count += 1
        with child.log_path.open("ab") as log:
            if child.start_count > 1:
                log.write(f"\n--- supervisor: restart {child.restarts} of {child.spec.name} ---\n".encode())
                log.flush()
            with sigint_held():
                child.popen = subprocess.Popen(
                    list(child.spec.argv), env=env, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                    start_new_session=True, preexec_fn=self._preexec)
        child.returncode = None
        child.restart_at = None

    # ---- watching ---------------------------------------------------------------------------

    def start_monitor(self) -> None:
        """Poll the children every 50 ms in a thread (which also performs the restarts)."""
        if self._monitor is None:
            self._monitor = threading.Thread(target=self._monitor_loop, name="supervisor", daemon=True)
            self._monitor.start()

    def _monitor_loop(self) -> None:
        while not self._stopping.is_set():
            self.poll()
            self._stopping.wait(POLL_PERIOD_S)
        # Children this thread (re)started get SIGTERM when it ends: wait until stop_all is done.
        self._monitor_done.wait()

    def poll(self) -> list[ExitReport]:
        """Reap the children that exited, schedule or perform restarts; the exits found."""
        reports: list[ExitReport] = []
        now = time.monotonic()
        with self._lock:
            if self._stopping.is_set():
                return reports
            if now >= self._next_shm_note:
                self._next_shm_note = now + SHM_NOTE_PERIOD_S
                self.shm.note(self.pids().values())
            for child in self._children.values():
                if child.popen is not None and child.returncode is None:
                    code = child.popen.poll()
                    if code is None:
                        continue
                    child.returncode = code
                    delay: float | None = None
                    if child.spec.restartable and child.restarts < len(self.backoff_s):
                        delay = self.backoff_s[child.restarts]
                        child.restart_at = now + delay
                    reports.append(ExitReport(child.spec.name, code, child.killed, delay, child.restarts))
                elif child.restart_at is not None and now >= child.restart_at:
                    child.restarts += 1
                    self._spawn(child)
        for report in reports:
            if self.on_exit is not None:
                self.on_exit(report)
        return reports

    def names(self) -> list[str]:
        with self._lock:
            return list(self._children)

    def pids(self) -> dict[str, int]:
        """The pids of the children running now."""
        with self._lock:
            return {name: c.popen.pid for name, c in self._children.items()
                    if c.popen is not None and c.popen.poll() is None}

    def alive(self, name: str) -> bool:
        return name in self.pids()

    def restarts(self, name: str) -> int:
        with self._lock:
            return self._children[name].restarts

    def log_path(self, name: str) -> Path:
        return self._children[name].log_path

    # ---- killing and stopping ---------------------------------------------------------------

    def kill(self, name: str) -> bool:
        """SIGKILL the process `name` (and its group) now, as a crash would: a restartable process
        (planner, executor, manager) comes back under the restart policy, any other stays down;
        False when no such process is running."""
        with self._lock:
            child = self._children.get(name)
            if child is None or child.popen is None or child.popen.poll() is not None:
                return False
            child.killed = True
            self.shm.note([child.popen.pid])
            _signal_group(child.popen, signal.SIGKILL)
        return True

    def stop_all(self) -> list[str]:
        """Stop every child in reverse start order (SIGINT, 3 s, SIGTERM, 2 s, SIGKILL), end the
        monitor and remove the DDS shared-memory files they left; the names of the files removed.
        A Ctrl-C meanwhile SIGKILLs what is left at once (the files are still removed)."""
        self._stopping.set()
        with self._lock:
            children = list(self._children.values())
        try:
            for child in reversed(children):
                child.restart_at = None
                self._stop_one(child)
        except KeyboardInterrupt:
            for child in children:
                if child.popen is not None:
                    _signal_group(child.popen, signal.SIGKILL)
                    child.popen.wait()
            raise
        finally:
            self._monitor_done.set()
            if self._monitor is not None and self._monitor is not threading.current_thread():
                self._monitor.join(timeout=5.0)
            self.removed_shm += self.shm.cleanup()
        return self.removed_shm

    def _stop_one(self, child: _Child) -> None:
        popen = child.popen
        if popen is None:
            return
        if popen.poll() is None:
            self.shm.note([popen.pid])
        for sig, wait_s in ((signal.SIGINT, STOP_SIGINT_WAIT_S), (signal.SIGTERM, STOP_SIGTERM_WAIT_S),
                            (signal.SIGKILL, None)):
            if popen.poll() is not None:
                break
            _signal_group(popen, sig)
            with contextlib.suppress(subprocess.TimeoutExpired):
                popen.wait(wait_s)
        child.returncode = popen.wait()
        _end_stragglers(popen.pid)


def _end_stragglers(pgid: int) -> None:
    """SIGKILL what is left of a stopped child's process group: once the leader exits on the
    Ctrl-C, the escalation to SIGTERM and SIGKILL is not reached, and a process it started that
    survived the Ctrl-C (caught it, or was still starting) would be an orphan. The group id
    stays reserved while any member lives, so it names no other process then; with none left
    the call finds nothing."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(pgid, signal.SIGKILL)


def _signal_group(popen: subprocess.Popen[bytes], sig: signal.Signals) -> None:
    """Signal the child's process group (its own session: pgid = pid), only while the child is
    unreaped, so the pid cannot have been reused."""
    if popen.poll() is None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(popen.pid, sig)


def read_log(path: Path, limit: int = 4000) -> str:
    """The end of a child's log (for error messages and test reports)."""
    try:
        with path.open("rb") as stream:
            stream.seek(0, os.SEEK_END)
            size = stream.tell()
            stream.seek(max(0, size - limit))
            return stream.read().decode(errors="replace")
    except OSError:
        return ""
