"""Mission progress: which waypoint of the mission's path (coadapt_msgs/MissionStatus.path) the
robot's estimated `pose` has reached, and whether it has stopped getting anywhere.

- A waypoint is `reached` when the estimate comes within `reach_radius_m` of it. Waypoints are
  taken in path order, but a later one reached counts as passing those before it (the estimate
  may have gone by one a little wide).
- The robot makes progress when it reaches a waypoint or comes `min_progress_m` closer to the
  next one than it has been; while the mission is executing, no progress for `stall_after_s`
  of simulation time is `stalled` (once, until it moves on). Time spent in other mission states
  (adapting, say: reconfiguring takes seconds) does not count.
- A new path (a re-plan) starts after the mission's `last_waypoint` when it is on the path,
  else at its first waypoint.

Progress observations are events: each is news, and the latest is re-emitted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from probes.observation import PROGRESS, Observation, seconds_to_ns

REACHED = "reached"
STALLED = "stalled"
EXECUTING = "executing"  # coadapt_msgs/MissionStatus.EXECUTING

DEFAULT_REACH_RADIUS_M = 0.5
DEFAULT_STALL_AFTER_S = 30.0
DEFAULT_MIN_PROGRESS_M = 0.5


@dataclass(frozen=True)
class MissionReading:
    """The fields of one coadapt_msgs/MissionStatus the probe reads."""

    state: str
    path: tuple[str, ...]
    last_waypoint: str


class ProgressMonitor:
    def __init__(self, waypoints: Mapping[str, tuple[float, float]], reach_radius_m: float = DEFAULT_REACH_RADIUS_M,
                 stall_after_s: float = DEFAULT_STALL_AFTER_S, min_progress_m: float = DEFAULT_MIN_PROGRESS_M) -> None:
        for name, value in (("reach_radius_m", reach_radius_m), ("stall_after_s", stall_after_s),
                            ("min_progress_m", min_progress_m)):
            if not value > 0:
                raise ValueError(f"{name}: must be positive, got {value}")
        self.waypoints = dict(waypoints)
        self.reach_radius_m = reach_radius_m
        self.stall_after_ns = seconds_to_ns(stall_after_s)
        self.min_progress_m = min_progress_m
        self._mission_state = ""
        self._path: tuple[str, ...] = ()
        self._next = 0
        self._closest_m = math.inf
        self._distance_m = math.nan  # from the latest estimate to the next waypoint
        self._progress_ns: int | None = None
        self._stalled = False
        self._last_ns = 0
        self._latest: Observation | None = None

    @property
    def next_waypoint(self) -> str | None:
        return self._path[self._next] if self._next < len(self._path) else None

    def on_mission(self, mission: MissionReading, at_ns: int) -> list[Observation]:
        """The mission's status at simulation time `at_ns`; ValueError when its path names a
        waypoint the map does not have."""
        unknown = [w for w in mission.path if w not in self.waypoints]
        if unknown:
            raise ValueError(f"path: waypoints not on the map: {', '.join(unknown)}")
        self._see_time(at_ns)
        if mission.path != self._path:
            self._path = mission.path
            on_path = mission.last_waypoint in mission.path
            self._next = mission.path.index(mission.last_waypoint) + 1 if on_path else 0
            self._restart_clock(at_ns)
        if mission.state != self._mission_state:
            if mission.state == EXECUTING:
                self._restart_clock(at_ns)
            self._mission_state = mission.state
        return []

    def on_pose(self, x: float, y: float, at_ns: int, stamp_ns: int | None = None) -> list[Observation]:
        """An estimate of the robot's position, received at simulation time `at_ns` (the clock
        of progress) and stamped `stamp_ns` (the observation's stamp; default `at_ns`)."""
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"position: not finite ({x}, {y})")
        self._see_time(at_ns)
        for index in range(self._next, len(self._path)):
            name = self._path[index]
            distance = self._distance(name, x, y)
            if distance <= self.reach_radius_m:
                skipped = index - self._next
                self._next = index + 1
                self._restart_clock(at_ns)
                detail = f"reached {name} ({index + 1} of {len(self._path)})" + (
                    f", passing {skipped} before it" if skipped else "")
                return self._emit(Observation(PROGRESS, name, REACHED, distance, self._path[self._next:], detail,
                                              at_ns if stamp_ns is None else stamp_ns))
        target = self.next_waypoint
        if target is not None:
            distance = self._distance(target, x, y)
            self._distance_m = distance
            if distance <= self._closest_m - self.min_progress_m or math.isinf(self._closest_m):
                self._closest_m = distance
                self._progress_ns = at_ns
                self._stalled = False
        return []

    def check(self, now_ns: int) -> list[Observation]:
        """While executing: no progress for the stall time is a stall (said once)."""
        self._see_time(now_ns)
        target = self.next_waypoint
        if self._mission_state != EXECUTING or target is None or self._stalled or self._progress_ns is None:
            return []
        waited_ns = now_ns - self._progress_ns
        if waited_ns < self.stall_after_ns:
            return []
        self._stalled = True
        distance = self._distance_m if math.isfinite(self._distance_m) else 0.0
        detail = f"no progress towards {target} for {waited_ns / 1e9:.1f} s"
        return self._emit(Observation(PROGRESS, target, STALLED, distance, self._path[self._next:], detail, now_ns))

    def current(self) -> list[Observation]:
        return [] if self._latest is None else [self._latest]

    def _distance(self, name: str, x: float, y: float) -> float:
        wx, wy = self.waypoints[name]
        return math.hypot(x - wx, y - wy)

    def _restart_clock(self, at_ns: int) -> None:
        self._closest_m = math.inf
        self._distance_m = math.nan
        self._progress_ns = at_ns
        self._stalled = False

    def _see_time(self, at_ns: int) -> None:
        if at_ns < self._last_ns and self._progress_ns is not None:  # the simulation restarted
            self._restart_clock(at_ns)
        self._last_ns = at_ns

    def _emit(self, observation: Observation) -> list[Observation]:
        self._latest = observation
        return [observation]
