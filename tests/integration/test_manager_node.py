"""The adaptation manager in its own process with the real planner node, over DDS, and an
executor stand-in in the test process: it reports while it waits, brings the start
configuration up, sends the plan, and on the kinect going offline sends a new plan without it
(co-adaptation) — or, with adaptation off, keeps its plan."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from typing import Any

import pytest
from coadapt_msgs.msg import AdaptationEvent, MissionStatus, Observation
from rclpy.context import Context
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

from ros_interfaces.qos import latched_qos, state_qos
from tests.integration.executor_standin import ExecutorStandIn, Goal
from tests.integration.ros_env import ChildProcess, RosTest, Spinner, wait_until

TIMEOUT_S = 60.0
START, TARGET, CONFIG = "w28", "w26", "amcl-kinect-35"


@pytest.fixture
def threaded(rclpy_context: Context) -> Iterator[Spinner]:
    """Spinner with several threads: the stand-in's execute callbacks wait at their hold point."""
    with Spinner(rclpy_context, MultiThreadedExecutor(num_threads=4, context=rclpy_context)) as running:
        yield running


@pytest.fixture
def node(threaded: Spinner, rclpy_context: Context) -> Node:
    return threaded.add_node(Node("manager_test", context=rclpy_context))


@pytest.fixture
def make_executor(node: Node) -> Iterator[Callable[[], ExecutorStandIn]]:
    """Makes the executor stand-in when the test wants it up; its held goals are released at
    teardown, before the spinner stops."""
    made: list[ExecutorStandIn] = []

    def make() -> ExecutorStandIn:
        made.append(ExecutorStandIn(node, first_move))
        return made[-1]

    yield make
    for standin in made:
        standin.close()


def first_move(goal: Goal) -> int | None:
    """Hold a plan after its first MoveAbsH; run a bring-up through."""
    return next((i.id for i in goal.instructions if i.action == "MoveAbsH"), None)


def start_manager(ros: RosTest, adaptation: str) -> ChildProcess:
    return ros.start("adaptation_manager.nodes.manager:main", name="manager", argv=[
        "adaptation_manager", "--ros-args", "-p", f"start:={START}", "-p", f"target:={TARGET}",
        "-p", f"configuration:={CONFIG}", "-p", f"adaptation:={adaptation}", "-p", "use_sim_time:=true"])


class Recorder:
    def __init__(self, node: Node) -> None:
        self.statuses: list[Any] = []
        self.adaptations: list[Any] = []
        self._lock = threading.Lock()
        node.create_subscription(MissionStatus, "mission/status", self._keep(self.statuses), latched_qos())
        node.create_subscription(AdaptationEvent, "adaptations", self._keep(self.adaptations), state_qos())

    def _keep(self, into: list[Any]) -> Any:
        def keep(msg: Any) -> None:
            with self._lock:
                into.append(msg)
        return keep


def kinect_offline(node: Node, ros: RosTest, manager: ChildProcess) -> None:
    publisher = node.create_publisher(Observation, "observations", state_qos())
    assert wait_until(lambda: publisher.get_subscription_count() > 0, TIMEOUT_S), manager.describe()
    msg = Observation(probe="liveness_probe", kind="component", subject="/kinect", state="offline")
    msg.header.stamp.sec = 7
    publisher.publish(msg)


