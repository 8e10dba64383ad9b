"""The robot_sim node in its own process, over DDS: the clock and every device faster than real
time with stamps that never go back, odometry with TF, driving on cmd_vel, perturbations by
service and by topic, collisions, namespacing, and bad input (parameters at start-up and at run
time, messages) refused by name while the node keeps running. The devices run because their
real driver nodes, hosted in the test process, are active (test_robot_components.py starts
them as processes and switches them)."""

from __future__ import annotations

import itertools
import math
import threading
import time
from collections.abc import Callable
from typing import Any

import pytest
from coadapt_msgs.msg import Collision, MarkerDetectionArray, Perturbation, PerturbationEvent
from coadapt_msgs.srv import InjectPerturbation
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.context import Context
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, LaserScan
from tf2_msgs.msg import TFMessage

from robot_sim.ros_conversions import time_ns
from ros_interfaces import qos as ros_qos
from tests.integration.robot_parts import activate, host_drivers, start_sim
from tests.integration.ros_env import ChildProcess, RosTest, Spinner, wait_until

TIMEOUT_S = 30.0
DEVICES = ("lidar", "kinect", "camera", "headlamp")

# name -> (type, topic relative to the robot's namespace, QoS helper)
TOPICS: dict[str, tuple[Any, str, Callable[[], Any]]] = {
    "clock": (Clock, "/clock", ros_qos.clock_qos),
    "odom": (Odometry, "odom", ros_qos.state_qos),
    "tf": (TFMessage, "/tf", ros_qos.tf_qos),
    "tf_static": (TFMessage, "/tf_static", ros_qos.tf_static_qos),
    "truth": (PoseStamped, "ground_truth/pose", ros_qos.sensor_data_qos),
    "lidar": (LaserScan, "device/lidar/scan", ros_qos.sensor_data_qos),
    "kinect": (LaserScan, "device/kinect/depth", ros_qos.sensor_data_qos),
    "markers": (MarkerDetectionArray, "device/camera/image", ros_qos.sensor_data_qos),
    "battery": (BatteryState, "battery_state", ros_qos.state_qos),
    "collisions": (Collision, "collisions", ros_qos.event_qos),
}


def start_node(ros: RosTest, *params: str, rtf: str = "10.0", remaps: tuple[str, ...] = ()) -> ChildProcess:
    return start_sim(ros, *params, rtf=rtf, remaps=remaps)


def stamp_of(msg: Any) -> int:
    if isinstance(msg, Clock):
        return time_ns(msg.clock)
    if isinstance(msg, TFMessage):
        return time_ns(msg.transforms[0].header.stamp)
    return time_ns(msg.header.stamp)


class Listener:
    """Every message's stamp and the latest message per topic, filled by the spinner thread."""

    def __init__(self, node: Any, namespace: str = "") -> None:
        self.latest: dict[str, Any] = {}
        self.stamps: dict[str, list[int]] = {name: [] for name in TOPICS}
        self.lock = threading.Lock()
        for name, (kind, topic, qos) in TOPICS.items():
            full = topic if topic.startswith("/") else f"{namespace}/{topic}"
            node.create_subscription(kind, full, self._store(name), qos())

    def _store(self, name: str) -> Callable[[Any], None]:
        def callback(msg: Any) -> None:
            with self.lock:
                self.latest[name] = msg
                self.stamps[name].append(stamp_of(msg))
        return callback

    def has(self, *names: str) -> bool:
        with self.lock:
            return all(n in self.latest for n in names)

    def count(self, name: str) -> int:
        with self.lock:
            return len(self.stamps[name])

    def get(self, name: str) -> Any:
        with self.lock:
            return self.latest[name]

    def sim_time(self) -> float:
        return stamp_of(self.get("clock")) / 1e9

    def stamp(self, name: str) -> float:
        return stamp_of(self.get(name)) / 1e9


def call(client: Any, perturbation: Any) -> Any:
    done = threading.Event()
    future = client.call_async(InjectPerturbation.Request(perturbation=perturbation))
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(TIMEOUT_S), "no response from inject_perturbation"
    return future.result()


