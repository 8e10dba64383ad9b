"""`coadapt calibrate`: learn the map's edge statistics from our own simulator (every edge in
every configuration, N seeded trials each, on a process pool, resumable), write them as a map
the planner plans on, and, for a map that carries measured statistics (CP3's, CMU's), compare
ours with them in a markdown page and a scatter PNG. Imported only when the command runs; its
options are `coadapt/calibrate_options.py`, which the parser of every command loads."""

from __future__ import annotations

import argparse
import hashlib
import time
from dataclasses import dataclass
from pathlib import Path

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.knowledge.architecture import Configuration, find_configuration, load_style
from adaptation_manager.planning.configuration_synthesis import synthesize
from evaluation.calibration.campaign import Cell, CellJob, CellResult, run_campaign
from evaluation.calibration.comparison import Comparison, Measured, compare
from evaluation.calibration.map_output import PROJECT_FORMAT, calibrated_map, map_bytes
from evaluation.calibration.progress_file import (
    make_header,
    open_progress,
    progress_path,
    refuse_unfinished,
    simulator_fingerprint,
)
from evaluation.calibration.report import markdown, scatter_png
from evaluation.machine import cpu_model
from evaluation.progress_bar import ProgressBar
from world_description import MapError, WorldMap, load_map
from world_description.input_files import MAX_MAP_BYTES, read_json
from world_description.loader import files_read_for
from world_description.output_files import check_output_dir, check_output_file, write_atomically
from world_description.resources import default_map_path, shared_cp3_dir

MAX_TRIALS = 1000
MAX_SEED = 2**32 - 1
MAX_JOBS = 256
COST_TRIALS, COST_JOBS = 10, 2  # the full calibration whose cost the summary estimates
CHECKOUT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Calibration:
    """The checked request: what to measure and where everything goes."""

    map_path: Path
    world: WorldMap
    raw: object
    is_cp3: bool
    configurations: list[Configuration]
    cells: list[Cell]
    report_dir: Path | None


def _map_digest(map_path: Path) -> str:
    """The map's digest for the progress file; a CP3 map's also covers the light state read
    beside it (a cell measured with other lights off must not be resumed into this run)."""
    files = files_read_for(map_path)
    if len(files) == 1:
        return hashlib.sha256(map_path.read_bytes()).hexdigest()  # as before: old progress files resume
    digest = hashlib.sha256()
    for path in files:
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def run_calibrate(args: argparse.Namespace) -> int:
    calib = _check(args)
    header = make_header(_map_digest(calib.map_path), args.trials, args.seed, simulator_fingerprint())
    writer, finished = open_progress(progress_path(args.out), header, args.resume)
    by_id = {c.id: c for c in calib.configurations}
    todo = [CellJob(cell, by_id[cell.configuration].components, by_id[cell.configuration].speed_mps,
                    args.trials, args.seed) for cell in calib.cells if cell not in finished]
    results = {cell: finished[cell] for cell in calib.cells if cell in finished}
    bar = ProgressBar(len(calib.cells), len(results), label="coadapt calibrate")
    started = time.monotonic()
    measured_now: list[CellResult] = []

    def finished_cell(result: CellResult) -> None:
        writer.append(result)
        results[result.cell] = result
        measured_now.append(result)
        bar.advance()

    try:
        bar.tick(force=True)
        run_campaign(calib.world, todo, args.jobs, finished_cell, bar.tick)
    finally:
        bar.close()
        writer.close()
    wall_s = time.monotonic() - started
    ordered = [results[cell] for cell in calib.cells]
    output = map_bytes(calibrated_map(calib.raw, calib.world, [r.entry() for r in ordered]))
    comparison, pages = _report(calib, args, ordered) if calib.report_dir is not None else (None, {})
    write_atomically(args.out, output, "--out")
    for path, data in pages.items():
        write_atomically(path, data, "--report")
    writer.remove()
    print("\n".join(_summary(calib, args, ordered, measured_now, wall_s, comparison)), flush=True)
    return 0


