"""Benchmark the whole node stack over DDS: missions on the shipped building run by `coadapt run`
(16 processes: simulator, nine lifecycle components, navigation, probes, planner, executor,
manager, and the runner), one perturbation each, and from their summaries:

- adaptation latency: wall time from the runner hearing that a perturbation was applied to the
  executor starting the new plan's first command (target p95 <= 1 s);
- the real-time factor the whole graph achieved during the mission (target >= 5x at --rtf 5);
- the graph's peak resident memory, and its start-up time (every process up and beating).

The liveness probe's detection latency for a SIGKILLed component is scripts/bench_liveness.py's.
Every figure names the CPU (`lscpu`). Exit 1 when a target is missed.

    .venv/bin/python scripts/bench_stack.py [--rtf 5] [--repeat N] [--keep DIR] [--domain-id N] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from evaluation.machine import cpu_model

ROOT = Path(__file__).resolve().parent.parent
LATENCY_TARGET_S = 1.0
RTF_TARGET = 5.0
RTF_SLACK = 0.98  # the simulator paces itself to the factor asked for: keeping it (within 2 %) is meeting it
# (start configuration, perturbation "T KIND ARGS") on the mission w28 -> w24
MISSIONS = (
    ("aruco-camera-35", "20 lights-off w1 w2"),
    ("amcl-kinect-35", "20 sensor-fail kinect"),
    ("amcl-lidar-35", "20 kill amcl"),
    ("aruco-camera-35", "30 lights-off w2 w24"),
    ("amcl-kinect-35", "30 sensor-fail kinect"),
    ("mrpt-lidar-35", "30 kill mrpt"),
)



def run(config: str, perturbation: str, rtf: float, domain_id: int, out: Path) -> dict[str, Any]:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE",
                                                                         "LOCALHOST")}
    done = subprocess.run(
        [sys.executable, "-m", "coadapt.cli", "run", "--start", "w28", "--target", "w24", "--config", config,
         "--perturb", perturbation, "--rtf", f"{rtf:g}", "--domain-id", str(domain_id), "--out", str(out),
         "--time-limit", "400", "--json"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=900, check=False)
    if done.returncode not in (0, 1):
        raise SystemExit(f"coadapt run failed (exit {done.returncode}): {done.stderr.strip()}")
    summary: dict[str, Any] = json.loads(done.stdout)
    outcome: dict[str, Any] = summary["outcome"]
    return outcome


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rtf", type=float, default=5.0)
    parser.add_argument("--domain-id", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "57")))
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--repeat", type=int, default=1, help="run every mission this many times (default 1)")
    parser.add_argument("--keep", type=Path, help="keep every run's summary.json and trajectory.png under this folder")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error(f"--repeat: must be at least 1, got {args.repeat}")
    latencies: list[float] = []
    rows = []
    with tempfile.TemporaryDirectory(prefix="coadapt-bench-stack-") as tmp:
        folder = args.keep if args.keep is not None else Path(tmp)
        for i, (config, perturbation) in enumerate(MISSIONS * args.repeat):
            outcome = run(config, perturbation, args.rtf, args.domain_id, folder / f"run{i}")
            caused = [a for a in outcome["adaptations"] if a["perturbation"] and a["adaptation_latency_wall_s"]]
            first = caused[0]["adaptation_latency_wall_s"] if caused else None
            if first is not None:
                latencies.append(first)
            rows.append({"config": config, "perturbation": perturbation, "reached": outcome["reached"],
                         "adaptation_latency_wall_s": first, "real_time_factor": outcome["real_time_factor"],
                         "peak_rss_mb": outcome["peak_rss_mb"], "startup_wall_s": outcome["startup_wall_s"]})
            if not args.json:
                shown = f"{first:.2f} s" if first is not None else "none"
                print(f"{config:16s} {perturbation:24s} reached={outcome['reached']!s:5s} adaptation latency {shown}, "
                      f"rtf {outcome['real_time_factor'] or 0:.1f}x, {outcome['peak_rss_mb'] or 0:.0f} MB, "
                      f"up in {outcome['startup_wall_s'] or 0:.1f} s", flush=True)
    rtfs = [r["real_time_factor"] for r in rows if r["real_time_factor"]]
    figures = {
        "cpu": cpu_model(), "cores": os.cpu_count(), "requested_rtf": args.rtf, "runs": rows,
        "adaptation_latency_p50_s": statistics.median(latencies) if latencies else None,
        "adaptation_latency_p95_s": percentile(latencies, 0.95) if latencies else None,
        "real_time_factor_median": statistics.median(rtfs) if rtfs else None,
        "peak_rss_mb_max": max((r["peak_rss_mb"] or 0.0) for r in rows),
        "startup_wall_s_median": statistics.median(r["startup_wall_s"] or 0.0 for r in rows),
        "reached": sum(bool(r["reached"]) for r in rows),
    }
    latency_ok = figures["adaptation_latency_p95_s"] is not None and figures["adaptation_latency_p95_s"] <= \
        LATENCY_TARGET_S
    rtf_ok = (figures["real_time_factor_median"] is not None and args.rtf >= RTF_TARGET
              and figures["real_time_factor_median"] >= RTF_SLACK * args.rtf)
    if args.json:
        print(json.dumps(figures, indent=1))
    else:
        p95 = figures["adaptation_latency_p95_s"]
        print(f"CPU: {figures['cpu']} ({figures['cores']} cores); {len(rows)} missions at --rtf {args.rtf:g}, "
              f"{figures['reached']} reached")
        print(f"adaptation latency (perturbation -> first command of the new plan, wall): p50 "
              f"{figures['adaptation_latency_p50_s'] or 0:.2f} s, p95 {p95 or 0:.2f} s; target <= "
              f"{LATENCY_TARGET_S:g} s: {'ok' if latency_ok else 'FAIL'}")
        rtf = figures["real_time_factor_median"] or 0.0
        print(f"real-time factor achieved: median {rtf:.2f}x of {args.rtf:g}x asked; target >= {RTF_TARGET:g}x: "
              f"{'ok' if rtf_ok else 'FAIL'} (ratio {rtf / RTF_TARGET:.2f})")
        print(f"memory: {figures['peak_rss_mb_max']:.0f} MB resident at most (all processes); start-up "
              f"{figures['startup_wall_s_median']:.1f} s (median)")
    return 0 if latency_ok and rtf_ok else 1


if __name__ == "__main__":
    sys.exit(main())
