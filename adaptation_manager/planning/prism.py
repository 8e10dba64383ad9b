"""A small typed PRISM model, rendered to standard PRISM text (no Storm-only extensions).

Planners build these objects; only `render()` turns them into text, so no model is ever
assembled by string concatenation scattered over the planner.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field


@dataclass(frozen=True)
class IntVariable:
    name: str
    low: int
    high: int
    init: int

    def render(self) -> str:
        return f"{self.name} : [{self.low}..{self.high}] init {self.init};"


@dataclass(frozen=True)
class BoolVariable:
    name: str
    init: bool

    def render(self) -> str:
        return f"{self.name} : bool init {'true' if self.init else 'false'};"


Variable = IntVariable | BoolVariable


@dataclass(frozen=True)
class Update:
    probability: str  # an expression; "1" for a deterministic update
    assignments: tuple[tuple[str, str], ...]

    def render(self) -> str:
        body = " & ".join(f"({name}'={value})" for name, value in self.assignments) or "true"
        return body if self.probability == "1" else f"{self.probability} : {body}"


@dataclass(frozen=True)
class Command:
    label: str
    guard: str
    updates: tuple[Update, ...]

    def render(self) -> str:
        return f"[{self.label}] {self.guard} -> {' + '.join(u.render() for u in self.updates)};"


@dataclass(frozen=True)
class Module:
    name: str
    variables: tuple[Variable, ...]
    commands: tuple[Command, ...]


@dataclass(frozen=True)
class RewardItem:
    label: str  # "" for a state reward
    guard: str
    value: str


@dataclass(frozen=True)
class RewardStructure:
    name: str
    items: tuple[RewardItem, ...]


@dataclass
class PrismModel:
    comment: str
    constants: list[tuple[str, str]] = field(default_factory=list)  # (name, int value)
    globals: list[Variable] = field(default_factory=list)
    formulas: list[tuple[str, str]] = field(default_factory=list)
    labels: list[tuple[str, str]] = field(default_factory=list)
    modules: list[Module] = field(default_factory=list)
    rewards: list[RewardStructure] = field(default_factory=list)

    def render(self) -> str:
        lines = [f"// {line}" for line in self.comment.splitlines()]
        lines += ["", "mdp", ""]
        lines += [f"const int {name} = {value};" for name, value in self.constants]
        lines += [f"global {v.render()}" for v in self.globals]
        lines += [f"formula {name} = {expr};" for name, expr in self.formulas]
        lines.append("")
        for module in self.modules:
            lines.append(f"module {module.name}")
            lines += [f"  {v.render()}" for v in module.variables]
            lines += [f"  {c.render()}" for c in module.commands]
            lines += ["endmodule", ""]
        for reward in self.rewards:
            lines.append(f'rewards "{reward.name}"')
            for item in reward.items:
                label = f"[{item.label}] " if item.label else ""
                lines.append(f"  {label}{item.guard} : {item.value};")
            lines += ["endrewards", ""]
        lines += [f'label "{name}" = {expr};' for name, expr in self.labels]
        return "\n".join(lines) + "\n"


def choose(selector: str, values: Sequence[tuple[int, str]]) -> str:
    """A conditional over integer selector values: `(selector=k1 | selector=k2) ? v : ...`.

    The caller guarantees the selector holds one of the keys (its command's guard says so),
    so the most common value needs no test and becomes the final else. Keys sharing a value
    share one test. Storm's builder evaluates every expression in every state and its parser
    reads every character, so the shorter the expression the faster the model builds."""
    groups: dict[str, list[int]] = {}
    for key, value in values:
        groups.setdefault(value, []).append(key)
    if not groups:
        raise ValueError("choose needs at least one case")
    ordered = sorted(groups.items(), key=lambda item: (-len(item[1]), item[1][0]))
    expr = ordered[0][0]
    for value, keys in reversed(ordered[1:]):
        test = " | ".join(f"{selector}={k}" for k in keys)
        expr = f"(({test}) ? {value} : {expr})"
    return expr
