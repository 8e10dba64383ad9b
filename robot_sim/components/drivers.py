"""The device drivers `lidar`, `kinect`, `camera` and `headlamp`: one managed component per
process, which one chosen by the `component` parameter (and the node name, `-r __node:=lidar`).

A sensing driver relays its device's output (`device/<device>/...`, published by the
simulator while the driver is active and alive) to its architecture topic, as the style names
it (lidar `scan`, kinect `depth`, camera `image`), through a lifecycle publisher. An active
driver whose device is silent for 2 s of sim time goes offline (`finalized`), as a driver whose
sensor stopped answering does. The headlamp has no topics: the simulator switches the lamp by
its lifecycle state.

    python -m robot_sim.components.drivers --ros-args -r __node:=lidar -p component:=lidar \\
        -p use_sim_time:=true

Parameters: `component` (read-only, one of the four), `use_sim_time`.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from typing import Any

from rclpy.lifecycle import State, TransitionCallbackReturn

from robot_sim.components.managed_component import ManagedComponent
from robot_sim.components.relaying import (
    MESSAGE_TYPES,
    Relay,
    declare_component,
    only_topic,
    style_topics,
)
from robot_sim.devices import DEVICE_TOPICS
from robot_sim.silence import SilenceWatch
from ros_interfaces.node_main import run_node

DRIVERS = ("lidar", "kinect", "camera", "headlamp")
WATCH_PERIOD_S = 0.25  # of the node's (sim) clock


class Driver(ManagedComponent):
    def __init__(self, name: str = "driver", **node_options: Any) -> None:
        super().__init__(name, **node_options)
        self.component = declare_component(self, DRIVERS)
        self.relay: Relay | None = None
        self.watch = SilenceWatch()
        device = DEVICE_TOPICS.get(self.component)
        if device is not None:
            style = style_topics()
            target = only_topic(style.of(self.component).publishes, style, self.component, "publishes")
            self.relay = Relay(self, MESSAGE_TYPES[target], device, target, self._heard)
            self.create_timer(WATCH_PERIOD_S, self._check_device)
        self.start()
        what = f"relaying {self.relay.source} to {self.relay.target}" if self.relay else "no topics"
        self.get_logger().info(f"{self.component} driver ready ({what}), {self.state_label}")

    def _sim_s(self) -> float:
        return float(self.get_clock().now().nanoseconds) / 1e9

    def _heard(self) -> None:
        self.watch.heard(self._sim_s(), time.monotonic())

    def _check_device(self) -> None:
        quiet = self.watch.silent_for(self._sim_s(), time.monotonic())
        if quiet is not None and self.is_active and self.relay is not None:
            self.watch.stop()
            self.go_offline(f"device silent: nothing on {self.relay.source} for {quiet:.1f} s of sim time")

    def on_activate(self, state: State) -> TransitionCallbackReturn:
        self.watch.start(self._sim_s(), time.monotonic())
        return super().on_activate(state)

    def on_deactivate(self, state: State) -> TransitionCallbackReturn:
        self.watch.stop()
        return super().on_deactivate(state)


def main(argv: Sequence[str] | None = None) -> int:
    return run_node(Driver, argv)


if __name__ == "__main__":
    sys.exit(main())
