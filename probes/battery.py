"""Battery: the charge in mWh from sensor_msgs/BatteryState, judged `ok|low` against a fraction
of the capacity.

BatteryState gives charge and capacity in Ah (unknown values NaN). The robot's models count
energy in mWh, so Ah are turned into mWh at the pack's nominal voltage, the same conversion
the robot's battery driver makes the other way (the Kobuki base's 14.8 V Li-ion pack): the
voltage field itself is not used, as the simulated battery reports it unknown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from probes.observation import BATTERY, CurrentObservations, Observation

OK = "ok"
LOW = "low"
SUBJECT = "battery"

DEFAULT_NOMINAL_VOLTAGE_V = 14.8
DEFAULT_LOW_FRACTION = 0.2


@dataclass(frozen=True)
class BatteryReading:
    """The fields of one sensor_msgs/BatteryState the probe reads, as plain values."""

    charge_ah: float
    capacity_ah: float
    design_capacity_ah: float
    percentage: float
    stamp_ns: int


def _known_positive(value: float) -> bool:
    return math.isfinite(value) and value > 0


class BatteryMonitor:
    def __init__(self, nominal_voltage_v: float = DEFAULT_NOMINAL_VOLTAGE_V,
                 low_fraction: float = DEFAULT_LOW_FRACTION) -> None:
        if not _known_positive(nominal_voltage_v):
            raise ValueError(f"nominal_voltage_v: must be a positive number, got {nominal_voltage_v}")
        if not 0 < low_fraction < 1:
            raise ValueError(f"low_fraction: must be between 0 and 1, got {low_fraction}")
        self.nominal_voltage_v = nominal_voltage_v
        self.low_fraction = low_fraction
        self._current = CurrentObservations()

    def on_reading(self, reading: BatteryReading) -> list[Observation]:
        """Judge one reading; ValueError when it does not tell the charge and the capacity."""
        capacity_ah = reading.capacity_ah if _known_positive(reading.capacity_ah) else reading.design_capacity_ah
        if not _known_positive(capacity_ah):
            raise ValueError(f"capacity: unknown or not positive (capacity {reading.capacity_ah}, "
                             f"design_capacity {reading.design_capacity_ah})")
        charge_ah = reading.charge_ah
        if not math.isfinite(charge_ah):
            if not (math.isfinite(reading.percentage) and 0 <= reading.percentage <= 1):
                raise ValueError(f"charge: unknown ({reading.charge_ah}) and percentage not in 0..1 "
                                 f"({reading.percentage})")
            charge_ah = reading.percentage * capacity_ah
        if charge_ah < 0:
            raise ValueError(f"charge: must not be negative, got {charge_ah} Ah")
        to_mwh = self.nominal_voltage_v * 1000.0
        charge_mwh, capacity_mwh = charge_ah * to_mwh, capacity_ah * to_mwh
        fraction = charge_mwh / capacity_mwh
        state = LOW if fraction < self.low_fraction else OK
        detail = f"{100 * fraction:.1f} % of {capacity_mwh:.0f} mWh (low below {100 * self.low_fraction:g} %)"
        return self._current.update(Observation(BATTERY, SUBJECT, state, charge_mwh, (), detail, reading.stamp_ns))

    def current(self) -> list[Observation]:
        return self._current.current()
