"""`light_probe`: the building's light feed `building/lights` (coadapt_msgs/LightingStatus,
latched_qos) as `lighting` observations: the dark edges as items "a|b" (probes.lighting)."""

from __future__ import annotations

from typing import Any

from coadapt_msgs.msg import LightingStatus

from probes.lighting import LightingMonitor, LightingReading
from probes.nodes.common import ProbeNode, stamp_ns
from probes.observation import Observation
from ros_interfaces.qos import latched_qos

NAME = "light_probe"
TOPIC = "building/lights"


class LightProbe(ProbeNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        self.monitor = LightingMonitor()
        self.create_subscription(LightingStatus, TOPIC, self._on_lights, latched_qos())

    def _on_lights(self, msg: LightingStatus) -> None:
        edges = tuple((e.a, e.b) for e in msg.dark_edges)
        reading = LightingReading(tuple(msg.lights_off), edges, stamp_ns(msg.header.stamp))
        try:
            self.publish(self.monitor.on_status(reading))
        except ValueError as exc:
            self.reject(TOPIC, str(exc))

    def current(self) -> list[Observation]:
        return self.monitor.current()
