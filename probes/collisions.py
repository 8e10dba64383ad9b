"""Collisions: every coadapt_msgs/Collision (a contact that began) as an observation, `harmful`
or `harmless` as the bumper's report says (CP3's rule: 0.25 m/s and faster is harmful).

A collision is an event, not a state: each one is news. The periodic re-emission repeats the
latest one with its own stamp (so a restarted manager learns the robot has collided; the same
stamp and subject is the same collision, not another).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from probes.observation import COLLISION, Observation

HARMFUL = "harmful"
HARMLESS = "harmless"


@dataclass(frozen=True)
class CollisionReading:
    """The fields of one coadapt_msgs/Collision, as plain values."""

    what: str
    speed_mps: float
    x: float
    y: float
    harmful: bool
    stamp_ns: int


class CollisionMonitor:
    def __init__(self) -> None:
        self._latest: Observation | None = None

    def on_collision(self, reading: CollisionReading) -> list[Observation]:
        """One observation per collision; ValueError on a malformed one."""
        if not reading.what:
            raise ValueError("what: empty (a collision must name what was hit)")
        if not all(math.isfinite(v) for v in (reading.speed_mps, reading.x, reading.y)):
            raise ValueError(f"speed or position not finite ({reading.speed_mps}, {reading.x}, {reading.y})")
        if reading.speed_mps < 0:
            raise ValueError(f"speed_mps: must not be negative, got {reading.speed_mps}")
        state = HARMFUL if reading.harmful else HARMLESS
        items = (f"{reading.x:.3f}", f"{reading.y:.3f}")
        detail = f"hit {reading.what} at {reading.speed_mps:.2f} m/s at ({items[0]}, {items[1]})"
        self._latest = Observation(COLLISION, reading.what, state, reading.speed_mps, items, detail, reading.stamp_ns)
        return [self._latest]

    def current(self) -> list[Observation]:
        return [] if self._latest is None else [self._latest]
