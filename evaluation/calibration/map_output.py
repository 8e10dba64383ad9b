"""The map a calibration writes: the input map with its `statistics` list replaced by the
measured entries, in the project's format (a CP3 map is written out in it too, from what the
loader read), so that `load_map` reads it and the planner plans on it."""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from world_description.model import WorldMap

PROJECT_FORMAT = "coadapt-map"


def calibrated_map(raw: object, world: WorldMap, entries: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """`raw` is the input file's JSON: kept as it is (comments, order) when it is in the project's
    format; otherwise (CP3) the map is rebuilt from `world`. Earlier statistics are dropped:
    the output holds exactly what was measured, and derived statistics for the rest."""
    data = dict(raw) if isinstance(raw, dict) and raw.get("format") == PROJECT_FORMAT else project_map(world)
    data["statistics"] = list(entries)
    return data


def project_map(world: WorldMap) -> dict[str, Any]:
    """The WorldMap in the project's format (config/maps/README.md), statistics left out."""
    return {
        "format": PROJECT_FORMAT,
        "version": 1,
        "name": world.name,
        "_description": f"{world.name} in the coadapt-map format, with statistics measured by coadapt calibrate",
        "light_radius_m": world.light_radius_m,
        **({"light_reach_m": world.light_reach_m} if world.light_reach_m is not None else {}),
        "obstacle_radius_m": world.obstacle_radius_m,
        "waypoints": [{"id": w.id, "x": w.position.x, "y": w.position.y} for w in world.waypoints.values()],
        "edges": [{"from": e.a, "to": e.b, "distance_m": e.distance_m} for e in world.edges],
        "walls": [{"x1": w.start.x, "y1": w.start.y, "x2": w.end.x, "y2": w.end.y} for w in world.walls],
        "lights": [{"id": light.id, "x": light.position.x, "y": light.position.y, "on": light.on}
                   for light in world.lights],
        "obstacles": [{"id": o.id, "x": o.position.x, "y": o.position.y, "size_m": o.size_m} for o in world.obstacles],
        "markers": [{"id": m.id, "x": m.position.x, "y": m.position.y, "yaw_rad": m.yaw_rad} for m in world.markers],
        "dark_edges": [sorted(key) for key in sorted(world.dark_edges, key=sorted)],
    }


def map_bytes(data: dict[str, Any]) -> bytes:
    """One-space indent and a trailing newline, as the shipped maps are written."""
    return (json.dumps(data, indent=1) + "\n").encode()