def _check(args: argparse.Namespace) -> Calibration:
    """Every input and output checked before any simulation."""
    style = load_style()
    configurations = synthesize(style)
    map_path = args.map if args.map is not None else default_map_path()
    world = load_map(map_path, configurations=[c.id for c in configurations])
    raw = read_json(map_path, "map file", MAX_MAP_BYTES, MapError, subject="")
    if not 1 <= args.trials <= MAX_TRIALS:
        raise InvalidInputError(f"--trials: must be at least 1 and at most {MAX_TRIALS}, got {args.trials}")
    if not 0 <= args.seed <= MAX_SEED:
        raise InvalidInputError(f"--seed: must be between 0 and {MAX_SEED}, got {args.seed}")
    if not 1 <= args.jobs <= MAX_JOBS:
        raise InvalidInputError(f"--jobs: must be at least 1 and at most {MAX_JOBS}, got {args.jobs}")
    chosen = ([find_configuration(configurations, c, "--configs") for c in dict.fromkeys(args.configs)]
              if args.configs else configurations)
    edges = [_edge(world, text) for text in dict.fromkeys(args.edges)] if args.edges else \
        [(e.a, e.b) for e in world.edges]
    cells = [Cell(a, b, c.id) for a, b in dict.fromkeys(edges) for c in chosen]
    check_output_file(args.out, "--out")
    check_output_file(progress_path(args.out), "--out")
    is_cp3 = not (isinstance(raw, dict) and raw.get("format") == PROJECT_FORMAT)
    report_dir = _report_dir(args, world, is_cp3)
    if report_dir is not None:
        check_output_dir(report_dir, "--report")
    if not args.resume:
        refuse_unfinished(progress_path(args.out))
    return Calibration(Path(map_path), world, raw, is_cp3, configurations, cells, report_dir)


def _edge(world: WorldMap, text: str) -> tuple[str, str]:
    """An `A-B` option value as the map's edge (waypoint ids may hold '-' themselves)."""
    for i, char in enumerate(text):
        if char == "-" and text[:i] in world.waypoints and text[i + 1:] in world.waypoints:
            try:
                edge = world.edge(text[:i], text[i + 1:])
            except KeyError:
                continue
            return edge.a, edge.b
    raise InvalidInputError(f"--edges: no edge {text[:80]!r} on map {world.name} (give A-B, two waypoints "
                            "an edge joins)")


def _report_dir(args: argparse.Namespace, world: WorldMap, is_cp3: bool) -> Path | None:
    if args.no_report:
        return None
    if args.report is not None:
        if not world.statistics:
            raise InvalidInputError(f"--report: map {world.name} has no statistics to compare with")
        return Path(args.report)
    docs = CHECKOUT / "docs"
    if is_cp3 and world.statistics and shared_cp3_dir().is_dir() and (CHECKOUT / "pyproject.toml").is_file():
        return docs
    return None


def _measured(results: list[CellResult]) -> dict[tuple[frozenset[str], str], Measured]:
    return {(frozenset((r.cell.a, r.cell.b)), r.cell.configuration):
            Measured(r.success_rate, r.hit_rate, r.fail_or_hit_rate, r.time_mean_s) for r in results}


def _report(calib: Calibration, args: argparse.Namespace,
            results: list[CellResult]) -> tuple[Comparison, dict[Path, bytes]]:
    """The comparison, and the markdown page and PNG to write (rendered before anything is written)."""
    assert calib.report_dir is not None
    slow = {c.id for c in calib.configurations if abs(c.speed_mps - 0.35) < 1e-9}
    comparison = compare(_measured(results), calib.world.statistics, slow)
    reference = "CMU's Gazebo statistics in the CP3 map" if calib.is_cp3 else "the map's own statistics"
    title = f"Calibration of the simulator on {calib.world.name} against {reference}"
    selection = (f" --configs {' '.join(args.configs)}" if args.configs else "") + \
        (f" --edges {' '.join(args.edges)}" if args.edges else "")
    preamble = [
        f"Written by `coadapt calibrate --map {_shown(calib.map_path)} --trials {args.trials} --seed {args.seed}"
        f"{selection}` ({len(results)} cells, {sum(len(r.trials) for r in results)} traversals of the pymunk "
        f"simulator, each cell's trials alternating directions). Ours: the share of trials that arrived, "
        f"that had a harmful collision, and the mean time of those that arrived. Reference: {reference}.",
    ]
    name = f"calibration-{calib.world.name}"
    return comparison, {calib.report_dir / f"{name}.md": markdown(comparison, title, preamble).encode(),
                        calib.report_dir / f"{name}.png": scatter_png(comparison, title)}


