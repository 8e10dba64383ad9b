"""The same seed gives the same runs and tables on a process pool and on a Dask cluster (a
LocalCluster on loopback only), timings aside."""

from __future__ import annotations

from pathlib import Path

import pytest

from adaptation_manager.planning.planner import Planner
from evaluation.planner_sweep import sweep
from evaluation.planner_sweep.aggregate import figure5, figure5_csv
from evaluation.planner_sweep.executors import MapText
from evaluation.planner_sweep.results import COLUMNS, RUNS_FILE, load_rows
from world_description import load_map
from world_description.resources import default_map_path

TIMING = {c for c in COLUMNS if c.startswith("t_")} | {"reused"}


def _spec(jobs: int, cluster: str | None = None) -> sweep.SweepSpec:
    path = default_map_path()
    return sweep.SweepSpec(MapText(path.read_text(encoding="utf-8"), path.name), 2, ("amcl-kinect-35",), 11,
                           jobs=jobs, cluster=cluster)


def _sweep_into(folder: Path, spec: sweep.SweepSpec) -> list[dict[str, str]]:
    missions = sweep.missions_of(Planner(load_map(default_map_path())), spec)
    sweep.start(folder, spec, resume=False)
    written = sweep.run(folder, spec, sweep.sweep_tasks(missions, spec), set(), lambda _: None)
    assert written == sweep.total_runs(len(missions), spec) == 2 * 48
    return load_rows(folder / RUNS_FILE)


def _outcomes(rows: list[dict[str, str]]) -> dict[str, dict[str, str]]:
    return {r["key"]: {k: v for k, v in r.items() if k not in TIMING} for r in rows}


def test_pool_and_local_dask_cluster_give_the_same_runs_and_tables(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    serial = _sweep_into(tmp_path / "serial", _spec(1))
    pooled = _sweep_into(tmp_path / "pool", _spec(2))
    with distributed.LocalCluster(host="127.0.0.1", protocol="tcp", n_workers=1, threads_per_worker=1,
                                  processes=False,
                                  dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        clustered = _sweep_into(tmp_path / "dask", _spec(1, cluster.scheduler_address))
    assert _outcomes(pooled) == _outcomes(serial) == _outcomes(clustered)
    assert {r["status"] for r in serial} <= {"ok", "no_solution"}
    assert figure5_csv(figure5(pooled)) == figure5_csv(figure5(clustered)) == figure5_csv(figure5(serial))
