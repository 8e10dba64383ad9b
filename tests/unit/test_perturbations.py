"""Perturbations map onto the simulation; bad ones are refused by name and change nothing."""

from __future__ import annotations

import pytest

from robot_sim.mission import lights_on_edges, obstacle_on_edge
from robot_sim.observations import Pose
from robot_sim.perturbations import PerturbationError, apply_perturbation
from robot_sim.simulation import Simulation
from world_description import Edge, Light, Point, Waypoint, WorldMap, load_map
from world_description.resources import default_map_path


@pytest.fixture
def sim() -> Simulation:
    return Simulation(load_map(default_map_path()), Pose(6.0, 6.0, 0.0))


def test_each_kind_changes_the_world(sim: Simulation) -> None:
    light = sim.world.lighting.ids[0]
    assert "off" in apply_perturbation(sim, "lights_off", light)
    assert not sim.world.lighting.on[0]
    apply_perturbation(sim, "lights_on", light)
    assert sim.world.lighting.on[0]
    apply_perturbation(sim, "sensor_fail", "kinect")
    assert "kinect" in sim.failed
    apply_perturbation(sim, "sensor_restore", "kinect")
    assert "kinect" not in sim.failed
    apply_perturbation(sim, "obstacle_place", "crate", 8.0, 6.0, 0.5)
    assert sim.world.obstacles["crate"].size_m == 0.5
    apply_perturbation(sim, "obstacle_remove", "crate")
    assert "crate" not in sim.world.obstacles
    apply_perturbation(sim, "battery_set", "", value=1234.0)
    assert sim.battery.charge_mwh == 1234.0


@pytest.mark.parametrize(
    ("kind", "target", "value", "message"),
    [
        ("earthquake", "", 0.0, "kind: unknown perturbation 'earthquake'"),
        ("lights_off", "sun", 0.0, "target: unknown light 'sun'"),
        ("sensor_fail", "sonar", 0.0, "target: unknown sensor 'sonar'"),
        ("obstacle_remove", "ghost", 0.0, "target: unknown obstacle 'ghost'"),
        ("obstacle_place", "", 0.0, "target: an obstacle needs an id"),
        ("obstacle_place", "box1", 0.0, "target: obstacle 'box1' already exists"),
        ("battery_set", "", -5.0, "value: battery charge must be within"),
        ("battery_set", "", float("nan"), "value: must be a finite number"),
        ("node_kill", "amcl", 0.0, "applied by the process runner"),
        ("lights_off", "w11|nowhere", 0.0, "target: no edge 'w11|nowhere' in map"),
        ("lights_on", "w11|w12|w13", 0.0, "target: an edge is two waypoints 'a|b', got 'w11|w12|w13'"),
        ("lights_off", "|w12", 0.0, "target: an edge is two waypoints"),
        ("obstacle_place", "w11|nowhere", 0.0, "target: no edge 'w11|nowhere'"),
        ("obstacle_place", "crate", -1.0, "value: a box's size must be positive"),
        ("lights_off", "x" * 10_000, 0.0, r"target: unknown light 'xxx.*\.\.\. \(10002 characters\)"),
    ],
)
def test_bad_perturbations_are_refused(sim: Simulation, kind: str, target: str, value: float, message: str) -> None:
    before = (set(sim.failed), set(sim.world.obstacles), sim.battery.charge_mwh, sim.world.lighting.on.copy())
    with pytest.raises(PerturbationError, match=message):
        apply_perturbation(sim, kind, target, value=value)
    after = (set(sim.failed), set(sim.world.obstacles), sim.battery.charge_mwh, sim.world.lighting.on.copy())
    assert before[:3] == after[:3] and (before[3] == after[3]).all()


def _lit_edge(sim: Simulation) -> tuple[str, str]:
    return next((e.a, e.b) for e in sim.world.map.edges if lights_on_edges(sim.world.map, [(e.a, e.b)]))


def test_lights_of_an_edge_switch_together(sim: Simulation) -> None:
    a, b = _lit_edge(sim)
    lights = lights_on_edges(sim.world.map, [(a, b)])
    done = apply_perturbation(sim, "lights_off", f"{b}|{a}")
    assert done.startswith("lights ") and f"of edge {b}|{a} off" in done
    assert lights <= set(sim.world.lighting.off())
    apply_perturbation(sim, "lights_on", f"{a}|{b}")
    assert not lights & set(sim.world.lighting.off())


def test_an_edge_without_lights_is_refused() -> None:
    world = WorldMap("unlit", "test", {"a": Waypoint("a", Point(0, 0)), "b": Waypoint("b", Point(5, 0))},
                     (Edge("a", "b", 5.0),), lights=(Light("far", Point(0, 30)),))
    sim = Simulation(world, Pose(1.0, 0.0, 0.0))
    with pytest.raises(PerturbationError, match=r"target: edge 'a\|b' has no lights"):
        apply_perturbation(sim, "lights_off", "a|b")
    assert sim.world.lighting.off() == ()


def test_a_box_on_an_edge_lands_in_its_middle_and_goes_by_the_same_name(sim: Simulation) -> None:
    a, b = _lit_edge(sim)
    done = apply_perturbation(sim, "obstacle_place", f"{a}|{b}", x=99.0, y=99.0)
    box = sim.world.obstacles[f"{a}|{b}"]
    x, y = obstacle_on_edge(sim.world.map, a, b)
    assert (box.body.position.x, box.body.position.y) == pytest.approx((x, y))
    assert box.size_m == 0.4 and f"in the middle of edge {a}|{b}" in done
    with pytest.raises(PerturbationError, match="already exists"):
        apply_perturbation(sim, "obstacle_place", f"{a}|{b}")
    apply_perturbation(sim, "obstacle_remove", f"{a}|{b}")
    assert f"{a}|{b}" not in sim.world.obstacles
