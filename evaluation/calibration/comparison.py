"""Our simulator's calibrated statistics against a reference map's measured ones (CMU's Gazebo
statistics on CP3), per configuration: mean |Δ success|, mean |Δ hit|, the correlation of the
mean time across edges and the ratio of mean times, over all cells and over the cells where
the reference saw an effect; and the issue's targets for them. Pure numbers, no files."""

from __future__ import annotations

import math
import statistics
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

from world_description.model import EdgeStatistics

EFFECT_SUCCESS_BELOW = 0.95  # a reference cell saw an effect: success below this ...
EFFECT_HIT_ABOVE = 0.05  # ... or hit rate above this
TARGET_MEAN_ABS_DELTA = 0.1  # per configuration, for success and for hit
TARGET_TIME_RATIO = 0.25  # mean time within ±25 % of the reference's
FAILURE_COUNT_TOLERANCE = 1e-6

CellKey = tuple[frozenset[str], str]  # (edge, configuration id), as WorldMap.statistics is keyed


@dataclass(frozen=True)
class Measured:
    """Our cell: rates over its trials, and the mean time of those that arrived."""

    success_rate: float
    hit_rate: float
    fail_or_hit_rate: float  # trials that failed or had a harmful collision
    time_mean_s: float | None


@dataclass(frozen=True)
class CellPair:
    key: CellKey
    ours: Measured
    reference: EdgeStatistics

    @property
    def configuration(self) -> str:
        return self.key[1]

    @property
    def effect(self) -> bool:
        """The reference saw something happen on this cell."""
        return self.reference.success_rate < EFFECT_SUCCESS_BELOW or self.reference.hit_rate > EFFECT_HIT_ABOVE

    @property
    def reference_counts_failures(self) -> bool:
        """CMU's camera hit rate is often exactly 1 − success: it counted failed runs as hits.
        Such a cell is compared with our share of runs that failed or hit something."""
        r = self.reference
        return r.hit_rate > 0 and math.isclose(r.hit_rate, 1.0 - r.success_rate, abs_tol=FAILURE_COUNT_TOLERANCE)

    @property
    def our_hit(self) -> float:
        """Our hit rate counted as the reference counted its own."""
        return self.ours.fail_or_hit_rate if self.reference_counts_failures else self.ours.hit_rate

    @property
    def times(self) -> tuple[float, float] | None:
        """(ours, reference) mean times when both arrived at least once."""
        ours, ref = self.ours.time_mean_s, self.reference
        if ours is None or ref.success_rate <= 0 or ref.time_mean_s <= 0:
            return None
        return ours, ref.time_mean_s


@dataclass(frozen=True)
class Agreement:
    """How well a set of cells agrees with the reference."""

    cells: int
    mean_abs_success: float | None
    mean_abs_hit: float | None
    timed_cells: int
    time_correlation: float | None  # Pearson's r of mean times across the cells; None under 3 or flat
    time_ratio: float | None  # mean of our times / mean of the reference's

    @classmethod
    def of(cls, pairs: Sequence[CellPair]) -> Agreement:
        times = [t for t in (p.times for p in pairs) if t is not None]
        return cls(
            cells=len(pairs),
            mean_abs_success=_mean([abs(p.ours.success_rate - p.reference.success_rate) for p in pairs]),
            mean_abs_hit=_mean([abs(p.our_hit - p.reference.hit_rate) for p in pairs]),
            timed_cells=len(times),
            time_correlation=_correlation([o for o, _ in times], [r for _, r in times]),
            time_ratio=(statistics.fmean(o for o, _ in times) / statistics.fmean(r for _, r in times)
                        if times else None),
        )


@dataclass(frozen=True)
class ConfigurationAgreement:
    configuration: str
    all_cells: Agreement
    effect_cells: Agreement
    time_target: bool  # the ±25 % time target applies (the 0.35 m/s configurations)


@dataclass(frozen=True)
class Target:
    """One of the issue's targets and whether it is met."""

    text: str
    met: bool | None  # None: no cell it applies to was measured

    @property
    def verdict(self) -> str:
        return "n/a" if self.met is None else "met" if self.met else "NOT met"


@dataclass(frozen=True)
class Comparison:
    pairs: tuple[CellPair, ...]
    configurations: tuple[ConfigurationAgreement, ...]
    overall: Agreement
    overall_effect: Agreement
    unmatched: int  # our cells the reference has no statistics for

    def targets(self) -> list[Target]:
        """The issue's targets: per configuration mean |Δ success| and mean |Δ hit| at most 0.1,
        over all cells and over the effect cells; the 0.35 m/s configurations' mean time
        within ±25 % of the reference's."""
        found: list[Target] = []
        for scope in ("all", "effect"):
            rows = [(c.configuration, c.all_cells if scope == "all" else c.effect_cells) for c in self.configurations]
            rows = [(config, a) for config, a in rows if a.cells]
            where = "over all edges" if scope == "all" else "over the cells where the reference saw an effect"
            for measure in ("success", "hit"):
                values = [(config, getattr(a, f"mean_abs_{measure}")) for config, a in rows]
                failing = [config for config, v in values if v is not None and v > TARGET_MEAN_ABS_DELTA]
                found.append(Target(
                    f"mean |Δ {measure}| ≤ {TARGET_MEAN_ABS_DELTA:g} per configuration {where}: "
                    f"{len(values) - len(failing)}/{len(values)} configurations"
                    + (f" (not: {', '.join(failing)})" if failing else ""), not failing if values else None))
        timed = [(c.configuration, c.all_cells.time_ratio) for c in self.configurations if c.time_target]
        failing = [config for config, r in timed if r is None or abs(r - 1.0) > TARGET_TIME_RATIO]
        found.append(Target(
            f"mean time within ±{TARGET_TIME_RATIO:.0%} of the reference's, every 0.35 m/s configuration: "
            f"{len(timed) - len(failing)}/{len(timed)} configurations"
            + (f" (not: {', '.join(failing)})" if failing else ""), not failing if timed else None))
        return found


def compare(ours: Mapping[CellKey, Measured], reference: Mapping[CellKey, EdgeStatistics],
            time_target_configurations: Collection[str]) -> Comparison:
    """Every cell of ours that the reference measured too, grouped by configuration."""
    pairs = tuple(CellPair(key, ours[key], reference[key])
                  for key in sorted(ours, key=lambda k: (k[1], sorted(k[0]))) if key in reference)
    by_config: dict[str, list[CellPair]] = {}
    for pair in pairs:
        by_config.setdefault(pair.configuration, []).append(pair)
    configurations = tuple(
        ConfigurationAgreement(config, Agreement.of(group), Agreement.of([p for p in group if p.effect]),
                               config in time_target_configurations)
        for config, group in sorted(by_config.items()))
    return Comparison(pairs, configurations, Agreement.of(pairs), Agreement.of([p for p in pairs if p.effect]),
                      unmatched=sum(key not in reference for key in ours))


def _mean(values: Sequence[float]) -> float | None:
    return statistics.fmean(values) if values else None


def _correlation(xs: Sequence[float], ys: Sequence[float]) -> float | None:
    if len(xs) < 3:
        return None
    try:
        return statistics.correlation(xs, ys)
    except statistics.StatisticsError:  # one of them is constant
        return None
