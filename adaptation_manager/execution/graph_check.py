"""Checking an instruction graph before anything moves, and what the executor then runs.

Both forms of a graph — this project's vertices (coadapt_msgs/Instruction: id, action, args as
text, next) and the original CP3 text — become one `Program`: the steps in the order they run,
each naming its vertex. A graph is refused whole (InstructionGraphError naming the vertex and
the action) when it is malformed — a jump to a vertex that does not exist, a vertex defined
twice, one that cannot be reached, no reachable `end`, a loop that never reaches it — or asks
for something this robot cannot do. It performs:

- MoveAbsH(x, y, v, heading[, waypoint]): drive to (x, y) at v m/s (0 < v ≤ 1), then face heading;
- SetSensor(%KINECT|LIDAR|CAMERA|CAMERAS|HEADLAMP%, %on|off%) (case-insensitive);
- StartNodes / KillNodes(%aruco|amcl|mrpt|laserscanNodelet|mapServer|mapServerObs%) or a
  component of the style by name. CP3's `aruco` started both marker detection and marker
  localization, so it means marker_recognizer and aruco here — unless the graph starts or kills
  marker_recognizer itself, as this project's own text does. The map servers are folded into
  the localization components, so mapServer and mapServerObs are accepted and do nothing;
- Enable / Disable(component), SetSpeed(v), SetReconfiguring(1|0), Deadline(t), End (our form).

CP3's older actions (Say, Charge, Locate, Forward, SetLocalizationFidelity, MoveTo, Move...) and
conditions (`until`, `if`) are refused. Within a run of component changes, activations go
producers first and deactivations subscribers first, following the topics of the style; a graph
that orders them otherwise is reordered, and the program's notes say so.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from adaptation_manager.execution.cp3_text import (
    ACTIONS,
    Action,
    Content,
    Do,
    End,
    Goto,
    GraphVertex,
    IfElse,
    ParsedGraph,
    Value,
    parse_cp3_text,
)
from adaptation_manager.execution.graph_errors import InstructionGraphError
from adaptation_manager.knowledge.architecture import ArchitecturalStyle

MAX_SPEED_MPS = 1.0  # the navigation node's `speed` range is 0 < speed ≤ 1
SENSOR_ALIASES = {"cameras": "camera"}  # CP3's robot had two cameras, switched together
# The navigation component is a lifecycle node too, enabled at bring-up, but not part of the
# style's configurations (its speed is their parameter): it is switched first on, last off.
NAVIGATION = "navigation"
MAP_SERVERS = ("mapserver", "mapserverobs")  # CP3's node ids (lower-cased) for its map servers
OUR_ACTIONS = ("Enable", "Disable", "SetSpeed", "MoveAbsH", "SetReconfiguring", "Deadline", "End",
               "SetSensor", "StartNodes", "KillNodes")
PERFORMED = ("MoveAbsH", "SetSensor", "StartNodes", "KillNodes", "SetReconfiguring", "Deadline",
             "Enable", "Disable", "SetSpeed")
_COMPONENT_ACTIONS = ("SetSensor", "StartNodes", "KillNodes", "Enable", "Disable")
_NUMBER = re.compile(r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?")


# --- what the executor runs ----------------------------------------------------------------------

@dataclass(frozen=True)
class Activate:
    components: tuple[str, ...]

    def describe(self) -> str:
        return f"activate {', '.join(self.components)}"

    def to_json(self) -> dict[str, Any]:
        return {"do": "activate", "components": list(self.components)}


@dataclass(frozen=True)
class Deactivate:
    components: tuple[str, ...]

    def describe(self) -> str:
        return f"deactivate {', '.join(self.components)}"

    def to_json(self) -> dict[str, Any]:
        return {"do": "deactivate", "components": list(self.components)}


@dataclass(frozen=True)
class SetSpeed:
    speed_mps: float

    def describe(self) -> str:
        return f"set speed {self.speed_mps:g} m/s"

    def to_json(self) -> dict[str, Any]:
        return {"do": "set_speed", "speed_mps": self.speed_mps}


@dataclass(frozen=True)
class MoveTo:
    x: float
    y: float
    speed_mps: float
    heading: float
    waypoint: str = ""

    def describe(self) -> str:
        name = f" ({self.waypoint})" if self.waypoint else ""
        return f"move to ({self.x:g}, {self.y:g}){name} at {self.speed_mps:g} m/s, heading {self.heading:g} rad"

    def to_json(self) -> dict[str, Any]:
        return {"do": "move", "x": self.x, "y": self.y, "speed_mps": self.speed_mps, "heading": self.heading,
                "waypoint": self.waypoint}


@dataclass(frozen=True)
class Reconfiguring:
    active: bool

    def describe(self) -> str:
        return f"reconfiguring {'on' if self.active else 'off'}"

    def to_json(self) -> dict[str, Any]:
        return {"do": "reconfiguring", "active": self.active}


@dataclass(frozen=True)
class Deadline:
    seconds: float

    def describe(self) -> str:
        return f"deadline {self.seconds:g} s"

    def to_json(self) -> dict[str, Any]:
        return {"do": "deadline", "seconds": self.seconds}


@dataclass(frozen=True)
class Nothing:
    reason: str

    def describe(self) -> str:
        return f"nothing ({self.reason})"

    def to_json(self) -> dict[str, Any]:
        return {"do": "nothing", "reason": self.reason}


Operation = Activate | Deactivate | SetSpeed | MoveTo | Reconfiguring | Deadline | Nothing


@dataclass(frozen=True)
class Step:
    """One vertex's action: `text` as written (for feedback), `operation` what it does."""

    vertex: int
    action: str
    text: str
    operation: Operation

    def feedback(self, state: str, message: str = "") -> str:
        """The CP3 executor's feedback string: '<vertex>:<Action>(args):START|SUCCESS|FAILED: msg'."""
        tail = f": {message}" if message and state != "START" else ""
        return f"{self.vertex}:{self.text}:{state}{tail}"

    def to_json(self) -> dict[str, Any]:
        return {"vertex": self.vertex, "action": self.action, "text": self.text, **self.operation.to_json()}


