"""The simulated building: a pymunk space with static walls, fixed low boxes, switchable
lights and ArUco markers, built from a world description map."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pymunk

from robot_sim.geometry import box_edges
from robot_sim.lighting import Lighting
from robot_sim.observations import FloatArray
from robot_sim.params import SimParams
from world_description.model import Marker, Point, WorldMap

WALL, ROBOT, OBSTACLE = 1, 2, 3  # pymunk collision types
WALL_THICKNESS_M = 0.05


@dataclass
class SimObstacle:
    id: str
    size_m: float
    body: pymunk.Body
    shape: pymunk.Poly


class SimWorld:
    """Geometry and physics of the building; the robot adds its own bodies to `space`."""

    def __init__(self, world_map: WorldMap, params: SimParams) -> None:
        self.map = world_map
        self.params = params
        self.space = pymunk.Space()
        self.space.iterations = 10
        for wall in world_map.walls:
            segment = pymunk.Segment(self.space.static_body, (wall.start.x, wall.start.y),
                                     (wall.end.x, wall.end.y), WALL_THICKNESS_M / 2)
            segment.collision_type = WALL
            segment.friction = 0.6
            self.space.add(segment)
        self.wall_starts: FloatArray = np.array(
            [[w.start.x, w.start.y] for w in world_map.walls], dtype=np.float64).reshape(-1, 2)
        self.wall_ends: FloatArray = np.array(
            [[w.end.x, w.end.y] for w in world_map.walls], dtype=np.float64).reshape(-1, 2)
        lighting = params.lighting
        if world_map.light_reach_m is not None:  # the map's own lamps
            lighting = dataclasses.replace(lighting, reach_m=world_map.light_reach_m)
        self.lighting = Lighting(world_map.lights, lighting)
        self.markers = world_map.markers or markers_along_walls(world_map, params.marker_spacing_m)
        self.marker_positions: FloatArray = np.array(
            [[m.position.x, m.position.y] for m in self.markers], dtype=np.float64).reshape(-1, 2)
        self.marker_yaws: FloatArray = np.array([m.yaw_rad for m in self.markers], dtype=np.float64)
        self.obstacles: dict[str, SimObstacle] = {}
        for obstacle in world_map.obstacles:
            self.place_obstacle(obstacle.id, obstacle.position.x, obstacle.position.y, obstacle.size_m)

    def place_obstacle(self, obstacle_id: str, x: float, y: float, size_m: float = 0.4) -> None:
        """Put a low box on the floor. It stays where it is put (CP3's boxes are fixed 0.4 m
        cubes): a robot that drives into one stops against it."""
        if obstacle_id in self.obstacles:
            raise ValueError(f"obstacle {obstacle_id!r} already exists")
        if size_m <= 0:
            raise ValueError(f"obstacle size must be positive, got {size_m}")
        body = pymunk.Body(body_type=pymunk.Body.STATIC)
        body.position = (x, y)
        shape = pymunk.Poly.create_box(body, (size_m, size_m))
        shape.collision_type = OBSTACLE
        shape.friction = 0.6
        self.space.add(body, shape)
        self.obstacles[obstacle_id] = SimObstacle(obstacle_id, size_m, body, shape)

    def remove_obstacle(self, obstacle_id: str) -> None:
        obstacle = self.obstacles.pop(obstacle_id, None)
        if obstacle is None:
            raise KeyError(f"unknown obstacle {obstacle_id!r}")
        self.space.remove(obstacle.body, obstacle.shape)

    def obstacle_segments(self) -> tuple[FloatArray, FloatArray]:
        """The edges of every box where it is now (boxes move when pushed)."""
        if not self.obstacles:
            empty = np.zeros((0, 2), dtype=np.float64)
            return empty, empty
        edges = [box_edges(o.body.position.x, o.body.position.y, o.body.angle, o.size_m)
                 for o in self.obstacles.values()]
        return np.vstack([e[0] for e in edges]), np.vstack([e[1] for e in edges])


def markers_along_walls(world_map: WorldMap, spacing_m: float) -> tuple[Marker, ...]:
    """Markers on both faces of every wall, about every `spacing_m` metres (for maps, like
    CP3's, that do not list their own), 3 cm off the wall and facing away from it."""
    markers: list[Marker] = []
    for wall in world_map.walls:
        dx, dy = wall.end.x - wall.start.x, wall.end.y - wall.start.y
        length = math.hypot(dx, dy)
        if length < spacing_m / 2:
            continue
        count = max(1, round(length / spacing_m))
        nx, ny = -dy / length, dx / length
        for k in range(count):
            t = (k + 0.5) / count
            px, py = wall.start.x + t * dx, wall.start.y + t * dy
            for side in (1.0, -1.0):
                markers.append(Marker(
                    len(markers), Point(px + side * 0.03 * nx, py + side * 0.03 * ny),
                    math.atan2(side * ny, side * nx)))
    return tuple(markers)
