"""Benchmark the planner against the paper's timings (Camara et al., SEAMS 2020, Table 3).

Random missions on the project's default map and, when the reference data is beside the
checkout, on CP3's map. Co-adaptation is timed stage by stage in one warm planner (as the
planner node holds it: caches per configuration and offline set filled by a first plan),
and as cold `coadapt plan` processes (imports, map loading and every cache empty); the
monolithic whole-map MDP is planned in a fresh process per mission so that its peak memory
is that of the process that built the model. Every report names the CPU model.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import platform
import resource
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import networkx as nx
import numpy as np

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.planning.plan import Plan
from adaptation_manager.planning.planner import Planner, PlanRequest
from evaluation.machine import cpu_model
from world_description import WorldMap, load_map
from world_description.resources import default_map_path, shared_cp3_dir

STAGES = ("configuration_synthesis", "reconfiguration_planning", "path_finding", "task_planning", "total")
PREFERENCES = ("timeliness", "efficiency", "safety")
# Table 3 of the paper (dual-core i7 NUC); configuration synthesis is not reported on its own.
PAPER_S = {"reconfiguration_planning": 5.57, "path_finding": 3.59, "task_planning": 5.94, "total": 15.1}
TARGET_WARM_MEDIAN_S = 0.05  # a warm planner, median over the missions, k = 10
TARGET_COLD_S = 0.25  # a cold `coadapt plan` process on the CP3 map, median, k = 10
TARGET_K = 10
MONOLITHIC_LIMIT_S = 15.0
MONOLITHIC_LIMIT_MB = 2048.0
LOW_BATTERY_MWH = 3000.0  # low enough that the battery binds and becomes a state variable
CP3_MAP_FILE = "cp3_base_cp3.json"
GAP_TOLERANCE = 1e-6


@dataclass
class StageStats:
    median_ms: float
    p95_ms: float


@dataclass
class MapReport:
    map: str
    file: str
    waypoints: int
    connected_waypoints: int
    missions: int
    ok: int = 0
    no_solution: int = 0
    errors: list[str] = field(default_factory=list)
    stages: dict[str, StageStats] = field(default_factory=dict)
    speedup_vs_paper: dict[str, float] = field(default_factory=dict)  # paper's stage time / our median
    total_fraction_of_paper: float = 0.0  # our median total / the paper's 15.1 s
    warm_ratio: float = 0.0  # median total / TARGET_WARM_MEDIAN_S (<= 1 meets the target)
    target_pass: bool = False


@dataclass
class ColdReport:
    """Whole `coadapt plan` processes, one per mission, timed from start to exit."""

    map: str
    runs: int
    median_s: float
    max_s: float
    ratio: float  # median / TARGET_COLD_S
    target_pass: bool
    errors: list[str] = field(default_factory=list)
    # the floor under that median, each the median of as many fresh processes started as
    # bin/coadapt starts `plan` (once, no ROS re-exec): the bare interpreter, the interpreter
    # importing the command line (no map read, no plan), and importing Storm (which the
    # command's helper process does meanwhile, storm_helper)
    startup_s: float = math.inf
    imports_s: float = math.inf
    storm_import_s: float = math.inf


@dataclass
class MonolithicRun:
    start: str
    target: str
    configuration: str
    preference: str
    battery_mwh: float | None
    status: str
    time_s: float
    peak_mb: float
    baseline_mb: float  # peak RSS after imports and planner setup, before plan()
    model_states: int
    utility: float | None
    coadapt_status: str
    coadapt_utility: float | None
    gap: float | None  # utility(monolithic) - utility(coadapt) when both are ok
    concern: str  # the profile's preferred concern, the one objective the MDPs optimise
    concern_gap: float | None  # score of that concern, monolithic - coadapt, when both are ok
    passes: bool
    error: str = ""


@dataclass
class MonolithicReport:
    map: str
    runs: list[MonolithicRun]
    target_pass: bool
    max_time_s: float
    max_peak_mb: float
    gap_count: int
    gap_min: float | None
    gap_median: float | None
    gap_max: float | None
    concern_gap_min: float | None
    concern_gap_median: float | None
    concern_gap_max: float | None


@dataclass
class ChildResult:
    """What the monolithic child sends back: its own wall time and peak memory."""

    status: str
    time_s: float
    maxrss_kib: float
    baseline_kib: float
    model_states: int
    utility: float | None
    concern_score: float | None



def run_benchmark(missions: int, paths: int, seed: int, monolithic: int, as_json: bool, cold: int = 5) -> int:
    """Run the benchmark and print it; 0 unless a plan raised (a missed target only reports)."""
    if missions < 1:
        raise InvalidInputError(f"missions: must be at least 1, got {missions}")
    if paths < 1:
        raise InvalidInputError(f"paths: must be at least 1, got {paths}")
    if monolithic < 0:
        raise InvalidInputError(f"monolithic: must be 0 or more, got {monolithic}")
    if cold < 0:
        raise InvalidInputError(f"cold: must be 0 or more, got {cold}")
    machine = {"cpu_model": cpu_model(), "cpu_count": os.cpu_count(), "platform": platform.platform(),
               "python": platform.python_version()}
    if not as_json:
        print("CoAdapt planner benchmark")
        print(f"machine: {machine['cpu_model']}, {machine['cpu_count']} CPUs, {machine['platform']}, "
              f"Python {machine['python']}")
        print(f"settings: {missions} missions per map, k = {paths} candidate paths, seed {seed}, "
              f"{cold} cold processes, "
              f"{monolithic} monolithic missions (+{monolithic} with {LOW_BATTERY_MWH:g} mWh)")
        print("paper (Camara et al. SEAMS 2020, Table 3, dual-core i7 NUC): "
              + ", ".join(f"{k} {v:g} s" for k, v in PAPER_S.items()))
        print(flush=True)
    skipped: list[str] = []
    maps = [default_map_path()]
    cp3 = shared_cp3_dir() / CP3_MAP_FILE
    if cp3.is_file():
        maps.append(cp3)
    else:
        skipped.append(f"CP3 reference data not found ({CP3_MAP_FILE} beside the checkout), skipping")
        _note(skipped[-1], as_json)
    reports = []
    for path in maps:
        report = _bench_map(path, missions, paths, seed)
        reports.append(report)
        if not as_json:
            _print_map(report, paths, str(machine["cpu_model"]))
    cold_report: ColdReport | None = None
    if cold > 0:
        cold_map = cp3 if cp3.is_file() else default_map_path()
        cold_report = _bench_cold(cold_map, cold, paths, seed)
        if not as_json:
            _print_cold(cold_report, paths, str(machine["cpu_model"]))
    mono: MonolithicReport | None = None
    if monolithic > 0:
        if cp3.is_file():
            mono = _bench_monolithic(cp3, monolithic, paths, seed)
            if not as_json:
                _print_monolithic(mono)
        else:
            skipped.append("CP3 reference data not found, skipping the monolithic benchmark")
            _note(skipped[-1], as_json)
    errors = sum(len(r.errors) for r in reports) + (sum(bool(r.error) for r in mono.runs) if mono else 0)
    errors += len(cold_report.errors) if cold_report else 0
    if as_json:
        result = {
            "machine": machine,
            "settings": {"missions": missions, "paths": paths, "seed": seed, "monolithic": monolithic,
                         "cold": cold, "low_battery_mwh": LOW_BATTERY_MWH},
            "paper_s": PAPER_S,
            "targets": {"warm_median_total_s": TARGET_WARM_MEDIAN_S, "cold_median_s": TARGET_COLD_S,
                        "k": TARGET_K, "monolithic_s": MONOLITHIC_LIMIT_S, "monolithic_mb": MONOLITHIC_LIMIT_MB},
            "maps": [asdict(r) for r in reports],
            "cold": asdict(cold_report) if cold_report else None,
            "monolithic": asdict(mono) if mono else None,
            "skipped": skipped,
            "errors": errors,
        }
        print(json.dumps(result, indent=1))
    else:
        print(f"{errors} planner errors" if errors else "no planner errors")
    return 1 if errors else 0


def _note(message: str, as_json: bool) -> None:
    """Keep stdout one JSON object in JSON mode; the note still reaches the user."""
    print(message, file=sys.stderr if as_json else sys.stdout, flush=True)


def connected_waypoints(planner: Planner, world: WorldMap) -> list[str]:
    """Waypoints of the largest connected part of the map: isolated ones (CP3's l41) cannot be
    a start or a target, the planner rejects them as unreachable."""
    anywhere = next(iter(world.waypoints))
    graph = planner.environment(PlanRequest(start=anywhere, target=anywhere)).graph
    largest = max(nx.connected_components(graph), key=len)
    return sorted(largest)


def random_missions(rng: np.random.Generator, waypoints: Sequence[str], configurations: Sequence[str],
                    count: int, mode: str, paths: int, battery_mwh: float | None = None) -> list[PlanRequest]:
    """Draw `count` missions with start != target, a start configuration and a preference."""
    missions = []
    for _ in range(count):
        start, target = rng.choice(len(waypoints), size=2, replace=False)
        missions.append(PlanRequest(
            start=waypoints[int(start)],
            target=waypoints[int(target)],
            configuration=configurations[int(rng.integers(len(configurations)))],
            preference=PREFERENCES[int(rng.integers(len(PREFERENCES)))],
            battery_mwh=battery_mwh,
            mode=mode,
            paths=paths,
        ))
    return missions


def _bench_map(path: Path, missions: int, paths: int, seed: int) -> MapReport:
    world = load_map(path)
    timings: dict[str, list[float]] = {stage: [] for stage in STAGES}
    with Planner(world) as planner:
        waypoints = connected_waypoints(planner, world)
        configurations = sorted(c.id for c in planner.configuration_space)
        rng = np.random.default_rng(seed)
        requests = random_missions(rng, waypoints, configurations, missions, "coadapt", paths)
        report = MapReport(world.name, path.name, len(world.waypoints), len(waypoints), missions)
        # warm-up, not counted: a planner node holds the reconfiguration plans of its current
        # configuration (computed once per change), so each mission's are cached before timing
        for request in requests:
            current = planner.configuration(request.configuration or planner.style.default_configuration)
            planner.reconfiguration_plans(current, frozenset(request.offline))
        planner.plan(requests[0])
        for request in requests:
            try:
                plan = planner.plan(request)
            except Exception as exc:  # a benchmark reports failures instead of stopping at the first
                report.errors.append(f"{request.start}->{request.target}: {type(exc).__name__}: {exc}")
                continue
            if plan.status == "ok":
                report.ok += 1
            else:
                report.no_solution += 1
            for stage in STAGES:
                if stage in plan.timing_s:
                    timings[stage].append(plan.timing_s[stage])
    for stage, values in timings.items():
        if values:
            ms = np.asarray(values) * 1000.0
            report.stages[stage] = StageStats(float(np.median(ms)), float(np.percentile(ms, 95)))
    for stage, paper in PAPER_S.items():
        if stage in report.stages and report.stages[stage].median_ms > 0:
            report.speedup_vs_paper[stage] = paper * 1000.0 / report.stages[stage].median_ms
    if "total" in report.stages:
        median_total_s = report.stages["total"].median_ms / 1000.0
        report.total_fraction_of_paper = median_total_s / PAPER_S["total"]
        report.warm_ratio = median_total_s / TARGET_WARM_MEDIAN_S
        report.target_pass = median_total_s <= TARGET_WARM_MEDIAN_S
    return report


def _bench_cold(path: Path, runs: int, paths: int, seed: int) -> ColdReport:
    """`coadapt plan` in a fresh process per mission (the first `runs` benchmark missions)."""
    world = load_map(path)
    planner = Planner(world)
    configurations = sorted(c.id for c in planner.configuration_space)
    requests = random_missions(np.random.default_rng(seed), connected_waypoints(planner, world),
                               configurations, runs, "coadapt", paths)
    script = Path(sys.executable).with_name("coadapt")
    command = [str(script)] if script.is_file() else [sys.executable, "-c",
                                                      "import sys; from coadapt.cli import main; sys.exit(main())"]
    times: list[float] = []
    errors: list[str] = []
    for request in requests:
        args = ["plan", "--map", str(path), "--start", request.start, "--target", request.target,
                "--config", request.configuration or "", "--preference", request.preference,
                "--paths", str(paths), "--json"]
        started = time.perf_counter()
        done = subprocess.run([*command, *args], capture_output=True, check=False, env=_as_from_a_shell())
        elapsed = time.perf_counter() - started
        if done.returncode not in (0, 1):
            errors.append(f"{request.start}->{request.target}: exit {done.returncode}: "
                          f"{done.stderr.decode(errors='replace').strip()[-200:]}")
            continue
        times.append(elapsed)
    median = float(np.median(times)) if times else math.inf
    floors = [_median_process_s([sys.executable, "-c", code], runs)
              for code in ("pass", "import coadapt.cli", "import stormpy")]
    return ColdReport(world.name, len(times), median, max(times, default=math.inf), median / TARGET_COLD_S,
                      median <= TARGET_COLD_S, errors, *floors)


def _median_process_s(command: list[str], runs: int) -> float:
    """Median wall time of `runs` fresh processes running `command`, start to exit, started
    once as bin/coadapt starts `plan` (without the ROS wheels' re-exec)."""
    env = {**_as_from_a_shell(), "_ROS_WHEELS_BOOTSTRAP_COMPLETE": "1"}
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        subprocess.run(command, capture_output=True, check=True, env=env)
        times.append(time.perf_counter() - started)
    return float(np.median(times))


def _as_from_a_shell() -> dict[str, str]:
    """This environment without the ROS wheels' mark that their start-up re-exec is done, so
    that a timed process starts as one started from a shell does (the re-exec included)."""
    return {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}


def _print_cold(report: ColdReport, paths: int, cpu: str) -> None:
    print(f"cold `coadapt plan` processes on {report.map} ({report.runs} missions, k = {paths}), {cpu}")
    for error in report.errors:
        print(f"  ERROR {error}")
    print(f"  median {report.median_s:.3f} s, max {report.max_s:.3f} s; target median <= {TARGET_COLD_S:g} s: "
          f"{report.ratio:.2f} of it, {'PASS' if report.target_pass else 'FAIL'}")
    print(f"  floor (medians, Python started once): the interpreter alone {report.startup_s:.3f} s, importing "
          f"the command line {report.imports_s:.3f} s (while its helper imports Storm, "
          f"{report.storm_import_s:.3f} s alone), leaving {report.median_s - report.imports_s:.3f} s "
          "to read the map and plan")
    print(flush=True)


def _print_map(report: MapReport, paths: int, cpu: str) -> None:
    print(f"map {report.map} ({report.file}: {report.waypoints} waypoints, "
          f"{report.connected_waypoints} connected), mode coadapt, k = {paths}, warm planner, {cpu}")
    print(f"  {report.missions} missions: {report.ok} ok, {report.no_solution} no_solution, "
          f"{len(report.errors)} errors")
    for error in report.errors:
        print(f"  ERROR {error}")
    print(f"  {'stage':<26}{'median ms':>11}{'p95 ms':>10}{'paper s':>10}   vs paper")
    for stage in STAGES:
        stats = report.stages.get(stage)
        if stats is None:
            continue
        paper = f"{PAPER_S[stage]:.2f}" if stage in PAPER_S else "-"
        speedup = f"{report.speedup_vs_paper[stage]:.0f}× faster" if stage in report.speedup_vs_paper else "-"
        print(f"  {stage:<26}{stats.median_ms:>11.1f}{stats.p95_ms:>10.1f}{paper:>10}   {speedup}")
    if "total" in report.stages:
        median_s = report.stages["total"].median_ms / 1000.0
        print(f"  median total {median_s:.3f} s = {report.total_fraction_of_paper:.2%} of the paper's "
              f"{PAPER_S['total']:g} s")
        note = "" if paths == TARGET_K else f" (this run has k = {paths})"
        print(f"  target: warm median total <= {TARGET_WARM_MEDIAN_S * 1000:g} ms with k = {TARGET_K}{note}: "
              f"{report.warm_ratio:.2f} of it, {'PASS' if report.target_pass else 'FAIL'}")
    print(flush=True)


def _monolithic_child(map_path: str, request: PlanRequest) -> ChildResult:
    """Runs in a fresh spawned process: its peak RSS (or that of the Storm worker it forks, which
    builds and solves the model) is that of building and solving one model."""
    planner = Planner(load_map(map_path), worker_start_method="fork")  # no threads here
    baseline = _own_maxrss_kib()
    started = time.perf_counter()
    plan = planner.plan(request)
    elapsed = time.perf_counter() - started
    states = plan.candidates[0].model_states if plan.candidates else 0
    return ChildResult(plan.status, elapsed, _own_maxrss_kib(), baseline, states, plan.utility,
                       preferred_score(planner, plan))


def preferred_score(planner: Planner, plan: Plan) -> float | None:
    """The chosen plan's score (0..1, higher is better) in the concern the MDPs optimise."""
    if plan.status != "ok":
        return None
    concern = planner.profiles[plan.preference].preferred_concern
    chosen = [c for c in plan.candidates
              if c.feasible and c.path == plan.path and c.configuration == plan.configuration]
    return chosen[0].scores[concern] if chosen else None


def _own_maxrss_kib() -> float:
    """The peak RSS of this process or of the largest child it has waited for (the Storm
    worker); ru_maxrss is KiB on Linux but bytes on macOS."""
    rss = float(max(resource.getrusage(who).ru_maxrss for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)))
    return rss / 1024.0 if sys.platform == "darwin" else rss


def _ignore_interrupts() -> None:
    """Children leave Ctrl-C to the parent, which reports it once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_in_fresh_process(map_path: Path, request: PlanRequest) -> ChildResult:
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_ignore_interrupts) as pool:
        return pool.submit(_monolithic_child, str(map_path), request).result()


def _bench_monolithic(path: Path, count: int, paths: int, seed: int) -> MonolithicReport:
    """The same `count` missions twice: full battery (left out of the model, since it cannot
    bind) and a low battery (a state variable), each compared with co-adaptation."""
    world = load_map(path)
    runs: list[MonolithicRun] = []
    with Planner(world) as planner:
        waypoints = connected_waypoints(planner, world)
        configurations = sorted(c.id for c in planner.configuration_space)
        rng = np.random.default_rng([seed, 1])  # its own stream: independent of --missions
        drawn = random_missions(rng, waypoints, configurations, count, "monolithic", paths)
        requests = [*drawn, *(replace(r, battery_mwh=LOW_BATTERY_MWH) for r in drawn)]
        for request in requests:
            runs.append(_monolithic_run(planner, path, request))
    gaps = [r.gap for r in runs if r.gap is not None]
    concern_gaps = [r.concern_gap for r in runs if r.concern_gap is not None]
    ran = [r for r in runs if not r.error]
    return MonolithicReport(
        map=world.name,
        runs=runs,
        target_pass=bool(runs) and all(r.passes for r in runs),
        max_time_s=max((r.time_s for r in ran), default=0.0),
        max_peak_mb=max((r.peak_mb for r in ran), default=0.0),
        gap_count=len(gaps),
        gap_min=min(gaps) if gaps else None,
        gap_median=float(np.median(gaps)) if gaps else None,
        gap_max=max(gaps) if gaps else None,
        concern_gap_min=min(concern_gaps) if concern_gaps else None,
        concern_gap_median=float(np.median(concern_gaps)) if concern_gaps else None,
        concern_gap_max=max(concern_gaps) if concern_gaps else None,
    )


def _monolithic_run(planner: Planner, path: Path, request: PlanRequest) -> MonolithicRun:
    run = MonolithicRun(request.start, request.target, request.configuration or "", request.preference,
                        request.battery_mwh, "error", 0.0, 0.0, 0.0, 0, None, "error", None, None,
                        planner.profiles[request.preference].preferred_concern, None, False)
    try:
        child = _run_in_fresh_process(path, request)
    except Exception as exc:
        run.error = f"monolithic: {type(exc).__name__}: {exc}"
        return run
    run.status, run.time_s, run.model_states, run.utility = (
        child.status, child.time_s, child.model_states, child.utility)
    run.peak_mb, run.baseline_mb = child.maxrss_kib / 1024.0, child.baseline_kib / 1024.0
    run.passes = run.time_s <= MONOLITHIC_LIMIT_S and run.peak_mb <= MONOLITHIC_LIMIT_MB
    try:
        coadapt: Plan = planner.plan(replace(request, mode="coadapt"))
    except Exception as exc:
        run.error = f"coadapt: {type(exc).__name__}: {exc}"
        return run
    run.coadapt_status, run.coadapt_utility = coadapt.status, coadapt.utility
    if run.utility is not None and run.coadapt_utility is not None \
            and run.status == "ok" and run.coadapt_status == "ok":
        run.gap = run.utility - run.coadapt_utility
        coadapt_score = preferred_score(planner, coadapt)
        if child.concern_score is not None and coadapt_score is not None:
            run.concern_gap = child.concern_score - coadapt_score
    return run


def _print_monolithic(report: MonolithicReport) -> None:
    print(f"monolithic whole-map MDP on {report.map} (each plan in a fresh process; "
          f"peak = max RSS of that process or its Storm worker, base = after imports and setup)")
    print(f"  {'mission':<12}{'configuration':<25}{'preference':<12}{'battery':>8} {'status':<12}"
          f"{'time s':>8}{'peak MB':>9}{'base MB':>9}{'states':>9}{'utility':>9}{'coadapt':>9}{'gap':>10}"
          f"{'concern gap':>13}")
    for r in report.runs:
        battery = "full" if r.battery_mwh is None else f"{r.battery_mwh:g}"
        mission = f"{r.start}->{r.target}"
        if r.error:
            print(f"  {mission:<12}{r.configuration:<25}{r.preference:<12}{battery:>8} ERROR {r.error}")
            continue
        print(f"  {mission:<12}{r.configuration:<25}{r.preference:<12}{battery:>8} {r.status:<12}"
              f"{r.time_s:>8.2f}{r.peak_mb:>9.0f}{r.baseline_mb:>9.0f}{r.model_states:>9}"
              f"{_fmt(r.utility):>9}{_fmt(r.coadapt_utility):>9}{_fmt(r.gap, '+.2e'):>10}"
              f"{_fmt(r.concern_gap, '+.2e'):>13}")
    print(f"  target: every plan <= {MONOLITHIC_LIMIT_S:g} s and <= {MONOLITHIC_LIMIT_MB / 1024:g} GB: "
          f"{'PASS' if report.target_pass else 'FAIL'} (max {report.max_time_s:.2f} s, "
          f"max {report.max_peak_mb:.0f} MB)")
    if report.gap_count:
        below = sum(1 for r in report.runs if r.gap is not None and r.gap < -GAP_TOLERANCE)
        print(f"  optimality gap utility(monolithic) - utility(coadapt) over {report.gap_count} missions "
              f"where both are ok: min {report.gap_min:+.2e}, median {report.gap_median:+.2e}, "
              f"max {report.gap_max:+.2e} ({below} below -{GAP_TOLERANCE:g})")
        below = sum(1 for r in report.runs if r.concern_gap is not None and r.concern_gap < -GAP_TOLERANCE)
        print(f"  concern gap (score of the preferred concern, the objective both modes optimise; "
              f"utility is not): min {_fmt(report.concern_gap_min, '+.2e')}, "
              f"median {_fmt(report.concern_gap_median, '+.2e')}, max {_fmt(report.concern_gap_max, '+.2e')} "
              f"({below} below -{GAP_TOLERANCE:g})")
    else:
        print("  optimality gap: no mission where both modes found a plan")
    print(flush=True)


def _fmt(value: float | None, spec: str = ".3f") -> str:
    return "-" if value is None else format(value, spec)
