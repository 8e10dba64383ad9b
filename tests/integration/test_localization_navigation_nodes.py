"""The localization components (amcl, mrpt, aruco) and navigation as real processes over DDS with
the simulator: poses only while active and near the ground truth, lost said by the covariance,
a handover that starts the next localization where the last one left off, and navigation goals
that arrive, are preempted, cancelled and rejected, with its speed parameter checked."""

from __future__ import annotations

import itertools
import math
import statistics
import threading
from collections.abc import Callable
from typing import Any

import pytest
from coadapt_msgs.action import GoToWaypoint
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.context import Context
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from robot_sim.ros_conversions import time_ns
from ros_interfaces import qos as ros_qos
from ros_interfaces.action_client import OrderedActionClient
from ros_interfaces.conventions import LOST_VARIANCE_M2
from tests.integration.robot_parts import Lifecycle, activate, start_component
from tests.integration.ros_env import ChildProcess, RosTest, Spinner, wait_until

TIMEOUT_S = 60.0

# ---- the robot's devices (the one place to change when they change) ------------------------------
# The simulator produces a device's output while its driver is active: each test starts the
# drivers (and the relay the camera needs for markers) as processes and activates them.
# W1, W2: the start and a neighbour on the default map.
W1, W2, W8 = (6.0, 6.0), (12.0, 6.0), (6.0, 13.0)
PARTS_FOR = {"lidar": ("lidar",), "camera": ("camera", "marker_recognizer"), "headlamp": ("headlamp",)}


def start_simulator(ros: RosTest, spinner: Spinner, sensors: tuple[str, ...] = ("lidar",),
                    rtf: float = 5.0) -> ChildProcess:
    """The simulator at w1 facing w2, with `sensors` powered (their drivers started and active)."""
    import rclpy

    argv = ["robot_sim", "--ros-args", "-p", f"real_time_factor:={rtf}", "-p", "start_waypoint:=w1"]
    sim = ros.start("robot_sim.node:main", name="robot_sim", argv=argv)
    parts = [part for sensor in sensors for part in PARTS_FOR[sensor]]
    for part in parts:
        start_component(ros, part)
    activate(spinner.add_node(rclpy.create_node("coadapt_test_devices", context=spinner.context)), parts)
    return sim


def sensor_remaps(inputs: tuple[str, ...]) -> list[str]:
    """No remapping: components and drivers name the style's topics."""
    del inputs
    return []
# ------------------------------------------------------------------------------------------------


def start_localization(ros: RosTest, component: str, *params: str, inputs: tuple[str, ...] | None = None,
                       remaps: tuple[str, ...] = ()) -> ChildProcess:
    """A localization at the start pose unless `params` say otherwise."""
    feeds = inputs if inputs is not None else (("markers",) if component == "aruco" else ("scan",))
    argv = ["localization", "--ros-args", "-r", f"__node:={component}", "-p", f"component:={component}",
            "-p", "use_sim_time:=true", "-p", f"initial_x:={W1[0]}", "-p", f"initial_y:={W1[1]}",
            *sensor_remaps(feeds)]
    for p in params:
        argv += ["-p", p]
    for r in remaps:
        argv += ["-r", r]
    return ros.start("robot_sim.components.localization:main", name=component, argv=argv)


def start_navigation(ros: RosTest) -> ChildProcess:
    argv = ["navigation", "--ros-args", "-p", "use_sim_time:=true", *sensor_remaps(("scan",))]
    return ros.start("robot_sim.components.navigation:main", name="navigation", argv=argv)


def wait_for(future: Any, what: str, timeout: float = TIMEOUT_S) -> Any:
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(timeout), f"no answer: {what}"
    return future.result()


def ask(request: Callable[[], Any], what: str, timeout: float = TIMEOUT_S) -> Any:
    """The answer to an action request of an OrderedActionClient (rclpy's own drops an answer
    the spinner thread takes before the request is recorded: a rejection comes back in
    milliseconds)."""
    return wait_for(request(), what, timeout)


