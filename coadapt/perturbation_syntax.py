"""The perturbation language of `coadapt run --perturb "T KIND ARGS"` and `coadapt perturb KIND ARGS`,
parsed into the fields of coadapt_msgs/Perturbation (kind, target, x, y, value).

Pure (no rclpy), so the command line checks every perturbation before any process starts:

    lights-off A B | lights-off LIGHT    -> lights_off, target "A|B" (the edge) or the light id
    lights-on A B | lights-on LIGHT      -> lights_on
    sensor-fail lidar|kinect|camera      -> sensor_fail, target the sensor
    sensor-restore lidar|kinect|camera   -> sensor_restore
    kill NODE                            -> node_kill, target the node name
    obstacle A B                         -> obstacle_place, target "A|B" (a box on that edge)
    obstacle X Y                         -> obstacle_place at (X, Y) in the map frame, a generated id
    obstacle-remove ID                   -> obstacle_remove
    battery MWH                          -> battery_set, value the charge in mWh

Errors are PerturbationSyntaxError naming the token at fault.
"""

from __future__ import annotations

import math
import re
import shlex
from collections.abc import Sequence
from dataclasses import dataclass

SENSORS = ("lidar", "kinect", "camera")
EDGE_SEPARATOR = "|"
# A ROS node base name (rcl's rule): a letter or underscore, then letters, digits, underscores.
_NODE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
# Waypoint and light ids as the maps write them: no white space, no separator, printable.
_ID = re.compile(r"[A-Za-z0-9_.:+-]+")

# The words of the language, each with the argument forms it takes (for the error messages).
USAGE = {
    "lights-off": "lights-off A B | lights-off LIGHT",
    "lights-on": "lights-on A B | lights-on LIGHT",
    "sensor-fail": "sensor-fail lidar|kinect|camera",
    "sensor-restore": "sensor-restore lidar|kinect|camera",
    "kill": "kill NODE",
    "obstacle": "obstacle A B | obstacle X Y",
    "obstacle-remove": "obstacle-remove ID",
    "battery": "battery MWH",
}


class PerturbationSyntaxError(ValueError):
    """A perturbation that does not parse; the message names the offending token."""


@dataclass(frozen=True)
class PerturbationSpec:
    """The fields of one coadapt_msgs/Perturbation (x, y in the map frame)."""

    kind: str
    target: str = ""
    x: float = 0.0
    y: float = 0.0
    value: float = 0.0

    def describe(self) -> str:
        """The perturbation written back in the command language, for messages and summaries."""
        if self.kind == "obstacle_place" and EDGE_SEPARATOR not in self.target:
            return f"obstacle {self.x:g} {self.y:g}"
        if self.kind == "battery_set":
            return f"battery {self.value:g}"
        word = {"lights_off": "lights-off", "lights_on": "lights-on", "sensor_fail": "sensor-fail",
                "sensor_restore": "sensor-restore", "node_kill": "kill", "obstacle_place": "obstacle",
                "obstacle_remove": "obstacle-remove"}.get(self.kind, self.kind)
        return f"{word} {self.target.replace(EDGE_SEPARATOR, ' ')}"


@dataclass(frozen=True)
class ScheduledPerturbation:
    """A perturbation to publish once simulated time reaches `at_s`."""

    at_s: float
    perturbation: PerturbationSpec

    def describe(self) -> str:
        return f"{self.at_s:g} {self.perturbation.describe()}"


def _tokens(text: str | Sequence[str]) -> list[str]:
    if not isinstance(text, str):
        return list(text)
    try:
        return shlex.split(text)
    except ValueError as exc:
        raise PerturbationSyntaxError(f"{text!r}: {exc}") from None


