"""The mission as a state machine, without ROS: the adaptation manager's node feeds it events
(observations, planner answers, executor feedback, results and status, clock ticks) and carries
out the commands it returns (ask for a plan, send an instruction graph, publish an adaptation).

start → bring-up (navigation and the start configuration's components enabled in the style's
order, its speed set) → initial plan → execute → on a trigger, re-plan from the last waypoint a
completed MoveAbsH reached with what the models know (mode `none` never re-plans; `arch-only`
keeps the remaining path; `coadapt` may change both) and send the new graph, which preempts the
old → reached when the executor succeeds on the final vertex at the target; failed when no plan
exists or the executor fails with no way on. A trigger seen while the robot reconfigures waits
until the reconfiguration block is over (the planner needs a configuration that is running).

Resume: `begin` is given what a (re)started manager can read, the executor's latched status and
the last mission status (with the plan's graph when it is known), and continues from the last
completed instruction: follows a plan the executor is still running; re-sends the rest of a plan
it is not running (from the vertex after the last completed one); re-plans from the last waypoint
when the graph is not known. With the executor's status alone (a latched topic's last value goes
with the process that published it, so a restarted manager never reads its own), it re-plans from
the last waypoint that status names, in the configuration the components are seen running, and
skips the bring-up. An executor that restarts under a running manager gets the rest of the plan.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace

from adaptation_manager.analysis.triggers import (
    COMPONENT_OFFLINE,
    DARK_AHEAD,
    EXECUTOR_RESTARTED,
    INITIAL,
    INSTRUCTION_FAILED,
    LOCALIZATION_LOST,
    MODES,
    OBSTACLE,
    RESUMED,
    PlanView,
    Trigger,
    Triggers,
)
from adaptation_manager.knowledge.architecture import ArchitecturalStyle, Configuration
from adaptation_manager.knowledge.runtime_model import ModelOperation, Observation, RuntimeModel, edge_text
from adaptation_manager.planning.service import OK, InstructionRecord, PlanAnswer, PlanQuery, arg_text, preference_of

STARTING, EXECUTING, ADAPTING, REACHED, FAILED = "starting", "executing", "adapting", "reached", "failed"
IDLE, RUNNING, SUCCEEDED = "idle", "running", "succeeded"
NAVIGATION = "navigation"
MAX_FAILURES_WITHOUT_PROGRESS = 3  # consecutive failed plans with no waypoint reached in between
# A bring-up that failed with its components not known offline (a lost reply, a slow start) is
# sent again this many times before planning goes on without it: a plan reconfigures from the
# start configuration and would not enable what the bring-up left off.
BRINGUP_RETRIES = 2


@dataclass(frozen=True)
class MissionSpec:
    start: str
    target: str
    configuration: str
    preference: str = "favor-timeliness"
    mode: str = "coadapt"
    deadline_s: float | None = None  # sim time the robot must arrive by
    battery_planning: bool = True  # plan with the observed charge (and adapt when it runs short)
    battery_capacity_mwh: float = math.inf


def check_spec(spec: MissionSpec, model: RuntimeModel, configurations: dict[str, Configuration],
               preferences: Iterable[str]) -> MissionSpec:
    """`spec` if the mission can run on this map; ValueError naming the parameter and value."""
    for name, waypoint in (("start", spec.start), ("target", spec.target)):
        if waypoint not in model.world.waypoints:
            raise ValueError(f"{name}: unknown waypoint {waypoint!r} in map {model.world.name!r}")
    if spec.start == spec.target:
        raise ValueError(f"target: the robot starts at {spec.target!r} already")
    if spec.configuration not in configurations:
        raise ValueError(f"configuration: unknown configuration {spec.configuration!r} "
                         f"(known: {', '.join(configurations)})")
    known = list(preferences)
    if preference_of(spec.preference) not in known:
        raise ValueError(f"preference: unknown preference {spec.preference!r} "
                         f"(known: {', '.join(f'favor-{p}' for p in known)})")
    if spec.mode not in MODES:
        raise ValueError(f"adaptation: unknown mode {spec.mode!r} (known: {', '.join(MODES)})")
    if spec.deadline_s is not None and not (math.isfinite(spec.deadline_s) and spec.deadline_s > 0):
        raise ValueError(f"deadline_s: must be 0 (none) or a positive sim time in seconds, got {spec.deadline_s}")
    return spec


@dataclass(frozen=True)
class ExecutionRecord:
    """coadapt_msgs/ExecutionStatus: the executor's latched state."""

    plan_id: str
    state: str
    last_completed_vertex: int = 0
    last_waypoint: str = ""
    message: str = ""


