"""`coadapt evaluate planner`: the paper's planner sweep (§4.1.2, Figure 5 and Table 3) with
the planner alone, on a process pool or a Dask cluster, resumable, with a progress bar."""

from __future__ import annotations

import argparse
import datetime
import os
import re
import sys
import time
from pathlib import Path

from adaptation_manager.errors import InvalidInputError

MAX_JOBS = 256
MAX_MISSIONS = 1_000_000
CLUSTER = re.compile(r"tcp://(?P<host>[A-Za-z0-9.\-]+|\[[0-9A-Fa-f:]+\]):(?P<port>[0-9]{1,5})")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--map", type=Path, help="map file (project or CP3 format); default: the shipped building")
    parser.add_argument("--missions", default="100", metavar="N|all",
                        help="missions with different shortest paths, seeded (default 100), or all of them")
    parser.add_argument("--jobs", default=None, metavar="J", help="worker processes (default: the core count)")
    parser.add_argument("--cluster", default=None, metavar="tcp://HOST:PORT",
                        help="run on this Dask scheduler instead of a process pool")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="result folder (default ./coadapt-sweep-<time>)")
    parser.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    parser.add_argument("--seed", default="1", metavar="S", help="mission choice and strike points (default 1)")
    parser.add_argument("--configs", nargs="+", default=None, metavar="C",
                        help="start configurations (default: every legal one)")
    parser.add_argument("--monolithic", default="50", metavar="N",
                        help="re-plans sampled for the monolithic optimality gap (default 50, 0 to skip)")
    parser.add_argument("--monolithic-budget", default="15", metavar="S",
                        help="seconds each monolithic plan may take (default 15)")


