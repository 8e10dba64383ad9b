"""The mission state machine with the real planner answering its requests: bring-up, the initial
plan, re-plans on triggers in each mode (observations → operations → triggers → requests →
graphs), failures, executor restarts, and resuming from the latched records."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import pytest

from adaptation_manager.analysis.mission import (
    Adaptation,
    Command,
    ExecutionRecord,
    ExecutionResult,
    Feedback,
    MissionControl,
    MissionRecord,
    MissionSpec,
    RequestPlan,
    SendGoal,
)
from adaptation_manager.knowledge.architecture import ArchitecturalStyle
from adaptation_manager.knowledge.runtime_model import Observation, RuntimeModel
from adaptation_manager.planning.planner import Planner
from adaptation_manager.planning.service import PlanAnswer, PlanQuery, answer
from world_description import WorldMap, load_map
from world_description.resources import default_map_path

START, TARGET, CONFIG = "w28", "w26", "amcl-kinect-35"


@pytest.fixture(scope="module")
def world() -> WorldMap:
    return load_map(default_map_path())


@pytest.fixture(scope="module")
def planner(world: WorldMap, style: ArchitecturalStyle) -> Iterator[Planner]:
    with Planner(world, style=style) as planner:
        yield planner


@dataclass
class Mission:
    """A MissionControl with the real planner answering its plan requests."""

    control: MissionControl
    planner: Planner
    goals: list[SendGoal] = field(default_factory=list)
    requests: list[RequestPlan] = field(default_factory=list)
    events: list[Adaptation] = field(default_factory=list)

    def run(self, commands: list[Command]) -> list[Command]:
        """Carry the commands out: plan requests are answered at once (and their answers fed
        back); returns every command issued on the way."""
        issued: list[Command] = []
        queue = list(commands)
        while queue:
            command = queue.pop(0)
            issued.append(command)
            if isinstance(command, SendGoal):
                self.goals.append(command)
            elif isinstance(command, Adaptation):
                self.events.append(command)
            else:
                self.requests.append(command)
                queue.extend(self.control.on_plan(answer(self.planner, command.query)))
        return issued

    @property
    def goal(self) -> SendGoal:
        return self.goals[-1]

    def succeed(self, vertex: int) -> list[Command]:
        goal = self.goal
        action = next(i.action for i in goal.instructions if i.id == vertex)
        return self.run(self.control.on_feedback(Feedback(goal.plan_id, vertex, action, "SUCCESS")))

    def drive_to(self, waypoint: str) -> None:
        """The executor completes the goal's vertices up to the MoveAbsH reaching `waypoint`."""
        goal = self.goal
        for instruction in goal.instructions:
            if instruction.id < goal.start_vertex or instruction.id <= done_vertex(self.control):
                continue
            self.succeed(instruction.id)
            if instruction.waypoint == waypoint:
                return
        raise AssertionError(f"{waypoint} is not on {goal.plan_id}")

    def observe(self, observation: Observation) -> list[Command]:
        self.control.on_observation(observation)
        return self.run(self.control.assess())

    def start(self) -> None:
        """Bring-up, then the initial plan."""
        self.run(self.control.begin(0.0))
        bringup = self.goal
        self.run(self.control.on_result(ExecutionResult(bringup.plan_id, "succeeded", True,
                                                        bringup.instructions[-1].id)))


def done_vertex(control: MissionControl) -> int:
    """The last vertex the control knows completed of its graph."""
    return control.active.last_completed_vertex if control.active is not None else 0


def make_mission(planner: Planner, style: ArchitecturalStyle, world: WorldMap, mode: str = "coadapt",
                 **spec: object) -> Mission:
    model = RuntimeModel(style, world, location=START, configuration=CONFIG)
    configurations = {c.id: c for c in planner.configuration_space}
    control = MissionControl(MissionSpec(START, TARGET, CONFIG, mode=mode, **spec),  # type: ignore[arg-type]
                             style, configurations, model, instance="t")
    return Mission(control, planner)


@pytest.fixture
def mission(planner: Planner, style: ArchitecturalStyle, world: WorldMap) -> Mission:
    return make_mission(planner, style, world)


