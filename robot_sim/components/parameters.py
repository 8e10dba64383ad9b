"""Declaring a component's parameters so that a value it cannot run with stops it at start-up
with one line naming parameter and value (StartupError: exit 2), rather than a traceback.

Parameters are declared with dynamic typing and checked here, so `-p initial_x:=5` (an integer
where a double is meant) is taken as 5.0, and `-p seed:=abc` is refused by name.
"""

from __future__ import annotations

import math
from pathlib import Path

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.node import Node

from ros_interfaces.node_main import StartupError
from world_description import MapError, WorldMap, load_map
from world_description.resources import default_map_path

MAX_SEED = 2**31 - 1


def declare(node: Node, name: str, default: object, description: str, read_only: bool = True) -> object:
    """Declare `name` and return its value (the default, or what the command line gave)."""
    descriptor = ParameterDescriptor(name=name, description=description, read_only=read_only,
                                     dynamic_typing=True)
    try:
        return node.declare_parameter(name, default, descriptor).value
    except ParameterException as exc:
        raise StartupError(f"{name}: {exc}") from None


def as_number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise StartupError(f"{name}: must be a finite number, got {value!r}")
    return float(value)


def as_seed(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise StartupError(f"{name}: must be an integer within 0..{MAX_SEED}, got {value!r}")
    return value


def as_text(name: str, value: object) -> str:
    if not isinstance(value, str):
        raise StartupError(f"{name}: must be a string, got {value!r}")
    return value


def declare_map(node: Node) -> WorldMap:
    """The `map` parameter (a map file in our format or CP3's), loaded."""
    path = as_text("map", declare(node, "map", str(default_map_path()),
                                  "map file (JSON, our format or CP3's); default: the shipped building"))
    if not path:
        raise StartupError("map: must name a map file, got an empty string")
    try:
        return load_map(Path(path))
    except MapError as exc:
        raise StartupError(f"map: {exc}") from None
