"""Scenario files: a mission (start, target, configuration, preference, battery), the
perturbations in force (offline components, dark edges, lights off, obstacles) and, for
`coadapt run`, perturbations scheduled in simulated time ("T KIND ARGS", as --perturb)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.knowledge.config_files import read_json_object
from coadapt.perturbation_syntax import PerturbationSyntaxError, ScheduledPerturbation, parse_scheduled
from world_description.input_files import quoted
from world_description.resources import config_dir

FIELDS = {"name", "description", "map", "start", "target", "configuration", "preference",
          "battery_mwh", "offline", "dark", "lights_off", "obstacles", "current_path", "perturbations"}


@dataclass(frozen=True)
class Scenario:
    name: str = ""
    description: str = ""
    map: Path | None = None
    start: str | None = None
    target: str | None = None
    configuration: str | None = None
    preference: str | None = None
    battery_mwh: float | None = None
    offline: tuple[str, ...] = ()
    dark: tuple[tuple[str, str], ...] = ()
    lights_off: tuple[str, ...] = ()
    obstacles: tuple[tuple[str, str], ...] = ()
    current_path: tuple[str, ...] = field(default_factory=tuple)
    perturbations: tuple[ScheduledPerturbation, ...] = ()


def load_scenario(path: str | Path) -> Scenario:
    path = Path(path)
    data = read_json_object(path, "scenario")
    unknown = sorted(k for k in data if k not in FIELDS and not k.startswith("_"))
    if unknown:
        raise InvalidInputError(f"{path}: unknown field(s) {', '.join(unknown)} (known: {', '.join(sorted(FIELDS))})")

    def text(name: str) -> str | None:
        value = data.get(name)
        if value is not None and (not isinstance(value, str) or not value or "\0" in value):
            raise InvalidInputError(f"{path}: {name}: must be a non-empty string without NUL, got {quoted(value)}")
        return value

    def strings(name: str, unique: bool = True) -> tuple[str, ...]:
        value = data.get(name, [])
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise InvalidInputError(f"{path}: {name}: must be a list of strings, got {quoted(value)}")
        repeated = sorted(v for v, n in Counter(value).items() if n > 1)
        if unique and repeated:
            raise InvalidInputError(f"{path}: {name}: lists {quoted(repeated[0])} more than once")
        return tuple(value)

    def pairs(name: str) -> tuple[tuple[str, str], ...]:
        value = data.get(name, [])
        ok = isinstance(value, list) and all(
            isinstance(p, list) and len(p) == 2 and all(isinstance(w, str) for w in p) for p in value
        )
        if not ok:
            raise InvalidInputError(
                f"{path}: {name}: must be a list of [waypoint, waypoint] pairs, got {quoted(value)}")
        return tuple((a, b) for a, b in value)

    def scheduled() -> tuple[ScheduledPerturbation, ...]:
        found = []
        for i, text in enumerate(strings("perturbations", unique=False)):
            try:
                found.append(parse_scheduled(text))
            except PerturbationSyntaxError as exc:
                raise InvalidInputError(f"{path}: perturbations[{i}]: {exc}") from None
        return tuple(found)

    battery: Any = data.get("battery_mwh")
    if battery is not None and (isinstance(battery, bool) or not isinstance(battery, (int, float))):
        raise InvalidInputError(f"{path}: battery_mwh: must be a number, got {quoted(battery)}")
    map_name = text("map")
    map_path = None
    if map_name is not None:
        candidates = [path.parent / map_name, config_dir() / "maps" / map_name]
        map_path = next((c for c in candidates if c.exists()), candidates[0])
    return Scenario(
        name=text("name") or path.stem,
        description=text("description") or "",
        map=map_path,
        start=text("start"),
        target=text("target"),
        configuration=text("configuration"),
        preference=text("preference"),
        battery_mwh=float(battery) if battery is not None else None,
        offline=strings("offline"),
        dark=pairs("dark"),
        lights_off=strings("lights_off"),
        obstacles=pairs("obstacles"),
        current_path=strings("current_path", unique=False),
        perturbations=scheduled(),
    )