def test_bringup_enables_navigation_and_the_configuration_in_order_then_sets_its_speed(mission: Mission) -> None:
    commands = mission.run(mission.control.begin(0.0))
    assert len(commands) == 1 and isinstance(commands[0], SendGoal)
    assert [(i.id, i.action, i.args, i.next) for i in commands[0].instructions] == [
        (1, "Enable", ("navigation",), 2), (2, "Enable", ("kinect",), 3), (3, "Enable", ("laserscan_nodelet",), 4),
        (4, "Enable", ("amcl",), 5), (5, "SetSpeed", ("0.35",), 6), (6, "End", (), 0)]
    assert mission.control.status().state == "starting"


def test_the_initial_plan_follows_the_bringup(mission: Mission) -> None:
    mission.start()
    request = mission.requests[0].query
    assert (request.start, request.target, request.configuration, request.mode) == (START, TARGET, CONFIG, "coadapt")
    assert math.isnan(request.battery_mwh)
    assert [e.trigger for e in mission.events] == ["initial"]
    plan = mission.goal
    assert plan.plan_id == "t-1" and plan.start_vertex == 0
    status = mission.control.status()
    assert (status.state, status.plan_id, status.path[0], status.path[-1]) == ("executing", "t-1", START, TARGET)
    assert mission.events[0].new_path == status.path and mission.events[0].old_path == ()


def test_a_failed_bringup_still_plans_with_what_the_models_know(mission: Mission) -> None:
    mission.run(mission.control.begin(0.0))
    mission.observe(Observation("component", "/kinect", "offline", stamp_s=0.5))
    mission.run(mission.control.on_result(ExecutionResult("t-bringup", "failed", False, 1, 2, "Enable", "kinect")))
    assert mission.requests[0].query.offline == ("kinect",)
    assert mission.goal.plan_id == "t-1"
    assert "kinect" not in mission.events[0].new_configuration


def test_progress_moves_the_location_and_the_reconfiguration_block_the_configuration(mission: Mission) -> None:
    mission.start()
    path = mission.control.status().path
    mission.drive_to(path[2])
    status = mission.control.status()
    assert status.last_waypoint == path[2]
    assert status.configuration == mission.events[0].new_configuration
    assert f"set_location {path[1]}" in mission.control.model.history


def test_kinect_offline_replans_from_the_last_waypoint_without_it(mission: Mission) -> None:
    mission.start()
    path = mission.control.status().path
    mission.drive_to(path[1])
    commands = mission.observe(Observation("component", "/kinect", "offline", stamp_s=12.5))
    kinds = [type(c).__name__ for c in commands]
    assert kinds == ["RequestPlan", "Adaptation", "SendGoal"]
    query = mission.requests[-1].query
    assert (query.start, query.offline, query.mode) == (path[1], ("kinect",), "coadapt")
    event = mission.events[-1]
    assert (event.trigger, event.observed_at_s, event.plan_status) == ("component_offline", 12.5, "ok")
    assert "kinect" in event.old_configuration and "kinect" not in event.new_configuration
    assert event.old_path == path[1:] and event.new_path[0] == path[1]
    goal = mission.goal
    assert goal.plan_id == "t-2" and goal.start_vertex == 0
    assert not any(i.args[:1] == ("kinect",) and i.action == "Enable" for i in goal.instructions)
    # the same fact again adapts no more
    assert mission.observe(Observation("component", "/kinect", "offline", stamp_s=13.0)) == []
    assert mission.observe(Observation("component", "/kinect", "finalized", stamp_s=14.0)) == []


def test_with_adaptation_off_the_robot_keeps_its_plan(planner: Planner, style: ArchitecturalStyle,
                                                     world: WorldMap) -> None:
    mission = make_mission(planner, style, world, mode="none")
    mission.start()
    assert mission.observe(Observation("component", "/kinect", "offline", stamp_s=3.0)) == []
    assert [g.plan_id for g in mission.goals] == ["t-bringup", "t-1"]
    assert "adaptation is off" in " ".join(mission.control.drain_log())
    mission.run(mission.control.on_result(ExecutionResult("t-1", "failed", False, 4, 5, "MoveAbsH", "lost")))
    assert mission.control.status().state == "failed"


def test_arch_only_keeps_the_remaining_path(planner: Planner, style: ArchitecturalStyle, world: WorldMap) -> None:
    mission = make_mission(planner, style, world, mode="arch-only")
    mission.start()
    path = mission.control.status().path
    mission.drive_to(path[2])
    mission.observe(Observation("component", "/kinect", "offline", stamp_s=3.0))
    query = mission.requests[-1].query
    assert (query.mode, query.current_path) == ("arch-only", path[2:])
    assert mission.events[-1].new_path == path[2:]


