"""Localization quality from the `pose` estimate's covariance: `ok|degraded|lost` by the
position's standard deviation, for the localization component that is active.

- The standard deviation is the square root of the larger eigenvalue of the x-y covariance
  block: the worst direction, as a robot about to drive a narrow corridor needs it.
- ok below 0.5 m, degraded below 2 m, lost otherwise; lost also when x or y variance is at
  least LOST_VARIANCE_M2 (what the localization nodes publish when they know they are lost),
  and when an active localization has published no pose for 3 s of simulation time (counted
  from its activation, so it has time to publish its first estimate).
- `pose` does not say who published it; the subject is the localization component that is
  active (the most recently activated, should two be). A lifecycle publisher publishes only
  while its node is active, so that is the one publishing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from probes.observation import LOCALIZATION, CurrentObservations, Observation, seconds_to_ns
from ros_interfaces.conventions import LOST_VARIANCE_M2

OK = "ok"
DEGRADED = "degraded"
LOST = "lost"
NO_LOCALIZATION = "pose"  # the subject when no localization is known to be active

LOCALIZATIONS = ("amcl", "mrpt", "aruco")
LOST_STD_M = math.sqrt(LOST_VARIANCE_M2)  # the value reported when no estimate tells one
DEFAULT_OK_BELOW_M = 0.5
DEFAULT_DEGRADED_BELOW_M = 2.0
DEFAULT_POSE_TIMEOUT_S = 3.0
COVARIANCE_SIZE = 36  # geometry_msgs/PoseWithCovariance: 6 x 6, row major (x, y, z, roll, pitch, yaw)


@dataclass(frozen=True)
class PoseReading:
    """The fields of one geometry_msgs/PoseWithCovarianceStamped the probe reads."""

    x: float
    y: float
    covariance: Sequence[float]
    stamp_ns: int


def position_std(covariance: Sequence[float]) -> float:
    """The largest standard deviation of the x-y position (m); ValueError on a bad covariance."""
    if len(covariance) != COVARIANCE_SIZE:
        raise ValueError(f"covariance: expected {COVARIANCE_SIZE} values, got {len(covariance)}")
    xx, xy, yx, yy = covariance[0], covariance[1], covariance[6], covariance[7]
    if not all(math.isfinite(v) for v in (xx, xy, yx, yy)):
        raise ValueError(f"covariance: x-y block not finite ({xx}, {xy}, {yx}, {yy})")
    if xx < 0 or yy < 0:
        raise ValueError(f"covariance: negative variance (x {xx}, y {yy})")
    off = (xy + yx) / 2
    largest = (xx + yy) / 2 + math.hypot((xx - yy) / 2, off)
    return math.sqrt(max(0.0, largest))


class LocalizationQualityMonitor:
    def __init__(self, ok_below_m: float = DEFAULT_OK_BELOW_M, degraded_below_m: float = DEFAULT_DEGRADED_BELOW_M,
                 pose_timeout_s: float = DEFAULT_POSE_TIMEOUT_S) -> None:
        if not 0 < ok_below_m < degraded_below_m:
            raise ValueError(f"thresholds: need 0 < ok_below_m < degraded_below_m, got {ok_below_m}, "
                             f"{degraded_below_m}")
        if not pose_timeout_s > 0:
            raise ValueError(f"pose_timeout_s: must be positive, got {pose_timeout_s}")
        self.ok_below_m = ok_below_m
        self.degraded_below_m = degraded_below_m
        self.pose_timeout_ns = seconds_to_ns(pose_timeout_s)
        self._active_since: dict[str, int] = {}
        self._last_pose_ns: int | None = None
        self._current = CurrentObservations()

    @property
    def subject(self) -> str:
        if not self._active_since:
            return NO_LOCALIZATION
        return max(self._active_since, key=lambda name: (self._active_since[name], name))

    def set_active(self, localization: str, active: bool, at_ns: int) -> None:
        """A localization component's lifecycle state changed at simulation time `at_ns`; an
        inactive localization's quality means nothing, so its observation is dropped."""
        if not active:
            self._active_since.pop(localization, None)
            self._current.forget(localization)
        elif localization not in self._active_since:
            self._active_since[localization] = at_ns

    def on_pose(self, pose: PoseReading, received_ns: int) -> list[Observation]:
        """Judge one estimate (received at simulation time `received_ns`); ValueError on a bad one."""
        if not (math.isfinite(pose.x) and math.isfinite(pose.y)):
            raise ValueError(f"position: not finite ({pose.x}, {pose.y})")
        std = position_std(pose.covariance)
        self._last_pose_ns = received_ns
        xx, yy = pose.covariance[0], pose.covariance[7]
        if max(xx, yy) >= LOST_VARIANCE_M2:
            state, detail = LOST, f"the localization reports itself lost (variance {max(xx, yy):g} m²)"
        elif std < self.ok_below_m:
            state, detail = OK, f"position std {std:.3f} m"
        elif std < self.degraded_below_m:
            state, detail = DEGRADED, f"position std {std:.3f} m"
        else:
            state, detail = LOST, f"position std {std:.3f} m"
        return self._current.update(Observation(LOCALIZATION, self.subject, state, std, (), detail, pose.stamp_ns))

    def check(self, now_ns: int) -> list[Observation]:
        """An active localization silent for the pose timeout is lost."""
        if not self._active_since:
            return []
        subject = self.subject
        since = self._active_since[subject]
        if self._last_pose_ns is not None and self._last_pose_ns >= since:
            since = self._last_pose_ns
        silent_ns = now_ns - since
        if silent_ns < self.pose_timeout_ns:
            return []
        detail = f"no pose for {silent_ns / 1e9:.1f} s"
        current = self._current.get(subject)
        if current is not None and current.state == LOST and current.detail.startswith("no pose"):
            return []  # already said; keep the stamp of when it was judged
        return self._current.update(Observation(LOCALIZATION, subject, LOST, LOST_STD_M, (), detail, now_ns))

    def current(self) -> list[Observation]:
        return self._current.current()
