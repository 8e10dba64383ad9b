"""The node's conversions from simulator observations to ROS messages, without DDS: the real
functions of robot_sim.ros_conversions on real simulator output, and each message through
rclpy's serialization (the bytes DDS carries) and back."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import BatteryState

from robot_sim.mission import start_pose
from robot_sim.observations import Collision, LaserScan, MarkerDetection, MarkerObservation, Odometry, Pose
from robot_sim.params import LIDAR
from robot_sim.ros_conversions import (
    NOMINAL_VOLTAGE_V,
    SENSOR_MOUNTS,
    Frames,
    battery_message,
    collision_message,
    markers_message,
    odom_transform,
    odometry_message,
    scan_message,
    sensor_transforms,
    time_msg,
    time_ns,
)
from robot_sim.ros_covariance import OdometryCovariance
from robot_sim.simulation import Simulation
from world_description import load_map
from world_description.power import load_power_figures
from world_description.resources import default_map_path


def round_trip(msg: Any) -> Any:
    """The message as a subscriber gets it (float32 fields rounded); it survives a second trip
    unchanged (compared by repr, as NaN fields never compare equal, and not by bytes: CDR's
    alignment padding is whatever the buffer held)."""
    back = deserialize_message(serialize_message(msg), type(msg))
    assert type(back) is type(msg)
    assert repr(deserialize_message(serialize_message(back), type(msg))) == repr(back)
    return back


def test_stamps_of_consecutive_steps_never_go_back() -> None:
    """3,000 steps of the real simulation (150 whole seconds): every stamp is later than the one
    before and exactly n × dt. (On main, the float sum of dt and the rounding without carry sent
    the stamp back a second at many whole seconds.)"""
    world = load_map(default_map_path())
    sim = Simulation(world, start_pose(world, ["w11", "w12"]), seed=3)
    previous = -1
    for n in range(1, 3001):
        sim.step()
        stamp = time_msg(sim.time_ns)
        assert 0 <= stamp.nanosec < 1_000_000_000
        now = time_ns(stamp)
        assert now > previous and now == n * 50_000_000
        previous = now
    assert sim.time_s == pytest.approx(150.0, abs=0)


def test_time_carries_into_seconds() -> None:
    assert (time_msg(999_999_999).sec, time_msg(999_999_999).nanosec) == (0, 999_999_999)
    assert (time_msg(1_000_000_000).sec, time_msg(1_000_000_000).nanosec) == (1, 0)
    with pytest.raises(ValueError, match="negative"):
        time_msg(-1)


def test_no_return_beams_are_infinite_rep_117() -> None:
    ranges = np.array([0.5, LIDAR.range_max, 7.999, LIDAR.range_max])
    scan = LaserScan(12.35, -math.pi / 2, math.pi / 180, LIDAR.range_min, LIDAR.range_max, ranges)
    msg = round_trip(scan_message(scan, "robot1/lidar", LIDAR.rate_hz))
    assert list(msg.ranges) == pytest.approx([0.5, math.inf, 7.999, math.inf])
    assert msg.header.frame_id == "robot1/lidar"
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 350_000_000)
    assert msg.angle_max == pytest.approx(-math.pi / 2 + 3 * math.pi / 180)
    assert msg.scan_time == pytest.approx(0.1)
    assert msg.range_max == pytest.approx(8.0)


def test_real_scan_in_a_corridor_has_hits_and_no_range_max_values() -> None:
    world = load_map(default_map_path())
    sim = Simulation(world, start_pose(world, ["w11", "w12"]), seed=1)
    sim.set_enabled({"lidar"})
    sim.step()
    assert sim.readings.lidar is not None
    msg = round_trip(scan_message(sim.readings.lidar, "lidar", LIDAR.rate_hz))
    finite = [r for r in msg.ranges if math.isfinite(r)]
    assert finite and all(LIDAR.range_min <= r < LIDAR.range_max for r in finite)
    assert all(r == math.inf for r in msg.ranges if not math.isfinite(r))


def test_battery_state_follows_the_message_semantics() -> None:
    capacity = load_power_figures().battery_capacity_mwh
    msg = round_trip(battery_message(capacity / 4, capacity, 5_000_000_000))
    assert msg.percentage == pytest.approx(0.25)
    # Ah at the stated nominal voltage, not Wh in Ah fields
    assert msg.charge == pytest.approx(capacity / 4 / 1000 / NOMINAL_VOLTAGE_V)
    assert msg.capacity == msg.design_capacity == pytest.approx(capacity / 1000 / NOMINAL_VOLTAGE_V)
    assert math.isnan(msg.voltage) and math.isnan(msg.current) and math.isnan(msg.temperature)
    assert msg.present and msg.power_supply_status == BatteryState.POWER_SUPPLY_STATUS_DISCHARGING
    assert msg.header.stamp.sec == 5
    assert battery_message(capacity, capacity, 0).percentage == 1.0
    assert battery_message(0.0, capacity, 0).percentage == 0.0


def test_odometry_has_a_covariance_that_grows_as_it_drives() -> None:
    frames = Frames(prefix="robot1/")
    covariance = OdometryCovariance((0.02, 0.01, 0.02, 0.01))
    odom = Odometry(1.0, Pose(1.0, 2.0, 0.5), 0.3, 0.1)
    still = round_trip(odometry_message(odom, 1_000_000_000, frames, covariance.pose_covariance(),
                                        covariance.twist_covariance()))
    assert (still.header.frame_id, still.child_frame_id) == ("robot1/odom", "robot1/base_link")
    assert all(still.pose.covariance[i * 7] > 0 for i in range(6)), "no zero variance"
    for _ in range(200):
        covariance.advance(0.3 * 0.05, 0.1 * 0.05, 0.5, 0.05)
    moved = odometry_message(odom, 2_000_000_000, frames, covariance.pose_covariance(), covariance.twist_covariance())
    assert moved.pose.covariance[0] > still.pose.covariance[0] * 10
    assert moved.pose.covariance[35] > still.pose.covariance[35] * 10
    assert moved.twist.covariance[0] > still.twist.covariance[0]
    assert moved.pose.pose.orientation.z == pytest.approx(math.sin(0.25))
    assert moved.twist.twist.linear.x == pytest.approx(0.3)


def test_tf_names_the_frames_the_messages_use() -> None:
    frames = Frames()
    static = round_trip(sensor_transforms(SENSOR_MOUNTS, 0, frames))
    assert {(t.header.frame_id, t.child_frame_id) for t in static.transforms} == {
        ("base_link", "lidar"), ("base_link", "kinect"), ("base_link", "camera")}
    odom = Odometry(1.0, Pose(3.0, -1.0, math.pi / 2), 0.0, 0.0)
    moving = round_trip(odom_transform(odom, 1_000_000_000, frames))
    (t,) = moving.transforms
    assert (t.header.frame_id, t.child_frame_id) == ("odom", "base_link")
    assert (t.transform.translation.x, t.transform.translation.y) == (3.0, -1.0)
    assert t.transform.rotation.w == pytest.approx(math.cos(math.pi / 4))
    markers = markers_message(MarkerObservation(1.0, (), 50.0), frames.sensor("camera"))
    scan = scan_message(LaserScan(1.0, 0.0, 0.1, 0.1, 8.0, np.array([1.0, 2.0])), frames.sensor("lidar"), 10.0)
    named = {t.child_frame_id for t in static.transforms}
    assert {markers.header.frame_id, scan.header.frame_id} <= named


def test_markers_and_collisions_carry_a_header() -> None:
    observation = MarkerObservation(2.5, (MarkerDetection(7, 1.5, -0.25), MarkerDetection(11, 3.75, 0.5)), 42.5)
    msg = round_trip(markers_message(observation, "camera"))
    assert msg.header.frame_id == "camera" and (msg.header.stamp.sec, msg.header.stamp.nanosec) == (2, 500_000_000)
    assert [(d.marker_id, d.range_m, d.bearing_rad) for d in msg.detections] == [(7, 1.5, -0.25), (11, 3.75, 0.5)]
    assert msg.illuminance_lux == 42.5
    hit = round_trip(collision_message(Collision(3.05, 0.31, "box_1", 1.25, -2.5), "map"))
    assert hit.header.frame_id == "map" and (hit.header.stamp.sec, hit.header.stamp.nanosec) == (3, 50_000_000)
    assert (hit.speed_mps, hit.what, hit.x, hit.y, hit.harmful) == (0.31, "box_1", 1.25, -2.5, True)
    assert not collision_message(Collision(3.05, 0.2, "wall", 0.0, 0.0), "map").harmful


def test_tf_message_is_the_standard_type() -> None:
    """msgs_schema/tf2_msgs builds tf2_msgs/msg/TFMessage from its upstream definition: its type
    hash must be the one every ROS 2 Jazzy tool uses for /tf, or they would not match it."""
    import json
    import sys
    from pathlib import Path

    description = json.loads((Path(sys.prefix) / "share" / "tf2_msgs" / "msg" / "TFMessage.json").read_text())
    hashes = {h["type_name"]: h["hash_string"] for h in description["type_hashes"]}
    assert hashes["tf2_msgs/msg/TFMessage"] == (
        "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087")
