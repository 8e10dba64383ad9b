"""Generate the project's default building map, ``config/maps/default_building.json``.

The building is designed here as a little data: corridor centre lines, rooms with their doors,
the corridors that are dark by default and the boxes left on the floor. Everything else is
derived from that design so that it stays consistent: the walls are the outline of corridors
and rooms, the ceiling lights sit on corridor centre lines, ArUco markers line every corridor
wall. The output is deterministic (fixed ordering, floats rounded to millimetres) so the
committed file can be compared with a fresh run, and the design checks fail loudly rather
than write a map the robot could not drive or whose darkness leaks into other corridors.

The per-edge `statistics` are not designed but measured on the simulator by `coadapt calibrate`;
the generator carries them over from a calibrated map (`--statistics FILE`, by default the
shipped map itself), checking that every one still names an edge of the design. After changing
the design, calibrate again:

    python scripts/make_default_map.py --statistics none
    coadapt calibrate --out /tmp/calibrated.json
    python scripts/make_default_map.py --statistics /tmp/calibrated.json

Usage: python scripts/make_default_map.py [--output PATH] [--statistics FILE|none]
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

XY = tuple[float, float]
Segment = tuple[XY, XY]
Rect = tuple[float, float, float, float]  # x1, y1, x2, y2

DEFAULT_OUTPUT = Path(__file__).resolve().parent.parent / "config" / "maps" / "default_building.json"

WIDTH_M, HEIGHT_M = 68.0, 40.0  # the building envelope, south-west corner at the origin
CELL_M = 0.25  # raster used to outline corridors and rooms; all design coordinates are multiples
CORRIDOR_HALF_WIDTH_M = 1.0
LIGHT_RADIUS_M = 2.0  # the loader's rule: a light serves the edges within this distance
# the simulator's: a lamp lights the floor within this distance (the building's corridor lamps;
# CP3's Gazebo lights reach 7 m, which would light this building's dark corridors from their ends)
LIGHT_REACH_M = 3.2
OBSTACLE_RADIUS_M = 1.0  # the loader's rule: a box is on the edges within this distance
LIGHT_SPACING_M = 4.5
MARKER_SPACING_M = 2.0
MARKER_OFFSET_M = 0.01
BOX_SIZE_M = 0.4
BOX_MAX_OFFSET_M = 0.3
EDGE_LENGTH_M = (3.0, 20.0)
MIN_WALL_CLEARANCE_M = 0.5  # a Turtlebot is about 0.35 m across

# Waypoints in id order (w1, w2, ...): corridor points south to north and west to east, then rooms.
WAYPOINTS: tuple[tuple[str, float, float], ...] = (
    ("south_west", 6, 6),
    ("reception_door", 12, 6),
    ("south_centre", 26, 6),
    ("kitchen_door", 36, 6),
    ("south_east", 46, 6),
    ("pharmacy_door", 56, 6),
    ("south_far_east", 62, 6),
    ("dock_door", 6, 13),
    ("supply_door", 46, 13),
    ("elevator_door", 62, 13),
    ("middle_west", 6, 20),
    ("offices_door", 16, 20),
    ("middle_centre", 26, 20),
    ("meeting_door", 36, 20),
    ("middle_east", 46, 20),
    ("middle_far_east", 62, 20),
    ("nurses_door", 26, 27),
    ("lab_door", 46, 27),
    ("north_west", 6, 34),
    ("wards_door", 16, 34),
    ("north_centre", 26, 34),
    ("ward_b_door", 34, 34),
    ("north_east", 46, 34),
    ("reception", 12, 2.5),
    ("lobby", 26, 2.5),
    ("pharmacy", 56, 2.5),
    ("kitchen", 36, 9.5),
    ("dock", 2.5, 13),
    ("supply", 53, 13),
    ("elevators", 65.5, 13),
    ("offices", 16, 15.5),
    ("meeting", 36, 15.5),
    ("nurses", 31, 27),
    ("lab", 53, 27),
    ("physio", 16, 28),
    ("ward_a", 16, 37.5),
    ("ward_b", 34, 37.5),
)

# Corridors as straight, axis-aligned chains of waypoints along their centre lines.
CORRIDORS: dict[str, tuple[str, ...]] = {
    "south": ("south_west", "reception_door", "south_centre", "kitchen_door", "south_east",
              "pharmacy_door", "south_far_east"),
    "middle": ("middle_west", "offices_door", "middle_centre", "meeting_door", "middle_east",
               "middle_far_east"),
    "north": ("north_west", "wards_door", "north_centre", "ward_b_door", "north_east"),
    "west": ("south_west", "dock_door", "middle_west", "north_west"),
    "centre": ("south_centre", "middle_centre", "nurses_door", "north_centre"),
    "east": ("south_east", "supply_door", "middle_east", "lab_door", "north_east"),
    "far_east": ("south_far_east", "elevator_door", "middle_far_east"),
}


@dataclass(frozen=True)
class Room:
    """A rectangular room with one door; `waypoint` (inside) joins `via` (in the corridor) through it."""

    name: str
    x1: float
    y1: float
    x2: float
    y2: float
    door_side: str  # "N", "S", "E" or "W"
    door_at: float  # door centre along that wall
    door_width: float
    waypoint: str | None = None
    via: str | None = None


ROOMS: tuple[Room, ...] = (
    Room("reception", 6, 0, 17, 5, "N", 12, 1.5, "reception", "reception_door"),
    Room("main lobby", 19, 0, 33, 5, "N", 26, 4.0, "lobby", "south_centre"),
    Room("radiology", 35, 0, 47, 5, "N", 41, 1.5),
    Room("pharmacy", 50, 0, 62, 5, "N", 56, 1.5, "pharmacy", "pharmacy_door"),
    Room("robot dock", 0, 9, 5, 17, "E", 13, 2.0, "dock", "dock_door"),
    Room("linen store", 0, 22, 5, 32, "E", 27, 1.5),
    Room("records", 7, 7, 25, 12, "S", 19, 1.5),
    Room("offices", 7, 12, 25, 19, "N", 16, 1.5, "offices", "offices_door"),
    Room("kitchen", 27, 7, 45, 12, "S", 36, 1.5, "kitchen", "kitchen_door"),
    Room("meeting room", 27, 12, 45, 19, "N", 36, 1.5, "meeting", "meeting_door"),
    Room("supply store", 47, 7, 61, 19, "W", 13, 1.5, "supply", "supply_door"),
    Room("elevator hall", 63, 9, 68, 17, "W", 13, 3.0, "elevators", "elevator_door"),
    Room("physiotherapy", 7, 21, 25, 33, "N", 16, 1.5, "physio", "wards_door"),
    Room("nurse station", 27, 21, 35, 33, "W", 27, 1.5, "nurses", "nurses_door"),
    Room("staff room", 35, 21, 45, 33, "N", 40, 1.5),
    Room("laboratory", 47, 21, 60, 40, "W", 27, 1.5, "lab", "lab_door"),
    Room("sterile supply", 60, 21, 68, 40, "S", 62, 1.5),
    Room("ward A", 7, 35, 25, 40, "S", 16, 1.5, "ward_a", "wards_door"),
    Room("ward B", 27, 35, 40, 40, "S", 34, 1.5, "ward_b", "ward_b_door"),
    Room("ward C", 40, 35, 47, 40, "S", 43, 1.5),
)

# Corridor stretches whose ceiling lights are off in the default state (dark by the light rule).
DARK_CORRIDORS: tuple[tuple[str, ...], ...] = (
    ("middle_west", "north_west"),
    ("middle_centre", "meeting_door", "middle_east"),
    ("middle_east", "lab_door", "north_east"),
)

# Low boxes: (edge end, edge end, fraction along the edge, offset to the left of a->b in metres).
BOXES: tuple[tuple[str, str, float, float], ...] = (
    ("kitchen_door", "south_east", 0.3, 0.15),
    ("kitchen_door", "south_east", 0.5, -0.15),
    ("kitchen_door", "south_east", 0.7, 0.1),
    ("south_centre", "middle_centre", 0.5, -0.15),
    ("middle_east", "middle_far_east", 0.375, 0.15),
    ("middle_east", "middle_far_east", 0.625, -0.2),
    ("north_centre", "ward_b_door", 0.375, -0.15),
    ("north_centre", "ward_b_door", 0.625, 0.15),
)


class DesignError(Exception):
    """The design breaks one of the map's rules; the message says which and where."""