@pytest.mark.parametrize("adaptation", ["coadapt", "none"])
def test_the_manager_adapts_to_the_kinect_going_offline(ros: RosTest, node: Node,
                                                         make_executor: Callable[[], ExecutorStandIn],
                                                         adaptation: str) -> None:
    recorder = Recorder(node)
    manager = start_manager(ros, adaptation)
    # it says what it waits for before anything else is up
    assert wait_until(lambda: any("waiting for" in s.message for s in recorder.statuses), TIMEOUT_S), \
        manager.describe()
    executor = make_executor()
    ros.start("adaptation_manager.nodes.planner:main", name="planner", argv=["planner"])

    assert wait_until(lambda: len(executor.plans()) >= 2, TIMEOUT_S), ros.logs()
    bringup, plan = executor.plans()[:2]
    assert [(i.action, list(i.args)) for i in bringup.instructions] == [
        ("Enable", ["navigation"]), ("Enable", ["kinect"]), ("Enable", ["laserscan_nodelet"]), ("Enable", ["amcl"]),
        ("SetSpeed", ["0.35"]), ("End", [])]
    assert bringup.outcome == "succeeded"
    moves = [i for i in plan.instructions if i.action == "MoveAbsH"]
    assert moves and moves[-1].args[4] == TARGET
    assert wait_until(lambda: bool(recorder.statuses) and recorder.statuses[-1].state == "executing"
                      and recorder.statuses[-1].last_waypoint == moves[0].args[4], TIMEOUT_S), manager.describe()
    assert [a.trigger for a in recorder.adaptations] == ["initial"]
    running = recorder.statuses[-1].configuration

    kinect_offline(node, ros, manager)
    if adaptation == "none":
        assert manager.wait_for_output("adaptation is off", TIMEOUT_S), manager.describe()
        assert executor.plan_ids() == [bringup.plan_id, plan.plan_id]
        assert [a.trigger for a in recorder.adaptations] == ["initial"]
        assert manager.alive()
        return
    assert wait_until(lambda: len(executor.plans()) >= 3, TIMEOUT_S), manager.describe()
    new = executor.plans()[2]
    assert new.plan_id != plan.plan_id
    assert not any(i.action == "Enable" and list(i.args) == ["kinect"] for i in new.instructions)
    assert "kinect" in running  # so the new plan must bring up another sensor
    assert any(i.action == "Enable" and list(i.args) in (["lidar"], ["camera"]) for i in new.instructions)
    assert wait_until(lambda: plan.outcome == "preempted", TIMEOUT_S)
    assert wait_until(lambda: len(recorder.adaptations) >= 2, TIMEOUT_S), manager.describe()
    event = recorder.adaptations[-1]
    assert (event.trigger, event.mode, event.plan_status, event.plan_id) == ("component_offline", "coadapt", "ok",
                                                                             new.plan_id)
    assert (event.observed_at.sec, event.old_configuration) == (7, running)
    assert "kinect" not in event.new_configuration
    new_path = list(event.new_path)
    assert (new_path[0], new_path[-1]) == (moves[0].args[4], TARGET)
    assert event.planning_time_s > 0
    assert "mark_component_offline kinect" in manager.output()

    executor.released.set()  # let the new plan run to the end
    assert wait_until(lambda: recorder.statuses[-1].state == "reached", TIMEOUT_S), manager.describe()
    assert recorder.statuses[-1].last_waypoint == TARGET


def test_bad_observations_are_logged_and_ignored(ros: RosTest, node: Node) -> None:
    manager = start_manager(ros, "coadapt")
    publisher = node.create_publisher(Observation, "observations", state_qos())
    assert wait_until(lambda: publisher.get_subscription_count() > 0, TIMEOUT_S), manager.describe()
    publisher.publish(Observation(kind="telepathy", state="ok"))
    publisher.publish(Observation(kind="lighting", state="changed", items=["w1|w26"]))
    assert manager.wait_for_output("no edge 'w1|w26'", TIMEOUT_S), manager.describe()
    assert "unknown observation kind 'telepathy'" in manager.output()
    assert manager.alive()


def test_bad_parameters_stop_it_with_one_line(ros: RosTest) -> None:
    manager = ros.start("adaptation_manager.nodes.manager:main", name="manager", argv=[
        "adaptation_manager", "--ros-args", "-p", "start:=w28", "-p", "target:=w99"])
    assert wait_until(lambda: not manager.alive(), TIMEOUT_S)
    assert manager.popen.returncode == 2
    assert "target: unknown waypoint 'w99'" in manager.output()


def test_a_killed_manager_resumes_from_where_the_robot_got_to(ros: RosTest, node: Node,
                                                               make_executor: Callable[[], ExecutorStandIn]) -> None:
    recorder = Recorder(node)
    executor = make_executor()
    ros.start("adaptation_manager.nodes.planner:main", name="planner", argv=["planner"])
    first = start_manager(ros, "coadapt")
    assert wait_until(lambda: len(executor.plans()) >= 2, TIMEOUT_S), ros.logs()
    plan = executor.plans()[1]
    assert wait_until(lambda: bool(plan.completed) and plan.instructions[plan.completed[-1] - 1].action == "MoveAbsH",
                      TIMEOUT_S)
    reached = plan.instructions[plan.completed[-1] - 1].args[4]
    ros.kill(first)

    second = start_manager(ros, "coadapt")
    assert wait_until(lambda: len(executor.plans()) >= 3, TIMEOUT_S), second.describe()
    resumed = executor.plans()[2]
    assert resumed.plan_id.split("-")[0] != plan.plan_id.split("-")[0]  # the new instance's plan
    assert not any(i.action == "Enable" and list(i.args) == ["navigation"] for i in resumed.instructions)
    moves = [i.args[4] for i in resumed.instructions if i.action == "MoveAbsH"]
    assert moves[-1] == TARGET and moves[0] != reached
    assert wait_until(lambda: any(a.trigger == "resumed" for a in recorder.adaptations), TIMEOUT_S)
    event = next(a for a in recorder.adaptations if a.trigger == "resumed")
    assert list(event.new_path)[:1] == [reached]
    executor.released.set()
    assert wait_until(lambda: recorder.statuses[-1].state == "reached", TIMEOUT_S), second.describe()
