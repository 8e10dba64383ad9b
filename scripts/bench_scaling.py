#!/usr/bin/env python3
"""How planning scales with the map: grids and chains of 100 to 5,000 waypoints.

The maps are generated here (world_description/synthetic.py: waypoints 2 m apart, derived
statistics on every edge); each mission runs from the first waypoint to the last, in
coadapt mode (k candidate paths) and in monolithic mode (one MDP over the whole map), under
a planning budget. Prints per size the planning time, the states of the largest task model
Storm solved, and whether the budget cut in, with the CPU model the figures were measured on.

    .venv/bin/python scripts/bench_scaling.py [--timeout 30] [--sizes 100 250 ...] [--kinds grid chain]
                                              [--modes coadapt monolithic]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from adaptation_manager.planning.budget import PlanningBudgetExceeded
from adaptation_manager.planning.planner import Planner, PlanRequest
from evaluation.machine import cpu_model
from world_description.synthetic import synthetic_map

SIZES = (100, 250, 500, 1000, 2000, 5000)



def run(kind: str, size: int, mode: str, timeout_s: float, paths: int) -> dict[str, object]:
    world = synthetic_map(kind, size)
    row: dict[str, object] = {"map": kind, "waypoints": size, "edges": len(world.edges), "mode": mode}
    with Planner(world) as planner:
        started = time.perf_counter()
        try:
            plan = planner.plan(PlanRequest("w0", f"w{size - 1}", mode=mode, paths=paths, timeout_s=timeout_s))
        except PlanningBudgetExceeded as exc:
            row.update(seconds=time.perf_counter() - started, status="budget", states=None, note=str(exc))
            return row
        row.update(
            seconds=time.perf_counter() - started,
            status=plan.status,
            states=max((c.model_states for c in plan.candidates), default=None),
            candidates=len(plan.candidates),
            path_finding_s=plan.timing_s.get("path_finding"),
            task_planning_s=plan.timing_s.get("task_planning"),
        )
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=30.0, help="planning budget per mission, s (default 30)")
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--kinds", nargs="+", choices=("grid", "chain"), default=["grid", "chain"])
    parser.add_argument("--modes", nargs="+", choices=("coadapt", "monolithic"), default=["coadapt", "monolithic"])
    parser.add_argument("--paths", type=int, default=10, help="k candidate paths (default 10)")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args(argv)
    cpu = cpu_model()
    rows = [run(kind, size, mode, args.timeout, args.paths)
            for mode in args.modes for kind in args.kinds for size in args.sizes]
    if args.json:
        print(json.dumps({"cpu": cpu, "timeout_s": args.timeout, "paths": args.paths, "rows": rows}, indent=1))
        return 0
    print(f"planning scaling, k = {args.paths}, budget {args.timeout:g} s per mission; CPU: {cpu}")
    print(f"{'mode':<10} {'map':<6} {'waypoints':>9} {'edges':>6} {'time s':>8} {'states':>8}  budget")
    for row in rows:
        states = "-" if row["states"] is None else str(row["states"])
        cut = "cut in" if row["status"] == "budget" else f"not reached ({row['status']})"
        print(f"{row['mode']:<10} {row['map']:<6} {row['waypoints']:>9} {row['edges']:>6} "
              f"{row['seconds']:>8.2f} {states:>8}  {cut}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
