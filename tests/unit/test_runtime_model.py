"""The runtime model: observations → named operations (a table), nothing re-applied when the
probes repeat the current state, and malformed observations refused without a change."""

from __future__ import annotations

import pytest

from adaptation_manager.knowledge.architecture import ArchitecturalStyle
from adaptation_manager.knowledge.runtime_model import Observation, ObservationError, RuntimeModel
from world_description import WorldMap, load_map
from world_description.resources import default_map_path


@pytest.fixture(scope="module")
def world() -> WorldMap:
    return load_map(default_map_path())


@pytest.fixture
def model(style: ArchitecturalStyle, world: WorldMap) -> RuntimeModel:
    return RuntimeModel(style, world, location="w28", configuration="amcl-kinect-35")


OPERATIONS = [
    (Observation("component", "/amcl", "offline", stamp_s=3.0), None, ["mark_component_offline amcl"]),
    (Observation("component", "kinect", "finalized"), None, ["mark_component_offline kinect"]),
    (Observation("component", "/robot1/lidar", "active"), None, ["set_component_state lidar active"]),
    (Observation("lighting", state="changed", items=("w3|w13", "w5|w6")), None, ["set_dark_edges w13|w3 w5|w6"]),
    (Observation("lighting", state="changed", items=("w13|w3",)), None, ["set_dark_edges w13|w3"]),
    (Observation("lighting", state="unchanged"), None, []),  # nothing dark, as before
    (Observation("battery", state="ok", value=52000.4), None, ["set_battery 52000"]),
    (Observation("battery", state="low", value=900.0), None, ["set_battery 900 low"]),
    (Observation("collision", "box1", "harmful", 0.4), ("w5", "w6"), ["add_obstacle w5|w6"]),
    (Observation("collision", "box1", "harmful", 0.4), None, ["note harmful collision with box1 off any edge"]),
    (Observation("collision", "wall", "harmless", 0.1), ("w5", "w6"), ["note harmless collision with wall"]),
    (Observation("localization", "amcl", "lost", 12.0), None, ["set_localization lost amcl"]),
    (Observation("localization", "amcl", "ok", 0.1), None, []),  # already ok
    (Observation("sensor", "lidar", "silent"), None, ["set_sensor_state lidar silent"]),
    (Observation("progress", "w8", "reached"), None, ["note progress reached w8"]),
]


@pytest.mark.parametrize(("observation", "edge", "expected"), OPERATIONS)
def test_observations_become_named_operations(model: RuntimeModel, observation: Observation,
                                              edge: tuple[str, str] | None, expected: list[str]) -> None:
    assert [str(op) for op in model.apply(observation, edge)] == expected


def test_the_model_follows_its_operations(model: RuntimeModel) -> None:
    model.apply(Observation("component", "/kinect", "offline", stamp_s=4.0))
    model.apply(Observation("component", "/planner", "offline", stamp_s=4.0))  # not a component of the style
    model.apply(Observation("lighting", state="changed", items=("w5|w6",), stamp_s=5.0))
    model.apply(Observation("collision", "box", "harmful", 0.5, stamp_s=6.0), ("w8", "w11"))
    model.apply(Observation("battery", state="ok", value=1234.0, stamp_s=7.0))
    assert model.offline == {"kinect"}
    assert model.offline_since == {"kinect": 4.0}
    assert model.dark == {frozenset(("w5", "w6")): 5.0}
    assert model.blocked == {frozenset(("w8", "w11")): 6.0}
    assert (model.battery_mwh, model.battery_stamp_s) == (1234.0, 7.0)
    assert model.history[-1] == "set_battery 1234"
    assert [str(model.set_location("w8", 8.0)), model.location] == ["set_location w8", "w8"]
    assert str(model.set_configuration("amcl-lidar-35", 9.0)) == "set_configuration amcl-lidar-35"


def test_repeated_state_is_not_applied_again(model: RuntimeModel) -> None:
    once = Observation("component", "/amcl", "offline", stamp_s=1.0)
    assert model.apply(once)
    assert model.apply(once) == []
    assert model.apply(Observation("component", "/amcl", "finalized", stamp_s=2.0))  # a new state is logged
    assert model.offline_since["amcl"] == 1.0  # offline since it first went
    assert model.apply(Observation("battery", state="ok", value=100.2)) != []
    assert model.apply(Observation("battery", state="ok", value=99.9)) == []  # the same whole mWh
    edge = ("w5", "w6")
    assert model.apply(Observation("collision", "box", "harmful"), edge) != []
    assert model.apply(Observation("collision", "box", "harmful"), edge) == []  # already blocked


def test_a_component_that_comes_back_is_online(model: RuntimeModel) -> None:
    model.apply(Observation("component", "/amcl", "offline", stamp_s=1.0))
    assert [str(op) for op in model.apply(Observation("component", "/amcl", "inactive"))] == [
        "mark_component_online amcl inactive"]
    assert model.offline == frozenset()


def test_each_loss_of_localization_is_counted(model: RuntimeModel) -> None:
    for state in ("lost", "lost", "degraded", "lost", "ok"):
        model.apply(Observation("localization", "amcl", state))
    assert model.lost_episodes == 2
    assert not model.localization_lost


BAD = [
    (Observation("telepathy", state="ok"), "kind: unknown observation kind 'telepathy'"),
    (Observation("component", "/amcl", "sleepy"), "state: unknown component state 'sleepy'"),
    (Observation("component", "", "offline"), "subject: a component observation names its node"),
    (Observation("lighting", state="changed", items=("w1-w2",)), "items: an edge is written 'a|b', got 'w1-w2'"),
    (Observation("lighting", state="changed", items=("w1|w26",)), "items: no edge 'w1|w26' in map"),
    (Observation("battery", state="ok", value=float("nan")), "value: a battery charge"),
    (Observation("battery", state="ok", value=-1.0), "value: a battery charge"),
    (Observation("progress", "w99", "reached"), "subject: unknown waypoint 'w99'"),
    (Observation("sensor", "", "ok"), "subject: a sensor observation names its sensor"),
    (Observation("battery", state="ok", value=1.0, stamp_s=float("inf")), "stamp: not a time"),
]


@pytest.mark.parametrize(("observation", "message"), BAD)
def test_malformed_observations_are_refused_without_a_change(model: RuntimeModel, observation: Observation,
                                                             message: str) -> None:
    before = (dict(model.component_states), dict(model.dark), model.battery_mwh, list(model.history))
    with pytest.raises(ObservationError, match=message.replace("|", r"\|")):
        model.apply(observation)
    assert (dict(model.component_states), dict(model.dark), model.battery_mwh, list(model.history)) == before