# ---------------------------------------------------------------------------------------------
# Geometry


def point_segment_distance(p: XY, a: XY, b: XY) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length_sq = dx * dx + dy * dy
    t = 0.0 if length_sq == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length_sq))
    return math.hypot(p[0] - (a[0] + t * dx), p[1] - (a[1] + t * dy))


def _orientation(p: XY, q: XY, r: XY) -> float:
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])


def _within_box(p: XY, q: XY, r: XY) -> bool:
    """r lies in the bounding box of p-q (used once r is known to be collinear with p-q)."""
    return min(p[0], q[0]) <= r[0] <= max(p[0], q[0]) and min(p[1], q[1]) <= r[1] <= max(p[1], q[1])


def segments_intersect(s: Segment, t: Segment) -> bool:
    """Closed segments touch or cross (exact here: all coordinates are multiples of CELL_M)."""
    (p1, p2), (q1, q2) = s, t
    d1, d2 = _orientation(q1, q2, p1), _orientation(q1, q2, p2)
    d3, d4 = _orientation(p1, p2, q1), _orientation(p1, p2, q2)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    return any((
        d1 == 0 and _within_box(q1, q2, p1),
        d2 == 0 and _within_box(q1, q2, p2),
        d3 == 0 and _within_box(p1, p2, q1),
        d4 == 0 and _within_box(p1, p2, q2),
    ))


