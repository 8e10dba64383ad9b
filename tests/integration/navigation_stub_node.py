"""A small real navigation node for the executor's tests (the real one lives in
robot_sim.components.navigation): parameter `speed` (0 < speed ≤ 1, refused otherwise), action
server `navigate_to_waypoint` (coadapt_msgs/action/GoToWaypoint) that "drives" for `drive_s`
seconds of wall time, or `far_drive_s` for a waypoint named far..., and answers `blocked` for a
waypoint named blocked...; cancel answers `canceled`. It beats on `navigation/heartbeat`, and prints each
goal, the speed it was driven at, and how it ended."""

from __future__ import annotations

import math
import time
from typing import Any

from coadapt_msgs.action import GoToWaypoint
from rcl_interfaces.msg import SetParametersResult
from rclpy.action import ActionServer, CancelResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter

from ros_interfaces.heartbeat import HeartbeatPublisher
from ros_interfaces.node_main import run_node

GOAL = "GOAL"
ENDED = "ENDED"


class NavigationStub(Node):  # type: ignore[misc]  # rclpy is untyped here
    def __init__(self, drive_s: float, far_drive_s: float) -> None:
        super().__init__("navigation")
        self.drive_s, self.far_drive_s = drive_s, far_drive_s
        self.declare_parameter("speed", 0.35)
        self.add_on_set_parameters_callback(self._check_speed)
        self.heartbeat = HeartbeatPublisher(self)
        self._server = ActionServer(self, GoToWaypoint, "navigate_to_waypoint", self._drive,
                                    cancel_callback=lambda _goal: CancelResponse.ACCEPT,
                                    callback_group=ReentrantCallbackGroup())

    def _check_speed(self, parameters: list[Parameter]) -> SetParametersResult:
        for p in parameters:
            if p.name == "speed" and not (isinstance(p.value, float) and 0.0 < p.value <= 1.0):
                return SetParametersResult(successful=False, reason=f"speed must be in (0, 1] m/s, got {p.value!r}")
        return SetParametersResult(successful=True)

    def _drive(self, goal_handle: Any) -> Any:
        goal = goal_handle.request
        speed = self.get_parameter("speed").value
        heading = "nan" if math.isnan(goal.heading) else f"{goal.heading:.4f}"
        print(f"{GOAL} {goal.waypoint or '-'} {goal.x:.2f} {goal.y:.2f} {heading} {speed:.2f}", flush=True)
        duration = self.far_drive_s if goal.waypoint.startswith("far") else self.drive_s
        deadline = time.monotonic() + duration
        while time.monotonic() < deadline:
            if goal_handle.is_cancel_requested:
                goal_handle.canceled()
                print(f"{ENDED} {goal.waypoint or '-'} canceled", flush=True)
                return GoToWaypoint.Result(outcome="canceled", arrived=False, distance_left_m=1.0)
            time.sleep(0.01)
        if goal.waypoint.startswith("blocked"):
            goal_handle.abort()
            print(f"{ENDED} {goal.waypoint} blocked", flush=True)
            return GoToWaypoint.Result(outcome="blocked", arrived=False, distance_left_m=2.5)
        goal_handle.succeed()
        print(f"{ENDED} {goal.waypoint or '-'} arrived", flush=True)
        return GoToWaypoint.Result(outcome="arrived", arrived=True, distance_left_m=0.0)

    def say_goodbye(self) -> None:
        self.heartbeat.say_goodbye()


def main(drive_s: float = 0.2, far_drive_s: float = 60.0) -> int:
    return run_node(lambda: NavigationStub(drive_s, far_drive_s), ["navigation"], threads=4)


def goals(output: str) -> list[tuple[str, ...]]:
    """(waypoint, x, y, heading, speed) of every goal the stub was sent, as printed."""
    return [tuple(line.split()[1:]) for line in output.splitlines() if line.startswith(GOAL + " ")]


def endings(output: str) -> list[tuple[str, str]]:
    return [(line.split()[1], line.split()[2]) for line in output.splitlines() if line.startswith(ENDED + " ")]
