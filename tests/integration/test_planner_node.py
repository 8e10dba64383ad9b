"""The planner node in its own process, over DDS: it answers a plan for the shipped map as
`coadapt plan` does, answers a bad request `bad_request` naming the field and value and stays
up, and refuses a map it cannot read at start-up with one line (exit 2)."""

from __future__ import annotations

import json
import math
import time
from typing import Any

from coadapt_msgs.msg import Edge
from coadapt_msgs.srv import PlanMission
from rclpy.context import Context
from rclpy.node import Node

from adaptation_manager.planning.planner import Planner, PlanRequest
from tests.integration.ros_env import RosTest, Spinner, wait_until
from world_description import load_map
from world_description.resources import default_map_path

TIMEOUT_S = 60.0


def call(node: Node, client: Any, request: Any) -> Any:
    future = client.call_async(request)
    assert wait_until(future.done, TIMEOUT_S), "no answer from plan_mission"
    return future.result()


def test_the_planner_node_answers_over_dds(ros: RosTest, spinner: Spinner, rclpy_context: Context) -> None:
    child = ros.start("adaptation_manager.nodes.planner:main", name="planner",
                      argv=["planner", "--ros-args", "-p", "map:=''"])
    node = spinner.add_node(Node("planner_test", context=rclpy_context))
    client = node.create_client(PlanMission, "plan_mission")
    assert wait_until(client.service_is_ready, TIMEOUT_S), child.describe()

    got = call(node, client, PlanMission.Request(start="w28", target="w26", configuration="amcl-kinect-35",
                                                 preference="favor-timeliness", battery_mwh=math.nan))
    with Planner(load_map(default_map_path())) as planner:  # what `coadapt plan --start w28 --target w26` plans
        expected = planner.plan(PlanRequest("w28", "w26", "amcl-kinect-35"))
    assert got.status == "ok", got.message
    assert (got.configuration, list(got.path)) == (expected.configuration, list(expected.path))
    assert json.loads(got.plan_json)["path"] == list(expected.path)
    assert expected.instruction_graph is not None
    assert [(i.id, i.action, i.next) for i in got.instructions] == [
        (v.id, v.action, v.next or 0) for v in expected.instruction_graph.vertices]
    assert got.cp3_text == expected.instruction_graph.to_cp3_text()
    assert got.planning_time_s > 0 and math.isclose(got.time_s, expected.predicted.time_s, rel_tol=1e-6)  # type: ignore[union-attr]

    bad = call(node, client, PlanMission.Request(start="w99", target="w26", battery_mwh=math.nan))
    assert (bad.status, list(bad.instructions)) == ("bad_request", [])
    assert "start: unknown waypoint 'w99'" in bad.message
    bad_edge = call(node, client, PlanMission.Request(start="w28", target="w26", battery_mwh=math.nan,
                                                      dark_edges=[Edge(a="w1", b="w26")]))
    assert bad_edge.status == "bad_request" and "w26" in bad_edge.message

    # still up, and warm: an arch-only re-plan from where it stands, amcl lost (the kinect stays,
    # which the route's fixed boxes need)
    started = time.monotonic()
    again = call(node, client, PlanMission.Request(start="w8", target="w26", configuration="amcl-kinect-35",
                                                   mode="arch-only", offline=["amcl"], battery_mwh=math.nan,
                                                   current_path=list(expected.path[1:])))
    assert again.status == "ok", again.message
    assert "amcl" not in again.configuration and list(again.path) == list(expected.path[1:])
    assert time.monotonic() - started < TIMEOUT_S
    assert child.alive()


def test_a_map_it_cannot_read_stops_it_with_one_line(ros: RosTest, tmp_path: Any) -> None:
    missing = tmp_path / "nowhere.json"
    child = ros.start("adaptation_manager.nodes.planner:main", name="planner",
                      argv=["planner", "--ros-args", "-p", f"map:={missing}"])
    assert wait_until(lambda: not child.alive(), TIMEOUT_S)
    assert child.popen.returncode == 2
    errors = [line for line in child.output().splitlines() if "error" in line]
    assert len(errors) == 1 and "nowhere.json" in errors[0], child.output()
