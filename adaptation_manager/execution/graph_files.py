"""An instruction graph from a file, checked, with the goal that runs it on the executor.

A file holds either the original CP3 text (`P(V(1, do ... then 2), ... ::nil)`, as CP3's .ig
files) or our vertices as JSON: `{"vertices": [...]}` (InstructionGraph.to_json), a whole plan
as `coadapt plan --json` prints it (its "instruction_graph"), or a bare list of vertices
(`{"id": 1, "action": "MoveAbsH", "args": [x, y, v, heading, waypoint], "next": 2}`).
`coadapt ig` checks a file this way; `coadapt run --instructions` sends `goal` to
execute_instructions instead of planning.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.execution.graph_check import Program, VertexSpec, check_cp3_text, check_vertices
from adaptation_manager.execution.graph_errors import InstructionGraphError
from adaptation_manager.execution.instruction_graph import InstructionGraph
from adaptation_manager.knowledge.architecture import ArchitecturalStyle, load_style
from world_description.input_files import MAX_CONFIG_BYTES, quoted, read_json, read_text

WHAT = "instruction graph"


@dataclass(frozen=True)
class GraphGoal:
    """The fields of a coadapt_msgs/action/ExecuteInstructions goal: our vertices (args as text)
    or, when `instructions` is empty, the CP3 text."""

    plan_id: str
    instructions: tuple[VertexSpec, ...] = ()
    cp3_text: str = ""
    start_vertex: int = 0


@dataclass(frozen=True)
class GraphFile:
    path: Path
    program: Program
    goal: GraphGoal


class GraphFileError(InvalidInputError):
    """A graph file that cannot run: the file, then the problem; `error` keeps vertex and action."""

    def __init__(self, path: Path, error: InstructionGraphError) -> None:
        self.error = error
        super().__init__(f"{path}: {error}")


def goal_of_graph(graph: InstructionGraph, plan_id: str, start_vertex: int = 0) -> GraphGoal:
    """The goal that runs one of our planner's graphs (arguments as text, numbers in full)."""
    vertices = tuple(VertexSpec(v.id, v.action, tuple(_arg_text(a, "args", v.id, v.action) for a in v.args), v.next)
                     for v in graph.vertices)
    return GraphGoal(plan_id, instructions=vertices, start_vertex=start_vertex)


def load_graph_file(path: Path, style: ArchitecturalStyle | None = None, plan_id: str | None = None) -> GraphFile:
    """The checked graph in `path` and the goal to send (plan id: the file's stem unless given).
    InvalidInputError naming the file: unreadable, not UTF-8, malformed, or not performable."""
    style = style or load_style()
    plan = plan_id if plan_id is not None else path.stem
    text = read_text(path, WHAT, MAX_CONFIG_BYTES, InvalidInputError)
    try:
        if text.lstrip().startswith(("{", "[")):
            vertices = _vertices_of(read_json(path, WHAT, MAX_CONFIG_BYTES, InvalidInputError))
            return GraphFile(path, check_vertices(vertices, style), GraphGoal(plan, instructions=vertices))
        return GraphFile(path, check_cp3_text(text, style), GraphGoal(plan, cp3_text=text))
    except InstructionGraphError as exc:
        raise GraphFileError(path, exc) from None


def _vertices_of(data: Any) -> tuple[VertexSpec, ...]:
    if isinstance(data, dict) and isinstance(data.get("instruction_graph"), dict):
        data = data["instruction_graph"]
    elif isinstance(data, dict) and "instruction_graph" in data:
        raise InstructionGraphError("the plan has no instruction graph (it found no solution)")
    if isinstance(data, dict):
        if "vertices" not in data:
            raise InstructionGraphError("a JSON instruction graph needs 'vertices' (a list)")
        data = data["vertices"]
    if not isinstance(data, list):
        raise InstructionGraphError(f"'vertices' must be a list, got {type(data).__name__}")
    return tuple(_vertex(item, i) for i, item in enumerate(data))


def _vertex(item: Any, index: int) -> VertexSpec:
    where = f"vertices[{index}]"
    if not isinstance(item, dict):
        raise InstructionGraphError(f"{where} must be an object with id, action, args and next")
    ident, action, args, following = item.get("id"), item.get("action"), item.get("args", []), item.get("next")
    if isinstance(ident, bool) or not isinstance(ident, int):
        raise InstructionGraphError(f"{where}.id must be an integer, got {quoted(ident)}")
    if not isinstance(action, str):
        raise InstructionGraphError(f"{where}.action must be a string, got {quoted(action)}", ident)
    if not isinstance(args, list):
        raise InstructionGraphError(f"{where}.args must be a list, got {quoted(args)}", ident, action)
    if following is not None and (isinstance(following, bool) or not isinstance(following, int)):
        raise InstructionGraphError(f"{where}.next must be an integer or null, got {quoted(following)}",
                                    ident, action)
    return VertexSpec(ident, action, tuple(_arg_text(a, f"{where}.args", ident, action) for a in args), following)


def _arg_text(value: Any, where: str, ident: int, action: str) -> str:
    """An argument as the Instruction message carries it: text, numbers in decimal."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InstructionGraphError(f"{where}: an argument must be a number or a string, got {quoted(value)}",
                                    ident, action)
    return repr(value)
