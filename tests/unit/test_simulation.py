"""The simulator's effects, each from physics and sensing: boxes bump a lidar robot and not a
kinect one, darkness stops aruco unless the headlamp is on, speed decides how hard a bump is,
the battery drains by the power figures, and a seed fixes the whole run."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from robot_sim.mission import Leg, lights_on_edges, run_mission, traverse
from robot_sim.observations import Collision, Pose
from robot_sim.simulation import Simulation
from world_description import WorldMap, load_map
from world_description.loader import parse_map
from world_description.power import load_power_figures
from world_description.resources import default_map_path

LIDAR_AMCL = frozenset({"lidar", "amcl"})
KINECT_AMCL = frozenset({"kinect", "laserscan_nodelet", "amcl"})
ARUCO = frozenset({"camera", "marker_recognizer", "aruco"})
ARUCO_HEADLAMP = ARUCO | {"headlamp"}


@pytest.fixture(scope="module")
def building() -> WorldMap:
    return load_map(default_map_path())


def corridor(boxes: list[tuple[float, float]] = (), lights_on: bool = True) -> WorldMap:  # type: ignore[assignment]
    """A 20 m straight corridor, 2 m wide, lights every 4 m, markers every 2 m on both walls
    and one on each end wall."""
    data: dict[str, Any] = {
        "format": "coadapt-map", "version": 1, "name": "corridor",
        "waypoints": [{"id": "a", "x": 0.0, "y": 0.0}, {"id": "b", "x": 20.0, "y": 0.0}],
        "edges": [{"from": "a", "to": "b"}],
        "walls": [{"x1": -1, "y1": -1, "x2": 21, "y2": -1}, {"x1": -1, "y1": 1, "x2": 21, "y2": 1},
                  {"x1": -1, "y1": -1, "x2": -1, "y2": 1}, {"x1": 21, "y1": -1, "x2": 21, "y2": 1}],
        "lights": [{"id": f"l{i}", "x": 4.0 * i, "y": 0.0, "on": lights_on} for i in range(6)],
        "obstacles": [{"id": f"box{i}", "x": x, "y": y, "size_m": 0.4} for i, (x, y) in enumerate(boxes)],
        "markers": [{"id": 2 * i + side, "x": 1.0 + 2.0 * i, "y": 0.97 if side else -0.97,
                     "yaw_rad": -math.pi / 2 if side else math.pi / 2} for i in range(10) for side in (0, 1)]
        + [{"id": 20, "x": 20.97, "y": 0.0, "yaw_rad": math.pi}, {"id": 21, "x": -0.97, "y": 0.0, "yaw_rad": 0.0}],
    }
    return parse_map(data, "corridor")


BOXED = [(6.0, 0.0), (11.0, 0.05), (15.0, -0.05)]


def run_trials(world: WorldMap, components: frozenset[str], speed: float, trials: int = 3) -> list[Any]:
    return [traverse(world, ["a", "b"], components, speed, seed) for seed in range(trials)]


def test_lidar_robot_bumps_boxes_a_kinect_robot_sees(building: WorldMap) -> None:
    world = corridor(BOXED)
    lidar = run_trials(world, LIDAR_AMCL, 0.35)
    kinect = run_trials(world, KINECT_AMCL, 0.35)
    assert all(r.harmful_collisions >= 1 for r in lidar)
    assert sum(r.harmful_collisions for r in kinect) < sum(r.harmful_collisions for r in lidar)
    assert all(r.harmful_collisions == 0 for r in kinect)
    assert all(c.what.startswith("box") for r in lidar for c in r.collisions)


def test_crawling_makes_a_bump_harmless() -> None:
    world = corridor(BOXED)
    slow = run_trials(world, LIDAR_AMCL, 0.24, trials=2)
    assert all(r.collisions for r in slow), "the lidar still cannot see the boxes"
    assert all(r.harmful_collisions == 0 for r in slow)
    assert all(c.speed_mps < 0.25 for r in slow for c in r.collisions)


def test_faster_means_harder_impacts() -> None:
    world = corridor(BOXED)
    impacts = {speed: max(c.speed_mps for r in run_trials(world, LIDAR_AMCL, speed, 2) for c in r.collisions)
               for speed in (0.24, 0.35, 0.68)}
    assert impacts[0.24] < 0.25 <= impacts[0.35] < impacts[0.68]


def test_collision_classification_threshold() -> None:
    assert not Collision(0.0, 0.2499, "wall", 0, 0).harmful
    assert Collision(0.0, 0.25, "wall", 0, 0).harmful


def test_darkness_stops_aruco_but_not_aruco_with_headlamp() -> None:
    lit, dark = corridor(), corridor(lights_on=False)
    assert all(r.succeeded for r in run_trials(lit, ARUCO, 0.35, 2))
    assert all(r.outcome == "lost" for r in run_trials(dark, ARUCO, 0.35, 2))
    assert all(r.succeeded for r in run_trials(dark, ARUCO_HEADLAMP, 0.35, 2))


def test_dark_edges_of_the_building_switch_their_lights_off(building: WorldMap) -> None:
    lights = lights_on_edges(building, [("w2", "w3")])
    assert lights
    sim = Simulation(building, Pose(19.0, 6.0, 0.0))
    before = sim.world.lighting.lux(19.0, 6.0)
    for light in lights:
        sim.switch_light(light, False)
    assert sim.world.lighting.lux(19.0, 6.0) < 80.0 < before


def test_a_lidar_robot_does_not_need_light() -> None:
    assert all(r.succeeded and r.harmful_collisions == 0 for r in run_trials(corridor(lights_on=False),
                                                                                LIDAR_AMCL, 0.68, 2))


def test_a_failed_sensor_publishes_nothing_and_leaves_localization_lost() -> None:
    world = corridor()
    leg = [Leg(("a", "b"), LIDAR_AMCL, 0.35)]
    assert run_mission(world, leg, seed=1).outcome == "success"
    blind = run_mission(world, leg, seed=1, failed_sensors=("lidar",))
    assert blind.outcome == "lost" and blind.final_pose.x < 19.0
    sim = Simulation(world, Pose(0.0, 0.0, 0.0))
    sim.set_enabled(LIDAR_AMCL)
    sim.run_for(1.0)
    assert sim.readings.lidar is not None
    stamp = sim.readings.lidar.stamp_s
    sim.fail_sensor("lidar")
    sim.run_for(1.0)
    assert sim.readings.lidar.stamp_s == stamp, "a failed lidar publishes nothing new"
    with pytest.raises(ValueError, match="unknown sensor 'sonar'"):
        sim.fail_sensor("sonar")


def test_battery_drain_matches_the_power_model_within_1_percent() -> None:
    figures = load_power_figures()
    world = corridor()
    components = {"kinect", "laserscan_nodelet", "amcl"}
    sim = Simulation(world, Pose(0.0, 0.0, 0.0), seed=3)
    sim.set_enabled(components)
    sim.run_for(600.0)  # standing still for ten minutes
    standing = figures.draw_mwh_per_h(components, 0.0) * 600 / 3600
    assert sim.battery.consumed_mwh == pytest.approx(standing, rel=0.01)
    # and driving at 0.35 m/s (the half-speed class) for 40 s
    sim = Simulation(world, Pose(0.0, 0.0, 0.0), seed=3)
    sim.set_enabled(components)
    sim.command(0.35, 0.0)
    sim.run_for(2.0)  # reach speed
    before = sim.battery.consumed_mwh
    sim.run_for(40.0)
    moving = figures.draw_mwh_per_h(components, 0.35) * 40 / 3600
    assert sim.battery.consumed_mwh - before == pytest.approx(moving, rel=0.01)
    assert sim.battery.charge_mwh == pytest.approx(figures.battery_capacity_mwh - sim.battery.consumed_mwh)


def test_an_empty_battery_stops_the_motors() -> None:
    sim = Simulation(corridor(), Pose(0.0, 0.0, 0.0))
    sim.set_enabled({"lidar"})
    sim.set_battery(0.5)
    sim.command(0.35, 0.0)
    sim.run_for(10.0)
    assert sim.battery.empty
    assert sim.robot.speed < 0.01
    with pytest.raises(ValueError, match="battery charge must be within"):
        sim.set_battery(-1.0)


def test_odometry_drifts_from_the_true_pose() -> None:
    sim = Simulation(corridor(), Pose(0.0, 0.0, 0.0), seed=5)
    sim.command(0.5, 0.0)
    sim.run_for(20.0)
    true, odom = sim.robot.pose, sim.robot.odometry().pose
    drift = math.hypot(true.x - odom.x, true.y - odom.y)
    assert 0.0 < drift < 0.5


def test_acceleration_is_limited() -> None:
    sim = Simulation(corridor(), Pose(0.0, 0.0, 0.0))
    sim.command(0.68, 0.0)
    sim.step()
    # the setpoint ramps within the limit; the ground speed is off by the wheels' radius error
    limit = sim.params.robot.max_linear_accel * sim.params.dt_s * sim.robot.ground_speed_scale
    assert sim.robot.speed <= limit + 1e-6


def test_boxes_can_be_placed_and_removed_at_run_time() -> None:
    sim = Simulation(corridor(), Pose(0.0, 0.0, 0.0))
    sim.set_enabled({"kinect"})
    sim.place_obstacle("new", 2.0, 0.0)
    sim.run_for(0.2)
    ahead = len(sim.params.kinect.beams * [0]) // 2  # the beam along the heading
    assert sim.readings.kinect is not None and sim.readings.kinect.ranges[ahead] < 2.0
    sim.remove_obstacle("new")
    sim.run_for(0.2)
    assert sim.readings.kinect.ranges[ahead] == sim.params.kinect.range_max
    with pytest.raises(KeyError, match="unknown obstacle 'new'"):
        sim.remove_obstacle("new")


def test_same_seed_same_trajectory_different_seed_different() -> None:
    world = corridor(BOXED)
    first = traverse(world, ["a", "b"], KINECT_AMCL, 0.35, seed=7)
    second = traverse(world, ["a", "b"], KINECT_AMCL, 0.35, seed=7)
    other = traverse(world, ["a", "b"], KINECT_AMCL, 0.35, seed=8)
    assert first.trajectory == second.trajectory
    assert first.collisions == second.collisions
    assert first.energy_mwh == second.energy_mwh
    assert first.trajectory != other.trajectory


def test_a_path_through_the_building(building: WorldMap) -> None:
    result = traverse(building, ["w28", "w8", "w11", "w12"], frozenset({"lidar", "mrpt"}), 0.68, seed=0)
    assert result.succeeded
    end = building.waypoints["w12"].position
    assert math.hypot(result.final_pose.x - end.x, result.final_pose.y - end.y) < 0.5
    distance = 3.5 + 7 + 10
    assert distance / 0.68 < result.time_s < 3 * distance / 0.68


def test_markers_are_generated_along_walls_when_a_map_has_none() -> None:
    world = corridor()
    bare = parse_map({**{k: v for k, v in _as_dict(world).items()}, "markers": []}, "bare")
    sim = Simulation(bare, Pose(0.0, 0.0, 0.0))
    assert len(sim.world.markers) >= 20
    yaws = np.array([m.yaw_rad for m in sim.world.markers])
    assert np.isfinite(yaws).all()


def _as_dict(world: WorldMap) -> dict[str, Any]:
    return {
        "format": "coadapt-map", "version": 1, "name": world.name,
        "waypoints": [{"id": w.id, "x": w.position.x, "y": w.position.y} for w in world.waypoints.values()],
        "edges": [{"from": e.a, "to": e.b} for e in world.edges],
        "walls": [{"x1": w.start.x, "y1": w.start.y, "x2": w.end.x, "y2": w.end.y} for w in world.walls],
    }


def test_rendering_writes_a_png(tmp_path: Path, building: WorldMap) -> None:
    from robot_sim.rendering import render_png
    sim = Simulation(building, Pose(6.0, 6.0, 0.0))
    out = render_png(sim.world, tmp_path / "map.png", [[Pose(6, 6, 0), Pose(12, 6, 0)]])
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_cp3_world_has_its_walls_and_obstacles(cp3_map_path: Path) -> None:
    world = load_map(cp3_map_path)
    sim = Simulation(world, Pose(0.0, 0.0, 0.0))
    assert len(sim.world.wall_starts) == 132
    assert len(sim.world.obstacles) == 11
    assert len(sim.world.markers) > 100  # generated every ~2 m along the walls


def test_a_restored_sensor_resumes_its_rate_without_a_burst() -> None:
    sim = Simulation(corridor(), Pose(0.0, 0.0, 0.0))
    sim.set_enabled({"lidar"})
    sim.run_for(1.0)
    sim.fail_sensor("lidar")
    sim.run_for(10.0)
    sim.restore_sensor("lidar")
    stamps = set()
    for _ in range(round(2.0 / sim.params.dt_s)):
        sim.step()
        assert sim.readings.lidar is not None
        stamps.add(sim.readings.lidar.stamp_s)
    assert len(stamps) == round(2.0 * sim.params.lidar.rate_hz)