@dataclass(frozen=True)
class Program:
    """A checked graph as the executor runs it: `steps` in order; `order` the vertices control
    passes through (goto and end included); blocks of component changes reordered for safety
    are listed in `reordered` (step index ranges) and explained in `notes`."""

    steps: tuple[Step, ...]
    start_vertex: int
    end_vertex: int
    order: tuple[int, ...]
    source: str  # "cp3-text" | "vertices"
    notes: tuple[str, ...] = ()
    reordered: tuple[tuple[int, int], ...] = ()

    def steps_from(self, vertex: int) -> tuple[Step, ...]:
        """The steps left when a run starts at `vertex` (0: the start). A start inside a block
        that was reordered goes back to the block's beginning: component changes are idempotent,
        and that way none is skipped. InstructionGraphError for a vertex not on the way."""
        if vertex in (0, self.start_vertex):
            return self.steps
        if vertex not in self.order:
            raise InstructionGraphError(f"start_vertex {vertex} is not a vertex on the way from the start "
                                        f"vertex {self.start_vertex} to end {self.end_vertex}", vertex)
        position = self.order.index(vertex)
        for index, step in enumerate(self.steps):
            if self.order.index(step.vertex) >= position:
                for begin, end in self.reordered:
                    if begin <= index < end:
                        return self.steps[begin:]
                return self.steps[index:]
        return ()

    @property
    def activated(self) -> tuple[str, ...]:
        return _unique(c for s in self.steps if isinstance(s.operation, Activate) for c in s.operation.components)

    @property
    def deactivated(self) -> tuple[str, ...]:
        return _unique(c for s in self.steps if isinstance(s.operation, Deactivate) for c in s.operation.components)

    @property
    def moves(self) -> tuple[MoveTo, ...]:
        return tuple(s.operation for s in self.steps if isinstance(s.operation, MoveTo))

    def to_json(self) -> dict[str, Any]:
        return {"source": self.source, "start_vertex": self.start_vertex, "end_vertex": self.end_vertex,
                "order": list(self.order), "steps": [s.to_json() for s in self.steps],
                "activates": list(self.activated), "deactivates": list(self.deactivated),
                "moves": [m.to_json() for m in self.moves], "notes": list(self.notes)}

    def describe(self) -> list[str]:
        """Lines for a person: every step, then which components change and where it drives."""
        width = max((len(s.text) for s in self.steps), default=0)
        lines = [f"{len(self.order)} vertices on the way from {self.start_vertex} to end {self.end_vertex}, "
                 f"{len(self.steps)} steps ({self.source})"]
        lines += [f"  {s.vertex:>4}  {s.text:<{width}}  {s.operation.describe()}" for s in self.steps]
        lines.append(f"  {self.end_vertex:>4}  end")
        lines.append(f"activates: {', '.join(self.activated) or 'nothing'}; "
                     f"deactivates: {', '.join(self.deactivated) or 'nothing'}")
        moves = " -> ".join(m.waypoint or f"({m.x:g}, {m.y:g})" for m in self.moves)
        lines.append(f"moves: {len(self.moves)}{': ' + moves if moves else ''}")
        lines += [f"note: {n}" for n in self.notes]
        return lines