@dataclass(frozen=True)
class ExecutionResult:
    """The result of an ExecuteInstructions goal."""

    plan_id: str
    outcome: str
    success: bool
    last_completed_vertex: int = 0
    failed_vertex: int = 0
    failed_action: str = ""
    message: str = ""


@dataclass(frozen=True)
class Feedback:
    plan_id: str
    vertex: int
    action: str
    state: str  # START | SUCCESS | FAILED
    message: str = ""


@dataclass(frozen=True)
class MissionRecord:
    """coadapt_msgs/MissionStatus, plus the plan's graph when whoever holds the record knows it."""

    state: str
    start: str
    target: str
    configuration: str
    path: tuple[str, ...]
    last_waypoint: str
    plan_id: str
    message: str = ""
    instructions: tuple[InstructionRecord, ...] = ()


@dataclass(frozen=True)
class SendGoal:
    plan_id: str
    instructions: tuple[InstructionRecord, ...]
    start_vertex: int = 0


@dataclass(frozen=True)
class RequestPlan:
    query: PlanQuery
    trigger: Trigger


@dataclass(frozen=True)
class Adaptation:
    """coadapt_msgs/AdaptationEvent: one decision to adapt and what came of it."""

    trigger: str
    detail: str
    mode: str
    old_configuration: str
    new_configuration: str
    old_path: tuple[str, ...]
    new_path: tuple[str, ...]
    plan_status: str
    plan_id: str
    planning_time_s: float
    observed_at_s: float
    stamp_s: float


Command = SendGoal | RequestPlan | Adaptation


@dataclass
class ActivePlan:
    """A graph the executor runs (a plan, or the bring-up), and how far it has got."""

    plan_id: str
    instructions: tuple[InstructionRecord, ...]
    path: tuple[str, ...]
    configuration: str  # what runs once its reconfiguration block is over
    time_s: float = math.nan
    consumed_mwh: float = math.nan
    last_completed_vertex: int = 0
    block_started: bool = False  # the executor started the reconfiguration block
    seen_running: bool = False  # the executor's status showed it running (so idle means a restart)
    following: bool = False  # resumed without our own goal: results come from the status

    @property
    def is_bringup(self) -> bool:
        return not self.path

    @property
    def reconfiguring(self) -> bool:
        """Inside the reconfiguration block: started, its closing SetReconfiguring(0) not done.
        Read from progress, which only grows, so feedback arriving out of order cannot wedge it."""
        end = next((i.id for i in self.instructions if i.action == "SetReconfiguring" and i.args[:1] == ("0",)), 0)
        started = self.block_started or any(
            i.action == "SetReconfiguring" and i.args[:1] == ("1",) and i.id <= self.last_completed_vertex
            for i in self.instructions)
        return started and self.last_completed_vertex < end

    def vertex(self, vertex_id: int) -> InstructionRecord | None:
        for instruction in self.instructions:
            if instruction.id == vertex_id:
                return instruction
        return None

    def waypoint_after(self, vertex_id: int) -> str:
        """The waypoint the last MoveAbsH up to `vertex_id` reached ("" when none)."""
        reached = ""
        for instruction in self.instructions:
            if instruction.id > vertex_id:
                break
            if instruction.waypoint:
                reached = instruction.waypoint
        return reached

    def vertex_reaching(self, waypoint: str) -> int:
        """The MoveAbsH vertex that drives to `waypoint` (0 when none)."""
        return next((i.id for i in self.instructions if i.waypoint == waypoint), 0)


def bringup_graph(style: ArchitecturalStyle, configuration: Configuration) -> tuple[InstructionRecord, ...]:
    """Enable navigation, then the configuration's components in the style's safe order, then
    set its speed."""
    actions: list[tuple[str, tuple[str, ...]]] = [("Enable", (NAVIGATION,))]
    actions += [("Enable", (c,)) for c in style.enable_order if configuration.enables(c)]
    actions.append(("SetSpeed", (arg_text(configuration.speed_mps),)))
    vertices = [InstructionRecord(i, action, args, i + 1) for i, (action, args) in enumerate(actions, start=1)]
    vertices.append(InstructionRecord(len(actions) + 1, "End", (), 0))
    return tuple(vertices)


