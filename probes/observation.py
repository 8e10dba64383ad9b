"""What every probe says: an observation of the running system as a plain record (the fields of
coadapt_msgs/Observation), and the bookkeeping that decides which observations are news.

A probe emits an observation when the state it judges changes, and re-emits the current state
of each subject once a second, so a manager that starts (or restarts) late catches up without
the probe keeping a history. Times are integer nanoseconds of simulation time (`stamp_ns`: when
what was observed happened).
"""

from __future__ import annotations

from dataclasses import dataclass

# Observation kinds (the constants of coadapt_msgs/Observation).
COMPONENT = "component"
SENSOR = "sensor"
BATTERY = "battery"
LOCALIZATION = "localization"
LIGHTING = "lighting"
COLLISION = "collision"
PROGRESS = "progress"

NANOSECONDS_PER_SECOND = 1_000_000_000


def seconds_to_ns(seconds: float) -> int:
    return round(seconds * NANOSECONDS_PER_SECOND)


@dataclass(frozen=True)
class Observation:
    """One observation: `subject` of `kind` is in `state` (value, items and detail as the kind
    defines them) as of simulation time `stamp_ns`."""

    kind: str
    subject: str
    state: str
    value: float = 0.0
    items: tuple[str, ...] = ()
    detail: str = ""
    stamp_ns: int = 0

    @property
    def judgement(self) -> tuple[str, tuple[str, ...]]:
        """What makes a change news: the state and the items (not the value, which moves
        with every reading, nor the stamp)."""
        return self.state, self.items


class CurrentObservations:
    """The latest observation of each subject; `update` says whether one is news."""

    def __init__(self) -> None:
        self._by_subject: dict[str, Observation] = {}

    def update(self, observation: Observation) -> list[Observation]:
        """Keep `observation` as its subject's current one; [it] when its judgement changed
        (or it is the first of its subject), else []."""
        old = self._by_subject.get(observation.subject)
        self._by_subject[observation.subject] = observation
        if old is None or old.judgement != observation.judgement:
            return [observation]
        return []

    def forget(self, subject: str) -> None:
        """Stop re-emitting `subject` (what was observed of it no longer holds)."""
        self._by_subject.pop(subject, None)

    def get(self, subject: str) -> Observation | None:
        return self._by_subject.get(subject)

    def current(self) -> list[Observation]:
        """Every subject's current observation, by subject (for the periodic re-emission)."""
        return [self._by_subject[s] for s in sorted(self._by_subject)]
