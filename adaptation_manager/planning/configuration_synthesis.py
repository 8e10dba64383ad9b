"""Configuration synthesis (the paper's Alloy step) with the clingo ASP solver.

The style's constraints are rendered to an answer-set program; every answer set is one
legal configuration. Offline components can never be chosen.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable

import clingo

from adaptation_manager.knowledge.architecture import ArchitecturalStyle, Configuration


def asp_program(style: ArchitecturalStyle, offline: Iterable[str] = (),
                forbidden_speeds: Iterable[float] = ()) -> str:
    """The answer-set program whose answer sets are the legal configurations."""
    offline = set(offline)
    forbidden = {_speed_code(s) for s in forbidden_speeds}
    facts: list[str] = []
    for spec in style.components:
        facts.append(f"component({_atom(spec.name)}). type({_atom(spec.name)},{_atom(spec.type)}).")
        facts.extend(f'publishes({_atom(spec.name)},"{t}").' for t in spec.publishes)
        facts.extend(f'subscribes({_atom(spec.name)},"{t}").' for t in spec.subscribes)
        if spec.name in offline:
            facts.append(f"offline({_atom(spec.name)}).")
    facts.extend(f'external("{t}").' for t in sorted(style.external_topics))
    codes = [_speed_code(s) for s in style.speeds_mps if _speed_code(s) not in forbidden]
    facts.extend(f"speed({code})." for code in codes)
    rules = [
        "{ on(C) : component(C), not offline(C) }.",
        "1 { speed_on(S) : speed(S) } 1.",
    ]
    for constraint in style.constraints:
        if constraint.kind == "iff":
            a, b = (_atom(n) for n in constraint.components)
            rules.append(f":- on({a}), not on({b}).")
            rules.append(f":- on({b}), not on({a}).")
        elif constraint.kind == "implies":
            a, b = (_atom(n) for n in constraint.components)
            rules.append(f":- on({a}), not on({b}).")
        elif constraint.kind == "exactly_one":
            t = _atom(constraint.type)
            rules.append(f":- not 1 {{ on(C) : type(C,{t}) }} 1.")
        elif constraint.kind == "subscriptions_satisfied":
            rules.append("published(T) :- on(C), publishes(C,T).")
            rules.append(":- on(C), subscribes(C,T), not published(T), not external(T).")
    rules.append("#show on/1. #show speed_on/1.")
    return "\n".join(facts + rules) + "\n"


def synthesize(style: ArchitecturalStyle, offline: Iterable[str] = (),
               forbidden_speeds: Iterable[float] = ()) -> list[Configuration]:
    """Every legal configuration, sorted by id for a stable order. Solved once per style and
    sets (a cold `coadapt plan` asks five times, ~2 ms each)."""
    return list(_solved(style, frozenset(offline), frozenset(forbidden_speeds)))


@functools.lru_cache(maxsize=64)
def _solved(style: ArchitecturalStyle, offline: frozenset[str],
            forbidden_speeds: frozenset[float]) -> tuple[Configuration, ...]:
    control = clingo.Control(["0", "--warn=none"])
    control.add("base", [], asp_program(style, offline, forbidden_speeds))
    control.ground([("base", [])])
    by_code = {_speed_code(s): s for s in style.speeds_mps}
    configurations: list[Configuration] = []

    def on_model(model: clingo.Model) -> None:
        components: set[str] = set()
        speed = 0.0
        for symbol in model.symbols(shown=True):
            if symbol.name == "on":
                components.add(_name(symbol.arguments[0]))
            elif symbol.name == "speed_on":
                speed = by_code[symbol.arguments[0].number]
        chosen = frozenset(components)
        configurations.append(Configuration(style.configuration_id(chosen, speed), chosen, speed))

    control.solve(on_model=on_model)
    return tuple(sorted(configurations, key=lambda c: c.id))


def _speed_code(speed_mps: float) -> int:
    return round(speed_mps * 100)


def _atom(name: str) -> str:
    return f'"{name}"'


def _name(symbol: clingo.Symbol) -> str:
    return symbol.string
