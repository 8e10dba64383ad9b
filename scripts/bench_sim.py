"""Benchmark the simulator: real-time factor of the pure simulation with every sensor active,
with the robot's software (localization and navigation) as well, and of the ROS node
publishing everything at its sensors' rates; and the cost of one amcl scan update (300
particles, 30 beams). Targets on a 2-core machine: pure >= 50x, ROS node >= 10x, a scan
update <= 10 ms median.

    .venv/bin/python scripts/bench_sim.py [--seconds S] [--ros-seconds S] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import replace
from typing import Any

from evaluation.machine import cpu_model
from robot_sim.localization import AMCL_PARAMS, ScanLocalizer, likelihood_field_for
from robot_sim.mission import start_pose, traverse
from robot_sim.observations import Pose
from robot_sim.simulation import Simulation
from world_description import load_map
from world_description.resources import default_map_path

ALL_SENSORS = frozenset({"lidar", "kinect", "camera", "headlamp"})
PATH = ["w28", "w8", "w11", "w12", "w13", "w14", "w15", "w16"]
PURE_TARGET, ROS_TARGET, SCAN_UPDATE_TARGET_MS = 50.0, 10.0, 10.0



def pure_rtf(seconds: float) -> float:
    """Physics and all four sensors, the robot driving a long corridor loop."""
    world = load_map(default_map_path())
    sim = Simulation(world, start_pose(world, PATH), seed=1)
    sim.set_enabled(ALL_SENSORS)
    sim.command(0.35, 0.05)
    started = time.perf_counter()
    sim.run_for(seconds)
    return seconds / (time.perf_counter() - started)


def software_rtf() -> tuple[float, float]:
    """A whole traversal with amcl on the lidar and navigation, every sensor powered."""
    world = load_map(default_map_path())
    started = time.perf_counter()
    result = traverse(world, PATH, ALL_SENSORS | {"amcl", "laserscan_nodelet", "marker_recognizer"}, 0.68, seed=1)
    return result.time_s / (time.perf_counter() - started), result.time_s


def scan_update_ms(updates: int = 200) -> float:
    """Median wall time of one amcl correction on the default building: the lidar's scan, the
    cloud moved 1 cm before each update (thresholds at zero, so every update corrects)."""
    world = load_map(default_map_path())
    start = start_pose(world, PATH)
    sim = Simulation(world, start, seed=1)
    sim.set_enabled({"lidar"})
    sim.run_for(0.2)
    scan = sim.readings.lidar
    assert scan is not None
    params = replace(AMCL_PARAMS, update_min_d_m=0.0, update_min_a_rad=0.0)
    localizer = ScanLocalizer(likelihood_field_for(world), params, rng=0, initial_pose=start)
    odom, times = Pose(0.0, 0.0, 0.0), []
    for i in range(updates):
        moved = Pose(odom.x + 0.01, 0.0, 0.0)
        localizer.predict(odom, moved, 0.2 + 0.01 * i)
        odom = moved
        started = time.perf_counter()
        corrected = localizer.update(replace(scan, stamp_s=0.2 + 0.01 * i))
        times.append(time.perf_counter() - started)
        if not corrected:
            raise RuntimeError("the scan update was not applied: nothing was measured")
    return 1000.0 * statistics.median(times)


ROS_PROBE = r"""
import json, sys, time, rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from coadapt_msgs.msg import MarkerDetectionArray
from robot_sim.components.drivers import Driver
from robot_sim.devices import DEVICE_TOPICS
from ros_interfaces.qos import clock_qos, sensor_data_qos
rclpy.init()
executor = SingleThreadedExecutor()
node = Node("bench_probe")
executor.add_node(node)
# the devices sense only while their drivers are active and alive: the four drivers, here
drivers = [Driver(name, parameter_overrides=[Parameter("component", value=name), Parameter("use_sim_time", value=True)])
           for name in ("lidar", "kinect", "camera", "headlamp")]
for driver in drivers:
    executor.add_node(driver)
counts = {"lidar": 0, "kinect": 0, "camera": 0}
clock = []
node.create_subscription(Clock, "/clock", lambda m: clock.append(m.clock.sec + m.clock.nanosec * 1e-9), clock_qos())
for name, kind in (("lidar", LaserScan), ("kinect", LaserScan), ("camera", MarkerDetectionArray)):
    node.create_subscription(kind, DEVICE_TOPICS[name], lambda m, n=name: counts.__setitem__(n, counts[n] + 1),
                             sensor_data_qos())
