"""`localization_probe`: the `pose` estimate's covariance as `localization` observations of the
active localization, `ok|degraded|lost` (probes.localization_quality).

Parameters: `ok_below_m` (0.5), `degraded_below_m` (2.0), `pose_timeout_s` (3.0, simulation).
Subscribes `pose` (geometry_msgs/PoseWithCovarianceStamped, state_qos), and `heartbeat` and
`<localization>/transition_event` to know which localization is active.
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import PoseWithCovarianceStamped

from probes.liveness import ACTIVE, DEFAULT_STARTUP_GRACE_S, DEFAULT_TIMEOUT_S
from probes.localization_quality import (
    DEFAULT_DEGRADED_BELOW_M,
    DEFAULT_OK_BELOW_M,
    DEFAULT_POSE_TIMEOUT_S,
    LOCALIZATIONS,
    LocalizationQualityMonitor,
    PoseReading,
)
from probes.nodes.common import SIM_CHECK_PERIOD_S, ComponentWatch, ProbeNode, stamp_ns
from probes.observation import Observation
from ros_interfaces.node_main import StartupError
from ros_interfaces.qos import state_qos

NAME = "localization_probe"
TOPIC = "pose"


class LocalizationProbe(ProbeNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        ok = self.parameter("ok_below_m", DEFAULT_OK_BELOW_M, "position std below which it is ok")
        degraded = self.parameter("degraded_below_m", DEFAULT_DEGRADED_BELOW_M, "position std below which degraded")
        timeout = self.parameter("pose_timeout_s", DEFAULT_POSE_TIMEOUT_S, "simulation seconds without a pose")
        try:
            self.monitor = LocalizationQualityMonitor(ok_below_m=ok, degraded_below_m=degraded,
                                                      pose_timeout_s=timeout)
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        self.watch = ComponentWatch(self, LOCALIZATIONS, self._on_localizations, timeout_s=DEFAULT_TIMEOUT_S,
                                    startup_grace_s=DEFAULT_STARTUP_GRACE_S)
        self.create_subscription(PoseWithCovarianceStamped, TOPIC, self._on_pose, state_qos())
        self.create_timer(SIM_CHECK_PERIOD_S, self._check)

    def _on_localizations(self, observations: list[Observation]) -> None:
        for o in observations:
            self.monitor.set_active(o.subject, o.state == ACTIVE, self.sim_now_ns())

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        position = msg.pose.pose.position
        reading = PoseReading(x=position.x, y=position.y, covariance=list(msg.pose.covariance),
                              stamp_ns=stamp_ns(msg.header.stamp))
        try:
            self.publish(self.monitor.on_pose(reading, self.sim_now_ns()))
        except ValueError as exc:
            self.reject(TOPIC, str(exc))

    def _check(self) -> None:
        self.publish(self.monitor.check(self.sim_now_ns()))

    def current(self) -> list[Observation]:
        return self.monitor.current()
