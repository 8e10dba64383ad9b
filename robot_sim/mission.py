"""Headless traversal: drive the simulated robot along a path in one configuration and report
what happened. This is the ground truth the planner's edge statistics can be learned from."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass

from robot_sim.navigation import NavigationStatus
from robot_sim.observations import Collision, Pose
from robot_sim.params import SimParams
from robot_sim.simulation import Simulation
from robot_sim.software import RobotSoftware
from world_description.model import WorldMap

LOST_GRACE_S = 5.0  # navigation stopped on a lost estimate this long: the traversal failed
TRAJECTORY_PERIOD_S = 0.5


@dataclass(frozen=True)
class TraversalResult:
    seed: int
    outcome: str  # "success" | "lost" | "aborted" | "timeout" | "battery"
    time_s: float
    energy_mwh: float
    collisions: tuple[Collision, ...]
    trajectory: tuple[Pose, ...]
    final_pose: Pose

    @property
    def harmful_collisions(self) -> int:
        return sum(c.harmful for c in self.collisions)

    @property
    def succeeded(self) -> bool:
        return self.outcome == "success"


def lights_on_edges(world_map: WorldMap, edges: Iterable[tuple[str, str]]) -> set[str]:
    """The lights that light these edges: switching them off makes the edges dark."""
    lights: set[str] = set()
    for a, b in edges:
        lights.update(light.id for light in world_map.lights_near(world_map.edge(a, b)))
    return lights


def start_pose(world_map: WorldMap, path: list[str]) -> Pose:
    here, there = world_map.waypoints[path[0]].position, world_map.waypoints[path[1]].position
    return Pose(here.x, here.y, math.atan2(there.y - here.y, there.x - here.x))


def path_length(world_map: WorldMap, path: list[str]) -> float:
    return sum(world_map.edge(a, b).distance_m for a, b in itertools.pairwise(path))


@dataclass(frozen=True)
class Leg:
    """Part of a mission run in one configuration; `pause_s` of standing still first (the time
    the reconfiguration into it takes). Consecutive legs share their joining waypoint."""

    path: tuple[str, ...]
    components: frozenset[str]
    speed_mps: float
    pause_s: float = 0.0


def traverse(world_map: WorldMap, path: list[str], components: frozenset[str], speed_mps: float, seed: int,
             lights_off: Iterable[str] = (), time_limit_s: float | None = None, battery_mwh: float | None = None,
             params: SimParams | None = None) -> TraversalResult:
    """One trial: start at path[0] facing path[1], follow the path, stop at the end or on failure."""
    return run_mission(world_map, [Leg(tuple(path), components, speed_mps)], seed, lights_off=lights_off,
                       time_limit_s=time_limit_s, battery_mwh=battery_mwh, params=params)


def run_mission(world_map: WorldMap, legs: list[Leg], seed: int, lights_off: Iterable[str] = (),
                failed_sensors: Iterable[str] = (), obstacles: Iterable[tuple[str, float, float]] = (),
                time_limit_s: float | None = None, battery_mwh: float | None = None,
                params: SimParams | None = None) -> TraversalResult:
    """Drive leg after leg, reconfiguring between them; the world perturbed from the start."""
    if not legs or any(len(leg.path) < 1 for leg in legs) or len(legs[0].path) < 2:
        raise ValueError("a mission needs at least one leg of two waypoints")
    full_path = list(legs[0].path) + [w for leg in legs[1:] for w in leg.path[1:]]
    sim = Simulation(world_map, start_pose(world_map, full_path), params=params, seed=seed,
                     battery_mwh=battery_mwh)
    for light in lights_off:
        sim.switch_light(light, False)
    for sensor in failed_sensors:
        sim.fail_sensor(sensor)
    for name, x, y in obstacles:
        sim.place_obstacle(name, x, y)
    software = RobotSoftware(sim, legs[0].components, legs[0].speed_mps, seed)
    if time_limit_s is None:
        slowest = min(leg.speed_mps for leg in legs)
        time_limit_s = 3.0 * path_length(world_map, full_path) / slowest + 60.0 + sum(leg.pause_s for leg in legs)
    trajectory = [sim.robot.pose]
    outcome = "success"
    for i, leg in enumerate(legs):
        if i:
            software.reconfigure(leg.components, leg.speed_mps)
        sim.command(0.0, 0.0)
        sim.run_for(leg.pause_s)
        if len(leg.path) < 2:
            continue
        software.navigation.follow(
            [(w, world_map.waypoints[w].position.x, world_map.waypoints[w].position.y) for w in leg.path[1:]],
            leg.speed_mps)
        outcome = _drive(sim, software, time_limit_s, trajectory)
        if outcome != "success":
            break
    trajectory.append(sim.robot.pose)
    return TraversalResult(seed, outcome, sim.time_s, sim.battery.consumed_mwh, tuple(sim.collisions),
                           tuple(trajectory), sim.robot.pose)


def _drive(sim: Simulation, software: RobotSoftware, limit_s: float, trajectory: list[Pose]) -> str:
    """Follow the navigation's waypoints until it arrives or the mission fails."""
    next_sample = sim.time_s + TRAJECTORY_PERIOD_S
    lost_since: float | None = None
    while sim.time_s < limit_s:
        status = software.tick()
        if status is NavigationStatus.ARRIVED:
            return "success"
        if status is NavigationStatus.ABORTED:
            return "aborted"
        if status is NavigationStatus.LOST:
            lost_since = sim.time_s if lost_since is None else lost_since
            if sim.time_s - lost_since >= LOST_GRACE_S:
                return "lost"
        else:
            lost_since = None
        if sim.battery.empty:
            return "battery"
        sim.step()
        if sim.time_s >= next_sample:
            trajectory.append(sim.robot.pose)
            next_sample += TRAJECTORY_PERIOD_S
    return "timeout"


def obstacle_on_edge(world_map: WorldMap, a: str, b: str) -> tuple[float, float]:
    """Where a box dropped on edge a-b lands: the middle of the corridor."""
    p, q = world_map.waypoints[a].position, world_map.waypoints[b].position
    return (p.x + q.x) / 2, (p.y + q.y) / 2
