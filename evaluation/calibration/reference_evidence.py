"""What CMU's CP3 statistics say about the effects our simulator does not reproduce (the
figures of docs/simulator-fidelity.md, recomputed from the map's own tables):

- per edge with boxes near its line, the boxes' offsets from it and each configuration's hit
  rate: the camera configurations are as blind to the boxes as the lidar ones;
- per edge, how much longer the camera took than a laser configuration, and on how many edges
  each configuration's times spread by more than a few seconds;
- given one of our calibrations, the median spread of our times against CMU's, per configuration.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from evaluation.calibration.comparison import CellKey
from world_description.model import EdgeStatistics, WorldMap


@dataclass(frozen=True)
class BoxedEdge:
    a: str
    b: str
    offsets_m: tuple[float, ...]  # each box's distance from the line a-b, along the edge's order
    hit_rates: dict[str, float]  # configuration id -> CMU's hit rate


def boxed_edges(world: WorldMap, configurations: Sequence[str], within_m: float = 1.5) -> list[BoxedEdge]:
    """Edges with a box closer than `within_m` to their line (between its ends), with the
    configurations' hit rates where the map has them."""
    found = []
    for edge in world.edges:
        p, q = world.waypoints[edge.a].position, world.waypoints[edge.b].position
        length = math.hypot(q.x - p.x, q.y - p.y)
        if length == 0.0:
            continue
        ux, uy = (q.x - p.x) / length, (q.y - p.y) / length
        near = []
        for box in world.obstacles:
            dx, dy = box.position.x - p.x, box.position.y - p.y
            along, across = dx * ux + dy * uy, abs(-dx * uy + dy * ux)
            if 0.0 <= along <= length and across < within_m:
                near.append((along, across))
        if near:
            rates = {c: world.statistics[(edge.key, c)].hit_rate for c in configurations
                     if (edge.key, c) in world.statistics}
            found.append(BoxedEdge(edge.a, edge.b, tuple(round(o, 2) for _, o in sorted(near)), rates))
    return found


@dataclass(frozen=True)
class CameraDelay:
    edges: int  # edges both configurations pass (success >= 0.95) with a time
    median_extra_s: float
    mean_extra_s: float
    spread_edges: dict[str, int]  # configuration id -> edges whose time stdev exceeds the threshold


def camera_delay(world: WorldMap, camera: str, laser: str, others: Sequence[str] = (),
                 spread_s: float = 5.0) -> CameraDelay | None:
    """How much longer `camera` took than `laser` on the same edges, and how often the times of
    each of them (and `others`) spread by more than `spread_s`."""
    extra: list[float] = []
    spread = {c: 0 for c in (camera, laser, *others)}
    for edge in world.edges:
        cam, las = world.statistics.get((edge.key, camera)), world.statistics.get((edge.key, laser))
        if cam is None or las is None or cam.success_rate < 0.95 or las.success_rate < 0.95:
            continue
        extra.append(cam.time_mean_s - las.time_mean_s)
        for config in spread:
            measured = world.statistics.get((edge.key, config))
            if measured is not None and measured.time_stdev_s > spread_s:
                spread[config] += 1
    if not extra:
        return None
    return CameraDelay(len(extra), statistics.median(extra), statistics.fmean(extra), spread)


def median_spreads(ours: Mapping[CellKey, EdgeStatistics],
                   reference: Mapping[CellKey, EdgeStatistics]) -> dict[str, tuple[float, float]]:
    """Per configuration, the median time stdev over the cells both sides pass (success > 0.9):
    ours and the reference's."""
    pairs: dict[str, tuple[list[float], list[float]]] = {}
    for key, mine in ours.items():
        theirs = reference.get(key)
        if theirs is None or mine.success_rate <= 0.9 or theirs.success_rate <= 0.9:
            continue
        column = pairs.setdefault(key[1], ([], []))
        column[0].append(mine.time_stdev_s)
        column[1].append(theirs.time_stdev_s)
    return {config: (statistics.median(a), statistics.median(b)) for config, (a, b) in sorted(pairs.items())}


def report(world: WorldMap, ours: Mapping[CellKey, EdgeStatistics] | None, speed: str = "35") -> str:
    """The three findings as text tables."""
    shown = [f"amcl-lidar-{speed}", f"mrpt-lidar-{speed}", f"aruco-camera-headlamp-{speed}",
             f"aruco-camera-{speed}", f"amcl-kinect-{speed}"]
    lines = [f"Boxes near an edge's line, and CMU's hit rate at 0.{speed} m/s:", "",
             "| edge | box offsets (m) | " + " | ".join(shown) + " |",
             "|---|---|" + "---:|" * len(shown)]
    for boxed in boxed_edges(world, shown):
        rates = " | ".join(f"{boxed.hit_rates[c]:.2f}" if c in boxed.hit_rates else "–" for c in shown)
        lines.append(f"| {boxed.a}–{boxed.b} | {', '.join(f'{o:.2f}' for o in boxed.offsets_m)} | {rates} |")
    delay = camera_delay(world, f"aruco-camera-{speed}", f"amcl-lidar-{speed}", (f"aruco-camera-headlamp-{speed}",))
    if delay is not None:
        lines += ["", f"The camera against amcl-lidar on the {delay.edges} edges both pass: "
                  f"median {delay.median_extra_s:+.1f} s, mean {delay.mean_extra_s:+.1f} s longer; "
                  "edges whose times spread by more than 5 s: "
                  + ", ".join(f"{c} {n}" for c, n in delay.spread_edges.items())]
    if ours is not None:
        lines += ["", "Median time spread per cell, ours against CMU's (cells both pass):", "",
                  "| configuration | ours (s) | CMU (s) |", "|---|---:|---:|"]
        lines += [f"| {c} | {a:.2f} | {b:.2f} |" for c, (a, b) in median_spreads(ours, world.statistics).items()]
    return "\n".join(lines) + "\n"
