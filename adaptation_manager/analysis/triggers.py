"""When to adapt, and why: the runtime model and the plan being carried out, checked for the facts
that make the plan wrong. Each trigger names its fact; a fact is acted on once (debounced), and
the facts a plan was made knowing are not new to it (`Triggers.known`).

- component_offline: a component of the running configuration is offline (dead or finalized);
- localization_lost: the localization reports the robot lost (each loss is a new fact);
- dark_ahead: a dark edge on the remaining path while the configuration is light-sensitive
  (the style's light-sensitive sensing without its light source: the camera without headlamp);
- obstacle: a harmful collision blocked the edge the robot was on;
- low_battery: the plan's predicted consumption for the rest of the path exceeds the charge;
- instruction_failed: the executor failed an instruction of the plan;
- deadline_miss: the predicted arrival is later than the deadline.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field

from adaptation_manager.knowledge.architecture import ArchitecturalStyle, Configuration
from adaptation_manager.knowledge.runtime_model import RuntimeModel, edge_text

COMPONENT_OFFLINE, LOCALIZATION_LOST, DARK_AHEAD = "component_offline", "localization_lost", "dark_ahead"
OBSTACLE, LOW_BATTERY, INSTRUCTION_FAILED = "obstacle", "low_battery", "instruction_failed"
DEADLINE_MISS, EXECUTOR_RESTARTED, INITIAL = "deadline_miss", "executor_restarted", "initial"
RESUMED = "resumed"  # a restarted manager re-plans from where the robot is
MODES = ("none", "arch-only", "coadapt")
Fact = tuple[str, ...]


@dataclass(frozen=True)
class PlanView:
    """What the analysis needs of the plan being carried out. Predictions are for the rest of
    the path (None: not known); the failure is the executor's, if the plan's goal failed."""

    plan_id: str
    configuration: Configuration
    remaining_path: tuple[str, ...]
    predicted_remaining_mwh: float | None = None
    predicted_arrival_s: float | None = None
    failure: str | None = None  # "vertex N Action: message"
    failure_stamp_s: float = 0.0


@dataclass(frozen=True)
class Trigger:
    kind: str
    fact: Fact
    detail: str
    observed_at_s: float  # sim time of the observation that revealed the fact


@dataclass
class Triggers:
    """The trigger analysis with its memory of the facts already acted on (or planned with)."""

    style: ArchitecturalStyle
    deadline_s: float | None = None  # sim time the robot must arrive by; None: no deadline
    battery_binds: bool = True  # False: the charge is not planned with, so it triggers nothing
    handled: set[Fact] = field(default_factory=set)

    def facts(self, model: RuntimeModel, plan: PlanView) -> list[Trigger]:
        """Every fact that makes `plan` wrong now, new or not, most urgent first."""
        found: list[Trigger] = []
        if plan.failure is not None:
            found.append(Trigger(INSTRUCTION_FAILED, (INSTRUCTION_FAILED, plan.plan_id, plan.failure),
                                 plan.failure, plan.failure_stamp_s))
        for component in sorted(plan.configuration.components & model.offline):
            found.append(Trigger(COMPONENT_OFFLINE, (COMPONENT_OFFLINE, component),
                                 f"{component} is {model.component_states.get(component, 'offline')}",
                                 model.offline_since[component]))
        if model.localization_lost:
            found.append(Trigger(LOCALIZATION_LOST, (LOCALIZATION_LOST, str(model.lost_episodes)),
                                 "localization lost", model.localization_since))
        remaining = [frozenset(p) for p in itertools.pairwise(plan.remaining_path)]
        for edge in remaining:
            if edge in model.blocked:
                found.append(Trigger(OBSTACLE, (OBSTACLE, edge_text(edge)),
                                     f"harmful collision on {edge_text(edge)}", model.blocked[edge]))
        if self.style.is_light_sensitive(plan.configuration):
            for edge in remaining:
                if edge in model.dark:
                    found.append(Trigger(DARK_AHEAD, (DARK_AHEAD, edge_text(edge)),
                                         f"{edge_text(edge)} is dark ahead and {plan.configuration.id} "
                                         "needs light", model.dark[edge]))
        if (self.battery_binds and model.battery_mwh is not None and plan.predicted_remaining_mwh is not None
                and plan.predicted_remaining_mwh > model.battery_mwh):
            found.append(Trigger(LOW_BATTERY, (LOW_BATTERY, plan.plan_id),
                                 f"the rest of the plan needs {plan.predicted_remaining_mwh:.0f} mWh, "
                                 f"{model.battery_mwh:.0f} mWh left", model.battery_stamp_s))
        if (self.deadline_s is not None and plan.predicted_arrival_s is not None
                and plan.predicted_arrival_s > self.deadline_s):
            found.append(Trigger(DEADLINE_MISS, (DEADLINE_MISS, plan.plan_id),
                                 f"predicted arrival {plan.predicted_arrival_s:.1f} s is after the deadline "
                                 f"{self.deadline_s:.1f} s", plan.predicted_arrival_s))
        return found

    def new(self, model: RuntimeModel, plan: PlanView) -> list[Trigger]:
        """The facts not acted on yet."""
        return [t for t in self.facts(model, plan) if t.fact not in self.handled]

    def decide(self, model: RuntimeModel, plan: PlanView) -> Trigger | None:
        """The most urgent new fact, or None. It and every other new fact are then handled: one
        re-plan takes them all into account (and in mode `none` each is reported once)."""
        fresh = self.new(model, plan)
        if not fresh:
            return None
        self.handled.update(t.fact for t in fresh)
        return fresh[0]

    def known(self, model: RuntimeModel, plan: PlanView, knew: Callable[[Trigger], bool] = lambda _: True) -> None:
        """A plan made knowing the model as it is: its facts are not new to it. `knew` says
        which facts the plan's query carried: one that arrived while the planner worked (a
        component seen offline after the query went out) stays new, and is acted on next."""
        self.handled.update(t.fact for t in self.facts(model, plan) if knew(t))
