"""Where tasks run: in this process, in a pool of worker processes, or on a Dask cluster.

Each worker keeps one warm planner per map (and its memo of answered queries) for its whole
life, built from the map's text, so that a cluster's workers need no copy of the file. A
task's rows depend only on the task (and the map), never on the worker, so every executor
gives the same rows; only the stage times and which answers were reused differ.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import multiprocessing
import signal
import threading
from collections.abc import Generator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any

from adaptation_manager.knowledge.architecture import load_style
from adaptation_manager.planning.configuration_synthesis import synthesize
from adaptation_manager.planning.planner import Planner
from evaluation.planner_sweep.run import SweepPlanner, run_task
from evaluation.planner_sweep.space import Task
from world_description.loader import parse_map

Rows = list[dict[str, object]]
_PLANNERS: dict[str, SweepPlanner] = {}
_LOCK = threading.Lock()  # a threaded Dask worker runs tasks side by side; the planner is not shared-safe


@dataclass(frozen=True)
class MapText:
    """A map as its file's text (what travels to workers) and the name it was read under."""

    text: str
    source: str

    @property
    def digest(self) -> str:
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()


def warm_planner(world_map: MapText) -> SweepPlanner:
    """This process's planner for the map, built on first use."""
    digest = world_map.digest
    found = _PLANNERS.get(digest)
    if found is None:
        style = load_style()
        world = parse_map(json.loads(world_map.text), world_map.source,
                          configurations=[c.id for c in synthesize(style)])
        found = _PLANNERS[digest] = SweepPlanner(Planner(world, style=style))
    return found


def task_rows(world_map: MapText, task: Task) -> Rows:
    """Run one task in this process's warm planner."""
    with _LOCK:
        return run_task(warm_planner(world_map), task)


def run_serial(world_map: MapText, tasks: Sequence[Task]) -> Generator[tuple[Task, Rows], None, None]:
    for task in tasks:
        yield task, task_rows(world_map, task)


_WORKER_MAP: list[MapText] = []


def _init_pool_worker(world_map: MapText) -> None:
    """Workers leave Ctrl-C to the parent, which stops them; each warms its planner once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _WORKER_MAP.append(world_map)
    warm_planner(world_map)


def _pool_task(task: Task) -> Rows:
    return task_rows(_WORKER_MAP[0], task)


def run_pool(world_map: MapText, tasks: Sequence[Task], jobs: int) -> Generator[tuple[Task, Rows], None, None]:
    """Tasks on `jobs` worker processes (spawned: safe whatever threads the caller has), at
    most two per worker in flight so that an interrupted sweep has little to throw away."""
    pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_init_pool_worker, initargs=(world_map,))
    pending: dict[Future[Rows], Task] = {}
    queue = iter(tasks)
    finished = False
    try:
        while True:
            for task in queue:
                pending[pool.submit(_pool_task, task)] = task
                if len(pending) >= 2 * jobs:
                    break
            if not pending:
                break
            done, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            for future in done:
                yield pending.pop(future), future.result()
        finished = True
    finally:
        if not finished:  # interrupted or failed: do not wait for the work the workers hold
            for process in list((getattr(pool, "_processes", None) or {}).values()):
                process.terminate()
        pool.shutdown(wait=finished, cancel_futures=True)


CONNECT_TIMEOUT_S = 10


class ClusterError(ValueError):
    """The Dask scheduler cannot be reached; the message names the address."""


def _client(address: str) -> Any:
    distributed: Any = importlib.import_module("distributed")  # only for a cluster: ~0.5 s, and untyped
    try:
        return distributed.Client(address, set_as_default=False, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError) as exc:
        raise ClusterError(f"--cluster: cannot reach a Dask scheduler at {address}: {exc}") from None


def check_cluster(address: str) -> None:
    """Connect once before any work, so that an unreachable scheduler is bad input, not a
    sweep that starts and fails."""
    _client(address).close()


def run_cluster(address: str, world_map: MapText, tasks: Sequence[Task]) -> Generator[tuple[Task, Rows], None, None]:
    """Tasks on the Dask scheduler at `address`; the map goes to every worker once."""
    distributed: Any = importlib.import_module("distributed")
    client = _client(address)
    try:
        shared = client.scatter(world_map, broadcast=True)
        futures = {client.submit(task_rows, shared, task, pure=False): task for task in tasks}
        for future in distributed.as_completed(list(futures), loop=client.loop):
            yield futures[future], future.result()
    finally:
        client.close()
