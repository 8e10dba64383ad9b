"""The executor node in its own process, over DDS, driving real lifecycle components and a
small real navigation node, each in its own process: a plan's graph switches components in a
safe order (configuring one first) and drives; a CP3 text graph runs; a graph with Say is refused
before anything changes; a finalized or silent component fails its step, naming the vertex; a
new plan preempts the running one (its navigation goal cancelled); cancel; the latched
execution/status reaches a subscriber that comes late."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from coadapt_msgs.action import ExecuteInstructions
from coadapt_msgs.msg import ExecutionStatus
from rclpy.context import Context
from std_msgs.msg import Bool, Float64

from adaptation_manager.execution.graph_check import VertexSpec
from adaptation_manager.execution.graph_files import GraphGoal, goal_of_graph
from adaptation_manager.execution.instruction_graph import build_instruction_graph
from adaptation_manager.nodes.executor import goal_message
from ros_interfaces.action_client import OrderedActionClient
from ros_interfaces.qos import event_qos, latched_qos
from tests.integration.component_stub_node import transitions
from tests.integration.navigation_stub_node import endings, goals
from tests.integration.robot_parts import Lifecycle
from tests.integration.ros_env import ChildProcess, RosTest, Spinner, wait_until
from world_description import Point

TIMEOUT_S = 30.0
POSITIONS = {"a": Point(0.0, 0.0), "b": Point(10.0, 0.0), "c": Point(10.0, 5.0)}


class Robot:
    """The test's side: components' lifecycle clients, the executor's action client, and what
    came back (feedback per goal, every execution/status, the reconfiguring and deadline topics)."""

    def __init__(self, ros: RosTest, node: Any, components: dict[str, ChildProcess],
                 navigation: ChildProcess, executor: ChildProcess) -> None:
        self.ros, self.node = ros, node
        self.components, self.navigation, self.executor = components, navigation, executor
        self.lock = threading.Lock()
        self.feedback: dict[bytes, list[Any]] = {}
        self.status: list[Any] = []
        self.reconfiguring: list[bool] = []
        self.deadlines: list[float] = []
        self.client = OrderedActionClient(node, ExecuteInstructions, "execute_instructions",
                                          feedback_sub_qos_profile=event_qos())
        self.lifecycle = {c: Lifecycle(node, c) for c in components}
        node.create_subscription(ExecutionStatus, "execution/status", self._keep(self.status), latched_qos())
        node.create_subscription(Bool, "reconfiguring", lambda m: self._keep(self.reconfiguring)(m.data),
                                 latched_qos())
        node.create_subscription(Float64, "deadline", lambda m: self._keep(self.deadlines)(m.data), latched_qos())

    def _keep(self, into: list[Any]) -> Callable[[Any], None]:
        def keep(item: Any) -> None:
            with self.lock:
                into.append(item)
        return keep

    def ready(self) -> None:
        assert wait_until(lambda: self.client.server_is_ready() and all(
            lc.get.service_is_ready() and lc.change.service_is_ready() for lc in self.lifecycle.values()), TIMEOUT_S), \
            self.ros.logs()
        assert wait_until(lambda: self.statuses() != [], TIMEOUT_S), "no execution/status"
        # A server may see our request before its reply writer has matched our reader, and the
        # feedback topic matches on its own (DDS discovery is neither symmetric nor all at once):
        # warm up with a graph that changes nothing until one is answered with its feedback.
        for _ in range(5):
            handle = self.send(GraphGoal("warm-up", vertices(("StartNodes", "mapServer"))), 3.0)
            if handle is not None and wait_until(
                    lambda: len(self.feedback_of(handle)) == 2, 3.0):  # noqa: B023  # called at once
                assert self.result(handle).outcome == "succeeded"
                return
        raise AssertionError(f"execute_instructions never answered with feedback\n{self.ros.logs()}")

    def send(self, goal: GraphGoal, timeout_s: float | None = None) -> Any:
        """The accepted goal's handle; None when `timeout_s` is given and passes unanswered."""
        def on_feedback(message: Any) -> None:
            with self.lock:
                self.feedback.setdefault(bytes(message.goal_id.uuid), []).append(message.feedback)
        sent = self.client.send_goal_async(goal_message(goal), feedback_callback=on_feedback)
        if timeout_s is not None and not wait_until(sent.done, timeout_s):
            return None
        assert wait_until(sent.done, TIMEOUT_S), self.ros.logs()
        handle = sent.result()
        assert handle.accepted
        return handle

    def result(self, handle: Any) -> Any:
        future = handle.get_result_async()
        assert wait_until(future.done, TIMEOUT_S), self.ros.logs()
        return future.result().result

    def run(self, goal: GraphGoal, feedback: int) -> tuple[Any, list[Any]]:
        """Send `goal` and wait for its `feedback` messages before asking for the result:
        rclpy's ActionClient drops the feedback of a goal whose result it has received, and
        feedback and result travel apart."""
        handle = self.send(goal)
        wait_until(lambda: len(self.feedback_of(handle)) >= feedback, TIMEOUT_S)
        return self.result(handle), self.feedback_of(handle)

    def feedback_of(self, handle: Any) -> list[Any]:
        with self.lock:
            return list(self.feedback.get(bytes(handle.goal_id.uuid), []))

    def statuses(self) -> list[tuple[str, str, int, str]]:
        with self.lock:
            return [(s.plan_id, s.state, s.last_completed_vertex, s.last_waypoint) for s in self.status]

    def state(self, component: str) -> str:
        return self.lifecycle[component].state()

    def states(self) -> dict[str, str]:
        return {c: self.state(c) for c in self.components}

    def transition(self, component: str, label: str) -> None:
        assert self.lifecycle[component].transition(label), (component, label)

    def transitions_since(self, since_ns: int) -> list[tuple[str, str]]:
        return transitions([c.output() for c in self.components.values()], since_ns)


