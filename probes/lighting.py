"""Lighting: the building's own light feed (coadapt_msgs/LightingStatus) as the set of dark map
edges, `changed` when it differs from the last status and `unchanged` otherwise.

An edge has no direction, so each is written "a|b" with its two waypoints in sorted order, and
the items are sorted: the same darkness is always the same items. The feed repeats its status
once a second; only a change is news (the probe's periodic re-emission says `unchanged`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from probes.observation import LIGHTING, CurrentObservations, Observation

CHANGED = "changed"
UNCHANGED = "unchanged"
SUBJECT = "building"


@dataclass(frozen=True)
class LightingReading:
    """The fields of one coadapt_msgs/LightingStatus, as plain values."""

    lights_off: tuple[str, ...]
    dark_edges: tuple[tuple[str, str], ...]
    stamp_ns: int


def edge_item(a: str, b: str) -> str:
    if not a or not b or "|" in a or "|" in b:
        raise ValueError(f"dark_edges: an edge needs two waypoint names without '|', got {a!r}, {b!r}")
    first, second = sorted((a, b))
    return f"{first}|{second}"


def dark_items(edges: Iterable[tuple[str, str]]) -> tuple[str, ...]:
    return tuple(sorted({edge_item(a, b) for a, b in edges}))


class LightingMonitor:
    def __init__(self) -> None:
        self._current = CurrentObservations()

    def on_status(self, reading: LightingReading) -> list[Observation]:
        """Judge one status; ValueError on a malformed edge."""
        items = dark_items(reading.dark_edges)
        off = sorted(set(reading.lights_off))
        detail = f"lights off: {', '.join(off) or 'none'}; {len(items)} dark edges"
        previous = self._current.get(SUBJECT)
        state = CHANGED if previous is None or previous.items != items else UNCHANGED
        observation = Observation(LIGHTING, SUBJECT, state, float(len(items)), items, detail, reading.stamp_ns)
        self._current.update(Observation(LIGHTING, SUBJECT, UNCHANGED, float(len(items)), items, detail,
                                         reading.stamp_ns))
        return [observation] if state == CHANGED else []

    def current(self) -> list[Observation]:
        return self._current.current()
