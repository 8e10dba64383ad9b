"""The probes' process over DDS: a real lifecycle component seen inactive, activated through its
`change_state` service, SIGKILLed (offline within 2 s: the figure is printed) and restarted
(a new instance) and shut down (finalized); battery, collision, lighting and localization
observations from real messages; bad messages dropped while the probes keep running; the
current state re-emitted once a second; sensor rates and mission progress in simulation time."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any

import rclpy
from coadapt_msgs.msg import Collision, Edge, LightingStatus
from coadapt_msgs.msg import Observation as ObservationMsg
from geometry_msgs.msg import PoseWithCovarianceStamped
from rclpy.context import Context
from rclpy.node import Node
from sensor_msgs.msg import BatteryState

from robot_sim.ros_conversions import battery_message
from ros_interfaces import qos
from tests.integration.robot_parts import Lifecycle
from tests.integration.ros_env import ChildProcess, RosTest, Spinner, wait_until

TIMEOUT_S = 30.0
OFFLINE_WITHIN_S = 2.0
CAPACITY_MWH = 180_000.0


class Observations:
    """Every observation the probes publish, with the steady time it arrived."""

    def __init__(self, node: Node) -> None:
        self.lock = threading.Lock()
        self.seen: list[tuple[float, ObservationMsg]] = []
        node.create_subscription(ObservationMsg, "observations", self._store, qos.state_qos())

    def _store(self, msg: ObservationMsg) -> None:
        with self.lock:
            self.seen.append((time.monotonic(), msg))

    def matching(self, predicate: Callable[[ObservationMsg], bool], after: float = 0.0) -> list[tuple[float, Any]]:
        with self.lock:
            return [(t, m) for t, m in self.seen if t >= after and predicate(m)]

    def wait(self, predicate: Callable[[ObservationMsg], bool], after: float = 0.0,
             timeout: float = TIMEOUT_S) -> tuple[float, Any]:
        assert wait_until(lambda: bool(self.matching(predicate, after)), timeout), "no such observation"
        return self.matching(predicate, after)[0]


def component(subject: str, state: str) -> Callable[[ObservationMsg], bool]:
    return lambda m: m.kind == "component" and m.subject == subject and m.state == state


def progress_at(waypoint: str) -> Callable[[ObservationMsg], bool]:
    return lambda m: m.kind == "progress" and m.subject == waypoint


def publish_until(publisher: Any, msg: Any, observations: Observations,
                  predicate: Callable[[ObservationMsg], bool]) -> tuple[float, Any]:
    """Publish `msg` at 10 Hz (as a localization would: the first may come before a latched
    message the probe needs) until an observation matches."""
    deadline = time.monotonic() + TIMEOUT_S
    while not observations.matching(predicate) and time.monotonic() < deadline:
        publisher.publish(msg)
        wait_until(lambda: bool(observations.matching(predicate)), 0.1)
    return observations.wait(predicate, timeout=0.0)


def start_probes(ros: RosTest, *params: str) -> ChildProcess:
    argv = ["probes", "--ros-args", "-p", "use_sim_time:=true"]
    for p in params:
        argv += ["-p", p]
    return ros.start("probes.nodes.host:main", name="probes", argv=argv)


def change_state(node: Node, target: str, label: str) -> bool:
    """Ask `target` for a transition by label. A killed instance's service stays on the graph for
    DDS's lease (20 s), so a request may go only to it, before the restarted instance's server
    is matched; and a reply can be lost while the transition was made. An unanswered request is
    therefore checked against the state reached before it is asked again (a transition is not
    idempotent: asked twice, `shutdown` fails from `finalized`)."""
    lifecycle = Lifecycle(node, target)
    try:
        assert lifecycle.wait_ready(), f"{target}: no lifecycle services"
        return lifecycle.transition(label)
    finally:
        node.destroy_client(lifecycle.change)
        node.destroy_client(lifecycle.get)


def test_a_component_is_seen_through_its_lifecycle_killed_offline_within_two_seconds_and_back(
        ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    probes = start_probes(ros, "watched:=[amcl,mrpt]")
    node = spinner.add_node(rclpy.create_node("coadapt_test_probes", context=rclpy_context))
    observations = Observations(node)
    amcl = ros.start("tests.integration.probe_component:main", name="amcl", node_name="amcl")

    _, inactive = observations.wait(component("amcl", "inactive"))
    assert inactive.probe == "liveness_probe" and len(inactive.items) == 1
    first_instance = inactive.items[0]
    assert change_state(node, "amcl", "activate")
    observations.wait(component("amcl", "active"))
    observations.wait(component("mrpt", "offline"))  # never came up: offline after the start-up grace

    killed = time.monotonic()
    ros.kill(amcl)
    arrived, offline = observations.wait(component("amcl", "offline"), after=killed, timeout=10.0)
    latency = arrived - killed
    print(f"SIGKILLed amcl seen offline after {latency:.3f} s (target {OFFLINE_WITHIN_S} s): {offline.detail}")
    assert latency < OFFLINE_WITHIN_S

    ros.start("tests.integration.probe_component:main", name="amcl-again", node_name="amcl")
    _, back = observations.wait(lambda m: component("amcl", "inactive")(m) and m.items[0] != first_instance,
                                after=arrived)
    assert back.items[0] != first_instance
    assert change_state(node, "amcl", "shutdown")  # as go_offline does after an unrecoverable error
    observations.wait(component("amcl", "finalized"), after=arrived)
    assert probes.alive()


def test_battery_collisions_lights_and_localization_become_observations(
        ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    probes = start_probes(ros, "watched:=[amcl]")
    node = spinner.add_node(rclpy.create_node("coadapt_test_feeds", context=rclpy_context))
    observations = Observations(node)
    battery = node.create_publisher(BatteryState, "battery_state", qos.state_qos())
    collisions = node.create_publisher(Collision, "collisions", qos.event_qos())
    lights = node.create_publisher(LightingStatus, "building/lights", qos.latched_qos())
    pose = node.create_publisher(PoseWithCovarianceStamped, "pose", qos.state_qos())
    assert wait_until(lambda: all(p.get_subscription_count() > 0 for p in (battery, collisions, lights, pose)),
                      TIMEOUT_S)

    status = LightingStatus(lights_off=["light7"], dark_edges=[Edge(a="w12", b="w11"), Edge(a="w3", b="w2")])
    status.header.stamp.sec = 42
    lights.publish(status)
    _, lit = observations.wait(lambda m: m.kind == "lighting")
    assert (lit.state, list(lit.items), lit.header.stamp.sec) == ("changed", ["w11|w12", "w2|w3"], 42)

    bad = battery_message(100_000.0, CAPACITY_MWH, 1_000_000_000)
    bad.charge, bad.capacity, bad.design_capacity = math.nan, math.nan, math.nan
    battery.publish(bad)  # tells nothing: dropped
    battery.publish(battery_message(30_000.0, CAPACITY_MWH, 2_000_000_000))
    got, low = observations.wait(lambda m: m.kind == "battery")
    assert (low.probe, low.state, low.header.stamp.sec) == ("battery_probe", "low", 2)
    assert math.isclose(low.value, 30_000.0, rel_tol=1e-6)  # BatteryState's charge is a float32
    # the current state again within about a second (for a manager that restarted)
    observations.wait(lambda m: m.kind == "battery" and m.state == "low", after=got + 0.5, timeout=5.0)

    hit = Collision(speed_mps=0.4, what="obstacle_3", x=1.5, y=-2.0, harmful=True)
    hit.header.stamp.sec = 50
    collisions.publish(hit)
    _, collided = observations.wait(lambda m: m.kind == "collision")
    assert (collided.subject, collided.state, collided.value, list(collided.items)) == (
        "obstacle_3", "harmful", 0.4, ["1.500", "-2.000"])

    estimate = PoseWithCovarianceStamped()
    estimate.pose.covariance[0] = math.nan
    pose.publish(estimate)  # NaN: dropped
    estimate.pose.covariance[0] = estimate.pose.covariance[7] = 0.01
    pose.publish(estimate)
    observations.wait(lambda m: m.kind == "localization" and m.state == "ok")
    estimate.pose.covariance[0] = estimate.pose.covariance[7] = 100.0  # what a lost localization publishes
    pose.publish(estimate)
    _, lost = observations.wait(lambda m: m.kind == "localization" and m.state == "lost")
    assert lost.value == 10.0

    assert probes.alive()
    assert wait_until(lambda: "rejected a message on pose" in probes.output(), 5.0)
    assert "rejected a message on battery_state" in probes.output()


class SimulatedFeeds:
    """Stands in for the simulator and a lidar driver: /clock at 2.5x real time, and a 10 Hz
    `scan` while `scanning` is set, from a thread of the test process."""

    STEP_S = 0.02
    SIM_STEP_NS = 50_000_000

    def __init__(self, node: Node) -> None:
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import LaserScan

        self._clock_type, self._scan_type = Clock, LaserScan
        self.clock = node.create_publisher(Clock, "/clock", qos.clock_qos())
        self.scan = node.create_publisher(LaserScan, "scan", qos.sensor_data_qos())
        self.sim_ns = 0
        self.scanning = threading.Event()
        self.malformed = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def __enter__(self) -> SimulatedFeeds:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)

    def _run(self) -> None:
        from builtin_interfaces.msg import Time

        while not self._stop.wait(self.STEP_S):
            self.sim_ns += self.SIM_STEP_NS
            stamp = Time(sec=self.sim_ns // 1_000_000_000, nanosec=self.sim_ns % 1_000_000_000)
            self.clock.publish(self._clock_type(clock=stamp))
            if self.sim_ns % 100_000_000 == 0 and self.scanning.is_set():
                scan = self._scan_type(angle_min=-1.0, angle_max=1.0, angle_increment=0.5, range_max=5.0,
                                       ranges=[1.0] * (3 if self.malformed.is_set() else 5))
                scan.header.stamp = stamp
                self.scan.publish(scan)


def test_sensor_rates_and_mission_progress_in_simulation_time(ros: RosTest, rclpy_context: Context,
                                                              spinner: Spinner) -> None:
    from coadapt_msgs.msg import MissionStatus

    from world_description import load_map
    from world_description.resources import default_map_path

    probes = start_probes(ros, "watched:=[lidar]", "stall_after_s:=3.0")
    node = spinner.add_node(rclpy.create_node("coadapt_test_sim", context=rclpy_context))
    observations = Observations(node)
    ros.start("tests.integration.probe_component:main", name="lidar", node_name="lidar")
    observations.wait(component("lidar", "inactive"))
    mission = node.create_publisher(MissionStatus, "mission/status", qos.latched_qos())
    pose = node.create_publisher(PoseWithCovarianceStamped, "pose", qos.state_qos())
    world = load_map(default_map_path())
    a, b, c = list(world.waypoints)[:3]

    with SimulatedFeeds(node) as feeds:
        feeds.scanning.set()
        assert change_state(node, "lidar", "activate")
        _, ok = observations.wait(lambda m: m.kind == "sensor" and m.subject == "lidar" and m.state == "ok")
        assert ok.probe == "sensor_probe" and 5.0 <= ok.value <= 15.0  # 10 Hz in simulation time
        feeds.malformed.set()  # scans that do not add up are not a live sensor
        _, silent = observations.wait(lambda m: m.kind == "sensor" and m.subject == "lidar" and m.state == "silent")
        assert list(silent.items) == ["scan"]
        assert silent.header.stamp.sec > 0  # stamped in simulation time
        assert wait_until(lambda: "rejected a message on scan" in probes.output(), 5.0)

        assert wait_until(lambda: pose.get_subscription_count() >= 2 and mission.get_subscription_count() > 0,
                          TIMEOUT_S)
        mission.publish(MissionStatus(state="executing", path=[a, b, c], start=a, target=c))
        for name in (a, b):
            estimate = PoseWithCovarianceStamped()
            estimate.pose.pose.position.x = world.waypoints[name].position.x + 0.2
            estimate.pose.pose.position.y = world.waypoints[name].position.y
            estimate.pose.covariance[0] = estimate.pose.covariance[7] = 0.01
            _, reached = publish_until(pose, estimate, observations, progress_at(name))
            assert (reached.probe, reached.state) == ("progress_probe", "reached")
            assert abs(reached.value - 0.2) < 1e-6
        _, stalled = observations.wait(lambda m: progress_at(c)(m) and m.state == "stalled")
        assert list(stalled.items) == [c]
    assert probes.alive()
