"""The one error an instruction graph gives when it cannot run: where it is and what is wrong.

A graph is refused before anything moves, so the message must let whoever wrote it find the
fault at once: the line and column in the CP3 text (when it came as text), the vertex, and the
action as written. `failed_vertex` and `failed_action` feed the executor's result fields.
"""

from __future__ import annotations

from adaptation_manager.errors import InvalidInputError


class InstructionGraphError(InvalidInputError):
    """A graph that is malformed or asks for something this robot cannot do."""

    def __init__(self, problem: str, vertex: int | None = None, action: str = "",
                 line: int = 0, column: int = 0) -> None:
        self.problem = problem
        self.vertex = vertex
        self.action = action
        self.line = line
        self.column = column
        self.also: tuple[InstructionGraphError, ...] = ()
        super().__init__(self.render())

    def render(self) -> str:
        where = []
        if self.line:
            where.append(f"line {self.line}, column {self.column}")
        if self.vertex is not None:
            where.append(f"vertex {self.vertex}")
        if self.action:
            where.append(self.action)
        head = ": ".join(where)
        text = f"{head}: {self.problem}" if head else self.problem
        if self.also:
            others = "; ".join(e.short() for e in self.also)
            text += f" (and {len(self.also)} more: {others})"
        return text

    def short(self) -> str:
        """Vertex, action and problem without its explanation in brackets, for the list of
        further problems."""
        parts = [f"vertex {self.vertex}" if self.vertex is not None else "", self.action,
                 self.problem.split(" (", 1)[0]]
        return ": ".join(p for p in parts if p)

    def with_others(self, others: tuple[InstructionGraphError, ...]) -> InstructionGraphError:
        """This error, its message also naming the further problems found after it."""
        self.also = others
        self.args = (self.render(),)
        return self

    @property
    def failed_action(self) -> str:
        """The action's name (for a result field): 'SetLocalizationFidelity', or ''."""
        return self.action.split("(", 1)[0].strip()