@pytest.mark.parametrize(("observation", "trigger", "field_name", "value"), [
    (Observation("lighting", state="changed", items=("w13|w14",), stamp_s=4.0), None, "dark_edges",
     (("w13", "w14"),)),
    (Observation("collision", "box", "harmful", 0.5, stamp_s=4.0), "obstacle", "blocked_edges", None),
    (Observation("localization", "amcl", "lost", 9.0, stamp_s=4.0), "localization_lost", "start", None),
    (Observation("battery", state="low", value=100.0, stamp_s=4.0), "low_battery", "battery_mwh", 100.0),
])
def test_each_trigger_replans_with_its_fact(planner: Planner, style: ArchitecturalStyle, world: WorldMap,
                                            observation: Observation, trigger: str | None, field_name: str,
                                            value: object) -> None:
    mission = make_mission(planner, style, world)
    mission.start()
    path = mission.control.status().path
    mission.drive_to(path[1])
    mission.observe(observation)
    if trigger is None:  # darkness alone: the kinect needs no light
        assert len(mission.requests) == 1
        assert mission.control.model.dark
        return
    assert mission.events[-1].trigger == trigger
    query = mission.requests[-1].query
    if field_name == "blocked_edges":  # the edge the robot was on when it hit
        assert [set(e) for e in query.blocked_edges] == [{path[1], path[2]}]
    elif value is not None:
        assert getattr(query, field_name) == value
    else:
        assert query.start == path[1]


def test_dark_ahead_of_a_camera_replans_to_light_or_another_sensor(planner: Planner, style: ArchitecturalStyle,
                                                                   world: WorldMap) -> None:
    model = RuntimeModel(style, world, location=START, configuration="aruco-camera-35")
    control = MissionControl(MissionSpec(START, TARGET, "aruco-camera-35"), style,
                             {c.id: c for c in planner.configuration_space}, model, instance="t")
    mission = Mission(control, planner)
    mission.run(control.begin(0.0))  # the camera runs, no light of its own; plan with it kept
    mission.run(control.on_result(ExecutionResult("t-bringup", "succeeded", True, 99)))
    path = control.status().path
    assert style.is_light_sensitive(planner.configuration(control.status().configuration))
    edge = f"{path[-2]}|{path[-1]}"
    mission.observe(Observation("lighting", state="changed", items=(edge,), stamp_s=2.0))
    event = mission.events[-1]
    assert (event.trigger, event.observed_at_s) == ("dark_ahead", 2.0)
    assert [set(e) for e in mission.requests[-1].query.dark_edges] == [{path[-2], path[-1]}]


def test_a_trigger_during_reconfiguration_waits_for_its_end(mission: Mission) -> None:
    mission.start()
    goal = mission.goal
    first = goal.instructions[0]
    assert (first.action, first.args) == ("SetReconfiguring", ("1",))
    mission.run(mission.control.on_feedback(Feedback(goal.plan_id, 1, "SetReconfiguring", "START")))
    assert mission.observe(Observation("component", "/amcl", "offline", stamp_s=1.0)) == []
    end = next(i.id for i in goal.instructions if i.action == "SetReconfiguring" and i.args == ("0",))
    for vertex in range(1, end):
        mission.succeed(vertex)
    assert len(mission.requests) == 1
    commands = mission.succeed(end)
    assert [type(c).__name__ for c in commands] == ["RequestPlan", "Adaptation", "SendGoal"]
    assert mission.requests[-1].query.configuration == mission.events[0].new_configuration


def test_reaching_the_target_ends_the_mission(mission: Mission) -> None:
    mission.start()
    goal = mission.goal
    mission.drive_to(TARGET)
    mission.run(mission.control.on_result(ExecutionResult(goal.plan_id, "succeeded", True,
                                                          goal.instructions[-1].id)))
    status = mission.control.status()
    assert (status.state, status.last_waypoint) == ("reached", TARGET)
    assert mission.observe(Observation("component", "/amcl", "offline")) == []


def test_a_stale_result_of_a_preempted_plan_is_ignored(mission: Mission) -> None:
    mission.start()
    mission.drive_to(mission.control.status().path[1])
    mission.observe(Observation("component", "/kinect", "offline", stamp_s=3.0))
    assert mission.run(mission.control.on_result(ExecutionResult("t-1", "preempted", False, 4))) == []
    assert mission.control.status().state == "executing"


