"""The executor node: runs instruction graphs on the robot (docs/node-stack.md, "Executor").

A thin wrapper round adaptation_manager.execution: graph_check turns the goal (our vertices, or
CP3's text) into a checked Program before anything moves, and this node performs its steps.

Action server `execute_instructions` (coadapt_msgs/action/ExecuteInstructions):
- a graph that cannot run is answered at once with outcome `rejected`, naming the vertex and the
  action; nothing changes, and a plan already running goes on;
- a valid goal preempts the running one (its navigation goal cancelled; outcome `preempted`),
  then runs from `start_vertex` (0: the start);
- feedback per instruction: START, then SUCCESS or FAILED, with CP3's feedback string, published
  reliable keep-last-100 (ros_interfaces.qos.event_qos: a client subscribing the same way gets
  every one of a burst of quick steps);
- outcomes: succeeded | failed (naming the vertex) | rejected | canceled | preempted.

Steps:
- activate / deactivate: `<component>/get_state`, then `<component>/change_state` by label
  (`configure` first when unconfigured); finalized or silent for `component_timeout_s` → failed;
- speed: parameter `speed` of the navigation node (`<navigation>/set_parameters`), set before a
  move whose speed differs from the last one set;
- move: action `navigate_to_waypoint` (coadapt_msgs/action/GoToWaypoint); once navigation has
  been heard on `heartbeat`, a move during which its beats stop for NAVIGATION_SILENCE_S fails
  (a SIGKILLed server is otherwise seen gone only after DDS's 20 s lease);
- SetReconfiguring on `reconfiguring` (std_msgs/Bool), Deadline on `deadline` (std_msgs/Float64),
  both latched; a run that ends inside a reconfiguration block publishes `reconfiguring` false.

Publishes latched `execution/status` (coadapt_msgs/ExecutionStatus) on every change, and beats
on `heartbeat`. Parameters: `style` (architectural style file; "" the shipped one),
`navigation` (node name, default "navigation"), `component_timeout_s` (5.0),
`navigation_timeout_s` (10.0). Uses sim time unless `use_sim_time` is given; every timeout is
wall time (a component that does not answer is silent in wall time, whatever the clock).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from typing import Any

from coadapt_msgs.action import ExecuteInstructions, GoToWaypoint
from coadapt_msgs.msg import ExecutionStatus, Heartbeat, Instruction
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType, ParameterValue
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.srv import SetParameters
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidHandle
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.task import Future
from std_msgs.msg import Bool, Float64

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.execution.graph_check import (
    NAVIGATION,
    Activate,
    Deactivate,
    Deadline,
    MoveTo,
    Nothing,
    Program,
    Reconfiguring,
    SetSpeed,
    Step,
    check_cp3_text,
    check_vertices,
)
from adaptation_manager.execution.graph_errors import InstructionGraphError
from adaptation_manager.execution.graph_files import GraphGoal
from adaptation_manager.execution.lifecycle import DONE, OFFLINE, WAIT, next_transition
from adaptation_manager.knowledge.architecture import ArchitecturalStyle, load_style
from ros_interfaces.action_client import OrderedActionClient
from ros_interfaces.heartbeat import HeartbeatPublisher, heartbeat_topic
from ros_interfaces.node_main import StartupError, run_node
from ros_interfaces.qos import event_qos, heartbeat_qos, latched_qos

# One thread: every wait is an await (nothing blocks a callback). A MultiThreadedExecutor
# took twice the CPU (each wake-up handed to a pool thread) on two cores every plan waits for.
THREADS = 1
POLL_S = 0.05  # how often a service's readiness or a component between states is asked again
WATCH_S = 0.5  # how often a running move checks that navigation still beats
NAVIGATION_SILENCE_S = 2.0  # twice the liveness probe's timeout: a navigation node gone mid-move
NAVIGATION_UNHEARD_S = 6.0  # ...and a navigation answering goals but never heard beating
MAX_TRANSITIONS = 3  # unconfigured → inactive → active needs two
# A request unanswered this long is sent again (idempotent ones) or its effect read back (a
# transition): Fast DDS drops a service's reply to a client whose reply reader it has not yet
# matched ("failed to send response (timeout)"), and the client would wait out its whole timeout.
RESEND_S = 1.0
START, SUCCESS, FAILED = "START", "SUCCESS", "FAILED"


class _StepFailed(Exception):
    """The step cannot be done; the message says why (the run fails naming the vertex)."""


class _Unanswered(_StepFailed):
    """A service request got no reply in time."""


class _Stopped(Exception):
    """The run was preempted or canceled while the step waited."""


class _Gate:
    """A future set once, by whichever comes first (a reply, the run stopping, a timeout), that
    wakes the executor so the coroutine awaiting it resumes at once."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.future = Future()
        self._lock = threading.Lock()

    def open(self, why: Any) -> None:
        with self._lock:
            if self.future.done():
                return
            self.future.set_result(why)
        executor = self.node.executor
        if executor is not None:
            executor.wake()  # the waiting coroutine resumes when the executor next looks


