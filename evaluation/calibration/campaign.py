"""The traversal campaign: every (edge, configuration) cell driven `trials` times on the
headless simulator, inline or on a process pool. A cell's trials alternate directions (even
trials a->b, odd b->a), because the map's statistics are per undirected edge and hold for both
ways; its seeds come from `seeds.trial_seed`, so results do not depend on the pool or order."""

from __future__ import annotations

import multiprocessing
import signal
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any

from evaluation.calibration.seeds import trial_seed
from evaluation.calibration.statistics_entry import TrialOutcome, statistics_entry
from world_description.model import WorldMap

POLL_S = 0.25  # how often the waiting main thread wakes (Ctrl-C, the progress bar's clock)


@dataclass(frozen=True, order=True)
class Cell:
    """One edge (as the map lists it) in one configuration."""

    a: str
    b: str
    configuration: str

    @property
    def label(self) -> str:
        return f"{self.a}-{self.b} {self.configuration}"


@dataclass(frozen=True)
class CellJob:
    """What a worker needs to measure a cell: the configuration's components and speed."""

    cell: Cell
    components: frozenset[str]
    speed_mps: float
    trials: int
    seed: int


@dataclass(frozen=True)
class CellResult:
    cell: Cell
    trials: tuple[TrialOutcome, ...]
    wall_s: float  # the worker's time for the whole cell

    @property
    def simulated_s(self) -> float:
        return sum(t.time_s for t in self.trials)

    @property
    def success_rate(self) -> float:
        return sum(t.succeeded for t in self.trials) / len(self.trials)

    @property
    def hit_rate(self) -> float:
        return sum(t.hit for t in self.trials) / len(self.trials)

    @property
    def fail_or_hit_rate(self) -> float:
        """Trials that did not arrive or had a harmful collision (what CMU's camera hit rates count)."""
        return sum((not t.succeeded) or t.hit for t in self.trials) / len(self.trials)

    @property
    def time_mean_s(self) -> float | None:
        """Mean time of the trials that arrived; None when none did."""
        times = [t.time_s for t in self.trials if t.succeeded]
        return sum(times) / len(times) if times else None

    def entry(self) -> dict[str, Any]:
        return statistics_entry(self.cell.a, self.cell.b, self.cell.configuration, self.trials)

    def to_json(self) -> dict[str, Any]:
        return {"from": self.cell.a, "to": self.cell.b, "configuration": self.cell.configuration,
                "wall_s": round(self.wall_s, 3),
                "trials": [[t.succeeded, round(t.time_s, 6), t.hit] for t in self.trials]}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> CellResult:
        """Raise ValueError (or KeyError/TypeError) on a record that is not one of ours."""
        trials = tuple(TrialOutcome(bool(s), float(t), bool(h)) for s, t, h in data["trials"])
        if not trials:
            raise ValueError("a cell without trials")
        return cls(Cell(str(data["from"]), str(data["to"]), str(data["configuration"])), trials,
                   float(data["wall_s"]))


def measure_cell(world: WorldMap, job: CellJob) -> CellResult:
    """Drive the cell's trials one after another (the same on any worker)."""
    from robot_sim.mission import traverse  # the simulator (pymunk) loads only where it runs, not in `coadapt --help`
    started = time.perf_counter()  # after the import: the cost of a traversal, not of loading the simulator
    cell = job.cell
    outcomes = []
    for trial in range(job.trials):
        path = [cell.a, cell.b] if trial % 2 == 0 else [cell.b, cell.a]
        seed = trial_seed(job.seed, cell.a, cell.b, cell.configuration, trial)
        result = traverse(world, path, job.components, job.speed_mps, seed)
        outcomes.append(TrialOutcome(result.succeeded, result.time_s, result.harmful_collisions > 0))
    return CellResult(cell, tuple(outcomes), time.perf_counter() - started)


_worker_world: WorldMap | None = None


def _start_worker(world: WorldMap) -> None:
    """Pool initializer: the map once per worker; Ctrl-C is the main process's to handle."""
    global _worker_world
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _worker_world = world
    import robot_sim.mission  # noqa: F401  loaded before the first cell's clock starts


def _measure_in_worker(job: CellJob) -> CellResult:
    assert _worker_world is not None, "the pool's initializer did not run"
    return measure_cell(_worker_world, job)


def run_campaign(world: WorldMap, jobs: Iterable[CellJob], workers: int,
                 on_result: Callable[[CellResult], None], on_wait: Callable[[], None] = lambda: None) -> None:
    """Measure every job, calling `on_result` in this process as each cell finishes (in the
    order they finish) and `on_wait` while waiting. `workers` 1 runs inline. On any exception,
    Ctrl-C included, the pool's workers are ended before it propagates."""
    pending_jobs = list(jobs)
    if workers <= 1 or len(pending_jobs) <= 1:
        for job in pending_jobs:
            on_result(measure_cell(world, job))
            on_wait()
        return
    context = multiprocessing.get_context("forkserver")  # fork is unsafe in a process with threads
    executor = ProcessPoolExecutor(min(workers, len(pending_jobs)), mp_context=context,
                                   initializer=_start_worker, initargs=(world,))
    try:
        for result in _as_finished([executor.submit(_measure_in_worker, job) for job in pending_jobs], on_wait):
            on_result(result)
    except BaseException:
        executor.shutdown(wait=False, cancel_futures=True)
        for process in multiprocessing.active_children():
            process.terminate()
        raise
    executor.shutdown(wait=True)


def _as_finished(futures: list[Future[CellResult]], on_wait: Callable[[], None]) -> Iterator[CellResult]:
    """Results as they finish, waking every POLL_S so that Ctrl-C and the clock are seen."""
    pending = set(futures)
    while pending:
        done, pending = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
        for future in done:
            yield future.result()
        on_wait()
