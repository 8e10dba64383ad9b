"""What a run of the node stack did, from what the runner recorded: the perturbation schedule it
works through, and the outcome it prints (reached or not, final position error, mission time,
energy left, harmful collisions, every adaptation with its latencies).

Pure (no rclpy): coadapt.mission_recorder converts messages into these records as they arrive.
All times are simulated seconds (the /clock of the run) unless a name says wall.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from adaptation_manager.analysis.mission import Adaptation  # the manager's AdaptationEvent, as recorded
from adaptation_manager.analysis.triggers import (
    COMPONENT_OFFLINE,
    DARK_AHEAD,
    INSTRUCTION_FAILED,
    LOCALIZATION_LOST,
    LOW_BATTERY,
    OBSTACLE,
)
from adaptation_manager.knowledge.architecture import ArchitecturalStyle, Configuration, load_style
from coadapt.perturbation_syntax import PerturbationSpec, ScheduledPerturbation

# The robot counts as at its target when its true position is this close (metres): the CP3
# harness's goal tolerance is of this order, and a localization error of a few decimetres must
# not turn an arrival into a failure.
REACH_TOLERANCE_M = 1.0
TERMINAL_MISSION_STATES = ("reached", "failed")


class PerturbationSchedule:
    """The scheduled perturbations not yet published, earliest first."""

    def __init__(self, perturbations: Iterable[ScheduledPerturbation]) -> None:
        # stable: perturbations at the same T keep the order they were given in
        self._pending = sorted(perturbations, key=lambda p: p.at_s)

    def due(self, now_s: float) -> list[ScheduledPerturbation]:
        """Those whose time has come at `now_s`, removed from the schedule, in order."""
        count = 0
        while count < len(self._pending) and self._pending[count].at_s <= now_s:
            count += 1
        due, self._pending = self._pending[:count], self._pending[count:]
        return due

    @property
    def pending(self) -> tuple[ScheduledPerturbation, ...]:
        return tuple(self._pending)


@dataclass(frozen=True)
class PoseSample:
    t: float
    x: float
    y: float


@dataclass(frozen=True)
class CollisionRecord:
    t: float
    x: float
    y: float
    speed_mps: float
    what: str
    harmful: bool


@dataclass(frozen=True)
class PerturbationRecord:
    """One PerturbationEvent: what became of a perturbation (t: when applied or rejected)."""

    t: float
    perturbation: PerturbationSpec
    accepted: bool
    message: str
    handled_by: str
    wall_s: float | None = None  # monotonic wall time the runner heard of it


@dataclass(frozen=True)
class MissionState:
    """The latest mission/status (or, with --instructions, the executor's result)."""

    t: float
    state: str
    message: str = ""


@dataclass
class RunRecord:
    """Everything the runner recorded in one run."""

    target: str
    target_xy: tuple[float, float]
    trajectory: list[PoseSample] = field(default_factory=list)
    battery_mwh: float | None = None
    collisions: list[CollisionRecord] = field(default_factory=list)
    adaptations: list[Adaptation] = field(default_factory=list)
    perturbations: list[PerturbationRecord] = field(default_factory=list)
    mission: MissionState | None = None
    end_t: float = 0.0  # the sim time the run was stopped at
    stop_reason: str = ""  # why the runner stopped: the mission ended, the time limit, ...
    restarts: dict[str, int] = field(default_factory=dict)
    ready_wall_s: float | None = None  # wall seconds from the start until the managed robot was up
    mission_start_t: float = 0.0  # sim time the mission began (the managing system started)
    mission_start_wall_s: float | None = None  # ...and the monotonic wall time then
    end_wall_s: float | None = None  # monotonic wall time of the last /clock heard
    plan_started_wall_s: dict[str, float] = field(default_factory=dict)  # plan id -> its first command
    peak_rss_mb: float | None = None  # the stack's processes together, sampled every second


@dataclass(frozen=True)
class AdaptationOutcome:
    t: float
    trigger: str
    detail: str
    mode: str
    old_configuration: str
    new_configuration: str
    old_path: tuple[str, ...]
    new_path: tuple[str, ...]
    plan_status: str
    planning_latency_s: float  # wall seconds the planner took
    # observed_at - the time the perturbation behind it was applied; None when no perturbation
    # preceded the observation (the initial plan, a failure of the robot's own making)
    detection_latency_s: float | None
    perturbation: str  # that perturbation, as the command language writes it ("" when none)
    decision_latency_s: float  # t - observed_at: from the observation to the decision
    # wall seconds from the perturbation behind it to the executor's first command of the new
    # plan (None without a perturbation, or when the plan never ran)
    adaptation_latency_wall_s: float | None
    x: float | None  # where the robot was when it adapted (true position), for the picture
    y: float | None


@dataclass(frozen=True)
class Outcome:
    reached: bool
    mission_state: str  # the manager's last word: reached | failed | executing | ... | "" (none)
    message: str
    final_position_error_m: float | None
    mission_time_s: float
    energy_left_mwh: float | None
    harmful_collisions: int
    collisions: int
    adaptations: tuple[AdaptationOutcome, ...]
    perturbations: tuple[PerturbationRecord, ...]
    stop_reason: str
    restarts: dict[str, int]
    startup_wall_s: float | None = None  # wall seconds until the managed robot was up (every process beating)
    real_time_factor: float | None = None  # mission sim seconds per wall second, as achieved
    peak_rss_mb: float | None = None

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["perturbations"] = [
            {"t": p.t, "perturbation": p.perturbation.describe(), "kind": p.perturbation.kind,
             "target": p.perturbation.target, "accepted": p.accepted, "message": p.message,
             "handled_by": p.handled_by} for p in self.perturbations]
        return data


def mission_ended(state: MissionState | None) -> bool:
    return state is not None and state.state in TERMINAL_MISSION_STATES


def position_at(trajectory: Sequence[PoseSample], t: float) -> PoseSample | None:
    """The last recorded pose at or before `t` (the first one when `t` precedes them all)."""
    best: PoseSample | None = None
    for sample in trajectory:
        if sample.t > t and best is not None:
            break
        best = sample
    return best


# The triggers each kind of perturbation can set off: a collision in a doorway after the lights
# went out is not the lights' doing, and its latency is not theirs.
ANSWERS = {
    "lights_off": frozenset({DARK_AHEAD, LOCALIZATION_LOST}),
    "sensor_fail": frozenset({COMPONENT_OFFLINE, LOCALIZATION_LOST, INSTRUCTION_FAILED}),
    "node_kill": frozenset({COMPONENT_OFFLINE, LOCALIZATION_LOST, INSTRUCTION_FAILED}),
    "obstacle_place": frozenset({OBSTACLE, INSTRUCTION_FAILED}),
    "battery_set": frozenset({LOW_BATTERY}),
}


COMPONENT_LOSSES = frozenset({"sensor_fail", "node_kill"})


@functools.cache
def _style() -> ArchitecturalStyle:
    return load_style()


def _configuration(configuration_id: str) -> Configuration:
    """The configuration named `configuration_id` (CP3 naming: its components, then the speed
    in cm/s)."""
    *names, speed = configuration_id.split("-")
    components = frozenset(names) & frozenset(_style().component_names)
    return Configuration(configuration_id, components, int(speed) / 100 if speed.isdigit() else math.nan)


def light_sensitive(configuration_id: str) -> bool:
    """Whether the configuration named `configuration_id` needs the building's light, by the
    style's rule: darkness can then set off its triggers, else it cannot."""
    return _style().is_light_sensitive(_configuration(configuration_id))


def drops(adaptation: Adaptation, component: str) -> bool:
    """Whether the adaptation leaves a configuration that uses `component` for one that does
    not: the answer to that component failing, whatever else the same plan answered (the
    manager folds an obstacle heard meanwhile into one plan, under the obstacle's trigger)."""
    return (component in _configuration(adaptation.old_configuration).components
            and component not in _configuration(adaptation.new_configuration).components)


def cause_of(adaptation: Adaptation, perturbations: Sequence[PerturbationRecord]) -> PerturbationRecord | None:
    """The perturbation an adaptation answers: the last accepted one applied at or before the
    observation that triggered it, of a kind that can set that trigger off (lights going out
    only for a robot that needs them: after a switch to the kinect, a later loss is not theirs),
    or a component lost that the adaptation stops using."""
    cause: PerturbationRecord | None = None
    for record in perturbations:
        kind = record.perturbation.kind
        triggered = adaptation.trigger in ANSWERS.get(kind, frozenset()) and (
            kind != "lights_off" or light_sensitive(adaptation.old_configuration)) and (
            record.t <= adaptation.observed_at_s)
        dropped = kind in COMPONENT_LOSSES and drops(adaptation, record.perturbation.target) and (
            record.t <= adaptation.stamp_s)
        if record.accepted and (triggered or dropped) and (cause is None or record.t >= cause.t):
            cause = record
    return cause


def summarize(record: RunRecord) -> Outcome:
    """The outcome of a run."""
    last = record.trajectory[-1] if record.trajectory else None
    error = math.dist((last.x, last.y), record.target_xy) if last is not None else None
    state = record.mission
    declared = state is not None and state.state == "reached"
    reached = declared and error is not None and error <= REACH_TOLERANCE_M
    if declared and not reached:
        message = (f"the manager declared the target reached, but the robot is {error:.2f} m from "
                   f"{record.target}" if error is not None else "the manager declared the target reached, "
                   "but no position was recorded")
    else:
        message = state.message if state is not None else ""
    end = state.t if mission_ended(state) and state is not None else record.end_t
    adaptations = []
    for a in record.adaptations:
        cause = cause_of(a, record.perturbations)
        where = position_at(record.trajectory, a.stamp_s)
        adaptations.append(AdaptationOutcome(
            t=a.stamp_s, trigger=a.trigger, detail=a.detail, mode=a.mode, old_configuration=a.old_configuration,
            new_configuration=a.new_configuration, old_path=a.old_path, new_path=a.new_path,
            plan_status=a.plan_status, planning_latency_s=a.planning_time_s,
            detection_latency_s=(a.observed_at_s - cause.t) if cause is not None else None,
            perturbation=cause.perturbation.describe() if cause is not None else "",
            decision_latency_s=a.stamp_s - a.observed_at_s,
            adaptation_latency_wall_s=_adaptation_latency(a, cause, record),
            x=where.x if where is not None else None, y=where.y if where is not None else None))
    return Outcome(
        reached=reached, mission_state=state.state if state is not None else "", message=message,
        final_position_error_m=error, mission_time_s=end - record.mission_start_t, energy_left_mwh=record.battery_mwh,
        harmful_collisions=sum(1 for c in record.collisions if c.harmful), collisions=len(record.collisions),
        adaptations=tuple(adaptations), perturbations=tuple(record.perturbations),
        stop_reason=record.stop_reason, restarts=dict(record.restarts), startup_wall_s=record.ready_wall_s,
        real_time_factor=_achieved_rtf(record), peak_rss_mb=record.peak_rss_mb)


def _adaptation_latency(adaptation: Adaptation, cause: PerturbationRecord | None,
                        record: RunRecord) -> float | None:
    started = record.plan_started_wall_s.get(adaptation.plan_id)
    if cause is None or cause.wall_s is None or started is None:
        return None
    return started - cause.wall_s


def _achieved_rtf(record: RunRecord) -> float | None:
    if record.mission_start_wall_s is None or record.end_wall_s is None:
        return None
    wall = record.end_wall_s - record.mission_start_wall_s
    return (record.end_t - record.mission_start_t) / wall if wall > 0 else None


def _path(path: Sequence[str]) -> str:
    return " -> ".join(path) if path else "-"


def describe(outcome: Outcome, target: str) -> str:
    """The outcome as the lines `coadapt run` prints."""
    error = f"{outcome.final_position_error_m:.2f} m" if outcome.final_position_error_m is not None else "unknown"
    energy = f"{outcome.energy_left_mwh:.0f} mWh" if outcome.energy_left_mwh is not None else "unknown"
    lines = [
        f"{'REACHED' if outcome.reached else 'NOT REACHED'} {target}: final position error {error}, "
        f"mission time {outcome.mission_time_s:.1f} s, energy left {energy}, "
        f"harmful collisions {outcome.harmful_collisions} (of {outcome.collisions})",
        f"stopped: {outcome.stop_reason}" + (f" ({outcome.message})" if outcome.message else ""),
    ]
    for p in outcome.perturbations:
        verdict = "applied" if p.accepted else "REJECTED"
        lines.append(f"perturbation t={p.t:.1f} s {p.perturbation.describe()}: {verdict} by {p.handled_by}"
                     + (f" ({p.message})" if p.message else ""))
    if not outcome.adaptations:
        lines.append("adaptations: none")
    for i, a in enumerate(outcome.adaptations, 1):
        detection = f"{a.detection_latency_s:.2f} s after {a.perturbation}" if a.detection_latency_s is not None \
            else "no perturbation before it"
        lines.append(f"adaptation {i} t={a.t:.1f} s trigger {a.trigger}" + (f" ({a.detail})" if a.detail else "")
                     + f", {a.mode}, plan {a.plan_status}")
        lines.append(f"    configuration {a.old_configuration or '-'} -> {a.new_configuration or '-'}")
        lines.append(f"    path {_path(a.old_path)}  =>  {_path(a.new_path)}")
        first = (f"; first command of the new plan {a.adaptation_latency_wall_s:.2f} s (wall) after the perturbation"
                 if a.adaptation_latency_wall_s is not None else "")
        lines.append(f"    detection {detection}; decision {a.decision_latency_s:.2f} s after the observation; "
                     f"planning {a.planning_latency_s * 1000:.0f} ms{first}")
    for name, count in sorted(outcome.restarts.items()):
        if count:
            lines.append(f"restarted {name} {count} time{'s' if count != 1 else ''}")
    if outcome.startup_wall_s is not None:
        rtf = f"{outcome.real_time_factor:.1f}x real time" if outcome.real_time_factor is not None else "unknown"
        memory = f", {outcome.peak_rss_mb:.0f} MB resident at most" if outcome.peak_rss_mb is not None else ""
        lines.append(f"stack: up in {outcome.startup_wall_s:.1f} s, ran at {rtf}{memory}")
    return "\n".join(lines)
