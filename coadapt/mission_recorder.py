"""The runner's own node, `mission_runner`: it records the run, publishes the scheduled
perturbations when simulated time reaches them, and performs `node_kill` (whoever asked for it:
the schedule or `coadapt perturb`), answering it on `perturbation_events` as the runner.

A thin wrapper: callbacks convert messages into coadapt.mission_outcome records (under a lock,
as the runner's main thread reads them) and the schedule decides what is due. The node spins in
a thread of the runner process (`RecorderThread`), in its own rclpy context without rclpy's
signal handlers, so Ctrl-C stays the runner's, and is shut down and joined before rclpy.

Subscribes /clock, `ground_truth/pose`, `battery_state`, `collisions`, `adaptations`,
`mission/status` (latched), `perturbation_events`, `perturbation` and the nodes' heartbeats;
publishes `perturbation`, `perturbation_events`, and the goodbye beats of a node whose process
the supervisor saw exit (`farewell`); with an instruction graph to run, it is the
`execute_instructions` client.
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from coadapt_msgs.action import ExecuteInstructions
from coadapt_msgs.msg import (
    AdaptationEvent,
    Collision,
    ExecutionStatus,
    Heartbeat,
    Instruction,
    MissionStatus,
    Perturbation,
    PerturbationEvent,
)
from geometry_msgs.msg import PoseStamped
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, ShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState

from adaptation_manager.analysis.mission import Adaptation
from coadapt.graph_spec import COMPONENT_MODULES, NAVIGATION, RESTARTABLE, RUNNER_NODE, SIMULATOR
from coadapt.mission_outcome import (
    CollisionRecord,
    MissionState,
    PerturbationRecord,
    PerturbationSchedule,
    PoseSample,
    RunRecord,
)
from coadapt.perturbation_syntax import PerturbationSpec
from coadapt.run_setup import InstructionPlan
from robot_sim.ros_conversions import NOMINAL_VOLTAGE_V
from ros_interfaces import qos
from ros_interfaces.action_client import OrderedActionClient
from ros_interfaces.heartbeat import DYING_BEATS, heartbeat, heartbeat_topic
from ros_interfaces.node_main import ros_environment_defaults

TRAJECTORY_PERIOD_S = 0.25  # a pose sample every this many simulated seconds is plenty for a picture
HANDLED_BY = "runner"
# The nodes whose beats tell that the managed robot is up (the probes' process by its liveness probe)
ROBOT_NODES = (SIMULATOR, *COMPONENT_MODULES, NAVIGATION, "liveness_probe")
SERVER_CHECK_PERIOD_S = 0.5  # wall
# A goal unanswered this long (wall) is sent again: Fast DDS may lose the first requests or
# answers between a new client and a server though the server showed as ready. Resending a graph
# is safe: the executor's new goal preempts the first, and component changes are idempotent.
GOAL_ANSWER_TIMEOUT_S = 3.0
GOAL_ATTEMPTS = 5


def seconds(stamp: Time) -> float:
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def stamp_of(t: float) -> Time:
    ns = max(0, round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def perturbation_message(spec: PerturbationSpec, t: float) -> Perturbation:
    msg = Perturbation(kind=spec.kind, target=spec.target, x=float(spec.x), y=float(spec.y), value=float(spec.value))
    msg.header.stamp = stamp_of(t)
    msg.header.frame_id = "map"
    return msg


def spec_of(msg: Perturbation) -> PerturbationSpec:
    return PerturbationSpec(msg.kind, msg.target, msg.x, msg.y, msg.value)


def instruction_messages(steps: Sequence[tuple[str, tuple[str, ...]]]) -> list[Instruction]:
    """A straight-line graph: vertex i does step i, then i+1; the last one is End."""
    vertices = [Instruction(id=i, action=action, args=list(args), next=i + 1)
                for i, (action, args) in enumerate(steps, start=1)]
    vertices.append(Instruction(id=len(steps) + 1, action="End", args=[], next=0))
    return vertices


class MissionRecorder(Node):  # type: ignore[misc]  # rclpy is untyped here
    """Records into `record` (guarded by `lock`); `kill(node)` performs a node_kill and says
    (accepted, message). What it does is written to `log_path` (the terminal is the summary's)."""

    def __init__(self, context: Context, record: RunRecord, lock: threading.Lock, schedule: PerturbationSchedule,
                 kill: Callable[[str], tuple[bool, str]], log_path: Path,
                 instructions: InstructionPlan | None = None) -> None:
        super().__init__(RUNNER_NODE, context=context)
        self.record, self.lock, self.schedule, self.kill = record, lock, schedule, kill
        self.log_path = log_path
        log_path.parent.mkdir(parents=True, exist_ok=True)
        self.now_s = 0.0
        self.mission_start_s: float | None = None  # sim time the managing system was started
        self.clock_seen = threading.Event()
        self._last_pose_t = -math.inf
        self.perturbation_pub = self.create_publisher(Perturbation, "perturbation", qos.command_qos())
        self.event_pub = self.create_publisher(PerturbationEvent, "perturbation_events", qos.event_qos())
        self.create_subscription(Clock, "/clock", self._on_clock, qos.clock_qos())
        self.create_subscription(PoseStamped, "ground_truth/pose", self._on_pose, qos.sensor_data_qos())
        self.create_subscription(BatteryState, "battery_state", self._on_battery, qos.state_qos())
        self.create_subscription(Collision, "collisions", self._on_collision, qos.event_qos())
        self.create_subscription(AdaptationEvent, "adaptations", self._on_adaptation, qos.event_qos())
        self.create_subscription(MissionStatus, "mission/status", self._on_mission, qos.latched_qos())
        self.create_subscription(ExecutionStatus, "execution/status", self._on_execution, qos.latched_qos())
        self.create_subscription(PerturbationEvent, "perturbation_events", self._on_event, qos.event_qos())
        self.create_subscription(Perturbation, "perturbation", self._on_perturbation, qos.command_qos())
        self._instances: dict[str, str] = {}  # node name (no "/") -> the instance id its latest beat carried
        self._beats: dict[str, Any] = {}  # node name -> a publisher on its heartbeat topic, for its farewell
        for name in (*ROBOT_NODES, *sorted(RESTARTABLE)):
            self.create_subscription(Heartbeat, heartbeat_topic(name), self._on_heartbeat, qos.heartbeat_qos())
            self._beats[name] = self.create_publisher(Heartbeat, heartbeat_topic(name), qos.heartbeat_qos())
        self.instructions = instructions
        self._goals_sent = 0
        self._attempt = 0  # only the latest attempt's answers count
        self._unanswered_since: float | None = None
        self._resends = 0
        if instructions is not None:
            self.executor_client = OrderedActionClient(self, ExecuteInstructions, "execute_instructions")
            self._server_timer = self.create_timer(SERVER_CHECK_PERIOD_S, self._send_when_ready,
                                                   clock=RclClock(clock_type=ClockType.STEADY_TIME))

    def _on_heartbeat(self, msg: Heartbeat) -> None:
        if not msg.dying:
            with self.lock:
                self._instances[msg.node.lstrip("/")] = msg.instance_id

    @property
    def heard(self) -> set[str]:
        """The nodes whose heartbeat reached the runner (names without "/"); read it under `lock`."""
        return set(self._instances)

    def farewell(self, name: str, why: str) -> None:
        """Say goodbye for node `name`, whose process the supervisor saw exit: the liveness probe
        reports it offline at once instead of after its 1 s of silence. Only for the instance
        last heard (a restarted one beats with a new id, which the probe takes as back)."""
        with self.lock:
            instance = self._instances.get(name)
        publisher = self._beats.get(name)
        if instance is None or publisher is None:
            return  # never heard: the probe's start-up grace tells
        self.note(f"{name} exited ({why}): goodbye sent for instance {instance}")
        for _ in range(DYING_BEATS):  # best effort, as the node's own goodbye
            publisher.publish(heartbeat(f"/{name}", instance, dying=True))

    def note(self, text: str) -> None:
        """One line of what the runner did, stamped with simulated time, in its log file."""
        with self.log_path.open("a", encoding="utf-8") as log:
            log.write(f"[t={self.now_s:.2f}] {text}\n")

    # ---- time and the schedule ----------------------------------------------------------------

    def _on_clock(self, msg: Clock) -> None:
        self.now_s = seconds(msg.clock)
        with self.lock:
            self.record.end_t = max(self.record.end_t, self.now_s)
            self.record.end_wall_s = time.monotonic()
        self.clock_seen.set()
        # Held until the simulator's subscription has matched ours (ours counts as one): a
        # perturbation published before that, at T=0 say, would reach nobody.
        if self.perturbation_pub.get_subscription_count() < 2 or self.mission_start_s is None:
            return
        for due in self.schedule.due(self.now_s - self.mission_start_s):
            self.note(f"publishing scheduled perturbation {due.describe()}")
            self.perturbation_pub.publish(perturbation_message(due.perturbation, self.now_s))

    def begin_mission(self) -> None:
        """The mission's time 0, which scheduled perturbations count from: the manager's initial
        plan (or, with --instructions, the first graph sent), when the robot sets off."""
        if self.mission_start_s is not None:
            return
        with self.lock:
            self.mission_start_s = self.now_s
            self.record.mission_start_t = self.now_s
            self.record.mission_start_wall_s = time.monotonic()
        self.note("the robot sets off: the mission begins")

    # ---- recording ------------------------------------------------------------------------------

    def _on_pose(self, msg: PoseStamped) -> None:
        t = seconds(msg.header.stamp)
        if t - self._last_pose_t >= TRAJECTORY_PERIOD_S:
            self._last_pose_t = t
            with self.lock:
                self.record.trajectory.append(PoseSample(t, msg.pose.position.x, msg.pose.position.y))

    def _on_battery(self, msg: BatteryState) -> None:
        if math.isfinite(msg.charge):
            with self.lock:
                self.record.battery_mwh = msg.charge * NOMINAL_VOLTAGE_V * 1000.0

    def _on_collision(self, msg: Collision) -> None:
        with self.lock:
            self.record.collisions.append(CollisionRecord(seconds(msg.header.stamp), msg.x, msg.y, msg.speed_mps,
                                                          msg.what, msg.harmful))

    def _on_adaptation(self, msg: AdaptationEvent) -> None:
        record = Adaptation(
            trigger=msg.trigger, detail=msg.detail, mode=msg.mode, old_configuration=msg.old_configuration,
            new_configuration=msg.new_configuration, old_path=tuple(msg.old_path), new_path=tuple(msg.new_path),
            plan_status=msg.plan_status, plan_id=msg.plan_id, planning_time_s=msg.planning_time_s,
            observed_at_s=seconds(msg.observed_at), stamp_s=seconds(msg.header.stamp))
        self.note(f"adaptation at t={record.stamp_s:.2f} s: {record.trigger} -> {record.new_configuration}")
        if record.trigger == "initial":
            self.begin_mission()
        with self.lock:
            self.record.adaptations.append(record)

    def _on_execution(self, msg: ExecutionStatus) -> None:
        """When each plan's first command began (the executor reports `running` as it starts)."""
        if msg.state == ExecutionStatus.RUNNING and msg.plan_id:
            with self.lock:
                self.record.plan_started_wall_s.setdefault(msg.plan_id, time.monotonic())

    def _on_mission(self, msg: MissionStatus) -> None:
        with self.lock:
            self.record.mission = MissionState(seconds(msg.header.stamp), msg.state, msg.message)
        if msg.state not in ("", MissionStatus.STARTING):
            # latched, so never missed (an `initial` adaptation event can be, before discovery)
            self.begin_mission()

    def _on_event(self, msg: PerturbationEvent) -> None:
        record = PerturbationRecord(seconds(msg.header.stamp), spec_of(msg.perturbation), msg.accepted, msg.message,
                                    msg.handled_by, wall_s=time.monotonic())
        self.note(f"{msg.handled_by} {'applied' if msg.accepted else 'rejected'} {record.perturbation.describe()}: "
                  f"{msg.message}")
        with self.lock:
            self.record.perturbations.append(record)

    # ---- node_kill --------------------------------------------------------------------------------

    def _on_perturbation(self, msg: Perturbation) -> None:
        if msg.kind != Perturbation.NODE_KILL:
            return  # the simulator's
        accepted, message = self.kill(msg.target)
        event = PerturbationEvent(perturbation=msg, accepted=accepted, message=message, handled_by=HANDLED_BY)
        event.header.stamp = stamp_of(self.now_s)
        self.event_pub.publish(event)

    # ---- a given instruction graph (--instructions) ---------------------------------------------

    def _send_when_ready(self) -> None:
        """Send the first graph once the executor is there; later, resend one left unanswered."""
        if self._goals_sent == 0:
            if self.clock_seen.is_set() and self.executor_client.server_is_ready():
                self._send_next()
            return
        since = self._unanswered_since
        if since is not None and time.monotonic() - since > GOAL_ANSWER_TIMEOUT_S:
            if self._resends >= GOAL_ATTEMPTS:
                self._unanswered_since = None
                self._finish(False, f"the executor never answered (asked {GOAL_ATTEMPTS + 1} times)")
                return
            self._resends += 1
            self._goals_sent -= 1
            self.note("no answer from the executor: sending the graph again")
            self._send_next()

    def _send_next(self) -> None:
        plan = self.instructions
        assert plan is not None
        goal = ExecuteInstructions.Goal()
        if self._goals_sent == 0 and plan.bring_up:
            goal.plan_id = "bring-up"
            goal.instructions = instruction_messages(plan.bring_up)
        else:
            goal.plan_id = "instructions"
            goal.cp3_text = plan.cp3_text
            goal.instructions = [Instruction(id=i, action=a, args=list(args), next=n)
                                 for i, a, args, n in plan.vertices]
        self._goals_sent += 1
        self.note(f"sending instruction graph {goal.plan_id!r} to the executor")
        self.begin_mission()
        self._attempt += 1
        self._unanswered_since = time.monotonic()
        future = self.executor_client.send_goal_async(goal)
        future.add_done_callback(lambda f, plan_id=goal.plan_id, attempt=self._attempt:
                                 self._on_goal_response(f, plan_id, attempt))

    def _on_goal_response(self, future: Future, plan_id: str, attempt: int) -> None:
        if attempt != self._attempt:
            return  # an answer to a graph sent again since
        self._unanswered_since = None
        handle = future.result()
        if handle is None or not handle.accepted:
            self._finish(False, f"the executor refused instruction graph {plan_id!r}")
            return
        handle.get_result_async().add_done_callback(lambda f: self._on_result(f, plan_id, attempt))

    def _on_result(self, future: Future, plan_id: str, attempt: int) -> None:
        if attempt != self._attempt:
            return
        response = future.result()
        result = response.result if response is not None else None
        if result is None or not result.success:
            outcome = result.outcome if result is not None else "no result"
            message = result.message if result is not None else ""
            self._finish(False, f"instruction graph {plan_id!r} {outcome}: {message}".rstrip(": "))
            return
        if plan_id == "bring-up":
            self._send_next()
        else:
            self._finish(True, f"instruction graph {plan_id!r} succeeded")

    def _finish(self, success: bool, message: str) -> None:
        self.note(message)
        with self.lock:
            self.record.mission = MissionState(self.now_s, "reached" if success else "failed", message)


class RecorderThread:
    """rclpy for the runner: its own context in `domain_id`, the recorder node spinning in a
    thread; `close()` stops the spin, joins the thread, destroys the node and shuts rclpy down
    (a thread still spinning at interpreter exit would abort the process)."""

    def __init__(self, domain_id: int, make: Callable[[Context], MissionRecorder]) -> None:
        ros_environment_defaults()
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.node = make(self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._spin, name="mission-runner-spin", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            while not self._stop.is_set() and self.context.ok():
                self.executor.spin_once(timeout_sec=0.1)
        except (ExternalShutdownException, ShutdownException):
            pass
        except BaseException as exc:  # reported by close()
            self.error = exc

    def close(self) -> None:
        self._stop.set()
        with contextlib.suppress(Exception):
            self.executor.wake()
        self._thread.join(timeout=10.0)
        self.executor.shutdown(timeout_sec=5.0)
        with contextlib.suppress(Exception):
            self.node.destroy_node()
        self.context.try_shutdown()
