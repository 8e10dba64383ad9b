"""The style's topics as the component nodes read them (world_description.architecture_topics):
the same names the planner's reader finds, and bad files refused by file, field and value."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from adaptation_manager.knowledge.architecture import load_style
from world_description.architecture_topics import load_architecture_topics, parse_architecture_topics
from world_description.errors import ConfigFileError


def test_the_cp3_style_names_the_sensing_chain() -> None:
    topics = load_architecture_topics()
    assert topics.of("lidar").publishes == ("scan",)
    assert topics.of("kinect").publishes == ("depth",)
    assert topics.of("camera").publishes == ("image",)
    assert (topics.of("headlamp").publishes, topics.of("headlamp").subscribes) == ((), ())
    assert (topics.of("laserscan_nodelet").subscribes, topics.of("laserscan_nodelet").publishes) == (
        ("depth",), ("scan",))
    assert (topics.of("marker_recognizer").subscribes, topics.of("marker_recognizer").publishes) == (
        ("image",), ("markers",))
    assert topics.external_topics == ("odom",)
    assert topics.topics == {"scan", "depth", "image", "markers", "pose", "odom"}


def test_the_same_topics_as_the_planners_reader() -> None:
    topics, style = load_architecture_topics(), load_style()
    assert tuple(topics.components) == style.component_names
    for spec in style.components:
        assert (topics.of(spec.name).publishes, topics.of(spec.name).subscribes) == (spec.publishes, spec.subscribes)


def test_an_unknown_component_names_the_style() -> None:
    with pytest.raises(ConfigFileError, match=r"cp3_style.json: components: no component 'sonar' \(known: lidar"):
        load_architecture_topics().of("sonar")


@pytest.mark.parametrize(("data", "says"), [
    ([], r"\(top level\): must be a JSON object"),
    ({}, r"components: must be a JSON list"),
    ({"components": []}, r"components: must not be empty"),
    ({"components": [{"name": ""}]}, r"components\[0\].name: must be a non-empty string"),
    ({"components": [{"name": "a"}, {"name": "a"}]}, r"components\[1\].name: 'a' is named twice"),
    ({"components": [{"name": "a", "publishes": "scan"}]}, r"components\[0\].publishes: must be a JSON list"),
    ({"components": [{"name": "a", "subscribes": [3]}]}, r"components\[0\].subscribes\[0\]: must be a non-empty"),
    ({"components": [{"name": "a"}], "external_topics": [""]}, r"external_topics\[0\]: must be a non-empty"),
])
def test_bad_styles_are_refused_by_field(data: object, says: str) -> None:
    with pytest.raises(ConfigFileError, match=f"^style.json: {says}"):
        parse_architecture_topics(data, "style.json")


def test_a_file_that_is_not_json_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "style.json"
    path.write_text("{", encoding="utf-8")
    with pytest.raises(ConfigFileError, match=r"style.json: architectural style is not valid JSON"):
        load_architecture_topics(path)
    path.write_text(json.dumps({"components": [{"name": "x", "publishes": ["t"]}]}), encoding="utf-8")
    assert load_architecture_topics(path).of("x").publishes == ("t",)
