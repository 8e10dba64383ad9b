"""Running a localization component: how its filter is fed, whether in the headless simulator
(robot_sim.software) or in its ROS node (robot_sim.components.localization).

At `rate_hz` (5 Hz, as amcl publishes) an update moves the filter by the odometry since the last
update, corrects it with the newest observation not used yet (a scan for amcl and mrpt, a marker
frame for aruco) and takes the estimate. Between updates the estimate is carried forward by
odometry, so whoever drives on it (navigation) sees where the robot is now.

Pure: no ROS. Times are simulation seconds; poses are in the map frame, odometry in its own.
"""

from __future__ import annotations

import math

import numpy as np

from robot_sim.localization import (
    AMCL_PARAMS,
    ARUCO_PARAMS,
    MRPT_PARAMS,
    LocalizationEstimate,
    MarkerLocalizer,
    ScanLocalizer,
)
from robot_sim.observations import LaserScan, MarkerObservation, Pose
from robot_sim.params import SimParams
from robot_sim.pose_fix import PoseFix
from robot_sim.world import markers_along_walls
from world_description.model import Marker, WorldMap

LOCALIZATION_RATE_HZ = 5.0
LOCALIZATIONS = frozenset({"amcl", "mrpt", "aruco"})
# Where a localization is started without better knowledge of its spread (the spread the
# headless simulator has always used when it hands over between localizations).
START_SPREAD_M = 0.1
START_SPREAD_RAD = 0.05

Localizer = ScanLocalizer | MarkerLocalizer


def known_markers(world_map: WorldMap, params: SimParams | None = None) -> tuple[Marker, ...]:
    """The markers aruco knows: the map's, or (for maps like CP3's that list none) the ones the
    simulator puts along the walls."""
    spacing = (params or SimParams()).marker_spacing_m
    return tuple(world_map.markers) or markers_along_walls(world_map, spacing)


def make_localizer(component: str, world_map: WorldMap, rng: np.random.Generator | int,
                   markers: tuple[Marker, ...] | None = None) -> Localizer:
    """The filter behind `component` (amcl, mrpt or aruco) for this map; `markers` default to
    `known_markers(world_map)`."""
    if component == "amcl":
        return ScanLocalizer(world_map, AMCL_PARAMS, rng)
    if component == "mrpt":
        return ScanLocalizer(world_map, MRPT_PARAMS, rng)
    if component == "aruco":
        return MarkerLocalizer(known_markers(world_map) if markers is None else markers, ARUCO_PARAMS, rng)
    raise ValueError(f"unknown localization {component!r} (known: {', '.join(sorted(LOCALIZATIONS))})")


class LocalizationRunner:
    """One localizer, fed at its rate from odometry and its observations."""

    def __init__(self, localizer: Localizer, rate_hz: float = LOCALIZATION_RATE_HZ) -> None:
        if not rate_hz > 0.0:
            raise ValueError(f"rate_hz must be > 0, got {rate_hz}")
        self.localizer = localizer
        self.period_s = 1.0 / rate_hz
        self.estimate: LocalizationEstimate | None = None
        self._last_odom: Pose | None = None
        self._last_observation_stamp = -math.inf
        self._next_update_s = -math.inf

    @property
    def uses_scans(self) -> bool:
        return isinstance(self.localizer, ScanLocalizer)

    def start(self, pose: Pose, odom: Pose, now_s: float, spread_m: float = START_SPREAD_M,
              spread_rad: float = START_SPREAD_RAD) -> None:
        """(Re)start the filter around `pose`, where the robot is while the odometry reads `odom`;
        the first update is due at once."""
        self.localizer.reset(pose, spread_m, spread_rad, stamp_s=now_s)
        self.estimate = None
        self._last_odom = odom
        self._last_observation_stamp = -math.inf
        self._next_update_s = now_s

    def tick(self, now_s: float, odom: Pose, scan: LaserScan | None = None,
             markers: MarkerObservation | None = None) -> bool:
        """Update when one is due (for a caller that ticks faster than the rate); True if it did."""
        if now_s + 1e-9 < self._next_update_s:
            return False
        self.update(now_s, odom, scan, markers)
        return True

    def update(self, now_s: float, odom: Pose, scan: LaserScan | None = None,
               markers: MarkerObservation | None = None) -> LocalizationEstimate:
        """Predict by the odometry since the last update, correct with the observation of the
        localizer's kind if it is newer than the last one used, and take the estimate (for a
        caller whose own timer keeps the rate; the next `tick` is due a period later)."""
        if self._last_odom is None:
            raise RuntimeError("start the runner before updating it")
        self._next_update_s = now_s + self.period_s
        self.localizer.predict(self._last_odom, odom, now_s)
        self._last_odom = odom
        if isinstance(self.localizer, ScanLocalizer):
            if scan is not None and scan.stamp_s > self._last_observation_stamp:
                self._last_observation_stamp = scan.stamp_s
                self.localizer.update(scan)
        elif markers is not None and markers.stamp_s > self._last_observation_stamp:
            self._last_observation_stamp = markers.stamp_s
            self.localizer.update(markers)
        self.estimate = self.localizer.estimate(now_s)
        return self.estimate

    @property
    def fix(self) -> PoseFix | None:
        """The last estimate's pose with the odometry it was taken at (None before the first)."""
        if self.estimate is None or self._last_odom is None:
            return None
        return PoseFix(self.estimate.pose, self._last_odom)

    def pose(self, odom: Pose) -> Pose | None:
        """The last estimate carried forward to the odometry `odom` (lost or not)."""
        fix = self.fix
        return None if fix is None else fix.now(odom)