def _unique(items: Iterable[str]) -> tuple[str, ...]:
    return tuple(dict.fromkeys(items))


# --- the two forms in ----------------------------------------------------------------------------

class VertexLike(Protocol):
    """A vertex of our form: coadapt_msgs/Instruction, instruction_graph.Vertex, or JSON."""

    @property
    def id(self) -> int: ...

    @property
    def action(self) -> str: ...

    @property
    def args(self) -> Sequence[Any]: ...

    @property
    def next(self) -> int | None: ...


@dataclass(frozen=True)
class VertexSpec:
    id: int
    action: str
    args: tuple[Any, ...]
    next: int | None


def check_cp3_text(text: str, style: ArchitecturalStyle) -> Program:
    """The program of a graph in CP3 text; InstructionGraphError if it cannot run."""
    return check_graph(parse_cp3_text(text), style, "cp3-text")


def check_vertices(vertices: Sequence[VertexLike], style: ArchitecturalStyle) -> Program:
    """The program of a graph of our vertices (next 0 or None: none); InstructionGraphError if
    it cannot run. The first vertex listed is the start."""
    if not vertices:
        raise InstructionGraphError("an instruction graph needs at least one vertex")
    return check_graph(ParsedGraph(tuple(_vertex_of(v) for v in vertices)), style, "vertices")


def _vertex_of(vertex: VertexLike) -> GraphVertex:
    ident = vertex.id
    if isinstance(ident, bool) or not isinstance(ident, int) or ident < 1:
        raise InstructionGraphError(f"a vertex id must be a positive integer, got {ident!r}")
    args = tuple(vertex.args)
    text = f"{vertex.action}({', '.join(_arg_text(a) for a in args)})"
    following = vertex.next or 0
    if isinstance(following, bool) or not isinstance(following, int) or following < 0:
        raise InstructionGraphError(f"next must be a vertex id (0 for none), got {vertex.next!r}", ident, text)
    if vertex.action == "End":
        if args:
            raise InstructionGraphError("End takes no arguments", ident, text)
        if following:
            raise InstructionGraphError(f"End has no next vertex, got next {following}", ident, text)
        return GraphVertex(ident, End())
    if vertex.action not in OUR_ACTIONS and vertex.action not in ACTIONS:
        raise InstructionGraphError(f"unknown action {vertex.action!r} (known: {', '.join(OUR_ACTIONS)})",
                                    ident, text)
    if not following:
        raise InstructionGraphError("needs a next vertex (only End has none)", ident, text)
    return GraphVertex(ident, Do(Action(vertex.action, args, text), following))


def _arg_text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)


# --- the checks ----------------------------------------------------------------------------------

