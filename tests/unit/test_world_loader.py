"""Map loading: both formats, the derived geometry rules, and every error path."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from world_description import MapError, load_map
from world_description.loader import parse_map
from world_description.resources import default_map_path


def minimal(**overrides: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "format": "coadapt-map", "version": 1, "name": "tiny",
        "waypoints": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 3, "y": 4}, {"id": "c", "x": 3, "y": 0}],
        "edges": [{"from": "a", "to": "b"}, {"from": "b", "to": "c", "distance_m": 7.5}],
    }
    data.update(overrides)
    return data


def test_default_map_is_a_usable_building() -> None:
    world = load_map(default_map_path())
    assert 20 <= len(world.waypoints) <= 60
    assert world.walls and world.lights and world.obstacles and world.markers
    assert any(world.is_dark(e) for e in world.edges)
    assert any(world.obstacles_on(e) for e in world.edges)
    assert world.has_statistics()  # calibrated on the project's simulator


def test_project_format_distances_default_to_euclidean() -> None:
    world = parse_map(minimal(), "tiny")
    assert world.edge("a", "b").distance_m == pytest.approx(5.0)
    assert world.edge("c", "b").distance_m == pytest.approx(7.5)


def test_darkness_follows_lights_and_run_time_switches() -> None:
    world = parse_map(minimal(lights=[
        {"id": "l1", "x": 1.5, "y": 2.0, "on": True},
        {"id": "l2", "x": 3.0, "y": 1.0, "on": False},
    ], light_radius_m=1.0), "tiny")
    ab, bc = world.edge("a", "b"), world.edge("b", "c")
    assert not world.is_dark(ab)
    assert world.is_dark(ab, lights_off=frozenset({"l1"}))
    assert world.is_dark(bc)  # its only light is off
    assert not world.is_dark(world.edge("a", "b"), frozenset({"l2"}))


def test_obstacles_within_radius_are_on_the_edge() -> None:
    world = parse_map(minimal(obstacles=[{"id": "box", "x": 3.2, "y": 2.0}], obstacle_radius_m=0.5), "tiny")
    assert [o.id for o in world.obstacles_on(world.edge("b", "c"))] == ["box"]
    assert world.obstacles_on(world.edge("a", "b")) == ()


def test_cp3_map_is_detected_with_its_statistics(cp3_map_path: Path) -> None:
    world = load_map(cp3_map_path)
    assert world.name == "cp3"
    assert len(world.waypoints) == 58
    assert len(world.edges) == 70
    assert len(world.walls) == 132
    assert len(world.lights) == 76
    assert len(world.obstacles) == 11
    stats = world.statistics[(frozenset(("l48", "l55")), "amcl-lidar-68")]
    assert stats.time_mean_s == pytest.approx(19.762767857142858)
    assert stats.success_rate == 1.0
    # both directions share one measurement
    assert world.edge("l55", "l48") is world.edge("l48", "l55")


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ([], "a map must be a JSON object"),
        ({"nodes": []}, "unknown map format"),
        (minimal(version=7), r"version: unsupported version 7"),
        (minimal(waypoints=[{"id": "a", "x": 0, "y": 0}]), "at least 2 waypoints"),
        (minimal(waypoints=[{"id": "a", "x": 0, "y": 0}, {"id": "a", "x": 1, "y": 0}]),
         r"waypoints\[1\]\.id: duplicate waypoint id 'a'"),
        (minimal(waypoints=[{"id": "a", "x": "zero", "y": 0}, {"id": "b", "x": 1, "y": 0}]),
         r"waypoints\[0\]\.x: must be a finite number, got 'zero'"),
        (minimal(edges=[{"from": "a", "to": "zz"}]), r"edges\[0\]\.to: unknown waypoint 'zz'"),
        (minimal(edges=[{"from": "a", "to": "a"}]), "two different waypoints"),
        (minimal(edges=[{"from": "a", "to": "b"}, {"from": "b", "to": "a"}]), "duplicate edge"),
        (minimal(edges=[{"from": "a", "to": "b", "distance_m": -1}]), r"distance_m: must be positive"),
        (minimal(edges=[]), "at least one edge"),
        (minimal(lights=[{"id": "l", "x": 0, "y": 0, "on": "yes"}]), r"lights\[0\]\.on: must be true or false"),
        (minimal(obstacles=[{"id": "o", "x": 0, "y": 0}, {"id": "o", "x": 1, "y": 1}]),
         "duplicate obstacle id 'o'"),
        (minimal(markers=[{"id": 1.5, "x": 0, "y": 0, "yaw_rad": 0}]), "non-negative integer"),
        (minimal(markers=[{"id": 1, "x": 0, "y": 0, "yaw_rad": 0}, {"id": 1, "x": 1, "y": 0, "yaw_rad": 0}]),
         "duplicate marker id 1"),
        (minimal(dark_edges=[["a", "c"]]), r"dark_edges\[0\]: no edge between 'a' and 'c'"),
        (minimal(statistics=[{"from": "a", "to": "b", "configuration": "x", "time_mean_s": 3,
                              "success_rate": 1.2, "hit_rate": 0}]),
         r"statistics\[0\]\.success_rate: must be a probability in \[0, 1\], got 1\.2"),
        (minimal(statistics=[{"from": "a", "to": "b", "configuration": "x", "time_mean_s": 0,
                              "success_rate": 1, "hit_rate": 0}]), r"time_mean_s: must be positive"),
        (minimal(light_radius_m=0), "light_radius_m: must be a positive number"),
    ],
)
def test_bad_maps_are_rejected_with_the_field_named(data: Any, message: str) -> None:
    with pytest.raises(MapError, match=message):
        parse_map(data, "bad.json")


def test_unreadable_and_malformed_files_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(MapError, match=r"missing\.json: cannot read map file"):
        load_map(tmp_path / "missing.json")
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "coadapt-map",')
    with pytest.raises(MapError, match=r"broken\.json: not valid JSON"):
        load_map(broken)
    good = tmp_path / "good.json"
    good.write_text(json.dumps(minimal()))
    assert load_map(good).source == str(good)
