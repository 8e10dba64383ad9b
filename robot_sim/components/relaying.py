"""What the drivers and the relays share: which component a process is (its `component`
parameter, checked against its node name), the message type of each topic of the style, a
relay from one topic to another through a lifecycle publisher (so only while active), and a
clean stop that survives rclpy's own shutdown.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from typing import Any

from coadapt_msgs.msg import MarkerDetectionArray
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException
from sensor_msgs.msg import LaserScan

from robot_sim.components.managed_component import ManagedComponent
from ros_interfaces.node_main import StartupError
from ros_interfaces.qos import sensor_data_qos
from world_description.architecture_topics import ArchitectureTopics, load_architecture_topics
from world_description.errors import ConfigFileError
from world_description.input_files import quoted

# The message type of each topic the style names for the sensing chain.
MESSAGE_TYPES: dict[str, Any] = {
    "scan": LaserScan,
    "depth": LaserScan,
    "image": MarkerDetectionArray,
    "markers": MarkerDetectionArray,
}


def declare_component(node: ManagedComponent, choices: Collection[str]) -> str:
    """The read-only `component` parameter: one of `choices`, and the node's own name (given by
    `-r __node:=<component>`), so a process cannot answer under one name for another; else
    StartupError naming parameter and value."""
    descriptor = ParameterDescriptor(description=f"which component this process is: {', '.join(choices)}",
                                     read_only=True)
    try:
        value = node.declare_parameter("component", "", descriptor).value
    except InvalidParameterTypeException:
        raise StartupError(f"component: must be a string, one of {', '.join(choices)}") from None
    if value not in choices:
        raise StartupError(f"component: must be one of {', '.join(choices)}, got {quoted(value)}")
    if value != node.get_name():
        raise StartupError(f"component: {quoted(value)} but the node is named {node.get_name()!r} "
                           f"(start it with -r __node:={value})")
    return str(value)


def style_topics() -> ArchitectureTopics:
    try:
        return load_architecture_topics()
    except ConfigFileError as exc:
        raise StartupError(str(exc)) from None


def only_topic(topics: tuple[str, ...], style: ArchitectureTopics, component: str, field: str) -> str:
    """The one topic a relaying component has in `field` (publishes or subscribes), with a
    known message type; else StartupError naming the style."""
    if len(topics) != 1:
        raise StartupError(f"{style.source}: {component}.{field}: a relay needs exactly one topic, got {list(topics)}")
    (topic,) = topics
    if topic not in MESSAGE_TYPES:
        raise StartupError(f"{style.source}: {component}.{field}: no message type known for topic {quoted(topic)} "
                           f"(known: {', '.join(MESSAGE_TYPES)})")
    return topic


class Relay:
    """Messages from `source` republished on `target` while the component is active."""

    def __init__(self, node: ManagedComponent, message_type: Any, source: str, target: str,
                 on_message: Callable[[], None] = lambda: None) -> None:
        self._node = node
        self._on_message = on_message
        self.source, self.target = source, target
        self.publisher = node.create_lifecycle_publisher(message_type, target, sensor_data_qos())
        node.create_subscription(message_type, source, self._relay, sensor_data_qos())

    def _relay(self, msg: Any) -> None:
        # A lifecycle publisher shut down from `active` (go_offline) stays enabled: ask the node.
        if self._node.is_active:
            self.publisher.publish(msg)
            self._on_message()
