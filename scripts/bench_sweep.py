"""Benchmark the planner sweep (`coadapt evaluate planner`): run a sample of the sweep on a
process pool, exactly as the command does (warm planner and memo per worker, rows appended
to a result file), and project the paper's sweeps and ours from its throughput.

    .venv/bin/python scripts/bench_sweep.py [--missions N] [--full-sample N] [--jobs J] [--seed S] [--map M]

Targets (issue 8): the paper's 74,400-run sweep within 1 hour on 2 cores, its full
594,840-run space within 4 hours. Our space has 18 start configurations and 8 perturbations,
so our 100-mission sweep has 86,400 runs and our full CP3 space 2,757,888 (README, "The
planner sweep"); both are projected too, against the same two budgets. The 100-mission sweeps
are projected from the first N of the seeded missions with different paths (longer than most),
the full spaces from N missions drawn uniformly from every mission: each sample's per-run cost
(memo hits included) extrapolated to its sweep. Every figure names the CPU model.
"""

from __future__ import annotations

import argparse
import os
import random
import sys
import tempfile
import time
from pathlib import Path

from adaptation_manager.planning.planner import Planner
from evaluation.machine import cpu_model
from evaluation.planner_sweep import sweep
from evaluation.planner_sweep.executors import MapText
from evaluation.planner_sweep.missions import Mission, all_missions
from evaluation.planner_sweep.results import RUNS_FILE, load_rows
from world_description import load_map
from world_description.resources import default_map_path, shared_cp3_dir

PAPER_SWEEP_RUNS = 74_400
PAPER_FULL_RUNS = 594_840
TARGET_SWEEP_S = 3600.0
TARGET_FULL_S = 4 * 3600.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--missions", type=int, default=4, help="missions in the sample (default 4: 3,456 runs)")
    parser.add_argument("--full-sample", type=int, default=4,
                        help="missions drawn from the full space for its projection (default 4)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--map", type=Path, default=None, help="default: CP3's map when present, else the building")
    args = parser.parse_args()
    cp3 = shared_cp3_dir() / "cp3_base_cp3.json"
    path = args.map or (cp3 if cp3.is_file() else default_map_path())
    world = load_map(path)
    planner = Planner(world)
    configurations = tuple(sorted(c.id for c in planner.configuration_space))
    spec = sweep.SweepSpec(MapText(path.read_text(encoding="utf-8"), path.name), args.missions, configurations,
                           args.seed, jobs=args.jobs)
    missions = sweep.missions_of(planner, spec)
    full_missions = len(all_missions(planner.road_map))
    runs = sweep.total_runs(len(missions), spec)
    cpu = cpu_model()
    print(f"planner sweep benchmark on {world.name}: {len(missions)} missions x {len(configurations)} start "
          f"configurations = {runs} runs, --jobs {args.jobs}, seed {args.seed}")
    print(f"machine: {cpu}, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} at start", flush=True)
    rate = _measure(spec, missions, "missions with different paths")
    drawn = random.Random(f"bench:{args.seed}").sample(all_missions(planner.road_map), args.full_sample)
    full_rate = _measure(spec, drawn, "missions drawn from the full space")
    ours_sweep = sweep.total_runs(100, spec)
    ours_full = sweep.total_runs(full_missions, spec)
    for name, total, budget, at in (
            (f"paper's 100-mission sweep ({PAPER_SWEEP_RUNS:,} runs)", PAPER_SWEEP_RUNS, TARGET_SWEEP_S, rate),
            (f"paper's full space ({PAPER_FULL_RUNS:,} runs)", PAPER_FULL_RUNS, TARGET_FULL_S, full_rate),
            (f"our 100-mission sweep ({ours_sweep:,} runs)", ours_sweep, TARGET_SWEEP_S, rate),
            (f"our full space ({full_missions:,} missions, {ours_full:,} runs)", ours_full, TARGET_FULL_S,
             full_rate)):
        projected = total / at
        verdict = "PASS" if projected <= budget else "FAIL"
        print(f"  {name}: projected {projected / 60:.1f} min on {args.jobs} jobs; target {budget / 3600:g} h: "
              f"{projected / budget:.2f} of it, {verdict} ({cpu})")
    return 0


def _measure(spec: sweep.SweepSpec, missions: list[Mission], what: str) -> float:
    """Runs per second of these missions' sweep on the pool (its start-up included)."""
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as folder:
        out = Path(folder)
        sweep.start(out, spec, resume=False)
        started = time.perf_counter()
        written = sweep.run(out, spec, sweep.sweep_tasks(missions, spec), set(), lambda _: None)
        elapsed = time.perf_counter() - started
        rows = load_rows(out / RUNS_FILE)
    reused = sum(r["reused"] == "1" for r in rows)
    errors = sum(r["status"] == "error" for r in rows)
    rate = written / elapsed
    print(f"  {len(missions)} {what}: {written} runs in {elapsed:.1f} s (pool start-up included): "
          f"{rate:.1f} runs/s, {1000 * spec.jobs / rate:.2f} ms of a core per run; {reused / max(written, 1):.0%} "
          f"of the runs answered from the memo; {errors} planner errors", flush=True)
    return rate


if __name__ == "__main__":  # the guard matters: the pool's workers are spawned and re-import this
    sys.exit(main())
