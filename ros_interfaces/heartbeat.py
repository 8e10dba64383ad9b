"""Heartbeats: every node of the stack says it is alive on its own `~/heartbeat` (e.g.
`/amcl/heartbeat`) every 0.2 s of wall time.

A SIGKILLed process sends nothing more, and DDS itself notices a dead participant only after its
lease (20 s in Fast DDS), so liveness is judged from these beats: a monitor that hears nothing
from a node for its timeout (1 s) declares it gone. The timer runs on the steady clock in its own
callback group, so a paused simulation or a long callback elsewhere does not silence it. A clean
stop sends a few beats with `dying` set, so the monitor can tell a stop from a crash.
One topic per node, so that a monitor takes the beats of the nodes it watches and no others
(the executor watches navigation only): on two cores, every message a Python node need not
take is CPU the others get.
"""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable

from builtin_interfaces.msg import Time
from coadapt_msgs.msg import Heartbeat
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from ros_interfaces.qos import heartbeat_qos

HEARTBEAT_PERIOD_S = 0.2
DEFAULT_TIMEOUT_S = 1.0  # a monitor declares a node gone after this long without a beat
DYING_BEATS = 3


def heartbeat_topic(node: str) -> str:
    """The topic `node` (a name relative to the namespace, or absolute) beats on."""
    return f"{node.rstrip('/')}/heartbeat"


def _wall_stamp() -> Time:
    ns = time.time_ns()
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def heartbeat(node: str, instance_id: str, state: tuple[int, str] = (0, ""), dying: bool = False) -> Heartbeat:
    """One beat of `node`'s instance, stamped now. A `dying` one sent by someone else is a
    farewell for a process that cannot send it: its supervisor saw it exit (as launch's
    OnProcessExit tells), so the monitors need not wait out their silence timeout."""
    return Heartbeat(node=node, instance_id=instance_id, state_id=state[0], state_label=state[1], dying=dying,
                     wall_stamp=_wall_stamp())


class HeartbeatPublisher:
    """Beats for `node`; `state` gives its lifecycle (id, label), or (0, "") for a plain node."""

    def __init__(self, node: Node, state: Callable[[], tuple[int, str]] = lambda: (0, "")) -> None:
        self._node = node
        self._state = state
        self.instance_id = uuid.uuid4().hex
        self._publisher = node.create_publisher(Heartbeat, "~/heartbeat", heartbeat_qos())
        self._timer = node.create_timer(HEARTBEAT_PERIOD_S, self.beat, MutuallyExclusiveCallbackGroup(),
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))

    def beat(self, dying: bool = False) -> None:
        self._publisher.publish(heartbeat(self._node.get_fully_qualified_name(), self.instance_id, self._state(),
                                          dying))

    def say_goodbye(self) -> None:
        """Send the `dying` beats of a clean stop and stop beating. rclpy's signal handling may
        shut the context down first (SIGINT races the caller's check): then no beat can go out,
        the monitors' timeout tells instead, and the process still ends cleanly."""
        self._timer.cancel()
        try:
            for _ in range(DYING_BEATS):
                self.beat(dying=True)
        except RuntimeError:  # rclpy's RCLError: "publisher's context is invalid"
            if self._node.context.ok():
                raise
