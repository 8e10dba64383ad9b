"""`coadapt traverse`: drive the simulated robot (no ROS) along an edge or a path in one
configuration, several seeded trials, and summarise what happened."""

from __future__ import annotations

import json
import math
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.knowledge.architecture import Configuration, find_configuration, load_style
from adaptation_manager.knowledge.environment import EnvironmentModel, load_derived_model
from adaptation_manager.knowledge.power import load_power_model
from adaptation_manager.planning.configuration_synthesis import synthesize
from adaptation_manager.planning.paths import k_shortest_paths
from evaluation.calibration.statistics_entry import TrialOutcome, statistics_entry
from robot_sim.mission import TraversalResult, lights_on_edges, path_length, traverse
from world_description import WorldMap
from world_description.output_files import check_output_file

MAX_TRIALS = 1000  # one trial simulates minutes of robot time in about a second
MAX_SEED = 2**32 - 1


@dataclass(frozen=True)
class TraverseRequest:
    source: str
    target: str
    configuration: str
    trials: int = 10
    seed: int = 0
    dark: tuple[tuple[str, str], ...] = ()
    lights_off: tuple[str, ...] = ()
    battery_mwh: float | None = None
    render: Path | None = None
    export_statistics: Path | None = None  # checked here; written by the caller from statistics_row


def resolve(world: WorldMap, request: TraverseRequest) -> tuple[list[str], Configuration, set[str]]:
    """Check the request against the map and the style, and its output paths, before any
    simulation; the path, configuration and dark lights."""
    style = load_style()
    configuration = find_configuration(synthesize(style), request.configuration, "config")
    if not 1 <= request.trials <= MAX_TRIALS:
        raise InvalidInputError(f"trials: must be at least 1 and at most {MAX_TRIALS}, got {request.trials}")
    if not 0 <= request.seed <= MAX_SEED:
        raise InvalidInputError(f"seed: must be between 0 and {MAX_SEED}, got {request.seed}")
    env = EnvironmentModel(world, style, load_derived_model())
    env.check_waypoint(request.source, "from")
    env.check_waypoint(request.target, "to")
    if request.source == request.target:
        raise InvalidInputError(f"to: the robot is already at {request.target!r}")
    paths = k_shortest_paths(env.graph, request.source, request.target, 1)
    if not paths:
        raise InvalidInputError(f"to: {request.target!r} is unreachable from {request.source!r}")
    for a, b in request.dark:
        env.edge(a, b, "dark")
    env.check_lights(request.lights_off)
    if request.battery_mwh is not None:
        capacity = load_power_model().battery_capacity_mwh
        if not (math.isfinite(request.battery_mwh) and 0 <= request.battery_mwh <= capacity):
            raise InvalidInputError(f"battery: must be between 0 and {capacity:g} mWh, got {request.battery_mwh:g}")
    if request.export_statistics is not None and len(paths[0]) != 2:
        raise InvalidInputError(f"--export-statistics: needs a single edge, got the path {' '.join(paths[0])}")
    if request.render is not None:
        check_output_file(request.render, "--render", ".png")
    if request.export_statistics is not None:
        check_output_file(request.export_statistics, "--export-statistics")
    lights = lights_on_edges(world, request.dark) | set(request.lights_off)
    return paths[0], configuration, lights


def run_trials(world: WorldMap, request: TraverseRequest) -> dict[str, Any]:
    path, configuration, lights = resolve(world, request)
    results = [
        traverse(world, path, configuration.components, configuration.speed_mps, request.seed + i,
                 lights_off=lights, battery_mwh=request.battery_mwh)
        for i in range(request.trials)
    ]
    if request.render is not None:
        from robot_sim.mission import start_pose
        from robot_sim.rendering import render_png
        from robot_sim.simulation import Simulation
        sim = Simulation(world, start_pose(world, path))
        for light in lights:
            sim.switch_light(light, False)
        render_png(sim.world, request.render, [r.trajectory for r in results],
                   [c for r in results for c in r.collisions],
                   title=f"{configuration.id}: {' -> '.join(path)} ({request.trials} trials)", label="--render")
    return summarise(world, path, configuration, sorted(lights), results)


def summarise(world: WorldMap, path: list[str], configuration: Configuration, lights: list[str],
              results: list[TraversalResult]) -> dict[str, Any]:
    succeeded = [r for r in results if r.succeeded]
    return {
        "map": world.name,
        "path": path,
        "distance_m": round(path_length(world, path), 3),
        "configuration": configuration.id,
        "components": sorted(configuration.components),
        "speed_mps": configuration.speed_mps,
        "lights_off": lights,
        "trials": [
            {
                "seed": r.seed,
                "outcome": r.outcome,
                "time_s": round(r.time_s, 3),
                "energy_mwh": round(r.energy_mwh, 3),
                "collisions": len(r.collisions),
                "harmful_collisions": r.harmful_collisions,
                "max_impact_mps": round(max((c.speed_mps for c in r.collisions), default=0.0), 3),
                "final_pose": [round(r.final_pose.x, 3), round(r.final_pose.y, 3), round(r.final_pose.theta, 3)],
            }
            for r in results
        ],
        "summary": {
            "trials": len(results),
            "success_rate": len(succeeded) / len(results),
            "collision_rate": sum(r.harmful_collisions > 0 for r in results) / len(results),
            "mean_time_s": round(statistics.fmean(r.time_s for r in succeeded), 3) if succeeded else None,
            "mean_energy_mwh": round(statistics.fmean(r.energy_mwh for r in results), 3),
        },
    }


def describe(report: dict[str, Any]) -> str:
    s = report["summary"]
    lines = [
        f"traverse {' -> '.join(report['path'])} ({report['distance_m']:.1f} m) on {report['map']} "
        f"in {report['configuration']}" + (f", lights off: {', '.join(report['lights_off'])}"
                                           if report["lights_off"] else ""),
    ]
    for t in report["trials"]:
        lines.append(f"  seed {t['seed']:>3}: {t['outcome']:<8} {t['time_s']:7.1f} s  {t['energy_mwh']:7.1f} mWh  "
                     f"harmful collisions {t['harmful_collisions']} (max impact {t['max_impact_mps']:.2f} m/s)")
    mean_time = f"{s['mean_time_s']:.1f} s" if s["mean_time_s"] is not None else "-"
    lines.append(f"success rate {s['success_rate']:.2f}, collision rate {s['collision_rate']:.2f}, "
                 f"mean time {mean_time}, mean energy {s['mean_energy_mwh']:.1f} mWh")
    return "\n".join(lines)


def statistics_row(report: dict[str, Any]) -> dict[str, Any]:
    """The traversal as a `statistics` entry of the project's map format (one edge only), so
    that simulated ground truth can stand in for the derived statistics of a map."""
    path = report["path"]
    if len(path) != 2:
        raise InvalidInputError(f"--export-statistics: needs a single edge, got the path {' '.join(path)}")
    trials = report["trials"]
    if not any(t["outcome"] == "success" for t in trials):
        raise InvalidInputError("--export-statistics: no trial succeeded, so there is no time to report")
    return statistics_entry(path[0], path[1], report["configuration"],
                            [TrialOutcome(t["outcome"] == "success", t["time_s"], t["harmful_collisions"] > 0)
                             for t in trials])


def print_report(report: dict[str, Any], as_json: bool) -> None:
    print(json.dumps(report, indent=1) if as_json else describe(report))