def test_a_failed_instruction_replans_and_repeated_failures_end_the_mission(mission: Mission) -> None:
    mission.start()
    for attempt in range(1, 5):
        goal = mission.goal
        move = next(i for i in goal.instructions if i.action == "MoveAbsH")
        mission.run(mission.control.on_result(ExecutionResult(goal.plan_id, "failed", False, move.id - 1, move.id,
                                                              "MoveAbsH", "lost")))
        if attempt <= 3:
            assert mission.events[-1].trigger == "instruction_failed"
            assert mission.control.status().state == "executing"
    assert mission.control.status().state == "failed"
    assert "4 times" in mission.control.status().message


def test_a_blocked_move_marks_its_edge(mission: Mission) -> None:
    mission.start()
    goal = mission.goal
    move = next(i for i in goal.instructions if i.action == "MoveAbsH")
    mission.run(mission.control.on_result(ExecutionResult(goal.plan_id, "failed", False, move.id - 1, move.id,
                                                          "MoveAbsH", "blocked")))
    assert frozenset((START, move.waypoint)) in mission.control.model.blocked
    assert mission.requests[-1].query.blocked_edges


def test_no_initial_plan_fails_the_mission(planner: Planner, style: ArchitecturalStyle, world: WorldMap) -> None:
    mission = make_mission(planner, style, world)
    for component in ("lidar", "kinect", "camera"):
        mission.control.on_observation(Observation("component", f"/{component}", "offline"))
    mission.start()
    assert mission.control.status().state == "failed"
    assert mission.events[-1].plan_status == "no_solution"


def test_no_better_plan_keeps_the_running_one(mission: Mission) -> None:
    mission.start()
    mission.control.on_observation(Observation("component", "/kinect", "offline", stamp_s=2.0))
    commands = mission.control.assess()
    assert isinstance(commands[0], RequestPlan)
    mission.run(mission.control.on_plan(PlanAnswer("no_solution", "nothing fits")))
    assert mission.control.status().state == "executing"
    assert mission.control.status().plan_id == "t-1"
    assert mission.events[-1].plan_status == "no_solution"


def test_the_deadline_slipping_replans(planner: Planner, style: ArchitecturalStyle, world: WorldMap) -> None:
    mission = make_mission(planner, style, world, deadline_s=400.0)
    mission.start()
    assert mission.run(mission.control.tick(10.0)) == []
    commands = mission.run(mission.control.tick(390.0))
    assert mission.events[-1].trigger == "deadline_miss"
    assert any(isinstance(c, SendGoal) for c in commands)
    assert mission.run(mission.control.tick(395.0)) == []  # the new plan was made knowing it


def test_an_executor_restart_gets_the_rest_of_the_plan(mission: Mission) -> None:
    mission.start()
    goal = mission.goal
    mission.run(mission.control.on_execution_status(ExecutionRecord(goal.plan_id, "running", 0)))
    mission.drive_to(mission.control.status().path[2])
    done = done_vertex(mission.control)
    commands = mission.run(mission.control.on_execution_status(ExecutionRecord("", "idle")))
    assert isinstance(commands[-1], SendGoal)
    assert (commands[-1].plan_id, commands[-1].start_vertex) == (goal.plan_id, done + 1)
    assert mission.events[-1].trigger == "executor_restarted"


def test_idle_before_the_executor_took_the_goal_is_no_restart(mission: Mission) -> None:
    mission.start()
    assert mission.run(mission.control.on_execution_status(ExecutionRecord("", "idle"))) == []


def _record(mission: Mission) -> MissionRecord:
    return mission.control.status()


def test_resume_follows_a_plan_the_executor_still_runs(planner: Planner, style: ArchitecturalStyle,
                                                       world: WorldMap) -> None:
    first = make_mission(planner, style, world)
    first.start()
    path = first.control.status().path
    first.drive_to(path[3])
    record = _record(first)
    second = make_mission(planner, style, world)
    vertex = done_vertex(first.control)
    commands = second.run(second.control.begin(50.0, ExecutionRecord(record.plan_id, "running", vertex, path[3]),
                                               record))
    assert commands == []
    status = second.control.status()
    assert (status.state, status.last_waypoint, status.plan_id) == ("executing", path[3], record.plan_id)
    second.run(second.control.on_execution_status(ExecutionRecord(record.plan_id, "succeeded", 99, TARGET)))
    assert second.control.status().state == "reached"