def _shown(path: Path) -> str:
    """A path for a page others read: as given when relative, else its name (no machine's folders)."""
    return str(path) if not path.is_absolute() else path.name


def _summary(calib: Calibration, args: argparse.Namespace, results: list[CellResult],
             measured_now: list[CellResult], wall_s: float, comparison: Comparison | None) -> list[str]:
    traversals = sum(len(r.trials) for r in results)
    edges = len({(c.a, c.b) for c in calib.cells})
    configs = len({c.configuration for c in calib.cells})
    resumed = len(results) - len(measured_now)
    lines = [f"coadapt calibrate: {len(results)} cells ({edges} edges x {configs} configurations, {args.trials} "
             f"trials each: {traversals} traversals) of map {calib.world.name} -> {args.out}"
             + (f" ({resumed} resumed)" if resumed else "")]
    if measured_now:
        lines += _cost(calib, args, measured_now, wall_s)
    if comparison is not None:
        assert calib.report_dir is not None
        page = calib.report_dir / f"calibration-{calib.world.name}.md"
        lines.append(f"comparison with the map's statistics: {page} and .png; over all cells mean |Δ success| "
                     f"{_fmt(comparison.overall.mean_abs_success)}, mean |Δ hit| "
                     f"{_fmt(comparison.overall.mean_abs_hit)}; effect cells ({comparison.overall_effect.cells}): "
                     f"{_fmt(comparison.overall_effect.mean_abs_success)}, "
                     f"{_fmt(comparison.overall_effect.mean_abs_hit)}")
        lines += [f"  {t.verdict}: {t.text}" for t in comparison.targets()]
    return lines


def _cost(calib: Calibration, args: argparse.Namespace, measured: list[CellResult], wall_s: float) -> list[str]:
    """What a traversal cost in this run, and what a full calibration of the shipped building and
    of CP3 would (10 trials, 2 workers): each cell's nominal time (length / speed) scaled by this
    run's simulated-to-nominal and wall-to-simulated ratios."""
    speeds = {c.id: c.speed_mps for c in calib.configurations}
    cell_wall = sum(r.wall_s for r in measured)
    simulated = sum(r.simulated_s for r in measured)
    count = sum(len(r.trials) for r in measured)
    nominal = sum(len(r.trials) * calib.world.edge(r.cell.a, r.cell.b).distance_m / speeds[r.cell.configuration]
                  for r in measured)
    lines = [f"wall time {wall_s:.1f} s at --jobs {args.jobs}; a traversal takes {cell_wall / count:.2f} s of one "
             f"core on average for {simulated / count:.1f} simulated s ({simulated / cell_wall:.1f}x real time) "
             f"on {cpu_model()}"]
    for name, path in _cost_maps():
        try:
            world = load_map(path)
        except (MapError, OSError):
            continue
        full = sum(COST_TRIALS * e.distance_m / c.speed_mps for e in world.edges for c in calib.configurations)
        hours = full * (simulated / nominal) * (cell_wall / simulated) / COST_JOBS / 3600
        lines.append(f"cost estimate, a full calibration of {name} ({len(world.edges)} edges x "
                     f"{len(calib.configurations)} configurations, {COST_TRIALS} trials, --jobs {COST_JOBS}): "
                     f"{hours:.1f} h at this run's speed")
    return lines


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def _cost_maps() -> list[tuple[str, Path]]:
    found = [("the default building", default_map_path())]
    cp3 = shared_cp3_dir() / "cp3_base_cp3.json"
    if cp3.is_file():
        found.append(("the CP3 map", cp3))
    return found
