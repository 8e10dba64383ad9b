"""One navigation goal, "drive to this point of the map", from acceptance to its outcome.

The navigation node runs one of these per GoToWaypoint goal: at every control tick it gives the
pose it believes (or None when it has no usable one) and the latest scan, and gets the velocity
to command and, once the goal is over, its outcome:

- arrived: within the follower's goal tolerance (and facing the requested heading, if any);
- lost: no usable pose for `lost_after_s` (the robot stands still meanwhile);
- blocked: no progress (`progress_m` closer than ever before) for `blocked_after_s`;
- timeout: longer than `timeout_factor` × distance / speed + `timeout_margin_s` (the limit the
  headless traversal uses), counted from the first pose;
- canceled and rejected are decided by the node (a cancel or a newer goal; a bad target).

Pure: no ROS; times are simulation seconds. `EstimateTracker` keeps the pose navigation
drives on: the latest good estimate carried forward by odometry, until it grows stale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from robot_sim.frames import wrap_angle
from robot_sim.navigation import NavigationParams, NavigationStatus, WaypointFollower
from robot_sim.observations import LaserScan, Pose
from robot_sim.pose_fix import PoseFix

MAX_SPEED_MPS = 1.0


class GoalOutcome(Enum):
    ARRIVED = "arrived"
    LOST = "lost"
    BLOCKED = "blocked"
    TIMEOUT = "timeout"
    CANCELED = "canceled"
    REJECTED = "rejected"


@dataclass(frozen=True)
class GoalLimits:
    lost_after_s: float = 5.0
    # ...and at least this much wall time: at a high real-time factor 5 s of simulated time pass
    # in a fraction of a second, and a middleware delay (a loaded machine) is not a lost robot
    lost_after_wall_s: float = 2.0
    blocked_after_s: float = 60.0
    progress_m: float = 0.25
    timeout_factor: float = 3.0
    timeout_margin_s: float = 60.0
    heading_tolerance_rad: float = 0.1
    max_turn_rad_s: float = 1.0


@dataclass(frozen=True)
class GoalStep:
    v: float
    omega: float
    outcome: GoalOutcome | None  # None while the goal runs
    distance_left_m: float  # NaN until the first pose
    status: str  # "driving", "turning", "waiting for a pose", or the outcome's value


def speed_problem(speed: object) -> str | None:
    """Why `speed` is no speed to drive at (one line), or None."""
    if isinstance(speed, bool) or not isinstance(speed, int | float):
        return f"speed: must be a number of m/s, got {speed!r}"
    if not (math.isfinite(speed) and 0.0 < speed <= MAX_SPEED_MPS):
        return f"speed: must be > 0 and <= {MAX_SPEED_MPS:g} m/s, got {speed!r}"
    return None


def target_problem(x: float, y: float, heading: float) -> str | None:
    """Why a goal's target is unusable, or None; a NaN heading means "any heading"."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return f"target ({x}, {y}) is not a point of the map"
    if math.isinf(heading):
        return f"heading {heading} is not an angle (NaN means any heading)"
    return None


