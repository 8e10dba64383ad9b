"""The QoS profiles of the project's topics, by what the data is, so that every publisher and
every subscriber (simulator, components, probes, manager, their tests) picks the same one by name.

- sensor data (scans, marker frames, ground truth): best effort, keep the last 5, volatile, as
  rclpy's qos_profile_sensor_data: a late reading is worth less than the next one;
- state (odometry, battery): reliable, keep the last 10;
- events (collisions): reliable, keep the last 100, so none is lost to a burst;
- clock: reliable, keep the last 10 (rclpy's TimeSource subscribes best effort, which matches);
- latched (building lights, execution and mission status): reliable, transient local, keep the
  last 1, so a node that starts (or restarts) late still gets the current value;
- heartbeats: best effort, keep the last 20 (a lost beat is replaced by the next one);
- tf: as tf2_ros' broadcasters: /tf reliable, keep the last 100; /tf_static reliable,
  transient local, keep the last 1 (a late listener still gets the fixed frames).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data


def sensor_data_qos() -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=qos_profile_sensor_data.depth,
                      reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE)


def _reliable(depth: int, durability: DurabilityPolicy = DurabilityPolicy.VOLATILE) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=durability)


def state_qos() -> QoSProfile:
    return _reliable(10)


def event_qos() -> QoSProfile:
    return _reliable(100)


def clock_qos() -> QoSProfile:
    return _reliable(10)


def command_qos() -> QoSProfile:
    """/cmd_vel and /perturbation: reliable, keep the last 10."""
    return state_qos()


def tf_qos() -> QoSProfile:
    return _reliable(100)


def tf_static_qos() -> QoSProfile:
    return _reliable(1, DurabilityPolicy.TRANSIENT_LOCAL)


def latched_qos() -> QoSProfile:
    return _reliable(1, DurabilityPolicy.TRANSIENT_LOCAL)


def heartbeat_qos() -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)
