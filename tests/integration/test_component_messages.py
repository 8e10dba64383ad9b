"""The components' message conversions, without DDS: what a localization or navigation takes
from the wire (and what it refuses), and the pose it publishes."""

from __future__ import annotations

import math

import pytest
from coadapt_msgs.msg import MarkerDetection, MarkerDetectionArray
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from robot_sim.components.messages import BadMessage, estimate_message, estimate_of, markers_of, odometry_pose, scan_of
from robot_sim.observations import Pose
from robot_sim.ros_conversions import yaw_quaternion


def scan_msg(ranges: list[float], angle_min: float = -1.0, increment: float = 0.5) -> LaserScan:
    msg = LaserScan(angle_min=angle_min, angle_increment=increment, range_min=0.1, range_max=8.0)
    msg.angle_max = angle_min + increment * (len(ranges) - 1)
    msg.ranges = ranges
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 500_000_000
    return msg


def test_beams_without_a_return_become_range_max() -> None:
    scan = scan_of(scan_msg([1.0, math.inf, math.nan, 9.5, 0.05]))
    assert scan.stamp_s == 12.5 and scan.angle_min == -1.0 and scan.angle_increment == 0.5
    assert list(scan.ranges) == pytest.approx([1.0, 8.0, 8.0, 8.0, 0.05])  # float32 on the wire


@pytest.mark.parametrize(("change", "says"), [
    ({"angle_max": 3.0}, "scan has 5 ranges, its angles need 9"),
    ({"angle_increment": 0.0}, "angle_increment must be > 0"),
    ({"range_max": math.nan}, "non-finite angle or limit"),
    ({"range_min": 9.0}, "range_min < range_max"),
    ({"intensities": [1.0, 2.0]}, "2 intensities for 5 ranges"),
])
def test_a_malformed_scan_is_refused(change: dict[str, object], says: str) -> None:
    msg = scan_msg([1.0] * 5)
    for name, value in change.items():
        setattr(msg, name, value)
    with pytest.raises(BadMessage, match=says):
        scan_of(msg)


def test_odometry_pose_and_its_bad_values() -> None:
    msg = Odometry()
    msg.pose.pose.position.x, msg.pose.pose.position.y = 2.0, -3.0
    msg.pose.pose.orientation = yaw_quaternion(2.5)
    pose = odometry_pose(msg)
    assert (pose.x, pose.y, pose.theta) == pytest.approx((2.0, -3.0, 2.5))
    msg.pose.pose.position.x = math.nan
    with pytest.raises(BadMessage, match="non-finite"):
        odometry_pose(msg)
    msg.pose.pose.position.x = 0.0
    msg.pose.pose.orientation.z = msg.pose.pose.orientation.w = 0.0
    with pytest.raises(BadMessage, match="zero quaternion"):
        odometry_pose(msg)


def test_markers_and_a_detection_that_is_no_measurement() -> None:
    msg = MarkerDetectionArray(detections=[MarkerDetection(marker_id=4, range_m=2.0, bearing_rad=0.3)],
                               illuminance_lux=150.0)
    seen = markers_of(msg)
    assert [(d.marker_id, d.range_m, d.bearing_rad) for d in seen.detections] == [(4, 2.0, 0.3)]
    msg.detections.append(MarkerDetection(marker_id=5, range_m=math.nan, bearing_rad=0.0))
    with pytest.raises(BadMessage, match="marker 5 has range nan"):
        markers_of(msg)


def test_the_published_estimate_reads_back() -> None:
    covariance = [float(i) for i in range(36)]
    msg = estimate_message(Pose(3.0, 4.0, -1.2), covariance, 7_250_000_000)
    assert msg.header.frame_id == "map" and (msg.header.stamp.sec, msg.header.stamp.nanosec) == (7, 250_000_000)
    pose, back = estimate_of(msg)
    assert (pose.x, pose.y, pose.theta) == pytest.approx((3.0, 4.0, -1.2))
    assert back == covariance
    other = PoseWithCovarianceStamped()
    other.header.frame_id = "odom"
    other.pose.pose.orientation.w = 1.0
    with pytest.raises(BadMessage, match="frame 'odom'"):
        estimate_of(other)
