"""The planner node `planner`: the co-adaptation planner as the service `plan_mission`
(coadapt_msgs/srv/PlanMission), one warm Planner held between calls (its configuration synthesis
and reconfiguration plans are cached per offline set and current configuration).

Parameters: `map` (a map file, "" for the shipped building, "CP3" for the CP3 reference map).
Services: `plan_mission`. Publishes: `heartbeat`. A bad request is answered `bad_request` with a
message naming the field and the value; the node never goes down on one. Plans are computed one
at a time; the heartbeat beats from its own thread meanwhile.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from typing import Any

from coadapt_msgs.msg import Instruction
from coadapt_msgs.srv import PlanMission
from rclpy.node import Node

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.knowledge.architecture import load_style
from adaptation_manager.knowledge.world import load_world
from adaptation_manager.planning.budget import start_worker_server
from adaptation_manager.planning.planner import Planner
from adaptation_manager.planning.service import ERROR, InstructionRecord, PlanAnswer, PlanQuery, answer
from ros_interfaces.heartbeat import HeartbeatPublisher
from ros_interfaces.node_main import StartupError, run_node
from world_description import MapError

SERVICE = "plan_mission"
THREADS = 2  # the service, and the heartbeat while a plan is computed


def query_of(request: Any) -> PlanQuery:
    """The service request as plain fields."""
    return PlanQuery(
        start=str(request.start), target=str(request.target), configuration=str(request.configuration),
        preference=str(request.preference), mode=str(request.mode), offline=tuple(request.offline),
        dark_edges=tuple((str(e.a), str(e.b)) for e in request.dark_edges),
        blocked_edges=tuple((str(e.a), str(e.b)) for e in request.blocked_edges),
        current_path=tuple(request.current_path), battery_mwh=float(request.battery_mwh),
        timeout_s=float(request.timeout_s))


def instruction_messages(instructions: Sequence[InstructionRecord]) -> list[Any]:
    return [Instruction(id=i.id, action=i.action, args=list(i.args), next=i.next) for i in instructions]


def fill_response(response: Any, got: PlanAnswer) -> Any:
    response.status = got.status
    response.message = got.message
    response.configuration = got.configuration
    response.start_configuration = got.start_configuration
    response.path = list(got.path)
    response.reconfigure_at = got.reconfigure_at
    response.instructions = instruction_messages(got.instructions)
    response.cp3_text = got.cp3_text
    response.time_s = got.time_s
    response.energy_mwh = got.energy_mwh
    response.safety = got.safety
    response.utility = got.utility
    response.planning_time_s = got.planning_time_s
    response.plan_json = got.plan_json
    return response


class PlannerNode(Node):  # type: ignore[misc]  # rclpy is untyped here
    def __init__(self, **node_options: Any) -> None:
        super().__init__("planner", **node_options)
        map_name = str(self.declare_parameter("map", "").value)
        try:
            style = load_style()
            world = load_world(map_name, style)
            self.planner = Planner(world, style=style)
            self.planner.reconfiguration_plans(self.planner.configuration(style.default_configuration),
                                               frozenset())  # warm: clingo and Storm loaded before the first call
        except (MapError, InvalidInputError) as exc:
            raise StartupError(f"map: {exc}") from None
        self.heartbeat = HeartbeatPublisher(self)
        self.create_service(PlanMission, SERVICE, self._on_plan)
        self.get_logger().info(f"planning on {world.name} ({len(world.waypoints)} waypoints); "
                               f"serving {SERVICE}")

    def _on_plan(self, request: Any, response: Any) -> Any:
        try:
            query = query_of(request)
            self.get_logger().info(f"plan {query.start} -> {query.target} from {query.configuration or 'default'} "
                                   f"mode {query.mode or 'coadapt'} offline {list(query.offline)} "
                                   f"dark {len(query.dark_edges)} blocked {len(query.blocked_edges)} "
                                   f"battery {'-' if math.isnan(query.battery_mwh) else f'{query.battery_mwh:.0f}'}")
            got = answer(self.planner, query)
        except Exception as exc:  # a request the conversion itself cannot read: answered, never fatal
            got = PlanAnswer(ERROR, f"{type(exc).__name__}: {exc}")
        line = (f"answer {got.status} in {got.planning_time_s:.2f} s: {got.configuration} {' '.join(got.path)} "
                f"{got.message}").rstrip()
        if got.status == "ok":  # one call site per severity: rclpy refuses a call site that changes it
            self.get_logger().info(line)
        else:
            self.get_logger().warning(line)
        return fill_response(response, got)

    def say_goodbye(self) -> None:
        self.heartbeat.say_goodbye()


def main(argv: list[str] | None = None) -> int:
    start_worker_server()  # before rclpy starts threads: the monolithic mode's Storm workers fork from it
    return run_node(PlannerNode, argv, threads=THREADS)


if __name__ == "__main__":
    sys.exit(main())
