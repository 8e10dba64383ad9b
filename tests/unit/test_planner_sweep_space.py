"""The planner sweep's run space: how many runs, which missions (seeded, with different
paths), and that every run has its own key."""

from __future__ import annotations

import itertools

import pytest

from adaptation_manager.planning.paths import road_map
from evaluation.planner_sweep.missions import MissionChoiceError, all_missions, choose_missions
from evaluation.planner_sweep.space import PERTURBATIONS, count_runs, strike_points, tasks
from world_description import load_map
from world_description.resources import default_map_path, shared_cp3_dir

CP3_MAP = shared_cp3_dir() / "cp3_base_cp3.json"


@pytest.fixture(scope="module")
def building() -> dict[str, dict[str, dict[str, float]]]:
    return road_map(load_map(default_map_path()))


def test_a_run_is_a_mission_configuration_preference_perturbation_and_mode(
        building: dict[str, dict[str, dict[str, float]]]) -> None:
    missions = choose_missions(building, 3, seed=7)
    sweep = tasks(missions, ["amcl-lidar-35", "aruco-camera-24"], seed=7)
    keys = [key for task in sweep for key in task.run_keys()]
    assert len(PERTURBATIONS) == 8
    assert len(keys) == len(set(keys)) == count_runs(3, 2) == 3 * 2 * 3 * 8 * 2


def test_the_full_space_is_every_connected_ordered_pair(building: dict[str, dict[str, dict[str, float]]]) -> None:
    full = all_missions(building)
    waypoints = len(building)
    assert len(full) == waypoints * (waypoints - 1)  # the shipped building is connected
    assert all(m.shortest_path[0] == m.start and m.shortest_path[-1] == m.target for m in full)


def test_the_same_seed_chooses_the_same_missions_and_strike_points(
        building: dict[str, dict[str, dict[str, float]]]) -> None:
    first, again, other = (choose_missions(building, 12, seed) for seed in (3, 3, 4))
    assert first == again
    assert first != other
    assert strike_points(first, 3) == strike_points(again, 3) != strike_points(first, 4)
    assert choose_missions(building, 5, seed=3) == first[:5]  # fewer missions: the first of the same


def test_chosen_missions_have_paths_that_differ(building: dict[str, dict[str, dict[str, float]]]) -> None:
    """No chosen path lies within another, read either way (a reversed or nested path asks the
    planner nothing new)."""
    chosen = choose_missions(building, 15, seed=1)
    for a, b in itertools.combinations(chosen, 2):
        short, long = sorted((a.shortest_path, b.shortest_path), key=len)
        text = " " + " ".join(long) + " "
        assert " " + " ".join(short) + " " not in text
        assert " " + " ".join(reversed(short)) + " " not in text


def test_asking_more_missions_than_distinct_paths_names_how_many(
        building: dict[str, dict[str, dict[str, float]]]) -> None:
    with pytest.raises(MissionChoiceError, match=r"--missions: the map has only \d+ missions"):
        choose_missions(building, 10_000, seed=1)


@pytest.mark.skipif(not CP3_MAP.exists(), reason="CP3 reference data not present")
def test_cp3_counts() -> None:
    """The CP3 map: 57 connected waypoints, so 3,192 missions in the full space; with the 18
    legal configurations a mission has 864 runs (see README, The planner sweep)."""
    graph = road_map(load_map(CP3_MAP))
    assert len(all_missions(graph)) == 57 * 56
    assert len(choose_missions(graph, 100, seed=1)) == 100
    assert count_runs(100, 18) == 86_400
    assert count_runs(57 * 56, 18) == 2_757_888