def check_graph(graph: ParsedGraph, style: ArchitecturalStyle, source: str) -> Program:
    """Check structure and actions; the program, or the first problem (naming the others)."""
    by_id: dict[int, GraphVertex] = {}
    problems: list[InstructionGraphError] = []
    for vertex in graph.vertices:
        if vertex.id in by_id:
            first = by_id[vertex.id]
            where = f" (first at line {first.line})" if first.line else ""
            raise InstructionGraphError(f"is defined twice{where}", vertex.id,
                                        line=vertex.line, column=vertex.column)
        by_id[vertex.id] = vertex
    start = graph.vertices[0].id
    reached = _reachable(start, by_id, problems)
    ends = [v for v in reached if isinstance(by_id[v].content, End)]
    walk, looped = _walk(start, by_id) if not problems else (None, False)
    named_explicitly = _components_named(by_id[v] for v in reached)
    steps: list[Step] = []
    for vertex_id in reached:
        step = _step_or_problem(by_id[vertex_id], style, named_explicitly, problems)
        if step is not None:
            steps.append(step)
    if walk is not None and looped:
        loop = walk[walk.index(walk[-1]):]
        vertex = by_id[walk[-2]]
        problems.append(InstructionGraphError(
            f"the graph loops through {' -> '.join(map(str, loop))} and never reaches 'end'",
            vertex.id, _content_text(vertex.content), vertex.line, vertex.column))
    for vertex in graph.vertices:
        if vertex.id not in reached:
            problems.append(InstructionGraphError(f"cannot be reached from the start vertex {start}", vertex.id,
                                                  _content_text(vertex.content), vertex.line, vertex.column))
    if not ends:
        problems.append(InstructionGraphError(f"no 'end' can be reached from the start vertex {start}"))
    if problems:
        raise problems[0].with_others(tuple(problems[1:]))
    assert walk is not None
    order = tuple(walk)
    by_vertex = {s.vertex: s for s in steps}
    ordered = [by_vertex[v] for v in order if v in by_vertex]
    ordered, notes, reordered = _safe_order(ordered, style)
    return Program(tuple(ordered), start, order[-1], order, source, tuple(notes), tuple(reordered))


def _reachable(start: int, by_id: dict[int, GraphVertex], problems: list[InstructionGraphError]) -> list[int]:
    """The vertices reachable from `start`, breadth first; a jump to no vertex is a problem."""
    seen = [start]
    queue = [start]
    while queue:
        vertex = by_id[queue.pop(0)]
        for target in vertex.targets:
            if target not in by_id:
                problems.append(InstructionGraphError(f"jumps to vertex {target}, which does not exist", vertex.id,
                                                      _content_text(vertex.content), vertex.line, vertex.column))
            elif target not in seen:
                seen.append(target)
                queue.append(target)
    return seen


def _walk(start: int, by_id: dict[int, GraphVertex]) -> tuple[list[int] | None, bool]:
    """The vertices in the order control passes them, up to `end` or to the first vertex met
    twice (then True: a loop); None when a condition makes the way depend on the world."""
    walk = [start]
    while True:
        content = by_id[walk[-1]].content
        if isinstance(content, End):
            return walk, False
        if isinstance(content, IfElse) or (isinstance(content, Do) and content.until is not None):
            return None, False
        assert isinstance(content, Do | Goto)
        looped = content.next in walk
        walk.append(content.next)
        if looped:
            return walk, True


def _content_text(content: Content) -> str:
    if isinstance(content, Do):
        return content.action.text
    if isinstance(content, IfElse):
        return f"if {content.condition.text}"
    if isinstance(content, Goto):
        return f"goto {content.next}"
    return "end"


def _components_named(vertices: Iterable[GraphVertex]) -> frozenset[str]:
    """Components the graph starts, stops, enables or disables by their own name (as _node_key)."""
    named: set[str] = set()
    for vertex in vertices:
        content = vertex.content
        if isinstance(content, Do) and content.action.name in ("StartNodes", "KillNodes", "Enable", "Disable"):
            named.update(_node_key(a) for a in content.action.args if isinstance(a, str))
    return frozenset(named)