def segment_distance(s: Segment, t: Segment) -> float:
    if segments_intersect(s, t):
        return 0.0
    return min(
        point_segment_distance(s[0], *t), point_segment_distance(s[1], *t),
        point_segment_distance(t[0], *s), point_segment_distance(t[1], *s),
    )


def along(a: XY, b: XY, fraction: float, left_offset: float = 0.0) -> XY:
    """The point `fraction` of the way from a to b, moved `left_offset` to the left of a->b."""
    length = math.dist(a, b)
    nx, ny = -(b[1] - a[1]) / length, (b[0] - a[0]) / length
    return (
        a[0] + fraction * (b[0] - a[0]) + left_offset * nx,
        a[1] + fraction * (b[1] - a[1]) + left_offset * ny,
    )


# ---------------------------------------------------------------------------------------------
# Design, derived


@dataclass(frozen=True)
class Building:
    ids: dict[str, str]  # design name -> "wN"
    positions: dict[str, XY]
    edges: tuple[tuple[str, str], ...]  # design names, corridor edges then room edges
    corridor_of: dict[frozenset[str], str]
    dark: frozenset[frozenset[str]]


def design() -> Building:
    positions = {name: (float(x), float(y)) for name, x, y in WAYPOINTS}
    if len(positions) != len(WAYPOINTS):
        raise DesignError("duplicate waypoint name")
    ids = {name: f"w{i}" for i, (name, _, _) in enumerate(WAYPOINTS, start=1)}
    edges: list[tuple[str, str]] = []
    corridor_of: dict[frozenset[str], str] = {}
    for corridor, chain in CORRIDORS.items():
        for a, b in itertools.pairwise(chain):
            (ax, ay), (bx, by) = positions[a], positions[b]
            if not (ax == bx and ay < by) and not (ay == by and ax < bx):
                raise DesignError(f"corridor {corridor}: {a}->{b} is not axis-aligned west-east/south-north")
            edges.append((a, b))
            corridor_of[frozenset((a, b))] = corridor
    for room in ROOMS:
        if room.waypoint is None or room.via is None:
            continue
        edges.append((room.via, room.waypoint))
        corridor_of[frozenset((room.via, room.waypoint))] = f"room:{room.name}"
    if len(corridor_of) != len(edges):
        raise DesignError("duplicate edge")
    dark: set[frozenset[str]] = set()
    for chain in DARK_CORRIDORS:
        for a, b in itertools.pairwise(chain):
            key = frozenset((a, b))
            if key not in corridor_of:
                raise DesignError(f"dark corridor: no edge {a}-{b}")
            dark.add(key)
    return Building(ids, positions, tuple(edges), corridor_of, frozenset(dark))