def _number(token: str, what: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise PerturbationSyntaxError(f"{what}: {token!r} is not a number") from None
    if not math.isfinite(value):
        raise PerturbationSyntaxError(f"{what}: must be a finite number, got {token!r}")
    return value


def _is_number(token: str) -> bool:
    try:
        return math.isfinite(float(token))
    except ValueError:
        return False


def _identifier(token: str, what: str) -> str:
    if not _ID.fullmatch(token):
        raise PerturbationSyntaxError(f"{what}: {token!r} is not a valid id (letters, digits, _ . : + -)")
    return token


def _edge(word: str, a: str, b: str) -> str:
    first, second = _identifier(a, f"{word} A"), _identifier(b, f"{word} B")
    if first == second:
        raise PerturbationSyntaxError(f"{word}: an edge joins two different waypoints, got {a!r} twice")
    return f"{first}{EDGE_SEPARATOR}{second}"


def obstacle_id(x: float, y: float) -> str:
    """The id given to an obstacle placed by coordinates: its place, so the same spot twice is
    refused by the simulator as a duplicate rather than silently stacked."""
    return f"box@{x:.2f},{y:.2f}"


def parse_perturbation(text: str | Sequence[str]) -> PerturbationSpec:
    """'KIND ARGS' (one string, or the words already split) as Perturbation fields."""
    words = _tokens(text)
    if not words:
        raise PerturbationSyntaxError(f"empty perturbation (known: {', '.join(USAGE)})")
    word, args = words[0], words[1:]
    if word not in USAGE:
        raise PerturbationSyntaxError(f"{word!r}: unknown perturbation (known: {', '.join(USAGE)})")

    def arity(*allowed: int) -> None:
        if len(args) not in allowed:
            raise PerturbationSyntaxError(
                f"{word}: takes {' or '.join(map(str, allowed))} argument(s), got {len(args)} "
                f"{args!r} (usage: {USAGE[word]})")

    if word in ("lights-off", "lights-on"):
        arity(1, 2)
        kind = word.replace("-", "_")
        target = _edge(word, *args) if len(args) == 2 else _identifier(args[0], f"{word} LIGHT")
        return PerturbationSpec(kind, target)
    if word in ("sensor-fail", "sensor-restore"):
        arity(1)
        if args[0] not in SENSORS:
            raise PerturbationSyntaxError(f"{word}: {args[0]!r} is not a sensor (known: {', '.join(SENSORS)})")
        return PerturbationSpec(word.replace("-", "_"), args[0])
    if word == "kill":
        arity(1)
        node = args[0].removeprefix("/")
        if not _NODE_NAME.fullmatch(node):
            raise PerturbationSyntaxError(f"kill: {args[0]!r} is not a node name")
        return PerturbationSpec("node_kill", node)
    if word == "obstacle":
        arity(2)
        numbers = [_is_number(a) for a in args]
        if all(numbers):
            x, y = _number(args[0], "obstacle X"), _number(args[1], "obstacle Y")
            return PerturbationSpec("obstacle_place", obstacle_id(x, y), x=x, y=y)
        if any(numbers):
            raise PerturbationSyntaxError(
                f"obstacle: give two waypoints or two coordinates, got {args[0]!r} {args[1]!r}")
        return PerturbationSpec("obstacle_place", _edge(word, *args))
    if word == "obstacle-remove":
        arity(1)
        if not args[0] or any(c.isspace() for c in args[0]):
            raise PerturbationSyntaxError(f"obstacle-remove: {args[0]!r} is not an obstacle id")
        return PerturbationSpec("obstacle_remove", args[0])
    arity(1)  # battery
    value = _number(args[0], "battery MWH")
    if value < 0:
        raise PerturbationSyntaxError(f"battery MWH: must be at least 0, got {args[0]!r}")
    return PerturbationSpec("battery_set", value=value)


def parse_scheduled(text: str) -> ScheduledPerturbation:
    """'T KIND ARGS': T in simulated seconds since the simulation started (T >= 0)."""
    words = _tokens(text)
    if not words:
        raise PerturbationSyntaxError("empty perturbation: expected 'T KIND ARGS'")
    at = _number(words[0], f"{text!r}: T")
    if at < 0:
        raise PerturbationSyntaxError(f"{text!r}: T must be at least 0, got {words[0]!r}")
    try:
        spec = parse_perturbation(words[1:])
    except PerturbationSyntaxError as exc:
        raise PerturbationSyntaxError(f"{text!r}: {exc}") from None
    return ScheduledPerturbation(at, spec)
