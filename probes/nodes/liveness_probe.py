"""`liveness_probe`: the watched nodes' liveness and lifecycle state as `component` observations
(probes.liveness): a SIGKILLed process is offline within timeout_s + 0.1 s of its last beat.

Parameters: `watched` (string array: node names), `timeout_s` (1.0: silence before offline,
steady wall time), `startup_grace_s` (20.0: how long a node may take to send its first beat;
fifteen processes starting on two cores take seconds).
Subscribes `<watched>/heartbeat`, `<watched>/transition_event`; publishes `observations`.
"""

from __future__ import annotations

from typing import Any

from probes.liveness import DEFAULT_STARTUP_GRACE_S, DEFAULT_TIMEOUT_S
from probes.nodes.common import ComponentWatch, ProbeNode
from probes.observation import Observation

NAME = "liveness_probe"
# Every managed component, then the managing system's own nodes.
DEFAULT_WATCHED = ["lidar", "kinect", "camera", "headlamp", "laserscan_nodelet", "marker_recognizer", "amcl", "mrpt",
                   "aruco", "navigation", "planner", "executor", "adaptation_manager"]


class LivenessProbe(ProbeNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        watched = self.parameter("watched", DEFAULT_WATCHED, "the node names to watch")
        timeout_s = self.parameter("timeout_s", DEFAULT_TIMEOUT_S, "seconds without a beat before offline")
        grace_s = self.parameter("startup_grace_s", DEFAULT_STARTUP_GRACE_S, "seconds to wait for a first beat")
        self.watch = ComponentWatch(self, list(watched), self.publish, timeout_s=timeout_s, startup_grace_s=grace_s)
        self.get_logger().info(f"watching {', '.join(self.watch.monitor.watched)} (offline after {timeout_s:g} s)")

    def current(self) -> list[Observation]:
        return self.watch.monitor.current()
