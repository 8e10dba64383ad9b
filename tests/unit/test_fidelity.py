"""The effects CMU measured on CP3, each from the world and the software: CP3 starts in its own
light state, fixed boxes stop a robot that cannot see them, a box off the line is hit now and
then by a lidar robot and never by a kinect one, runs differ from seed to seed, and a lit CP3
corridor keeps the camera localized."""

from __future__ import annotations

import json
import math
import statistics
from pathlib import Path
from typing import Any

import pytest

from robot_sim.lighting import Lighting
from robot_sim.mission import traverse
from robot_sim.observations import Pose
from robot_sim.params import LightingParams
from robot_sim.sensors import illuminance
from robot_sim.simulation import Simulation
from tests.unit.test_simulation import ARUCO, KINECT_AMCL, LIDAR_AMCL, corridor
from world_description import load_map
from world_description.loader import CP3_LIGHT_STATE_FILE, parse_map
from world_description.model import Light, Point
from world_description.resources import shared_cp3_dir

SEEDS = range(6)


def cp3_dir() -> Path:
    found = shared_cp3_dir()
    if found is None or not (found / "cp3_base_cp3.json").is_file():
        pytest.skip("CP3's reference data is not present")
    return found


def tiny_cp3(lights: list[dict[str, Any]]) -> dict[str, Any]:
    return {"map": [{"node-id": "l1", "coords": {"x": 0, "y": 0}, "connected-to": ["l2"]},
                    {"node-id": "l2", "coords": {"x": 5, "y": 0}, "connected-to": ["l1"]}],
            "walls": [], "lights": lights}


def test_a_cp3_light_whose_status_is_off_starts_off() -> None:
    world = parse_map(tiny_cp3([
        {"light-id": "a", "coord": {"x": 1, "y": 0}, "status": "off"},
        {"light-id": "b", "coord": {"x": 2, "y": 0}},
        {"light-id": "c", "coord": {"x": 3, "y": 0}},
    ]), "tiny-cp3", cp3_lights_off={"c"})
    assert {light.id: light.on for light in world.lights} == {"a": False, "b": True, "c": False}


def test_the_cp3_map_starts_in_cp3s_light_state() -> None:
    folder = cp3_dir()
    off = set(json.loads((folder / CP3_LIGHT_STATE_FILE).read_text(encoding="utf-8"))["default_off_lights"])
    world = load_map(folder / "cp3_base_cp3.json")
    assert {light.id for light in world.lights if not light.on} == off
    for a, b in (("l3", "l4"), ("l11", "l12"), ("l18", "l19")):  # CP3's dark corridors
        assert world.is_dark(world.edge(a, b))
    assert not world.is_dark(world.edge("l8", "l9"))


def test_a_fixed_box_on_the_line_is_not_pushed_aside_and_costs_time() -> None:
    clear = traverse(corridor(), ["a", "b"], KINECT_AMCL, 0.35, seed=0)
    boxed_world = corridor([(10.0, 0.0)])
    seen = traverse(boxed_world, ["a", "b"], KINECT_AMCL, 0.35, seed=0)
    assert seen.succeeded and not seen.collisions, "a kinect robot sees the box and goes round it"
    blind = traverse(boxed_world, ["a", "b"], LIDAR_AMCL, 0.35, seed=0)
    assert blind.harmful_collisions and all(c.what == "box0" for c in blind.collisions)
    assert not blind.succeeded or blind.time_s > clear.time_s + 5.0, "stuck against it, it recovers or gives up"
    sim = Simulation(boxed_world, Pose(9.0, 0.0, 0.0))
    sim.command(0.35, 0.0)
    sim.run_for(6.0)  # drive into the box, and keep pushing
    box = sim.world.obstacles["box0"].body.position
    assert (box.x, box.y) == (10.0, 0.0), "a fixed box does not move"
    assert sim.robot.pose.x < 10.0 - 0.2 - sim.params.robot.radius_m + 0.02, "the robot stopped at it"


def test_a_box_half_a_metre_off_the_line_is_hit_sometimes_by_lidar_never_by_kinect() -> None:
    world = corridor([(10.0, 0.5)])
    lidar = [traverse(world, ["a", "b"], LIDAR_AMCL, 0.35, seed) for seed in range(8)]
    kinect = [traverse(world, ["a", "b"], KINECT_AMCL, 0.35, seed) for seed in range(8)]
    hit = [bool(r.collisions) for r in lidar]
    assert any(hit) and not all(hit), hit
    assert not any(r.collisions for r in kinect)


def test_runs_differ_from_seed_to_seed() -> None:
    times = [traverse(corridor(), ["a", "b"], KINECT_AMCL, 0.35, seed).time_s for seed in SEEDS]
    assert statistics.pstdev(times) > 0.1, times
    again = [traverse(corridor(), ["a", "b"], KINECT_AMCL, 0.35, seed).time_s for seed in SEEDS]
    assert again == times, "and a seed fixes the run"


def test_a_lit_cp3_corridor_keeps_the_camera_localized() -> None:
    world = load_map(cp3_dir() / "cp3_base_cp3.json")
    for a, b in (("l8", "l9"), ("l55", "l56")):  # lit corridors camera-only robots crossed at CMU
        p, q = world.waypoints[a].position, world.waypoints[b].position
        sim = Simulation(world, Pose(p.x, p.y, 0.0))
        for k in range(21):
            x, y = p.x + (q.x - p.x) * k / 20, p.y + (q.y - p.y) * k / 20
            assert illuminance(sim.world, x, y, False, sim.params.camera) >= sim.params.camera.min_lux
        assert traverse(world, [a, b], ARUCO, 0.35, seed=0).succeeded
    for a, b in (("l3", "l4"), ("l18", "l19")):  # dark ones do not (l18-l19's markers face away
        assert not traverse(world, [a, b], ARUCO, 0.35, seed=0).succeeded  # from the lit corridor)


def test_a_light_behind_a_surface_does_not_light_its_face() -> None:
    params = LightingParams()
    lighting = Lighting((Light("l", Point(0.0, 0.0)),), params)
    assert lighting.lux(3.0, 0.0) == params.ambient_lux + params.peak_lux
    assert lighting.lux(3.0, 0.0, facing_rad=math.pi) == params.ambient_lux + params.peak_lux  # faces it
    assert lighting.lux(3.0, 0.0, facing_rad=0.0) == params.ambient_lux  # its back to the light
    assert lighting.lux(params.reach_m + 0.1, 0.0) == params.ambient_lux  # beyond its reach