def set_parameter(client: Any, name: str, value: ParameterValue) -> Any:
    done = threading.Event()
    future = client.call_async(SetParameters.Request(parameters=[ParameterMsg(name=name, value=value)]))
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(TIMEOUT_S), "no response from set_parameters"
    (result,) = future.result().results
    return result


def test_node_publishes_drives_and_takes_perturbations(ros: RosTest, rclpy_context: Context,
                                                        spinner: Spinner) -> None:
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    listener = Listener(node)
    events: list[Any] = []
    node.create_subscription(PerturbationEvent, "/perturbation_events", events.append, ros_qos.event_qos())
    cmd_vel = node.create_publisher(Twist, "/cmd_vel", ros_qos.command_qos())
    client = node.create_client(InjectPerturbation, "/inject_perturbation")
    host_drivers(spinner, DEVICES)
    sim = start_node(ros)
    assert wait_until(lambda: listener.has("clock"), TIMEOUT_S), ros.logs()
    activate(node, DEVICES)
    assert wait_until(lambda: listener.has("clock", "lidar", "kinect", "markers", "truth", "battery", "odom",
                                           "tf", "tf_static"), TIMEOUT_S), \
        f"topics missing: {sorted(listener.latest)}\n{ros.logs()}"

    # faster than real time: simulated time runs ahead of the wall clock
    wall, simulated = time.monotonic(), listener.sim_time()
    assert wait_until(lambda: listener.sim_time() - simulated >= 5.0, TIMEOUT_S)
    assert (listener.sim_time() - simulated) / (time.monotonic() - wall) > 3.0
    scan = listener.get("lidar")
    assert len(scan.ranges) == 181 and scan.range_max == pytest.approx(8.0, rel=1e-6)
    assert scan.header.frame_id == "lidar"
    assert min(scan.ranges) < 1.5, "the corridor walls are in view"
    assert math.inf in scan.ranges, "beams down the corridor see nothing within 8 m (REP 117: +inf)"
    battery = listener.get("battery")
    assert 0.0 < battery.percentage <= 1.0 and math.isnan(battery.voltage)
    static = listener.get("tf_static")
    assert {(t.header.frame_id, t.child_frame_id) for t in static.transforms} == {
        ("base_link", "lidar"), ("base_link", "kinect"), ("base_link", "camera")}

    # /cmd_vel drives the robot: its ground-truth pose and its odometry move along the corridor
    start = listener.get("truth").pose.position
    odom_start = listener.get("odom").pose.pose.position
    forward = Twist()
    forward.linear.x = 0.3

    def moved() -> float:
        cmd_vel.publish(forward)
        here = listener.get("truth").pose.position
        return math.hypot(here.x - start.x, here.y - start.y)

    assert wait_until(lambda: moved() > 0.5, TIMEOUT_S), ros.logs()
    odom = listener.get("odom")
    assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "base_link")
    here = odom.pose.pose.position
    assert math.hypot(here.x - odom_start.x, here.y - odom_start.y) > 0.4
    assert odom.pose.covariance[0] > 0 and odom.pose.covariance[35] > 0
    (tf,) = listener.get("tf").transforms
    assert (tf.header.frame_id, tf.child_frame_id) == ("odom", "base_link")

    # a failed lidar stops publishing while the kinect goes on: no scan after the failure
    assert client.wait_for_service(timeout_sec=TIMEOUT_S)
    reply = call(client, Perturbation(kind=Perturbation.SENSOR_FAIL, target="lidar"))
    assert reply.accepted, reply.message
    failed_at = time_ns(reply.applied_at) / 1e9
    assert failed_at > 0
    assert wait_until(lambda: bool(events), TIMEOUT_S), "an injected perturbation is on perturbation_events too"
    assert (events[0].accepted, events[0].handled_by, events[0].perturbation.target) == (True, "robot_sim", "lidar")
    assert wait_until(lambda: listener.stamp("kinect") > failed_at + 2.0, TIMEOUT_S)
    assert listener.stamp("lidar") <= failed_at

    # bad requests are refused by name, and the node keeps running
    bad = call(client, Perturbation(kind="earthquake"))
    assert not bad.accepted and "unknown perturbation 'earthquake'" in bad.message
    assert (bad.applied_at.sec, bad.applied_at.nanosec) == (0, 0)
    worse = call(client, Perturbation(kind=Perturbation.LIGHTS_OFF, target="sun"))
    assert not worse.accepted and "unknown light 'sun'" in worse.message
    nan = Twist()
    nan.linear.x = math.nan
    cmd_vel.publish(nan)
    before = listener.sim_time()
    assert wait_until(lambda: listener.sim_time() > before + 2.0, TIMEOUT_S), "the node stopped"
    assert sim.alive()
    assert ros.stop(sim) == 0, ros.logs()
    log = sim.output()
    assert "rejected perturbation 'earthquake'" in log and "non-finite velocity" in log


