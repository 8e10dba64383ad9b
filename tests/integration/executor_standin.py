"""A stand-in for the executor, in the test process (the real one is built apart): a real
ExecuteInstructions action server that records every goal, reports each vertex (feedback START
and SUCCESS, and the latched `execution/status`), and runs a graph up to a hold point of the
test's choosing, where it waits until the test releases it or a newer goal preempts it."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from coadapt_msgs.action import ExecuteInstructions
from coadapt_msgs.msg import ExecutionStatus
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node

from ros_interfaces.qos import latched_qos

HOLD_POLL_S = 0.02


@dataclass
class Goal:
    plan_id: str
    instructions: list[Any]
    start_vertex: int
    outcome: str = ""
    completed: list[int] = field(default_factory=list)


class ExecutorStandIn:
    """`hold(goal)` → the vertex id to stop after (None: run the whole graph)."""

    def __init__(self, node: Node, hold: Callable[[Goal], int | None]) -> None:
        self.node = node
        self.hold = hold
        self.goals: list[Goal] = []
        self.released = threading.Event()  # also set by close(): no goal holds the spin threads
        self._lock = threading.Lock()
        self.status_pub = node.create_publisher(ExecutionStatus, "execution/status", latched_qos())
        self._status("", ExecutionStatus.IDLE, 0, "")
        self.server = ActionServer(node, ExecuteInstructions, "execute_instructions", self._execute,
                                   goal_callback=lambda _: GoalResponse.ACCEPT,
                                   cancel_callback=lambda _: CancelResponse.ACCEPT,
                                   callback_group=ReentrantCallbackGroup())

    def _status(self, plan_id: str, state: str, vertex: int, waypoint: str) -> None:
        self.status_pub.publish(ExecutionStatus(plan_id=plan_id, state=state, last_completed_vertex=vertex,
                                                last_waypoint=waypoint))

    def _execute(self, handle: Any) -> Any:
        request = handle.request
        goal = Goal(request.plan_id, list(request.instructions), int(request.start_vertex))
        with self._lock:
            self.goals.append(goal)
        stop_after = self.hold(goal)
        waypoint = ""
        result = ExecuteInstructions.Result()
        for instruction in goal.instructions:
            if instruction.id < goal.start_vertex:
                continue
            if self._preempted(goal):
                return self._finish(handle, goal, result, "preempted")
            if instruction.action == "End":
                break
            handle.publish_feedback(ExecuteInstructions.Feedback(vertex=instruction.id, action=instruction.action,
                                                                 state="START"))
            handle.publish_feedback(ExecuteInstructions.Feedback(vertex=instruction.id, action=instruction.action,
                                                                 state="SUCCESS"))
            goal.completed.append(instruction.id)
            if instruction.action == "MoveAbsH":
                waypoint = instruction.args[4]
            self._status(goal.plan_id, ExecutionStatus.RUNNING, instruction.id, waypoint)
            result.last_completed_vertex = instruction.id
            if stop_after is not None and instruction.id == stop_after:
                while not self.released.is_set() and not self._preempted(goal):
                    time.sleep(HOLD_POLL_S)
        if self._preempted(goal):
            return self._finish(handle, goal, result, "preempted")
        result.success = True
        self._status(goal.plan_id, ExecutionStatus.SUCCEEDED, result.last_completed_vertex, waypoint)
        return self._finish(handle, goal, result, "succeeded")

    def _preempted(self, goal: Goal) -> bool:
        with self._lock:
            return self.goals[-1] is not goal

    def _finish(self, handle: Any, goal: Goal, result: Any, outcome: str) -> Any:
        goal.outcome = result.outcome = outcome
        if outcome == "succeeded":
            handle.succeed()
        else:
            handle.abort()
        return result

    def close(self) -> None:
        """Let every held goal run out, so the test's executor threads can be joined."""
        self.released.set()

    def plans(self) -> list[Goal]:
        """One goal per plan id, in the order the plans first came: the manager sends a goal
        again when its answer is slow to come, and the copy that arrived last is the one run."""
        with self._lock:
            latest = {g.plan_id: g for g in self.goals}
        return list(latest.values())

    def plan_ids(self) -> list[str]:
        return [g.plan_id for g in self.plans()]