def _integer(text: str, option: str, low: int, high: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise InvalidInputError(f"{option}: not an integer: {text[:80]!r}") from None
    if not low <= value <= high:
        raise InvalidInputError(f"{option}: must be between {low} and {high}, got {value}")
    return value


def _seconds(text: str, option: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InvalidInputError(f"{option}: not a number: {text[:80]!r}") from None
    if not (value > 0 and value < float("inf")):
        raise InvalidInputError(f"{option}: must be a positive number of seconds, got {text[:80]!r}")
    return value


def cluster_address(text: str) -> str:
    """tcp://HOST:PORT with a port in 1..65535 (the scheduler's address as Dask prints it)."""
    found = CLUSTER.fullmatch(text)
    if found is None or not 1 <= int(found["port"]) <= 65535:
        raise InvalidInputError(f"--cluster: expected tcp://HOST:PORT, got {text[:80]!r}")
    return text


def run_evaluate(args: argparse.Namespace) -> int:
    """Check every option and the output folder, then sweep, then write the tables."""
    # imported here: the parser is built for every command, and `coadapt plan` starts cold
    from adaptation_manager.knowledge.architecture import load_style
    from adaptation_manager.planning.budget import start_worker_server
    from adaptation_manager.planning.configuration_synthesis import synthesize
    from adaptation_manager.planning.planner import Planner
    from evaluation.planner_sweep import sweep
    from evaluation.planner_sweep.aggregate import overall
    from evaluation.planner_sweep.executors import ClusterError, MapText, check_cluster
    from evaluation.planner_sweep.missions import MissionChoiceError
    from evaluation.planner_sweep.results import RUNS_FILE, ResumeError, load_rows
    from evaluation.planner_sweep.space import PERTURBATIONS, PREFERENCES, SWEEP_MODES
    from evaluation.progress_bar import ProgressBar
    from world_description import load_map
    from world_description.output_files import check_output_dir
    from world_description.resources import default_map_path

    missions = None if args.missions == "all" else _integer(args.missions, "--missions", 1, MAX_MISSIONS)
    jobs = _integer(args.jobs, "--jobs", 1, MAX_JOBS) if args.jobs is not None else (os.cpu_count() or 1)
    seed = _integer(args.seed, "--seed", 0, 2**32 - 1)
    monolithic = _integer(args.monolithic, "--monolithic", 0, MAX_MISSIONS)
    budget = _seconds(args.monolithic_budget, "--monolithic-budget")
    cluster = cluster_address(args.cluster) if args.cluster is not None else None
    out = args.out or Path(f"coadapt-sweep-{datetime.datetime.now():%Y%m%d-%H%M%S}")
    check_output_dir(out, "--out")
    if not args.resume and out.is_dir() and any(out.iterdir()):
        raise InvalidInputError(f"--out: {out} is not empty (give --resume to continue the sweep in it, "
                                "or name a new folder)")
    map_path = args.map or default_map_path()
    style = load_style()
    legal = [c.id for c in synthesize(style)]
    world = load_map(map_path, configurations=legal)
    for config in args.configs or ():
        if config not in legal:
            raise InvalidInputError(f"--configs: unknown configuration {config[:80]!r} (known: {', '.join(legal)})")
    configurations = tuple(dict.fromkeys(args.configs)) if args.configs else tuple(legal)
    if monolithic:
        start_worker_server()  # from the main thread, before any pool: the whole-map model's workers
    planner = Planner(world, style=style)
    spec = sweep.SweepSpec(MapText(map_path.read_text(encoding="utf-8"), map_path.name), missions, configurations,
                           seed, jobs, cluster, monolithic, budget)
    try:
        chosen = sweep.missions_of(planner, spec)
        if cluster is not None:
            check_cluster(cluster)
        done_rows = sweep.start(out, spec, args.resume)
    except (MissionChoiceError, ResumeError, ClusterError) as exc:
        raise InvalidInputError(str(exc)) from None
    tasks = sweep.sweep_tasks(chosen, spec)
    total = sweep.total_runs(len(chosen), spec)
    done = {r["key"] for r in done_rows}
    where = f"Dask scheduler {cluster}" if cluster else f"{jobs} worker process{'es' if jobs > 1 else ''}"
    _say(f"planner sweep on {world.name}: {len(chosen)} missions x {len(configurations)} start configurations x "
         f"{len(PREFERENCES)} preferences x {len(PERTURBATIONS)} perturbations x {len(SWEEP_MODES)} modes = "
         f"{total} runs ({len(done)} already in {out}), {where}")
    started = time.monotonic()
    progress = ProgressBar(total, len(done), label="coadapt evaluate planner", unit="runs")
    written = sweep.run(out, spec, tasks, done, progress.advance)
    progress.close()
    elapsed = time.monotonic() - started
    rows = load_rows(out / RUNS_FILE)
    title = f"{world.name}, {len(chosen)} missions, seed {seed}"
    cells = sweep.write_tables(out, rows, title)
    gap_runs = []
    if monolithic:
        _say(f"monolithic optimality gap: {monolithic} sampled re-plans, budget {budget:g} s each")
        gap_progress = ProgressBar(min(monolithic, len(rows)), 0, label="monolithic gap", unit="re-plans")
        gap_runs = sweep.write_gap(out, planner, rows, spec, title, gap_progress.advance)
        gap_progress.close()
    summary = overall(cells)
    errors = sum(r["status"] == "error" for r in rows)
    print(f"{len(rows)} runs in {out / RUNS_FILE} ({written} this time, {elapsed:.0f} s, "
          f"{written / elapsed if elapsed > 0 else 0:.1f} runs/s); {errors} planner errors")
    print(f"pairs {summary.pairs}: final configuration differs in {summary.differs_pct:.1f}% of those with both "
          f"plans, mean utility difference (co-adaptation - arch-only) {summary.utility_difference_mean:+.4f}, "
          f"arch-only found no plan in {summary.arch_only_no_solution_pct:.1f}%")
    if gap_runs:
        gaps = [g.gap for g in gap_runs if g.status == "ok"]
        worst = f", largest {max(gaps):+.2e}" if gaps else ""
        print(f"monolithic gap on {len(gap_runs)} re-plans: {len(gaps)} planned{worst} (monolithic_gap.md)")
    print(f"tables: {out}/figure5.csv figure5.md figure5.png table3.csv table3.md")
    return 0


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)
