"""Read a map file in the project's own format or the original CP3 format (detected).

Project format (``"format": "coadapt-map"``, version 1) is documented in
``config/maps/README.md``. The CP3 format is the ``cp3.json`` map of cmu-mars/cp3_base:
a ``map`` list of ``node-id``/``coords``/``connected-to`` entries plus walls, lights, world
obstacles and per-edge measured ``time``/``successrate``/``hitrate`` for the 18 configurations.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Any

from world_description.errors import MapError
from world_description.input_files import MAX_MAP_BYTES, quoted, read_json
from world_description.model import (
    Edge,
    EdgeStatistics,
    Light,
    Marker,
    Obstacle,
    Point,
    Wall,
    Waypoint,
    WorldMap,
)

PROJECT_FORMAT = "coadapt-map"
PROJECT_VERSION = 1

# Physically sensible bounds, so that no map number overflows a model or a simulation: a
# building (or campus) fits in 20 km, and no corridor takes more than 10^6 s (11 days).
MAX_COORDINATE_M = 10_000.0
MAX_DISTANCE_M = 100_000.0
MAX_TIME_S = 1_000_000.0
MAX_RADIUS_M = 100.0
MAX_ANGLE_RAD = 4 * math.pi
MAX_MARKER_ID = 2**31 - 1
# CP3's reference data: the lights its test harness switched off at the start of every run.
CP3_LIGHT_STATE_FILE = "cp3_normalized.json"


def load_map(path: str | Path, configurations: Collection[str] | None = None) -> WorldMap:
    """Load a map, detecting its format; raise MapError naming file, field and value. With
    `configurations`, statistics for any other configuration id are an error (a typo would
    otherwise leave the measurement unused)."""
    path = Path(path)
    data = read_json(path, "map file", MAX_MAP_BYTES, MapError, subject="")
    return parse_map(data, str(path), configurations, cp3_lights_off=_cp3_lights_off_beside(path))


def files_read_for(map_path: str | Path) -> tuple[Path, ...]:
    """Every file `load_map` reads for this map: the map, and CP3's light state beside it when
    present. What was measured on a map depends on all of them."""
    path = Path(map_path)
    beside = _light_state_beside(path)
    return (path,) if beside is None else (path, beside)


def _light_state_beside(map_path: Path) -> Path | None:
    listing = map_path.parent / CP3_LIGHT_STATE_FILE
    return listing if listing.is_file() else None


def _cp3_lights_off_beside(map_path: Path) -> frozenset[str]:
    """The lights CP3 switches off before every run, when CP3's reference data beside the map
    lists them (CMU's test harness did so from its own configuration; the map file itself
    stopped carrying a `status` per light in cp3_base's later versions). Empty when there is
    no such file: the map's own light states then hold."""
    listing = _light_state_beside(map_path)
    if listing is None:
        return frozenset()
    data = read_json(listing, "CP3 light state file", MAX_MAP_BYTES, MapError, subject="")
    off = data.get("default_off_lights", []) if isinstance(data, dict) else []
    if not isinstance(off, list) or not all(isinstance(light, str) for light in off):
        raise MapError(f"{listing}: default_off_lights: must be a list of light ids, got {quoted(off)}")
    return frozenset(off)


def parse_map(data: object, source: str, configurations: Collection[str] | None = None,
              cp3_lights_off: Collection[str] = ()) -> WorldMap:
    """A map from its JSON value; `cp3_lights_off` are lights a CP3 map starts with off
    (besides those its own `status` fields say are off)."""
    if not isinstance(data, dict):
        raise MapError(f"{source}: a map must be a JSON object, got {type(data).__name__}")
    if data.get("format") == PROJECT_FORMAT:
        world = _ProjectReader(data, source, configurations).read()
    elif isinstance(data.get("map"), list) and "walls" in data:
        world = _Cp3Reader(data, source, configurations, frozenset(cp3_lights_off)).read()
    else:
        raise MapError(
            f"{source}: unknown map format: expected \"format\": \"{PROJECT_FORMAT}\" "
            "or a CP3 map with \"map\" and \"walls\""
        )
    if not world.edges:
        raise MapError(f"{source}: edges: a map needs at least one edge")
    return world


class _Reader:
    def __init__(self, data: Mapping[str, Any], source: str, configurations: Collection[str] | None) -> None:
        self.data = data
        self.source = source
        self.configurations = configurations

    def fail(self, field: str, message: str) -> MapError:
        return MapError(f"{self.source}: {field}: {message}")

    def list_field(self, name: str, required: bool = True) -> list[Any]:
        if name not in self.data:
            if required:
                raise self.fail(name, "missing")
            return []
        value = self.data[name]
        if not isinstance(value, list):
            raise self.fail(name, f"must be a list, got {type(value).__name__}")
        return value

    def number(self, item: object, key: str, field: str, limit: float = MAX_COORDINATE_M) -> float:
        """`item[key]` as a float within +-limit (by default a coordinate, in metres); callers
        check the sign where it matters."""
        if not isinstance(item, dict) or key not in item:
            raise self.fail(field, f"missing '{key}'")
        return self.bounded(item[key], f"{field}.{key}", limit)

    def bounded(self, value: object, field: str, limit: float) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(field, f"must be a finite number, got {quoted(value)}")
        if not -limit <= value <= limit:
            raise self.fail(field, f"must be between {-limit:g} and {limit:g}, got {value:g}")
        return float(value)

    def point(self, item: object, key: str, field: str) -> Point:
        """The CP3 form of a point: `item[key]` is `{"x": .., "y": ..}`."""
        if not isinstance(item, dict):
            raise self.fail(field, f"must be an object, got {quoted(item)}")
        inner = item.get(key)
        return Point(self.number(inner, "x", f"{field}.{key}"), self.number(inner, "y", f"{field}.{key}"))

    def configuration(self, config: str, field: str) -> str:
        if self.configurations is not None and config not in self.configurations:
            raise self.fail(field, f"unknown configuration {quoted(config)} "
                                   f"(known: {', '.join(sorted(self.configurations))})")
        return config

    def text(self, item: object, key: str, field: str) -> str:
        if not isinstance(item, dict) or key not in item:
            raise self.fail(field, f"missing '{key}'")
        value = item[key]
        if not isinstance(value, str) or not value:
            raise self.fail(f"{field}.{key}", f"must be a non-empty string, got {quoted(value)}")
        return value

    def rate(self, value: object, field: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
            raise self.fail(field, f"must be a probability in [0, 1], got {quoted(value)}")
        return float(value)

    def waypoint_ref(self, waypoints: Mapping[str, Waypoint], name: str, field: str) -> str:
        if name not in waypoints:
            raise self.fail(field, f"unknown waypoint {quoted(name)}")
        return name


class _ProjectReader(_Reader):
    def read(self) -> WorldMap:
        version = self.data.get("version")
        if version != PROJECT_VERSION:
            raise self.fail("version", f"unsupported version {version!r} (expected {PROJECT_VERSION})")
        waypoints = self.read_waypoints()
        edges = self.read_edges(waypoints)
        edge_keys = {edge.key for edge in edges}
        name = self.data.get("name", Path(self.source).stem)
        if not isinstance(name, str) or not name:
            raise self.fail("name", f"must be a non-empty string, got {quoted(name)}")
        return WorldMap(
            name=name,
            source=self.source,
            waypoints=waypoints,
            edges=edges,
            walls=self.read_walls(),
            lights=self.read_lights(),
            obstacles=self.read_obstacles(),
            markers=self.read_markers(),
            statistics=self.read_statistics(waypoints, edge_keys),
            dark_edges=self.read_dark_edges(waypoints, edge_keys),
            light_radius_m=self.positive("light_radius_m", 2.0),
            light_reach_m=self.positive("light_reach_m", 0.0) if "light_reach_m" in self.data else None,
            obstacle_radius_m=self.positive("obstacle_radius_m", 1.0),
        )

    def positive(self, name: str, default: float) -> float:
        value = self.data.get(name, default)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and value <= 0:
            raise self.fail(name, f"must be a positive number, got {value!r}")
        return self.bounded(value, name, MAX_RADIUS_M)

    def read_waypoints(self) -> dict[str, Waypoint]:
        waypoints: dict[str, Waypoint] = {}
        for i, item in enumerate(self.list_field("waypoints")):
            field = f"waypoints[{i}]"
            wid = self.text(item, "id", field)
            if wid in waypoints:
                raise self.fail(f"{field}.id", f"duplicate waypoint id {wid!r}")
            waypoints[wid] = Waypoint(wid, Point(self.number(item, "x", field), self.number(item, "y", field)))
        if len(waypoints) < 2:
            raise self.fail("waypoints", f"a map needs at least 2 waypoints, got {len(waypoints)}")
        return waypoints

    def read_edges(self, waypoints: Mapping[str, Waypoint]) -> tuple[Edge, ...]:
        edges: dict[frozenset[str], Edge] = {}
        for i, item in enumerate(self.list_field("edges")):
            field = f"edges[{i}]"
            a = self.waypoint_ref(waypoints, self.text(item, "from", field), f"{field}.from")
            b = self.waypoint_ref(waypoints, self.text(item, "to", field), f"{field}.to")
            if a == b:
                raise self.fail(field, f"an edge must join two different waypoints, got {a!r} twice")
            if frozenset((a, b)) in edges:
                raise self.fail(field, f"duplicate edge {a!r}-{b!r}")
            if "distance_m" in item:
                distance = self.number(item, "distance_m", field, MAX_DISTANCE_M)
            else:
                distance = waypoints[a].position.distance_to(waypoints[b].position)
            if distance <= 0:
                raise self.fail(f"{field}.distance_m", f"must be positive, got {distance!r}")
            edges[frozenset((a, b))] = Edge(a, b, distance)
        return tuple(edges.values())

    def read_walls(self) -> tuple[Wall, ...]:
        walls = []
        for i, item in enumerate(self.list_field("walls", required=False)):
            field = f"walls[{i}]"
            walls.append(Wall(
                Point(self.number(item, "x1", field), self.number(item, "y1", field)),
                Point(self.number(item, "x2", field), self.number(item, "y2", field)),
            ))
        return tuple(walls)

    def read_lights(self) -> tuple[Light, ...]:
        lights = []
        seen: set[str] = set()
        for i, item in enumerate(self.list_field("lights", required=False)):
            field = f"lights[{i}]"
            lid = self.text(item, "id", field)
            if lid in seen:
                raise self.fail(f"{field}.id", f"duplicate light id {lid!r}")
            seen.add(lid)
            on = item.get("on", True)
            if not isinstance(on, bool):
                raise self.fail(f"{field}.on", f"must be true or false, got {on!r}")
            lights.append(Light(lid, Point(self.number(item, "x", field), self.number(item, "y", field)), on))
        return tuple(lights)

    def read_obstacles(self) -> tuple[Obstacle, ...]:
        obstacles = []
        seen: set[str] = set()
        for i, item in enumerate(self.list_field("obstacles", required=False)):
            field = f"obstacles[{i}]"
            oid = self.text(item, "id", field)
            if oid in seen:
                raise self.fail(f"{field}.id", f"duplicate obstacle id {oid!r}")
            seen.add(oid)
            size = self.number(item, "size_m", field, MAX_RADIUS_M) if "size_m" in item else 0.4
            if size <= 0:
                raise self.fail(f"{field}.size_m", f"must be positive, got {size!r}")
            obstacles.append(Obstacle(
                oid,
                Point(self.number(item, "x", field), self.number(item, "y", field)),
                size,
            ))
        return tuple(obstacles)

    def read_markers(self) -> tuple[Marker, ...]:
        markers = []
        seen: set[int] = set()
        for i, item in enumerate(self.list_field("markers", required=False)):
            field = f"markers[{i}]"
            mid = self.number(item, "id", field, MAX_MARKER_ID)
            if mid != int(mid) or mid < 0:
                raise self.fail(f"{field}.id", f"must be a non-negative integer, got {item['id']!r}")
            if int(mid) in seen:
                raise self.fail(f"{field}.id", f"duplicate marker id {int(mid)}")
            seen.add(int(mid))
            markers.append(Marker(
                int(mid),
                Point(self.number(item, "x", field), self.number(item, "y", field)),
                self.number(item, "yaw_rad", field, MAX_ANGLE_RAD),
            ))
        return tuple(markers)

    def read_dark_edges(
        self, waypoints: Mapping[str, Waypoint], edge_keys: set[frozenset[str]]
    ) -> frozenset[frozenset[str]]:
        dark = set()
        for i, item in enumerate(self.list_field("dark_edges", required=False)):
            field = f"dark_edges[{i}]"
            if not (isinstance(item, list) and len(item) == 2 and all(isinstance(w, str) for w in item)):
                raise self.fail(field, f"must be a pair of waypoint ids, got {quoted(item)}")
            key = frozenset(self.waypoint_ref(waypoints, w, field) for w in item)
            if key not in edge_keys:
                raise self.fail(field, f"no edge between {item[0]!r} and {item[1]!r}")
            dark.add(key)
        return frozenset(dark)

    def read_statistics(
        self, waypoints: Mapping[str, Waypoint], edge_keys: set[frozenset[str]]
    ) -> dict[tuple[frozenset[str], str], EdgeStatistics]:
        stats: dict[tuple[frozenset[str], str], EdgeStatistics] = {}
        for i, item in enumerate(self.list_field("statistics", required=False)):
            field = f"statistics[{i}]"
            a = self.waypoint_ref(waypoints, self.text(item, "from", field), f"{field}.from")
            b = self.waypoint_ref(waypoints, self.text(item, "to", field), f"{field}.to")
            if frozenset((a, b)) not in edge_keys:
                raise self.fail(field, f"no edge between {a!r} and {b!r}")
            config = self.configuration(self.text(item, "configuration", field), f"{field}.configuration")
            time_mean = self.number(item, "time_mean_s", field, MAX_TIME_S)
            if time_mean <= 0:
                raise self.fail(f"{field}.time_mean_s", f"must be positive, got {time_mean!r}")
            stdev = self.number(item, "time_stdev_s", field, MAX_TIME_S) if "time_stdev_s" in item else 0.0
            if stdev < 0:
                raise self.fail(f"{field}.time_stdev_s", f"must not be negative, got {stdev!r}")
            stats[(frozenset((a, b)), config)] = EdgeStatistics(
                time_mean_s=time_mean,
                time_stdev_s=stdev,
                success_rate=self.rate(item.get("success_rate"), f"{field}.success_rate"),
                hit_rate=self.rate(item.get("hit_rate"), f"{field}.hit_rate"),
            )
        return stats


class _Cp3Reader(_Reader):
    """The original CP3 map: statistics per undirected edge, in both directions. A light starts
    off when its `status` says "off" (cp3_base's map format, as CP3's map server reads it) or
    when it is among `lights_off` (the harness's default light state)."""

    def __init__(self, data: Mapping[str, Any], source: str, configurations: Collection[str] | None,
                 lights_off: frozenset[str] = frozenset()) -> None:
        super().__init__(data, source, configurations)
        self.lights_off = lights_off

    def read_cp3_light(self, item: object, field: str) -> Light:
        light_id = self.text(item, "light-id", field)
        status = item.get("status", "on") if isinstance(item, dict) else "on"
        if status not in ("on", "off"):
            raise self.fail(f"{field}.status", f"must be \"on\" or \"off\", got {quoted(status)}")
        on = status == "on" and light_id not in self.lights_off
        return Light(light_id, self.point(item, "coord", field), on)

    def read(self) -> WorldMap:
        waypoints: dict[str, Waypoint] = {}
        neighbours: dict[str, list[str]] = {}
        for i, item in enumerate(self.list_field("map")):
            field = f"map[{i}]"
            wid = self.text(item, "node-id", field)
            if wid in waypoints:
                raise self.fail(f"{field}.node-id", f"duplicate waypoint id {wid!r}")
            waypoints[wid] = Waypoint(wid, self.point(item, "coords", field))
            connected = item.get("connected-to", [])
            if not isinstance(connected, list) or not all(isinstance(n, str) for n in connected):
                raise self.fail(f"{field}.connected-to", f"must be a list of waypoint ids, got {quoted(connected)}")
            if wid in connected:
                raise self.fail(f"{field}.connected-to", f"{wid!r} is connected to itself")
            neighbours[wid] = connected
        edges: dict[frozenset[str], Edge] = {}
        for wid, others in neighbours.items():
            for other in others:
                self.waypoint_ref(waypoints, other, f"map[{wid}].connected-to")
                key = frozenset((wid, other))
                if key not in edges and wid != other:
                    distance = waypoints[wid].position.distance_to(waypoints[other].position)
                    edges[key] = Edge(wid, other, distance)
        walls = tuple(
            Wall(self.point(w, "p1", f"walls[{i}]"), self.point(w, "p2", f"walls[{i}]"))
            for i, w in enumerate(self.list_field("walls"))
        )
        lights = tuple(self.read_cp3_light(item, f"lights[{i}]")
                       for i, item in enumerate(self.list_field("lights", required=False)))
        obstacles = tuple(
            Obstacle(f"obstacle{i}", Point(self.number(o, "x", f"worldobstacles[{i}]"),
                                           self.number(o, "y", f"worldobstacles[{i}]")))
            for i, o in enumerate(self.list_field("worldobstacles", required=False))
        )
        return WorldMap(
            name="cp3",
            source=self.source,
            waypoints=waypoints,
            edges=tuple(edges.values()),
            walls=walls,
            lights=lights,
            obstacles=obstacles,
            statistics=self.read_statistics(waypoints, set(edges)),
            light_radius_m=2.0,
            obstacle_radius_m=1.5,
        )

    def read_statistics(
        self, waypoints: Mapping[str, Waypoint], edge_keys: set[frozenset[str]]
    ) -> dict[tuple[frozenset[str], str], EdgeStatistics]:
        per_edge: dict[str, dict[frozenset[str], dict[str, Any]]] = {}
        for name in ("time", "successrate", "hitrate"):
            table: dict[frozenset[str], dict[str, Any]] = {}
            for i, item in enumerate(self.list_field(name, required=False)):
                field = f"{name}[{i}]"
                a = self.waypoint_ref(waypoints, self.text(item, "from", field), f"{field}.from")
                b = self.waypoint_ref(waypoints, self.text(item, "to", field), f"{field}.to")
                table[frozenset((a, b))] = self.measurements(name, item, field)
            per_edge[name] = table
        stats: dict[tuple[frozenset[str], str], EdgeStatistics] = {}
        for key, configs in per_edge["time"].items():
            if key not in edge_keys:
                continue
            for config, timing in configs.items():
                success = per_edge["successrate"].get(key, {}).get(config, {}).get("successrate")
                hit = per_edge["hitrate"].get(key, {}).get(config, {}).get("hitrate")
                mean = timing.get("mean")
                if success is None or hit is None or not isinstance(mean, (int, float)):
                    continue
                if not _is_rate(success):  # the check again, for its message
                    self.rate(success, f"successrate[{_where(key, config)}]")
                if mean <= 0 and success > 0:
                    continue  # a success without a time is no measurement
                if not _is_rate(hit):
                    self.rate(hit, f"hitrate[{_where(key, config)}]")
                # CP3 writes time 0 where no trial got through (success 0): measured impassable
                stats[(key, config)] = EdgeStatistics(
                    time_mean_s=max(0.0, float(mean)),
                    time_stdev_s=float(timing.get("stdev", 0.0)),
                    success_rate=float(success),
                    hit_rate=float(hit),
                )
        return stats

    def measurements(self, table: str, item: Mapping[str, Any], field: str) -> dict[str, Any]:
        """One edge's entries of a CP3 `time`/`successrate`/`hitrate` table, per configuration,
        checked: known configurations (or a speed-less family such as `aruco-camera-headlamp`,
        which CP3's own file has on 11 edges and nothing looks up); times finite and bounded (a
        mean <= 0 is CP3's mark of "never arrived"), standard deviations not negative. The plain
        numbers beside them (`mean`, `stdev`, `prob`: averages over configurations) are unused."""
        found: dict[str, Any] = {}
        accepted = self._accepted
        for config, value in item.items():
            if not isinstance(value, dict):
                continue
            if accepted is not None and config not in accepted:
                self.configuration(config, f"{field}.{config}")
            if table == "time" and not (_is_time(value.get("mean")) and _is_time(value.get("stdev", 0.0), 0.0)):
                where = f"{field}.{config}"  # the checks again, for their message
                self.number(value, "mean", where, MAX_TIME_S)
                if "stdev" in value and self.number(value, "stdev", where, MAX_TIME_S) < 0:
                    raise self.fail(f"{where}.stdev", f"must not be negative, got {value['stdev']!r}")
            found[config] = value
        return found

    @functools.cached_property
    def _accepted(self) -> set[str] | None:
        """The configuration ids a statistics table may name, and those ids without their
        speed (`aruco-camera-headlamp`); None when any id is accepted."""
        if self.configurations is None:
            return None
        return {*self.configurations, *(c.rsplit("-", 1)[0] for c in self.configurations)}


def _where(edge: frozenset[str], config: str) -> str:
    return f"{'-'.join(sorted(edge))}/{config}"


def _is_rate(value: object) -> bool:
    """Whether `_Reader.rate` accepts `value` (checked without building its field name)."""
    return type(value) in (int, float) and 0.0 <= value <= 1.0  # type: ignore[operator]


def _is_time(value: object, low: float = -MAX_TIME_S) -> bool:
    """Whether `value` is a number `_Reader.number` accepts as a time at least `low` (the
    common case, checked without building the field names its messages need)."""
    return type(value) in (int, float) and low <= value <= MAX_TIME_S  # type: ignore[operator]
