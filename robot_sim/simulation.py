"""The simulated robot in its building, stepped at a fixed rate, seeded and deterministic.

Physics, sensing and power are stepped here; the robot's software (localization, navigation)
lives apart and only sees what the sensors publish, as on the real robot. Perturbations
(lights, sensor failures, boxes, battery) are plain method calls; the ROS node maps its
perturbation interface onto them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pymunk

from robot_sim.observations import Collision, LaserScan, MarkerObservation, Pose
from robot_sim.params import SimParams
from robot_sim.power import Battery
from robot_sim.robot import DiffDriveRobot
from robot_sim.sensors import detect_markers, scan
from robot_sim.world import OBSTACLE, ROBOT, WALL, SimWorld
from world_description.model import WorldMap
from world_description.power import PowerFigures, load_power_figures

SENSORS = ("lidar", "kinect", "camera", "headlamp")


@dataclass
class SensorReadings:
    """The latest output of each sensor; each is None until it has produced one."""

    lidar: LaserScan | None = None
    kinect: LaserScan | None = None
    markers: MarkerObservation | None = None
    next_due: dict[str, float] = field(default_factory=dict)


class Simulation:
    def __init__(self, world_map: WorldMap, start: Pose, params: SimParams | None = None, seed: int = 0,
                 power: PowerFigures | None = None, battery_mwh: float | None = None) -> None:
        self.params = params or SimParams()
        seeds = np.random.SeedSequence(seed).spawn(4)
        self._rng_odometry, self._rng_lidar, self._rng_kinect, self._rng_camera = (
            np.random.default_rng(s) for s in seeds)
        self.world = SimWorld(world_map, self.params)
        self.robot = DiffDriveRobot(self.world.space, self.params.robot, start, self._rng_odometry)
        self.battery = Battery(power or load_power_figures(), battery_mwh)
        # Time is counted in whole nanoseconds: a float sum of dt drifts, and the ROS stamps
        # made from it went back a second at some whole seconds.
        self.dt_ns = round(self.params.dt_s * 1e9)
        if self.dt_ns <= 0:
            raise ValueError(f"dt_s: the physics step must be at least 1 ns, got {self.params.dt_s!r}")
        self.time_ns = 0
        self.enabled: set[str] = set()
        self.failed: set[str] = set()
        self.collisions: list[Collision] = []
        self.bumped_at_s = -1.0  # when the bumper last closed on a box
        self.readings = SensorReadings()
        self._shape_names = {id(o.shape): o.id for o in self.world.obstacles.values()}
        for other in (WALL, OBSTACLE):
            self.world.space.on_collision(ROBOT, other, begin=self._on_contact)

    @property
    def time_s(self) -> float:
        """Simulated time in seconds (exactly time_ns / 1e9, rounded to the nearest float)."""
        return self.time_ns / 1e9

    # ---- what runs -------------------------------------------------------------------------

    @property
    def components(self) -> tuple[str, ...]:
        """The robot's components: the ones its power figures name."""
        return tuple(self.battery.figures.components_mwh_per_h)

    def set_enabled(self, components: set[str] | frozenset[str]) -> None:
        """The components that are running (powered sensors and software alike)."""
        unknown = sorted(set(components) - set(self.components))
        if unknown:
            raise ValueError(f"unknown component {', '.join(map(repr, unknown))} (known: {', '.join(self.components)})")
        self.enabled = set(components)

    def sensor_working(self, sensor: str) -> bool:
        return sensor in self.enabled and sensor not in self.failed

    @property
    def headlamp_on(self) -> bool:
        return self.sensor_working("headlamp")

    # ---- perturbations ---------------------------------------------------------------------

    def fail_sensor(self, sensor: str) -> None:
        if sensor not in SENSORS:
            raise ValueError(f"unknown sensor {sensor!r} (known: {', '.join(SENSORS)})")
        self.failed.add(sensor)

    def restore_sensor(self, sensor: str) -> None:
        if sensor not in SENSORS:
            raise ValueError(f"unknown sensor {sensor!r} (known: {', '.join(SENSORS)})")
        self.failed.discard(sensor)

    def switch_light(self, light_id: str, on: bool) -> None:
        self.world.lighting.switch(light_id, on)

    def place_obstacle(self, obstacle_id: str, x: float, y: float, size_m: float = 0.4) -> None:
        self.world.place_obstacle(obstacle_id, x, y, size_m)
        self._shape_names[id(self.world.obstacles[obstacle_id].shape)] = obstacle_id

    def remove_obstacle(self, obstacle_id: str) -> None:
        shape = self.world.obstacles[obstacle_id].shape if obstacle_id in self.world.obstacles else None
        self.world.remove_obstacle(obstacle_id)
        self._shape_names.pop(id(shape), None)

    def set_battery(self, charge_mwh: float) -> None:
        self.battery.set_charge(charge_mwh)
        self.robot.motors_on = not self.battery.empty

    # ---- stepping --------------------------------------------------------------------------

    def command(self, v: float, omega: float) -> None:
        self.robot.command(v, omega)

    def step(self) -> None:
        """Advance one physics step, then let every sensor that is due produce a reading."""
        p = self.params
        self.robot.before_step(p.dt_s)
        sub = p.dt_s / p.substeps
        for _ in range(p.substeps):
            self.world.space.step(sub)
        self.time_ns += self.dt_ns
        self.robot.after_step(p.dt_s, self.time_s)
        self.battery.drain(self.enabled, self.robot.speed, p.dt_s)
        if self.battery.empty:
            self.robot.motors_on = False
        self._sense()

    def run_for(self, seconds: float) -> None:
        for _ in range(round(seconds / self.params.dt_s)):
            self.step()

    def _due(self, sensor: str, rate_hz: float) -> bool:
        """Whether the sensor samples this step. Its schedule keeps its rate; one that has
        fallen behind (it was off, failed, or just switched on) starts again from now rather
        than catching up with a burst of readings."""
        period = 1.0 / rate_hz
        due = self.readings.next_due.get(sensor)
        if due is not None and self.time_s + 1e-9 < due:
            return False
        following = due + period if due is not None else self.time_s + period
        if following <= self.time_s + 1e-9:
            following = self.time_s + period
        self.readings.next_due[sensor] = following
        return True

    def _sense(self) -> None:
        p, pose, r = self.params, self.robot.pose, self.readings
        if self.sensor_working("lidar") and self._due("lidar", p.lidar.rate_hz):
            r.lidar = scan(self.world, pose, p.lidar, self.time_s, self._rng_lidar)
        if self.sensor_working("kinect") and self._due("kinect", p.kinect.rate_hz):
            r.kinect = scan(self.world, pose, p.kinect, self.time_s, self._rng_kinect)
        if self.sensor_working("camera") and self._due("camera", p.camera.rate_hz):
            r.markers = detect_markers(self.world, pose, p.camera, self.headlamp_on, self.time_s, self._rng_camera)

    def _on_contact(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        other = arbiter.shapes[1] if arbiter.shapes[0] is self.robot.shape else arbiter.shapes[0]
        what = self._shape_names.get(id(other), "wall")
        point = arbiter.contact_point_set.points[0].point_a if arbiter.contact_point_set.points else \
            self.robot.body.position
        # impact speed: the robot's velocity into the contact normal, before it is resolved
        # (grazing a wall or a box's corner is not a crash; driving into a box is)
        v = self.robot.body.velocity
        impact = abs(v.x * arbiter.normal.x + v.y * arbiter.normal.y)
        if what != "wall":
            self.bumped_at_s = self.time_s  # the bumper closed on a box: navigation is told
        self.collisions.append(Collision(self.time_s, impact, what, float(point.x), float(point.y)))
