"""The battery monitor on its own: mWh from BatteryState's Ah at the nominal voltage (the inverse
of what the robot's battery driver publishes), low below a fraction of the capacity, and
readings that do not tell the charge refused."""

from __future__ import annotations

import math

import pytest

from probes.battery import LOW, OK, BatteryMonitor, BatteryReading
from probes.observation import BATTERY

VOLTS = 14.8
CAPACITY_MWH = 180_000.0


def reading(charge_mwh: float, capacity_mwh: float = CAPACITY_MWH, stamp_ns: int = 7) -> BatteryReading:
    """As robot_sim.ros_conversions.battery_message fills it: Ah at 14.8 V, percentage 0..1."""
    return BatteryReading(charge_ah=charge_mwh / 1000 / VOLTS, capacity_ah=capacity_mwh / 1000 / VOLTS,
                          design_capacity_ah=capacity_mwh / 1000 / VOLTS,
                          percentage=charge_mwh / capacity_mwh, stamp_ns=stamp_ns)


def test_charge_comes_back_in_mwh_and_only_a_change_of_state_is_news() -> None:
    monitor = BatteryMonitor()
    [seen] = monitor.on_reading(reading(150_000.0))
    assert (seen.kind, seen.state, seen.stamp_ns) == (BATTERY, OK, 7)
    assert seen.value == pytest.approx(150_000.0)
    assert monitor.on_reading(reading(149_000.0)) == []
    assert monitor.current()[0].value == pytest.approx(149_000.0)  # the re-emission has the latest


def test_low_below_twenty_percent_of_capacity_by_default() -> None:
    monitor = BatteryMonitor()
    monitor.on_reading(reading(0.2 * CAPACITY_MWH + 1))
    [low] = monitor.on_reading(reading(0.2 * CAPACITY_MWH - 1))
    assert low.state == LOW
    [ok] = monitor.on_reading(reading(0.9 * CAPACITY_MWH))  # recharged (battery_set)
    assert ok.state == OK


def test_the_threshold_is_a_setting() -> None:
    monitor = BatteryMonitor(low_fraction=0.5)
    assert monitor.on_reading(reading(0.4 * CAPACITY_MWH))[0].state == LOW


def test_an_unknown_charge_is_read_from_the_percentage() -> None:
    monitor = BatteryMonitor()
    r = reading(90_000.0)
    [seen] = monitor.on_reading(BatteryReading(math.nan, r.capacity_ah, r.design_capacity_ah, 0.5, 0))
    assert seen.value == pytest.approx(90_000.0)


@pytest.mark.parametrize(("bad", "message"), [
    (BatteryReading(1.0, math.nan, math.nan, 0.5, 0), "capacity"),
    (BatteryReading(1.0, 0.0, -1.0, 0.5, 0), "capacity"),
    (BatteryReading(math.nan, 12.0, 12.0, math.nan, 0), "charge"),
    (BatteryReading(math.nan, 12.0, 12.0, 1.5, 0), "charge"),
    (BatteryReading(-1.0, 12.0, 12.0, 0.5, 0), "charge")])
def test_readings_that_do_not_tell_the_charge_are_refused(bad: BatteryReading, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        BatteryMonitor().on_reading(bad)


def test_the_design_capacity_stands_in_for_an_unknown_capacity() -> None:
    r = reading(30_000.0)
    [seen] = BatteryMonitor().on_reading(BatteryReading(r.charge_ah, math.nan, r.design_capacity_ah, math.nan, 0))
    assert seen.state == LOW  # 30000 of 180000 mWh: 16.7 %
    assert seen.value == pytest.approx(30_000.0)


@pytest.mark.parametrize(("kwargs", "message"), [({"low_fraction": 0.0}, "low_fraction"),
                                                 ({"low_fraction": 1.0}, "low_fraction"),
                                                 ({"nominal_voltage_v": math.nan}, "nominal_voltage_v")])
def test_bad_settings_are_refused_by_name(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        BatteryMonitor(**kwargs)
