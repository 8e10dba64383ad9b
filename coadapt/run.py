"""`coadapt run`: start the whole node stack as processes, run the mission, inject the scheduled
perturbations, stop everything cleanly and report the outcome (text or JSON, a summary file and a
trajectory PNG in --out).

The main thread only waits and decides when the run is over (the mission reached or failed, the
time limit in simulated seconds, the simulator gone, a managing process past its restarts); the
supervisor thread watches the processes and the recorder thread spins the `mission_runner` node.
However the run ends (Ctrl-C, an error), the recorder is closed and every process stopped in
reverse order, and the DDS shared-memory files they left are removed.
"""

from __future__ import annotations

import datetime
import json
import signal
import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

from coadapt.graph_spec import PROBES, RESTARTABLE, SIMULATOR, StackSettings, stack_processes
from coadapt.mission_outcome import Outcome, PerturbationSchedule, RunRecord, describe, mission_ended, summarize
from coadapt.perturbation_syntax import ScheduledPerturbation
from coadapt.run_setup import InstructionPlan
from coadapt.supervisor import ExitReport, ProcessSpec, Supervisor, read_log, supervised_environment
from world_description import WorldMap

if TYPE_CHECKING:
    from coadapt.mission_recorder import RecorderThread

WAIT_PERIOD_S = 0.1
RSS_PERIOD_S = 1.0  # wall: how often the stack's memory is sampled
READY_TIMEOUT_S = 90.0  # wall: the managed robot's processes must all beat within this
PROBE_BEACON = "liveness_probe"  # the probes' process hosts several nodes: this one stands for it
CLOCK_TIMEOUT_S = 60.0  # wall: the simulator's /clock must reach the runner within this
EXIT_REACHED, EXIT_NOT_REACHED = 0, 1


class RunAborted(RuntimeError):
    """The stack could not run (a process failed at start, no simulated time): one line."""


def default_out_dir(now: datetime.datetime | None = None, folder: Path = Path()) -> Path:
    """A fresh folder under `folder`: coadapt-run-<UTC time>, with -2, -3... if that one exists."""
    stamp = (now or datetime.datetime.now(datetime.UTC)).strftime("%Y%m%d-%H%M%S")
    candidate, n = folder / f"coadapt-run-{stamp}", 1
    while candidate.exists():
        n += 1
        candidate = folder / f"coadapt-run-{stamp}-{n}"
    return candidate


@dataclass
class RunRequest:
    settings: StackSettings
    world: WorldMap
    perturbations: list[ScheduledPerturbation]
    domain_id: int
    out_dir: Path
    time_limit_s: float
    instructions: InstructionPlan | None = None
    as_json: bool = False
    title: str = ""
    exits: list[ExitReport] = field(default_factory=list)