def corridor_rectangles(building: Building) -> list[Rect]:
    """Each corridor's floor: its centre line widened by the half width, ends included."""
    rects = []
    for chain in CORRIDORS.values():
        (x1, y1), (x2, y2) = building.positions[chain[0]], building.positions[chain[-1]]
        h = CORRIDOR_HALF_WIDTH_M
        rects.append((min(x1, x2) - h, min(y1, y2) - h, max(x1, x2) + h, max(y1, y2) + h))
    return rects


def _cells(value: float) -> int:
    scaled = value / CELL_M
    if scaled != int(scaled):
        raise DesignError(f"coordinate {value} is not a multiple of {CELL_M} m")
    return int(scaled)


CORRIDOR = "corridor"


class FloorPlan:
    """A raster of labelled cells (corridor, a room's name, or None for solid) and door openings."""

    def __init__(self, building: Building) -> None:
        self.nx, self.ny = _cells(WIDTH_M), _cells(HEIGHT_M)
        self.label: list[list[str | None]] = [[None] * self.ny for _ in range(self.nx)]
        self.doors: set[tuple[str, int, int]] = set()  # ("h", i, j): bottom side of cell (i, j)
        for rect in corridor_rectangles(building):
            self._paint(rect, CORRIDOR, "corridor")
        for room in ROOMS:
            self._paint((room.x1, room.y1, room.x2, room.y2), room.name, f"room {room.name}")
            self._open_door(room)

    def _paint(self, rect: Rect, label: str, what: str) -> None:
        i1, j1, i2, j2 = (_cells(v) for v in rect)
        if not (0 <= i1 < i2 <= self.nx and 0 <= j1 < j2 <= self.ny):
            raise DesignError(f"{what} lies outside the building")
        for i in range(i1, i2):
            for j in range(j1, j2):
                current = self.label[i][j]
                if current is not None and current != label:
                    raise DesignError(f"{what} overlaps {current} at ({i * CELL_M}, {j * CELL_M})")
                self.label[i][j] = label

    def cell(self, i: int, j: int) -> str | None:
        return self.label[i][j] if 0 <= i < self.nx and 0 <= j < self.ny else None

    def _open_door(self, room: Room) -> None:
        lo, hi = _cells(room.door_at - room.door_width / 2), _cells(room.door_at + room.door_width / 2)
        line = {"N": room.y2, "S": room.y1, "E": room.x2, "W": room.x1}[room.door_side]
        k = _cells(line)
        for m in range(lo, hi):
            if room.door_side in "NS":
                door, inside, outside = ("h", m, k), self.cell(m, k - 1), self.cell(m, k)
                if room.door_side == "S":
                    inside, outside = outside, inside
            else:
                door, inside, outside = ("v", k, m), self.cell(k - 1, m), self.cell(k, m)
                if room.door_side == "W":
                    inside, outside = outside, inside
            if inside != room.name or outside != CORRIDOR:
                raise DesignError(f"door of {room.name} does not lead from the room into a corridor")
            self.doors.add(door)

    def sides(self, kind: str, i: int, j: int) -> tuple[str | None, str | None]:
        """The cells below and above a horizontal unit edge, or left and right of a vertical one."""
        if kind == "h":
            return self.cell(i, j - 1), self.cell(i, j)
        return self.cell(i - 1, j), self.cell(i, j)

    def is_wall(self, kind: str, i: int, j: int) -> bool:
        """A unit edge is a wall on the envelope and between different areas, except in doors."""
        a, b = self.sides(kind, i, j)
        on_envelope = (kind == "h" and j in (0, self.ny)) or (kind == "v" and i in (0, self.nx))
        return (on_envelope or a != b) and (kind, i, j) not in self.doors

    def unit_walls(self) -> Iterable[tuple[str, int, int]]:
        for i in range(self.nx):
            for j in range(self.ny + 1):
                if self.is_wall("h", i, j):
                    yield ("h", i, j)
        for i in range(self.nx + 1):
            for j in range(self.ny):
                if self.is_wall("v", i, j):
                    yield ("v", i, j)

    def corridor_side(self, kind: str, i: int, j: int) -> int:
        """+1 / -1 when only the cell above (right of) / below (left of) the unit edge is corridor."""
        a, b = self.sides(kind, i, j)
        if (a == CORRIDOR) == (b == CORRIDOR):
            return 0
        return 1 if b == CORRIDOR else -1


