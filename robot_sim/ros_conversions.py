"""From the simulator's plain observations (robot_sim.observations) to standard ROS messages,
one pure function per message, so that the conversions are tested without DDS.

Imports message types only (the generated Python classes), never rclpy. Conventions:
- stamps come from integer nanoseconds, so they never go back;
- LaserScan: a beam with no return within range_max is +inf (REP 117);
- BatteryState follows sensor_msgs' documented semantics: unknown values are NaN, percentage is
  0..1, charge and capacity are in Ah. The simulator knows energy (mWh) only, so Ah are given
  at the stated NOMINAL_VOLTAGE_V (the Kobuki base's 14.8 V Li-ion pack); voltage, current and
  temperature are not simulated and are NaN.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from builtin_interfaces.msg import Time
from coadapt_msgs.msg import Collision as CollisionMsg
from coadapt_msgs.msg import Edge as EdgeMsg
from coadapt_msgs.msg import LightingStatus, MarkerDetectionArray
from coadapt_msgs.msg import MarkerDetection as MarkerDetectionMsg
from geometry_msgs.msg import PoseStamped, Quaternion, TransformStamped
from nav_msgs.msg import Odometry as OdometryMsg
from sensor_msgs.msg import BatteryState, LaserScan
from tf2_msgs.msg import TFMessage

from robot_sim.observations import Collision, MarkerObservation, Odometry, Pose
from robot_sim.observations import LaserScan as Scan
from world_description.model import Edge

NANOSECONDS_PER_SECOND = 1_000_000_000
NOMINAL_VOLTAGE_V = 14.8


@dataclass(frozen=True)
class Frames:
    """The frame ids the node's messages name; `prefix` (e.g. 'robot1/') tells robots apart on one
    /tf. The map frame is shared and has none."""

    prefix: str = ""
    map: str = "map"

    @property
    def odom(self) -> str:
        return self.prefix + "odom"

    @property
    def base_link(self) -> str:
        return self.prefix + "base_link"

    def sensor(self, name: str) -> str:
        return self.prefix + name


# Where the sensors sit on base_link (x, y, z in metres). The simulation senses from the
# robot's centre, so x and y are 0; the heights are the Turtlebot 2's and matter only to 3-D views.
SENSOR_MOUNTS: dict[str, tuple[float, float, float]] = {
    "lidar": (0.0, 0.0, 0.30),
    "kinect": (0.0, 0.0, 0.28),
    "camera": (0.0, 0.0, 0.45),
}


def seconds_to_ns(seconds: float) -> int:
    return round(seconds * NANOSECONDS_PER_SECOND)


def time_msg(ns: int) -> Time:
    """builtin_interfaces/Time from integer nanoseconds (seconds and nanoseconds carry properly)."""
    if ns < 0:
        raise ValueError(f"a stamp cannot be negative, got {ns} ns")
    sec, nanosec = divmod(ns, NANOSECONDS_PER_SECOND)
    return Time(sec=sec, nanosec=nanosec)


def time_ns(stamp: Time) -> int:
    return int(stamp.sec) * NANOSECONDS_PER_SECOND + int(stamp.nanosec)


def yaw_quaternion(theta: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(theta / 2), w=math.cos(theta / 2))


def scan_message(scan: Scan, frame: str, rate_hz: float) -> LaserScan:
    msg = LaserScan()
    msg.header.stamp = time_msg(seconds_to_ns(scan.stamp_s))
    msg.header.frame_id = frame
    msg.angle_min = float(scan.angle_min)
    msg.angle_increment = float(scan.angle_increment)
    msg.angle_max = float(scan.angle_min + scan.angle_increment * (len(scan.ranges) - 1))
    msg.time_increment = 0.0  # every beam of a simulated scan is taken at once
    msg.scan_time = 1.0 / rate_hz
    msg.range_min = float(scan.range_min)
    msg.range_max = float(scan.range_max)
    msg.ranges = [math.inf if r >= scan.range_max else float(r) for r in scan.ranges]
    return msg


def markers_message(observation: MarkerObservation, frame: str) -> MarkerDetectionArray:
    msg = MarkerDetectionArray()
    msg.header.stamp = time_msg(seconds_to_ns(observation.stamp_s))
    msg.header.frame_id = frame
    msg.detections = [MarkerDetectionMsg(marker_id=d.marker_id, range_m=float(d.range_m),
                                         bearing_rad=float(d.bearing_rad))
                      for d in observation.detections]
    msg.illuminance_lux = float(observation.illuminance_lux)
    return msg


def lighting_message(lights_off: Iterable[str], dark_edges: Iterable[Edge], stamp_ns: int,
                     frame: str) -> LightingStatus:
    msg = LightingStatus(lights_off=list(lights_off), dark_edges=[EdgeMsg(a=e.a, b=e.b) for e in dark_edges])
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = frame
    return msg


def collision_message(collision: Collision, frame: str) -> CollisionMsg:
    msg = CollisionMsg(speed_mps=float(collision.speed_mps), what=collision.what, x=float(collision.x),
                       y=float(collision.y), harmful=collision.harmful)
    msg.header.stamp = time_msg(seconds_to_ns(collision.stamp_s))
    msg.header.frame_id = frame
    return msg


def odometry_message(odom: Odometry, stamp_ns: int, frames: Frames, pose_covariance: list[float],
                     twist_covariance: list[float]) -> OdometryMsg:
    msg = OdometryMsg()
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = frames.odom
    msg.child_frame_id = frames.base_link
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(odom.pose.x), float(odom.pose.y)
    msg.pose.pose.orientation = yaw_quaternion(odom.pose.theta)
    msg.pose.covariance = pose_covariance
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = float(odom.v), float(odom.omega)
    msg.twist.covariance = twist_covariance
    return msg


def pose_message(pose: Pose, stamp_ns: int, frame: str) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y = float(pose.x), float(pose.y)
    msg.pose.orientation = yaw_quaternion(pose.theta)
    return msg


def odom_transform(odom: Odometry, stamp_ns: int, frames: Frames) -> TFMessage:
    """odom → base_link, where the odometry puts the robot."""
    t = TransformStamped()
    t.header.stamp = time_msg(stamp_ns)
    t.header.frame_id = frames.odom
    t.child_frame_id = frames.base_link
    t.transform.translation.x, t.transform.translation.y = float(odom.pose.x), float(odom.pose.y)
    t.transform.rotation = yaw_quaternion(odom.pose.theta)
    return TFMessage(transforms=[t])


def sensor_transforms(sensors: Iterable[str], stamp_ns: int, frames: Frames) -> TFMessage:
    """base_link → each sensor frame the messages name (fixed: for /tf_static)."""
    transforms = []
    for name in sensors:
        x, y, z = SENSOR_MOUNTS[name]
        t = TransformStamped()
        t.header.stamp = time_msg(stamp_ns)
        t.header.frame_id = frames.base_link
        t.child_frame_id = frames.sensor(name)
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
        t.transform.rotation = yaw_quaternion(0.0)
        transforms.append(t)
    return TFMessage(transforms=transforms)


def battery_message(charge_mwh: float, capacity_mwh: float, stamp_ns: int) -> BatteryState:
    if not capacity_mwh > 0:
        raise ValueError(f"battery capacity must be positive, got {capacity_mwh} mWh")
    msg = BatteryState()
    msg.header.stamp = time_msg(stamp_ns)
    msg.voltage = math.nan
    msg.temperature = math.nan
    msg.current = math.nan
    msg.charge = charge_mwh / 1000.0 / NOMINAL_VOLTAGE_V
    msg.capacity = capacity_mwh / 1000.0 / NOMINAL_VOLTAGE_V
    msg.design_capacity = msg.capacity
    msg.percentage = min(1.0, max(0.0, charge_mwh / capacity_mwh))
    msg.power_supply_status = BatteryState.POWER_SUPPLY_STATUS_DISCHARGING
    msg.power_supply_health = BatteryState.POWER_SUPPLY_HEALTH_GOOD  # an empty pack is not a broken one
    msg.power_supply_technology = BatteryState.POWER_SUPPLY_TECHNOLOGY_LION
    msg.present = True
    return msg