class WaypointGoal:
    def __init__(self, waypoint: str, x: float, y: float, heading: float, speed_mps: float, now_s: float,
                 limits: GoalLimits | None = None, params: NavigationParams | None = None) -> None:
        problem = target_problem(x, y, heading) or speed_problem(speed_mps)
        if problem is not None:
            raise ValueError(problem)
        self.waypoint, self.x, self.y = waypoint, x, y
        self.heading: float | None = None if math.isnan(heading) else wrap_angle(heading)
        self.limits = limits or GoalLimits()
        self.follower = WaypointFollower(params)
        self.follower.follow([(waypoint, x, y)], speed_mps)
        self.outcome: GoalOutcome | None = None
        self.distance_left_m = math.nan
        self._last_pose_s = now_s
        self._last_pose_wall_s: float | None = None
        self._best_m = math.inf
        self._progress_s = now_s
        self._deadline_s: float | None = None

    @property
    def speed_mps(self) -> float:
        return self.follower.speed_mps

    def set_speed(self, speed_mps: float, now_s: float) -> None:
        """Drive on at another speed; the time allowed grows if the remaining distance needs it."""
        problem = speed_problem(speed_mps)
        if problem is not None:
            raise ValueError(problem)
        self.follower.speed_mps = speed_mps
        if self._deadline_s is not None and math.isfinite(self.distance_left_m):
            self._deadline_s = max(self._deadline_s, self._allowed_until(now_s, self.distance_left_m))

    def finish(self, outcome: GoalOutcome) -> GoalStep:
        """End the goal (the node's decision: canceled, or an outcome seen here)."""
        if self.outcome is None:
            self.outcome = outcome
        return self._stopped()

    def step(self, now_s: float, pose: Pose | None, scan: LaserScan | None, wall_s: float | None = None) -> GoalStep:
        """The command for this tick; the goal's outcome once it is over. `wall_s` (a monotonic
        wall clock) sets a floor under the lost timeout; without it (headless) sim time alone."""
        if self.outcome is not None:
            return self._stopped()
        lim = self.limits
        if self._last_pose_wall_s is None:
            self._last_pose_wall_s = wall_s
        if pose is None:
            waited_wall = math.inf if wall_s is None or self._last_pose_wall_s is None \
                else wall_s - self._last_pose_wall_s
            if now_s - self._last_pose_s >= lim.lost_after_s and waited_wall >= lim.lost_after_wall_s:
                return self.finish(GoalOutcome.LOST)
            return GoalStep(0.0, 0.0, None, self.distance_left_m, "waiting for a pose")
        self._last_pose_s, self._last_pose_wall_s = now_s, wall_s
        distance = math.hypot(self.x - pose.x, self.y - pose.y)
        self.distance_left_m = distance
        if self._deadline_s is None:
            self._deadline_s = self._allowed_until(now_s, distance)
        if distance < self._best_m - lim.progress_m:
            self._best_m, self._progress_s = distance, now_s
        v, omega, status = self.follower.control(pose, scan, now_s)
        if status is NavigationStatus.ARRIVED:
            if self.heading is None:
                return self.finish(GoalOutcome.ARRIVED)
            error = wrap_angle(self.heading - pose.theta)
            if abs(error) <= lim.heading_tolerance_rad:
                return self.finish(GoalOutcome.ARRIVED)
            self._progress_s = now_s  # turning on the spot is progress
            gain = self.follower.params.heading_gain
            omega = max(-lim.max_turn_rad_s, min(lim.max_turn_rad_s, gain * error))
            return GoalStep(0.0, omega, None, distance, "turning")
        if now_s >= self._deadline_s:
            return self.finish(GoalOutcome.TIMEOUT)
        if now_s - self._progress_s >= lim.blocked_after_s:
            return self.finish(GoalOutcome.BLOCKED)
        return GoalStep(v, omega, None, distance, "driving")

    def _allowed_until(self, now_s: float, distance_m: float) -> float:
        lim = self.limits
        return now_s + lim.timeout_factor * distance_m / self.follower.speed_mps + lim.timeout_margin_s

    def _stopped(self) -> GoalStep:
        assert self.outcome is not None
        return GoalStep(0.0, 0.0, self.outcome, self.distance_left_m, self.outcome.value)


class EstimateTracker:
    """The pose navigation drives on: the latest estimate that was not lost, carried forward by
    odometry, for at most `stale_after_s` after it arrived (then None: the localization went quiet).
    With a wall clock given, an estimate is stale only once `stale_after_wall_s` of wall time
    passed as well: at a high real-time factor a second of sim time is a tenth of a wall second,
    less than a loaded machine may delay a message."""

    def __init__(self, stale_after_s: float = 1.0, stale_after_wall_s: float = 0.5) -> None:
        self.stale_after_s = stale_after_s
        self.stale_after_wall_s = stale_after_wall_s
        self.odom: Pose | None = None
        self._fix: PoseFix | None = None
        self._fix_s = -math.inf
        self._fix_wall_s: float | None = None

    def on_odometry(self, odom: Pose) -> None:
        self.odom = odom

    def on_estimate(self, pose: Pose, lost: bool, now_s: float, wall_s: float | None = None) -> None:
        """An estimate arrived at `now_s`; a lost one makes the pose unusable at once."""
        if lost or self.odom is None:
            self._fix, self._fix_s = None, -math.inf
            return
        self._fix, self._fix_s, self._fix_wall_s = PoseFix(pose, self.odom), now_s, wall_s

    def pose(self, now_s: float, wall_s: float | None = None) -> Pose | None:
        if self._fix is None or self.odom is None or now_s < self._fix_s:
            return None  # none, or from before the clock went back (a restarted simulator)
        age_wall = math.inf if wall_s is None or self._fix_wall_s is None else wall_s - self._fix_wall_s
        if now_s - self._fix_s > self.stale_after_s and age_wall > self.stale_after_wall_s:
            return None  # stale: the localization went quiet
        return self._fix.now(self.odom)