def merge_runs(units: Iterable[tuple[str, int, int, int]]) -> list[tuple[str, int, int, int, int]]:
    """Join unit edges (kind, line, position, tag) into maximal runs (kind, line, start, end, tag)."""
    runs: list[tuple[str, int, int, int, int]] = []
    for kind, line, pos, tag in sorted(units, key=lambda u: (u[0], u[1], u[3], u[2])):
        if runs and runs[-1][0] == kind and runs[-1][1] == line and runs[-1][4] == tag and runs[-1][3] == pos:
            runs[-1] = (kind, line, runs[-1][2], pos + 1, tag)
        else:
            runs.append((kind, line, pos, pos + 1, tag))
    return runs


def run_segment(kind: str, line: int, start: int, end: int) -> Segment:
    if kind == "h":
        return (start * CELL_M, line * CELL_M), (end * CELL_M, line * CELL_M)
    return (line * CELL_M, start * CELL_M), (line * CELL_M, end * CELL_M)


def walls_of(plan: FloorPlan) -> list[Segment]:
    units = ((kind, j if kind == "h" else i, i if kind == "h" else j, 0) for kind, i, j in plan.unit_walls())
    return [run_segment(kind, line, start, end) for kind, line, start, end, _ in merge_runs(units)]


def markers_of(plan: FloorPlan) -> list[tuple[XY, float]]:
    """Markers about every MARKER_SPACING_M along each corridor-facing wall run, facing the corridor."""
    units = []
    for kind, i, j in plan.unit_walls():
        side = plan.corridor_side(kind, i, j)
        if side:
            units.append((kind, j if kind == "h" else i, i if kind == "h" else j, side))
    markers = []
    for kind, line, start, end, side in merge_runs(units):
        (x1, y1), (x2, y2) = run_segment(kind, line, start, end)
        length = math.dist((x1, y1), (x2, y2))
        count = max(1, int(length / MARKER_SPACING_M + 0.5))
        nx, ny = (0.0, float(side)) if kind == "h" else (float(side), 0.0)
        yaw = math.atan2(ny, nx)
        for k in range(count):
            f = (k + 0.5) / count
            where = (x1 + f * (x2 - x1) + MARKER_OFFSET_M * nx, y1 + f * (y2 - y1) + MARKER_OFFSET_M * ny)
            markers.append((where, yaw))
    return markers