def _terminate_as_interrupt(_signum: int, _frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def run_mission(request: RunRequest) -> int:
    """Run it; the exit status (0 reached, 1 not reached). RunAborted when the stack could not
    run; KeyboardInterrupt (Ctrl-C, or SIGTERM, treated alike) after everything was stopped."""
    from coadapt.mission_recorder import MissionRecorder, RecorderThread

    settings = request.settings
    target_xy = request.world.waypoints[settings.target].position
    record = RunRecord(target=settings.target, target_xy=(target_xy.x, target_xy.y))
    lock = threading.Lock()
    processes = stack_processes(settings)
    recorder: RecorderThread | None = None
    simulator_gone: list[ExitReport] = []
    given_up: list[ExitReport] = []

    def on_exit(report: ExitReport) -> None:
        request.exits.append(report)
        if recorder is not None and report.name != SIMULATOR:  # the simulator's exit ends the run
            recorder.node.farewell(report.name, f"status {report.returncode}")
        if report.name == SIMULATOR:
            simulator_gone.append(report)
        elif report.name in RESTARTABLE and report.restart_in_s is None:
            given_up.append(report)

    supervisor = Supervisor(request.out_dir / "logs", supervised_environment(request.domain_id), on_exit=on_exit)

    def kill(node: str) -> tuple[bool, str]:
        if node not in supervisor.names():
            return False, f"no process runs node {node!r} (known: {', '.join(supervisor.names())})"
        if not supervisor.kill(node):
            return False, f"{node} is not running"
        return True, f"{node} killed (SIGKILL)"

    schedule = PerturbationSchedule(request.perturbations)
    started = time.monotonic()
    previous_term = signal.signal(signal.SIGTERM, _terminate_as_interrupt)
    try:
        managed = [p for p in processes if p.name not in RESTARTABLE]
        supervisor.start_all(managed)
        supervisor.start_monitor()
        recorder = RecorderThread(request.domain_id, lambda context: MissionRecorder(
            context, record, lock, schedule, kill,
            request.out_dir / "logs" / "mission_runner.log", request.instructions))
        problem = _wait_for_the_robot(managed, recorder, lock, simulator_gone)
        if problem:
            record.stop_reason = problem
        else:
            record.ready_wall_s = time.monotonic() - started
            supervisor.start_all([p for p in processes if p.name in RESTARTABLE])
            record.stop_reason = _wait_for_the_end(request, record, lock, recorder, simulator_gone, given_up,
                                                   supervisor)
    finally:
        try:
            if recorder is not None:
                recorder.close()
        finally:
            supervisor.stop_all()
            signal.signal(signal.SIGTERM, previous_term)
    record.restarts = {name: supervisor.restarts(name) for name in supervisor.names() if name in RESTARTABLE}
    outcome = summarize(record)
    unpublished = [p.describe() for p in schedule.pending]
    _write_results(request, record, outcome, unpublished)
    if request.as_json:
        print(json.dumps(_summary(request, outcome, unpublished), indent=1), flush=True)
    else:
        print(describe(outcome, settings.target), flush=True)
        if unpublished:
            print(f"not published (the run ended first): {'; '.join(unpublished)}", flush=True)
        print(f"results: {request.out_dir / 'summary.json'}, {request.out_dir / 'trajectory.png'}", flush=True)
    return EXIT_REACHED if outcome.reached else EXIT_NOT_REACHED


def stack_rss_mb(pids: Iterable[int]) -> float:
    """The resident memory of these processes together (MB), from /proc (0 for one gone)."""
    total_kb = 0
    for pid in pids:
        try:
            status = Path(f"/proc/{pid}/status").read_text()
        except OSError:
            continue
        for line in status.splitlines():
            if line.startswith("VmRSS:"):
                total_kb += int(line.split()[1])
    return total_kb / 1024


def _wait_for_the_robot(managed: list[ProcessSpec], recorder: RecorderThread, lock: threading.Lock,
                        simulator_gone: list[ExitReport]) -> str:
    """Wait until every process of the managed robot (simulator, components, navigation, probes)
    beats on `heartbeat`, so the managing system starts on a graph that has found itself: on two
    cores, fifteen fresh processes take seconds to start and to discover each other, and a
    mission begun meanwhile would take a component still starting for one that is offline.
    "" when ready, else why not."""
    expected = {spec.name for spec in managed if spec.name != PROBES} | {PROBE_BEACON}
    deadline = time.monotonic() + READY_TIMEOUT_S
    while time.monotonic() < deadline:
        with lock:
            missing = expected - recorder.node.heard
        if not missing:
            return ""
        if simulator_gone:
            return f"the simulator exited (status {simulator_gone[0].returncode}) while the robot started"
        time.sleep(WAIT_PERIOD_S)
    return f"the robot did not come up within {READY_TIMEOUT_S:g} s: no heartbeat from {', '.join(sorted(missing))}"


def _wait_for_the_end(request: RunRequest, record: RunRecord, lock: threading.Lock, recorder: RecorderThread,
                      simulator_gone: list[ExitReport], given_up: list[ExitReport], supervisor: Supervisor) -> str:
    """Wait until the run is over; why it is."""
    began = time.monotonic()
    next_sample = began
    while True:
        if time.monotonic() >= next_sample:
            next_sample += RSS_PERIOD_S
            rss = stack_rss_mb(supervisor.pids().values())
            with lock:
                record.peak_rss_mb = max(record.peak_rss_mb or 0.0, rss)
        if simulator_gone:
            report = simulator_gone[0]
            last = read_log(supervisor.log_path(SIMULATOR), 600).strip().splitlines()
            why = f"robot_sim exited with status {report.returncode}" + (f": {last[-1]}" if last else "")
            if not recorder.node.clock_seen.is_set():
                raise RunAborted(f"{why} (log: {supervisor.log_path(SIMULATOR)})")
            return why
        if recorder.error is not None:
            raise RunAborted(f"the runner's node failed: {recorder.error}")
        if not recorder.node.clock_seen.is_set() and time.monotonic() - began > CLOCK_TIMEOUT_S:
            raise RunAborted(f"no simulated time (/clock) from robot_sim within {CLOCK_TIMEOUT_S:g} s "
                             f"(log: {supervisor.log_path(SIMULATOR)})")
        with lock:
            if mission_ended(record.mission):
                assert record.mission is not None
                return f"mission {record.mission.state}"
            if record.end_t - record.mission_start_t >= request.time_limit_s:
                return f"time limit of {request.time_limit_s:g} simulated seconds"
        if given_up:
            report = given_up[0]
            return f"{report.name} kept dying (status {report.returncode}; restarted {report.restarts} times)"
        time.sleep(WAIT_PERIOD_S)


def _summary(request: RunRequest, outcome: Outcome, unpublished: list[str]) -> dict[str, object]:
    s = request.settings
    return {
        "mission": {"start": s.start, "target": s.target, "configuration": s.configuration,
                    "preference": s.preference, "adaptation": s.adaptation, "map": request.world.name,
                    "seed": s.seed, "real_time_factor": s.real_time_factor, "domain_id": request.domain_id,
                    "instructions": request.instructions is not None},
        "scheduled": [p.describe() for p in request.perturbations],
        "not_published": unpublished,
        "outcome": outcome.to_json(),
        "process_exits": [{"name": e.name, "returncode": e.returncode, "killed": e.killed,
                           "restarted": e.restart_in_s is not None} for e in request.exits],
        "logs": str(request.out_dir / "logs"),
    }


def _write_results(request: RunRequest, record: RunRecord, outcome: Outcome, unpublished: list[str]) -> None:
    from coadapt.run_plot import render_run
    from world_description.output_files import write_atomically

    write_atomically(request.out_dir / "summary.json",
                     (json.dumps(_summary(request, outcome, unpublished), indent=1) + "\n").encode(), "--out")
    trajectory = [{"t": p.t, "x": p.x, "y": p.y} for p in record.trajectory]
    write_atomically(request.out_dir / "trajectory.json", (json.dumps(trajectory) + "\n").encode(), "--out")
    s = request.settings
    title = request.title or (f"{s.start} -> {s.target}, {s.configuration or 'default'}, adaptation "
                              f"{s.adaptation}: {'reached' if outcome.reached else 'not reached'}")
    render_run(request.world, record, outcome, s.start, request.out_dir / "trajectory.png", title)

