"""What the localization and navigation components read and write, converted between ROS
messages and the pure models' plain data (robot_sim.observations), with the checks a message
from the wire must pass first: a message that fails them raises BadMessage, which the node
logs and drops (it never reaches the models).

- LaserScan: a beam with no return may be +inf (REP 117), NaN or beyond range_max; all become
  range_max, how the models mark "nothing within range". The number of beams must match the
  angles, and the angles and limits must be finite.
- Odometry and poses: finite positions and a usable (non-zero) orientation quaternion.
- Marker detections: finite range (> 0) and bearing.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from coadapt_msgs.msg import MarkerDetectionArray
from geometry_msgs.msg import Pose as PoseMsg
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan as LaserScanMsg

from robot_sim.observations import LaserScan, MarkerDetection, MarkerObservation, Pose
from robot_sim.ros_conversions import time_msg, time_ns, yaw_quaternion

MAP_FRAME = "map"
WARN_EVERY_S = 5.0


class BadMessage(ValueError):
    """A message the models cannot use; the text says what is wrong with it."""


class DroppedMessages:
    """Subscription callbacks that drop a BadMessage and log it, at most once every `every_s`
    (wall time) per topic, so a stream of bad messages is a line per period, not a flood."""

    def __init__(self, logger: Any, every_s: float = WARN_EVERY_S) -> None:
        self._logger = logger
        self._every_s = every_s
        self._warned: dict[str, float] = {}
        self.count = 0

    def guard(self, topic: str, handle: Callable[[Any], None]) -> Callable[[Any], None]:
        def callback(msg: Any) -> None:
            try:
                handle(msg)
            except BadMessage as exc:
                self.count += 1
                now = time.monotonic()
                if now - self._warned.get(topic, -math.inf) >= self._every_s:
                    self._warned[topic] = now
                    self._logger.warning(f"dropped a bad message on {topic}: {exc} ({self.count} dropped so far)")
        return callback


def stamp_s(msg: LaserScanMsg | MarkerDetectionArray | Odometry | PoseWithCovarianceStamped) -> float:
    return time_ns(msg.header.stamp) / 1e9


def pose_of(msg: PoseMsg) -> Pose:
    """The planar pose (x, y, yaw) of a geometry_msgs/Pose."""
    p, q = msg.position, msg.orientation
    values = (p.x, p.y, q.x, q.y, q.z, q.w)
    if not all(math.isfinite(v) for v in values):
        raise BadMessage(f"pose has a non-finite value: position ({p.x}, {p.y}), orientation "
                         f"({q.x}, {q.y}, {q.z}, {q.w})")
    if q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w < 1e-12:
        raise BadMessage("pose orientation is a zero quaternion")
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    return Pose(float(p.x), float(p.y), yaw)


def odometry_pose(msg: Odometry) -> Pose:
    return pose_of(msg.pose.pose)


def scan_of(msg: LaserScanMsg) -> LaserScan:
    limits = (msg.angle_min, msg.angle_max, msg.angle_increment, msg.range_min, msg.range_max)
    if not all(math.isfinite(v) for v in limits):
        raise BadMessage(f"scan has a non-finite angle or limit: {limits}")
    if not msg.angle_increment > 0.0:
        raise BadMessage(f"scan angle_increment must be > 0, got {msg.angle_increment}")
    if not 0.0 <= msg.range_min < msg.range_max:
        raise BadMessage(f"scan needs 0 <= range_min < range_max, got {msg.range_min}, {msg.range_max}")
    beams = round((msg.angle_max - msg.angle_min) / msg.angle_increment) + 1
    if len(msg.ranges) != beams:
        raise BadMessage(f"scan has {len(msg.ranges)} ranges, its angles need {beams}")
    if len(msg.intensities) not in (0, beams):
        raise BadMessage(f"scan has {len(msg.intensities)} intensities for {beams} ranges")
    ranges = np.asarray(msg.ranges, dtype=np.float64)
    ranges = np.where(np.isfinite(ranges) & (ranges < msg.range_max), ranges, float(msg.range_max))
    return LaserScan(stamp_s(msg), float(msg.angle_min), float(msg.angle_increment), float(msg.range_min),
                     float(msg.range_max), ranges)


def markers_of(msg: MarkerDetectionArray) -> MarkerObservation:
    detections = []
    for d in msg.detections:
        if not (math.isfinite(d.range_m) and d.range_m > 0.0 and math.isfinite(d.bearing_rad)):
            raise BadMessage(f"marker {d.marker_id} has range {d.range_m}, bearing {d.bearing_rad}")
        detections.append(MarkerDetection(int(d.marker_id), float(d.range_m), float(d.bearing_rad)))
    return MarkerObservation(stamp_s(msg), tuple(detections), float(msg.illuminance_lux))


def estimate_message(pose: Pose, covariance: Sequence[float], stamp_ns: int) -> PoseWithCovarianceStamped:
    """A localization's output: `pose` in the map frame with its 6×6 covariance."""
    msg = PoseWithCovarianceStamped()
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = MAP_FRAME
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(pose.x), float(pose.y)
    msg.pose.pose.orientation = yaw_quaternion(pose.theta)
    msg.pose.covariance = [float(v) for v in covariance]
    return msg


def estimate_of(msg: PoseWithCovarianceStamped) -> tuple[Pose, list[float]]:
    """The pose and covariance of a localization's output (or of an `initialpose`)."""
    if msg.header.frame_id not in ("", MAP_FRAME):
        raise BadMessage(f"pose is in frame {msg.header.frame_id!r}, not {MAP_FRAME!r}")
    return pose_of(msg.pose.pose), [float(v) for v in msg.pose.covariance]

