"""The topics a component publishes and subscribes, read from the architectural style
(config/architecture/cp3_style.json), so that a component node and the planner's model of the
architecture name the same topics: the style is the one place they are written.

Pure: the JSON file only (no ROS, no planner).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from world_description.input_files import InputFileError, read_json
from world_description.resources import config_dir


class StyleTopicsError(ValueError):
    """The style cannot say which topics a component uses; the message names file and field."""


@dataclass(frozen=True)
class ComponentTopics:
    publishes: tuple[str, ...]
    subscribes: tuple[str, ...]
    external: tuple[str, ...]  # what the style's `external_topics` lists (odom: the robot's own)


def default_style_path() -> Path:
    return config_dir() / "architecture" / "cp3_style.json"


def component_topics(component: str, style_path: Path | None = None) -> ComponentTopics:
    """The topics of `component` as the style names them."""
    path = style_path or default_style_path()
    try:
        data = read_json(path, "architectural style")
    except InputFileError as exc:
        raise StyleTopicsError(str(exc)) from None
    if not isinstance(data, dict) or not isinstance(data.get("components"), list):
        raise StyleTopicsError(f"{path}: components: must be a list of components")
    external = _names(data.get("external_topics", []), path, "external_topics")
    for index, spec in enumerate(data["components"]):
        if isinstance(spec, dict) and spec.get("name") == component:
            field = f"components[{index}]"
            return ComponentTopics(_names(spec.get("publishes"), path, f"{field}.publishes"),
                                   _names(spec.get("subscribes"), path, f"{field}.subscribes"), external)
    raise StyleTopicsError(f"{path}: components: no component named {component!r}")


def _names(value: object, path: Path, field: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise StyleTopicsError(f"{path}: {field}: must be a list of topic names, got {value!r}")
    return tuple(value)
