"""Checking instruction graphs: CP3's own files and examples, our planner's graphs both ways
round, what the robot cannot do refused by vertex and action, and the safe order of changes."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from adaptation_manager.execution.graph_check import (
    Activate,
    Deactivate,
    MoveTo,
    Nothing,
    Program,
    Reconfiguring,
    SetSpeed,
    VertexSpec,
    check_cp3_text,
    check_vertices,
)
from adaptation_manager.execution.graph_errors import InstructionGraphError
from adaptation_manager.execution.instruction_graph import build_instruction_graph
from adaptation_manager.knowledge.architecture import ArchitecturalStyle
from adaptation_manager.planning.planner import Planner, PlanRequest
from world_description import Point, load_map
from world_description.resources import default_map_path, shared_cp3_dir

CP3 = shared_cp3_dir()
RAW = CP3 / "raw"
needs_cp3 = pytest.mark.skipif(not (CP3 / "instruction_graph_format.json").exists(),
                               reason="CP3 reference data (shared/data/cp3) not present")
POSITIONS = {"a": Point(0.0, 0.0), "b": Point(10.0, 0.0), "c": Point(10.0, 5.0)}


def cp3_example(name: str) -> str:
    examples = json.loads((CP3 / "instruction_graph_format.json").read_text(encoding="utf-8"))["examples"]
    value = examples[name]
    return str(value["instructions"] if isinstance(value, dict) else value)


def kinds(program: Program) -> list[tuple[int, str]]:
    return [(s.vertex, s.operation.describe()) for s in program.steps]


# --- CP3's own graphs ------------------------------------------------------------------------------

@needs_cp3
def test_cp3s_move_file_runs(style: ArchitecturalStyle) -> None:
    program = check_cp3_text((RAW / "ig_action_client_src_instructions_moveAbsHeading.ig").read_text(), style)
    assert program.steps[0].operation == MoveTo(19.8, 69.0, 0.7, 3.14)
    assert (program.start_vertex, program.end_vertex, program.order) == (1, 2, (1, 2))


@needs_cp3
def test_cp3s_phase_one_plan_is_refused_at_its_first_vertex_the_robot_cannot_perform(
        style: ArchitecturalStyle) -> None:
    with pytest.raises(InstructionGraphError) as caught:
        check_cp3_text((RAW / "ig_action_client_src_instructions_complex-plan.ig").read_text(), style)
    error = caught.value
    assert (error.vertex, error.failed_action, error.line) == (15, "SetLocalizationFidelity", 2)
    assert str(error).startswith("line 2, column 10: vertex 15: SetLocalizationFidelity(0): "
                                 "SetLocalizationFidelity is not an action this robot can perform")
    # the others are named too, in the order they would have run
    assert "(and 3 more: vertex 16: Forward(5.00, 0.35): Forward is not an action this robot can perform; " \
           "vertex 17: SetLocalizationFidelity(2): " in str(error)


@needs_cp3
def test_cp3s_path_from_its_instruction_database_is_three_moves(style: ArchitecturalStyle) -> None:
    program = check_cp3_text(cp3_example("cp3_path_l1_to_l5_from_instruction_db"), style)
    assert [(m.x, m.y, m.speed_mps) for m in program.moves] == [(-6.22, 0.0, 0.68), (-28.86, 0.0, 0.68),
                                                                (-47.03, 0.0, 0.68)]


@needs_cp3
def test_rainbows_reconfiguration_runs_with_arucos_marker_detection(style: ArchitecturalStyle) -> None:
    program = check_cp3_text(cp3_example("cp3_reconfiguration_then_move (Rainbow unit test)"), style)
    assert kinds(program)[:5] == [
        (1, "deactivate laserscan_nodelet"), (2, "deactivate kinect"), (3, "activate camera"),
        (4, "activate headlamp"), (5, "activate marker_recognizer, aruco")]
    assert program.steps[0].feedback("START") == "1:KillNodes(%laserscanNodelet%):START"
    assert len(program.moves) == 2 and program.notes == ()


@needs_cp3
@pytest.mark.parametrize(("example", "vertex", "expected"), [
    ("phase1_complex", 15, "SetLocalizationFidelity is not an action this robot can perform"),
    # written loosely in the format's notes: Move takes five numbers in CP3's grammar
    ("conditional", 1, "Move takes 5 arguments, got 2"),
])
def test_cp3s_other_examples_are_refused(style: ArchitecturalStyle, example: str, vertex: int,
                                         expected: str) -> None:
    with pytest.raises(InstructionGraphError, match=f"vertex {vertex}: .*{expected}"):
        check_cp3_text(cp3_example(example), style)


# --- our planner's graphs ------------------------------------------------------------------------

def assert_same_program(ours: Program, text: Program) -> None:
    """The same steps; the text form rounds numbers (2 decimals, headings 4) and has no waypoint names."""
    assert [s.vertex for s in ours.steps] == [s.vertex for s in text.steps]  # actions: Disable vs KillNodes
    for a, b in zip(ours.steps, text.steps, strict=True):
        if isinstance(a.operation, MoveTo):
            assert isinstance(b.operation, MoveTo)
            assert b.operation.waypoint == ""
            assert (b.operation.x, b.operation.y, b.operation.speed_mps) == pytest.approx(
                (a.operation.x, a.operation.y, a.operation.speed_mps), abs=0.005)
            assert b.operation.heading == pytest.approx(a.operation.heading, abs=5e-5)
        else:
            assert a.operation == b.operation
    assert (ours.start_vertex, ours.end_vertex, ours.order) == (text.start_vertex, text.end_vertex, text.order)


def test_a_built_graph_reads_back_from_its_cp3_text_as_the_same_program(style: ArchitecturalStyle) -> None:
    primitives = [("disable", "laserscan_nodelet"), ("disable", "kinect"), ("enable", "lidar"),
                  ("set_speed", "0.68")]
    graph = build_instruction_graph(["a", "b", "c"], POSITIONS, 0.35, "b", primitives)
    ours = check_vertices(graph.vertices, style)
    assert kinds(ours) == [
        (1, "move to (10, 0) (b) at 0.35 m/s, heading 0 rad"), (2, "reconfiguring on"),
        (3, "deactivate laserscan_nodelet"), (4, "deactivate kinect"), (5, "activate lidar"),
        (6, "set speed 0.68 m/s"), (7, "reconfiguring off"),
        (8, f"move to (10, 5) (c) at 0.68 m/s, heading {math.pi / 2:g} rad")]
    assert_same_program(ours, check_cp3_text(graph.to_cp3_text(), style))


def test_a_real_plans_graph_reads_back_the_same_and_is_already_safe(style: ArchitecturalStyle) -> None:
    planner = Planner(load_map(default_map_path()), style=style)
    try:
        plan = planner.plan(PlanRequest(start="w28", target="w33", configuration="amcl-kinect-68",
                                        offline=("kinect",), paths=3))
    finally:
        planner.close()
    assert plan.instruction_graph is not None
    ours = check_vertices(plan.instruction_graph.vertices, style)
    assert ours.notes == () and ours.activated == ("lidar",) and ours.deactivated == ("laserscan_nodelet",)
    assert [m.waypoint for m in ours.moves] == list(plan.path[1:])
    assert_same_program(ours, check_cp3_text(plan.instruction_graph.to_cp3_text(), style))


def test_our_vertices_as_the_instruction_message_carries_them_args_as_text(style: ArchitecturalStyle) -> None:
    program = check_vertices([
        VertexSpec(1, "SetSpeed", ("0.24",), 2),
        VertexSpec(2, "MoveAbsH", ("-6.22", "1e1", "0.24", "-3.14159", "l3"), 3),
        VertexSpec(3, "Deadline", ("120",), 4),
        VertexSpec(4, "End", (), 0)], style)
    assert [s.operation.to_json() for s in program.steps] == [
        {"do": "set_speed", "speed_mps": 0.24},
        {"do": "move", "x": -6.22, "y": 10.0, "speed_mps": 0.24, "heading": -3.14159, "waypoint": "l3"},
        {"do": "deadline", "seconds": 120.0}]
    assert program.end_vertex == 4


# --- refused graphs --------------------------------------------------------------------------------

def V(ident: int, action: str, *args: Any, next: int | None = None) -> VertexSpec:
    return VertexSpec(ident, action, args, next if next is not None or action == "End" else ident + 1)


END2 = V(2, "End")
BAD_VERTICES: list[tuple[list[VertexSpec], str]] = [
    ([], r"^an instruction graph needs at least one vertex$"),
    ([V(0, "End")], r"^a vertex id must be a positive integer, got 0$"),
    ([V(1, "SetSpeed", "0.3"), V(1, "End")], r"^vertex 1: is defined twice$"),
    ([V(1, "SetSpeed", "0.3", next=9), END2], r"^vertex 1: SetSpeed\(0.3\): jumps to vertex 9, which does not exist"),
    ([V(1, "SetSpeed", "0.3", next=3), END2, V(3, "End")],
     r"^vertex 2: end: cannot be reached from the start vertex 1$"),
    ([V(1, "SetSpeed", "0.3"), V(2, "SetSpeed", "0.4", next=1)],
     r"^vertex 2: SetSpeed\(0.4\): the graph loops through 1 -> 2 -> 1 and never reaches 'end' \(and 1 more: "
     r"no 'end' can be reached from the start vertex 1\)$"),
    ([V(1, "SetSpeed", "1.5"), END2],
     r"^vertex 1: SetSpeed\(1.5\): the speed must be above 0 and at most 1 m/s, got 1.5$"),
    ([V(1, "SetSpeed", "0"), END2], r"^vertex 1: SetSpeed\(0\): the speed must be above 0 and at most 1 m/s, got 0$"),
    ([V(1, "SetSpeed", "nan"), END2], r"^vertex 1: SetSpeed\(nan\): the speed must be a number, got 'nan'$"),
    ([V(1, "SetSpeed", "1e999"), END2], r"^vertex 1: SetSpeed\(1e999\): the speed must be a finite number, got 1e999$"),
    ([V(1, "SetSpeed", "fast"), END2], r"^vertex 1: SetSpeed\(fast\): the speed must be a number, got 'fast'$"),
    ([V(1, "SetSpeed"), END2], r"^vertex 1: SetSpeed\(\): SetSpeed takes 1 argument, got 0$"),
    ([V(1, "MoveAbsH", "1", "2", "0.3"), END2], r"^vertex 1: MoveAbsH\(1, 2, 0.3\): MoveAbsH takes 4 or 5 arguments"),
    ([V(1, "MoveAbsH", "1", "2", "0.3", "x"), END2],
     r"^vertex 1: MoveAbsH\(1, 2, 0.3, x\): the heading must be a number"),
    ([V(1, "MoveAbsH", 1.0, 2.0, 0.3, 0.0, 7), END2], r"^vertex 1: .*: the waypoint name must be a string, got 7$"),
    ([V(1, "Enable", "sonar"), END2], r"^vertex 1: Enable\(sonar\): unknown component 'sonar' \(known: lidar, kinect,"),
    ([V(1, "SetReconfiguring", "2"), END2], r"^vertex 1: SetReconfiguring\(2\): the flag must be 1 .* or 0 .*, got 2$"),
    ([V(1, "Deadline", "-1"), END2], r"^vertex 1: Deadline\(-1\): the deadline must be 0 s or later, got -1$"),
    ([V(1, "SetSensor", "SONAR", "on"), END2],
     r"^vertex 1: SetSensor\(SONAR, on\): unknown sensor 'SONAR' \(known: LIDAR, KINECT, CAMERA, HEADLAMP\)$"),
    ([V(1, "SetSensor", "LIDAR", "maybe"), END2], r"^vertex 1: SetSensor\(LIDAR, maybe\): the state must be on or off"),
    ([V(1, "StartNodes", "gmapping"), END2], r"^vertex 1: StartNodes\(gmapping\): unknown node 'gmapping' \(known: "),
    ([V(1, "Fly", "1"), END2], r"^vertex 1: Fly\(1\): unknown action 'Fly' \(known: Enable, Disable,"),
    ([V(1, "Say", "hello"), END2], r"^vertex 1: Say\(hello\): Say is not an action this robot can perform"),
    ([V(1, "Charge", "10"), END2], r"^vertex 1: Charge\(10\): Charge is not an action this robot can perform"),
    ([V(1, "End", next=2), END2], r"^vertex 1: End\(\): End has no next vertex, got next 2$"),
    ([V(1, "End", "x")], r"^vertex 1: End\(x\): End takes no arguments$"),
    ([V(1, "SetSpeed", "0.3", next=0), END2],
     r"^vertex 1: SetSpeed\(0.3\): needs a next vertex \(only End has none\)$"),
]


@pytest.mark.parametrize(("vertices", "message"), BAD_VERTICES)
def test_a_bad_graph_of_our_vertices_is_refused_naming_vertex_and_action(
        style: ArchitecturalStyle, vertices: list[VertexSpec], message: str) -> None:
    with pytest.raises(InstructionGraphError, match=message):
        check_vertices(vertices, style)


BAD_TEXT = [
    ("P(V(1, do MoveAbsH(1, 2, 0.3, 0) until Visible(%door%) then 2), V(2, end)::nil)",
     r"^line 1, column 11: vertex 1: MoveAbsH\(1, 2, 0.3, 0\): conditions \('until Visible\(%door%\)'\) "
     r"are not supported$"),
    ("P(V(1, if Visible(%door%) then 2 else 3), V(2, end)::V(3, end)::nil)",
     r"^line 1, column 3: vertex 1: if Visible\(%door%\): conditions \('if'\) are not supported"),
    ("P(V(1, goto 2), V(2, goto 1)::V(3, end)::nil)",
     r"^line 1, column 17: vertex 2: goto 1: the graph loops through 1 -> 2 -> 1 and never reaches 'end' \(and 2 "
     r"more: vertex 3: end: cannot be reached from the start vertex 1; no 'end' can be reached from the start "
     r"vertex 1\)$"),
    ("P(V(1, do MoveAbsH(1, 2, 1.5, 0) then 2), V(2, end)::nil)",
     r"^line 1, column 11: vertex 1: MoveAbsH\(1, 2, 1.5, 0\): the speed must be above 0 and at most 1 m/s"),
    ("P(V(1, do SetReconfiguring(1) then 2),\nV(2, end)::\nV(2, end)::nil)",
     r"^line 3, column 1: vertex 2: is defined twice \(first at line 2\)$"),
    ("P(V(1, do StartNodes(%laserscan%) then 2), V(2, end)::nil)",
     r"^line 1, column 11: vertex 1: StartNodes\(%laserscan%\): unknown node 'laserscan'"),
    ("P(V(1, do SetCP1Config(3) then 2), V(2, end)::nil)",
     r"^line 1, column 11: vertex 1: SetCP1Config\(3\): SetCP1Config is not an action this robot can perform"),
]


@pytest.mark.parametrize(("text", "message"), BAD_TEXT)
def test_a_bad_cp3_graph_is_refused_naming_line_vertex_and_action(
        style: ArchitecturalStyle, text: str, message: str) -> None:
    with pytest.raises(InstructionGraphError, match=message):
        check_cp3_text(text, style)


# --- CP3's node ids and sensors ----------------------------------------------------------------------

def test_cp3s_ids_name_our_components_and_its_map_servers_do_nothing(style: ArchitecturalStyle) -> None:
    program = check_cp3_text(
        "P(V(1, do KillNodes(%AMCL%) then 2), V(2, do StartNodes(%mapServerObs%) then 3)::"
        "V(3, do SetSensor(%Cameras%, %ON%) then 4)::V(4, do StartNodes(%aruco%) then 5)::V(5, end)::nil)", style)
    assert [s.operation for s in program.steps] == [
        Deactivate(("amcl",)), Nothing("CP3's mapServerObs is folded into the localization components here"),
        Activate(("camera",)), Activate(("marker_recognizer", "aruco"))]


def test_aruco_is_only_aruco_when_the_graph_manages_marker_recognition_itself(style: ArchitecturalStyle) -> None:
    program = check_cp3_text("P(V(1, do StartNodes(%marker_recognizer%) then 2), "
                             "V(2, do StartNodes(%aruco%) then 3)::V(3, end)::nil)", style)
    assert [s.operation for s in program.steps] == [Activate(("marker_recognizer",)), Activate(("aruco",))]


# --- the safe order ------------------------------------------------------------------------------

def test_an_unsafe_order_is_put_right_and_said(style: ArchitecturalStyle) -> None:
    program = check_vertices([
        V(1, "SetReconfiguring", "1"),
        V(2, "Disable", "kinect"), V(3, "Disable", "laserscan_nodelet"),  # producer before its subscriber
        V(4, "Enable", "aruco"), V(5, "Enable", "marker_recognizer"), V(6, "Enable", "camera"),
        V(7, "SetReconfiguring", "0"), V(8, "End")], style)
    assert [s.vertex for s in program.steps] == [1, 3, 2, 6, 5, 4, 7]
    assert program.notes == ("vertices 2, 3, 4, 5, 6 run as 3, 2, 6, 5, 4: producers are activated before their "
                             "subscribers and deactivated after them",)
    assert program.reordered == ((1, 6),)


def test_a_safe_order_is_kept_as_written_even_where_the_style_would_list_it_otherwise(
        style: ArchitecturalStyle) -> None:
    # lidar and headlamp do not depend on each other: either order is safe
    program = check_vertices([V(1, "Enable", "headlamp"), V(2, "Enable", "lidar"),
                              V(3, "Disable", "amcl"), V(4, "End")], style)
    assert [s.vertex for s in program.steps] == [1, 2, 3] and program.notes == ()


def test_a_headlamp_waits_for_its_camera(style: ArchitecturalStyle) -> None:
    program = check_vertices([V(1, "Enable", "headlamp"), V(2, "Enable", "camera"), V(3, "End")], style)
    assert [s.vertex for s in program.steps] == [2, 1]


def test_blocks_end_at_anything_that_is_not_a_component_change(style: ArchitecturalStyle) -> None:
    # amcl before lidar, but a move between them: two blocks, each safe on its own
    program = check_vertices([V(1, "Enable", "amcl"), V(2, "MoveAbsH", "1", "0", "0.3", "0"),
                              V(3, "Enable", "lidar"), V(4, "End")], style)
    assert [s.vertex for s in program.steps] == [1, 2, 3] and program.notes == ()


def test_changes_of_one_component_keep_their_order(style: ArchitecturalStyle) -> None:
    program = check_vertices([V(1, "Enable", "amcl"), V(2, "Disable", "amcl"), V(3, "Enable", "lidar"),
                              V(4, "End")], style)
    # amcl must wait for lidar; its disabling stays after its enabling
    assert [s.vertex for s in program.steps] == [3, 1, 2]


# --- resuming --------------------------------------------------------------------------------------

def test_a_resumed_run_starts_at_its_vertex_or_at_the_beginning_of_a_reordered_block(
        style: ArchitecturalStyle) -> None:
    program = check_vertices([V(1, "MoveAbsH", "1", "0", "0.3", "0"), V(2, "Enable", "amcl"),
                              V(3, "Enable", "lidar"), V(4, "MoveAbsH", "2", "0", "0.3", "0"), V(5, "End")], style)
    assert [s.vertex for s in program.steps] == [1, 3, 2, 4]
    assert [s.vertex for s in program.steps_from(0)] == [1, 3, 2, 4]
    assert [s.vertex for s in program.steps_from(4)] == [4]
    assert [s.vertex for s in program.steps_from(3)] == [3, 2, 4]  # within the reordered block: all of it
    assert program.steps_from(5) == ()
    with pytest.raises(InstructionGraphError, match=r"^vertex 9: start_vertex 9 is not a vertex on the way"):
        program.steps_from(9)


def test_goto_vertices_are_on_the_way_but_run_nothing(style: ArchitecturalStyle) -> None:
    program = check_cp3_text("P(V(1, goto 3), V(3, do SetSpeed(0.5) then 2)::V(2, end)::nil)", style)
    assert program.order == (1, 3, 2) and [s.vertex for s in program.steps] == [3]
    assert program.steps[0].operation == SetSpeed(0.5)
    assert [s.vertex for s in program.steps_from(3)] == [3]


def test_the_program_as_json_and_as_text(style: ArchitecturalStyle, tmp_path: Path) -> None:
    program = check_vertices([V(1, "SetReconfiguring", "1"), V(2, "Enable", "lidar"),
                              V(3, "MoveAbsH", "1", "2", "0.3", "0", "w2"), V(4, "End")], style)
    data = program.to_json()
    assert data["steps"][0] == {"vertex": 1, "action": "SetReconfiguring", "text": "SetReconfiguring(1)",
                                "do": "reconfiguring", "active": True}
    assert data["activates"] == ["lidar"] and data["moves"][0]["waypoint"] == "w2"
    assert program.steps[0].operation == Reconfiguring(True)
    lines = program.describe()
    assert lines[0] == "4 vertices on the way from 1 to end 4, 3 steps (vertices)"
    assert lines[-2:] == ["activates: lidar; deactivates: nothing", "moves: 1: w2"]
    assert program.steps[2].feedback("FAILED", "blocked") == "3:MoveAbsH(1, 2, 0.3, 0, w2):FAILED: blocked"
