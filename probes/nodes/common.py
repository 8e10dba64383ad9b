"""What every probe node shares: publishing observations, the once-a-second re-emission, its own
heartbeat, typed parameters refused by name, bad messages logged and dropped, and watching
components' lifecycle states (for the probes that judge something only while it is active).

Topics: publishes `observations` (coadapt_msgs/Observation, state_qos) and `heartbeat`;
`ComponentWatch` subscribes `heartbeat` (heartbeat_qos) and `<component>/transition_event`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from builtin_interfaces.msg import Time
from coadapt_msgs.msg import Heartbeat
from coadapt_msgs.msg import Observation as ObservationMsg
from lifecycle_msgs.msg import TransitionEvent
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterTypeException, ParameterException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from probes.liveness import ACTIVE, Beat, Instant, LivenessMonitor
from probes.observation import NANOSECONDS_PER_SECOND, Observation
from ros_interfaces.heartbeat import HeartbeatPublisher, heartbeat_topic
from ros_interfaces.node_main import StartupError
from ros_interfaces.qos import heartbeat_qos, state_qos

OBSERVATIONS_TOPIC = "observations"
RE_EMIT_PERIOD_S = 1.0
LIVENESS_CHECK_PERIOD_S = 0.1  # steady: a silent node is noticed within timeout + 0.1 s
SIM_CHECK_PERIOD_S = 0.25  # simulation time: rates and timeouts judged four times a simulated second
REJECT_LOG_PERIOD_S = 5.0


def transition_event_qos() -> QoSProfile:
    """What rcl_lifecycle publishes `~/transition_event` with: rmw's default profile (reliable,
    volatile, keep last 10; seen on the graph from rclpy 7.1.6's lifecycle node)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def stamp_ns(stamp: Time) -> int:
    return int(stamp.sec) * NANOSECONDS_PER_SECOND + int(stamp.nanosec)


def stamp_msg(ns: int) -> Time:
    sec, nanosec = divmod(max(0, ns), NANOSECONDS_PER_SECOND)
    return Time(sec=sec, nanosec=nanosec)


def observation_message(observation: Observation, probe: str) -> ObservationMsg:
    msg = ObservationMsg(probe=probe, kind=observation.kind, subject=observation.subject, state=observation.state,
                         value=float(observation.value), items=list(observation.items), detail=observation.detail)
    msg.header.stamp = stamp_msg(observation.stamp_ns)
    return msg


def steady_clock() -> Clock:
    return Clock(clock_type=ClockType.STEADY_TIME)


class ProbeNode(Node):  # type: ignore[misc]  # rclpy is untyped here
    """A probe: publishes what its monitor says, and re-emits the monitor's current observations
    once a second of wall time (so a manager that restarted catches up even while the
    simulation is paused)."""

    def __init__(self, name: str, **node_options: Any) -> None:
        super().__init__(name, **node_options)
        self.heartbeat = HeartbeatPublisher(self)
        self._observations = self.create_publisher(ObservationMsg, OBSERVATIONS_TOPIC, state_qos())
        self._rejected: dict[str, tuple[float, int]] = {}
        self._re_emissions = 0
        self.create_timer(RE_EMIT_PERIOD_S, self._re_emit, clock=steady_clock())

    def publish(self, observations: Iterable[Observation]) -> None:
        for observation in observations:
            self._observations.publish(observation_message(observation, self.get_name()))

    def current(self) -> list[Observation]:
        """The monitor's current observations (what the re-emission repeats)."""
        raise NotImplementedError

    def _re_emit(self) -> None:
        """Each second starting one subject further on: should a burst overflow a subscriber's
        keep-last queue, it is not always the same subjects' repeats that are lost."""
        current = self.current()
        if current:
            start = self._re_emissions % len(current)
            self.publish(current[start:] + current[:start])
        self._re_emissions += 1

    def sim_now_ns(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def reject(self, topic: str, problem: str) -> None:
        """Log a bad message and drop it: the first of a topic at once, then at most one line per
        REJECT_LOG_PERIOD_S with the number dropped since."""
        now = time.monotonic()
        last, dropped = self._rejected.get(topic, (-REJECT_LOG_PERIOD_S, 0))
        if now - last < REJECT_LOG_PERIOD_S:
            self._rejected[topic] = (last, dropped + 1)
            return
        since = f" ({dropped} more dropped since the last report)" if dropped else ""
        self.get_logger().warning(f"rejected a message on {topic}: {problem}{since}")
        self._rejected[topic] = (now, 0)

    def parameter(self, name: str, default: Any, description: str) -> Any:
        """Declare a parameter and read it; a value of the wrong type is a StartupError naming it."""
        try:
            value = self.declare_parameter(name, default).value
            return [] if value is None and isinstance(default, list) else value  # `:=[]` reads as None
        except (InvalidParameterTypeException, ParameterException) as exc:
            kind = {float: "a number with a decimal point (e.g. 1.0)", str: "a string", int: "an integer",
                    bool: "true or false", list: "a list of strings"}[type(default)]
            given = getattr(self, "_parameter_overrides", {}).get(name)  # rclpy keeps them here
            value = given.value if given is not None else exc
            raise StartupError(f"{name} ({description}): must be {kind}, got {value!r}") from None

    def say_goodbye(self) -> None:
        self.heartbeat.say_goodbye()


def beat_of(msg: Heartbeat) -> Beat:
    return Beat(node=msg.node, instance_id=msg.instance_id, state_id=int(msg.state_id), state_label=msg.state_label,
                dying=bool(msg.dying), wall_stamp_ns=stamp_ns(msg.wall_stamp))


class ComponentWatch:
    """The lifecycle state of some components as `node` observes them (heartbeats and
    transition events into a LivenessMonitor, checked on a steady timer); `on_change` gets
    every change."""

    def __init__(self, node: ProbeNode, names: Sequence[str], on_change: Callable[[list[Observation]], None],
                 timeout_s: float, startup_grace_s: float) -> None:
        self._node = node
        self._on_change = on_change
        try:
            self.monitor = LivenessMonitor(names, started_s=time.monotonic(), timeout_s=timeout_s,
                                           startup_grace_s=startup_grace_s)
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        for name in self.monitor.watched:
            node.create_subscription(Heartbeat, heartbeat_topic(name), self._on_beat, heartbeat_qos())
            node.create_subscription(TransitionEvent, f"{name}/transition_event", self._on_event(name),
                                     transition_event_qos())
        node.create_timer(LIVENESS_CHECK_PERIOD_S, self._check, clock=steady_clock())

    def is_active(self, name: str) -> bool:
        return self.monitor.state_of(name) == ACTIVE

    def instant(self) -> Instant:
        return Instant(steady_s=time.monotonic(), system_ns=time.time_ns(), sim_ns=self._node.sim_now_ns())

    def _on_beat(self, msg: Heartbeat) -> None:
        self._tell(self.monitor.on_beat(beat_of(msg), self.instant()))

    def _on_event(self, name: str) -> Callable[[TransitionEvent], None]:
        def on_event(msg: TransitionEvent) -> None:
            self._tell(self.monitor.on_transition(name, int(msg.goal_state.id), self.instant()))
        return on_event

    def _check(self) -> None:
        self._tell(self.monitor.check(self.instant()))

    def _tell(self, observations: list[Observation]) -> None:
        if observations:
            self._on_change(observations)
