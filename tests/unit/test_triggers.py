"""The trigger analysis: a table of model states and plans → triggers, debouncing (one adaptation
per new fact), and facts a plan was made knowing."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from adaptation_manager.analysis.triggers import PlanView, Triggers
from adaptation_manager.knowledge.architecture import ArchitecturalStyle, Configuration
from adaptation_manager.knowledge.runtime_model import Observation, RuntimeModel
from adaptation_manager.planning.configuration_synthesis import synthesize
from world_description import WorldMap, load_map
from world_description.resources import default_map_path

PATH = ("w28", "w8", "w11", "w12", "w13", "w14")


@pytest.fixture(scope="module")
def world() -> WorldMap:
    return load_map(default_map_path())


@pytest.fixture(scope="module")
def configurations(style: ArchitecturalStyle) -> dict[str, Configuration]:
    return {c.id: c for c in synthesize(style)}


@pytest.fixture
def model(style: ArchitecturalStyle, world: WorldMap) -> RuntimeModel:
    return RuntimeModel(style, world, location="w28", configuration="amcl-kinect-35")


def observe(*observations: Observation) -> Callable[[RuntimeModel], None]:
    def apply(model: RuntimeModel) -> None:
        for observation in observations:
            model.apply(observation, ("w8", "w11"))
    return apply


CASES = [
    # (what happens, configuration, remaining path, predicted mWh, arrival s, deadline, expected kinds)
    (observe(), "amcl-kinect-35", PATH, 100.0, 50.0, 60.0, []),
    (observe(Observation("component", "/kinect", "offline", stamp_s=2.0)), "amcl-kinect-35", PATH, None, None,
     None, ["component_offline"]),
    (observe(Observation("component", "/kinect", "offline")), "amcl-lidar-35", PATH, None, None, None, []),
    (observe(Observation("component", "/laserscan_nodelet", "finalized")), "amcl-kinect-35", PATH, None, None,
     None, ["component_offline"]),
    (observe(Observation("localization", "amcl", "lost")), "amcl-kinect-35", PATH, None, None, None,
     ["localization_lost"]),
    (observe(Observation("localization", "amcl", "degraded")), "amcl-kinect-35", PATH, None, None, None, []),
    (observe(Observation("lighting", state="changed", items=("w12|w13",))), "aruco-camera-35", PATH, None, None,
     None, ["dark_ahead"]),
    (observe(Observation("lighting", state="changed", items=("w12|w13",))), "aruco-camera-headlamp-35", PATH,
     None, None, None, []),
    (observe(Observation("lighting", state="changed", items=("w12|w13",))), "amcl-lidar-35", PATH, None, None,
     None, []),
    (observe(Observation("lighting", state="changed", items=("w5|w6",))), "aruco-camera-35", PATH, None, None,
     None, []),  # dark, but not on the way
    (observe(Observation("collision", "box", "harmful", 0.5)), "amcl-kinect-35", PATH, None, None, None,
     ["obstacle"]),
    (observe(Observation("collision", "box", "harmless", 0.1)), "amcl-kinect-35", PATH, None, None, None, []),
    (observe(Observation("battery", state="ok", value=50.0)), "amcl-kinect-35", PATH, 100.0, None, None,
     ["low_battery"]),
    (observe(Observation("battery", state="low", value=500.0)), "amcl-kinect-35", PATH, 100.0, None, None, []),
    (observe(), "amcl-kinect-35", PATH, None, 70.0, 60.0, ["deadline_miss"]),
    (observe(), "amcl-kinect-35", PATH, None, 70.0, None, []),
    (observe(Observation("component", "/kinect", "offline"), Observation("localization", "amcl", "lost")),
     "amcl-kinect-35", PATH, None, None, None, ["component_offline", "localization_lost"]),
]


@pytest.mark.parametrize(("happen", "config", "path", "energy", "arrival", "deadline", "kinds"), CASES)
def test_which_facts_trigger(style: ArchitecturalStyle, configurations: dict[str, Configuration],
                             model: RuntimeModel, happen: Callable[[RuntimeModel], None], config: str,
                             path: tuple[str, ...], energy: float | None, arrival: float | None,
                             deadline: float | None, kinds: list[str]) -> None:
    happen(model)
    view = PlanView("p1", configurations[config], path, energy, arrival)
    assert [t.kind for t in Triggers(style, deadline).facts(model, view)] == kinds


def test_failure_comes_first_and_carries_its_stamp(style: ArchitecturalStyle,
                                                   configurations: dict[str, Configuration],
                                                   model: RuntimeModel) -> None:
    model.apply(Observation("component", "/kinect", "offline", stamp_s=3.0))
    view = PlanView("p1", configurations["amcl-kinect-35"], PATH, failure="vertex 4 MoveAbsH: failed lost",
                    failure_stamp_s=9.0)
    found = Triggers(style).facts(model, view)
    assert [(t.kind, t.observed_at_s) for t in found] == [("instruction_failed", 9.0), ("component_offline", 3.0)]


def test_one_adaptation_per_new_fact(style: ArchitecturalStyle, configurations: dict[str, Configuration],
                                     model: RuntimeModel) -> None:
    triggers = Triggers(style)
    view = PlanView("p1", configurations["amcl-kinect-35"], PATH)
    assert triggers.decide(model, view) is None
    model.apply(Observation("component", "/kinect", "offline", stamp_s=1.0))
    first = triggers.decide(model, view)
    assert first is not None and first.kind == "component_offline" and first.observed_at_s == 1.0
    assert triggers.decide(model, view) is None  # the same fact again
    model.apply(Observation("localization", "amcl", "lost"))
    second = triggers.decide(model, view)
    assert second is not None and second.kind == "localization_lost"
    model.apply(Observation("localization", "amcl", "ok"))
    model.apply(Observation("localization", "amcl", "lost"))  # lost again: a new fact
    third = triggers.decide(model, view)
    assert third is not None and third.kind == "localization_lost"


def test_facts_a_plan_was_made_knowing_are_not_new(style: ArchitecturalStyle,
                                                   configurations: dict[str, Configuration],
                                                   model: RuntimeModel) -> None:
    model.apply(Observation("lighting", state="changed", items=("w12|w13",)))
    triggers = Triggers(style, deadline_s=10.0)
    view = PlanView("p2", configurations["aruco-camera-35"], PATH, predicted_arrival_s=20.0)
    triggers.known(model, view)
    assert triggers.new(model, view) == []
    later = PlanView("p3", configurations["aruco-camera-35"], PATH, predicted_arrival_s=20.0)
    assert [t.kind for t in triggers.new(model, later)] == ["deadline_miss"]  # a new plan's own prediction


def test_an_unplanned_battery_triggers_nothing(style: ArchitecturalStyle, configurations: dict[str, Configuration],
                                               model: RuntimeModel) -> None:
    model.apply(Observation("battery", state="low", value=10.0))
    view = PlanView("p1", configurations["amcl-kinect-35"], PATH, predicted_remaining_mwh=500.0)
    assert Triggers(style, battery_binds=False).facts(model, view) == []
