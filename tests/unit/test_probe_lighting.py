"""The lighting monitor on its own: dark edges as sorted "a|b" items, changed only when the
set differs, unchanged in the re-emission."""

from __future__ import annotations

import pytest

from probes.lighting import CHANGED, UNCHANGED, LightingMonitor, LightingReading, dark_items
from probes.observation import LIGHTING


def status(*edges: tuple[str, str], off: tuple[str, ...] = (), stamp_ns: int = 0) -> LightingReading:
    return LightingReading(lights_off=off, dark_edges=edges, stamp_ns=stamp_ns)


def test_edges_have_no_direction_and_items_are_sorted() -> None:
    assert dark_items([("w9", "w2"), ("w1", "w3"), ("w2", "w9")]) == ("w1|w3", "w2|w9")


def test_the_first_status_is_a_change_and_a_repeat_is_not() -> None:
    monitor = LightingMonitor()
    [first] = monitor.on_status(status(stamp_ns=5))
    assert (first.kind, first.state, first.items, first.stamp_ns) == (LIGHTING, CHANGED, (), 5)
    assert monitor.on_status(status(stamp_ns=6)) == []
    [dark] = monitor.on_status(status(("w12", "w11"), off=("light3",), stamp_ns=7))
    assert (dark.state, dark.items, dark.value) == (CHANGED, ("w11|w12",), 1.0)
    assert "light3" in dark.detail
    assert monitor.on_status(status(("w11", "w12"), off=("light3",), stamp_ns=8)) == []
    [again] = monitor.current()
    assert (again.state, again.items, again.stamp_ns) == (UNCHANGED, ("w11|w12",), 8)


@pytest.mark.parametrize("edge", [("", "w1"), ("w1|w2", "w3")])
def test_malformed_edges_are_refused(edge: tuple[str, str]) -> None:
    with pytest.raises(ValueError, match="dark_edges"):
        LightingMonitor().on_status(status(edge))
