"""The planner as a service: queries → requests, every outcome an answer with a status, the graph
as text vertices, and the same plan `coadapt plan --json` prints."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator

import pytest

from adaptation_manager.knowledge.architecture import ArchitecturalStyle
from adaptation_manager.planning.planner import Planner
from adaptation_manager.planning.service import PlanQuery, answer, arg_text, consumed_from_json, to_plan_request
from world_description import load_map
from world_description.resources import default_map_path


@pytest.fixture(scope="module")
def planner(style: ArchitecturalStyle) -> Iterator[Planner]:
    with Planner(load_map(default_map_path()), style=style) as planner:
        yield planner


def test_a_query_becomes_the_planners_request(planner: Planner) -> None:
    request = to_plan_request(PlanQuery("w28", "w26", "amcl-kinect-35", "favor-safety", "arch-only", ("kinect",),
                                        (("w5", "w6"),), (("w8", "w11"),), ("w28", "w8"), 5000.0, 2.0), planner)
    assert (request.preference, request.mode, request.battery_mwh, request.timeout_s) == ("safety", "arch-only",
                                                                                          5000.0, 2.0)
    assert (request.offline, request.dark, request.obstacles, request.current_path) == (
        ("kinect",), (("w5", "w6"),), (("w8", "w11"),), ("w28", "w8"))
    plain = to_plan_request(PlanQuery("w28", "w26", preference="timeliness"), planner)
    assert (plain.preference, plain.mode, plain.battery_mwh, plain.timeout_s, plain.configuration) == (
        "timeliness", "coadapt", None, None, None)
    assert to_plan_request(PlanQuery("w28", "w26"), planner).preference == "timeliness"


def test_an_ok_answer_carries_the_plan_and_its_graph(planner: Planner) -> None:
    got = answer(planner, PlanQuery("w28", "w26", "amcl-kinect-35"))
    assert got.status == "ok", got.message
    data = json.loads(got.plan_json)
    assert data["map"] == "default-building"
    assert (got.configuration, list(got.path), got.start_configuration) == (
        data["configuration"], data["path"], "amcl-kinect-35")
    assert math.isclose(got.time_s, data["predicted"]["time_s"], rel_tol=1e-5)
    assert math.isclose(got.consumed_mwh, consumed_from_json(got.plan_json), rel_tol=1e-5)
    vertices = data["instruction_graph"]["vertices"]
    assert [(i.id, i.action, i.next) for i in got.instructions] == [(v["id"], v["action"], v["next"] or 0)
                                                                    for v in vertices]
    moves = [i for i in got.instructions if i.action == "MoveAbsH"]
    assert [m.waypoint for m in moves] == list(got.path[1:])
    assert all(float(a) == float(b) for m, v in zip(moves, (v for v in vertices if v["action"] == "MoveAbsH"),
                                                    strict=True) for a, b in zip(m.args[:4], v["args"][:4],
                                                                                 strict=True))
    assert got.cp3_text.startswith("P(V(1, do ")
    assert got.planning_time_s > 0


@pytest.mark.parametrize(("query", "status", "message"), [
    (PlanQuery("w99", "w26"), "bad_request", "start: unknown waypoint 'w99'"),
    (PlanQuery("w28", "w99"), "bad_request", "target: unknown waypoint 'w99'"),
    (PlanQuery("w28", "w26", "amcl-sonar-35"), "bad_request", "configuration: unknown configuration 'amcl-sonar-35'"),
    (PlanQuery("w28", "w26", offline=("sonar",)), "bad_request", "offline: unknown component 'sonar'"),
    (PlanQuery("w28", "w26", preference="favor-speed"), "bad_request", "preference: unknown preference 'favor-speed'"),
    (PlanQuery("w28", "w26", mode="psychic"), "bad_request", "mode: unknown mode 'psychic'"),
    (PlanQuery("w28", "w26", dark_edges=(("w1", "w26"),)), "bad_request", "dark: no edge between 'w1' and 'w26'"),
    (PlanQuery("w28", "w26", battery_mwh=-5.0), "bad_request", "battery: must be between 0"),
    (PlanQuery("w28", "w26", timeout_s=-1.0), "bad_request", "timeout_s: must be 0"),
    (PlanQuery("w28", "w28"), "bad_request", "target: the robot is already at 'w28'"),
    (PlanQuery("w28", "w26", offline=("lidar", "kinect", "camera")), "no_solution", "no legal configuration"),
    (PlanQuery("w28", "w26", battery_mwh=1.0), "no_solution", "battery"),
])
def test_every_outcome_is_an_answer(planner: Planner, query: PlanQuery, status: str, message: str) -> None:
    got = answer(planner, query)
    assert (got.status, got.instructions) == (status, ())
    assert message in got.message


def test_args_are_plain_decimal_text() -> None:
    assert [arg_text(v) for v in (0.68, 1e-05, -0.0, 6.0, 1, True, "w8", 1.5707963267948966)] == [
        "0.68", "0.00001", "0.0", "6.0", "1", "1", "w8", "1.5707963267948966"]
    with pytest.raises(ValueError, match="not a finite number"):
        arg_text(math.nan)
