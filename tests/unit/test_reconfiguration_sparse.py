"""The sparse reconfiguration model Storm checks plans exactly what Storm's own build of the
exported PRISM text plans: the same reachable states, and bit for bit the same primitive
sequences, times and energies to every target, from each of the 18 start configurations,
with no component and with several sets of components offline."""

from __future__ import annotations

import math

import pytest

from adaptation_manager.knowledge.architecture import (
    ArchitecturalStyle,
    ArchitectureModel,
    ComponentStatus,
    Configuration,
)
from adaptation_manager.knowledge.power import PowerModel, load_power_model
from adaptation_manager.planning.configuration_synthesis import synthesize
from adaptation_manager.planning.prism_literals import number
from adaptation_manager.planning.reconfiguration import (
    Primitive,
    _speed_index,
    _var,
    plan_reconfigurations,
    reconfiguration_model,
)
from adaptation_manager.planning.storm import CheckedModel, Step

OFFLINE_SETS = [(), ("kinect",), ("lidar",), ("camera",), ("amcl", "mrpt"), ("kinect", "headlamp")]


def _primitives(style: ArchitecturalStyle, steps: list[Step]) -> list[Primitive]:
    """The primitives of a run of the PRISM model, read from its action labels."""
    result = []
    for step in steps:
        action = step.action
        if action.startswith("disable_"):
            result.append(Primitive("disable", action.removeprefix("disable_")))
        elif action.startswith("enable_"):
            result.append(Primitive("enable", action.removeprefix("enable_")))
        elif action.startswith("set_speed_"):
            speed = style.speeds_mps[int(action.removeprefix("set_speed_"))]
            result.append(Primitive("set_speed", number(speed)))
    return result


def _from_prism_text(style: ArchitecturalStyle, power: PowerModel, status: dict[str, ComponentStatus],
                     speed_mps: float, offline: tuple[str, ...]
                     ) -> tuple[dict[str, tuple[tuple[Primitive, ...], float, float]], dict[str, float], int]:
    """Plans as the planner made them before the sparse model: Storm parses and builds the
    PRISM text, optimises each property and the policy is followed along its run."""
    targets = synthesize(style, offline)
    model, properties = reconfiguration_model(style, power, status, speed_mps, targets)
    initial: dict[str, object] = {_var(c): int(status[c]) for c in style.component_names}
    initial["speed"] = _speed_index(style, speed_mps)
    checked = CheckedModel.build(model.render(), properties, initial_values=initial)
    plans = {}
    values = {}
    for target in targets:
        time_s, scheduler = checked.optimise(target.id)
        values[target.id] = time_s
        if math.isinf(time_s):
            continue
        speed = _speed_index(style, target.speed_mps)

        def reached(valuation: dict[str, object], target: Configuration = target, speed: int = speed) -> bool:
            return valuation["speed"] == speed and all(
                (valuation[_var(c)] == int(ComponentStatus.ENABLED)) == target.enables(c)
                for c in style.component_names)
        steps = checked.run(scheduler, prefer=lambda cur, nxt, p: p, stop=reached)
        energy = sum(step.rewards["energy"] for step in steps)
        plans[target.id] = (tuple(_primitives(style, steps)), time_s, energy)
    return plans, values, checked.states


@pytest.mark.parametrize("offline", OFFLINE_SETS, ids=lambda o: ",".join(o) or "none")
def test_sparse_model_plans_what_the_prism_text_plans(style: ArchitecturalStyle, offline: tuple[str, ...]) -> None:
    power = load_power_model()
    space = synthesize(style)
    assert len(space) == 18
    for start in space:
        status = dict(ArchitectureModel.running(style, start, frozenset(offline)).status)
        sparse = plan_reconfigurations(style, power, status, start.speed_mps, synthesize(style, offline))
        plans, values, states = _from_prism_text(style, power, status, start.speed_mps, offline)
        assert sparse.states == states, start.id
        assert sparse.values == values, start.id
        assert sorted(sparse.plans) == sorted(plans), start.id
        for target, (primitives, time_s, energy) in plans.items():
            got = sparse.plans[target]
            assert (got.primitives, got.time_s, got.energy_mwh) == (primitives, time_s, energy), (start.id, target)


def test_prism_text_is_rendered_only_when_asked_for(style: ArchitecturalStyle) -> None:
    space = synthesize(style)
    status = ArchitectureModel.running(style, space[0], frozenset()).status
    plans = plan_reconfigurations(style, load_power_model(), status, space[0].speed_mps, space)
    assert "prism" not in vars(plans)
    text = plans.prism
    assert text.startswith("// CoAdapt reconfiguration planning") and plans.prism is text