def _step_or_problem(vertex: GraphVertex, style: ArchitecturalStyle, named: frozenset[str],
                     problems: list[InstructionGraphError]) -> Step | None:
    content = vertex.content
    if isinstance(content, End | Goto):
        return None
    if isinstance(content, IfElse):
        problems.append(InstructionGraphError(
            f"conditions ('if') are not supported: {content.condition.name} needs a perception this robot's "
            "executor does not have", vertex.id, f"if {content.condition.text}", vertex.line, vertex.column))
        return None
    action = content.action
    line, column = action.line or vertex.line, action.column or vertex.column
    if content.until is not None:
        problems.append(InstructionGraphError(
            f"conditions ('until {content.until.text}') are not supported", vertex.id, action.text, line, column))
        return None
    if action.name not in PERFORMED:
        problems.append(InstructionGraphError(
            f"{action.name} is not an action this robot can perform (it performs {', '.join(PERFORMED)})",
            vertex.id, action.text, line, column))
        return None
    try:
        operation = _OPERATIONS[action.name](Arguments(action), style, named)
    except _BadArgument as exc:
        problems.append(InstructionGraphError(str(exc), vertex.id, action.text, line, column))
        return None
    return Step(vertex.id, action.name, action.text, operation)


# --- arguments of the actions performed -----------------------------------------------------------

class _BadArgument(ValueError):
    pass


class Arguments:
    """An action's arguments read one by one, each checked for kind and range."""

    def __init__(self, action: Action) -> None:
        self.name = action.name
        self.values: tuple[Value, ...] = tuple(action.args)

    def count(self, *allowed: int) -> None:
        if len(self.values) not in allowed:
            wanted = " or ".join(map(str, allowed))
            raise _BadArgument(f"{self.name} takes {wanted} argument{'s' if allowed != (1,) else ''}, "
                               f"got {len(self.values)}")

    def number(self, index: int, what: str) -> float:
        value = self.values[index]
        if isinstance(value, bool):
            raise _BadArgument(f"{what} must be a number, got {value!r}")
        numeric = isinstance(value, int | float) or (isinstance(value, str) and _NUMBER.fullmatch(value.strip()))
        if not numeric:
            raise _BadArgument(f"{what} must be a number, got {_arg_text(value)!r}")
        number = float(value)
        if not math.isfinite(number):
            raise _BadArgument(f"{what} must be a finite number, got {_arg_text(value)}")
        return number

    def text(self, index: int, what: str) -> str:
        value = self.values[index]
        if not isinstance(value, str):
            raise _BadArgument(f"{what} must be a string, got {_arg_text(value)}")
        return value

    def speed(self, index: int) -> float:
        speed = self.number(index, "the speed")
        if not 0.0 < speed <= MAX_SPEED_MPS:
            raise _BadArgument(f"the speed must be above 0 and at most {MAX_SPEED_MPS:g} m/s, got {speed:g}")
        return speed


def _move(args: Arguments, _style: ArchitecturalStyle, _named: frozenset[str]) -> Operation:
    args.count(4, 5)
    waypoint = args.text(4, "the waypoint name") if len(args.values) == 5 else ""
    return MoveTo(args.number(0, "x"), args.number(1, "y"), args.speed(2), args.number(3, "the heading"), waypoint)


def _set_speed(args: Arguments, _style: ArchitecturalStyle, _named: frozenset[str]) -> Operation:
    args.count(1)
    return SetSpeed(args.speed(0))


def _reconfiguring(args: Arguments, _style: ArchitecturalStyle, _named: frozenset[str]) -> Operation:
    args.count(1)
    flag = args.number(0, "the flag")
    if flag not in (0.0, 1.0):
        raise _BadArgument(f"the flag must be 1 (a reconfiguration starts) or 0 (it ends), got {flag:g}")
    return Reconfiguring(flag == 1.0)