def path_length_m(model: RuntimeModel, path: tuple[str, ...]) -> float:
    return sum(model.world.edge(a, b).distance_m for a, b in itertools.pairwise(path))


@dataclass
class MissionControl:
    spec: MissionSpec
    style: ArchitecturalStyle
    configurations: dict[str, Configuration]
    model: RuntimeModel
    instance: str = "m"  # prefix of this manager's plan ids
    triggers: Triggers = field(init=False)
    phase: str = STARTING
    active: ActivePlan | None = None
    planning: Trigger | None = None  # the trigger of the plan request in flight
    asked: tuple[PlanQuery, int] | None = None  # that request's query, and the localization losses it knew
    pending: Trigger | None = None  # a trigger waiting for the reconfiguration block to end
    failures_without_progress: int = 0
    bringup_retries: int = 0
    message: str = "waiting for the planner and the executor"
    now_s: float = 0.0
    log: list[str] = field(default_factory=list)
    _plans: itertools.count[int] = field(default_factory=lambda: itertools.count(1))

    def __post_init__(self) -> None:
        if self.spec.mode not in MODES:
            raise ValueError(f"adaptation: unknown mode {self.spec.mode!r} (known: {', '.join(MODES)})")
        self.triggers = Triggers(self.style, self.spec.deadline_s, self.spec.battery_planning)

    # ---- what the node publishes ---------------------------------------------------------------

    def status(self) -> MissionRecord:
        if self.phase in (REACHED, FAILED):
            state = self.phase
        elif self.planning is not None and self.planning.kind != INITIAL:
            state = ADAPTING
        elif self.active is not None and not self.active.is_bringup:
            state = EXECUTING
        else:
            state = STARTING
        plan = self.active if self.active is not None and not self.active.is_bringup else None
        return MissionRecord(
            state=state, start=self.spec.start, target=self.spec.target, configuration=self.model.configuration,
            path=plan.path if plan else (), last_waypoint=self.model.location,
            plan_id=plan.plan_id if plan else "", message=self.message,
            instructions=plan.instructions if plan else ())

    def drain_log(self) -> list[str]:
        lines, self.log = self.log, []
        return lines

    @property
    def done(self) -> bool:
        return self.phase in (REACHED, FAILED)

    # ---- start and resume --------------------------------------------------------------------

    def begin(self, now_s: float, execution: ExecutionRecord | None = None,
              mission: MissionRecord | None = None) -> list[Command]:
        """Start the mission, or resume the one `mission` describes."""
        self.now_s = now_s
        if mission is not None and self._resumable(mission):
            return self._resume(mission, execution)
        if mission is not None:
            self._say(f"not resuming mission status {mission.state} {mission.start}->{mission.target}: "
                      "another mission or over")
        elif execution is not None and execution.plan_id and execution.state != IDLE \
                and not execution.plan_id.startswith(f"{self.instance}-"):
            return self._resume_from_execution(execution)
        return self._bring_up()

    def _bring_up(self) -> list[Command]:
        configuration = self.configurations[self.spec.configuration]
        again = f"-{self.bringup_retries + 1}" if self.bringup_retries else ""
        self.active = ActivePlan(f"{self.instance}-bringup{again}", bringup_graph(self.style, configuration), (),
                                 configuration.id)
        self.phase = EXECUTING
        self.message = f"bringing up {configuration.id}"
        self._say(f"bring-up: {self.message}")
        return [SendGoal(self.active.plan_id, self.active.instructions)]

    def _resumable(self, mission: MissionRecord) -> bool:
        return (mission.start == self.spec.start and mission.target == self.spec.target
                and mission.state not in (REACHED, FAILED) and bool(mission.plan_id) and bool(mission.path))

    def _resume(self, mission: MissionRecord, execution: ExecutionRecord | None) -> list[Command]:
        plan = ActivePlan(mission.plan_id, mission.instructions, mission.path, mission.configuration)
        same = execution is not None and execution.plan_id == mission.plan_id
        last_vertex = execution.last_completed_vertex if same and execution is not None else 0
        location = (execution.last_waypoint if same and execution is not None and execution.last_waypoint
                    else mission.last_waypoint) or mission.path[0]
        if not same and plan.instructions:
            last_vertex = plan.vertex_reaching(location)
        plan.last_completed_vertex = last_vertex
        self._apply(self.model.set_location(location, self.now_s))
        self._apply(self.model.set_configuration(mission.configuration, self.now_s))
        self.active = plan
        self.phase = EXECUTING
        if same and execution is not None and execution.state == RUNNING:
            plan.following = plan.seen_running = True
            self.message = f"resumed: following {plan.plan_id} from {location}"
            self._say(self.message)
            return []
        if same and execution is not None and execution.state == SUCCEEDED:
            return self._finished(plan)
        if plan.instructions:
            self.message = f"resumed: re-sending {plan.plan_id} from vertex {last_vertex + 1}"
            self._say(self.message)
            return [SendGoal(plan.plan_id, plan.instructions, last_vertex + 1)]
        trigger = Trigger(RESUMED, (RESUMED, plan.plan_id),
                          "resumed without the plan's graph: re-planning from the last waypoint", self.now_s)
        return self._replan(trigger)

    def _resume_from_execution(self, execution: ExecutionRecord) -> list[Command]:
        """No mission record (it went with the process that published it), but the executor ran a
        plan of an earlier manager: the robot is mid-mission and its components are up. Plan from
        the last waypoint that plan reached, in the configuration the components show."""
        location = execution.last_waypoint if execution.last_waypoint in self.model.world.waypoints \
            else self.spec.start
        self._apply(self.model.set_location(location, self.now_s))
        observed = self._observed_configuration()
        if observed != self.model.configuration:
            self._apply(self.model.set_configuration(observed, self.now_s))
        if location == self.spec.target and execution.state == SUCCEEDED:
            self.phase = REACHED
            self.message = f"reached {self.spec.target} (resumed)"
            self._say(f"mission: {self.message}")
            return []
        self.phase = EXECUTING
        trigger = Trigger(RESUMED, (RESUMED, execution.plan_id),
                          f"resumed after {execution.plan_id} ({execution.state}) at {location}", self.now_s)
        return self._replan(trigger)

    def _observed_configuration(self) -> str:
        """The legal configuration whose components are the active ones (at the speed of the
        mission's configuration where there is a choice), else the model's."""
        active = frozenset(c for c, state in self.model.component_states.items()
                           if state == "active" and c in self.style.component_names)
        matches = [c for c in self.configurations.values() if c.components == active]
        if not matches:
            return self.model.configuration
        wanted = self.configurations[self.spec.configuration].speed_mps
        return min(matches, key=lambda c: abs(c.speed_mps - wanted)).id

    # ---- events ------------------------------------------------------------------------------

    def tick(self, now_s: float) -> list[Command]:
        """Time passes (the deadline can slip out of reach)."""
        self.now_s = max(self.now_s, now_s)
        return self._assess()

    def on_observation(self, observation: Observation) -> list[ModelOperation]:
        """Apply an observation to the models (ObservationError if it is malformed); call
        `assess` next."""
        self.now_s = max(self.now_s, observation.stamp_s)
        operations = self.model.apply(observation, self._current_edge())
        for operation in operations:
            self._say(f"model: {operation}")
        return operations

    def assess(self) -> list[Command]:
        return self._assess()

    def on_goal_response(self, plan_id: str, accepted: bool, message: str = "") -> list[Command]:
        if accepted or self.active is None or plan_id != self.active.plan_id:
            return []
        return self.on_result(ExecutionResult(plan_id, "rejected", False, message=message or "goal rejected"))

    def on_feedback(self, feedback: Feedback) -> list[Command]:
        plan = self.active
        if plan is None or feedback.plan_id != plan.plan_id or self.done:
            return []
        instruction = plan.vertex(feedback.vertex)
        if instruction is None:
            return []
        if feedback.state == "START" and instruction.action == "SetReconfiguring" and instruction.args[:1] == ("1",):
            plan.block_started = True
        if feedback.state == "SUCCESS":
            self._progress(plan, feedback.vertex)
        return self._assess()

    def on_execution_status(self, execution: ExecutionRecord) -> list[Command]:
        plan = self.active
        if plan is None or self.done:
            return []
        if execution.plan_id == plan.plan_id:
            if execution.state == RUNNING:
                plan.seen_running = True
            self._progress(plan, execution.last_completed_vertex)
            if plan.following and execution.state not in (IDLE, RUNNING):
                return self.on_result(ExecutionResult(plan.plan_id, execution.state, execution.state == SUCCEEDED,
                                                      execution.last_completed_vertex, message=execution.message))
            return self._assess()
        if execution.state == IDLE and plan.seen_running:
            return self._executor_restarted(plan)
        return []

    def on_executor_back(self) -> list[Command]:
        """The executor process died and a new one beats (the liveness probe said so): whatever
        it was given died with it, even a plan it never reported running (killed during the
        bring-up), so the unfinished plan goes to the new one."""
        plan = self.active
        if plan is None or self.done:
            return []
        return self._executor_restarted(plan)

    def on_result(self, result: ExecutionResult) -> list[Command]:
        plan = self.active
        if plan is None or result.plan_id != plan.plan_id or self.done:
            return []  # a preempted goal's answer, or one of a plan already given up
        self._progress(plan, result.last_completed_vertex)
        if plan.is_bringup:
            if not result.success:
                failure = f"bring-up {result.outcome} at vertex {result.failed_vertex} {result.failed_action}: " \
                          f"{result.message}"
                # a component known offline will not come up: planning goes round it
                down = self.model.offline & self.configurations[self.spec.configuration].components
                if self.bringup_retries < BRINGUP_RETRIES and not down:
                    self.bringup_retries += 1
                    self._say(f"{failure}; bringing up again ({self.bringup_retries} of {BRINGUP_RETRIES})")
                    return self._bring_up()
                self._say(f"{failure}; planning with what the models know")
            return self._replan(Trigger(INITIAL, (INITIAL,), "initial plan", self.now_s))
        if result.success:
            return self._finished(plan)
        failure = f"vertex {result.failed_vertex} {result.failed_action}: {result.outcome} {result.message}".rstrip()
        self._say(f"plan {plan.plan_id} failed: {failure}")
        if result.failed_action == "MoveAbsH" and "blocked" in result.message:
            edge = self._current_edge()
            if edge is not None:
                self._apply(self.model.add_obstacle(frozenset(edge), self.now_s))
        if self.spec.mode == "none":
            return self._fail(f"the executor failed ({failure}) and adaptation is off")
        self.failures_without_progress += 1
        if self.failures_without_progress > MAX_FAILURES_WITHOUT_PROGRESS:
            return self._fail(f"the executor failed {self.failures_without_progress} times without reaching a "
                              f"waypoint (last: {failure})")
        view = replace(self._view(plan), failure=failure, failure_stamp_s=self.now_s)
        trigger = self.triggers.decide(self.model, view) or Trigger(
            INSTRUCTION_FAILED, (INSTRUCTION_FAILED, plan.plan_id, failure), failure, self.now_s)
        return self._replan(trigger)  # mid-block: from the configuration before it

    def on_plan(self, answer: PlanAnswer) -> list[Command]:
        trigger, self.planning = self.planning, None
        if trigger is None or self.done:
            return []
        old = self.active if self.active is not None and not self.active.is_bringup else None
        old_configuration = self.model.configuration
        old_path = self._remaining(old) if old else ()
        plan_status = answer.status if answer.status in (OK, "no_solution") else "error"
        if answer.status != OK:
            event = self._event(trigger, old_configuration, old_configuration, old_path, old_path, plan_status, "",
                                answer.planning_time_s)
            self._say(f"planner answered {answer.status}: {answer.message}")
            still_running = trigger.kind not in (INSTRUCTION_FAILED, EXECUTOR_RESTARTED, RESUMED)
            if old is not None and still_running:
                self.message = f"no better plan ({answer.status}: {answer.message}); keeping {old.plan_id}"
                return [event, *self._assess()]
            return [event, *self._fail(f"no plan ({answer.status}): {answer.message}")]
        instructions = answer.instructions
        if old is not None and len(old_path) > 1 and len(answer.path) > 1 and answer.path[1] != old_path[1]:
            instructions = self._back_to_start(instructions, answer.path)
        if old is not None:
            candidate = ActivePlan("", instructions, answer.path, answer.configuration, answer.time_s,
                                   answer.consumed_mwh)
            missed = [t for t in self.triggers.new(self.model, self._view(candidate)) if not self._knew(t)]
            if missed:  # the model changed while the planner worked: its plan is out of date already
                self._say(f"decision: the plan for {trigger.kind} did not know that {missed[0].detail}: "
                          "planning again before it runs")
                self.triggers.handled.update(t.fact for t in missed)
                return self._replan(missed[0])
        plan = ActivePlan(f"{self.instance}-{next(self._plans)}", instructions, answer.path,
                          answer.configuration, answer.time_s, answer.consumed_mwh)
        self.active = plan
        self.phase = EXECUTING
        self.triggers.known(self.model, self._view(plan), self._knew)
        self.message = (f"{'initial plan' if trigger.kind == INITIAL else trigger.kind}: {plan.plan_id} "
                        f"{answer.configuration} via {' '.join(answer.path)}")
        self._say(f"decision: {self.message}")
        event = self._event(trigger, old_configuration, answer.configuration, old_path, answer.path, OK,
                            plan.plan_id, answer.planning_time_s)
        return [event, SendGoal(plan.plan_id, plan.instructions)]

    # ---- internals ---------------------------------------------------------------------------

    def _knew(self, trigger: Trigger) -> bool:
        """Whether the query of the plan just answered carried the fact behind `trigger`."""
        if self.asked is None:
            return True
        query, lost_episodes = self.asked
        edge = trigger.fact[1] if len(trigger.fact) > 1 else ""
        if trigger.kind == COMPONENT_OFFLINE:
            return edge in query.offline
        if trigger.kind == DARK_AHEAD:
            return edge in {edge_text(frozenset(e)) for e in query.dark_edges}
        if trigger.kind == OBSTACLE:
            return edge in {edge_text(frozenset(e)) for e in query.blocked_edges}
        if trigger.kind == LOCALIZATION_LOST:
            return int(edge) <= lost_episodes
        return True

    def _back_to_start(self, instructions: tuple[InstructionRecord, ...],
                       path: tuple[str, ...]) -> tuple[InstructionRecord, ...]:
        """The robot may be part-way along the edge the old plan drove, and the new path leaves
        by another: drive back to the waypoint the plan starts from first, rather than cut
        across from mid-edge (the planner knows only waypoints and their edges)."""
        here, there = (self.model.world.waypoints[w].position for w in path[:2])
        speed = self.configurations[self.model.configuration].speed_mps
        heading = math.atan2(there.y - here.y, there.x - here.x)
        back = InstructionRecord(1, "MoveAbsH", (arg_text(here.x), arg_text(here.y), arg_text(speed),
                                                 arg_text(heading), path[0]), 2)
        self._say(f"decision: the new path leaves {path[0]} towards {path[1]}: driving back to {path[0]} first")
        return (back, *(InstructionRecord(i.id + 1, i.action, i.args, i.next + 1 if i.next else 0)
                        for i in instructions))

    def _say(self, line: str) -> None:
        self.log.append(line)

    def _apply(self, operation: ModelOperation) -> None:
        self._say(f"model: {operation}")

    def _progress(self, plan: ActivePlan, vertex_id: int) -> None:
        """The executor completed everything up to `vertex_id` of `plan`."""
        if vertex_id <= plan.last_completed_vertex:
            return
        for instruction in plan.instructions:
            if plan.last_completed_vertex < instruction.id <= vertex_id:
                self._completed(plan, instruction)
        plan.last_completed_vertex = vertex_id

    def _completed(self, plan: ActivePlan, instruction: InstructionRecord) -> None:
        if instruction.waypoint and instruction.waypoint != self.model.location:
            self._apply(self.model.set_location(instruction.waypoint, self.now_s))
            self.failures_without_progress = 0
        elif instruction.action == "SetReconfiguring" and instruction.args[:1] == ("0",):
            if plan.configuration != self.model.configuration:
                self._apply(self.model.set_configuration(plan.configuration, self.now_s))
        elif plan.is_bringup and instruction.action == "End" and plan.configuration != self.model.configuration:
            self._apply(self.model.set_configuration(plan.configuration, self.now_s))

    def _remaining(self, plan: ActivePlan) -> tuple[str, ...]:
        path = plan.path
        if self.model.location in path:
            return path[path.index(self.model.location):]
        return path

    def _current_edge(self) -> tuple[str, str] | None:
        """The edge the robot drives along now: from its last waypoint to the next of the plan."""
        plan = self.active
        if plan is None or plan.is_bringup or self.done:
            return None
        remaining = self._remaining(plan)
        return (remaining[0], remaining[1]) if len(remaining) > 1 else None

    def _view(self, plan: ActivePlan) -> PlanView:
        remaining = self._remaining(plan)
        share = 1.0
        total = path_length_m(self.model, plan.path)
        if total > 0:
            share = path_length_m(self.model, remaining) / total
        energy = plan.consumed_mwh * share if math.isfinite(plan.consumed_mwh) else None
        arrival = self.now_s + plan.time_s * share if math.isfinite(plan.time_s) else None
        configuration = self.configurations[self.model.configuration]
        return PlanView(plan.plan_id, configuration, remaining, energy, arrival)

    def _assess(self) -> list[Command]:
        plan = self.active
        if plan is None or plan.is_bringup or self.done or self.planning is not None:
            return []
        if self.pending is None:
            trigger = self.triggers.decide(self.model, self._view(plan))
            if trigger is None:
                return []
            if self.spec.mode == "none":
                self._say(f"trigger {trigger.kind} ({trigger.detail}): adaptation is off, keeping {plan.plan_id}")
                return []
            self.pending = trigger
            if plan.reconfiguring:
                self._say(f"trigger {trigger.kind} waits for the reconfiguration to end")
        if plan.reconfiguring:
            return []
        if self.model.location == self.spec.target:
            self.pending = None
            return []  # already there: the executor's result ends the mission
        trigger, self.pending = self.pending, None
        return self._replan(trigger)

    def _replan(self, trigger: Trigger) -> list[Command]:
        """Ask for a plan from the last waypoint with everything the models know."""
        plan = self.active if self.active is not None and not self.active.is_bringup else None
        initial = trigger.kind == INITIAL
        mode = "coadapt"
        current_path: tuple[str, ...] = ()
        if not initial and plan is not None and self.spec.mode in ("arch-only", "none"):
            mode, current_path = "arch-only", self._remaining(plan)
        model = self.model
        battery = math.nan
        if self.spec.battery_planning and model.battery_mwh is not None:
            battery = min(model.battery_mwh, self.spec.battery_capacity_mwh)
        query = PlanQuery(
            start=model.location, target=self.spec.target, configuration=model.configuration,
            preference=self.spec.preference, mode=mode, offline=tuple(sorted(model.offline)),
            dark_edges=tuple(_pair(e) for e in sorted(model.dark, key=sorted)),
            blocked_edges=tuple(_pair(e) for e in sorted(model.blocked, key=sorted)),
            current_path=current_path, battery_mwh=battery)
        self.planning, self.asked = trigger, (query, model.lost_episodes)
        self.message = f"planning ({trigger.kind}: {trigger.detail}) from {model.location}"
        self._say(f"decision: {self.message}, mode {mode}")
        return [RequestPlan(query, trigger)]

    def _executor_restarted(self, plan: ActivePlan) -> list[Command]:
        start_vertex = plan.last_completed_vertex + 1
        self.message = f"executor restarted: re-sending {plan.plan_id} from vertex {start_vertex}"
        self._say(f"decision: {self.message}")
        plan.seen_running = False
        plan.following = False
        trigger = Trigger(EXECUTOR_RESTARTED, (EXECUTOR_RESTARTED, plan.plan_id, str(start_vertex)),
                          self.message, self.now_s)
        commands: list[Command] = []
        if not plan.is_bringup:
            path = self._remaining(plan)
            commands.append(self._event(trigger, self.model.configuration, self.model.configuration, path, path,
                                        OK, plan.plan_id, 0.0))
        commands.append(SendGoal(plan.plan_id, plan.instructions, start_vertex))
        return commands

    def _finished(self, plan: ActivePlan) -> list[Command]:
        reached = plan.waypoint_after(plan.last_completed_vertex) or self.model.location
        if reached != self.model.location:
            self._apply(self.model.set_location(reached, self.now_s))
        if self.model.location == self.spec.target:
            self.phase = REACHED
            self.message = f"reached {self.spec.target}"
            self._say(f"mission: {self.message}")
            return []
        return self._fail(f"the executor finished {plan.plan_id} at {self.model.location}, not at {self.spec.target}")

    def _fail(self, why: str) -> list[Command]:
        self.phase = FAILED
        self.message = why
        self._say(f"mission failed: {why}")
        return []

    def _event(self, trigger: Trigger, old_configuration: str, new_configuration: str, old_path: tuple[str, ...],
               new_path: tuple[str, ...], status: str, plan_id: str, planning_time_s: float) -> Adaptation:
        return Adaptation(trigger.kind, trigger.detail, self.spec.mode, old_configuration, new_configuration,
                          old_path, new_path, status, plan_id, planning_time_s, trigger.observed_at_s, self.now_s)


def _pair(edge: frozenset[str]) -> tuple[str, str]:
    a, b = sorted(edge)
    return (a, b)
