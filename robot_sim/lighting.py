"""Illumination: ceiling lights that can be switched at run time, and the lux they give a point.

Each light that is on adds `peak` lux to every point within `reach` metres of it and nothing
beyond, as CP3's Gazebo lights do (point lights with constant attenuation, no linear or
quadratic term, cut off at their range): a lit corridor is lit along its whole length, a
corridor whose lights are off is dark but for the ends its neighbours' lights reach. An ambient
floor keeps switched-off corridors dim rather than pitch black. A marker on a wall is lit only by
the lights in front of its face (not by those of the corridor behind the wall).

Which lights light an edge is the map's rule (`WorldMap.lights_near`, the one
`robot_sim.mission.lights_on_edges` uses to darken edges): an edge is dark when it has such
lights and all of them are off. That is what the building's light feed reports.
"""

from __future__ import annotations

import math
from collections.abc import Collection

import numpy as np

from robot_sim.params import LightingParams
from world_description.model import Edge, Light, WorldMap


class Lighting:
    def __init__(self, lights: tuple[Light, ...], params: LightingParams) -> None:
        self.params = params
        self.ids = [light.id for light in lights]
        self._index = {lid: i for i, lid in enumerate(self.ids)}
        self.positions = np.array([[light.position.x, light.position.y] for light in lights], dtype=np.float64)
        self.positions = self.positions.reshape(-1, 2)
        self.on = np.array([light.on for light in lights], dtype=bool)

    def has(self, light_id: str) -> bool:
        return light_id in self._index

    def switch(self, light_id: str, on: bool) -> None:
        if light_id not in self._index:
            raise KeyError(f"unknown light {light_id!r}")
        self.on[self._index[light_id]] = on

    def off(self) -> tuple[str, ...]:
        """The ids of the lights that are off, in the map's order."""
        return tuple(lid for lid, on in zip(self.ids, self.on, strict=True) if not on)

    def lights_near(self, x: float, y: float, radius: float) -> list[str]:
        if not len(self.ids):
            return []
        d = np.hypot(self.positions[:, 0] - x, self.positions[:, 1] - y)
        return [self.ids[i] for i in np.flatnonzero(d <= radius)]

    def lux(self, x: float, y: float, facing_rad: float | None = None) -> float:
        """Lux at (x, y); on a surface facing `facing_rad` (a marker on a wall), only the
        lights in front of it count: a light behind a surface does not light its face
        (Lambert's cosine law; Gazebo shades a marker the same way)."""
        p = self.params
        if not len(self.ids):
            return p.ambient_lux
        dx, dy = self.positions[:, 0] - x, self.positions[:, 1] - y
        reaching = self.on & (dx * dx + dy * dy <= p.reach_m * p.reach_m)
        if facing_rad is not None:
            reaching &= dx * math.cos(facing_rad) + dy * math.sin(facing_rad) > 0.0
        return float(p.ambient_lux + p.peak_lux * np.count_nonzero(reaching))


def dark_edges(world_map: WorldMap, lights_off: Collection[str]) -> tuple[Edge, ...]:
    """The edges the lights leave dark: those lit by at least one light, every one of them in
    `lights_off`, in the map's order. An edge no light reaches is not reported: switching
    lights cannot change it."""
    off = set(lights_off)
    return tuple(edge for edge in world_map.edges
                 if (near := world_map.lights_near(edge)) and all(light.id in off for light in near))
