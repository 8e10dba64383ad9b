"""A planning budget, and Storm work that a deadline or Ctrl-C can really stop.

Storm's C++ builder never returns to Python while it builds, so neither a timer nor SIGINT
can stop it in the planner's own process (a 5,000-waypoint chain sat 9 minutes in the
builder and ignored Ctrl-C). A long PRISM build (the whole-map model) therefore runs in a
worker process that ignores SIGINT; the planner waits for it in Python, where a deadline
or KeyboardInterrupt is seen at once, and then kills the worker. Everything else the
planner does on a big map is Python (interruptible) or bounded by `Deadline.check` calls.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeVar, cast

if TYPE_CHECKING:  # imported where a worker is needed: ~9 ms of every cold start otherwise
    import multiprocessing.process
    from multiprocessing.connection import Connection
    from multiprocessing.context import ForkContext, ForkServerContext, SpawnContext

Result = TypeVar("Result")
# imported once by the forkserver, so that no worker pays for Storm's import (~0.4 s); the
# first makes the server die with the planner and ignore SIGINT, as a worker does
FORKSERVER_PRELOAD = ("adaptation_manager.planning.worker_server", "adaptation_manager.planning.task_model",
                      "adaptation_manager.planning.prism", "stormpy", "stormpy.developer")
_PR_SET_PDEATHSIG = 1
_POLL_S = 0.1  # a wait without timeout may never see Ctrl-C when another thread takes the signal


class PlanningBudgetExceeded(Exception):
    """Planning did not finish within the budget the request set (not bad input, not "no plan")."""


@dataclass(frozen=True)
class Deadline:
    """`budget_s` seconds from `started` (perf_counter); no limit when budget_s is None."""

    budget_s: float | None
    started: float = field(default_factory=time.perf_counter)

    def remaining(self) -> float | None:
        if self.budget_s is None:
            return None
        return max(0.0, self.started + self.budget_s - time.perf_counter())

    def exceeded(self, stage: str) -> PlanningBudgetExceeded:
        return PlanningBudgetExceeded(f"planning exceeded its {self.budget_s:g} s budget (timeout) during {stage}")

    def check(self, stage: str) -> None:
        if self.remaining() == 0.0:
            raise self.exceeded(stage)


def worker_init() -> None:
    """Worker initializer. Ctrl-C is the parent's to handle (it kills the workers), so a worker
    neither dies half-way through a reply nor prints its own KeyboardInterrupt traceback; and
    a worker dies with the process that started it (Linux PR_SET_PDEATHSIG), so a planner
    killed outright leaves no Storm build running on."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() == 1:  # the parent died before prctl took effect
            os._exit(1)


def solve_in_worker(function: Callable[..., Result], call: tuple[Any, ...], deadline: Deadline, stage: str,
                    method: str | None = None) -> Result:
    """`function(*call)` in a fresh worker process, stopped by the deadline or Ctrl-C even inside
    Storm's C++ code. The default start method is safe for a caller with threads (the planner
    node's rclpy executor), which fork is not: forkserver, whose server has Storm and the task
    model imported already, so a worker starts in milliseconds (spawn where it is missing).
    `function` and `call` must pickle."""
    context = _context(method or default_start_method())
    if context.get_start_method() == "forkserver":
        start_worker_server()
    receiver, sender = context.Pipe(duplex=False)
    worker = context.Process(target=_serve, args=(sender, function, call), name=f"coadapt {stage}", daemon=True)
    try:
        with _sigint_ignored():  # spawn: the worker's interpreter starts with SIGINT ignored
            worker.start()
        sender.close()  # the worker holds the other copy: its death is EOF here
        while True:
            remaining = deadline.remaining()
            if receiver.poll(_POLL_S if remaining is None else min(_POLL_S, remaining)):
                try:
                    succeeded, value = receiver.recv()
                except EOFError:
                    raise RuntimeError(f"the worker for {stage} died (exit status {_exit_status(worker)})") from None
                break
            if remaining == 0.0:
                raise deadline.exceeded(stage)
    finally:
        if worker.is_alive():
            worker.kill()  # SIGKILL: the worker may be inside Storm's builder, which ignores the rest
        if worker.pid is not None:
            worker.join()
        worker.close()
        receiver.close()
    if not succeeded:
        raise value
    return cast(Result, value)


def default_start_method() -> str:
    import multiprocessing
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def start_worker_server() -> None:
    """Start the forkserver now, so that it imports Storm while the caller does other work (a
    planner that will build a whole-map model; the planner node at start-up); without it the
    first `solve_in_worker` starts it."""
    if default_start_method() == "forkserver":
        import multiprocessing.forkserver
        _context("forkserver")
        with _sigint_ignored():  # the server and multiprocessing's resource tracker start ignoring it
            multiprocessing.forkserver.ensure_running()


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """SIGINT ignored while processes are started from the main thread: an ignored signal stays
    ignored through exec, so a Ctrl-C while their interpreters start is no traceback of theirs.
    The few milliseconds it lasts, a Ctrl-C to the caller is lost. Other threads cannot change
    signal handling; there the window stays open until the process's own worker_init."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _context(method: str) -> ForkServerContext | SpawnContext | ForkContext:
    import multiprocessing
    if method == "forkserver":
        forkserver = multiprocessing.get_context("forkserver")
        forkserver.set_forkserver_preload(list(FORKSERVER_PRELOAD))  # read when the server starts
        return forkserver
    if method == "spawn":
        return multiprocessing.get_context("spawn")
    if method == "fork":  # only for a caller without threads
        return multiprocessing.get_context("fork")
    raise ValueError(f"unknown start method {method!r}")


def _serve(sender: Connection, function: Callable[..., Any], call: tuple[Any, ...]) -> None:
    """The worker: the result, or the exception, sent back through the pipe."""
    worker_init()
    try:
        reply: tuple[bool, Any] = (True, function(*call))
    except Exception as exc:  # the caller raises it
        reply = (False, exc)
    sender.send(reply)
    sender.close()


def _exit_status(worker: multiprocessing.process.BaseProcess) -> int | None:
    worker.join(timeout=1)
    return worker.exitcode
