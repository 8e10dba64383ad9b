"""The robot's software components as pure models, wired the way the ROS graph wires them:

lidar -> /scan; kinect -> depth -> laserscan_nodelet -> /scan; camera -> marker_recognizer ->
/markers; amcl | mrpt <- /scan + odometry; aruco <- /markers + odometry; navigation <- pose.

A component that is not enabled passes nothing on, so a configuration missing a link (no
scan for amcl, no markers for aruco) leaves localization to dead-reckon until it is lost.
The localization runs as its node runs it (robot_sim.localization_runner).
"""

from __future__ import annotations

import numpy as np

from robot_sim.frames import wrap_angle
from robot_sim.localization_runner import (
    LOCALIZATIONS,
    START_SPREAD_M,
    START_SPREAD_RAD,
    LocalizationRunner,
    make_localizer,
)
from robot_sim.navigation import NavigationStatus, WaypointFollower
from robot_sim.observations import LaserScan, MarkerObservation, Pose
from robot_sim.pose_fix import PoseFix
from robot_sim.simulation import Simulation

__all__ = ["LOCALIZATIONS", "RobotSoftware"]


class RobotSoftware:
    def __init__(self, sim: Simulation, components: frozenset[str], speed_mps: float, seed: int = 0) -> None:
        self.sim = sim
        self.navigation = WaypointFollower()
        self._rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
        self.status = NavigationStatus.IDLE
        self._bumps_seen_s = sim.bumped_at_s  # the bumper events navigation has been told of
        self.components: frozenset[str] = frozenset()
        self.runner: LocalizationRunner | None = None
        self._last_fix: PoseFix | None = None  # of the localization that ran last
        self.reconfigure(components, speed_mps, self.initial_pose_guess())

    def reconfigure(self, components: frozenset[str], speed_mps: float, pose: Pose | None = None) -> None:
        """Run another configuration. A newly started localization is initialised where the
        robot believes it is (`pose`, or its current estimate), as a manager would tell it; one
        that keeps running goes on undisturbed."""
        odom = self.sim.robot.odometry().pose
        if self.runner is not None and self.runner.fix is not None:
            self._last_fix = self.runner.fix
        if pose is None:
            pose = self._last_fix.now(odom) if self._last_fix is not None else self.sim.robot.pose
        kept = (self.components & LOCALIZATIONS) == (components & LOCALIZATIONS)
        self.components = components
        self.navigation.speed_mps = speed_mps
        self.sim.set_enabled(components)
        if kept and self.runner is not None:
            return
        running = sorted(components & LOCALIZATIONS)
        if not running:
            self.runner = None
            return
        self.runner = LocalizationRunner(make_localizer(running[0], self.sim.world.map, self._rng,
                                                        markers=self.sim.world.markers))
        self.runner.start(pose, odom, self.sim.time_s)

    def initial_pose_guess(self) -> Pose:
        """Where the robot is told it starts: its true pose with the error the initial pose's
        covariance stands for (as an operator's or a harness's initial pose has), so that the
        localization must converge before the robot drives where it believes it does."""
        true = self.sim.robot.pose
        dx, dy, dtheta = self._rng.standard_normal(3)
        return Pose(true.x + START_SPREAD_M * dx, true.y + START_SPREAD_M * dy,
                    wrap_angle(true.theta + START_SPREAD_RAD * dtheta))

    def scan(self) -> LaserScan | None:
        """What /scan carries now, given which components run."""
        readings = self.sim.readings
        if "lidar" in self.components and self.sim.sensor_working("lidar"):
            return readings.lidar
        if {"kinect", "laserscan_nodelet"} <= self.components and self.sim.sensor_working("kinect"):
            return readings.kinect
        return None

    def markers(self) -> MarkerObservation | None:
        if {"camera", "marker_recognizer"} <= self.components and self.sim.sensor_working("camera"):
            return self.sim.readings.markers
        return None

    def tick(self) -> NavigationStatus:
        """Run localization (at its rate) and navigation for the current simulation step."""
        odom = self.sim.robot.odometry().pose
        scan = self.scan()
        pose: Pose | None = None
        if self.runner is not None:
            self.runner.tick(self.sim.time_s, odom, scan=scan, markers=self.markers())
            if self.runner.estimate is not None and not self.runner.estimate.lost:
                pose = self.runner.pose(odom)
        bumped = self.sim.bumped_at_s > self._bumps_seen_s
        self._bumps_seen_s = max(self._bumps_seen_s, self.sim.bumped_at_s)
        v, omega, self.status = self.navigation.control(pose, scan, self.sim.time_s, bumped)
        self.sim.command(v, omega)
        return self.status
