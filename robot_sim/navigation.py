"""Waypoint following: the navigation component, driving on the *estimated* pose.

It heads for each waypoint in turn at the configured speed, turning on the spot when the
heading error is large. Obstacles its active scan can see make it slow down and steer round
them (a small vector-field-histogram: among headings near the goal bearing, the nearest one
that is free far enough); obstacles the scan cannot see (low boxes for a lidar) it drives into.

A bump (the bumper closing) stops the robot as it stops move_base: the bumper's mark in the
costmap puts the robot's own footprint in collision, the local planner finds no trajectory, and
move_base runs a recovery (a clearing rotation on the spot). A lidar robot's laser then clears
the mark again (its beams pass over the low box), so nothing steers it away from an unseen box:
it drives on, bumps again if it is still in the way, and once its recoveries are spent without
progress (0.2 m) it gives the goal up: ABORTED. The same happens when the robot makes no
progress for 10 s while it drives believing the way is free (move_base's oscillation watchdog;
turtlebot's figures); manoeuvring round what its scan sees is not being stuck.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from robot_sim.frames import wrap_angle
from robot_sim.observations import LaserScan, Pose


class NavigationStatus(Enum):
    DRIVING = "driving"
    ARRIVED = "arrived"
    LOST = "lost"  # localization lost: stop rather than drive blind
    IDLE = "idle"
    ABORTED = "aborted"  # no progress through every recovery: the goal is given up


@dataclass(frozen=True)
class NavigationParams:
    goal_tolerance_m: float = 0.3
    turn_in_place_rad: float = 0.6
    heading_gain: float = 2.0
    stop_distance_m: float = 0.45
    slow_distance_m: float = 1.2
    creep_speed_mps: float = 0.08
    lane_half_width_m: float = 0.32  # robot radius 0.18 m plus a margin
    blocked_patience_s: float = 2.0  # blocked this long: back up (move_base's recovery, simplified)
    back_up_s: float = 1.5
    back_up_speed_mps: float = 0.1
    candidate_span_rad: float = math.radians(50.0)
    candidates: int = 11
    oscillation_timeout_s: float = 10.0  # move_base: no progress this long starts a recovery
    oscillation_distance_m: float = 0.2  # ... progress being a move of this much
    recovery_turn_rad: float = 2 * math.pi  # rotate_recovery: a full turn on the spot
    recovery_turn_speed: float = 1.0
    max_recoveries: int = 2  # conservative and aggressive reset, each with its rotation


class WaypointFollower:
    def __init__(self, params: NavigationParams | None = None) -> None:
        self.params = params or NavigationParams()
        self.speed_mps = 0.35
        self.path: list[tuple[str, float, float]] = []
        self.index = 0
        self._blocked_since: float | None = None
        self._backing_until = -1.0
        self._turn_sign = 0.0  # while blocked, keep turning the way it started (no dithering)
        self._progress: tuple[float, float, float] | None = None  # (x, y, time) last progress
        self._recovering_until = -1.0
        self.recoveries = 0

    def follow(self, path: list[tuple[str, float, float]], speed_mps: float) -> None:
        """Drive through (name, x, y) waypoints in order at `speed_mps`."""
        self.path, self.index, self.speed_mps = list(path), 0, speed_mps
        self._progress, self._recovering_until, self.recoveries = None, -1.0, 0

    def _watchdog(self, estimate: Pose, now_s: float, bumped: bool) -> NavigationStatus | None:
        """move_base's recoveries: ABORTED once every recovery passed without progress,
        DRIVING while a recovery rotation runs, None otherwise. A bump starts a recovery at
        once; so does no progress for `oscillation_timeout_s`."""
        p = self.params
        if now_s < self._recovering_until:
            return NavigationStatus.DRIVING
        if bumped:
            return self._recover(estimate, now_s)
        if self._progress is None or math.hypot(estimate.x - self._progress[0],
                                                 estimate.y - self._progress[1]) >= p.oscillation_distance_m:
            if self._progress is not None:
                self.recoveries = 0
            self._progress = (estimate.x, estimate.y, now_s)
            return None
        if now_s - self._progress[2] < p.oscillation_timeout_s:
            return None
        return self._recover(estimate, now_s)

    def _recover(self, estimate: Pose, now_s: float) -> NavigationStatus:
        p = self.params
        if self.recoveries >= p.max_recoveries:
            return NavigationStatus.ABORTED
        self.recoveries += 1
        self._recovering_until = now_s + p.recovery_turn_rad / p.recovery_turn_speed
        if self._progress is None:
            self._progress = (estimate.x, estimate.y, self._recovering_until)
        else:
            self._progress = (self._progress[0], self._progress[1], self._recovering_until)
        return NavigationStatus.DRIVING

    def control(self, estimate: Pose | None, scan: LaserScan | None,
                now_s: float = 0.0, bumped: bool = False) -> tuple[float, float, NavigationStatus]:
        """(v, omega) toward the next waypoint, and the navigation status. `now_s` times the
        recoveries: blocked by what the scan sees for `blocked_patience_s`, the robot backs up
        for `back_up_s`; `bumped` (the bumper closed since the last call) starts a move_base
        recovery."""
        if self.index >= len(self.path):
            return 0.0, 0.0, NavigationStatus.ARRIVED if self.path else NavigationStatus.IDLE
        if estimate is None:
            return 0.0, 0.0, NavigationStatus.LOST
        p = self.params
        watchdog = self._watchdog(estimate, now_s, bumped)
        if watchdog is NavigationStatus.ABORTED:
            return 0.0, 0.0, watchdog
        if watchdog is NavigationStatus.DRIVING:
            return 0.0, p.recovery_turn_speed, watchdog
        _, gx, gy = self.path[self.index]
        distance = math.hypot(gx - estimate.x, gy - estimate.y)
        if distance <= p.goal_tolerance_m:
            self.index += 1
            return self.control(estimate, scan, now_s)
        if now_s < self._backing_until:
            self._progress = (estimate.x, estimate.y, now_s)  # manoeuvring round what it sees
            return -p.back_up_speed_mps, 0.0, NavigationStatus.DRIVING
        bearing = wrap_angle(math.atan2(gy - estimate.y, gx - estimate.x) - estimate.theta)
        v = self.speed_mps
        if scan is not None:
            bearing, free = self._steer(bearing, scan, distance)
            if free < p.stop_distance_m:
                self._progress = (estimate.x, estimate.y, now_s)  # manoeuvring round what it sees
                if self._blocked_since is None:
                    self._blocked_since = now_s
                elif now_s - self._blocked_since >= p.blocked_patience_s:
                    self._blocked_since, self._backing_until = None, now_s + p.back_up_s
                    return -p.back_up_speed_mps, 0.0, NavigationStatus.DRIVING
                # blocked every way it looked: turn on the spot toward the freest heading, and
                # keep turning that way until a lane opens
                if not self._turn_sign:
                    self._turn_sign = math.copysign(1.0, bearing) if abs(bearing) > 0.05 else 1.0
                return 0.0, self._turn_sign * max(0.6, p.heading_gain * abs(bearing)), NavigationStatus.DRIVING
            self._blocked_since, self._turn_sign = None, 0.0
            if free < p.slow_distance_m:
                fraction = (free - p.stop_distance_m) / (p.slow_distance_m - p.stop_distance_m)
                v = max(p.creep_speed_mps, self.speed_mps * fraction)
        if abs(bearing) > p.turn_in_place_rad:
            return 0.0, math.copysign(1.0, bearing), NavigationStatus.DRIVING
        return min(v, self.speed_mps), p.heading_gain * bearing, NavigationStatus.DRIVING

    def _steer(self, bearing: float, scan: LaserScan, distance: float) -> tuple[float, float]:
        """The heading nearest the goal bearing whose lane (the robot's width plus a margin)
        is free far enough, and how far it is free."""
        p = self.params
        seen = scan.ranges < scan.range_max
        angles, ranges = scan.angles()[seen], scan.ranges[seen]
        xs, ys = ranges * np.cos(angles), ranges * np.sin(angles)
        need = min(p.slow_distance_m, distance)
        offsets = np.linspace(-p.candidate_span_rad, p.candidate_span_rad, p.candidates)
        best: tuple[float, float] | None = None  # (heading, free)
        for offset in sorted(offsets, key=abs):
            heading = bearing + float(offset)
            if abs(wrap_angle(heading)) > scan.angle_increment * (len(scan.ranges) - 1) / 2 + 1e-9:
                continue  # outside the scanner's view: no information there
            forward = xs * math.cos(heading) + ys * math.sin(heading)
            lateral = -xs * math.sin(heading) + ys * math.cos(heading)
            in_lane = (np.abs(lateral) < p.lane_half_width_m) & (forward > 0.0)
            free = float(forward[in_lane].min()) if in_lane.any() else math.inf
            if free >= need:
                return heading, free
            if best is None or free > best[1]:
                best = (heading, free)
        if best is None:
            return bearing, math.inf
        return best
