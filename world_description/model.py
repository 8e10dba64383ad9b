"""The world a robot moves in, as plain data shared by the planner and the simulator.

Nothing here knows about configurations or planning: per-edge statistics are kept as
measured, keyed by the configuration id string the map file uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TypeVar


@dataclass(frozen=True)
class Point:
    x: float
    y: float

    def distance_to(self, other: Point) -> float:
        return math.hypot(self.x - other.x, self.y - other.y)


@dataclass(frozen=True)
class Waypoint:
    id: str
    position: Point


@dataclass(frozen=True)
class Edge:
    """An undirected corridor between two waypoints; travel is allowed both ways."""

    a: str
    b: str
    distance_m: float

    @property
    def key(self) -> frozenset[str]:
        return frozenset((self.a, self.b))


@dataclass(frozen=True)
class Wall:
    start: Point
    end: Point


@dataclass(frozen=True)
class Light:
    id: str
    position: Point
    on: bool = True


@dataclass(frozen=True)
class Obstacle:
    """A low box (the planar lidar cannot see it; the kinect can)."""

    id: str
    position: Point
    size_m: float = 0.4


@dataclass(frozen=True)
class Marker:
    """An ArUco marker on a wall; yaw is the direction the marker faces."""

    id: int
    position: Point
    yaw_rad: float


_Placed = TypeVar("_Placed", Light, Obstacle)


@dataclass(frozen=True)
class EdgeStatistics:
    """What was measured traversing one edge in one configuration."""

    time_mean_s: float
    time_stdev_s: float
    success_rate: float
    hit_rate: float


@dataclass(frozen=True)
class WorldMap:
    """A building: waypoint graph, geometry, lights, obstacles, markers, measured statistics."""

    name: str
    source: str
    waypoints: dict[str, Waypoint]
    edges: tuple[Edge, ...]
    walls: tuple[Wall, ...] = ()
    lights: tuple[Light, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    markers: tuple[Marker, ...] = ()
    # (edge key, configuration id) -> statistics; applies to both directions.
    statistics: dict[tuple[frozenset[str], str], EdgeStatistics] = field(default_factory=dict)
    # Edges the map itself declares dark (beyond what the lights say).
    dark_edges: frozenset[frozenset[str]] = frozenset()
    light_radius_m: float = 2.0
    # How far a light that is on lights the floor, for the simulator; None: its default (CP3's
    # Gazebo lights, 7 m). A map of lower or weaker lamps says so.
    light_reach_m: float | None = None
    obstacle_radius_m: float = 1.0

    @cached_property
    def _edges_by_key(self) -> dict[frozenset[str], Edge]:
        return {edge.key: edge for edge in self.edges}

    def edge(self, a: str, b: str) -> Edge:
        try:
            return self._edges_by_key[frozenset((a, b))]
        except KeyError:
            raise KeyError(f"no edge between {a} and {b}") from None

    def has_statistics(self) -> bool:
        return bool(self.statistics)

    @cached_property
    def _lights_by_edge(self) -> dict[frozenset[str], tuple[Light, ...]]:
        return {}  # filled per edge on first use: a plan asks about the edges of its routes only

    @cached_property
    def _obstacles_by_edge(self) -> dict[frozenset[str], tuple[Obstacle, ...]]:
        return {}

    def _near(self, found: dict[frozenset[str], tuple[_Placed, ...]], edge: Edge, things: tuple[_Placed, ...],
              radius: float) -> tuple[_Placed, ...]:
        """The `things` within `radius` of the edge's segment, remembered in `found` per edge."""
        if edge.key in found:
            return found[edge.key]
        p, q = self.waypoints[edge.a].position, self.waypoints[edge.b].position
        # a bounding-box test first: most lights of a building are far from any one corridor
        low_x, high_x = min(p.x, q.x) - radius, max(p.x, q.x) + radius
        low_y, high_y = min(p.y, q.y) - radius, max(p.y, q.y) + radius
        near = found[edge.key] = tuple(t for t in things
                                       if low_x <= t.position.x <= high_x and low_y <= t.position.y <= high_y
                                       and point_segment_distance(t.position, p, q) <= radius)
        return near

    def lights_near(self, edge: Edge) -> tuple[Light, ...]:
        """Lights within `light_radius_m` of the corridor (the CP3 map server's rule)."""
        return self._near(self._lights_by_edge, edge, self.lights, self.light_radius_m)

    def is_dark(self, edge: Edge, lights_off: frozenset[str] = frozenset()) -> bool:
        """Dark when declared so, or when it has lights and every one of them is off."""
        if edge.key in self.dark_edges:
            return True
        near = self.lights_near(edge)
        if not near:
            return False
        return all((not light.on) or light.id in lights_off for light in near)

    def obstacles_on(self, edge: Edge) -> tuple[Obstacle, ...]:
        """Obstacles within `obstacle_radius_m` of the corridor's centre line."""
        return self._near(self._obstacles_by_edge, edge, self.obstacles, self.obstacle_radius_m)


def point_segment_distance(point: Point, start: Point, end: Point) -> float:
    dx, dy = end.x - start.x, end.y - start.y
    length_sq = dx * dx + dy * dy
    if length_sq == 0.0:
        return point.distance_to(start)
    t = ((point.x - start.x) * dx + (point.y - start.y) * dy) / length_sq
    t = max(0.0, min(1.0, t))
    return point.distance_to(Point(start.x + t * dx, start.y + t * dy))