def start_robot(ros: RosTest, node: Any, components: dict[str, dict[str, bool]], *executor_params: str,
                drive_s: float = 0.2) -> Robot:
    children = {name: ros.start("tests.integration.component_stub_node:main", name=name, component=name, **how)
                for name, how in components.items()}
    navigation = ros.start("tests.integration.navigation_stub_node:main", name="navigation", drive_s=drive_s)
    argv = ["executor", "--ros-args", *[a for p in executor_params for a in ("-p", p)]]
    executor = ros.start("adaptation_manager.nodes.executor:main", name="executor", argv=argv)
    robot = Robot(ros, node, children, navigation, executor)
    robot.ready()
    return robot


def vertices(*rows: tuple[Any, ...]) -> tuple[VertexSpec, ...]:
    """(action, args...) rows as a linear graph 1, 2, ... ending with End."""
    specs = [VertexSpec(i, row[0], tuple(str(a) for a in row[1:]), i + 1) for i, row in enumerate(rows, start=1)]
    return (*specs, VertexSpec(len(rows) + 1, "End", (), 0))


def states_of(feedback: list[Any]) -> list[tuple[int, str]]:
    return [(f.vertex, f.state) for f in feedback]


def test_a_plans_graph_then_a_cp3_graph_switch_components_safely_and_drive(
        ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_executor", context=rclpy_context))
    robot = start_robot(ros, node, {"lidar": {"configure": False}, "kinect": {"activate": True},
                                    "laserscan_nodelet": {"activate": True}, "amcl": {"activate": True}})
    assert robot.states() == {"lidar": "unconfigured", "kinect": "active", "laserscan_nodelet": "active",
                              "amcl": "active"}

    # the kinect would be stopped before the nodelet that reads it: the executor puts that right
    graph = build_instruction_graph(["a", "b", "c"], POSITIONS, 0.35, "b", [
        ("disable", "kinect"), ("disable", "laserscan_nodelet"), ("enable", "lidar"), ("set_speed", "0.68")])
    since = time.monotonic_ns()
    result, feedback = robot.run(goal_of_graph(graph, "plan-1"), 16)
    assert (result.outcome, result.success, result.last_completed_vertex) == ("succeeded", True, 9), result.message
    assert robot.transitions_since(since) == [("laserscan_nodelet", "deactivate"), ("kinect", "deactivate"),
                                              ("lidar", "configure"), ("lidar", "activate")]
    assert robot.states() == {"lidar": "active", "kinect": "inactive", "laserscan_nodelet": "inactive",
                              "amcl": "active"}
    assert goals(robot.navigation.output()) == [("b", "10.00", "0.00", "0.0000", "0.35"),
                                                ("c", "10.00", "5.00", "1.5708", "0.68")]
    order = [1, 2, 4, 3, 5, 6, 7, 8]
    assert states_of(feedback) == [(v, s) for v in order for s in ("START", "SUCCESS")]
    assert feedback[4].cp3_feedback == "4:Disable(laserscan_nodelet):START"
    assert feedback[-1].cp3_feedback.startswith("8:MoveAbsH(10.0, 5.0, 0.68, 1.5707963267948966, c):SUCCESS")
    assert wait_until(lambda: robot.statuses()[-1] == ("plan-1", "succeeded", 9, "c"), TIMEOUT_S)
    assert wait_until(lambda: robot.reconfiguring[-2:] == [True, False], TIMEOUT_S)

    # back to the kinect in CP3's own text, the nodelet written before the kinect it reads
    text = ("P(V(1, do SetReconfiguring(1) then 2), V(2, do SetSensor(%LIDAR%, %off%) then 3):: "
            "V(3, do StartNodes(%laserscanNodelet%) then 4):: V(4, do SetSensor (%KINECT%, %on%) then 5):: "
            "V(5, do StartNodes(%mapServer%) then 6):: V(6, do SetReconfiguring(0) then 7):: "
            "V(7, do MoveAbsH(-6.22, 0.00, 0.68, 1.5708) then 8):: V(8, do Deadline(300) then 9):: V(9, end):: nil)")
    since = time.monotonic_ns()
    result, feedback = robot.run(GraphGoal("plan-2", cp3_text=text), 16)
    assert (result.outcome, result.last_completed_vertex) == ("succeeded", 9), result.message
    assert robot.transitions_since(since) == [("lidar", "deactivate"), ("kinect", "activate"),
                                              ("laserscan_nodelet", "activate")]
    assert robot.states() == {"lidar": "inactive", "kinect": "active", "laserscan_nodelet": "active",
                              "amcl": "active"}
    assert goals(robot.navigation.output())[-1] == ("-", "-6.22", "0.00", "1.5708", "0.68")
    assert [f.cp3_feedback for f in feedback[:2]] == [
        "1:SetReconfiguring(1):START", "1:SetReconfiguring(1):SUCCESS: reconfiguring on"]
    assert "5:StartNodes(%mapServer%):SUCCESS: CP3's mapServer is folded into the localization components here" in [
        f.cp3_feedback for f in feedback]
    assert wait_until(lambda: robot.deadlines == [300.0], TIMEOUT_S)

    # a subscriber that comes late still reads where the executor is
    late: list[Any] = []
    node.create_subscription(ExecutionStatus, "execution/status", late.append, latched_qos())
    assert wait_until(lambda: late != [], TIMEOUT_S)
    assert (late[-1].plan_id, late[-1].state, late[-1].last_completed_vertex) == ("plan-2", "succeeded", 9)


def test_what_cannot_run_changes_nothing_and_a_step_that_fails_names_its_vertex(
        ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_executor", context=rclpy_context))
    robot = start_robot(ros, node, {"kinect": {"activate": True}, "laserscan_nodelet": {"activate": True}},
                        "component_timeout_s:=1.5")
    since = time.monotonic_ns()
    text = "P(V(1, do SetSensor(%KINECT%, %off%) then 2), V(2, do Say(%hello%) then 3)::V(3, end)::nil)"
    result, _ = robot.run(GraphGoal("say", cp3_text=text), 0)
    assert (result.outcome, result.failed_vertex, result.failed_action) == ("rejected", 2, "Say")
    assert "vertex 2: Say(%hello%): Say is not an action this robot can perform" in result.message
    assert wait_until(lambda: robot.statuses()[-1][:2] == ("say", "failed"), TIMEOUT_S)
    assert robot.transitions_since(since) == [] and robot.states() == {"kinect": "active",
                                                                       "laserscan_nodelet": "active"}

    # the kinect goes offline (finalized): enabling it fails at its vertex, after the vertex before
    robot.transition("kinect", "shutdown")
    result, feedback = robot.run(GraphGoal("offline", vertices(("Disable", "laserscan_nodelet"),
                                                               ("Enable", "kinect"), ("MoveAbsH", 1, 2, 0.3, 0))), 4)
    assert (result.outcome, result.failed_vertex, result.failed_action, result.last_completed_vertex) == (
        "failed", 2, "Enable", 1)
    assert result.message == "vertex 2: Enable(kinect): kinect is finalized (offline): it cannot be made active"
    assert states_of(feedback) == [(1, "START"), (1, "SUCCESS"), (2, "START"), (2, "FAILED")]
    assert feedback[-1].cp3_feedback == \
        "2:Enable(kinect):FAILED: kinect is finalized (offline): it cannot be made active"
    assert robot.state("laserscan_nodelet") == "inactive" and goals(robot.navigation.output()) == []
    assert wait_until(lambda: robot.statuses()[-1] == ("offline", "failed", 1, ""), TIMEOUT_S)

    # a component with no process does not answer: the step fails after component_timeout_s
    started = time.monotonic()
    result, _ = robot.run(GraphGoal("silent", vertices(("Enable", "camera"))), 2)
    assert (result.outcome, result.failed_vertex) == ("failed", 1)
    assert result.message == "vertex 1: Enable(camera): camera/get_state is not there (waited 1.5 s)"
    assert 1.4 < time.monotonic() - started < 10.0

    # navigation that cannot get through fails the move
    result, _ = robot.run(GraphGoal("blocked", vertices(("MoveAbsH", 1, 2, 0.3, 0, "blocked_door"))), 2)
    assert (result.outcome, result.failed_vertex, result.failed_action) == ("failed", 1, "MoveAbsH")
    assert result.message == "vertex 1: MoveAbsH(1, 2, 0.3, 0, blocked_door): navigation: blocked (2.50 m left)"


def test_a_new_plan_preempts_the_running_one_and_cancel_stops_it(
        ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_executor", context=rclpy_context))
    robot = start_robot(ros, node, {}, "navigation_timeout_s:=3.0")
    first = robot.send(GraphGoal("first", vertices(("SetReconfiguring", 1), ("MoveAbsH", 5, 0, 0.35, 0, "far_1"))))
    assert robot.navigation.wait_for_output("GOAL far_1", TIMEOUT_S), robot.ros.logs()

    # a graph that cannot run does not stop the plan that runs
    rejected, _ = robot.run(GraphGoal("bad", cp3_text="P(V(1, do Charge(10) then 2), V(2, end)::nil)"), 0)
    assert (rejected.outcome, rejected.failed_vertex, rejected.failed_action) == ("rejected", 1, "Charge")
    assert robot.statuses()[-1][:2] == ("first", "running") and endings(robot.navigation.output()) == []

    second = robot.send(GraphGoal("second", vertices(("MoveAbsH", 6, 0, 0.24, 0, "w2"))))
    wait_until(lambda: len(robot.feedback_of(first)) >= 4, TIMEOUT_S)  # before the result: see Robot.run
    result = robot.result(first)
    assert (result.outcome, result.success, result.last_completed_vertex) == ("preempted", False, 1)
    assert robot.result(second).outcome == "succeeded"
    assert endings(robot.navigation.output()) == [("far_1", "canceled"), ("w2", "arrived")]
    assert [g[0] for g in goals(robot.navigation.output())] == ["far_1", "w2"]
    assert robot.feedback_of(first)[-1].cp3_feedback == "2:MoveAbsH(5, 0, 0.35, 0, far_1):CANCELED: preempted"
    assert wait_until(lambda: robot.statuses()[-1] == ("second", "succeeded", 2, "w2"), TIMEOUT_S)
    assert wait_until(lambda: robot.reconfiguring[-2:] == [True, False], TIMEOUT_S)  # the first plan's block closed

    third = robot.send(GraphGoal("third", vertices(("MoveAbsH", 7, 0, 0.24, 0, "far_3"))))
    assert robot.navigation.wait_for_output("GOAL far_3", TIMEOUT_S)
    cancel = third.cancel_goal_async()
    assert wait_until(cancel.done, TIMEOUT_S)
    result = robot.result(third)
    assert (result.outcome, result.last_completed_vertex) == ("canceled", 0)
    assert endings(robot.navigation.output())[-1] == ("far_3", "canceled")
    assert wait_until(lambda: robot.statuses()[-1][:2] == ("third", "canceled"), TIMEOUT_S)

    # a resumed plan starts at its start_vertex; one not on the way is refused
    two_moves = vertices(("MoveAbsH", 1, 0, 0.24, 0, "w5"), ("MoveAbsH", 2, 0, 0.24, 0, "w6"))
    result, feedback = robot.run(GraphGoal("resumed", two_moves, start_vertex=2), 2)
    assert (result.outcome, result.last_completed_vertex) == ("succeeded", 3)
    assert states_of(feedback) == [(2, "START"), (2, "SUCCESS")] and goals(robot.navigation.output())[-1][0] == "w6"
    result, _ = robot.run(GraphGoal("lost", two_moves, start_vertex=7), 0)
    assert (result.outcome, result.failed_vertex) == ("rejected", 7)
    assert result.message.startswith("vertex 7: start_vertex 7 is not a vertex on the way from the start vertex 1")


def test_an_executor_stops_cleanly_under_a_move_and_a_move_fails_when_navigation_dies(
        ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_executor", context=rclpy_context))
    robot = start_robot(ros, node, {}, "navigation_timeout_s:=3.0")
    robot.send(GraphGoal("left", vertices(("MoveAbsH", 6, 0, 0.35, 0, "far_5"))))
    assert robot.navigation.wait_for_output("GOAL far_5", TIMEOUT_S), robot.ros.logs()
    assert ros.stop(robot.executor) == 0  # stopped under a move: a clean exit, nothing reported as failed
    assert not any(word in robot.executor.output() for word in ("Traceback", "Error raised", "ERROR")), \
        robot.executor.output()

    # a new executor process; navigation is killed under its move
    robot.executor = ros.start("adaptation_manager.nodes.executor:main", name="executor-2",
                               argv=["executor", "--ros-args", "-p", "navigation_timeout_s:=3.0"])
    robot.ready()
    handle = robot.send(GraphGoal("orphan", vertices(("MoveAbsH", 5, 0, 0.35, 0, "far_4"))))
    assert robot.navigation.wait_for_output("GOAL far_4", TIMEOUT_S), robot.ros.logs()
    killed = time.monotonic()
    ros.kill(robot.navigation)
    result = robot.result(handle)
    assert (result.outcome, result.failed_vertex) == ("failed", 1)
    assert result.message == "vertex 1: MoveAbsH(5, 0, 0.35, 0, far_4): navigation stopped beating during the move"
    assert time.monotonic() - killed < 10.0


def test_a_bad_start_up_parameter_exits_2_with_one_line(ros: RosTest) -> None:
    executor = ros.start("adaptation_manager.nodes.executor:main", name="executor",
                         argv=["executor", "--ros-args", "-p", "style:=no/such/style.json"])
    assert executor.popen.wait(TIMEOUT_S) == 2
    lines = [line for line in executor.output().splitlines() if line.strip()]
    # run_node names a node that failed in its constructor by sys.argv[0] ("-c" in a test child)
    assert len(lines) == 1 and lines[0].endswith(
        ": error: style: no/such/style.json: cannot read style: No such file or directory"), lines
