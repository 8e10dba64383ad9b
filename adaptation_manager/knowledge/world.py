"""Which map a node runs on: a path, "" for the shipped building, or "CP3" for the original CP3
map in the reference data beside the checkout; loaded with its statistics checked against the
style's configurations (as `coadapt plan` loads it)."""

from __future__ import annotations

from pathlib import Path

from adaptation_manager.knowledge.architecture import ArchitecturalStyle
from adaptation_manager.planning.configuration_synthesis import synthesize
from world_description import WorldMap, load_map
from world_description.resources import default_map_path, shared_cp3_dir

CP3_MAP_NAME = "CP3"
CP3_MAP_FILE = "cp3_base_cp3.json"


def map_path(text: str) -> Path:
    if not text:
        return default_map_path()
    if text.upper() == CP3_MAP_NAME:
        return shared_cp3_dir() / CP3_MAP_FILE
    return Path(text)


def load_world(text: str, style: ArchitecturalStyle) -> WorldMap:
    """The map `text` names; MapError naming the file and the problem."""
    return load_map(map_path(text), configurations=[c.id for c in synthesize(style)])