def yaw_of(msg: Any) -> float:
    q = msg.orientation
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class Robot:
    """The test's view: clock, ground truth and every `pose` (who sent it unknown, as on the wire),
    and clients for the components' lifecycles and the simulator's cmd_vel."""

    def __init__(self, node: Any) -> None:
        self.node = node
        self.lock = threading.Lock()
        self.clock_s = 0.0
        self.truth: Any = None
        self.poses: list[PoseWithCovarianceStamped] = []
        self.twists: list[Twist] = []
        node.create_subscription(Clock, "/clock", self._on_clock, ros_qos.clock_qos())
        node.create_subscription(PoseStamped, "/ground_truth/pose", self._on_truth, ros_qos.sensor_data_qos())
        node.create_subscription(PoseWithCovarianceStamped, "/pose", self._on_pose, ros_qos.state_qos())
        node.create_subscription(Twist, "/cmd_vel", self._on_twist, ros_qos.command_qos())
        self.cmd_vel = node.create_publisher(Twist, "/cmd_vel", ros_qos.command_qos())
        self._lifecycle: dict[str, Any] = {}

    def _on_clock(self, msg: Clock) -> None:
        with self.lock:
            self.clock_s = time_ns(msg.clock) / 1e9

    def _on_truth(self, msg: PoseStamped) -> None:
        with self.lock:
            self.truth = msg.pose

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        with self.lock:
            self.poses.append(msg)

    def _on_twist(self, msg: Twist) -> None:
        with self.lock:
            self.twists.append(msg)

    def now(self) -> float:
        with self.lock:
            return self.clock_s

    def pose_count(self) -> int:
        with self.lock:
            return len(self.poses)

    def last_pose(self) -> PoseWithCovarianceStamped:
        with self.lock:
            return self.poses[-1]

    def pose_now(self) -> PoseWithCovarianceStamped:
        """The first pose stamped at the current sim time or later: with the robot standing, the
        one to compare with where it is (one still on its way from when it moved is not)."""
        since_ns = int(self.now() * 1e9)

        def fresh() -> PoseWithCovarianceStamped | None:
            with self.lock:
                return next((p for p in reversed(self.poses) if time_ns(p.header.stamp) >= since_ns), None)
        assert wait_until(lambda: fresh() is not None, TIMEOUT_S), "no pose since the robot stopped"
        pose = fresh()
        assert pose is not None
        return pose

    def poses_since(self, index: int) -> list[PoseWithCovarianceStamped]:
        with self.lock:
            return self.poses[index:]

    def error_m(self, msg: PoseWithCovarianceStamped) -> float:
        """How far a published pose is from where the robot truly is now."""
        with self.lock:
            truth = self.truth.position
        p = msg.pose.pose.position
        return math.hypot(p.x - truth.x, p.y - truth.y)

    def distance_to(self, xy: tuple[float, float]) -> float:
        with self.lock:
            truth = self.truth.position
        return math.hypot(xy[0] - truth.x, xy[1] - truth.y)

    def wait_sim(self, seconds: float) -> None:
        """Let `seconds` of simulated time pass."""
        until = self.now() + seconds
        assert wait_until(lambda: self.now() >= until, TIMEOUT_S), "simulated time stopped"

    def change_state(self, component: str, label: str) -> bool:
        """A lifecycle transition by label (rclpy 7.1.6 is safe by label only)."""
        if component not in self._lifecycle:
            lifecycle = Lifecycle(self.node, component)
            assert lifecycle.wait_ready(TIMEOUT_S), f"{component} has no lifecycle services"
            self._lifecycle[component] = lifecycle
        return bool(self._lifecycle[component].transition(label))

    def send_bad_messages(self, scan_topic: str) -> None:
        """A scan whose ranges do not match its angles, and odometry that is not a number."""
        scan = LaserScan(angle_min=-1.0, angle_max=1.0, angle_increment=0.01, range_min=0.1, range_max=8.0)
        scan.ranges = [1.0, math.nan, 2.0]
        scan.header.stamp.sec = 10**6  # newer than anything: it would be used if it were taken
        odom = Odometry()
        odom.pose.pose.position.x = math.nan
        scans = self.node.create_publisher(LaserScan, f"/{scan_topic}", ros_qos.sensor_data_qos())
        odoms = self.node.create_publisher(Odometry, "/odom", ros_qos.state_qos())
        assert wait_until(lambda: scans.get_subscription_count() > 0 and odoms.get_subscription_count() > 0,
                          TIMEOUT_S)
        for _ in range(3):
            scans.publish(scan)
            odoms.publish(odom)

    def drive(self, v: float, until: Callable[[], bool]) -> None:
        forward = Twist()
        forward.linear.x = v

        def step() -> bool:
            self.cmd_vel.publish(forward)
            return until()

        assert wait_until(step, TIMEOUT_S)
        stop = Twist()
        for _ in range(3):
            self.cmd_vel.publish(stop)


