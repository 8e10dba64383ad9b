"""A sweep from start to tables: choose the missions, skip the runs a resumed folder holds,
run the rest on an executor while appending rows, then write Figure 5, Table 3 and the
monolithic gap from the result file."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass
from pathlib import Path

from adaptation_manager.planning.planner import Planner
from evaluation.planner_sweep import aggregate, gap
from evaluation.planner_sweep.executors import MapText, Rows, run_cluster, run_pool, run_serial
from evaluation.planner_sweep.heatmap import figure5_png
from evaluation.planner_sweep.missions import Mission, all_missions, choose_missions
from evaluation.planner_sweep.results import (
    MANIFEST_FILE,
    RUNS_FILE,
    Row,
    RunWriter,
    check_manifest,
    load_rows,
)
from evaluation.planner_sweep.space import Task, count_runs, tasks
from world_description.output_files import write_atomically

# Table 3 of the paper (dual-core i7 NUC), for the markdown's last column
PAPER_S = {"reconfiguration_planning": 5.57, "path_finding": 3.59, "task_planning": 5.94, "total": 15.1}


@dataclass(frozen=True)
class SweepSpec:
    world_map: MapText
    missions: int | None  # None: every mission (the full space)
    configurations: tuple[str, ...]
    seed: int
    jobs: int = 1
    cluster: str | None = None  # tcp://HOST:PORT of a Dask scheduler
    monolithic: int = 0
    monolithic_budget_s: float = 15.0

    def manifest(self) -> dict[str, object]:
        """What a resumed folder must agree with (executor and job count may change)."""
        return {"map_sha256": self.world_map.digest, "map": self.world_map.source,
                "missions": "all" if self.missions is None else self.missions,
                "configurations": list(self.configurations), "seed": self.seed}


def missions_of(planner: Planner, spec: SweepSpec) -> list[Mission]:
    if spec.missions is None:
        return all_missions(planner.road_map)
    return choose_missions(planner.road_map, spec.missions, spec.seed)


def start(folder: Path, spec: SweepSpec, resume: bool) -> list[Row]:
    """Prepare the folder: a new sweep writes its manifest; a resumed one must match it. The
    rows already there (a torn last line dropped)."""
    folder.mkdir(parents=True, exist_ok=True)
    if resume and (folder / MANIFEST_FILE).exists():
        check_manifest(folder, spec.manifest())
        return load_rows(folder / RUNS_FILE)
    write_atomically(folder / MANIFEST_FILE, (json.dumps(spec.manifest(), indent=1) + "\n").encode(), "--out")
    return []


def execute(spec: SweepSpec, pending: Sequence[Task]) -> Generator[tuple[Task, Rows], None, None]:
    if spec.cluster is not None:
        return run_cluster(spec.cluster, spec.world_map, pending)
    if spec.jobs > 1:
        return run_pool(spec.world_map, pending, spec.jobs)
    return run_serial(spec.world_map, pending)


def run(folder: Path, spec: SweepSpec, sweep_tasks: list[Task], done: set[str],
        advance: Callable[[int], None]) -> int:
    """Run every task with a run not in `done`, appending the missing rows; the rows written."""
    pending = [t for t in sweep_tasks if not done.issuperset(t.run_keys())]
    written = 0
    # closing: on Ctrl-C the executor's own clean-up (stopping its workers) runs at once
    with RunWriter(folder / RUNS_FILE) as writer, contextlib.closing(execute(spec, pending)) as results:
        for _, rows in results:
            fresh = [r for r in rows if r["key"] not in done]
            for row in fresh:
                writer.write(row)
            written += len(fresh)
            advance(len(fresh))
    return written


def total_runs(missions: int, spec: SweepSpec) -> int:
    return count_runs(missions, len(spec.configurations))


def sweep_tasks(missions: list[Mission], spec: SweepSpec) -> list[Task]:
    return tasks(missions, list(spec.configurations), spec.seed)


def write_tables(folder: Path, rows: list[Row], title: str) -> list[aggregate.Cell]:
    cells = aggregate.figure5(rows)
    table = aggregate.table3(rows)
    outputs = {
        "figure5.csv": aggregate.figure5_csv(cells).encode(),
        "figure5.md": aggregate.figure5_md(cells, title).encode(),
        "figure5.png": figure5_png(cells, title),
        "table3.csv": aggregate.table3_csv(table).encode(),
        "table3.md": aggregate.table3_md(table, title, PAPER_S).encode(),
    }
    for name, data in outputs.items():
        write_atomically(folder / name, data, "--out")
    return cells


def write_gap(folder: Path, planner: Planner, rows: list[Row], spec: SweepSpec, title: str,
              advance: Callable[[int], None]) -> list[gap.GapRun]:
    runs = []
    for row in gap.sample(rows, spec.monolithic, spec.seed):
        runs.append(gap.monolithic_run(planner, row, spec.monolithic_budget_s))
        advance(1)
    write_atomically(folder / "monolithic_gap.csv", gap.gap_csv(runs).encode(), "--out")
    write_atomically(folder / "monolithic_gap.md", gap.gap_md(runs, spec.monolithic_budget_s, title).encode(),
                     "--out")
    return runs
