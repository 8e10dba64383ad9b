"""Task planning MDP (the paper's Listing 2) over a graph of moves, and its policy read back.

State: location, configuration, reconfigured-once, battery (and aborted). One
reconfiguration action per legal target (cost from the reconfiguration planner), one move
action per directed edge with configuration-dependent probabilities, time and energy written
as conditionals over the configuration (one command per edge builds far faster than one per
edge and configuration). The same generator serves one candidate path (divide and conquer)
and the whole map (monolithic mode).

Semantics, per attempt to traverse an edge in configuration c with statistics (t, s, h):
with probability s the robot arrives, with probability 1 - s it is recovered at the edge's
start and tries again; each attempt costs t seconds and its energy. A successful crossing
collides harmfully with probability h, which the model counts as the additive risk
-ln(1 - h) (reward s * -ln(1 - h) per attempt) instead of a `collided` flag: a policy then
cannot react to a collision, so the policy Storm returns is exactly the plan that is emitted
and its values are that plan's (max P(no harmful collision) = exp(-min risk)). A move's
options hold only the configurations that may take it (the planner leaves out those CP3's
thresholds forbid, and, on candidate routes, those on no plan whose expected need fits the
battery). Every objective is a minimum to "goal": a robot that cannot move aborts and never
arrives, so its time, energy and risk are infinite and not arriving never beats arriving.
Whole-map models that need the battery count it in units of `battery_unit_mwh`,
decremented on arrival by the expected energy of the crossing rounded up (conservative).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from adaptation_manager.planning.storm import CheckedModel, Step

if TYPE_CHECKING:
    from adaptation_manager.planning.prism import PrismModel

PROPERTIES = {
    "time": 'R{"time"}min=? [F "goal"]',
    "energy": 'R{"energy"}min=? [F "goal"]',
    "safety": 'R{"risk"}min=? [F "goal"]',
}
# The preferred concern first; ties broken by the others (time before energy before safety).
TIE_BREAKS = {
    "time": ("time", "energy", "safety"),
    "safety": ("safety", "time", "energy"),
    "energy": ("energy", "time", "safety"),
}


@dataclass(frozen=True)
class MoveOption:
    """Traversal statistics of one directed move in one configuration."""

    time_s: float
    success: float
    hit: float
    energy_mwh: float  # per attempt


@dataclass(frozen=True)
class Move:
    origin: int
    destination: int
    options: dict[int, MoveOption]  # configuration index -> statistics
    route: int = 1  # which candidate route the move belongs to (1..routes)


@dataclass(frozen=True)
class ReconfigurationOption:
    time_s: float
    energy_mwh: float


@dataclass
class TaskProblem:
    locations: list[str]
    start: int
    goal: int
    configurations: list[str]
    initial_configuration: int
    moves: list[Move]
    reconfigurations: dict[int, ReconfigurationOption]  # target index -> cost
    battery_mwh: float
    battery_unit_mwh: float | None  # None: no battery variable (it cannot bind, or moves are pruned)
    comment: str = ""
    routes: int = 1  # several candidate paths share one model: the first action picks one
    route_names: list[str] = field(default_factory=list)
    # where each reconfiguration may happen, as (route, location) pairs; anywhere if None
    reconfigure_where: dict[int, list[tuple[int, int]]] | None = None
    # added to every attempt's risk where the graph has cycles: without it a loop of risk-free
    # edges is a zero-reward end component, on which Storm's minimum to "goal" goes wrong
    risk_floor: float = 0.0

    @property
    def battery_units(self) -> int:
        """The charge left in battery units (rounded down); 0 when the battery is left out."""
        if self.battery_unit_mwh is None:
            return 0
        return max(0, math.floor(self.battery_mwh / self.battery_unit_mwh + 1e-9))

    def need_units(self, option: MoveOption) -> int:
        assert self.battery_unit_mwh is not None
        expected = option.energy_mwh / option.success
        return math.ceil(expected / self.battery_unit_mwh - 1e-9)


@dataclass(frozen=True)
class PolicyStep:
    location: str
    configuration: str
    action: str  # "move" | "reconfigure"
    to: str  # next waypoint, or the target configuration id


@dataclass(frozen=True)
class RouteSolution:
    """The policy optimal for the preferred concern, on one candidate route."""

    optimum: float  # its value (time s, energy mWh or risk)
    steps: tuple[PolicyStep, ...]


@dataclass(frozen=True)
class TaskSolution:
    concern: str
    routes: tuple[RouteSolution, ...]
    prism: str
    properties: dict[str, str]
    states: int
    transitions: int


def build_task_model(problem: TaskProblem) -> PrismModel:
    from adaptation_manager.planning.prism import (  # rendered for export and the whole map only
        BoolVariable,
        Command,
        IntVariable,
        Module,
        PrismModel,
        RewardItem,
        RewardStructure,
        Update,
        choose,
    )
    from adaptation_manager.planning.prism_literals import number
    p = problem
    unit = p.battery_unit_mwh
    robot_vars: list[IntVariable | BoolVariable] = [
        IntVariable("l", 0, len(p.locations) - 1, p.start),
        IntVariable("c", 0, len(p.configurations) - 1, p.initial_configuration),
        BoolVariable("reconfigured", False),
        BoolVariable("aborted", False),
    ]
    if unit is not None:
        robot_vars.append(IntVariable("b", 0, p.battery_units, p.battery_units))
    commands: list[Command] = []
    chosen = "true"
    if p.routes > 1:
        robot_vars.append(IntVariable("route", 0, p.routes, 0))
        chosen = "route>0"
        commands.extend(
            Command(f"route_{r}", "route=0", (Update("1", (("route", str(r)),)),))
            for r in range(1, p.routes + 1)
        )
    time_items: list[RewardItem] = []
    energy_items: list[RewardItem] = []
    risk_items: list[RewardItem] = []
    for target, cost in sorted(p.reconfigurations.items()):
        label = f"reconf_{target}"
        assign: list[tuple[str, str]] = [("c", str(target)), ("reconfigured", "true")]
        guard = f"!stop & {chosen} & !reconfigured"
        if p.reconfigure_where is not None:
            where = p.reconfigure_where.get(target, [])
            if not where:
                continue
            guard += " & (" + " | ".join(
                f"l={loc}" if p.routes == 1 else f"(route={r} & l={loc})" for r, loc in where) + ")"
        if unit is not None:
            units = math.ceil(cost.energy_mwh / unit - 1e-9)
            if units:
                guard += f" & b>={units}"
                assign.append(("b", f"b-{units}"))
        commands.append(Command(label, guard, (Update("1", tuple(assign)),)))
        time_items.append(RewardItem(label, "true", number(cost.time_s)))
        energy_items.append(RewardItem(label, "true", number(cost.energy_mwh)))
    enabled_guards: list[str] = []
    for m, move in enumerate(p.moves):
        usable = dict(sorted(move.options.items()))
        if not usable:
            continue
        label = f"move_{m}"
        guard = f"l={move.origin}" if p.routes == 1 else f"route={move.route} & l={move.origin}"
        if len(usable) < len(p.configurations):
            guard += " & (" + " | ".join(f"c={k}" for k in usable) + ")"
        arrive: list[tuple[str, str]] = [("l", str(move.destination))]
        if unit is not None:
            need = choose("c", [(k, str(p.need_units(o))) for k, o in usable.items()])
            guard += f" & b>={need}"
            arrive.append(("b", f"b-{need}"))
        enabled_guards.append(f"({guard})")
        ok = choose("c", [(k, number(o.success)) for k, o in usable.items()])
        fail = choose("c", [(k, number(1 - o.success)) for k, o in usable.items()])
        updates = [Update(ok, tuple(arrive))]
        if any(o.success < 1 for o in usable.values()):
            updates.append(Update(fail, ()))
        commands.append(Command(label, f"!stop & {guard}", tuple(updates)))
        time_items.append(RewardItem(label, "true", choose(
            "c", [(k, number(o.time_s)) for k, o in usable.items()])))
        energy_items.append(RewardItem(label, "true", choose(
            "c", [(k, number(o.energy_mwh)) for k, o in usable.items()])))
        if p.risk_floor > 0 or any(o.hit > 0 for o in usable.values()):
            risk_items.append(RewardItem(label, "true", choose(
                "c", [(k, number(o.success * crossing_risk(o) + p.risk_floor)) for k, o in usable.items()])))
    can_move = " | ".join(enabled_guards) if enabled_guards else "false"
    commands.append(Command("abort", f"!stop & {chosen} & !({can_move})",
                            (Update("1", (("aborted", "true"),)),)))
    commands.append(Command("end", "stop", (Update("1", ()),)))
    model = PrismModel(
        comment=(
            "CoAdapt task planning (Listing 2 of Camara, Schmerl and Garlan, SEAMS 2020).\n"
            + (p.comment + "\n" if p.comment else "")
            + "locations: " + " ".join(f"{i}={w}" for i, w in enumerate(p.locations)) + "\n"
            + "".join(f"route {r}: {name}\n" for r, name in enumerate(p.route_names, start=1))
            + "configurations: " + " ".join(f"{i}={c}" for i, c in enumerate(p.configurations))
            + (f"\nbattery unit: {number(unit)} mWh" if unit is not None else
               f"\nbattery: plans needing more than {number(p.battery_mwh)} mWh are left out"
               if p.reconfigure_where is not None else
               "\nbattery left out: the charge suffices for any route")
        ),
        constants=[("GOAL", str(p.goal))],
        formulas=[("goal", "l=GOAL"), ("stop", "goal | aborted")],
        labels=[("goal", "goal"), ("stop", "stop")],
    )
    model.modules.append(Module("robot", tuple(robot_vars), tuple(commands)))
    model.rewards.append(RewardStructure("time", tuple(time_items)))
    model.rewards.append(RewardStructure("energy", tuple(energy_items)))
    # PRISM needs an item in every reward structure: a model without collision risk gets a zero
    model.rewards.append(RewardStructure("risk", tuple(risk_items) or (RewardItem("", "true", "0"),)))
    return model


def solve_task(problem: TaskProblem, concern: str) -> TaskSolution:
    """Optimise the preferred concern (ties broken by the others, TIE_BREAKS) and read the
    policy back as the plan it is (the model has no collision flag, so it is one run).

    Storm's policy is optimal from every state, so with several routes in one model the
    state right after picking route r gives that route's own optimum and plan.
    """
    text = build_task_model(problem).render()
    checked = _checked(problem, text)
    optima, scheduler, chosen = checked.lexicographic(TIE_BREAKS[concern])
    routes = []
    for entry in _entries(problem, checked):
        steps = chosen.run(scheduler, prefer=lambda cur, nxt, p: p, start=entry,
                           stop=lambda v: v["l"] == problem.goal or bool(v["aborted"]))
        routes.append(RouteSolution(optimum=optima[entry], steps=tuple(_policy_steps(problem, steps))))
    return TaskSolution(
        concern=concern,
        routes=tuple(routes),
        prism=text,
        properties=dict(PROPERTIES),
        states=checked.states,
        transitions=checked.transitions,
    )


def optima_per_route(problem: TaskProblem) -> dict[str, list[float]]:
    """Each concern's optimum at each route's first state, from the PRISM text (what an exported
    model gives any checker; the planner's sparse models must agree)."""
    checked = _checked(problem, build_task_model(problem).render())
    entries = _entries(problem, checked)
    result = {}
    for concern in PROPERTIES:
        values, _ = checked.optimise_all(concern)
        result[concern] = [values[e] for e in entries]
    return result


def _checked(problem: TaskProblem, text: str) -> CheckedModel:
    return CheckedModel.build(text, PROPERTIES, initial_values={
        "l": problem.start, "c": problem.initial_configuration, "reconfigured": False,
        "aborted": False, "route": 0})


def _entries(problem: TaskProblem, checked: CheckedModel) -> list[int]:
    if problem.routes == 1:
        return [checked.initial]
    return [checked.successor_by_label(checked.initial, f"route_{r}") for r in range(1, problem.routes + 1)]


def _policy_steps(problem: TaskProblem, steps: Sequence[Step]) -> list[PolicyStep]:
    result = []
    for step in steps:
        location = problem.locations[int(step.valuation["l"])]
        configuration = problem.configurations[int(step.valuation["c"])]
        if step.action.startswith("reconf_"):
            target = problem.configurations[int(step.action.removeprefix("reconf_"))]
            result.append(PolicyStep(location, configuration, "reconfigure", target))
        elif step.action.startswith("move_"):
            move = problem.moves[int(step.action.removeprefix("move_"))]
            result.append(PolicyStep(location, configuration, "move", problem.locations[move.destination]))
    return result


def crossing_risk(option: MoveOption) -> float:
    """-ln(1 - h) of one successful crossing, finite even for a certain collision (a user may
    lift the hit threshold): additive along a route, exp(-sum) = P(no harmful collision)."""
    return -math.log1p(-min(option.hit, 1.0 - 1e-12))
