"""The adaptation manager node `adaptation_manager`: a thin wrapper that converts messages to the
plain records of adaptation_manager.analysis.mission and carries out the commands its mission
state machine returns. Every model operation and decision is logged.

Parameters: `map` ("" shipped building, "CP3", or a file), `start`, `target`, `configuration`
("" the style's default), `preference` (favor-timeliness | favor-safety | favor-efficiency),
`adaptation` (none | arch-only | coadapt), `deadline_s` (sim time to arrive by; 0 none),
`battery_planning` (plan with the observed charge; default true), `use_sim_time`.
Subscribes: `observations` (coadapt_msgs/Observation), `execution/status` and `mission/status`
(latched; the latter only a previous instance's, for resuming). Clients: service `plan_mission`,
action `execute_instructions`. Publishes: `adaptations` (coadapt_msgs/AdaptationEvent), latched
`mission/status` (coadapt_msgs/MissionStatus), `heartbeat`.

All events go through one lock, so that the node stays correct on a MultiThreadedExecutor too;
it runs on a single-threaded one (THREADS).
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from builtin_interfaces.msg import Time
from coadapt_msgs.action import ExecuteInstructions
from coadapt_msgs.msg import AdaptationEvent, Edge, ExecutionStatus, Instruction, MissionStatus, Observation
from coadapt_msgs.srv import PlanMission
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import Header

from adaptation_manager.analysis.mission import (
    Adaptation,
    Command,
    ExecutionRecord,
    ExecutionResult,
    Feedback,
    MissionControl,
    MissionRecord,
    MissionSpec,
    RequestPlan,
    SendGoal,
    check_spec,
)
from adaptation_manager.errors import InvalidInputError
from adaptation_manager.knowledge.architecture import load_style
from adaptation_manager.knowledge.power import load_power_model
from adaptation_manager.knowledge.runtime_model import Observation as ObservationRecord
from adaptation_manager.knowledge.runtime_model import ObservationError, RuntimeModel
from adaptation_manager.knowledge.utility import load_profiles
from adaptation_manager.knowledge.world import load_world
from adaptation_manager.planning.configuration_synthesis import synthesize
from adaptation_manager.planning.service import ERROR, InstructionRecord, PlanAnswer, PlanQuery, consumed_from_json
from ros_interfaces.action_client import OrderedActionClient
from ros_interfaces.heartbeat import HeartbeatPublisher
from ros_interfaces.node_main import StartupError, run_node
from ros_interfaces.qos import latched_qos, state_qos
from world_description import MapError

# One thread: its callbacks are short and never block (replies come as done callbacks). A MultiThreadedExecutor
# took twice the CPU (each wake-up handed to a pool thread) on two cores every plan waits for.
THREADS = 1
POLL_S = 0.2  # how often (wall) the node checks its peers and the clock
SETTLE_S = 5.0  # wall time to wait at most, once both peers are up, for the executor's latched status
PLAN_CALL_TIMEOUT_S = 300.0  # a planner call not answered in this long is given up (and retried)
EXECUTOR_NODE = "executor"
GOAL_ANSWER_TIMEOUT_S = 3.0  # wall: a goal the executor has not answered in this long is sent again
PLANNER_GONE_S = 3.0  # a planner call whose server vanished this long is re-sent when it returns


def seconds(stamp: Any) -> float:
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def stamp(seconds_: float) -> Time:
    ns = max(0, round(seconds_ * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def observation_record(msg: Any) -> ObservationRecord:
    return ObservationRecord(kind=str(msg.kind), subject=str(msg.subject), state=str(msg.state),
                             value=float(msg.value), items=tuple(msg.items), stamp_s=seconds(msg.header.stamp),
                             probe=str(msg.probe), detail=str(msg.detail))


def execution_record(msg: Any) -> ExecutionRecord:
    return ExecutionRecord(str(msg.plan_id), str(msg.state), int(msg.last_completed_vertex),
                           str(msg.last_waypoint), str(msg.message))


def mission_record(msg: Any) -> MissionRecord:
    return MissionRecord(str(msg.state), str(msg.start), str(msg.target), str(msg.configuration), tuple(msg.path),
                         str(msg.last_waypoint), str(msg.plan_id), str(msg.message))


def plan_answer(response: Any, wall_s: float) -> PlanAnswer:
    return PlanAnswer(
        status=str(response.status), message=str(response.message), configuration=str(response.configuration),
        start_configuration=str(response.start_configuration), path=tuple(response.path),
        reconfigure_at=str(response.reconfigure_at),
        instructions=tuple(InstructionRecord(int(i.id), str(i.action), tuple(i.args), int(i.next))
                           for i in response.instructions),
        cp3_text=str(response.cp3_text), time_s=float(response.time_s), energy_mwh=float(response.energy_mwh),
        consumed_mwh=consumed_from_json(str(response.plan_json)), safety=float(response.safety),
        utility=float(response.utility), planning_time_s=wall_s, plan_json=str(response.plan_json))


def plan_request(query: PlanQuery) -> Any:
    return PlanMission.Request(
        start=query.start, target=query.target, configuration=query.configuration, preference=query.preference,
        mode=query.mode, offline=list(query.offline), dark_edges=[Edge(a=a, b=b) for a, b in query.dark_edges],
        blocked_edges=[Edge(a=a, b=b) for a, b in query.blocked_edges], current_path=list(query.current_path),
        battery_mwh=query.battery_mwh, timeout_s=query.timeout_s)


class ManagerNode(Node):  # type: ignore[misc]  # rclpy is untyped here
    def __init__(self, **node_options: Any) -> None:
        super().__init__("adaptation_manager", **node_options)
        self.heartbeat = HeartbeatPublisher(self)
        self.instance = self.heartbeat.instance_id[:8]
        self.control = self._mission_control()
        self._lock = threading.RLock()
        self._execution: ExecutionRecord | None = None
        self._previous_mission: MissionRecord | None = None
        self._published: MissionRecord | None = None
        self._ready_since: float | None = None
        self._begun = False
        self._pending_plan: RequestPlan | None = None
        self._plan_call: tuple[Any, float, int] | None = None  # future, wall start, call number
        self._plan_calls = 0
        self._planner_gone_since: float | None = None
        self._pending_goal: SendGoal | None = None
        self._unanswered: tuple[SendGoal, float] | None = None  # the goal sent last, until answered
        self._executor_lost = False  # the liveness probe said the executor went offline

        group = ReentrantCallbackGroup()
        self.status_pub = self.create_publisher(MissionStatus, "mission/status", latched_qos())
        self.adaptation_pub = self.create_publisher(AdaptationEvent, "adaptations", state_qos())
        self.planner = self.create_client(PlanMission, "plan_mission", callback_group=group)
        self.executor_client = OrderedActionClient(self, ExecuteInstructions, "execute_instructions",
                                                   callback_group=group)
        self.create_subscription(Observation, "observations", self._on_observation, state_qos(), callback_group=group)
        self.create_subscription(ExecutionStatus, "execution/status", self._on_execution_status, latched_qos(),
                                 callback_group=group)
        self.create_subscription(MissionStatus, "mission/status", self._on_mission_status, latched_qos(),
                                 callback_group=group)
        self.create_timer(POLL_S, self._on_timer, MutuallyExclusiveCallbackGroup(),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        spec = self.control.spec
        self.get_logger().info(f"mission {spec.start} -> {spec.target} from {spec.configuration}, "
                               f"{spec.preference}, adaptation {spec.mode}, deadline "
                               f"{spec.deadline_s if spec.deadline_s is not None else 'none'}; "
                               "waiting for plan_mission and execute_instructions")
        self._publish_status()

    # ---- start-up ----------------------------------------------------------------------------

    def _mission_control(self) -> MissionControl:
        values = {name: self.declare_parameter(name, default).value for name, default in (
            ("map", ""), ("start", ""), ("target", ""), ("configuration", ""), ("preference", "favor-timeliness"),
            ("adaptation", "coadapt"), ("deadline_s", 0.0), ("battery_planning", True))}
        try:
            style = load_style()
            world = load_world(str(values["map"]), style)
            power = load_power_model()
            profiles = load_profiles()
        except (MapError, InvalidInputError) as exc:
            raise StartupError(f"map: {exc}") from None
        configurations = {c.id: c for c in synthesize(style)}
        configuration = str(values["configuration"]) or style.default_configuration
        deadline = values["deadline_s"]
        if not isinstance(deadline, (int, float)) or isinstance(deadline, bool):
            raise StartupError(f"deadline_s: must be a number of seconds, got {deadline!r}")
        if not isinstance(values["battery_planning"], bool):
            raise StartupError(f"battery_planning: must be true or false, got {values['battery_planning']!r}")
        spec = MissionSpec(str(values["start"]), str(values["target"]), configuration, str(values["preference"]),
                           str(values["adaptation"]), float(deadline) or None, values["battery_planning"],
                           power.battery_capacity_mwh)
        model = RuntimeModel(style, world, location=spec.start, configuration=configuration)
        try:
            check_spec(spec, model, configurations, profiles)
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        return MissionControl(spec, style, configurations, model, instance=self.instance)

    def _now(self) -> float:
        return float(self.get_clock().now().nanoseconds) * 1e-9

    def _on_timer(self) -> None:
        with self._lock:
            self._guarded("timer", self._poll)

    def _poll(self) -> None:
        if not self._begun:
            ready = self.planner.service_is_ready() and self.executor_client.server_is_ready()
            if not ready:
                self._ready_since = None
                return
            if self._ready_since is None:
                self._ready_since = time.monotonic()
            if self._execution is None and time.monotonic() - self._ready_since < SETTLE_S:
                return  # the executor always latches its status: resuming needs it
            self._begun = True
            self.get_logger().info(f"planner and executor up; executor status: {self._execution}; previous "
                                   f"mission status: {self._previous_mission}")
            self._run(self.control.begin(self._now(), self._execution, self._previous_mission))
            return
        self._dispatch_plan()
        self._resend_unanswered()
        self._dispatch_goal()
        self._run(self.control.tick(self._now()))

    def _resend_unanswered(self) -> None:
        """A goal the executor never answered goes out again: Fast DDS may lose a request to a
        server just discovered, and an executor killed before it answered never will. Resending
        is safe: a new goal preempts the old, and component changes are idempotent."""
        if self._unanswered is None or self._pending_goal is not None:
            return
        goal, sent = self._unanswered
        if time.monotonic() - sent > GOAL_ANSWER_TIMEOUT_S:
            self.get_logger().warning(f"no answer from the executor to {goal.plan_id}: sending it again")
            self._pending_goal = goal

    # ---- events ------------------------------------------------------------------------------

    def _guarded(self, what: str, work: Callable[[], None]) -> None:
        """Run `work`; a bug in handling one event is logged, and the node keeps running."""
        try:
            work()
        except Exception as exc:
            self.get_logger().error(f"{what}: {type(exc).__name__}: {exc}")
        self._flush()

    def _on_observation(self, msg: Any) -> None:
        with self._lock:
            def work() -> None:
                try:
                    record = observation_record(msg)
                    self.control.on_observation(record)
                    back = self._executor_came_back(record)
                except (ObservationError, ValueError, TypeError) as exc:
                    self.get_logger().warning(f"bad observation from {msg.probe!r} ignored: {exc}")
                    return
                if self._begun:
                    if back:
                        self._unanswered = None
                        self._run(self.control.on_executor_back())
                    self._run(self.control.assess())
            self._guarded("observation", work)

    def _executor_came_back(self, record: Any) -> bool:
        """Whether this observation says a new executor process beats after the last one died."""
        if record.kind != "component" or record.subject.lstrip("/") != EXECUTOR_NODE:
            return False
        if record.state == "offline":
            self._executor_lost = True
            return False
        if self._executor_lost and record.state == "active":
            self._executor_lost = False
            return True
        return False

    def _on_execution_status(self, msg: Any) -> None:
        with self._lock:
            def work() -> None:
                self._execution = execution_record(msg)
                if self._begun:
                    self._run(self.control.on_execution_status(self._execution))
            self._guarded("execution status", work)

    def _on_mission_status(self, msg: Any) -> None:
        """Keep a previous instance's record (ours carry our plan ids, or none yet)."""
        with self._lock:
            record = mission_record(msg)
            if not self._begun and record.plan_id and not record.plan_id.startswith(f"{self.instance}-"):
                self._previous_mission = record

    # ---- commands ----------------------------------------------------------------------------

    def _run(self, commands: list[Command]) -> None:
        for command in commands:
            if isinstance(command, Adaptation):
                self._publish_adaptation(command)
            elif isinstance(command, RequestPlan):
                self._pending_plan = command
                self._plan_call = None
                self._dispatch_plan()
            elif isinstance(command, SendGoal):
                self._pending_goal = command
                self._dispatch_goal()
        self._flush()

    def _dispatch_plan(self) -> None:
        if self._pending_plan is None:
            return
        ready = self.planner.service_is_ready()
        if self._plan_call is not None:
            future, started, _ = self._plan_call
            gone = self._planner_gone_since
            self._planner_gone_since = None if ready else (gone if gone is not None else time.monotonic())
            waited = time.monotonic() - started
            vanished = self._planner_gone_since is not None and time.monotonic() - self._planner_gone_since > \
                PLANNER_GONE_S
            if waited > PLAN_CALL_TIMEOUT_S:
                self._plan_call = None
                self._pending_plan = None
                self._run(self.control.on_plan(PlanAnswer(ERROR, f"the planner did not answer in {waited:.0f} s",
                                                          planning_time_s=waited)))
            elif vanished:
                self.get_logger().warning("the planner went away during a call; asking again when it is back")
                future.cancel()
                self._plan_call = None
            return
        if not ready:
            return
        self._plan_calls += 1
        number = self._plan_calls
        future = self.planner.call_async(plan_request(self._pending_plan.query))
        self._plan_call = (future, time.monotonic(), number)
        future.add_done_callback(lambda f, n=number: self._on_plan_done(f, n))

    def _on_plan_done(self, future: Any, number: int) -> None:
        with self._lock:
            def work() -> None:
                call = self._plan_call
                if call is None or call[2] != number or future.cancelled():
                    return
                self._plan_call = None
                self._pending_plan = None
                wall = time.monotonic() - call[1]
                exc = future.exception()
                answer = (PlanAnswer(ERROR, f"planner call failed: {exc}", planning_time_s=wall)
                          if exc is not None else plan_answer(future.result(), wall))
                self._run(self.control.on_plan(answer))
            self._guarded("plan answer", work)

    def _dispatch_goal(self) -> None:
        goal = self._pending_goal
        if goal is None or not self.executor_client.server_is_ready():
            return
        self._pending_goal = None
        self._unanswered = (goal, time.monotonic())
        message = ExecuteInstructions.Goal(
            plan_id=goal.plan_id, start_vertex=goal.start_vertex,
            instructions=[Instruction(id=i.id, action=i.action, args=list(i.args), next=i.next)
                          for i in goal.instructions])
        self.get_logger().info(f"sending {goal.plan_id} ({len(goal.instructions)} vertices) from vertex "
                               f"{goal.start_vertex}")
        future = self.executor_client.send_goal_async(
            message, feedback_callback=lambda fb, pid=goal.plan_id: self._on_feedback(pid, fb))
        future.add_done_callback(lambda f, pid=goal.plan_id: self._on_goal_response(pid, f))

    def _on_goal_response(self, plan_id: str, future: Any) -> None:
        with self._lock:
            def work() -> None:
                if self._unanswered is not None and self._unanswered[0].plan_id == plan_id:
                    self._unanswered = None
                exc = future.exception()
                handle = None if exc is not None else future.result()
                accepted = handle is not None and bool(handle.accepted)
                self._run(self.control.on_goal_response(plan_id, accepted, f"{exc}" if exc else "goal rejected"))
                if handle is not None and accepted:
                    handle.get_result_async().add_done_callback(lambda f: self._on_result(plan_id, f))
            self._guarded("goal response", work)

    def _on_feedback(self, plan_id: str, msg: Any) -> None:
        with self._lock:
            fb = msg.feedback
            self._guarded("feedback", lambda: self._run(self.control.on_feedback(
                Feedback(plan_id, int(fb.vertex), str(fb.action), str(fb.state), str(fb.message)))))

    def _on_result(self, plan_id: str, future: Any) -> None:
        with self._lock:
            def work() -> None:
                exc = future.exception()
                if exc is not None:
                    self.get_logger().warning(f"no result for {plan_id}: {exc}")
                    return
                r = future.result().result
                self._run(self.control.on_result(ExecutionResult(
                    plan_id, str(r.outcome), bool(r.success), int(r.last_completed_vertex), int(r.failed_vertex),
                    str(r.failed_action), str(r.message))))
            self._guarded("result", work)

    # ---- publishing --------------------------------------------------------------------------

    def _flush(self) -> None:
        for line in self.control.drain_log():
            self.get_logger().info(line)
        self._publish_status()

    def _publish_status(self) -> None:
        record = self.control.status()
        if not self._begun and not self.control.done:
            record = MissionRecord("starting", record.start, record.target, record.configuration, (),
                                   record.last_waypoint, "", self._waiting_for())
        if record == self._published:
            return
        self._published = record
        self.status_pub.publish(MissionStatus(
            header=self._header(self._now()), state=record.state, start=record.start, target=record.target,
            configuration=record.configuration, path=list(record.path), last_waypoint=record.last_waypoint,
            plan_id=record.plan_id, message=record.message))

    def _waiting_for(self) -> str:
        missing = [name for name, up in (("plan_mission", self.planner.service_is_ready()),
                                         ("execute_instructions", self.executor_client.server_is_ready())) if not up]
        return f"waiting for {' and '.join(missing)}" if missing else "waiting for the executor's status"

    def _header(self, seconds_: float) -> Any:
        return Header(stamp=stamp(seconds_), frame_id="")

    def _publish_adaptation(self, event: Adaptation) -> None:
        self.get_logger().info(f"adaptation {event.trigger} ({event.detail}): {event.old_configuration} -> "
                               f"{event.new_configuration or '-'} via {' '.join(event.new_path) or '-'} "
                               f"[{event.plan_status}, {event.planning_time_s:.2f} s]")
        self.adaptation_pub.publish(AdaptationEvent(
            header=self._header(event.stamp_s), observed_at=stamp(event.observed_at_s), trigger=event.trigger,
            detail=event.detail, mode=event.mode, old_configuration=event.old_configuration,
            new_configuration=event.new_configuration, old_path=list(event.old_path),
            new_path=list(event.new_path), plan_status=event.plan_status, plan_id=event.plan_id,
            planning_time_s=event.planning_time_s if math.isfinite(event.planning_time_s) else 0.0))

    def say_goodbye(self) -> None:
        self.heartbeat.say_goodbye()


def main(argv: list[str] | None = None) -> int:
    return run_node(ManagerNode, argv, threads=THREADS)


if __name__ == "__main__":
    sys.exit(main())
