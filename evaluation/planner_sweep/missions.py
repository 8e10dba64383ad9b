"""Which missions a sweep runs: seeded, and "missions that give different paths" (§4.1.2)."""

from __future__ import annotations

import itertools
import random
from dataclasses import dataclass

from adaptation_manager.planning.paths import RoadMap, has_path, k_shortest_paths


@dataclass(frozen=True)
class Mission:
    """A start, a target, and the shortest path between them (by distance)."""

    start: str
    target: str
    shortest_path: tuple[str, ...]

    @property
    def name(self) -> str:
        return f"{self.start}->{self.target}"


class MissionChoiceError(ValueError):
    """More missions asked than the map has distinct paths for; the message says how many."""


def all_missions(graph: RoadMap) -> list[Mission]:
    """Every ordered pair of distinct waypoints with a path between them (the full space), in
    a fixed order: waypoints as the map lists them, targets likewise."""
    waypoints = list(graph)
    found = []
    for start, target in itertools.permutations(waypoints, 2):
        if has_path(graph, start, target):
            found.append(Mission(start, target, tuple(k_shortest_paths(graph, start, target, 1)[0])))
    return found


def choose_missions(graph: RoadMap, count: int, seed: int) -> list[Mission]:
    """`count` missions whose shortest paths all differ: drawn in a seeded order from every
    ordered pair, a mission is kept unless its path, read either way, lies within one already
    kept or contains one (a reversed or nested path asks the planner nothing new). The same
    seed gives the same missions in the same order."""
    pool = all_missions(graph)
    random.Random(seed).shuffle(pool)
    kept: list[Mission] = []
    kept_edges: list[tuple[tuple[str, str], ...]] = []
    for mission in pool:
        edges = _edges(mission.shortest_path)
        if any(_nested(edges, other) for other in kept_edges):
            continue
        kept.append(mission)
        kept_edges.append(edges)
        if len(kept) == count:
            return kept
    raise MissionChoiceError(
        f"--missions: the map has only {len(kept)} missions whose shortest paths differ, asked for {count}")


def _edges(path: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    return tuple(itertools.pairwise(path))


def _nested(a: tuple[tuple[str, str], ...], b: tuple[tuple[str, str], ...]) -> bool:
    """Whether one path lies within the other, in either direction."""
    short, long = (a, b) if len(a) <= len(b) else (b, a)
    backwards = tuple((y, x) for x, y in reversed(short))
    return any(_contiguous(s, long) for s in (short, backwards))


def _contiguous(part: tuple[tuple[str, str], ...], whole: tuple[tuple[str, str], ...]) -> bool:
    n = len(part)
    return any(whole[i:i + n] == part for i in range(len(whole) - n + 1))
