"""The collision monitor on its own: every collision is news, harmful as reported, and the
latest is what the re-emission repeats (with its own stamp)."""

from __future__ import annotations

import math

import pytest

from probes.collisions import HARMFUL, HARMLESS, CollisionMonitor, CollisionReading
from probes.observation import COLLISION


def test_each_collision_is_an_observation_of_what_was_hit() -> None:
    monitor = CollisionMonitor()
    assert monitor.current() == []
    [hit] = monitor.on_collision(CollisionReading("obstacle_2", 0.4, 1.25, -3.5, True, 11))
    assert (hit.kind, hit.subject, hit.state, hit.value, hit.items, hit.stamp_ns) == (
        COLLISION, "obstacle_2", HARMFUL, 0.4, ("1.250", "-3.500"), 11)
    [again] = monitor.on_collision(CollisionReading("obstacle_2", 0.4, 1.25, -3.5, True, 11))
    assert again == hit  # an event: news every time
    [soft] = monitor.on_collision(CollisionReading("wall", 0.1, 0.0, 0.0, False, 12))
    assert soft.state == HARMLESS
    assert monitor.current() == [soft]


@pytest.mark.parametrize(("bad", "message"), [
    (CollisionReading("", 0.1, 0.0, 0.0, False, 0), "what"),
    (CollisionReading("wall", math.nan, 0.0, 0.0, False, 0), "finite"),
    (CollisionReading("wall", 0.1, math.inf, 0.0, False, 0), "finite"),
    (CollisionReading("wall", -0.1, 0.0, 0.0, False, 0), "negative")])
def test_malformed_collisions_are_refused(bad: CollisionReading, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        CollisionMonitor().on_collision(bad)