def lights_of(building: Building) -> list[tuple[XY, bool]]:
    """Corridor lights spread evenly along each corridor edge, more than LIGHT_RADIUS_M from its ends
    (so they light no other corridor), then one light in each room the robot enters."""
    lights: list[tuple[XY, bool]] = []
    for a, b in building.edges:
        key = frozenset((a, b))
        if building.corridor_of[key].startswith("room:"):
            continue
        p, q = building.positions[a], building.positions[b]
        length = math.dist(p, q)
        count = max(1, round(length / LIGHT_SPACING_M))
        while count > 1 and length / (2 * count) <= LIGHT_RADIUS_M:
            count -= 1
        if length / (2 * count) <= LIGHT_RADIUS_M:
            raise DesignError(f"edge {a}-{b} is too short to light on its own")
        lights.extend((along(p, q, (k + 0.5) / count), key not in building.dark) for k in range(count))
    for room in ROOMS:
        if room.waypoint is not None:
            lights.append((building.positions[room.waypoint], True))
    return lights


def boxes_of(building: Building) -> list[XY]:
    return [along(building.positions[a], building.positions[b], f, off) for a, b, f, off in BOXES]


# ---------------------------------------------------------------------------------------------
# Checks


def edge_segments(building: Building) -> dict[frozenset[str], Segment]:
    pos = building.positions
    return {frozenset((a, b)): (pos[a], pos[b]) for a, b in building.edges}


def check_edges(building: Building, walls: Sequence[Segment]) -> list[str]:
    """The robot drives the straight line between waypoints: no wall may cross or crowd it."""
    problems = []
    for a, b in building.edges:
        seg = (building.positions[a], building.positions[b])
        length = math.dist(*seg)
        if not EDGE_LENGTH_M[0] <= length <= EDGE_LENGTH_M[1]:
            problems.append(f"edge {a}-{b} is {length:.2f} m long, outside {EDGE_LENGTH_M}")
        for wall in walls:
            if segments_intersect(seg, wall):
                problems.append(f"wall {wall} crosses edge {a}-{b}")
            elif segment_distance(seg, wall) < MIN_WALL_CLEARANCE_M:
                problems.append(f"wall {wall} is closer than {MIN_WALL_CLEARANCE_M} m to edge {a}-{b}")
    return problems


def check_connected(building: Building) -> list[str]:
    neighbours: dict[str, set[str]] = {w: set() for w in building.positions}
    for a, b in building.edges:
        neighbours[a].add(b)
        neighbours[b].add(a)
    start = WAYPOINTS[0][0]
    seen, queue = {start}, deque([start])
    while queue:
        for other in sorted(neighbours[queue.popleft()] - seen):
            seen.add(other)
            queue.append(other)
    unreachable = sorted(set(building.positions) - seen)
    return [f"graph not connected, unreachable from {start}: {unreachable}"] if unreachable else []


def check_lights(building: Building, lights: Sequence[tuple[XY, bool]]) -> list[str]:
    """Each light serves exactly one edge, so switching it affects only that corridor; and the
    edges dark by the loader's light rule are exactly the ones declared dark."""
    problems = []
    segments = edge_segments(building)
    for n, (where, on) in enumerate(lights, start=1):
        near = [key for key, seg in segments.items() if point_segment_distance(where, *seg) <= LIGHT_RADIUS_M]
        if len(near) != 1:
            groups = sorted({building.corridor_of[key] for key in near})
            problems.append(f"light{n} at {where} serves {len(near)} edges ({groups}), expected 1")
        elif on == (near[0] in building.dark):
            state, edge_state = ("on", "dark") if on else ("off", "lit")
            problems.append(f"light{n} at {where} is {state} on a {edge_state} edge")
    for key, seg in segments.items():
        served = [on for where, on in lights if point_segment_distance(where, *seg) <= LIGHT_RADIUS_M]
        dark_by_lights = bool(served) and not any(served)
        if dark_by_lights != (key in building.dark):
            edge, declared = "-".join(sorted(key)), key in building.dark
            problems.append(f"edge {edge}: dark by its lights {dark_by_lights}, declared dark {declared}")
    return problems