@pytest.mark.parametrize("executor_restarted", [False, True])
def test_resume_resends_the_rest_of_a_plan_the_executor_dropped(planner: Planner, style: ArchitecturalStyle,
                                                                world: WorldMap, executor_restarted: bool) -> None:
    first = make_mission(planner, style, world)
    first.start()
    path = first.control.status().path
    first.drive_to(path[2])
    vertex = done_vertex(first.control)
    record = _record(first)
    execution = (ExecutionRecord("", "idle") if executor_restarted
                 else ExecutionRecord(record.plan_id, "failed", vertex, path[2]))
    second = make_mission(planner, style, world)
    commands = second.run(second.control.begin(50.0, execution, record))
    assert len(commands) == 1 and isinstance(commands[0], SendGoal)
    assert (commands[0].plan_id, commands[0].start_vertex) == (record.plan_id, vertex + 1)
    assert second.control.status().last_waypoint == path[2]


def test_resume_without_the_graph_replans_from_the_last_waypoint(planner: Planner, style: ArchitecturalStyle,
                                                                 world: WorldMap) -> None:
    first = make_mission(planner, style, world)
    first.start()
    path = first.control.status().path
    first.drive_to(path[2])
    record = _record(first)
    bare = MissionRecord(record.state, record.start, record.target, record.configuration, record.path,
                         record.last_waypoint, record.plan_id)
    second = make_mission(planner, style, world)
    second.run(second.control.begin(50.0, ExecutionRecord("", "idle"), bare))
    assert second.requests[-1].query.start == path[2]
    assert second.events[-1].trigger == "resumed"
    assert second.control.status().state == "executing"


def test_resume_from_the_executors_status_alone_plans_from_its_last_waypoint(
        planner: Planner, style: ArchitecturalStyle, world: WorldMap) -> None:
    """The manager's own record died with it: the executor's says where the robot got to, the
    components' observed states which configuration runs."""
    mission = make_mission(planner, style, world)
    for component, state in (("lidar", "active"), ("amcl", "active"), ("kinect", "inactive"), ("camera", "inactive")):
        mission.control.on_observation(Observation("component", f"/{component}", state))
    mission.run(mission.control.begin(40.0, ExecutionRecord("old-3", "running", 6, "w11")))
    query = mission.requests[-1].query
    assert (query.start, query.configuration) == ("w11", "amcl-lidar-35")
    assert mission.events[-1].trigger == "resumed"
    assert mission.goal.plan_id == "t-1"
    assert mission.goals[0].plan_id == "t-1"  # no bring-up: the components are up


def test_resume_after_the_executor_reached_the_target_is_done(planner: Planner, style: ArchitecturalStyle,
                                                              world: WorldMap) -> None:
    mission = make_mission(planner, style, world)
    assert mission.run(mission.control.begin(40.0, ExecutionRecord("old-3", "succeeded", 14, TARGET))) == []
    assert mission.control.status().state == "reached"


def test_feedback_out_of_order_does_not_wedge_the_reconfiguration_block(mission: Mission) -> None:
    mission.start()
    goal = mission.goal
    end = next(i.id for i in goal.instructions if i.action == "SetReconfiguring" and i.args == ("0",))
    mission.run(mission.control.on_execution_status(ExecutionRecord(goal.plan_id, "running", end)))
    mission.run(mission.control.on_feedback(Feedback(goal.plan_id, 1, "SetReconfiguring", "START")))  # late
    commands = mission.observe(Observation("component", "/amcl", "offline", stamp_s=1.0))
    assert [type(c).__name__ for c in commands] == ["RequestPlan", "Adaptation", "SendGoal"]


def test_another_missions_record_is_not_resumed(mission: Mission) -> None:
    other = MissionRecord("executing", "w1", "w7", CONFIG, ("w1", "w2"), "w1", "x-1")
    mission.run(mission.control.begin(0.0, None, other))
    assert mission.goal.plan_id == "t-bringup"
    done = MissionRecord("reached", START, TARGET, CONFIG, (START, "w8"), TARGET, "x-1")
    again = MissionControl(mission.control.spec, mission.control.style, mission.control.configurations,
                           mission.control.model, instance="u")
    assert isinstance(again.begin(0.0, None, done)[0], SendGoal)