class _Run:
    """One goal: its checked steps (or why it was rejected), progress, and how it stopped."""

    def __init__(self, goal_handle: Any, plan_id: str) -> None:
        self.goal_handle = goal_handle
        self.plan_id = plan_id
        self.program: Program | None = None
        self.steps: tuple[Step, ...] = ()
        self.error: InstructionGraphError | None = None
        self.previous: _Run | None = None
        self.stop_reason = ""  # "preempted" | "canceled"
        self.finished = Future()
        self.gates: set[_Gate] = set()
        self.lock = threading.Lock()
        self.speed_mps: float | None = None
        self.reconfiguring = False
        self.last_vertex = 0
        self.last_waypoint = ""

    def stop(self, reason: str) -> None:
        with self.lock:
            if self.stop_reason:
                return
            self.stop_reason = reason
            gates = list(self.gates)
        for gate in gates:
            gate.open("stopped")

    def watch(self, gate: _Gate) -> None:
        with self.lock:
            self.gates.add(gate)
            stopped = bool(self.stop_reason)
        if stopped:
            gate.open("stopped")

    def unwatch(self, gate: _Gate) -> None:
        with self.lock:
            self.gates.discard(gate)


class ExecutorNode(Node):  # type: ignore[misc]  # rclpy is untyped here
    def __init__(self, **node_options: Any) -> None:
        super().__init__("executor", **node_options)
        if "use_sim_time" not in getattr(self, "_parameter_overrides", {}):  # rclpy keeps them here
            self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        style_path = self._declare("style", "", "architectural style file (empty: the shipped CP3 style)")
        self.navigation = self._declare("navigation", "navigation", "name of the navigation node")
        self.component_timeout_s = self._declare_seconds("component_timeout_s", 5.0,
                                                         "wait this long for a component to answer")
        self.navigation_timeout_s = self._declare_seconds("navigation_timeout_s", 10.0,
                                                          "wait this long for navigation to answer")
        if not self.navigation:
            raise StartupError("navigation: must name the navigation node")
        try:
            self.style: ArchitecturalStyle = load_style(style_path or None)
        except InvalidInputError as exc:
            raise StartupError(f"style: {exc}") from None
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._client_group = ReentrantCallbackGroup()
        self._timer_group = ReentrantCallbackGroup()
        self._lock = threading.Lock()
        self._active: _Run | None = None
        self._runs: dict[bytes, _Run] = {}
        self._closing = False
        self._status_pub = self.create_publisher(ExecutionStatus, "execution/status", latched_qos())
        self._reconfiguring_pub = self.create_publisher(Bool, "reconfiguring", latched_qos())
        self._deadline_pub = self.create_publisher(Float64, "deadline", latched_qos())
        self._lifecycle = {
            name: (self.create_client(GetState, f"{name}/get_state", callback_group=self._client_group),
                   self.create_client(ChangeState, f"{name}/change_state", callback_group=self._client_group))
            for name in self.style.component_names}
        # Enable/Disable(navigation): the navigation node, whatever its name (a lifecycle node too)
        self._lifecycle[NAVIGATION] = (
            self.create_client(GetState, f"{self.navigation}/get_state", callback_group=self._client_group),
            self.create_client(ChangeState, f"{self.navigation}/change_state", callback_group=self._client_group))
        self._speed_client = self.create_client(SetParameters, f"{self.navigation}/set_parameters",
                                                callback_group=self._client_group)
        # its own exclusive group: navigation's replies do not wait behind the runs' coroutines
        self._navigate = OrderedActionClient(self, GoToWaypoint, "navigate_to_waypoint",
                                             callback_group=MutuallyExclusiveCallbackGroup())
        namespace = self.get_namespace().rstrip("/")
        self._navigation_fqn = self.navigation if self.navigation.startswith("/") else f"{namespace}/{self.navigation}"
        self._navigation_beat: float | None = None
        self.create_subscription(Heartbeat, heartbeat_topic(self.navigation), self._on_heartbeat, heartbeat_qos(),
                                 callback_group=MutuallyExclusiveCallbackGroup())
        self._server = ActionServer(
            self, ExecuteInstructions, "execute_instructions", execute_callback=self._execute,
            goal_callback=lambda _goal: GoalResponse.ACCEPT, handle_accepted_callback=self._accepted,
            cancel_callback=self._cancel, callback_group=ReentrantCallbackGroup(),
            feedback_pub_qos_profile=event_qos())  # a burst of quick steps must not drop any
        self.heartbeat = HeartbeatPublisher(self)
        self._publish_status("", ExecutionStatus.IDLE, 0, "", "ready")
        self.get_logger().info(f"executing instruction graphs on the {self.style.name} style; "
                               f"navigation: {self._navigation_fqn}")

    def _declare(self, name: str, default: str, description: str) -> str:
        descriptor = ParameterDescriptor(name=name, type=ParameterType.PARAMETER_STRING, description=description,
                                         read_only=True)
        try:
            return str(self.declare_parameter(name, default, descriptor).value)
        except Exception as exc:  # a value of the wrong type, as rclpy reports it
            raise StartupError(f"{name}: {exc}") from None

    def _declare_seconds(self, name: str, default: float, description: str) -> float:
        descriptor = ParameterDescriptor(
            name=name, type=ParameterType.PARAMETER_DOUBLE, description=description, read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=600.0)])
        try:
            return float(self.declare_parameter(name, default, descriptor).value)
        except Exception as exc:
            raise StartupError(f"{name}: must be a number of seconds from 0.1 to 600 ({exc})") from None

    def say_goodbye(self) -> None:
        self._closing = True
        self.heartbeat.say_goodbye()

    @property
    def going_away(self) -> bool:
        """Stopping: say_goodbye was called, or a signal shut rclpy's context down (its handler
        does that below Python, so no on_shutdown callback runs). A run cut off now is no failure."""
        return self._closing or not self.context.ok()

    # ---- goals -----------------------------------------------------------------------------

    def _accepted(self, goal_handle: Any) -> None:
        """Check the graph at once; a valid one preempts the running plan, a bad one does not."""
        request = goal_handle.request
        run = _Run(goal_handle, request.plan_id)
        try:
            run.program = self._check(request)
            run.steps = run.program.steps_from(request.start_vertex)
        except InstructionGraphError as exc:
            run.error = exc
            self.get_logger().error(f"plan {request.plan_id!r} rejected: {exc}")
        if run.program is not None:
            for note in run.program.notes:
                self.get_logger().warning(f"plan {request.plan_id!r}: {note}")
        with self._lock:
            if run.error is None:
                run.previous, self._active = self._active, run
            self._runs[bytes(goal_handle.goal_id.uuid)] = run
        if run.previous is not None:
            self.get_logger().info(f"plan {request.plan_id!r} preempts plan {run.previous.plan_id!r}")
            run.previous.stop("preempted")
        goal_handle.execute()

    def _check(self, request: Any) -> Program:
        if request.instructions:
            return check_vertices(request.instructions, self.style)
        if request.cp3_text.strip():
            return check_cp3_text(request.cp3_text, self.style)
        raise InstructionGraphError("the goal has neither instructions nor cp3_text")

    def _cancel(self, goal_handle: Any) -> CancelResponse:
        with self._lock:
            run = self._runs.get(bytes(goal_handle.goal_id.uuid))
        if run is not None:
            run.stop("canceled")
        return CancelResponse.ACCEPT

    async def _execute(self, goal_handle: Any) -> Any:
        with self._lock:
            run = self._runs[bytes(goal_handle.goal_id.uuid)]
        try:
            if run.error is not None:
                return self._reject(run)
            return await self._run(run)
        except Exception:
            if not self.going_away:
                raise
            return ExecuteInstructions.Result(outcome="failed", message="the executor stopped")
        finally:
            self._finish(run)

    def _reject(self, run: _Run) -> Any:
        error = run.error
        assert error is not None
        with self._lock:
            idle = self._active is None
        if idle:
            self._publish_status(run.plan_id, ExecutionStatus.FAILED, 0, "", f"rejected: {error}")
        run.goal_handle.abort()
        return ExecuteInstructions.Result(outcome="rejected", success=False, failed_vertex=error.vertex or 0,
                                          failed_action=error.failed_action, message=str(error))

    async def _run(self, run: _Run) -> Any:
        previous = run.previous
        if previous is not None:
            waited = await self._wait(run, previous.finished, self._preempt_timeout_s())
            if waited == "timeout":
                self.get_logger().warning(f"plan {previous.plan_id!r} did not stop in time; going on")
        current: Step | None = None  # the step started and not yet done
        try:
            if run.stop_reason:
                raise _Stopped
            self._publish_status(run.plan_id, ExecutionStatus.RUNNING, 0, "", "started")
            for step in run.steps:
                if run.stop_reason:
                    raise _Stopped
                current = step
                self._feedback(run, step, START, step.operation.describe())
                self._publish_status(run.plan_id, ExecutionStatus.RUNNING, run.last_vertex, run.last_waypoint,
                                     f"vertex {step.vertex}: {step.text}")
                message = await self._perform(run, step)
                run.last_vertex = step.vertex
                if isinstance(step.operation, MoveTo):
                    run.last_waypoint = step.operation.waypoint
                self._feedback(run, step, SUCCESS, message)
                current = None
        except _Stopped:
            return self._stopped(run, current)
        except _StepFailed as exc:
            return self._failed(run, current, str(exc))
        except Exception as exc:  # a bug: the run fails rather than the node
            if self.going_away:  # the node is going away under the run: nothing left to report on
                raise
            self.get_logger().error(f"plan {run.plan_id!r}: internal error: {type(exc).__name__}: {exc}")
            return self._failed(run, current, f"internal error: {type(exc).__name__}: {exc}")
        assert run.program is not None
        end = run.program.end_vertex
        self._end_reconfiguration(run)
        self._publish_status(run.plan_id, ExecutionStatus.SUCCEEDED, end, run.last_waypoint, "reached end")
        run.goal_handle.succeed()
        return ExecuteInstructions.Result(outcome="succeeded", success=True, last_completed_vertex=end,
                                          message=f"reached end (vertex {end})")

    def _stopped(self, run: _Run, step: Step | None) -> Any:
        reason = run.stop_reason or "canceled"
        if step is not None:
            self._feedback(run, step, FAILED, reason, cp3_state="CANCELED")
        self._end_reconfiguration(run)
        state = ExecutionStatus.PREEMPTED if reason == "preempted" else ExecutionStatus.CANCELED
        self._publish_status(run.plan_id, state, run.last_vertex, run.last_waypoint, reason)
        if reason == "canceled" and run.goal_handle.is_cancel_requested:
            run.goal_handle.canceled()
        else:
            run.goal_handle.abort()
        return ExecuteInstructions.Result(outcome=reason, success=False, last_completed_vertex=run.last_vertex,
                                          message=reason)

    def _failed(self, run: _Run, step: Step | None, why: str) -> Any:
        vertex, action = (step.vertex, step.action) if step is not None else (0, "")
        message = f"vertex {vertex}: {step.text}: {why}" if step is not None else why
        self.get_logger().error(f"plan {run.plan_id!r} failed: {message}")
        if step is not None:
            self._feedback(run, step, FAILED, why)
        self._end_reconfiguration(run)
        self._publish_status(run.plan_id, ExecutionStatus.FAILED, run.last_vertex, run.last_waypoint, message)
        run.goal_handle.abort()
        return ExecuteInstructions.Result(outcome="failed", success=False, last_completed_vertex=run.last_vertex,
                                          failed_vertex=vertex, failed_action=action, message=message)

    def _finish(self, run: _Run) -> None:
        with self._lock:
            if self._active is run:
                self._active = None
            self._runs.pop(bytes(run.goal_handle.goal_id.uuid), None)
        run.finished.set_result(True)
        executor = self.executor
        if executor is not None and not self.going_away:
            executor.wake()

    def _preempt_timeout_s(self) -> float:
        return self.component_timeout_s + 2 * self.navigation_timeout_s

    def _end_reconfiguration(self, run: _Run) -> None:
        if run.reconfiguring:
            self._reconfiguring_pub.publish(Bool(data=False))
            run.reconfiguring = False

    # ---- steps -----------------------------------------------------------------------------

    async def _perform(self, run: _Run, step: Step) -> str:
        operation = step.operation
        if isinstance(operation, Activate | Deactivate):
            activate = isinstance(operation, Activate)
            done = [await self._set_component(run, name, activate) for name in operation.components]
            return "; ".join(done)
        if isinstance(operation, SetSpeed):
            await self._set_speed(run, operation.speed_mps)
            return f"speed {operation.speed_mps:g} m/s"
        if isinstance(operation, MoveTo):
            return await self._move(run, operation)
        if isinstance(operation, Reconfiguring):
            self._reconfiguring_pub.publish(Bool(data=operation.active))
            run.reconfiguring = operation.active
            return f"reconfiguring {'on' if operation.active else 'off'}"
        if isinstance(operation, Deadline):
            self._deadline_pub.publish(Float64(data=operation.seconds))
            return f"deadline {operation.seconds:g} s"
        assert isinstance(operation, Nothing)
        return operation.reason

    async def _set_component(self, run: _Run, component: str, activate: bool) -> str:
        get_state, change_state = self._lifecycle[component]
        wanted = "active" if activate else "inactive"
        state = await self._state_of(run, component, get_state)
        transitions = 0
        settle_by = time.monotonic() + self.component_timeout_s
        while True:
            transition = next_transition(state, activate)
            if transition == DONE:
                return f"{component} {state}"
            if transition == OFFLINE:
                raise _StepFailed(f"{component} is {state} (offline): it cannot be made {wanted}")
            if transition == WAIT:
                if time.monotonic() > settle_by:
                    raise _StepFailed(f"{component} is still {state} after {self.component_timeout_s:g} s")
                await self._sleep(run, POLL_S)
            elif transitions == MAX_TRANSITIONS:
                raise _StepFailed(f"{component} did not become {wanted} (it is {state})")
            else:
                transitions += 1
                request = ChangeState.Request(transition=Transition(label=transition))
                try:
                    response = await self._call(run, change_state, request, f"{component}/change_state",
                                                resend=False)
                except _Unanswered:  # its reply may be lost while it made the transition: ask
                    state = await self._state_of(run, component, get_state)
                    continue
                if not response.success:
                    now = await self._state_of(run, component, get_state)
                    raise _StepFailed(f"{component} refused the transition '{transition}' (it is {now})")
            state = await self._state_of(run, component, get_state)

    async def _state_of(self, run: _Run, component: str, client: Any) -> str:
        response = await self._call(run, client, GetState.Request(), f"{component}/get_state")
        return str(response.current_state.label)

    async def _set_speed(self, run: _Run, speed: float) -> None:
        value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=speed)
        request = SetParameters.Request(parameters=[ParameterMsg(name="speed", value=value)])
        response = await self._call(run, self._speed_client, request, f"{self.navigation}/set_parameters",
                                    self.navigation_timeout_s)
        result = response.results[0] if response.results else None
        if result is None or not result.successful:
            reason = result.reason if result is not None else "no result"
            raise _StepFailed(f"{self.navigation} refused speed {speed:g} m/s: {reason}")
        run.speed_mps = speed

    async def _move(self, run: _Run, move: MoveTo) -> str:
        if run.speed_mps is None or abs(run.speed_mps - move.speed_mps) > 1e-9:
            await self._set_speed(run, move.speed_mps)
        await self._until_ready(run, self._navigate.server_is_ready, "navigate_to_waypoint",
                                self.navigation_timeout_s)
        goal = GoToWaypoint.Goal(waypoint=move.waypoint, x=move.x, y=move.y, heading=move.heading)
        sent = self._navigate.send_goal_async(goal)
        waited = await self._wait(run, sent, self.navigation_timeout_s)
        if waited != "done":
            sent.add_done_callback(self._cancel_late_goal)
            if waited == "stopped":
                raise _Stopped
            raise _StepFailed(f"navigate_to_waypoint did not answer the goal within {self.navigation_timeout_s:g} s")
        handle = sent.result()
        if not handle.accepted:
            raise _StepFailed("navigate_to_waypoint refused the goal")
        return await self._follow(run, move, handle)

    async def _follow(self, run: _Run, move: MoveTo, handle: Any) -> str:
        """Wait for navigation to finish the goal, cancelling it if the run stops or
        navigation stops beating."""
        result = handle.get_result_async()
        move_started = time.monotonic()
        while True:
            waited = await self._wait(run, result, WATCH_S)
            if waited == "done":
                break
            if waited == "stopped":
                await self._cancel_navigation(handle, result)
                raise _Stopped
            beat = self._navigation_beat
            # never heard (a fresh executor may not have discovered its beats yet): allow longer
            silent = time.monotonic() - beat > NAVIGATION_SILENCE_S if beat is not None \
                else time.monotonic() - move_started > NAVIGATION_UNHEARD_S
            if silent:
                handle.cancel_goal_async()  # should it come back
                raise _StepFailed(f"{self.navigation} stopped beating during the move")
        outcome = result.result().result
        if not outcome.arrived:
            raise _StepFailed(f"navigation: {outcome.outcome or 'not arrived'} "
                              f"({outcome.distance_left_m:.2f} m left)")
        where = move.waypoint or f"({move.x:g}, {move.y:g})"
        return f"arrived at {where}"

    async def _cancel_navigation(self, handle: Any, result: Future) -> None:
        """Cancel the navigation goal and wait (bounded) for navigation to say it stopped."""
        cancelled = handle.cancel_goal_async()
        await self._wait(None, cancelled, self.navigation_timeout_s)
        if await self._wait(None, result, self.navigation_timeout_s) != "done":
            self.get_logger().warning("navigation did not confirm the cancelled goal")

    def _cancel_late_goal(self, sent: Future) -> None:
        """A goal accepted after its run stopped waiting for it: cancel it."""
        handle = sent.result()
        if handle is not None and handle.accepted:
            handle.cancel_goal_async()

    def _on_heartbeat(self, beat: Heartbeat) -> None:
        if beat.node == self._navigation_fqn and not beat.dying:
            self._navigation_beat = time.monotonic()

    # ---- waiting without blocking a thread -------------------------------------------------

    async def _call(self, run: _Run, client: Any, request: Any, what: str, timeout_s: float | None = None,
                    resend: bool = True) -> Any:
        """The reply to `request` (the service may take `timeout_s` to appear, and as long to
        answer). Unanswered after RESEND_S, it is sent again when `resend` (it is idempotent);
        otherwise _Unanswered, for the caller to read back what it did."""
        timeout = timeout_s if timeout_s is not None else self.component_timeout_s
        await self._until_ready(run, client.service_is_ready, what, timeout)
        deadline = time.monotonic() + timeout
        while True:
            future = client.call_async(request)
            waited = await self._wait(run, future, min(RESEND_S, deadline - time.monotonic()))
            if waited == "done":
                return future.result()
            client.remove_pending_request(future)
            if waited == "stopped":
                raise _Stopped
            if not resend:
                raise _Unanswered(f"{what} did not answer within {RESEND_S:g} s")
            if time.monotonic() >= deadline:
                raise _Unanswered(f"{what} did not answer within {timeout:g} s")

    async def _until_ready(self, run: _Run, ready: Any, what: str, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while not ready():
            if time.monotonic() >= deadline:
                raise _StepFailed(f"{what} is not there (waited {timeout_s:g} s)")
            await self._sleep(run, POLL_S)

    async def _sleep(self, run: _Run, seconds: float) -> None:
        if await self._wait(run, Future(), seconds) == "stopped":
            raise _Stopped

    async def _wait(self, run: _Run | None, future: Future, timeout_s: float) -> str:
        """'done' once `future` is, 'stopped' once `run` is (None: never), 'timeout' after
        `timeout_s` of wall time, whichever comes first."""
        if future.done():
            return "done"
        gate = _Gate(self)
        future.add_done_callback(lambda _done: gate.open("done"))
        timer = self.create_timer(timeout_s, lambda: gate.open("timeout"), callback_group=self._timer_group,
                                  clock=self._steady)
        if run is not None:
            run.watch(gate)
        try:
            return str(await gate.future)
        finally:
            if run is not None:
                run.unwatch(gate)
            try:
                timer.cancel()
                self.destroy_timer(timer)
            except InvalidHandle:  # the node is being destroyed under a wait cut off by shutdown
                if not self.going_away:
                    raise

    # ---- reporting -------------------------------------------------------------------------

    def _feedback(self, run: _Run, step: Step, state: str, message: str, cp3_state: str | None = None) -> None:
        cp3 = step.feedback(cp3_state or state, message)
        run.goal_handle.publish_feedback(ExecuteInstructions.Feedback(
            vertex=step.vertex, action=step.action, state=state, message=message, cp3_feedback=cp3))
        self.get_logger().info(f"plan {run.plan_id!r}: {cp3}")

    def _publish_status(self, plan_id: str, state: str, last_vertex: int, last_waypoint: str, message: str) -> None:
        status = ExecutionStatus(plan_id=plan_id, state=state, last_completed_vertex=last_vertex,
                                 last_waypoint=last_waypoint, message=message)
        status.header.stamp = self.get_clock().now().to_msg()
        self._status_pub.publish(status)


def goal_message(goal: GraphGoal) -> Any:
    """The ExecuteInstructions goal for a GraphGoal: what `coadapt run --instructions FILE` sends
    (graph_files.load_graph_file(FILE).goal), or the manager for a plan (graph_files.goal_of_graph)."""
    return ExecuteInstructions.Goal(
        plan_id=goal.plan_id, cp3_text=goal.cp3_text, start_vertex=goal.start_vertex,
        instructions=[Instruction(id=v.id, action=v.action, args=list(v.args), next=v.next or 0)
                      for v in goal.instructions])


def main(argv: Sequence[str] | None = None) -> int:
    return run_node(ExecutorNode, argv, threads=THREADS)


if __name__ == "__main__":
    raise SystemExit(main())
