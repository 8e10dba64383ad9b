"""The relay components `laserscan_nodelet` (the kinect's `depth` to `scan`) and
`marker_recognizer` (the camera's `image` to `markers`): one managed component per process,
which one chosen by the `component` parameter (and the node name). Each republishes its one
input topic on its one output topic, both as the style names them, through a lifecycle
publisher, so only while active.

    python -m robot_sim.components.relays --ros-args -r __node:=laserscan_nodelet \\
        -p component:=laserscan_nodelet -p use_sim_time:=true

Parameters: `component` (read-only, one of the two), `use_sim_time`.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from robot_sim.components.managed_component import ManagedComponent
from robot_sim.components.relaying import (
    MESSAGE_TYPES,
    Relay,
    declare_component,
    only_topic,
    style_topics,
)
from ros_interfaces.node_main import StartupError, run_node

RELAYS = ("laserscan_nodelet", "marker_recognizer")


class TopicRelay(ManagedComponent):
    def __init__(self, name: str = "relay", **node_options: Any) -> None:
        super().__init__(name, **node_options)
        self.component = declare_component(self, RELAYS)
        style = style_topics()
        topics = style.of(self.component)
        source = only_topic(topics.subscribes, style, self.component, "subscribes")
        target = only_topic(topics.publishes, style, self.component, "publishes")
        if MESSAGE_TYPES[source] is not MESSAGE_TYPES[target]:
            raise StartupError(f"{style.source}: {self.component}: cannot relay {source} to {target}, "
                               "their message types differ")
        self.relay = Relay(self, MESSAGE_TYPES[source], source, target)
        self.start()
        self.get_logger().info(f"{self.component} ready (relaying {source} to {target}), {self.state_label}")


def main(argv: Sequence[str] | None = None) -> int:
    return run_node(TopicRelay, argv)


if __name__ == "__main__":
    sys.exit(main())