def test_clock_and_every_stamp_never_go_back(ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    """As fast as it can, over thousands of messages and a few hundred whole seconds: on main,
    /clock and the stamps jumped back a second at many whole seconds."""
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    listener = Listener(node)
    # the drivers only switch the devices on here; on sim time they would take thousands of
    # /clock messages a second in this process as well
    host_drivers(spinner, DEVICES, use_sim_time=False)
    sim = start_node(ros, rtf="0.0")
    assert wait_until(lambda: listener.has("clock"), TIMEOUT_S), ros.logs()
    activate(node, DEVICES)
    assert wait_until(lambda: listener.count("clock") >= 3000 and listener.count("lidar") >= 100,
                      TIMEOUT_S * 2), f"{ {n: listener.count(n) for n in TOPICS} }\n{ros.logs()}"
    assert ros.stop(sim) == 0, ros.logs()
    with listener.lock:
        stamps = {name: list(s) for name, s in listener.stamps.items()}
    assert stamps["clock"][-1] - stamps["clock"][0] > 100 * 10**9, "crossed at least 100 whole seconds"
    for name in ("clock", "odom", "tf", "truth", "lidar", "kinect", "markers", "battery"):
        s = stamps[name]
        assert len(s) > 10, name
        back = [(a, b) for a, b in itertools.pairwise(s) if b < a]
        assert not back, f"{name}: {len(back)} stamps went back, first {back[0]}"


def test_perturbation_topic_and_collisions(ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    """A box placed ahead of the robot over /perturbation is hit when it drives on: /collisions
    names the box, in the map frame; a perturbation in another frame, of an unknown kind or with
    a NaN is logged and refused, and the node keeps running."""
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    listener = Listener(node)
    cmd_vel = node.create_publisher(Twist, "/cmd_vel", ros_qos.command_qos())
    perturb = node.create_publisher(Perturbation, "/perturbation", ros_qos.command_qos())
    sim = start_node(ros, rtf="5.0")
    assert wait_until(lambda: listener.has("truth", "clock") and perturb.get_subscription_count() > 0,
                      TIMEOUT_S), ros.logs()

    bad_frame = Perturbation(kind=Perturbation.BATTERY_SET, value=1000.0)
    bad_frame.header.frame_id = "odom"
    perturb.publish(bad_frame)
    perturb.publish(Perturbation(kind="earthquake"))
    perturb.publish(Perturbation(kind=Perturbation.OBSTACLE_PLACE, target="nan_box", x=math.nan))
    assert sim.wait_for_output("rejected perturbation 'obstacle_place'", TIMEOUT_S), ros.logs()
    log = sim.output()
    assert "header.frame_id: must be 'map' (or empty), got 'odom'" in log
    assert "unknown perturbation 'earthquake'" in log and "x: must be a finite number" in log
    refused_by = listener.sim_time()
    assert wait_until(lambda: listener.has("battery") and listener.stamp("battery") > refused_by, TIMEOUT_S)
    assert listener.get("battery").percentage > 0.5, "the battery_set in frame 'odom' was not applied"

    pose = listener.get("truth").pose
    yaw = 2 * math.atan2(pose.orientation.z, pose.orientation.w)
    box = Perturbation(kind=Perturbation.OBSTACLE_PLACE, target="box_1", x=pose.position.x + 0.9 * math.cos(yaw),
                       y=pose.position.y + 0.9 * math.sin(yaw), value=0.4)
    box.header.frame_id = "map"
    perturb.publish(box)
    assert sim.wait_for_output("obstacle box_1", TIMEOUT_S), ros.logs()
    forward = Twist()
    forward.linear.x = 0.35

    def hit() -> bool:
        cmd_vel.publish(forward)
        return listener.has("collisions")

    assert wait_until(hit, TIMEOUT_S), ros.logs()
    collision = listener.get("collisions")
    assert collision.what == "box_1" and collision.header.frame_id == "map"
    assert math.hypot(collision.x - box.x, collision.y - box.y) < 0.5
    assert collision.harmful == (collision.speed_mps >= 0.25)
    assert 0 < stamp_of(collision) <= stamp_of(listener.get("clock"))
    before = listener.sim_time()
    assert wait_until(lambda: listener.sim_time() > before + 1.0, TIMEOUT_S), "the node stopped"
    assert ros.stop(sim) == 0, ros.logs()


def test_namespaced_robot_and_run_time_parameters(ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    """`-r __ns:=/robot1` moves every topic and service under /robot1 (the clock and TF stay
    global; frame_prefix tells its frames apart); run-time parameter changes are checked as the
    initial values are, and read-only ones cannot change."""
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    listener = Listener(node, namespace="/robot1")
    client = node.create_client(InjectPerturbation, "/robot1/inject_perturbation")
    parameters = node.create_client(SetParameters, "/robot1/robot_sim/set_parameters")
    host_drivers(spinner, ["lidar"], namespace="/robot1")
    sim = start_node(ros, "frame_prefix:=robot1/", remaps=("__ns:=/robot1",))
    assert wait_until(lambda: listener.has("clock"), TIMEOUT_S), ros.logs()
    activate(node, ["lidar"], namespace="/robot1")
    assert wait_until(lambda: listener.has("clock", "odom", "lidar", "tf_static"), TIMEOUT_S), ros.logs()
    assert listener.get("odom").child_frame_id == "robot1/base_link"
    assert listener.get("lidar").header.frame_id == "robot1/lidar"
    assert {t.child_frame_id for t in listener.get("tf_static").transforms} == {
        "robot1/lidar", "robot1/kinect", "robot1/camera"}
    assert client.wait_for_service(timeout_sec=TIMEOUT_S)
    assert call(client, Perturbation(kind=Perturbation.SENSOR_FAIL, target="kinect")).accepted

    assert parameters.wait_for_service(timeout_sec=TIMEOUT_S)
    double = ParameterType.PARAMETER_DOUBLE
    negative = set_parameter(parameters, "real_time_factor", ParameterValue(type=double, double_value=-1.0))
    assert not negative.successful and "real_time_factor" in negative.reason
    fixed = set_parameter(parameters, "battery_mwh", ParameterValue(type=double, double_value=100.0))
    assert not fixed.successful
    slower = set_parameter(parameters, "real_time_factor", ParameterValue(type=double, double_value=2.0))
    assert slower.successful, slower.reason
    assert ros.stop(sim) == 0, ros.logs()


@pytest.mark.parametrize(("param", "says"), [
    ("battery_mwh:=999999.0", "battery_mwh: must be within -1..180000, got 999999"),
    ("real_time_factor:=-1.0", "real_time_factor: must be within 0..1000, got -1"),
    ("seed:=abc", "seed: must be an integer, got 'abc'"),
    ("map:=/nonexistent/map.json", "cannot read map file"),
])
def test_bad_start_up_parameter_exits_2_with_one_line(ros: RosTest, param: str, says: str) -> None:
    sim = start_node(ros, param)
    assert wait_until(lambda: not sim.alive(), TIMEOUT_S)
    assert sim.stop() == 2
    lines = [line for line in sim.output().splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("robot_sim: error: ") and says in lines[0], lines
    assert "Traceback" not in sim.output()


def test_perturbations_are_off_unless_enabled(ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    client = node.create_client(InjectPerturbation, "/inject_perturbation")
    sim = start_node(ros, "perturbations_enabled:=false")
    assert client.wait_for_service(timeout_sec=TIMEOUT_S), ros.logs()
    reply = call(client, Perturbation(kind=Perturbation.SENSOR_FAIL, target="lidar"))
    assert not reply.accepted and "perturbations are disabled" in reply.message
    assert node.count_subscribers("/perturbation") == 0, "the perturbation topic is not even listened to"
    assert ros.stop(sim) == 0, ros.logs()
