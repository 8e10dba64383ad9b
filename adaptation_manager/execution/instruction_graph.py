"""Instruction graphs: the plan as a program of vertices the executor runs one after another.

Rendered two ways: JSON vertices for CoAdapt's executor, and the text grammar of the
original CP3 executor (`P(V(1, do ... then 2)::...::nil)`), with a reconfiguration block
bracketed by SetReconfiguring(1) ... SetReconfiguring(0) where on the path it happens.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from world_description.model import Point


@dataclass(frozen=True)
class Vertex:
    id: int
    action: str  # SetReconfiguring | Enable | Disable | SetSpeed | MoveAbsH | End
    args: tuple[Any, ...]
    next: int | None

    def to_json(self) -> dict[str, Any]:
        return {"id": self.id, "action": self.action, "args": list(self.args), "next": self.next}


@dataclass(frozen=True)
class InstructionGraph:
    vertices: tuple[Vertex, ...]

    def to_json(self) -> dict[str, Any]:
        return {"vertices": [v.to_json() for v in self.vertices], "cp3": self.to_cp3_text()}

    def to_cp3_text(self, sensors: frozenset[str] = frozenset({"lidar", "kinect", "camera", "headlamp"})) -> str:
        parts = []
        for v in self.vertices:
            if v.action == "End":
                parts.append(f"V({v.id}, end)")
                continue
            parts.append(f"V({v.id}, do {_cp3_action(v, sensors)} then {v.next})")
        # CP3's grammar: P(first, second:: ... ::nil) — a comma after the first vertex
        return "P(" + parts[0] + ",\n" + "".join(p + "::\n" for p in parts[1:]) + "nil)"


def _cp3_action(vertex: Vertex, sensors: frozenset[str]) -> str:
    if vertex.action in ("Enable", "Disable"):
        component = str(vertex.args[0])
        on = vertex.action == "Enable"
        if component in sensors:
            return f"SetSensor(%{component.upper()}%, %{'on' if on else 'off'}%)"
        return f"{'StartNodes' if on else 'KillNodes'}(%{component}%)"
    if vertex.action == "SetReconfiguring":
        return f"SetReconfiguring({int(vertex.args[0])})"
    if vertex.action == "SetSpeed":
        return f"SetSpeed({vertex.args[0]:.2f})"
    if vertex.action == "MoveAbsH":
        x, y, v, heading = vertex.args[:4]
        return f"MoveAbsH({x:.2f}, {y:.2f}, {v:.2f}, {heading:.4f})"
    raise ValueError(f"unknown instruction {vertex.action!r}")


def build_instruction_graph(
    path: Sequence[str],
    positions: Mapping[str, Point],
    start_speed_mps: float,
    reconfigure_at: str | None,
    primitives: Sequence[tuple[str, str]],
) -> InstructionGraph:
    """A linear graph: move waypoint by waypoint, reconfiguring where the plan says.

    `primitives` are (action, target) pairs: ("enable"|"disable", component) or
    ("set_speed", speed); the speed of later moves follows the last set_speed.
    """
    actions: list[tuple[str, tuple[Any, ...]]] = []
    speed = start_speed_mps

    def reconfigure() -> None:
        nonlocal speed
        actions.append(("SetReconfiguring", (1,)))
        for action, target in primitives:
            if action == "set_speed":
                speed = float(target)
                actions.append(("SetSpeed", (speed,)))
            else:
                actions.append((action.capitalize(), (target,)))
        actions.append(("SetReconfiguring", (0,)))

    for i, waypoint in enumerate(path):
        if reconfigure_at == waypoint and primitives:
            reconfigure()
        if i + 1 < len(path):
            here, there = positions[waypoint], positions[path[i + 1]]
            heading = math.atan2(there.y - here.y, there.x - here.x)
            actions.append(("MoveAbsH", (there.x, there.y, speed, heading, path[i + 1])))
    vertices = [
        Vertex(i + 1, action, args, i + 2) for i, (action, args) in enumerate(actions)
    ]
    vertices.append(Vertex(len(actions) + 1, "End", (), None))
    return InstructionGraph(tuple(vertices))