def _deadline(args: Arguments, _style: ArchitecturalStyle, _named: frozenset[str]) -> Operation:
    args.count(1)
    seconds = args.number(0, "the deadline")
    if seconds < 0:
        raise _BadArgument(f"the deadline must be 0 s or later, got {seconds:g}")
    return Deadline(seconds)


def _set_sensor(args: Arguments, style: ArchitecturalStyle, _named: frozenset[str]) -> Operation:
    args.count(2)
    sensor = args.text(0, "the sensor")
    state = args.text(1, "the state").strip().lower()
    key = sensor.strip().lower()
    component = SENSOR_ALIASES.get(key, key)
    switchable = [c.name for c in style.components if c.type == "sensing" or c.name == style.light_source]
    if component not in switchable:
        raise _BadArgument(f"unknown sensor {sensor!r} (known: {', '.join(n.upper() for n in switchable)})")
    if state not in ("on", "off"):
        raise _BadArgument(f"the state must be on or off, got {args.values[1]!r}")
    return Activate((component,)) if state == "on" else Deactivate((component,))


def _nodes(start: bool) -> Callable[[Arguments, ArchitecturalStyle, frozenset[str]], Operation]:
    def read(args: Arguments, style: ArchitecturalStyle, named: frozenset[str]) -> Operation:
        args.count(1)
        node = args.text(0, "the node")
        key = _node_key(node)
        if key in MAP_SERVERS:
            return Nothing(f"CP3's {node} is folded into the localization components here")
        matches = [c.name for c in style.components if _node_key(c.name) == key]
        if not matches:
            raise _BadArgument(f"unknown node {node!r} (known: {', '.join(style.component_names)}, "
                               "or CP3's laserscanNodelet, mapServer, mapServerObs)")
        component = matches[0]
        helpers = tuple(h for h in _feeding_only(component, style) if _node_key(h) not in named)
        return _change((*helpers, component), start, style)
    return read


def _node_key(name: str) -> str:
    """CP3's node ids and our component names compared: laserscanNodelet is laserscan_nodelet."""
    return name.strip().lower().replace("_", "")


def _feeding_only(component: str, style: ArchitecturalStyle) -> tuple[str, ...]:
    """The auxiliaries whose every output only `component` reads. CP3 launched a node with the
    auxiliary that feeds it alone (its aruco started marker detection and marker localization),
    so StartNodes(%aruco%) starts marker_recognizer too — unless the graph starts or kills that
    auxiliary itself, as our own text does."""
    readers: dict[str, set[str]] = {}
    for spec in style.components:
        for topic in spec.subscribes:
            readers.setdefault(topic, set()).add(spec.name)
    return tuple(spec.name for spec in style.components
                 if spec.type == "auxiliary" and spec.publishes and spec.name != component
                 and all(readers.get(topic, set()) == {component} for topic in spec.publishes))


def _component(enable: bool) -> Callable[[Arguments, ArchitecturalStyle, frozenset[str]], Operation]:
    def read(args: Arguments, style: ArchitecturalStyle, _named: frozenset[str]) -> Operation:
        args.count(1)
        name = args.text(0, "the component")
        if name == NAVIGATION:
            return Activate((name,)) if enable else Deactivate((name,))
        if name not in style.component_names:
            raise _BadArgument(f"unknown component {name!r} (known: {', '.join(style.component_names)}, "
                               f"{NAVIGATION})")
        return _change((name,), enable, style)
    return read


def _change(components: tuple[str, ...], activate: bool, style: ArchitecturalStyle) -> Operation:
    """Several components at once go in the style's safe order."""
    order = style.enable_order if activate else style.disable_order
    ordered = tuple(sorted(components, key=order.index))
    return Activate(ordered) if activate else Deactivate(ordered)


_OPERATIONS: dict[str, Callable[[Arguments, ArchitecturalStyle, frozenset[str]], Operation]] = {
    "MoveAbsH": _move,
    "SetSpeed": _set_speed,
    "SetReconfiguring": _reconfiguring,
    "Deadline": _deadline,
    "SetSensor": _set_sensor,
    "StartNodes": _nodes(True),
    "KillNodes": _nodes(False),
    "Enable": _component(True),
    "Disable": _component(False),
}


