"""The topics of the architectural style (`config/architecture/`): what each component
publishes and subscribes. The style is the one place these names are written; the component
nodes read them here (the planner reads the whole style in adaptation_manager, which the
managed robot must not import), so the running graph is the one the planner reasons about.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from world_description.config_fields import ConfigFields
from world_description.errors import ConfigFileError
from world_description.input_files import quoted, read_json
from world_description.resources import config_dir


@dataclass(frozen=True)
class ComponentTopics:
    name: str
    publishes: tuple[str, ...]
    subscribes: tuple[str, ...]


@dataclass(frozen=True)
class ArchitectureTopics:
    components: dict[str, ComponentTopics]
    external_topics: tuple[str, ...]  # read by components, published outside the style (odom)
    source: str = ""

    @property
    def topics(self) -> frozenset[str]:
        """Every topic the style names."""
        return frozenset(self.external_topics).union(
            *(set(c.publishes) | set(c.subscribes) for c in self.components.values()))

    def of(self, component: str) -> ComponentTopics:
        """One component's topics; ConfigFileError naming the style when it has no such component."""
        try:
            return self.components[component]
        except KeyError:
            raise ConfigFileError(f"{self.source}: components: no component {quoted(component)} "
                                  f"(known: {', '.join(self.components)})") from None


def default_style_path() -> Path:
    return config_dir() / "architecture" / "cp3_style.json"


def load_architecture_topics(path: str | Path | None = None) -> ArchitectureTopics:
    """Read the topics of a style file; ConfigFileError naming the file, the field and the value."""
    path = Path(path) if path is not None else default_style_path()
    return parse_architecture_topics(read_json(path, "architectural style", error=ConfigFileError,
                                               subject="architectural style is "), str(path))


def parse_architecture_topics(data: Any, source: str) -> ArchitectureTopics:
    fields = ConfigFields(source, ConfigFileError)
    style = fields.json_object(data, "(top level)")
    components: dict[str, ComponentTopics] = {}
    for i, item in enumerate(fields.json_list(style.get("components"), "components", non_empty=True)):
        item = fields.json_object(item, f"components[{i}]")
        name = fields.string(item.get("name"), f"components[{i}].name")
        if name in components:
            raise fields.fail(f"components[{i}].name", f"{quoted(name)} is named twice")
        components[name] = ComponentTopics(
            name, fields.strings(item.get("publishes", []), f"components[{i}].publishes"),
            fields.strings(item.get("subscribes", []), f"components[{i}].subscribes"))
    external = fields.strings(style.get("external_topics", []), "external_topics")
    return ArchitectureTopics(components, external, source)
