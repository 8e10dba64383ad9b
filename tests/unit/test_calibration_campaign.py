"""`coadapt calibrate`'s campaign: the map it writes loads and is planned on, and a cell's
result depends on the seed, the edge and the configuration only (not on --jobs or order)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from adaptation_manager.knowledge.architecture import load_style
from adaptation_manager.planning.configuration_synthesis import synthesize
from adaptation_manager.planning.planner import Planner, PlanRequest
from coadapt.cli import main
from evaluation.calibration.campaign import Cell, CellJob, CellResult, measure_cell, run_campaign
from evaluation.calibration.seeds import MAX_TRIAL_SEED, trial_seed
from robot_sim.mission import TraversalResult
from world_description import WorldMap, load_map
from world_description.resources import default_map_path

SHORT_EDGE = ("w8", "w28")  # 3.5 m, the dock's door


def test_the_calibrated_map_loads_and_the_planner_plans_on_its_statistics(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "calibrated.json"
    code = main(["calibrate", "--edges", "w28-w8", "--configs", "amcl-lidar-68", "mrpt-lidar-68",
                 "--trials", "1", "--jobs", "1", "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "2 cells (1 edges x 2 configurations, 1 trials each: 2 traversals)" in printed
    assert "cost estimate, a full calibration of the default building (41 edges x 18 configurations" in printed
    ids = [c.id for c in synthesize(load_style())]
    world = load_map(out, configurations=ids)
    shipped = load_map(default_map_path())
    assert world.waypoints.keys() == shipped.waypoints.keys() and world.lights == shipped.lights
    assert set(world.statistics) == {(frozenset(SHORT_EDGE), "amcl-lidar-68"), (frozenset(SHORT_EDGE), "mrpt-lidar-68")}
    measured = world.statistics[(frozenset(SHORT_EDGE), "amcl-lidar-68")]
    assert measured.success_rate == 1.0 and 3.5 / 0.68 < measured.time_mean_s < 3 * 3.5 / 0.68
    plan = Planner(world).plan(PlanRequest(start="w28", target="w8", configuration="amcl-lidar-68"))
    assert plan.status == "ok" and plan.statistics["measured"] >= 1
    assert not (tmp_path / "calibrated.json.progress.jsonl").exists()  # served, removed
    assert json.loads(out.read_text())["format"] == "coadapt-map"


def test_trial_seeds_are_the_cells_own() -> None:
    seeds = {trial_seed(7, "w1", "w2", "amcl-kinect-35", t) for t in range(50)}
    assert len(seeds) == 50 and all(0 <= s <= MAX_TRIAL_SEED for s in seeds)
    assert trial_seed(7, "w1", "w2", "amcl-kinect-35", 3) == trial_seed(7, "w2", "w1", "amcl-kinect-35", 3)
    assert trial_seed(7, "w1", "w2", "amcl-kinect-35", 3) != trial_seed(8, "w1", "w2", "amcl-kinect-35", 3)
    assert trial_seed(7, "w1", "w2", "amcl-kinect-35", 3) != trial_seed(7, "w1", "w2", "amcl-kinect-68", 3)
    assert trial_seed(7, "w1", "w2", "amcl-kinect-35", 3) != trial_seed(7, "w1", "w3", "amcl-kinect-35", 3)


def test_results_do_not_depend_on_the_pool_or_the_order() -> None:
    world = load_map(default_map_path())
    by_id = {c.id: c for c in synthesize(load_style())}
    jobs = [CellJob(Cell(*SHORT_EDGE, config), by_id[config].components, by_id[config].speed_mps, 2, 11)
            for config in ("amcl-kinect-68", "aruco-camera-headlamp-68")]
    inline: list[CellResult] = []
    run_campaign(world, jobs, 1, inline.append)
    pooled: list[CellResult] = []
    run_campaign(world, list(reversed(jobs)), 2, pooled.append)
    assert {r.cell: r.trials for r in inline} == {r.cell: r.trials for r in pooled}
    alone = measure_cell(world, jobs[1])
    assert alone.trials == next(r.trials for r in inline if r.cell == jobs[1].cell)


def test_a_cells_trials_alternate_directions_with_their_derived_seeds(monkeypatch: pytest.MonkeyPatch) -> None:
    import robot_sim.mission
    world = load_map(default_map_path())
    configuration = next(c for c in synthesize(load_style()) if c.id == "mrpt-lidar-68")
    driven: list[tuple[list[str], int]] = []
    real = robot_sim.mission.traverse

    def spy(world_map: WorldMap, path: list[str], components: frozenset[str], speed: float,
            seed: int) -> TraversalResult:
        driven.append((path, seed))
        return real(world_map, path, components, speed, seed)

    monkeypatch.setattr(robot_sim.mission, "traverse", spy)
    result = measure_cell(world, CellJob(Cell(*SHORT_EDGE, configuration.id), configuration.components,
                                         configuration.speed_mps, 3, 5))
    assert driven == [([a, b], trial_seed(5, "w8", "w28", "mrpt-lidar-68", t))
                      for t, (a, b) in enumerate([SHORT_EDGE, SHORT_EDGE[::-1], SHORT_EDGE])]
    assert len(result.trials) == 3 and result.success_rate == 1.0
