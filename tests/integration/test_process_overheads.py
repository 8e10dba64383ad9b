"""What the stack's processes do to keep rclpy's per-wake-up cost down: no default QoS-event
handlers (ros_interfaces.event_handlers), and one /clock subscription for the nodes of one
process (ros_interfaces.shared_clock), whose clocks all still follow it."""

from __future__ import annotations

import pytest
from rclpy.context import Context
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from ros_interfaces import qos
from ros_interfaces.event_handlers import WARNINGS_ENV, drop_default_event_handlers
from ros_interfaces.shared_clock import share_sim_clock
from tests.integration.ros_env import Spinner, wait_until

TIMEOUT_S = 10.0


def _clock_subscriptions(node: Node) -> int:
    return sum(1 for sub in node.subscriptions if sub.topic_name == "/clock")


def test_the_warnings_can_be_asked_back(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(WARNINGS_ENV, "1")
    assert drop_default_event_handlers() is False


def test_publishers_and_subscriptions_come_without_default_event_handlers(rclpy_context: Context) -> None:
    node = Node("quiet_events", context=rclpy_context)
    try:
        assert drop_default_event_handlers() is True
        publisher = node.create_publisher(String, "quiet", 1)
        subscription = node.create_subscription(String, "quiet", lambda _msg: None, 1)
        assert publisher.event_handlers == [] and subscription.event_handlers == []
        # callbacks asked for explicitly still get their handler
        asked = node.create_publisher(String, "asked", 1,
                                      event_callbacks=PublisherEventCallbacks(incompatible_qos=lambda _e: None))
        heard = node.create_subscription(String, "asked", lambda _msg: None, 1,
                                         event_callbacks=SubscriptionEventCallbacks(incompatible_qos=lambda _e: None))
        assert len(asked.event_handlers) == 1 and len(heard.event_handlers) == 1
    finally:
        node.destroy_node()


def test_nodes_of_one_process_take_clock_once_and_all_follow_it(rclpy_context: Context, spinner: Spinner) -> None:
    sim_time = [Parameter("use_sim_time", value=True)]
    nodes = [Node(f"on_sim_time_{i}", context=rclpy_context, parameter_overrides=sim_time) for i in range(3)]
    wall = Node("on_wall_time", context=rclpy_context)
    source = Node("clock_source", context=rclpy_context)
    try:
        assert [_clock_subscriptions(n) for n in nodes] == [1, 1, 1]
        assert share_sim_clock([*nodes, wall]) == 2
        assert [_clock_subscriptions(n) for n in nodes] == [1, 0, 0]
        assert _clock_subscriptions(wall) == 0
        clock_pub = source.create_publisher(Clock, "/clock", qos.clock_qos())
        fired: list[int] = []
        nodes[2].create_timer(0.5, lambda: fired.append(nodes[2].get_clock().now().nanoseconds))
        for node in (*nodes, wall, source):
            spinner.add_node(node)
        sim_ns = 0

        def advanced() -> bool:
            nonlocal sim_ns
            sim_ns += 100_000_000
            message = Clock()
            message.clock.sec, message.clock.nanosec = divmod(1_000_000_000 + sim_ns, 1_000_000_000)
            clock_pub.publish(message)
            return all(n.get_clock().now().nanoseconds >= 1_000_000_000 for n in nodes) and bool(fired)

        assert wait_until(advanced, TIMEOUT_S)
        assert all(n.get_clock().ros_time_is_active for n in nodes)
        assert wall.get_clock().now().nanoseconds > 1_700_000_000 * 10**9  # still the wall clock
        assert fired[0] >= 1_000_000_000  # the timer of a node that gave its subscription up ran on sim time
    except BaseException:
        for node in (*nodes, wall, source):
            if node not in spinner.nodes:
                node.destroy_node()
        raise