def robot_view(rclpy_context: Context, spinner: Spinner) -> Robot:
    import rclpy

    robot = Robot(spinner.add_node(rclpy.create_node("coadapt_test_view", context=rclpy_context)))
    assert wait_until(lambda: robot.truth is not None and robot.now() > 0.0, TIMEOUT_S), "no simulator"
    return robot


def wait_until_sim(robot: Robot, seconds: float, predicate: Callable[[], bool]) -> bool:
    """Whether `predicate` holds within `seconds` of simulated time (and a wall-time cap)."""
    until = robot.now() + seconds
    return wait_until(lambda: predicate() or robot.now() >= until, TIMEOUT_S) and predicate()


def assert_silent_for(robot: Robot, seconds: float) -> None:
    """No pose at all for `seconds` of simulated time."""
    count = robot.pose_count()
    robot.wait_sim(seconds)
    assert robot.pose_count() == count, [p.header.stamp for p in robot.poses_since(count)]


def test_amcl_publishes_near_the_truth_only_while_active(ros: RosTest, rclpy_context: Context,
                                                         spinner: Spinner) -> None:
    start_simulator(ros, spinner)
    amcl = start_localization(ros, "amcl")
    robot = robot_view(rclpy_context, spinner)
    assert amcl.wait_for_output("odometry heard", TIMEOUT_S), ros.logs()
    assert_silent_for(robot, 2.0)

    assert robot.change_state("amcl", "activate")
    assert wait_until_sim(robot, 20.0, lambda: robot.pose_count() >= 10), ros.logs()
    first = robot.pose_count()
    robot.wait_sim(4.0)
    poses = robot.poses_since(first)
    stamps = [time_ns(p.header.stamp) / 1e9 for p in poses]
    spacing = statistics.median(b - a for a, b in itertools.pairwise(stamps))
    assert spacing == pytest.approx(0.2, abs=0.03), f"poses {spacing} s apart in sim time: not 5 Hz"
    assert 12 <= len(poses) <= 24, f"{len(poses)} poses in 4 s of sim time"
    last = poses[-1]
    assert last.header.frame_id == "map"
    assert robot.error_m(last) < 0.3, ros.logs()
    assert abs(yaw_of(last.pose.pose)) < 0.15  # w1 faces w2, due east
    assert last.pose.covariance[0] < 0.25 and last.pose.covariance[7] < 0.25

    # it tracks the robot driving along the corridor
    robot.drive(0.4, lambda: robot.distance_to(W1) > 2.0)
    robot.wait_sim(1.0)
    assert robot.error_m(robot.pose_now()) < 0.3, ros.logs()

    # bad messages are logged and dropped; it keeps localizing
    robot.send_bad_messages("scan")
    assert amcl.wait_for_output("dropped a bad message", TIMEOUT_S), ros.logs()
    count = robot.pose_count()
    robot.wait_sim(1.0)
    assert robot.pose_count() > count and robot.error_m(robot.last_pose()) < 0.3, ros.logs()

    assert robot.change_state("amcl", "deactivate")
    robot.wait_sim(0.5)  # what was on its way
    assert_silent_for(robot, 2.0)
    assert not robot.change_state("amcl", "deactivate"), "an invalid transition is refused"
    assert amcl.alive()
    assert ros.stop(amcl) == 0, ros.logs()


