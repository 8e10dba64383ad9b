"""A map `statistics` entry from the trials of one edge in one configuration: the one rule for
turning simulated traversals into what the planner reads (`coadapt traverse
--export-statistics` and `coadapt calibrate` both use it)."""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

MIN_TIME_S = 0.001  # the map format requires a positive mean time


@dataclass(frozen=True)
class TrialOutcome:
    """What the statistics keep of one traversal."""

    succeeded: bool
    time_s: float
    hit: bool  # at least one harmful collision on the way


def statistics_entry(a: str, b: str, configuration: str, trials: Sequence[TrialOutcome]) -> dict[str, Any]:
    """The entry for edge a-b: mean and spread of the successful traversals' times, the share of
    trials that arrived and of those with a harmful collision. When none arrived the time is the
    mean time spent before failing (the format needs a positive time; the planner reads the
    success rate 0 as impassable)."""
    if not trials:
        raise ValueError("a statistics entry needs at least one trial")
    times = [t.time_s for t in trials if t.succeeded] or [t.time_s for t in trials]
    return {
        "from": a, "to": b, "configuration": configuration,
        "time_mean_s": max(MIN_TIME_S, round(statistics.fmean(times), 3)),
        "time_stdev_s": round(statistics.pstdev(times), 3),
        "success_rate": sum(t.succeeded for t in trials) / len(trials),
        "hit_rate": sum(t.hit for t in trials) / len(trials),
    }
