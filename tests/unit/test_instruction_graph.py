"""Instruction graphs: vertex order, where the reconfiguration block goes, the CP3 text form."""

from __future__ import annotations

import math

import pytest

from adaptation_manager.execution.instruction_graph import build_instruction_graph
from world_description import Point

POSITIONS = {"a": Point(0.0, 0.0), "b": Point(10.0, 0.0), "c": Point(10.0, 5.0)}


def test_plain_path_is_one_move_per_waypoint_then_end() -> None:
    graph = build_instruction_graph(["a", "b", "c"], POSITIONS, 0.35, None, [])
    assert [v.action for v in graph.vertices] == ["MoveAbsH", "MoveAbsH", "End"]
    first, second, _ = graph.vertices
    assert first.args[:3] == (10.0, 0.0, 0.35) and first.args[3] == pytest.approx(0.0)
    assert second.args[3] == pytest.approx(math.pi / 2)
    assert [v.next for v in graph.vertices] == [2, 3, None]
    assert graph.to_cp3_text() == (
        "P(V(1, do MoveAbsH(10.00, 0.00, 0.35, 0.0000) then 2),\n"
        "V(2, do MoveAbsH(10.00, 5.00, 0.35, 1.5708) then 3)::\n"
        "V(3, end)::\nnil)"
    )


def test_reconfiguration_is_bracketed_where_it_happens_and_sets_later_speeds() -> None:
    primitives = [("disable", "laserscan_nodelet"), ("disable", "kinect"), ("enable", "lidar"),
                  ("set_speed", "0.68")]
    graph = build_instruction_graph(["a", "b", "c"], POSITIONS, 0.35, "b", primitives)
    assert [v.action for v in graph.vertices] == [
        "MoveAbsH", "SetReconfiguring", "Disable", "Disable", "Enable", "SetSpeed", "SetReconfiguring",
        "MoveAbsH", "End"]
    assert graph.vertices[0].args[2] == 0.35
    assert graph.vertices[7].args[2] == 0.68
    text = graph.to_cp3_text()
    assert "do SetReconfiguring(1) then 3" in text
    assert "do KillNodes(%laserscan_nodelet%) then 4" in text
    assert "do SetSensor(%KINECT%, %off%) then 5" in text
    assert "do SetSensor(%LIDAR%, %on%) then 6" in text
    assert "do SetReconfiguring(0) then 8" in text


def test_json_form_lists_vertices_and_the_cp3_text() -> None:
    graph = build_instruction_graph(["a", "b"], POSITIONS, 0.24, "a", [("enable", "amcl")])
    data = graph.to_json()
    assert data["vertices"][1] == {"id": 2, "action": "Enable", "args": ["amcl"], "next": 3}
    assert "StartNodes(%amcl%)" in data["cp3"]