def test_an_unknown_mode_is_refused(planner: Planner, style: ArchitecturalStyle, world: WorldMap) -> None:
    with pytest.raises(ValueError, match="adaptation: unknown mode 'sometimes'"):
        make_mission(planner, style, world, mode="sometimes")


def test_a_new_path_leaving_by_another_edge_first_drives_back_to_its_start(mission: Mission,
                                                                          world: WorldMap) -> None:
    """The mission sets off along the south corridor, w8-w1; the kinect dies past w8, and the
    lidar that replaces it cannot pass the fixed boxes of w4-w5 (the shipped statistics), so
    the new path leaves w8 by the north corridor: back to w8 first, facing w11."""
    mission.start()
    assert mission.control.status().path[:3] == (START, "w8", "w1")
    mission.drive_to("w8")  # and on towards w1
    mission.control.on_observation(Observation("component", "/kinect", "offline", stamp_s=3.0))
    request = mission.control.assess()
    assert isinstance(request[0], RequestPlan)
    got = answer(mission.planner, PlanQuery("w8", TARGET, CONFIG, offline=("kinect",)))
    assert got.path[:2] == ("w8", "w11")
    commands = mission.control.on_plan(got)
    goal = next(c for c in commands if isinstance(c, SendGoal))
    first, *rest = goal.instructions
    w8, w11 = world.waypoints["w8"].position, world.waypoints["w11"].position
    assert (first.id, first.action, first.waypoint, first.next) == (1, "MoveAbsH", "w8", 2)
    assert [float(a) for a in first.args[:4]] == pytest.approx(
        [w8.x, w8.y, 0.68, math.atan2(w11.y - w8.y, w11.x - w8.x)])
    assert [(i.id, i.action, i.args, i.next) for i in rest] == [
        (i.id + 1, i.action, i.args, i.next + 1 if i.next else 0) for i in got.instructions]
    assert mission.control.status().path == got.path


def test_a_new_path_on_the_same_edge_goes_straight_on(mission: Mission) -> None:
    """Localization lost past w8: the new plan keeps the south corridor, so the robot drives on
    to w1 rather than back to w8."""
    mission.start()
    mission.drive_to("w8")
    mission.observe(Observation("localization", "amcl", "lost", 9.0, stamp_s=3.0))
    assert mission.events[-1].new_path[:2] == ("w8", "w1")
    assert "w8" not in [i.waypoint for i in mission.goal.instructions]


def test_a_fact_that_arrives_while_the_planner_works_replans_before_the_plan_runs(mission: Mission) -> None:
    """amcl killed: its pose stops (localization lost) before the liveness probe says it is
    offline; the plan asked for on the loss did not know amcl was gone, so it never runs."""
    mission.start()
    path = mission.control.status().path
    mission.drive_to(path[1])
    goals = len(mission.goals)
    mission.control.on_observation(Observation("localization", "amcl", "lost", 9.0, stamp_s=12.0))
    [request] = mission.control.assess()
    assert isinstance(request, RequestPlan) and request.query.offline == ()
    mission.control.on_observation(Observation("component", "/amcl", "offline", stamp_s=12.2))
    assert mission.control.assess() == []  # one request at a time
    commands = mission.run(mission.control.on_plan(answer(mission.planner, request.query)))
    assert [type(c).__name__ for c in commands] == ["RequestPlan", "Adaptation", "SendGoal"]
    assert mission.requests[-1].query.offline == ("amcl",)
    assert len(mission.goals) == goals + 1 and "amcl" not in mission.events[-1].new_configuration
    assert mission.events[-1].trigger == "component_offline"


def test_a_bringup_that_failed_for_no_known_reason_is_sent_again_before_planning(mission: Mission) -> None:
    """amcl's lifecycle reply lost: no component is known offline, so the bring-up goes again
    (a plan from the start configuration would never enable amcl), then planning goes on."""
    mission.run(mission.control.begin(0.0))
    for attempt in ("t-bringup", "t-bringup-2", "t-bringup-3"):
        assert mission.goal.plan_id == attempt and not mission.requests
        mission.run(mission.control.on_result(ExecutionResult(attempt, "failed", False, 3, 4, "Enable",
                                                              "amcl/get_state did not answer within 5 s")))
    assert mission.requests and mission.goal.plan_id == "t-1"
    assert "bringing up again (2 of 2)" in "\n".join(mission.control.log)
