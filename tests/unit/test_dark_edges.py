"""The building's light feed (robot_sim.lighting.dark_edges): an edge is dark when the lights
that light it, those mission.lights_on_edges switches off to darken it, are all off."""

from __future__ import annotations

import pytest

from robot_sim.lighting import dark_edges
from robot_sim.mission import lights_on_edges
from robot_sim.observations import Pose
from robot_sim.simulation import Simulation
from world_description import Light, Point, Waypoint, WorldMap, load_map
from world_description.model import Edge
from world_description.resources import default_map_path


@pytest.fixture(scope="module")
def building() -> WorldMap:
    return load_map(default_map_path())


def test_all_lights_on_leaves_nothing_dark(building: WorldMap) -> None:
    assert dark_edges(building, ()) == ()


def test_the_buildings_dark_corridors_are_dark_from_the_start(building: WorldMap) -> None:
    """The shipped building has lights that are off by design: the feed reports their edges."""
    off = {light.id for light in building.lights if not light.on}
    assert off, "the shipped building has lights off"
    dark = dark_edges(building, off)
    assert dark and all(building.is_dark(edge) for edge in dark)


def test_switching_off_an_edges_lights_darkens_it(building: WorldMap) -> None:
    lit = [e for e in building.edges if lights_on_edges(building, [(e.a, e.b)])]
    assert lit, "the shipped building has lit corridors"
    for edge in lit:
        off = lights_on_edges(building, [(edge.a, edge.b)])
        dark = dark_edges(building, off)
        assert edge in dark
        # and only edges whose every light is among those
        for other in dark:
            assert {light.id for light in building.lights_near(other)} <= off
            assert building.is_dark(other, frozenset(off))


def test_one_light_of_two_off_is_not_dark() -> None:
    world = WorldMap("two lights", "test", {"a": Waypoint("a", Point(0, 0)), "b": Waypoint("b", Point(10, 0)),
                                            "c": Waypoint("c", Point(10, 10))},
                     (Edge("a", "b", 10.0), Edge("b", "c", 10.0)),
                     lights=(Light("l1", Point(2, 0)), Light("l2", Point(6, 0))))
    assert dark_edges(world, {"l1"}) == ()
    assert dark_edges(world, {"l1", "l2"}) == (Edge("a", "b", 10.0),)
    assert Edge("b", "c", 10.0) not in dark_edges(world, {"l1", "l2"}), "no light reaches it: not reported"


def test_the_simulations_lights_report_what_is_off(building: WorldMap) -> None:
    sim = Simulation(building, Pose(6.0, 6.0, 0.0))
    initially = tuple(light.id for light in building.lights if not light.on)
    assert sim.world.lighting.off() == initially
    for light in initially:
        sim.switch_light(light, True)
    first, second = sim.world.lighting.ids[:2]
    sim.switch_light(second, False)
    sim.switch_light(first, False)
    assert sim.world.lighting.off() == (first, second), "in the map's order"
