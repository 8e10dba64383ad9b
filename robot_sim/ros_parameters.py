"""The simulator node's parameters: what each is, its range, whether it may change at run time,
and the checks its values must pass, at start-up and at run time alike.

Pure (no rclpy): the node turns these specs into ParameterDescriptors and calls
`parameter_problem` from its start-up check and from its on-set callback, so an initial value
(`-p`, `--params-file`) is held to the same rules as a run-time change. What runs (sensing and
power draw) is no parameter: it follows the components' lifecycle states
(robot_sim.component_states).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

FULL_BATTERY = -1.0  # battery_mwh's "start full"
MAX_REAL_TIME_FACTOR = 1000.0
MAX_SEED = 2**31 - 1


class ParameterKind(Enum):
    """The ROS parameter types used, each valued by how an error message names it."""

    STRING = "a string"
    INTEGER = "an integer"
    DOUBLE = "a double"
    BOOL = "true or false"


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter. `low`/`high` are its range (numbers only); `read_only` ones are fixed once
    the node runs, because changing them would need a new simulation."""

    name: str
    kind: ParameterKind
    description: str
    read_only: bool
    low: float | None = None
    high: float | None = None


def parameter_specs(capacity_mwh: float) -> tuple[ParameterSpec, ...]:
    """Every parameter of the node; `capacity_mwh` (the power file's battery) bounds battery_mwh."""
    return (
        ParameterSpec("map", ParameterKind.STRING, "world description file (JSON); default: the shipped building",
                      read_only=True),
        ParameterSpec("seed", ParameterKind.INTEGER, "seed of every random source of the simulation",
                      read_only=True, low=0, high=MAX_SEED),
        ParameterSpec("real_time_factor", ParameterKind.DOUBLE,
                      "simulated seconds per wall-clock second; 0 = as fast as possible",
                      read_only=False, low=0.0, high=MAX_REAL_TIME_FACTOR),
        ParameterSpec("start_waypoint", ParameterKind.STRING, "waypoint to start at; empty = the map's first",
                      read_only=True),
        ParameterSpec("battery_mwh", ParameterKind.DOUBLE,
                      f"initial charge in mWh (0..{capacity_mwh:g}); -1 = full",
                      read_only=True, low=FULL_BATTERY, high=capacity_mwh),
        ParameterSpec("perturbations_enabled", ParameterKind.BOOL,
                      "accept perturbations (a test interface, off in a deployment)", read_only=True),
        ParameterSpec("frame_prefix", ParameterKind.STRING,
                      "prefix of the robot's frame ids (e.g. 'robot1/' for several robots on one /tf)",
                      read_only=True),
    )


def parameter_problem(spec: ParameterSpec, value: object) -> str | None:
    """Why `value` is not acceptable for `spec`, as one line naming parameter and value, or None."""
    name = spec.name
    if spec.kind is ParameterKind.DOUBLE:
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"{name}: must be a number, got {value!r}"
        number = float(value)
        if not math.isfinite(number):
            return f"{name}: must be finite, got {number!r}"
        if name == "battery_mwh" and number != FULL_BATTERY and number < 0:
            return f"{name}: must be -1 (full) or within 0..{spec.high:g} mWh, got {number:g}"
        return _range_problem(spec, number)
    if spec.kind is ParameterKind.INTEGER:
        if isinstance(value, bool) or not isinstance(value, int):
            return f"{name}: must be an integer, got {value!r}"
        return _range_problem(spec, value)
    if spec.kind is ParameterKind.BOOL:
        return None if isinstance(value, bool) else f"{name}: must be true or false, got {value!r}"
    if not isinstance(value, str):
        return f"{name}: must be a string, got {value!r}"
    if name == "map" and not value:
        return f"{name}: must name a map file, got an empty string"
    if name == "frame_prefix" and any(c.isspace() for c in value):
        return f"{name}: must not contain white space, got {value!r}"
    return None


def _range_problem(spec: ParameterSpec, number: float) -> str | None:
    if spec.low is not None and spec.high is not None and not spec.low <= number <= spec.high:
        return f"{spec.name}: must be within {_number(spec.low)}..{_number(spec.high)}, got {_number(number)}"
    return None


def _number(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else f"{x:g}"