def test_aruco_localizes_from_markers(ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    start_simulator(ros, spinner, sensors=("camera", "headlamp"))
    aruco = start_localization(ros, "aruco")
    robot = robot_view(rclpy_context, spinner)
    assert aruco.wait_for_output("odometry heard", TIMEOUT_S), ros.logs()
    assert_silent_for(robot, 1.0)
    assert robot.change_state("aruco", "activate")
    robot.drive(0.3, lambda: robot.distance_to(W1) > 1.5)
    assert wait_until_sim(robot, 20.0, lambda: robot.pose_count() >= 10), ros.logs()
    robot.wait_sim(0.5)  # at rest
    last = robot.pose_now()
    assert last.pose.covariance[0] < LOST_VARIANCE_M2, "markers in view: not lost"
    assert robot.error_m(last) < 0.5, ros.logs()
    assert robot.change_state("aruco", "deactivate")
    robot.wait_sim(0.5)
    assert_silent_for(robot, 1.5)


def test_a_localization_without_observations_says_it_is_lost(ros: RosTest, rclpy_context: Context,
                                                              spinner: Spinner) -> None:
    """mrpt fed no scans (its input remapped to a silent topic) dead-reckons, then, past its
    timeout, publishes the pose with the lost variance."""
    start_simulator(ros, spinner)
    mrpt = start_localization(ros, "mrpt", inputs=(), remaps=("scan:=nobody/scan",))
    robot = robot_view(rclpy_context, spinner)
    assert mrpt.wait_for_output("odometry heard", TIMEOUT_S), ros.logs()
    assert robot.change_state("mrpt", "activate")
    assert wait_until_sim(robot, 20.0, lambda: robot.pose_count() > 0), ros.logs()
    assert robot.poses_since(0)[0].pose.covariance[0] < LOST_VARIANCE_M2, "not lost at the start"
    assert wait_until_sim(robot, 10.0, lambda: robot.last_pose().pose.covariance[0] >= LOST_VARIANCE_M2), \
        ros.logs()
    lost = robot.last_pose().pose.covariance
    assert lost[7] >= LOST_VARIANCE_M2
    assert robot.error_m(robot.last_pose()) < 0.3, "lost, the pose is still the dead-reckoned one"


def test_handover_starts_the_next_localization_where_the_last_left_off(ros: RosTest, rclpy_context: Context,
                                                                        spinner: Spinner) -> None:
    """mrpt's own parameters put it 30 m away; activated after amcl (and after the robot drove
    on between), it starts from amcl's last pose carried forward by odometry."""
    start_simulator(ros, spinner)
    amcl = start_localization(ros, "amcl")
    mrpt = start_localization(ros, "mrpt", "initial_x:=36.0", "initial_theta:=3.0")
    robot = robot_view(rclpy_context, spinner)
    assert amcl.wait_for_output("odometry heard", TIMEOUT_S), ros.logs()
    assert mrpt.wait_for_output("odometry heard", TIMEOUT_S), ros.logs()
    assert robot.change_state("amcl", "activate")
    assert wait_until_sim(robot, 20.0, lambda: robot.pose_count() >= 5), ros.logs()
    assert mrpt.wait_for_output("hearing estimates on pose", TIMEOUT_S), ros.logs()
    assert robot.change_state("amcl", "deactivate")
    robot.wait_sim(0.5)
    handed = robot.last_pose()
    assert robot.error_m(handed) < 0.3

    robot.drive(0.4, lambda: robot.distance_to(W1) > 1.5)  # nobody localizes: only odometry knows
    robot.wait_sim(0.5)
    count = robot.pose_count()
    assert robot.change_state("mrpt", "activate")
    assert wait_until_sim(robot, 20.0, lambda: robot.pose_count() > count), ros.logs()
    first = robot.poses_since(count)[0]
    assert robot.error_m(first) < 0.3, f"mrpt started away from the robot\n{ros.logs()}"
    moved = math.hypot(first.pose.pose.position.x - handed.pose.pose.position.x,
                       first.pose.pose.position.y - handed.pose.pose.position.y)
    assert moved > 1.2, "carried forward by the odometry since amcl's last pose"
    assert "started from the latest estimate" in mrpt.output()


def test_an_initialpose_restarts_an_active_localization_there(ros: RosTest, rclpy_context: Context,
                                                              spinner: Spinner) -> None:
    """amcl told to start 20 m away localizes there, wrongly; an initialpose at the robot
    (as an operator sends it from RViz) restarts it where the robot is."""
    start_simulator(ros, spinner)
    amcl = start_localization(ros, "amcl", "initial_x:=26.0")
    robot = robot_view(rclpy_context, spinner)
    initialpose = robot.node.create_publisher(PoseWithCovarianceStamped, "/initialpose", ros_qos.state_qos())
    assert amcl.wait_for_output("odometry heard", TIMEOUT_S), ros.logs()
    assert robot.change_state("amcl", "activate")
    assert wait_until_sim(robot, 20.0, lambda: robot.pose_count() > 0), ros.logs()
    assert robot.error_m(robot.last_pose()) > 15.0
    assert wait_until(lambda: initialpose.get_subscription_count() > 0, TIMEOUT_S)
    given = PoseWithCovarianceStamped()
    given.header.frame_id = "map"
    given.pose.pose.position.x, given.pose.pose.position.y = W1
    given.pose.pose.orientation.w = 1.0
    given.pose.covariance[0] = given.pose.covariance[7] = 0.04
    initialpose.publish(given)
    assert amcl.wait_for_output("started from initialpose", TIMEOUT_S), ros.logs()
    count = robot.pose_count()
    robot.wait_sim(1.0)
    assert robot.pose_count() > count and robot.error_m(robot.last_pose()) < 0.3, ros.logs()


def test_navigation_arrives_at_a_neighbouring_waypoint(ros: RosTest, rclpy_context: Context,
                                                       spinner: Spinner) -> None:

    start_simulator(ros, spinner)
    amcl = start_localization(ros, "amcl")
    navigation = start_navigation(ros)
    robot = robot_view(rclpy_context, spinner)
    client = OrderedActionClient(robot.node, GoToWaypoint, "/navigate_to_waypoint")
    assert amcl.wait_for_output("odometry heard", TIMEOUT_S), ros.logs()
    assert navigation.wait_for_output("inactive until activated", TIMEOUT_S), ros.logs()
    assert robot.change_state("amcl", "activate") and robot.change_state("navigation", "activate")
    assert client.wait_for_server(timeout_sec=TIMEOUT_S)
    assert navigation.wait_for_output("pose: usable", TIMEOUT_S), "amcl's poses reach navigation"

    feedback: list[float] = []
    goal = GoToWaypoint.Goal(waypoint="w2", x=W2[0], y=W2[1], heading=math.nan)
    handle = ask(lambda: client.send_goal_async(goal, feedback_callback=lambda f: feedback.append(
        f.feedback.distance_left_m)), "goal w2")
    assert handle.accepted
    result = ask(handle.get_result_async, "result of w2", timeout=120.0).result
    assert result.outcome == "arrived" and result.arrived, (result, ros.logs())
    assert robot.distance_to(W2) < 0.5, ros.logs()
    known = [d for d in feedback if math.isfinite(d)]
    assert known and known[0] > 4.0 and min(known) < 1.0, "feedback counts the distance down"
    robot.wait_sim(0.5)
    with robot.lock:
        last = robot.twists[-1]
    assert (last.linear.x, last.angular.z) == (0.0, 0.0), "idle: it commands a stop"

    # stopped in the middle of a goal, it exits cleanly
    back = ask(lambda: client.send_goal_async(GoToWaypoint.Goal(waypoint="w1", x=W1[0], y=W1[1],
                                                                          heading=math.nan)), "goal w1")
    assert back.accepted
    assert wait_until(lambda: robot.distance_to(W2) > 0.5, TIMEOUT_S), ros.logs()
    assert ros.stop(navigation, timeout=5.0) == 0, ros.logs()


def test_navigation_goals_are_rejected_preempted_and_cancelled(ros: RosTest, rclpy_context: Context,
                                                               spinner: Spinner) -> None:
    from action_msgs.msg import GoalStatus

    start_simulator(ros, spinner)
    amcl = start_localization(ros, "amcl")
    navigation = start_navigation(ros)
    robot = robot_view(rclpy_context, spinner)
    client = OrderedActionClient(robot.node, GoToWaypoint, "/navigate_to_waypoint")
    parameters = robot.node.create_client(SetParameters, "/navigation/set_parameters")
    assert navigation.wait_for_output("inactive until activated", TIMEOUT_S), ros.logs()
    assert amcl.wait_for_output("odometry heard", TIMEOUT_S), ros.logs()
    assert client.wait_for_server(timeout_sec=TIMEOUT_S) and parameters.wait_for_service(timeout_sec=TIMEOUT_S)

    def send(goal: Any) -> Any:
        return ask(lambda: client.send_goal_async(goal), f"goal {goal.waypoint}")

    def set_speed(value: float) -> Any:
        request = SetParameters.Request(parameters=[ParameterMsg(name="speed", value=ParameterValue(
            type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
        (answer,) = wait_for(parameters.call_async(request), "set speed").results
        return answer

    w2 = GoToWaypoint.Goal(waypoint="w2", x=W2[0], y=W2[1], heading=math.nan)
    assert not send(w2).accepted, "inactive: rejected"
    for bad in (-1.0, 5.0):
        answer = set_speed(bad)
        assert not answer.successful and "speed: must be > 0 and <= 1" in answer.reason, answer
    assert set_speed(0.5).successful

    assert robot.change_state("amcl", "activate") and robot.change_state("navigation", "activate")
    assert navigation.wait_for_output("pose: usable", TIMEOUT_S), "amcl's poses reach navigation"
    nowhere = GoToWaypoint.Goal(waypoint="nowhere", x=math.nan, y=0.0, heading=math.nan)
    assert not send(nowhere).accepted, "a NaN target is rejected"

    first = send(w2)
    assert first.accepted
    assert navigation.wait_for_output("goal 'w2' (12.00, 6.00) at 0.5 m/s", TIMEOUT_S), "a goal reads the speed"
    first_result = wait_for(spinner.executor.create_task(first.get_result_async), "result request")
    assert wait_until(lambda: robot.distance_to(W1) > 0.3, TIMEOUT_S), f"it does not drive\n{ros.logs()}"
    second = send(GoToWaypoint.Goal(waypoint="w8", x=W8[0], y=W8[1], heading=math.nan))
    assert second.accepted
    preempted = wait_for(first_result, "result of the preempted goal")
    assert preempted.status == GoalStatus.STATUS_ABORTED and preempted.result.outcome == "canceled", preempted

    robot.wait_sim(1.0)
    cancel = ask(second.cancel_goal_async, "cancel of w8")
    assert len(cancel.goals_canceling) == 1
    cancelled = ask(second.get_result_async, "result of the cancelled goal")
    assert cancelled.status == GoalStatus.STATUS_CANCELED and cancelled.result.outcome == "canceled", cancelled
    robot.wait_sim(0.5)
    with robot.lock:
        last = robot.twists[-1]
    assert (last.linear.x, last.angular.z) == (0.0, 0.0), "cancelled: it commands a stop"

    bad = PoseWithCovarianceStamped()
    bad.header.frame_id = "odom"  # a pose in the wrong frame is no pose to drive on
    poses = robot.node.create_publisher(PoseWithCovarianceStamped, "/pose", ros_qos.state_qos())
    assert wait_until(lambda: poses.get_subscription_count() >= 3, TIMEOUT_S)  # navigation, amcl, us
    poses.publish(bad)
    assert navigation.wait_for_output("dropped a bad message on pose", TIMEOUT_S), ros.logs()

    assert robot.change_state("navigation", "deactivate")
    assert not send(w2).accepted, "deactivated: rejected again"
    assert navigation.alive()
    assert ros.stop(navigation) == 0, ros.logs()


@pytest.mark.parametrize(("module", "args", "says"), [
    ("localization", ["-r", "__node:=gps", "-p", "component:=gps"], "component: unknown localization 'gps'"),
    ("localization", ["-p", "component:=amcl"], "(start it with -r __node:=amcl)"),
    ("localization", ["-r", "__node:=amcl", "-p", "component:=amcl", "-p", "seed:=-3"],
     "seed: must be an integer within 0..2147483647, got -3"),
    ("localization", ["-r", "__node:=amcl", "-p", "component:=amcl", "-p", "map:=/nonexistent/map.json"],
     "cannot read map file"),
    ("localization", ["-r", "__node:=aruco", "-p", "component:=aruco", "-p", "initial_x:=east"],
     "initial_x: must be a finite number, got 'east'"),
    ("navigation", ["-p", "speed:=5.0"], "speed: must be > 0 and <= 1 m/s, got 5.0"),
])
def test_bad_start_up_parameter_exits_2_with_one_line(ros: RosTest, module: str, args: list[str],
                                                      says: str) -> None:
    child = ros.start(f"robot_sim.components.{module}:main", name=module, argv=[module, "--ros-args", *args])
    assert wait_until(lambda: not child.alive(), TIMEOUT_S), ros.logs()
    assert child.stop() == 2, ros.logs()
    lines = [line for line in child.output().splitlines() if line.strip()]
    assert len(lines) == 1 and ": error: " in lines[0] and says in lines[0], lines
