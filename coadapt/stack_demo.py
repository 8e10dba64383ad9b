"""The main job: one mission on the shipped building over DDS, twice. The robot runs
amcl-kinect-35 (the kinect's depth turned into a scan, amcl localizing on it) from the dock w28
along the west corridor to w24; 25 s into the mission its kinect dies (a sensor-fail
perturbation published on the simulator's topic). With co-adaptation the kinect driver finds
its device silent and goes offline, the liveness probe reports it, the manager re-plans (a lidar
configuration, say) and the executor switches components through their lifecycle services; with
adaptation off amcl loses its scans and the robot its way. Both runs are `coadapt run` processes
(the whole node stack each); the outcome is printed side by side, with each run's trajectory PNG."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from adaptation_manager.errors import InvalidInputError

START, TARGET, CONFIGURATION = "w28", "w24", "amcl-kinect-35"
PERTURBATION = "25 sensor-fail kinect"
MODES = ("coadapt", "none")
RUN_TIMEOUT_S = 900.0


def run_stack_demo(out_dir: Path, rtf: float, domain_id: int | None) -> int:
    """Run both missions and print the comparison; 0 when co-adaptation reached the target."""
    if out_dir.exists() and any(out_dir.iterdir()):
        raise InvalidInputError(f"--out: {out_dir} exists and is not empty")
    print(f"CoAdapt demo: {CONFIGURATION} robot, {START} -> {TARGET} on the shipped building; perturbation "
          f"'{PERTURBATION}' (its kinect dies on the way)", flush=True)
    summaries: dict[str, dict[str, Any]] = {}
    for mode in MODES:
        print(f"running the mission with adaptation {mode} (the whole node stack, {rtf:g}x real time) ...",
              flush=True)
        summaries[mode] = _run(out_dir / mode, mode, rtf, domain_id)
    print()
    print(_side_by_side(summaries))
    print(f"\ntrajectories: {out_dir / 'coadapt' / 'trajectory.png'}, {out_dir / 'none' / 'trajectory.png'}")
    return 0 if summaries["coadapt"]["outcome"]["reached"] else 1


def _run(out: Path, mode: str, rtf: float, domain_id: int | None) -> dict[str, Any]:
    command = [sys.executable, "-m", "coadapt.cli", "run", "--start", START, "--target", TARGET,
               "--config", CONFIGURATION, "--adaptation", mode, "--perturb", PERTURBATION, "--rtf", f"{rtf:g}",
               "--time-limit", "400", "--out", str(out), "--json"]
    if domain_id is not None:
        command += ["--domain-id", str(domain_id)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=RUN_TIMEOUT_S, check=False)
    if done.returncode not in (0, 1):
        message = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else f"exit {done.returncode}"
        raise RuntimeError(f"the {mode} run failed: {message}")
    summary: dict[str, Any] = json.loads(done.stdout)
    return summary


def _side_by_side(summaries: dict[str, dict[str, Any]]) -> str:
    rows: list[tuple[str, ...]] = [("", "co-adaptation", "adaptation off")]

    def row(label: str, fn: Any) -> None:
        rows.append((label, *(fn(summaries[m]["outcome"]) for m in MODES)))

    row("reached the target", lambda o: "yes" if o["reached"] else "NO")
    row("final position error", lambda o: f"{o['final_position_error_m']:.2f} m"
        if o["final_position_error_m"] is not None else "-")
    row("mission time (simulated)", lambda o: f"{o['mission_time_s']:.1f} s")
    row("energy left", lambda o: f"{o['energy_left_mwh']:.0f} mWh" if o["energy_left_mwh"] is not None else "-")
    row("harmful collisions", lambda o: str(o["harmful_collisions"]))
    row("adaptations", lambda o: str(sum(a["trigger"] != "initial" for a in o["adaptations"])))
    row("why it stopped", lambda o: o["stop_reason"])
    width = [max(len(r[i]) for r in rows) for i in range(3)]
    lines = ["  ".join(cell.ljust(width[i]) for i, cell in enumerate(r)).rstrip() for r in rows]
    adapted = [a for a in summaries["coadapt"]["outcome"]["adaptations"] if a["trigger"] != "initial"]
    for a in adapted:
        latency = a["adaptation_latency_wall_s"]
        lines.append(f"co-adaptation at t={a['t']:.1f} s ({a['trigger']}): {a['old_configuration']} -> "
                     f"{a['new_configuration']}, path {' -> '.join(a['new_path'])}"
                     + (f"; new plan running {latency:.2f} s (wall) after the perturbation" if latency else ""))
    return "\n".join(lines)
