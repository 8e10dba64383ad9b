"""The co-adaptation planner: divide and conquer as in the paper, plus two comparison modes.

1. configuration synthesis (clingo), 2. reconfiguration planning (Storm, Listing 1), both
cached per current configuration and offline set, 3. k shortest loop-free paths (Yen),
4. task planning per candidate (Storm, Listing 2, as a sparse MDP of each route's plans),
5. CP3's selection over the candidates. `arch-only` fixes the path to the current one;
`monolithic` solves one MDP over the whole map instead of steps 3-4.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

from adaptation_manager.errors import InvalidInputError, ModelCheckingError
from adaptation_manager.execution.instruction_graph import build_instruction_graph
from adaptation_manager.knowledge.architecture import (
    ArchitecturalStyle,
    Configuration,
    find_configuration,
    load_style,
)
from adaptation_manager.knowledge.environment import (
    DerivedStatisticsModel,
    EnvironmentModel,
    load_derived_model,
)
from adaptation_manager.knowledge.power import SECONDS_PER_HOUR, PowerModel, load_power_model
from adaptation_manager.knowledge.task import TaskState
from adaptation_manager.knowledge.utility import (
    Ideal,
    UtilityProfile,
    load_profiles,
    score,
    selection_scores,
    utility,
)
from adaptation_manager.planning.background import Pending, in_background
from adaptation_manager.planning.budget import Deadline, solve_in_worker
from adaptation_manager.planning.configuration_synthesis import synthesize
from adaptation_manager.planning.paths import (
    EXACT_UP_TO,
    RoadMap,
    has_path,
    k_shortest_paths,
    road_map,
    shortest_path_length,
)
from adaptation_manager.planning.plan import MODES, Candidate, Plan, Prediction, PrismArtifact
from adaptation_manager.planning.reconfiguration import (
    Primitive,
    ReconfigurationPlans,
    plan_reconfigurations_from,
)
from adaptation_manager.planning.route_plans import RoutePlan, evaluate_plan, route_mdp, route_plans
from adaptation_manager.planning.storm import SparseMdp
from adaptation_manager.planning.task_model import (
    PROPERTIES,
    Move,
    MoveOption,
    ReconfigurationOption,
    TaskProblem,
    build_task_model,
    solve_task,
)
from world_description.model import WorldMap


@dataclass(frozen=True)
class PlanRequest:
    start: str
    target: str
    configuration: str | None = None  # current configuration id; the style's default if None
    preference: str = "timeliness"
    battery_mwh: float | None = None  # full battery if None
    offline: tuple[str, ...] = ()
    dark: tuple[tuple[str, str], ...] = ()
    obstacles: tuple[tuple[str, str], ...] = ()
    lights_off: tuple[str, ...] = ()
    mode: str = "coadapt"
    paths: int = 10
    current_path: tuple[str, ...] = ()  # what arch-only keeps; the shortest path if empty
    battery_unit_mwh: float = 10.0
    monolithic_battery_levels: int = 200
    history: tuple[str, ...] = ()  # what happened so far (waypoints reached, perturbations seen)
    success_threshold: float = 0.1  # below it a configuration cannot take an edge (CP3: 0.1)
    hit_threshold: float = 0.1  # above it neither (CP3's MapTranslator.TRAVERSAL_HIT_THRESHOLD)
    timeout_s: float | None = None  # planning budget; PlanningBudgetExceeded when it runs out


# Near-ties on the preferred concern go to the absolute utility, not to a fixed tie-break: plans
# of one route within this much of its optimum (time and energy relative, safety absolute).
NEAR_TIE = {"time": 0.01, "energy": 0.01, "safety": 0.001}
REWARD_OF = {"time": "time", "energy": "energy", "safety": "risk"}
# Whole-map models have cycles: each attempt adds this much risk (at most ~1e-7 on a route,
# far inside the safety near-tie) so that no risk-free loop looks as good as arriving.
WHOLE_MAP_RISK_FLOOR = 1e-9


ReconfigurationKey = tuple[str, frozenset[str]]  # the current configuration's id, the offline set


def reconfigurations_ahead(style: ArchitecturalStyle, power: PowerModel, configuration_id: str | None,
                           offline: Iterable[str]) -> dict[ReconfigurationKey, Pending[ReconfigurationPlans]]:
    """The reconfiguration planning a request from `configuration_id` (None: the style's default)
    with `offline` will need, started in the background (background.in_background) so that a
    cold `coadapt plan` plans it while it reads the map; hand it to Planner(early_reconfigurations=).
    Nothing is started for inputs the request will reject, or for an empty set of targets."""
    try:
        offline_set = style.check_components(list(offline), "offline")
        current = find_configuration(synthesize(style), configuration_id or style.default_configuration, "config")
    except InvalidInputError:
        return {}
    targets = synthesize(style, offline_set)
    if not targets:
        return {}
    return {(current.id, offline_set): in_background(plan_reconfigurations_from, style, power, current,
                                                     offline_set, targets)}


@dataclass(frozen=True)
class RouteModels:
    """The candidate routes of one request as the planner solves them: every feasible plan of
    each route, Storm's sparse MDP of those plans with each route's first state, and the
    same model as PRISM text (`problem`, rendered only when exported or checked)."""

    paths: list[list[str]]
    plans: list[list[RoutePlan]]
    mdp: SparseMdp
    entries: list[int]
    problem: Callable[[], TaskProblem]
    battery_binds: bool


@dataclass
class Planner:
    """Holds the models that do not change between requests, and caches what depends only on
    the current configuration and the offline set; `plan()` is otherwise a pure function."""

    world: WorldMap
    style: ArchitecturalStyle = field(default_factory=load_style)
    power: PowerModel = field(default_factory=load_power_model)
    profiles: dict[str, UtilityProfile] = field(default_factory=load_profiles)
    derived: DerivedStatisticsModel = field(default_factory=load_derived_model)
    prune_dominated: bool = True  # drop dominated configurations before solving (no optimum changes)
    # how the whole-map model's Storm worker starts (budget.solve_in_worker; None: forkserver, safe
    # with threads); a benchmark without threads passes "fork" to count the worker's memory as its own
    worker_start_method: str | None = None
    # reconfiguration planning started before the map was read (reconfigurations_ahead)
    early_reconfigurations: Mapping[ReconfigurationKey, Pending[ReconfigurationPlans]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.power.check_components(self.style)  # the files name the style's components
        self.derived.check_components(self.style)
        self.configuration_space = synthesize(self.style)
        self._legal: dict[frozenset[str], list[Configuration]] = {}
        self._reconfigurations: dict[ReconfigurationKey, ReconfigurationPlans] = {}
        self._draws: dict[str, float] = {}  # moving draw per configuration, mWh per second
        self.road_map = road_map(self.world)  # what path searches read, without networkx

    def _graph(self, env: EnvironmentModel) -> RoadMap:
        """What k_shortest_paths searches: the road map, or on a map too big for networkx's
        order the networkx graph its A* searches need."""
        return self.road_map if len(self.road_map) <= EXACT_UP_TO else env.graph

    def close(self) -> None:
        """Forget the caches (the planner holds no processes or files)."""
        self._legal.clear()
        self._reconfigurations.clear()

    def __enter__(self) -> Planner:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def configuration(self, config_id: str, field_name: str = "configuration") -> Configuration:
        return find_configuration(self.configuration_space, config_id, field_name)

    def legal_configurations(self, offline: frozenset[str]) -> list[Configuration]:
        """Every legal configuration without the offline components (clingo, once per set)."""
        found = self._legal.get(offline)
        if found is None:
            found = self._legal[offline] = synthesize(self.style, offline)
        return found

    def reconfiguration_plans(self, current: Configuration, offline: frozenset[str]) -> ReconfigurationPlans:
        """The cheapest primitive sequence to every legal target: it depends only on the
        current configuration and the offline set, so it is planned once per change."""
        key = (current.id, offline)
        found = self._reconfigurations.get(key)
        if found is None:
            early = self.early_reconfigurations.get(key)
            if early is not None:  # the stage's time is then only the wait for it
                found = early.result()
            else:
                found = plan_reconfigurations_from(self.style, self.power, current, offline,
                                                   self.legal_configurations(offline))
            self._reconfigurations[key] = found
        return found

    def environment(self, request: PlanRequest) -> EnvironmentModel:
        env = EnvironmentModel(self.world, self.style, self.derived)
        env.set_dark(request.dark, "dark")
        for a, b in request.obstacles:
            env.add_obstacle(a, b, "obstacles")
        env.switch_off(request.lights_off)
        return env

    def task_view(self, request: PlanRequest) -> TaskState:
        """The task model's view of a request: where, where to, and the charge left."""
        battery = self.power.battery_capacity_mwh if request.battery_mwh is None else request.battery_mwh
        return TaskState(request.start, request.target, battery, request.history)

    def validate(self, request: PlanRequest) -> EnvironmentModel:
        if request.mode not in MODES:
            raise InvalidInputError(f"mode: unknown mode {request.mode!r} (known: {', '.join(MODES)})")
        if request.preference not in self.profiles:
            raise InvalidInputError(
                f"preference: unknown preference {request.preference!r} (known: {', '.join(self.profiles)})"
            )
        if request.paths < 1:
            raise InvalidInputError(f"paths: must be at least 1, got {request.paths}")
        if request.battery_mwh is not None and not 0 <= request.battery_mwh <= self.power.battery_capacity_mwh:
            raise InvalidInputError(
                f"battery: must be between 0 and {self.power.battery_capacity_mwh:g} mWh, got {request.battery_mwh:g}"
            )
        if request.timeout_s is not None and not (math.isfinite(request.timeout_s) and request.timeout_s > 0):
            raise InvalidInputError(f"timeout: must be a positive number of seconds, got {request.timeout_s}")
        if request.battery_unit_mwh <= 0:
            raise InvalidInputError(f"battery_unit_mwh: must be positive, got {request.battery_unit_mwh}")
        self.style.check_components(request.offline, "offline")
        env = self.environment(request)
        env.check_waypoint(request.start, "start")
        env.check_waypoint(request.target, "target")
        if request.start == request.target:
            raise InvalidInputError(f"target: the robot is already at {request.target!r}")
        if not has_path(self.road_map, request.start, request.target):
            raise InvalidInputError(f"target: {request.target!r} is unreachable from {request.start!r}")
        if request.current_path:
            path = list(request.current_path)
            if path[0] != request.start or path[-1] != request.target:
                raise InvalidInputError(
                    f"current_path: must run from {request.start!r} to {request.target!r}, got {path}"
                )
            for a, b in itertools.pairwise(path):
                env.edge(a, b, "current_path")
        return env

    def plan(self, request: PlanRequest) -> Plan:
        """The plan for a request; PlanningBudgetExceeded when request.timeout_s runs out."""
        started = time.perf_counter()
        env = self.validate(request)
        deadline = Deadline(request.timeout_s, started)
        current = self.configuration(request.configuration or self.style.default_configuration, "config")
        offline = frozenset(request.offline)
        battery = self.task_view(request).battery_mwh
        profile = self.profiles[request.preference]
        plan = Plan("no_solution", request.mode, request.preference, request.start, request.target, current.id)
        timing = plan.timing_s

        t = time.perf_counter()
        legal = self.legal_configurations(offline)
        timing["configuration_synthesis"] = time.perf_counter() - t
        plan.legal_configurations = len(legal)
        if not legal:
            plan.reason = f"no legal configuration with offline components {sorted(offline)}"
            return self._finish(plan, started)

        t = time.perf_counter()
        reconf = self.reconfiguration_plans(current, offline)
        timing["reconfiguration_planning"] = time.perf_counter() - t
        plan.artifacts.append(PrismArtifact(
            "reconfiguration", lambda: reconf.prism, reconf.properties, reconf.values))
        configurations = list(legal) if current in legal else [current, *legal]
        if current not in legal:
            plan.notes.append(f"configuration {current.id} uses an offline component; the robot must reconfigure")

        t = time.perf_counter()
        if request.mode == "monolithic":
            paths: list[list[str]] = []
        elif request.mode == "arch-only":
            paths = [list(request.current_path)] if request.current_path else k_shortest_paths(
                self._graph(env), request.start, request.target, 1, deadline)
        else:
            paths = k_shortest_paths(self._graph(env), request.start, request.target, request.paths, deadline)
        timing["path_finding"] = time.perf_counter() - t
        ideal = self._ideal(shortest_path_length(self.road_map, request.start, request.target))

        t = time.perf_counter()
        concern = profile.preferred_concern
        if request.mode == "monolithic":
            battery_binds = self._plan_whole_map(plan, env, request, configurations, current, reconf, battery,
                                                 ideal, profile, deadline)
        else:
            models = self.route_models(env, request, paths, configurations, current, reconf, battery)
            deadline.check("enumerating the route plans")
            battery_binds = models.battery_binds
            self._plan_routes(plan, models, configurations, current, reconf, battery, ideal, profile, concern)
        timing["task_planning"] = time.perf_counter() - t
        self._statistics(plan, env, paths or [list(c.path) for c in plan.candidates], configurations)
        feasible = [c for c in plan.candidates if c.feasible]
        if not feasible:
            count = f"none of the {len(plan.candidates)} candidate route(s) reaches the target with certainty"
            if battery_binds:
                plan.reason = f"{count}: battery {battery:.0f} mWh is too little for them in any legal configuration"
            else:
                plan.reason = (f"{count}: some edge of each can be taken by no legal configuration "
                               "(failed components, darkness or obstacles beyond the thresholds)")
            return self._finish(plan, started)
        best = max(feasible, key=lambda c: c.selection_score)  # the first (shortest) of equals
        plan.status = "ok"
        plan.configuration = best.configuration
        plan.reconfigure_at = best.reconfigure_at
        plan.reconfiguration = best.reconfiguration
        plan.path = best.path
        plan.speed_mps = self.configuration(best.configuration).speed_mps
        plan.predicted = best.predicted
        plan.utility = best.utility
        plan.instruction_graph = build_instruction_graph(
            best.path,
            {w: wp.position for w, wp in self.world.waypoints.items()},
            current.speed_mps,
            best.reconfigure_at,
            [(p.action, p.target) for p in best.reconfiguration],
        )
        return self._finish(plan, started)

    def _finish(self, plan: Plan, started: float) -> Plan:
        plan.timing_s["total"] = time.perf_counter() - started
        return plan

    def _ideal(self, distance_m: float) -> Ideal:
        fastest = max(self.style.speeds_mps)
        per_metre = min(
            self._draw_mwh_per_s(c) / c.speed_mps for c in self.configuration_space
        )
        return Ideal(time_s=distance_m / fastest, energy_mwh=distance_m * per_metre)

    def route_models(self, env: EnvironmentModel, request: PlanRequest, paths: list[list[str]],
                     configurations: list[Configuration], current: Configuration,
                     reconf: ReconfigurationPlans, battery: float) -> RouteModels:
        """Every feasible plan of each candidate route and Storm's MDP of them."""
        usable = self._usable(configurations, reconf)
        options: dict[tuple[str, str], dict[int, MoveOption]] = {}
        routes: list[list[Move]] = []
        for r, path in enumerate(paths, start=1):
            route = []
            for a, b in itertools.pairwise(path):
                if (a, b) not in options:
                    options[(a, b)] = self._options(env, a, b, configurations, usable, request)
                route.append(Move(0, 0, options[(a, b)], route=r))
            routes.append(route)
        c0 = configurations.index(current)
        reconfigurations = self._reconfiguration_options(configurations, current, reconf)
        if self.prune_dominated:
            flat, reconfigurations = _without_dominated(
                [m for route in routes for m in route], reconfigurations, c0)
            it = iter(flat)
            routes = [[next(it) for _ in route] for route in routes]
        worst = max(_dearest(route) for route in routes) + _dearest_reconfiguration(reconfigurations)
        binds = _battery_unit(worst, battery, request.battery_unit_mwh) is not None
        plans = [route_plans(r, route, c0, reconfigurations, battery if binds else None)
                 for r, route in enumerate(routes)]
        mdp, entries = route_mdp(routes, c0, reconfigurations, plans)

        def problem() -> TaskProblem:
            return self._routes_problem(paths, routes, plans, configurations, c0, reconfigurations, battery, binds)
        return RouteModels(paths, plans, mdp, entries, problem, binds)

    def _plan_routes(self, plan: Plan, models: RouteModels, configurations: list[Configuration],
                     current: Configuration, reconf: ReconfigurationPlans, battery: float,
                     ideal: Ideal, profile: UtilityProfile, concern: str) -> None:
        """Per route, Storm's optimum of the preferred concern; among the route's plans within
        NEAR_TIE of it, the one of best absolute utility; then CP3's selection over routes."""
        optimum = models.mdp.minimum_to_goal(REWARD_OF[concern])
        chosen: list[RoutePlan | None] = []
        for r, (plans, entry) in enumerate(zip(models.plans, models.entries, strict=True)):
            best_value = optimum[entry]
            enumerated = min((p.cost(concern) for p in plans), default=math.inf)
            # Storm iterates to a relative precision of 1e-6; a gross difference is a bug
            if not math.isclose(best_value, enumerated, rel_tol=1e-4, abs_tol=1e-9):
                raise ModelCheckingError(
                    f"route {r + 1}: Storm's optimum {best_value!r} differs from its best plan {enumerated!r}")
            best = min(plans, key=lambda q: q.cost(concern), default=None)
            near = [p for p in plans if best is not None and _near(concern, p, best)]
            chosen.append(max(near, key=lambda p: self._absolute(p, ideal, profile)) if near else None)
        finite = [p for p in chosen if p is not None]
        picked = selection_scores(profile, [(p.time_s, battery - p.consumed_mwh, p.safety) for p in finite])
        scores = iter(picked)
        for path, route_plan in zip(models.paths, chosen, strict=True):
            candidate = self._candidate(path, route_plan, configurations, current, reconf, battery, ideal,
                                        profile, models.mdp.states)
            if route_plan is not None:
                candidate = _with_selection(candidate, next(scores))
            plan.candidates.append(candidate)
        plan.artifacts.append(PrismArtifact(
            "task_candidates", lambda: _render(models.problem()), {concern: PROPERTIES[concern]},
            {f"route_{r}.optimum": optimum[e] for r, e in enumerate(models.entries, start=1)}))

    def _absolute(self, p: RoutePlan, ideal: Ideal, profile: UtilityProfile) -> float:
        return utility(profile, score(ideal, p.time_s, p.consumed_mwh, p.safety))

    def _candidate(self, path: list[str], route_plan: RoutePlan | None, configurations: list[Configuration],
                   current: Configuration, reconf: ReconfigurationPlans, battery: float, ideal: Ideal,
                   profile: UtilityProfile, states: int) -> Candidate:
        if route_plan is None:
            return Candidate(tuple(path), current.id, None, (),
                             Prediction(math.inf, battery, math.inf, 0.0),
                             {"time": 0.0, "safety": 0.0, "energy": 0.0}, 0.0, False, states)
        configuration, reconfigure_at = current.id, None
        primitives: tuple[Primitive, ...] = ()
        if route_plan.reconfigure_at is not None and route_plan.target is not None:
            configuration = configurations[route_plan.target].id
            reconfigure_at = path[route_plan.reconfigure_at]
            primitives = reconf.plans[configuration].primitives
        scores = score(ideal, route_plan.time_s, route_plan.consumed_mwh, route_plan.safety)
        return Candidate(
            path=tuple(path),
            configuration=configuration,
            reconfigure_at=reconfigure_at,
            reconfiguration=primitives,
            predicted=Prediction(route_plan.time_s, battery - route_plan.consumed_mwh,
                                 route_plan.consumed_mwh, route_plan.safety),
            scores={"time": scores.time, "safety": scores.safety, "energy": scores.energy},
            utility=utility(profile, scores),
            feasible=True,
            model_states=states,
        )

    def _plan_whole_map(self, plan: Plan, env: EnvironmentModel, request: PlanRequest,
                        configurations: list[Configuration], current: Configuration,
                        reconf: ReconfigurationPlans, battery: float, ideal: Ideal,
                        profile: UtilityProfile, deadline: Deadline) -> bool:
        """One MDP over the whole map; the plan is the run of its policy (one run: the model
        has no collision flag), and its metrics are computed on that run. Storm's PRISM
        builder runs in a worker process, where a budget or Ctrl-C can stop it."""
        problem = self._whole_map_problem(env, request, configurations, current, reconf, battery)
        deadline.check("building the whole-map model")
        solution = solve_in_worker(solve_task, (problem, profile.preferred_concern), deadline,
                                   "task planning (whole map)", self.worker_start_method)
        steps = solution.routes[0].steps
        path = [request.start] + [s.to for s in steps if s.action == "move"]
        switch = next(((i, s) for i, s in enumerate(steps) if s.action == "reconfigure"), None)
        at = target = None
        if switch is not None:
            at = sum(1 for s in steps[:switch[0]] if s.action == "move")
            target = configurations.index(next(c for c in configurations if c.id == switch[1].to))
        route_plan = None
        if path[-1] == request.target:
            usable = self._usable(configurations, reconf)
            moves = [Move(0, 0, self._options(env, a, b, configurations, usable, request))
                     for a, b in itertools.pairwise(path)]
            route_plan = evaluate_plan(0, moves, configurations.index(current), at, target,
                                       self._reconfiguration_options(configurations, current, reconf))
            if route_plan is None:
                raise ModelCheckingError("the whole-map policy takes an edge its configuration may not")
        candidate = self._candidate(path, route_plan, configurations, current, reconf, battery, ideal, profile,
                                    solution.states)
        plan.candidates.append(_with_selection(candidate, 1.0) if route_plan is not None else candidate)
        plan.artifacts.append(PrismArtifact(
            "task_whole_map", solution.prism, solution.properties,
            {f"{profile.preferred_concern}_optimum": solution.routes[0].optimum}))
        return problem.battery_unit_mwh is not None

    def _options(self, env: EnvironmentModel, a: str, b: str, configurations: list[Configuration],
                 usable: set[int], request: PlanRequest) -> dict[int, MoveOption]:
        """What each usable configuration expects on a-b; none where CP3's thresholds forbid
        (the one place that decides which configuration may take an edge)."""
        options = {}
        for k, configuration in enumerate(configurations):
            if k not in usable:
                continue
            traversal = env.traversal(a, b, configuration)
            if traversal.hit > request.hit_threshold or traversal.success < request.success_threshold \
                    or traversal.success <= 0:
                continue
            energy = self._draw_mwh_per_s(configuration) * traversal.time_s
            options[k] = MoveOption(traversal.time_s, traversal.success, traversal.hit, energy)
        return options

    def _draw_mwh_per_s(self, configuration: Configuration) -> float:
        draw = self._draws.get(configuration.id)
        if draw is None:
            draw = self._draws[configuration.id] = (
                self.power.moving_mwh_per_h(configuration) / SECONDS_PER_HOUR)
        return draw

    def _reconfiguration_options(self, configurations: list[Configuration], current: Configuration,
                                 reconf: ReconfigurationPlans) -> dict[int, ReconfigurationOption]:
        options = {}
        for k, configuration in enumerate(configurations):
            found = reconf.plans.get(configuration.id)
            if configuration.id != current.id and found is not None:
                options[k] = ReconfigurationOption(found.time_s, found.energy_mwh)
        return options

    def _usable(self, configurations: list[Configuration], reconf: ReconfigurationPlans) -> set[int]:
        return {k for k, c in enumerate(configurations) if c.id in reconf.plans}

    def _whole_map_problem(self, env: EnvironmentModel, request: PlanRequest,
                           configurations: list[Configuration], current: Configuration,
                           reconf: ReconfigurationPlans, battery: float) -> TaskProblem:
        usable = self._usable(configurations, reconf)
        locations = sorted(self.world.waypoints, key=_natural)
        index = {w: i for i, w in enumerate(locations)}
        moves = []
        for edge in self.world.edges:
            for a, b in ((edge.a, edge.b), (edge.b, edge.a)):
                moves.append(Move(index[a], index[b],
                                  self._options(env, a, b, configurations, usable, request)))
        reconfigurations = self._reconfiguration_options(configurations, current, reconf)
        if self.prune_dominated:
            moves, reconfigurations = _without_dominated(moves, reconfigurations, configurations.index(current))
        # A memoryless policy that arrives follows a simple path in each of its two phases (before
        # and after the one reconfiguration; the model has no collision flag), so twice the
        # dearest crossing of every edge bounds the charge any route it takes can need.
        worst = 2 * _dearest(moves[::2]) + _dearest_reconfiguration(reconfigurations)
        unit = _battery_unit(worst, battery, max(request.battery_unit_mwh,
                                                 battery / request.monolithic_battery_levels))
        comment = f"whole map, target {request.target}"
        return TaskProblem(
            locations=locations, start=index[request.start], goal=index[request.target],
            configurations=[c.id for c in configurations],
            initial_configuration=configurations.index(current),
            moves=moves, reconfigurations=reconfigurations,
            battery_mwh=battery, battery_unit_mwh=unit, comment=comment,
            risk_floor=WHOLE_MAP_RISK_FLOOR,
        )

    def _statistics(self, plan: Plan, env: EnvironmentModel, paths: list[list[str]],
                    configurations: list[Configuration]) -> None:
        counts = {"measured": 0, "derived": 0}
        seen: set[frozenset[str]] = set()
        for path in paths:
            for a, b in itertools.pairwise(path):
                key = frozenset((a, b))
                if key in seen:
                    continue
                seen.add(key)
                for configuration in configurations:
                    counts[env.traversal(a, b, configuration).source] += 1
        plan.statistics = counts
        if counts["derived"]:
            plan.notes.append(
                f"{counts['derived']} of {sum(counts.values())} edge statistics were derived from the model "
                "in config/statistics/derived_model.json (the map has no measurement for them)"
            )


    def _routes_problem(self, paths: list[list[str]], routes: list[list[Move]], plans: list[list[RoutePlan]],
                        configurations: list[Configuration], c0: int,
                        reconfigurations: dict[int, ReconfigurationOption], battery: float,
                        binds: bool) -> TaskProblem:
        """The candidate routes as one PRISM model (the exported form of the sparse MDP): where
        the battery binds, moves and reconfigurations on no feasible plan are left out."""
        locations: list[str] = []
        for path in paths:
            locations.extend(w for w in path if w not in locations)
        index = {w: i for i, w in enumerate(locations)}
        moves = []
        where: dict[int, list[tuple[int, int]]] | None = {} if binds else None
        for r, (path, route, feasible) in enumerate(zip(paths, routes, plans, strict=True), start=1):
            keep_until = max((len(route) if p.reconfigure_at is None else p.reconfigure_at for p in feasible),
                             default=-1)
            for j, (move, (a, b)) in enumerate(zip(route, itertools.pairwise(path), strict=True)):
                options = move.options
                if binds and j >= keep_until:
                    options = {k: o for k, o in options.items() if k != c0}
                moves.append(Move(index[a], index[b], options, route=r))
            if where is not None:
                for p in feasible:
                    if p.reconfigure_at is not None and p.target is not None:
                        where.setdefault(p.target, []).append((r, index[path[p.reconfigure_at]]))
        return TaskProblem(
            locations=locations, start=index[paths[0][0]], goal=index[paths[0][-1]],
            configurations=[c.id for c in configurations], initial_configuration=c0,
            moves=moves, reconfigurations=reconfigurations,
            battery_mwh=battery, battery_unit_mwh=None,
            comment=f"{len(paths)} candidate path(s)",
            routes=len(paths), route_names=[" ".join(p) for p in paths],
            reconfigure_where=where,
        )


def _near(concern: str, plan: RoutePlan, best: RoutePlan) -> bool:
    if concern == "safety":
        return plan.safety >= best.safety - NEAR_TIE["safety"]
    return plan.cost(concern) <= best.cost(concern) * (1.0 + NEAR_TIE[concern]) + 1e-9


def _with_selection(candidate: Candidate, selection_score: float) -> Candidate:
    return dataclasses.replace(candidate, selection_score=selection_score)


def _render(problem: TaskProblem) -> str:
    return build_task_model(problem).render()


def _without_dominated(moves: list[Move], reconfigurations: dict[int, ReconfigurationOption],
                       current: int) -> tuple[list[Move], dict[int, ReconfigurationOption]]:
    """Drop configurations another one beats or equals everywhere: on every move at least as
    usable, with no more expected time or energy and no more collision chance, and no dearer
    to reconfigure to. Switching a policy from the dominated one to its dominator loses
    nothing in any concern, so every optimum survives while the model shrinks."""
    def cost(k: int) -> tuple[float, float]:
        if k == current:
            return (0.0, 0.0)
        option = reconfigurations.get(k)
        return (math.inf, math.inf) if option is None else (option.time_s, option.energy_mwh)

    def beats(better: int, worse: int) -> bool:
        if any(b > w for b, w in zip(cost(better), cost(worse), strict=True)):
            return False
        for move in moves:
            w = move.options.get(worse)
            if w is None:
                continue
            b = move.options.get(better)
            if b is None or b.hit > w.hit or b.time_s / b.success > w.time_s / w.success \
                    or b.energy_mwh / b.success > w.energy_mwh / w.success:
                return False
        return True

    candidates = sorted({current, *reconfigurations})
    dominated = {
        worse for worse in candidates if worse != current and any(
            better != worse and beats(better, worse)
            and not (beats(worse, better) and worse < better)
            for better in candidates
        )
    }
    kept_moves = [
        Move(m.origin, m.destination, {k: o for k, o in m.options.items() if k not in dominated}, m.route)
        for m in moves
    ]
    return kept_moves, {k: o for k, o in reconfigurations.items() if k not in dominated}


def _dearest(moves: list[Move]) -> float:
    """The charge crossing every one of these moves once in its dearest configuration needs."""
    return sum(
        max((o.energy_mwh / o.success for o in m.options.values() if o.success > 0), default=0.0)
        for m in moves
    )


def _dearest_reconfiguration(options: dict[int, ReconfigurationOption]) -> float:
    return max((r.energy_mwh for r in options.values()), default=0.0)


def _battery_unit(worst_mwh: float, battery_mwh: float, unit_mwh: float) -> float | None:
    """The battery is a state variable only where it can bind: when the dearest route the
    policy could take needs more than the charge left. Otherwise it cannot change any
    decision, and leaving it out shrinks the model several times."""
    return unit_mwh if worst_mwh > battery_mwh else None



def _natural(name: str) -> tuple[str, int]:
    digits = "".join(ch for ch in name if ch.isdigit())
    return (name.rstrip("0123456789"), int(digits) if digits else -1)