def check_boxes(building: Building, walls: Sequence[Segment], boxes: Sequence[XY]) -> list[str]:
    """Each box lies on one corridor's centre line and counts for that edge only."""
    problems = []
    segments = edge_segments(building)
    for n, where in enumerate(boxes, start=1):
        distance = {key: point_segment_distance(where, *seg) for key, seg in segments.items()}
        near = [key for key, d in distance.items() if d <= OBSTACLE_RADIUS_M]
        on_line = [key for key in near if distance[key] <= BOX_MAX_OFFSET_M]
        if len(near) != 1 or len(on_line) != 1:
            problems.append(
                f"box{n} at {where} is on {len(near)} edges ({len(on_line)} within {BOX_MAX_OFFSET_M} m "
                "of the centre line), expected exactly 1"
            )
        problems.extend(
            f"box{n} at {where} is against wall {wall}"
            for wall in walls if point_segment_distance(where, *wall) < BOX_SIZE_M
        )
    return problems


def check(building: Building, walls: Sequence[Segment], lights: Sequence[tuple[XY, bool]],
          boxes: Sequence[XY]) -> None:
    """Fail loudly when the map breaks a rule the robot, the planner or the scenarios rely on."""
    problems = [
        *check_edges(building, walls),
        *check_connected(building),
        *check_lights(building, lights),
        *check_boxes(building, walls, boxes),
    ]
    if problems:
        raise DesignError("the default building breaks its rules:\n  " + "\n  ".join(problems))


# ---------------------------------------------------------------------------------------------
# Output


def r3(value: float) -> float:
    """Millimetres, with -0.0 folded into 0.0 so reruns print the same text."""
    return round(value, 3) + 0.0


def waypoint_number(waypoint_id: str) -> int:
    return int(waypoint_id[1:])


def description(building: Building) -> str:
    w = building.ids

    def chain(*names: str) -> str:
        return "-".join(w[n] for n in names)

    visited = sorted((r for r in ROOMS if r.waypoint is not None and r.via is not None),
                     key=lambda r: waypoint_number(w[str(r.waypoint)]))
    rooms = ", ".join(f"{room.name} {w[str(room.waypoint)]} (door {w[str(room.via)]})" for room in visited)
    dark = "; ".join(chain(*c) for c in DARK_CORRIDORS)
    return (
        "CoAdapt default building: a 68 m x 40 m hospital floor designed for this project (not the CP3 "
        "map). 2 m wide corridors: south (y=6 m, " + chain(*CORRIDORS["south"]) + "), middle (y=20 m, "
        + chain(*CORRIDORS["middle"]) + ") and north (y=34 m, " + chain(*CORRIDORS["north"]) + ") run "
        "west-east, joined by the west (x=6 m, " + chain(*CORRIDORS["west"]) + "), centre (x=26 m, "
        + chain(*CORRIDORS["centre"]) + "), east (x=46 m, " + chain(*CORRIDORS["east"]) + ") and far-east "
        "(x=62 m, " + chain(*CORRIDORS["far_east"]) + ") corridors. Rooms the robot visits: " + rooms + ". "
        "Dark by default (their ceiling lights are off; switching them on lights the corridor): " + dark
        + "; the last is the only way into the laboratory. Low 0.4 m boxes (the kinect sees them, the lidar does not): "
        + chain("kitchen_door", "south_east") + " (3, on the short lobby-pharmacy route), "
        + chain("south_centre", "middle_centre") + " (1), " + chain("middle_east", "middle_far_east")
        + " (2), " + chain("north_centre", "ward_b_door") + " (2). Generated by scripts/make_default_map.py; "
        "edit that script, not this file."
    )


