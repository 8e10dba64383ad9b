"""Reconfiguration planning (the paper's Listing 1): the cheapest primitive sequence to each target.

One PRISM module per component (status DISABLED/ENABLED/OFFLINE). Turns remove
interleavings and fix a safe order: first a disable phase (consumers before producers),
then an enable phase (producers before consumers), then the speed parameter; a component
has a turn only for the step its status allows. The turn counter is the local variable of
its own module, `schedule`, which synchronises on every step's action label and advances
the turn: PRISM forbids a labelled (synchronous) command to modify a global variable
(PRISM manual, "The PRISM Language / Global Variables"), and a module may write only its
own variables ("Commands"), so the component modules only read `turn`. One formula
per legal target configuration; `R{"cost"}min=? [F conf_k]` gives the sequence and its time,
the energy the robot spends meanwhile is computed under the same policy. Storm checks that
model built directly as a sparse MDP; the PRISM text is its exported form.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

from adaptation_manager.knowledge.architecture import (
    ArchitecturalStyle,
    ArchitectureModel,
    ComponentStatus,
    Configuration,
)
from adaptation_manager.knowledge.power import SECONDS_PER_HOUR, PowerModel
from adaptation_manager.planning.prism_literals import number
from adaptation_manager.planning.storm import SparseMdp

if TYPE_CHECKING:
    from adaptation_manager.planning.prism import PrismModel


@dataclass(frozen=True)
class Primitive:
    """One reconfiguration step: enable or disable a component, or set the speed."""

    action: str  # "enable" | "disable" | "set_speed"
    target: str  # component name, or the speed in m/s as text

    def __str__(self) -> str:
        return f"{self.action}({self.target})"


@dataclass(frozen=True)
class Reconfiguration:
    target: str
    primitives: tuple[Primitive, ...]
    time_s: float
    energy_mwh: float


@dataclass(frozen=True)
class ReconfigurationPlans:
    plans: dict[str, Reconfiguration]
    render: Callable[[], str]  # the PRISM text of the model (exported, never parsed to plan)
    properties: dict[str, str]
    values: dict[str, float]
    states: int

    @functools.cached_property
    def prism(self) -> str:
        return self.render()


def _var(component: str) -> str:
    return f"s_{component}"


def reconfiguration_model(style: ArchitecturalStyle, power: PowerModel,
                          status: Mapping[str, ComponentStatus], speed_mps: float,
                          targets: Sequence[Configuration]) -> tuple[PrismModel, dict[str, str]]:
    from adaptation_manager.planning import prism  # the model classes load to render for export only
    names = style.component_names
    turns = _turns(style, status)
    speed_turn = len(turns)
    speeds = style.speeds_mps
    speed_index = _speed_index(style, speed_mps)
    model = prism.PrismModel(
        comment=(
            "CoAdapt reconfiguration planning (Listing 1 of Camara, Schmerl and Garlan, SEAMS 2020).\n"
            f"Style {style.name}; status DISABLED=0 ENABLED=1 OFFLINE=2; turns: "
            + " ".join(f"{i}={action}_{c}" for i, (action, c) in enumerate(turns))
            + f" {speed_turn}=speed {speed_turn + 1}=done."
        ),
        constants=[("DISABLED", "0"), ("ENABLED", "1"), ("OFFLINE", "2")],
    )
    standby = " + ".join(
        f"({_var(c)}=ENABLED ? {number(power.components_mwh_per_h.get(c, (0.0, 0.0))[0])} : "
        f"{number(power.components_mwh_per_h.get(c, (0.0, 0.0))[1])})"
        for c in names
    )
    model.formulas.append(("standby_mwh_per_h", standby))
    for k, target in enumerate(targets):
        parts = [
            f"{_var(c)}=ENABLED" if target.enables(c) else f"{_var(c)}!=ENABLED" for c in names
        ]
        parts.append(f"speed={_speed_index(style, target.speed_mps)}")
        model.formulas.append((_goal(k), " & ".join(parts)))
    for component in names:
        v = _var(component)
        commands = []
        for turn, (action, c) in enumerate(turns):
            if c == component:
                before, after = ("ENABLED", "DISABLED") if action == "disable" else ("DISABLED", "ENABLED")
                commands.append(prism.Command(f"{action}_{component}", f"turn={turn} & {v}={before}",
                                              (prism.Update("1", ((v, after),)),)))
        variable = prism.IntVariable(v, 0, 2, int(status[component]))
        model.modules.append(prism.Module(component, (variable,), tuple(commands)))
    speed_commands = tuple(
        prism.Command(f"set_speed_{i}", f"turn={speed_turn} & speed!={i}", (prism.Update("1", (("speed", str(i)),)),))
        for i in range(len(speeds))
    )
    model.modules.append(prism.Module(
        "navigation", (prism.IntVariable("speed", 0, len(speeds) - 1, speed_index),), speed_commands))
    # The schedule takes part in every step (same action label, so the step and the turn
    # change in one transition) and alone may pass a turn or idle once all are done.
    steps = [(f"{action}_{c}", turn) for turn, (action, c) in enumerate(turns)]
    steps += [(f"set_speed_{i}", speed_turn) for i in range(len(speeds))]
    schedule = [prism.Command(label, f"turn={turn}", (prism.Update("1", (("turn", str(turn + 1)),)),))
                for label, turn in steps]
    schedule.append(prism.Command("skip", f"turn<{speed_turn + 1}", (prism.Update("1", (("turn", "turn+1"),)),)))
    schedule.append(prism.Command("done", f"turn={speed_turn + 1}", (prism.Update("1", ()),)))
    model.modules.append(prism.Module("schedule", (prism.IntVariable("turn", 0, speed_turn + 1, 0),), tuple(schedule)))
    step = number(style.step_time_s)
    toggles = [f"{action}_{c}" for action, c in turns]
    model.rewards.append(prism.RewardStructure(
        "cost", tuple(prism.RewardItem(label, "true", step) for label in toggles)))
    energy = f"standby_mwh_per_h * {step} / {number(SECONDS_PER_HOUR)}"
    model.rewards.append(prism.RewardStructure(
        "energy", tuple(prism.RewardItem(label, "true", energy) for label in toggles)))
    return model, _properties(targets)


def plan_reconfigurations(style: ArchitecturalStyle, power: PowerModel,
                          status: Mapping[str, ComponentStatus], speed_mps: float,
                          targets: Sequence[Configuration]) -> ReconfigurationPlans:
    """Cheapest safe primitive sequence, with its time and energy, to every target.

    Storm checks the model built directly as a sparse MDP (`reconfiguration_mdp`), which
    is the reachable part of the PRISM model's state space; parsing and building the PRISM
    text took ~100 ms of a cold `coadapt plan`. The text is rendered only when exported."""
    model = reconfiguration_mdp(style, power, status, speed_mps, targets)
    plans: dict[str, Reconfiguration] = {}
    values: dict[str, float] = {}
    optima = model.mdp.minimum_runs("cost", [_goal(k) for k in range(len(targets))], INITIAL_STATE)
    for target, (time_s, policy_run) in zip(targets, optima, strict=True):
        values[target.id] = time_s
        if math.isinf(time_s):
            continue
        run = [model.choices[state][choice] for state, choice in policy_run]
        # the model is deterministic, so the energy under the policy is the sum along its run
        energy = sum(step.energy_mwh for step in run)
        plans[target.id] = Reconfiguration(
            target.id, tuple(step.primitive for step in run if step.primitive is not None), time_s, energy)

    # as planned, whatever the caller changes later; a partial, not a closure, so that the plans
    # pickle (they are planned in a helper process, see background)
    render = functools.partial(_render, style, power, dict(status), speed_mps, list(targets))
    return ReconfigurationPlans(plans, render, _properties(targets), values, model.mdp.states)


def plan_reconfigurations_from(style: ArchitecturalStyle, power: PowerModel, current: Configuration,
                               offline: frozenset[str], targets: Sequence[Configuration]) -> ReconfigurationPlans:
    """`plan_reconfigurations` from `current` running with `offline` components (the planner's
    cache fills through it, here or in a helper process)."""
    status = ArchitectureModel.running(style, current, offline).status
    return plan_reconfigurations(style, power, status, current.speed_mps, targets)


def _render(style: ArchitecturalStyle, power: PowerModel, status: Mapping[str, ComponentStatus],
            speed_mps: float, targets: Sequence[Configuration]) -> str:
    return reconfiguration_model(style, power, status, speed_mps, targets)[0].render()


INITIAL_STATE = 0


class _Choice(NamedTuple):
    """One choice of the sparse model: what it does (None for a pass of the turn or the
    final idle step), the state it leads to, and the energy spent meanwhile."""

    primitive: Primitive | None
    successor: int
    energy_mwh: float


@dataclass(frozen=True)
class ReconfigurationMdp:
    """The sparse model (label `conf_k` where target k's formula holds), and each state's
    choices in the order they were added."""

    mdp: SparseMdp
    choices: list[list[_Choice]]


def _goal(k: int) -> str:
    return f"conf_{k}"


def _properties(targets: Sequence[Configuration]) -> dict[str, str]:
    return {target.id: f'R{{"cost"}}min=? [F {_goal(k)}]' for k, target in enumerate(targets)}


def reconfiguration_mdp(style: ArchitecturalStyle, power: PowerModel,
                        status: Mapping[str, ComponentStatus], speed_mps: float,
                        targets: Sequence[Configuration]) -> ReconfigurationMdp:
    """The reachable states of `reconfiguration_model`'s PRISM model, explored breadth first
    from its initial state, as a sparse MDP: the same commands (a step on its turn, a pass of
    the turn, the final idle step), the same rewards evaluated the way Storm evaluates the
    text's expressions, and label `conf_k` wherever target k's formula holds."""
    names = style.component_names
    turns = _turns(style, status)
    speed_turn = len(turns)
    step = float(style.step_time_s)
    # Storm folds the text's constant factor `5 / 3600` of `standby_mwh_per_h * 5 / 3600`
    # first (its expression compiler does), so the draw is multiplied by that quotient: the
    # same double as Storm's, not the one `(draw * 5) / 3600` would round to
    per_step = step / SECONDS_PER_HOUR
    standby = [power.components_mwh_per_h.get(c, (0.0, 0.0)) for c in names]
    enabled = int(ComponentStatus.ENABLED)
    targets_at: dict[tuple[tuple[bool, ...], int], list[int]] = {}
    for k, target in enumerate(targets):
        key = (tuple(target.enables(c) for c in names), _speed_index(style, target.speed_mps))
        targets_at.setdefault(key, []).append(k)
    toggles = [
        (Primitive(action, c), names.index(c),
         int(ComponentStatus.DISABLED if action == "disable" else ComponentStatus.ENABLED))
        for action, c in turns
    ]
    set_speed = [Primitive("set_speed", number(speed)) for speed in style.speeds_mps]
    first = (tuple(int(status[c]) for c in names), _speed_index(style, speed_mps), 0)
    index = {first: INITIAL_STATE}
    order = [first]
    mdp = SparseMdp(("cost", "energy"))
    steps_of: list[list[_Choice]] = []
    draws: dict[tuple[int, ...], float] = {}
    no_reward = (0.0, 0.0)

    def add(state: int, primitive: Primitive | None, valuation: tuple[tuple[int, ...], int, int],
            rewards: tuple[float, float]) -> None:
        successor = index.get(valuation)
        if successor is None:
            successor = index[valuation] = len(order)
            order.append(valuation)
        mdp.add_choice(state, [(successor, 1.0)], rewards)
        steps_of[state].append(_Choice(primitive, successor, rewards[1]))

    for statuses, speed, turn in order:  # grows while it is read: breadth first
        state = mdp.add_state()
        steps_of.append([])
        for k in targets_at.get((tuple(s == enabled for s in statuses), speed), ()):
            mdp.label(state, _goal(k))
        if turn < speed_turn:
            primitive, i, after = toggles[turn]
            draw = draws.get(statuses)
            if draw is None:  # summed in the text's order, as Storm sums it
                draw = draws[statuses] = sum(
                    pair[0] if s == enabled else pair[1] for s, pair in zip(statuses, standby, strict=True))
            add(state, primitive, ((*statuses[:i], after, *statuses[i + 1:]), speed, turn + 1),
                (step, draw * per_step))
        elif turn == speed_turn:
            for i, primitive in enumerate(set_speed):
                if i != speed:
                    add(state, primitive, (statuses, i, turn + 1), no_reward)
        add(state, None, (statuses, speed, turn + 1 if turn <= speed_turn else turn), no_reward)
    return ReconfigurationMdp(mdp, steps_of)


def _turns(style: ArchitecturalStyle, status: Mapping[str, ComponentStatus]) -> list[tuple[str, str]]:
    """A turn for each possible step, in the safe order: enabled components may be disabled
    (consumers first), then disabled ones may be enabled (producers first); the speed's turn
    follows. Offline components get no turn, and nothing is switched twice."""
    turns = [("disable", c) for c in style.disable_order if status[c] is ComponentStatus.ENABLED]
    turns += [("enable", c) for c in style.enable_order if status[c] is ComponentStatus.DISABLED]
    return turns


def _speed_index(style: ArchitecturalStyle, speed_mps: float) -> int:
    for i, speed in enumerate(style.speeds_mps):
        if math.isclose(speed, speed_mps, abs_tol=1e-9):
            return i
    raise ValueError(f"speed {speed_mps} is not one of the style's speeds {style.speeds_mps}")
