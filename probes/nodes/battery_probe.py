"""`battery_probe`: `battery_state` (sensor_msgs/BatteryState, state_qos) as `battery`
observations, `ok|low` with the charge in mWh (probes.battery).

Parameters: `low_fraction` (0.2 of the capacity), `nominal_voltage_v` (14.8: Ah to mWh).
"""

from __future__ import annotations

from typing import Any

from sensor_msgs.msg import BatteryState

from probes.battery import DEFAULT_LOW_FRACTION, DEFAULT_NOMINAL_VOLTAGE_V, BatteryMonitor, BatteryReading
from probes.nodes.common import ProbeNode, stamp_ns
from probes.observation import Observation
from ros_interfaces.node_main import StartupError
from ros_interfaces.qos import state_qos

NAME = "battery_probe"
TOPIC = "battery_state"


class BatteryProbe(ProbeNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        low = self.parameter("low_fraction", DEFAULT_LOW_FRACTION, "the fraction of capacity below which it is low")
        volts = self.parameter("nominal_voltage_v", DEFAULT_NOMINAL_VOLTAGE_V, "the pack's nominal voltage")
        try:
            self.monitor = BatteryMonitor(nominal_voltage_v=volts, low_fraction=low)
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        self.create_subscription(BatteryState, TOPIC, self._on_battery, state_qos())

    def _on_battery(self, msg: BatteryState) -> None:
        reading = BatteryReading(charge_ah=msg.charge, capacity_ah=msg.capacity, design_capacity_ah=msg.design_capacity,
                                 percentage=msg.percentage, stamp_ns=stamp_ns(msg.header.stamp))
        try:
            self.publish(self.monitor.on_reading(reading))
        except ValueError as exc:
            self.reject(TOPIC, str(exc))

    def current(self) -> list[Observation]:
        return self.monitor.current()
