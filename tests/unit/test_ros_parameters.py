"""The simulator node's parameter rules (robot_sim.ros_parameters), without ROS: the values that
started a node on main and misbehaved are refused with a line naming parameter and value."""

from __future__ import annotations

import math

import pytest

from robot_sim.ros_parameters import FULL_BATTERY, ParameterSpec, parameter_problem, parameter_specs
from world_description.power import load_power_figures

POWER = load_power_figures()
SPECS = {s.name: s for s in parameter_specs(POWER.battery_capacity_mwh)}


def problem(name: str, value: object) -> str | None:
    return parameter_problem(SPECS[name], value)


@pytest.mark.parametrize(("name", "value", "says"), [
    ("map", 3, "map: must be a string, got 3"),
    ("battery_mwh", 999999.0, "battery_mwh: must be within -1..180000, got 999999"),
    ("battery_mwh", -0.5, "battery_mwh: must be -1 (full) or within 0..180000 mWh, got -0.5"),
    ("battery_mwh", math.nan, "battery_mwh: must be finite"),
    ("real_time_factor", -1.0, "real_time_factor: must be within 0..1000, got -1"),
    ("real_time_factor", math.inf, "real_time_factor: must be finite"),
    ("real_time_factor", "fast", "real_time_factor: must be a number"),
    ("seed", -3, "seed: must be within 0..2147483647, got -3"),
    ("seed", 1.5, "seed: must be an integer"),
    ("seed", True, "seed: must be an integer"),
    ("perturbations_enabled", 1, "perturbations_enabled: must be true or false"),
    ("map", "", "map: must name a map file"),
    ("frame_prefix", "robot 1/", "frame_prefix: must not contain white space"),
])
def test_bad_values_are_refused_by_name(name: str, value: object, says: str) -> None:
    found = problem(name, value)
    assert found is not None and found.startswith(says), found
    assert "\n" not in found


@pytest.mark.parametrize(("name", "value"), [
    ("battery_mwh", FULL_BATTERY), ("battery_mwh", 0.0), ("battery_mwh", POWER.battery_capacity_mwh),
    ("real_time_factor", 0.0), ("real_time_factor", 10.0), ("seed", 0), ("perturbations_enabled", False),
    ("map", "some/map.json"), ("frame_prefix", "robot1/"), ("start_waypoint", ""),
])
def test_good_values_pass(name: str, value: object) -> None:
    assert problem(name, value) is None


def test_what_cannot_change_at_run_time_is_read_only() -> None:
    read_only = {name for name, spec in SPECS.items() if spec.read_only}
    assert read_only == {"map", "seed", "start_waypoint", "battery_mwh", "perturbations_enabled", "frame_prefix"}
    assert not SPECS["real_time_factor"].read_only
    assert "enabled_components" not in SPECS, "what runs follows the components' lifecycle states"


def test_numbers_have_ranges_for_their_descriptors() -> None:
    numeric: list[ParameterSpec] = [s for s in SPECS.values() if s.kind.name in ("DOUBLE", "INTEGER")]
    assert {s.name for s in numeric} == {"seed", "real_time_factor", "battery_mwh"}
    assert all(s.low is not None and s.high is not None and s.low < s.high for s in numeric)
    assert SPECS["battery_mwh"].high == POWER.battery_capacity_mwh
