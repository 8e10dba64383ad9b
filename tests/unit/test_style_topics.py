"""Component nodes read their topic names from the architectural style, the one place they are
written; a style that cannot say them is refused by file and field."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robot_sim.components.style_topics import ComponentTopics, StyleTopicsError, component_topics, default_style_path


def test_the_localizations_topics_are_the_styles() -> None:
    assert component_topics("amcl") == ComponentTopics(("pose",), ("scan", "odom"), ("odom",))
    assert component_topics("mrpt") == component_topics("amcl")
    assert component_topics("aruco") == ComponentTopics(("pose",), ("markers", "odom"), ("odom",))


def _style(tmp_path: Path, change: dict[str, object]) -> Path:
    data = json.loads(default_style_path().read_text(encoding="utf-8"))
    data.update(change)
    path = tmp_path / "style.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def test_a_component_the_style_lacks_is_refused() -> None:
    with pytest.raises(StyleTopicsError, match=r"components: no component named 'gps'"):
        component_topics("gps")


@pytest.mark.parametrize(("change", "says"), [
    ({"components": {"amcl": 1}}, r"components: must be a list of components"),
    ({"external_topics": "odom"}, r"external_topics: must be a list of topic names, got 'odom'"),
    ({"components": [{"name": "amcl", "publishes": ["pose"], "subscribes": ["scan", ""]}]},
     r"components\[0\]\.subscribes: must be a list of topic names"),
])
def test_a_malformed_style_is_refused_by_field(tmp_path: Path, change: dict[str, object], says: str) -> None:
    with pytest.raises(StyleTopicsError, match=says):
        component_topics("amcl", _style(tmp_path, change))


def test_an_unreadable_style_is_refused_by_file(tmp_path: Path) -> None:
    broken = tmp_path / "style.json"
    broken.write_text("{", encoding="utf-8")
    with pytest.raises(StyleTopicsError, match=r"style.json: architectural style is not valid JSON"):
        component_topics("amcl", broken)
