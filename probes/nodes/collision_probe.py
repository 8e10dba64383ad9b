"""`collision_probe`: `collisions` (coadapt_msgs/Collision, event_qos) as `collision`
observations, `harmful|harmless`, one per contact (probes.collisions)."""

from __future__ import annotations

from typing import Any

from coadapt_msgs.msg import Collision

from probes.collisions import CollisionMonitor, CollisionReading
from probes.nodes.common import ProbeNode, stamp_ns
from probes.observation import Observation
from ros_interfaces.qos import event_qos

NAME = "collision_probe"
TOPIC = "collisions"


class CollisionProbe(ProbeNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        self.monitor = CollisionMonitor()
        self.create_subscription(Collision, TOPIC, self._on_collision, event_qos())

    def _on_collision(self, msg: Collision) -> None:
        reading = CollisionReading(what=msg.what, speed_mps=msg.speed_mps, x=msg.x, y=msg.y, harmful=bool(msg.harmful),
                                   stamp_ns=stamp_ns(msg.header.stamp))
        try:
            self.publish(self.monitor.on_collision(reading))
        except ValueError as exc:
            self.reject(TOPIC, str(exc))

    def current(self) -> list[Observation]:
        return self.monitor.current()
