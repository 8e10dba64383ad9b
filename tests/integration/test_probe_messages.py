"""The probe nodes' message side without a running graph: observation records to
coadapt_msgs/Observation and back through rclpy's serialization, the kinds as the message
defines them, the checks that drop malformed scans and marker frames, what the battery probe
reads from the simulator's own BatteryState, and the transition-event QoS as a live lifecycle
node offers it."""

from __future__ import annotations

import math

import rclpy
from coadapt_msgs.msg import MarkerDetection, MarkerDetectionArray
from coadapt_msgs.msg import Observation as ObservationMsg
from rclpy.context import Context
from rclpy.lifecycle import Node as LifecycleNode
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import BatteryState, LaserScan

from probes import observation as kinds
from probes.battery import BatteryMonitor, BatteryReading
from probes.nodes.common import observation_message, stamp_msg, stamp_ns, transition_event_qos
from probes.nodes.sensor_probe import markers_problem, scan_problem
from probes.observation import Observation
from robot_sim.ros_conversions import battery_message
from tests.integration.ros_env import wait_until


def test_an_observation_survives_the_wire() -> None:
    observation = Observation("collision", "wall", "harmful", 0.3, ("1.000", "2.000"), "hit wall", 12_500_000_001)
    msg = deserialize_message(serialize_message(observation_message(observation, "collision_probe")), ObservationMsg)
    assert (msg.probe, msg.kind, msg.subject, msg.state, msg.value, list(msg.items), msg.detail) == (
        "collision_probe", "collision", "wall", "harmful", 0.3, ["1.000", "2.000"], "hit wall")
    assert stamp_ns(msg.header.stamp) == 12_500_000_001
    assert stamp_ns(stamp_msg(-5)) == 0  # never a negative stamp


def test_the_kinds_are_the_messages() -> None:
    for name in ("COMPONENT", "SENSOR", "BATTERY", "LOCALIZATION", "LIGHTING", "COLLISION", "PROGRESS"):
        assert getattr(kinds, name) == getattr(ObservationMsg, name)


def test_the_battery_probe_reads_back_what_the_simulator_publishes() -> None:
    for charge in (180_000.0, 36_500.0, 1_000.0):
        msg = deserialize_message(serialize_message(battery_message(charge, 180_000.0, 3)), BatteryState)
        [seen] = BatteryMonitor().on_reading(BatteryReading(msg.charge, msg.capacity, msg.design_capacity,
                                                            msg.percentage, stamp_ns(msg.header.stamp)))
        assert math.isclose(seen.value, charge, rel_tol=1e-6)
        assert seen.state == ("low" if charge < 36_000.0 else "ok")


def test_malformed_scans_and_marker_frames_are_named() -> None:
    good = LaserScan(angle_min=-1.0, angle_max=1.0, angle_increment=0.5, ranges=[1.0, math.inf, math.nan, 2.0, 3.0])
    assert scan_problem(good) is None  # inf (no return) and NaN (bad beam) are a scan's own business
    assert "ranges" in str(scan_problem(LaserScan(angle_min=-1.0, angle_max=1.0, angle_increment=0.5, ranges=[1.0])))
    assert "angles" in str(scan_problem(LaserScan(angle_min=math.nan, angle_max=1.0, angle_increment=0.5)))
    assert "angles" in str(scan_problem(LaserScan(angle_min=0.0, angle_max=1.0, angle_increment=0.0)))
    assert markers_problem(MarkerDetectionArray(illuminance_lux=120.0)) is None
    assert "illuminance" in str(markers_problem(MarkerDetectionArray(illuminance_lux=math.nan)))
    frame = MarkerDetectionArray(illuminance_lux=1.0, detections=[MarkerDetection(marker_id=4, range_m=math.inf)])
    assert "marker 4" in str(markers_problem(frame))


def test_transition_events_are_subscribed_as_rclpy_lifecycle_nodes_publish_them(rclpy_context: Context) -> None:
    node = LifecycleNode("coadapt_test_lifecycle", context=rclpy_context)
    try:
        topic = "/coadapt_test_lifecycle/transition_event"
        assert wait_until(lambda: bool(node.get_publishers_info_by_topic(topic)), 10.0)
        offered = node.get_publishers_info_by_topic(topic)[0].qos_profile
        ours = transition_event_qos()
        assert (offered.reliability, offered.durability) == (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE)
        assert (ours.reliability, ours.durability) == (offered.reliability, offered.durability)
    finally:
        node.destroy_node()
    assert rclpy.ok(context=rclpy_context)