deadline = time.monotonic() + 30
while not clock and time.monotonic() < deadline:
    executor.spin_once(timeout_sec=0.05)
if not clock:
    print("{}"); sys.exit(1)
for driver in drivers:
    driver.trigger_activate()
while not all(counts.values()) and time.monotonic() < deadline:
    executor.spin_once(timeout_sec=0.05)
start_wall, start_sim = time.monotonic(), clock[-1]
for k in counts: counts[k] = 0
while time.monotonic() - start_wall < float(sys.argv[1]):
    executor.spin_once(timeout_sec=0.01)
wall, simulated = time.monotonic() - start_wall, clock[-1] - start_sim
print(json.dumps({"rtf": simulated / wall, "sim_s": simulated, "wall_s": wall,
                  "rates_hz_sim": {k: v / simulated for k, v in counts.items()}}))
executor.shutdown()
for n in [node, *drivers]:
    n.destroy_node()
rclpy.try_shutdown()
"""


def ros_rtf(seconds: float) -> dict[str, Any] | None:
    """The node at full speed (real_time_factor 0) with every device on, measured from /clock
    by a subscriber in another process that also receives every device topic and hosts the
    four drivers that switch the devices on."""
    try:
        import rclpy  # noqa: F401
    except ImportError:
        return None
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"),
           "ROS_DOMAIN_ID": os.environ.get("COADAPT_BENCH_DOMAIN", "91")}
    node = subprocess.Popen(
        [sys.executable, "-m", "robot_sim.node", "--ros-args", "-p", "real_time_factor:=0.0",
         "-p", "start_waypoint:=w11"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        probe = subprocess.run([sys.executable, "-c", ROS_PROBE, str(seconds)], env=env, capture_output=True,
                               text=True, timeout=seconds + 60)
        data: dict[str, Any] = json.loads(probe.stdout.strip().splitlines()[-1]) if probe.stdout.strip() else {}
        return data or None
    finally:
        node.terminate()
        try:
            node.wait(timeout=10)
        except subprocess.TimeoutExpired:
            node.kill()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=120.0, help="simulated seconds for the pure run")
    parser.add_argument("--ros-seconds", type=float, default=8.0, help="wall seconds for the ROS node run")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    pure = pure_rtf(args.seconds)
    with_software, mission_s = software_rtf()
    update_ms = scan_update_ms()
    ros = ros_rtf(args.ros_seconds)
    report = {
        "machine": {"cpu": cpu_model(), "cpus": os.cpu_count(), "platform": platform.platform(),
                    "python": platform.python_version()},
        "pure_rtf": pure, "pure_target": PURE_TARGET, "pure_pass": pure >= PURE_TARGET,
        "with_software_rtf": with_software, "mission_s": mission_s,
        "scan_update_ms": update_ms, "scan_update_target_ms": SCAN_UPDATE_TARGET_MS,
        "scan_update_pass": update_ms <= SCAN_UPDATE_TARGET_MS,
        "ros": ros, "ros_target": ROS_TARGET, "ros_pass": ros is not None and ros["rtf"] >= ROS_TARGET,
    }
    if args.json:
        print(json.dumps(report, indent=1))
        return 0
    print(f"CoAdapt simulator benchmark ({cpu_model()}, {os.cpu_count()} CPUs, Python {platform.python_version()})")
    print(f"  pure simulation, lidar + kinect + camera + headlamp: {pure:7.1f}x real time "
          f"(target >= {PURE_TARGET:g}x: {'PASS' if report['pure_pass'] else 'FAIL'})")
    print(f"  with amcl and navigation, a {mission_s:.0f} s mission:        {with_software:7.1f}x real time")
    print(f"  one amcl scan update (300 particles, 30 beams):     {update_ms:7.2f} ms median "
          f"(target <= {SCAN_UPDATE_TARGET_MS:g} ms: {'PASS' if report['scan_update_pass'] else 'FAIL'})")
    if ros is None:
        print("  ROS node: rclpy or coadapt_msgs not installed (scripts/install_ros.sh), skipped")
    else:
        rates = ", ".join(f"{k} {v:.1f} Hz" for k, v in ros["rates_hz_sim"].items())
        print(f"  ROS node publishing everything:                      {ros['rtf']:7.1f}x real time "
              f"(target >= {ROS_TARGET:g}x: {'PASS' if report['ros_pass'] else 'FAIL'}); received per "
              f"simulated second: {rates}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
