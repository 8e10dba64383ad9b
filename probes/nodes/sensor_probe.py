"""`sensor_probe`: the rate of `scan`, `depth`, `image` and `markers` while their producers are
active, as `sensor` observations per sensor (probes.sensor_health).

Parameters: `window_s` (1.0, simulation seconds), `min_rate_hz` (1.0). Subscribes the four
topics (sensor_data_qos), and `heartbeat` and `<producer>/transition_event` to know which
producers are active; publishes `observations`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from coadapt_msgs.msg import MarkerDetectionArray
from sensor_msgs.msg import LaserScan

from probes.liveness import ACTIVE, DEFAULT_STARTUP_GRACE_S, DEFAULT_TIMEOUT_S
from probes.nodes.common import SIM_CHECK_PERIOD_S, ComponentWatch, ProbeNode
from probes.observation import Observation
from probes.sensor_health import DEFAULT_MIN_RATE_HZ, DEFAULT_WINDOW_S, PRODUCERS, TOPICS, SensorHealthMonitor
from ros_interfaces.node_main import StartupError
from ros_interfaces.qos import sensor_data_qos

NAME = "sensor_probe"
SCAN_TOPICS = ("scan", "depth")  # sensor_msgs/LaserScan; the others are coadapt_msgs/MarkerDetectionArray


def scan_problem(msg: LaserScan) -> str | None:
    """What makes a scan unusable (ranges may hold inf and NaN, as REP 117 allows)."""
    angles = (msg.angle_min, msg.angle_max, msg.angle_increment)
    if not all(math.isfinite(a) for a in angles) or msg.angle_increment == 0:
        return f"angles not finite or no increment ({angles})"
    beams = round((msg.angle_max - msg.angle_min) / msg.angle_increment) + 1
    if len(msg.ranges) != beams:
        return f"{len(msg.ranges)} ranges for {beams} beams from angle_min to angle_max"
    return None


def markers_problem(msg: MarkerDetectionArray) -> str | None:
    if not math.isfinite(msg.illuminance_lux) or msg.illuminance_lux < 0:
        return f"illuminance_lux not a finite non-negative number ({msg.illuminance_lux})"
    for d in msg.detections:
        if not (math.isfinite(d.range_m) and math.isfinite(d.bearing_rad)):
            return f"marker {d.marker_id}: range or bearing not finite"
    return None


class SensorProbe(ProbeNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        window_s = self.parameter("window_s", DEFAULT_WINDOW_S, "the rate window in simulation seconds")
        min_rate_hz = self.parameter("min_rate_hz", DEFAULT_MIN_RATE_HZ, "the rate below which a topic is silent")
        try:
            self.monitor = SensorHealthMonitor(window_s=window_s, min_rate_hz=min_rate_hz)
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        self.watch = ComponentWatch(self, PRODUCERS, self._on_producers, timeout_s=DEFAULT_TIMEOUT_S,
                                    startup_grace_s=DEFAULT_STARTUP_GRACE_S)
        for topic in TOPICS:
            if topic in SCAN_TOPICS:
                self.create_subscription(LaserScan, topic, self._on_message(topic, scan_problem), sensor_data_qos())
            else:
                self.create_subscription(MarkerDetectionArray, topic, self._on_message(topic, markers_problem),
                                         sensor_data_qos())
        self.create_timer(SIM_CHECK_PERIOD_S, self._check)

    def _on_producers(self, observations: list[Observation]) -> None:
        for o in observations:
            self.monitor.set_active(o.subject, o.state == ACTIVE, self.sim_now_ns())

    def _on_message(self, topic: str, problem_of: Callable[[Any], str | None]) -> Callable[[Any], None]:
        def on_message(msg: Any) -> None:
            problem = problem_of(msg)
            if problem is not None:
                self.reject(topic, problem)
                return
            self.monitor.on_message(topic, self.sim_now_ns())
        return on_message

    def _check(self) -> None:
        self.publish(self.monitor.check(self.sim_now_ns()))

    def current(self) -> list[Observation]:
        return self.monitor.current()
