"""Nodes that share a process take /clock once.

With `use_sim_time`, every rclpy node subscribes /clock on its own (its TimeSource). At 5x real
time the simulator's 10 Hz clock is 50 messages a wall second to each subscription, and in
rclpy each costs about 1.3 ms of the process's one executor thread: the seven probes in one
process spent a third of a core on seven copies of the same message. Here the first node that
uses sim time keeps its subscription and drives the clocks of the others, which give theirs up;
every node still reads sim time from its own clock, and its timers still follow it.

rclpy 7.1.6 has no public way to hand a node's clock to another time source, so this reaches
into `Node._time_source` (the TimeSource every node makes for itself).
"""

from __future__ import annotations

from collections.abc import Sequence

from rclpy.node import Node
from rclpy.time_source import USE_SIM_TIME_NAME, TimeSource


def _time_source(node: Node) -> TimeSource:
    source = getattr(node, "_time_source", None)
    if not isinstance(source, TimeSource):
        raise RuntimeError(f"{node.get_name()}: rclpy's Node has no TimeSource to share (rclpy changed?)")
    return source


def share_sim_clock(nodes: Sequence[Node]) -> int:
    """Drive the clocks of every sim-time node in `nodes` from the first one's /clock
    subscription; the others drop theirs. Returns how many subscriptions were dropped."""
    on_sim_time = [node for node in nodes if node.get_parameter(USE_SIM_TIME_NAME).value is True]
    if len(on_sim_time) < 2:
        return 0
    driver = _time_source(on_sim_time[0])
    for node in on_sim_time[1:]:
        _time_source(node).detach_node()  # destroys its /clock subscription
        driver.attach_clock(node.get_clock())
    return len(on_sim_time) - 1