# --- the safe order of component changes ----------------------------------------------------------

def requirements(style: ArchitecturalStyle) -> dict[str, frozenset[str]]:
    """For each component, every component it needs running first (transitively): the publishers
    of the topics it subscribes, and the `then` of an `implies` whose `if` it is."""
    publishers: dict[str, set[str]] = {}
    for spec in style.components:
        for topic in spec.publishes:
            publishers.setdefault(topic, set()).add(spec.name)
    direct: dict[str, set[str]] = {spec.name: set() for spec in style.components}
    for spec in style.components:
        for topic in spec.subscribes:
            direct[spec.name] |= publishers.get(topic, set()) - {spec.name}
    for constraint in style.constraints:
        if constraint.kind == "implies":
            dependent, required = constraint.components
            direct[dependent].add(required)
    closure: dict[str, frozenset[str]] = {}
    for name in direct:
        seen: set[str] = set()
        todo = list(direct[name])
        while todo:
            other = todo.pop()
            if other not in seen:
                seen.add(other)
                todo.extend(direct[other])
        closure[name] = frozenset(seen)
    return closure


def _safe_order(steps: list[Step], style: ArchitecturalStyle) -> tuple[list[Step], list[str], list[tuple[int, int]]]:
    """Every maximal run of component changes put in a safe order (kept as written when it is
    one); the steps, notes on what moved, and the index ranges that were reordered."""
    needs = requirements(style)
    needs.setdefault(NAVIGATION, frozenset())
    result: list[Step] = []
    notes: list[str] = []
    reordered: list[tuple[int, int]] = []
    index = 0
    while index < len(steps):
        if steps[index].action not in _COMPONENT_ACTIONS:
            result.append(steps[index])
            index += 1
            continue
        end = index
        while end < len(steps) and steps[end].action in _COMPONENT_ACTIONS:
            end += 1
        block = steps[index:end]
        safe = _order_block(block, needs)
        if [s.vertex for s in safe] != [s.vertex for s in block]:
            reordered.append((len(result), len(result) + len(block)))
            notes.append(f"vertices {', '.join(str(s.vertex) for s in block)} run as "
                         f"{', '.join(str(s.vertex) for s in safe)}: producers are activated before their "
                         "subscribers and deactivated after them")
        result += safe
        index = end
    return result, notes, reordered


def _components(step: Step) -> tuple[str, ...]:
    operation = step.operation
    return operation.components if isinstance(operation, Activate | Deactivate) else ()


def _order_block(block: list[Step], needs: dict[str, frozenset[str]]) -> list[Step]:
    """A stable topological order: as written, except where a change must wait for another."""
    count = len(block)
    before: list[set[int]] = [set() for _ in range(count)]  # before[j]: steps that must precede j
    for i in range(count):
        for j in range(i + 1, count):
            a, b = block[i].operation, block[j].operation
            ca, cb = set(_components(block[i])), set(_components(block[j]))
            if ca & cb:
                before[j].add(i)
            elif isinstance(a, Activate) and isinstance(b, Activate) and any(needs[x] & cb for x in ca):
                before[i].add(j)  # b's components are producers a needs: b first
            elif isinstance(a, Deactivate) and isinstance(b, Deactivate) and any(needs[y] & ca for y in cb):
                before[i].add(j)  # b subscribes to what a produces: stop b first
    order: list[int] = []
    while len(order) < count:
        ready = [k for k in range(count) if k not in order and before[k] <= set(order)]
        if not ready:
            stuck = [block[k] for k in range(count) if k not in order]
            raise InstructionGraphError(
                "these component changes cannot be put in a safe order: vertices "
                + ", ".join(str(s.vertex) for s in stuck), stuck[0].vertex, stuck[0].text)
        order.append(ready[0])
    return [block[k] for k in order]
