"""Perturbations of the simulated world: one function from (kind, target, x, y, value), as the
perturbation message carries them, to the simulation's own operations. Bad requests raise
PerturbationError naming the field and value; the world is left unchanged.

Lights and boxes may target a map edge, written "a|b" (either order): `lights_off`/`lights_on`
switch every light that lights the edge (`robot_sim.mission.lights_on_edges`), `obstacle_place`
drops a 0.4 m box (or `value` metres) in the middle of it (`robot_sim.mission.obstacle_on_edge`),
named by the target, so `obstacle_remove` with the same target takes it away.
"""

from __future__ import annotations

import math

from robot_sim.mission import lights_on_edges, obstacle_on_edge
from robot_sim.simulation import SENSORS, Simulation
from world_description.input_files import quoted

EDGE_SEPARATOR = "|"
DEFAULT_BOX_M = 0.4

KINDS = ("lights_off", "lights_on", "sensor_fail", "sensor_restore", "obstacle_place", "obstacle_remove",
         "battery_set", "node_kill")


class PerturbationError(ValueError):
    """A perturbation that cannot be applied (unknown kind, target or bad value)."""


def apply_perturbation(sim: Simulation, kind: str, target: str, x: float = 0.0, y: float = 0.0,
                       value: float = 0.0) -> str:
    """Apply it and say what was done. node_kill belongs to the process runner, not to the
    simulator, so it is refused here with a message saying so."""
    if kind not in KINDS:
        raise PerturbationError(f"kind: unknown perturbation {quoted(kind)} (known: {', '.join(KINDS)})")
    for name, number in (("x", x), ("y", y), ("value", value)):
        if not math.isfinite(number):
            raise PerturbationError(f"{name}: must be a finite number, got {number!r}")
    if kind in ("lights_off", "lights_on"):
        return _switch_lights(sim, target, kind == "lights_on")
    if kind in ("sensor_fail", "sensor_restore"):
        if target not in SENSORS:
            raise PerturbationError(f"target: unknown sensor {quoted(target)} (known: {', '.join(SENSORS)})")
        (sim.fail_sensor if kind == "sensor_fail" else sim.restore_sensor)(target)
        return f"sensor {target} {'failed' if kind == 'sensor_fail' else 'restored'}"
    if kind == "obstacle_place":
        if not target:
            raise PerturbationError("target: an obstacle needs an id (or an edge 'a|b')")
        edge = _edge(sim, target) if EDGE_SEPARATOR in target else None
        if target in sim.world.obstacles:
            raise PerturbationError(f"target: obstacle {quoted(target)} already exists")
        if edge is not None:
            x, y = obstacle_on_edge(sim.world.map, *edge)
        if value < 0:
            raise PerturbationError(f"value: a box's size must be positive (0: {DEFAULT_BOX_M:g} m), got {value:g}")
        size = value if value > 0 else DEFAULT_BOX_M
        sim.place_obstacle(target, x, y, size)
        where = f" in the middle of edge {target}" if edge is not None else ""
        return f"obstacle {target} ({size:g} m) placed at ({x:.2f}, {y:.2f}){where}"
    if kind == "obstacle_remove":
        if target not in sim.world.obstacles:
            raise PerturbationError(f"target: unknown obstacle {quoted(target)}")
        sim.remove_obstacle(target)
        return f"obstacle {target} removed"
    if kind == "battery_set":
        capacity = sim.battery.figures.battery_capacity_mwh
        if not 0.0 <= value <= capacity:
            raise PerturbationError(f"value: battery charge must be within 0..{capacity:g} mWh, got {value:g}")
        sim.set_battery(value)
        return f"battery set to {value:g} mWh"
    raise PerturbationError(f"kind: {kind} is applied by the process runner, not by the simulator")


def _edge(sim: Simulation, target: str) -> tuple[str, str]:
    """The waypoints of the edge `target` names ("a|b"), or PerturbationError."""
    parts = target.split(EDGE_SEPARATOR)
    if len(parts) != 2 or not all(parts):
        raise PerturbationError(f"target: an edge is two waypoints 'a|b', got {quoted(target)}")
    a, b = parts
    try:
        sim.world.map.edge(a, b)
    except KeyError:
        raise PerturbationError(f"target: no edge {quoted(target)} in map {sim.world.map.name!r}") from None
    return a, b


def _switch_lights(sim: Simulation, target: str, on: bool) -> str:
    """One light by id, or every light of an edge 'a|b'."""
    word = "on" if on else "off"
    if EDGE_SEPARATOR not in target:
        if not sim.world.lighting.has(target):
            raise PerturbationError(f"target: unknown light {quoted(target)} (a light id or an edge 'a|b')")
        sim.switch_light(target, on)
        return f"light {target} {word}"
    lights = sorted(lights_on_edges(sim.world.map, [_edge(sim, target)]))
    if not lights:
        raise PerturbationError(f"target: edge {quoted(target)} has no lights")
    for light in lights:
        sim.switch_light(light, on)
    return f"lights {', '.join(lights)} of edge {target} {word}"
