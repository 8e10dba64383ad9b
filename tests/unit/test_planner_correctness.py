"""Right answers from the planner: predictions of the emitted plan, a battery that never makes
stranding pay and is accounted exactly, CP3's selection, near-ties, impassable CP3 edges, and
the model simplifications (dominance pruning, leaving the battery out, sparse models) that
must change no answer."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from adaptation_manager.planning import planner as planner_module
from adaptation_manager.planning.plan import Plan
from adaptation_manager.planning.planner import REWARD_OF, Planner, PlanRequest
from adaptation_manager.planning.task_model import optima_per_route
from coadapt.bench import connected_waypoints, random_missions
from coadapt.scenario import load_scenario
from tests.conftest import make_map
from tests.unit.test_planner_known_answers import diamond_map
from world_description import WorldMap, load_map
from world_description.resources import config_dir, default_map_path

PlannerFor = Callable[[WorldMap], Planner]
LINE = {"a": (0.0, 0.0), "b": (10.0, 0.0), "c": (20.0, 0.0)}
LINE_EDGES = [("a", "b"), ("b", "c")]
CAMERA_ONLY = ("aruco-camera-24", "aruco-camera-35", "aruco-camera-68")


def summary(plan: Plan) -> tuple[object, ...]:
    p = plan.predicted
    return (plan.status, plan.configuration, plan.reconfigure_at, plan.path,
            None if p is None else (round(p.time_s, 6), round(p.consumed_mwh, 6), round(p.safety, 9)))


def test_predictions_are_those_of_the_emitted_plan(all_configurations: list[str], planner_for: PlannerFor) -> None:
    """Safety first: staying in amcl-kinect-35 (100 s, P 0.95) beats switching to the faster
    lidar at b (P 0.95 * 0.95). A policy that may react to a collision switches after one
    (safety is lost anyway, so time breaks the tie), which made the old prediction 98.75 s;
    the plan the robot gets never switches and takes 100 s."""
    def stats(a: str, b: str, config: str) -> tuple[float, float, float]:
        if (a, b) == ("a", "b"):
            return (50.0, 1.0, 0.05)
        return {"amcl-kinect-35": (50.0, 1.0, 0.0), "amcl-lidar-35": (10.0, 1.0, 0.05)}.get(
            config, (200.0, 1.0, 0.05))
    plan = planner_for(make_map(LINE, LINE_EDGES, all_configurations, stats)).plan(
        PlanRequest(start="a", target="c", configuration="amcl-kinect-35", preference="safety"))
    assert (plan.configuration, plan.reconfiguration) == ("amcl-kinect-35", ())
    assert plan.predicted is not None
    assert plan.predicted.time_s == pytest.approx(100.0)
    assert plan.predicted.safety == pytest.approx(0.95)


def test_a_tiny_gain_on_the_preferred_concern_does_not_buy_a_reconfiguration(
        all_configurations: list[str], planner_for: PlannerFor) -> None:
    """Switching to 0.68 m/s (free) saves 0.1 s of 100 s but draws a third more power: a near-tie
    on time (within NEAR_TIE) goes to utility, so the robot keeps its configuration."""
    def stats(a: str, b: str, config: str) -> tuple[float, float, float]:
        return {"amcl-kinect-35": (50.0, 1.0, 0.0), "amcl-kinect-68": (49.95, 1.0, 0.0)}.get(
            config, (500.0, 1.0, 0.0))
    planner = planner_for(make_map(LINE, LINE_EDGES, all_configurations, stats))
    plan = planner.plan(PlanRequest(start="a", target="c", configuration="amcl-kinect-35"))
    assert (plan.configuration, plan.reconfiguration) == ("amcl-kinect-35", ())
    assert plan.predicted is not None and plan.predicted.time_s == pytest.approx(100.0)
    # a real gain (beyond the tolerance) still wins
    faster = planner_for(make_map(LINE, LINE_EDGES, all_configurations, lambda a, b, c: {
        "amcl-kinect-35": (50.0, 1.0, 0.0), "amcl-kinect-68": (40.0, 1.0, 0.0)}.get(c, (500.0, 1.0, 0.0))))
    assert faster.plan(PlanRequest(start="a", target="c", configuration="amcl-kinect-35")).configuration \
        == "amcl-kinect-68"


AK35_MWH_PER_S = (12658 + 5132 + 250 + 250 + 6026) / 3600  # amcl-kinect-35 moving draw
AK68_MWH_PER_S = (12658 + 5132 + 500 + 14004) / 3600


@pytest.mark.parametrize("preference", ["timeliness", "efficiency", "safety"])
def test_stranding_never_beats_arriving(all_configurations: list[str], planner_for: PlannerFor,
                                        preference: str) -> None:
    """40 mWh: amcl-kinect-35 arrives with 39 mWh (19.5 per edge). Switching (free) to 0.68 m/s
    costs 20.01 mWh on a-b; counted in 10 mWh units rounded up that burns three units and leaves
    the robot stuck at b with one, and the old energy objective scored that stranding (20.01
    + 10 left) below arriving (39), so efficiency found no plan. Now every preference arrives;
    divide and conquer, exact about the battery, may even take 0.68 m/s on b-c (39.51 mWh)."""
    def stats(a: str, b: str, config: str) -> tuple[float, float, float]:
        return {"amcl-kinect-35": (19.5 / AK35_MWH_PER_S, 1.0, 0.0),
                "amcl-kinect-68": (20.01 / AK68_MWH_PER_S, 1.0, 0.0)}.get(config, (500.0, 1.0, 0.0))
    planner = planner_for(make_map(LINE, LINE_EDGES, all_configurations, stats))
    for mode in ("coadapt", "monolithic"):
        plan = planner.plan(PlanRequest(start="a", target="c", configuration="amcl-kinect-35",
                                        battery_mwh=40.0, preference=preference, mode=mode))
        assert (plan.status, plan.path) == ("ok", ("a", "b", "c")), mode
        assert plan.predicted is not None and plan.predicted.consumed_mwh <= 40.0
        if preference == "timeliness" and mode == "coadapt":
            assert (plan.configuration, plan.reconfigure_at) == ("amcl-kinect-68", "b")
            assert plan.predicted.consumed_mwh == pytest.approx(39.51)
        else:
            assert (plan.configuration, plan.reconfigure_at) == ("amcl-kinect-35", None)
            assert plan.predicted.consumed_mwh == pytest.approx(39.0)


# --- CP3 map -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cp3_planner(cp3_map_path: Path) -> Planner:
    return Planner(load_map(cp3_map_path))


def test_impassable_cp3_measurements_are_loaded_and_respected(cp3_planner: Planner) -> None:
    stats = cp3_planner.world.statistics[(frozenset(("l3", "l4")), "aruco-camera-68")]
    assert stats.success_rate == 0.0
    impassable = [key for key, s in cp3_planner.world.statistics.items() if s.success_rate == 0]
    assert len(impassable) == 12
    plan = cp3_planner.plan(PlanRequest(start="l4", target="l3", configuration="aruco-camera-68"))
    assert plan.status == "ok"
    direct = [c for c in plan.candidates if c.feasible and c.path == ("l4", "l3")]
    assert direct, "the direct edge is still a candidate, in another configuration"
    for candidate in direct:  # reconfigure_at None would mean aruco-camera-68 on the dark edge
        assert candidate.configuration not in CAMERA_ONLY and candidate.reconfigure_at == "l4"


@pytest.mark.parametrize("battery", [895.0, 900.0, 910.0, 920.0])
@pytest.mark.parametrize("preference", ["timeliness", "efficiency"])
def test_cp3_binding_battery_finds_the_plan_that_fits(cp3_planner: Planner, battery: float,
                                                      preference: str) -> None:
    """l2 -> l15 needs 892.3 mWh at best: every preference finds it from 895 mWh up."""
    plan = cp3_planner.plan(PlanRequest(start="l2", target="l15", battery_mwh=battery, preference=preference))
    assert plan.status == "ok"
    assert plan.predicted is not None
    assert plan.predicted.consumed_mwh <= battery
    assert plan.predicted.consumed_mwh == pytest.approx(892.297, abs=0.01)
    too_little = cp3_planner.plan(PlanRequest(start="l2", target="l15", battery_mwh=890.0, preference=preference))
    assert too_little.status == "no_solution" and "battery" in too_little.reason


def test_cp3_monolithic_does_not_loop_with_a_binding_battery(cp3_planner: Planner) -> None:
    plan = cp3_planner.plan(PlanRequest(start="l2", target="l15", battery_mwh=960.0, preference="efficiency",
                                        mode="monolithic"))
    assert plan.status == "ok"
    assert len(set(plan.path)) == len(plan.path)
    assert plan.predicted is not None and plan.predicted.consumed_mwh <= 960.0


def test_cp3_favor_timeliness_picks_the_faster_plan(cp3_planner: Planner) -> None:
    """l47 -> l32 with the lidar offline, starting with the camera and headlamp: 215.6 s in
    aruco-camera-headlamp-24 beats 228.5 s in amcl-kinect-24 (the old absolute utility chose
    the slower one because it valued energy far above time)."""
    plan = cp3_planner.plan(PlanRequest(start="l47", target="l32", configuration="aruco-camera-headlamp-68",
                                        offline=("lidar",)))
    assert plan.predicted is not None
    times = sorted(c.predicted.time_s for c in plan.candidates if c.feasible)
    assert plan.predicted.time_s == pytest.approx(times[0])
    assert plan.predicted.time_s == pytest.approx(215.565, abs=0.01)
    assert any(t == pytest.approx(228.46, abs=0.01) for t in times)


def cp3_decision(plan: Plan, weights: dict[str, float]) -> int:
    """Rainbow's DecisionEngineCP3 (balanced), written out again: normalise over the candidates
    (timeliness 1 - t/max t, safety P/max P, energy left/max left), weight, take the first best."""
    feasible = [c for c in plan.candidates if c.feasible]
    max_t = max(c.predicted.time_s for c in feasible)
    max_p = max(c.predicted.safety for c in feasible)
    max_e = max(c.predicted.energy_mwh for c in feasible)
    scores = [weights["time"] * (1 - c.predicted.time_s / max_t) + weights["safety"] * c.predicted.safety / max_p
              + weights["energy"] * c.predicted.energy_mwh / max_e for c in feasible]
    best = max(range(len(feasible)), key=lambda i: (scores[i], -i))
    return plan.candidates.index(feasible[best])


def test_selection_is_cp3s_on_random_cp3_missions(cp3_planner: Planner) -> None:
    world = cp3_planner.world
    rng = np.random.default_rng(2020)
    configurations = sorted(c.id for c in cp3_planner.configuration_space)
    missions = random_missions(rng, connected_waypoints(cp3_planner, world), configurations, 144, "coadapt", 10)
    checked = 0
    for request in missions:
        if rng.random() < 0.25:
            request = dataclasses.replace(request, offline=(str(rng.choice(["lidar", "kinect", "camera"])),))
        plan = cp3_planner.plan(request)
        if plan.status != "ok":
            continue
        chosen = cp3_decision(plan, cp3_planner.profiles[request.preference].weights)
        picked = plan.candidates[chosen]
        assert (picked.path, picked.configuration, picked.reconfigure_at) == (
            plan.path, plan.configuration, plan.reconfigure_at), request
        checked += 1
    assert checked >= 130


def test_sparse_models_give_the_prism_texts_values_on_every_benchmark_mission(cp3_map_path: Path) -> None:
    """The planner solves a sparse MDP; its exported PRISM text, parsed and built by Storm, must
    give every route the same optimum in every concern (the benchmark's missions, both maps)."""
    for path in (default_map_path(), cp3_map_path):
        world = load_map(path)
        planner = Planner(world)
        configurations = sorted(c.id for c in planner.configuration_space)
        missions = random_missions(np.random.default_rng(1), connected_waypoints(planner, world),
                                   configurations, 30, "coadapt", 10)
        if world.name == "cp3":  # and where the battery binds (moves and switches left out)
            missions += [PlanRequest(start="l2", target="l15", battery_mwh=b, preference=p)
                         for b in (900.0, 1000.0) for p in ("timeliness", "efficiency")]
        for request in missions:
            models = route_models_of(planner, request)
            assert models.battery_binds == (request.battery_mwh is not None)
            from_text = optima_per_route(models.problem())
            for concern, reward in REWARD_OF.items():
                sparse = models.mdp.minimum_to_goal(reward)
                values = [sparse[e] for e in models.entries]
                assert values == pytest.approx(from_text[concern], rel=1e-6, abs=1e-9), (request, concern)
                best = [min((p.cost(concern) for p in plans), default=math.inf) for plans in models.plans]
                assert values == pytest.approx(best, rel=1e-6, abs=1e-9), (request, concern)


def route_models_of(planner: Planner, request: PlanRequest) -> planner_module.RouteModels:
    env = planner.validate(request)
    current = planner.configuration(request.configuration or planner.style.default_configuration)
    offline = frozenset(request.offline)
    legal = planner.legal_configurations(offline)
    configurations = list(legal) if current in legal else [current, *legal]
    from adaptation_manager.planning.paths import k_shortest_paths
    paths = k_shortest_paths(env.graph, request.start, request.target, request.paths)
    return planner.route_models(env, request, paths, configurations, current,
                                planner.reconfiguration_plans(current, offline),
                                planner.task_view(request).battery_mwh)


def test_dominance_pruning_changes_no_plan(cp3_map_path: Path) -> None:
    world = load_map(cp3_map_path)
    pruned, unpruned = Planner(world), Planner(world, prune_dominated=False)
    configurations = sorted(c.id for c in pruned.configuration_space)
    missions = random_missions(np.random.default_rng(7), connected_waypoints(pruned, world),
                               configurations, 25, "coadapt", 10)
    differs = 0
    for request in missions:
        a, b = pruned.plan(request), unpruned.plan(request)
        assert summary(a) == summary(b), request
        states = [(x.model_states, y.model_states) for x, y in zip(a.candidates, b.candidates, strict=True)]
        differs += any(x < y for x, y in states)
    assert differs, "pruning made no model smaller: the comparison proves nothing"


def test_leaving_the_battery_out_changes_no_answer(cp3_map_path: Path, all_configurations: list[str],
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """With a full battery the planner leaves it out of the models; keeping it in (every route's
    plans checked against the charge, the whole-map model with a battery variable) must give
    the same plans."""
    world = load_map(cp3_map_path)
    planner, small = Planner(world), Planner(diamond_map(all_configurations))
    configurations = sorted(c.id for c in planner.configuration_space)
    missions = random_missions(np.random.default_rng(11), connected_waypoints(planner, world),
                               configurations, 10, "coadapt", 10)
    mono = [PlanRequest(start="a", target="d", configuration="amcl-kinect-35", offline=("kinect",),
                        preference=p, mode="monolithic", battery_mwh=20000.0)
            for p in ("timeliness", "efficiency", "safety")]
    left_out_plans = [planner.plan(r) for r in missions] + [small.plan(r) for r in mono]
    assert all("battery left out" in p.artifacts[-1].text for p in left_out_plans)
    left_out = [summary(p) for p in left_out_plans]
    monkeypatch.setattr(planner_module, "_battery_unit", lambda worst, battery, unit: unit)
    kept_in = [planner.plan(r) for r in missions] + [small.plan(r) for r in mono]
    assert [summary(p) for p in kept_in] == left_out
    assert all("battery unit" in p.artifacts[-1].text for p in kept_in[len(missions):]), "the battery was in"
    assert all("are left out" in p.artifacts[-1].text for p in kept_in[:len(missions)] if p.status == "ok")


# --- shipped scenarios -------------------------------------------------------------------------


def scenario_request(name: str, **changes: object) -> tuple[Planner, PlanRequest]:
    scenario = load_scenario(config_dir() / "scenarios" / name)
    world = load_map(scenario.map or default_map_path())
    assert scenario.start is not None and scenario.target is not None
    request = PlanRequest(start=scenario.start, target=scenario.target, configuration=scenario.configuration,
                          preference=scenario.preference or "timeliness", battery_mwh=scenario.battery_mwh,
                          offline=scenario.offline, dark=scenario.dark, lights_off=scenario.lights_off,
                          obstacles=scenario.obstacles, current_path=scenario.current_path)
    return Planner(world), dataclasses.replace(request, **changes)  # type: ignore[arg-type]


def test_shipped_lights_out_scenario() -> None:
    """Headlamp broken, the centre corridor w13-w3 dark: co-adaptation keeps the camera off the
    dark edge, arch-only (the route through it kept) must leave the camera-only configuration."""
    planner, request = scenario_request("lights_out.json")
    adapted = planner.plan(request)
    baseline = planner.plan(dataclasses.replace(request, mode="arch-only"))
    assert adapted.status == baseline.status == "ok"
    assert baseline.path == request.current_path
    dark_edge_in = [p for p in (adapted, baseline)
                    if any({a, b} == {"w13", "w3"} for a, b in zip(p.path, p.path[1:], strict=False))]
    for plan in dark_edge_in:
        assert plan.configuration not in CAMERA_ONLY
    assert baseline.configuration is not None and not baseline.configuration.startswith("aruco-camera-headlamp")
    assert adapted.utility is not None and baseline.utility is not None
    assert adapted.utility >= baseline.utility - 1e-9


def test_shipped_low_battery_scenario() -> None:
    """820 mWh: the fastest plan needs more, so the robot takes a slower one that fits; with a
    full battery it takes the faster, dearer one; and every binding level from 815 to 825 mWh
    plans under both timeliness and efficiency (the old energy objective preferred stranding)."""
    planner, request = scenario_request("low_battery.json")
    assert request.battery_mwh == 820.0
    plan = planner.plan(request)
    full = planner.plan(dataclasses.replace(request, battery_mwh=None))
    assert plan.status == full.status == "ok"
    assert plan.predicted is not None and full.predicted is not None
    assert plan.predicted.consumed_mwh <= 820.0 < full.predicted.consumed_mwh
    assert plan.predicted.time_s > full.predicted.time_s
    for battery in (815.0, 820.0, 825.0):
        for preference in ("timeliness", "efficiency"):
            low = planner.plan(dataclasses.replace(request, battery_mwh=battery, preference=preference))
            assert low.status == "ok", (battery, preference)
            assert low.predicted is not None and low.predicted.consumed_mwh <= battery