def build_map() -> dict[str, object]:
    building = design()
    plan = FloorPlan(building)
    walls = walls_of(plan)
    lights = lights_of(building)
    boxes = boxes_of(building)
    check(building, walls, lights, boxes)
    w = building.ids
    pos = building.positions
    return {
        "_description": description(building),
        "format": "coadapt-map",
        "version": 1,
        "name": "default-building",
        "light_radius_m": LIGHT_RADIUS_M,
        "light_reach_m": LIGHT_REACH_M,
        "obstacle_radius_m": OBSTACLE_RADIUS_M,
        "waypoints": [{"id": w[name], "x": r3(x), "y": r3(y)} for name, (x, y) in pos.items()],
        "edges": [{"from": w[a], "to": w[b]} for a, b in building.edges],
        "lights": [
            {"id": f"light{n}", "x": r3(x), "y": r3(y), "on": on}
            for n, ((x, y), on) in enumerate(lights, start=1)
        ],
        "obstacles": [
            {"id": f"box{n}", "x": r3(x), "y": r3(y), "size_m": BOX_SIZE_M}
            for n, (x, y) in enumerate(boxes, start=1)
        ],
        "markers": [
            {"id": n, "x": r3(x), "y": r3(y), "yaw_rad": r3(yaw)}
            for n, ((x, y), yaw) in enumerate(markers_of(plan))
        ],
        "walls": [{"x1": r3(a[0]), "y1": r3(a[1]), "x2": r3(b[0]), "y2": r3(b[1])} for a, b in walls],
    }


STATISTIC_KEYS = ("from", "to", "configuration", "time_mean_s", "time_stdev_s", "success_rate", "hit_rate")


def calibrated_statistics(path: Path, data: dict[str, object]) -> list[dict[str, object]]:
    """The `statistics` of the calibrated map at `path`, sorted, each on an edge of `data`."""
    try:
        rows = json.loads(path.read_text(encoding="utf-8")).get("statistics", [])
    except (OSError, ValueError, AttributeError) as exc:
        raise DesignError(f"{path}: cannot read its statistics ({exc})") from None
    edges = {frozenset((e["from"], e["to"])) for e in data["edges"]}  # type: ignore[attr-defined]
    kept = []
    for row in rows:
        if not isinstance(row, dict) or any(k not in row for k in STATISTIC_KEYS):
            raise DesignError(f"{path}: a statistic lacks one of {', '.join(STATISTIC_KEYS)}: {str(row)[:120]}")
        if frozenset((row["from"], row["to"])) not in edges:
            raise DesignError(f"{path}: statistics for {row['from']}-{row['to']}, which the design no longer has: "
                              "calibrate again")
        kept.append({k: row[k] for k in STATISTIC_KEYS})
    return sorted(kept, key=lambda r: (str(r["from"]), str(r["to"]), str(r["configuration"])))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Write the CoAdapt default building map (coadapt-map v1).")
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT,
                        help="where to write the map (default: config/maps/default_building.json)")
    parser.add_argument("--statistics", default=str(DEFAULT_OUTPUT), metavar="FILE|none",
                        help="calibrated map whose statistics to carry over (default: the shipped map; "
                             "none: write the map without statistics)")
    args = parser.parse_args(argv)
    try:
        data = build_map()
        if args.statistics != "none":
            statistics = calibrated_statistics(Path(args.statistics), data)
            if statistics:
                data["statistics"] = statistics
    except DesignError as exc:
        print(f"make_default_map: {exc}", file=sys.stderr)
        return 1
    # Whole or not at all: the shipped map holds the only copy of its calibrated statistics.
    partial = args.output.with_name(f".{args.output.name}.partial")
    try:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        with partial.open("w", encoding="utf-8", newline="\n") as out:
            out.write(json.dumps(data, indent=1) + "\n")
        partial.replace(args.output)
    except OSError as exc:
        partial.unlink(missing_ok=True)
        print(f"make_default_map: --output {args.output}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
