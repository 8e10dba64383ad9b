"""The localization-quality monitor on its own: ok/degraded/lost by the position's standard
deviation (the worst direction), lost on the localizations' lost covariance and on silence,
the active localization as subject, and bad covariances refused."""

from __future__ import annotations

import math

import pytest

from probes.localization_quality import (
    DEGRADED,
    LOST,
    LOST_STD_M,
    OK,
    LocalizationQualityMonitor,
    PoseReading,
    position_std,
)
from probes.observation import LOCALIZATION
from ros_interfaces.conventions import LOST_VARIANCE_M2

S = 1_000_000_000


def covariance(xx: float, yy: float, xy: float = 0.0) -> list[float]:
    c = [0.0] * 36
    c[0], c[7], c[1], c[6] = xx, yy, xy, xy
    return c


def pose(xx: float, yy: float | None = None, stamp_ns: int = 0) -> PoseReading:
    return PoseReading(1.0, 2.0, covariance(xx, xx if yy is None else yy), stamp_ns)


def test_the_standard_deviation_is_the_worst_direction() -> None:
    assert position_std(covariance(0.04, 0.01)) == pytest.approx(0.2)
    # a covariance stretched along the diagonal: eigenvalues 0.5 ± 0.4
    assert position_std(covariance(0.5, 0.5, 0.4)) == pytest.approx(math.sqrt(0.9))


@pytest.mark.parametrize(("variance", "state"), [(0.2**2, OK), (0.49**2, OK), (0.5**2, DEGRADED), (1.9**2, DEGRADED),
                                                 (2.0**2, LOST), (LOST_VARIANCE_M2, LOST)])
def test_states_by_standard_deviation(variance: float, state: str) -> None:
    monitor = LocalizationQualityMonitor()
    monitor.set_active("amcl", True, 0)
    [seen] = monitor.on_pose(pose(variance, stamp_ns=3 * S), 3 * S)
    assert (seen.kind, seen.subject, seen.state, seen.stamp_ns) == (LOCALIZATION, "amcl", state, 3 * S)
    assert seen.value == pytest.approx(math.sqrt(variance))


def test_the_lost_variance_in_one_axis_is_lost() -> None:
    monitor = LocalizationQualityMonitor()
    [seen] = monitor.on_pose(pose(0.01, LOST_VARIANCE_M2), 0)
    assert seen.state == LOST and "reports itself lost" in seen.detail
    assert seen.subject == "pose"  # no localization known to be active


def test_only_a_change_of_state_is_news() -> None:
    monitor = LocalizationQualityMonitor()
    monitor.set_active("mrpt", True, 0)
    assert len(monitor.on_pose(pose(0.01), 0)) == 1
    assert monitor.on_pose(pose(0.02), 1) == []
    assert [o.state for o in monitor.on_pose(pose(1.0), 2)] == [DEGRADED]


def test_an_active_localization_silent_for_three_seconds_is_lost_once() -> None:
    monitor = LocalizationQualityMonitor(pose_timeout_s=3.0)
    monitor.set_active("aruco", True, 10 * S)
    assert monitor.check(12 * S) == []  # time to publish a first estimate
    monitor.on_pose(pose(0.01), 12 * S)
    assert monitor.check(14 * S) == []
    [lost] = monitor.check(15 * S)
    assert (lost.subject, lost.state, lost.value, lost.stamp_ns) == ("aruco", LOST, LOST_STD_M, 15 * S)
    assert monitor.check(16 * S) == []
    [back] = monitor.on_pose(pose(0.01), 16 * S)
    assert back.state == OK


def test_a_switch_of_localization_changes_the_subject_and_forgets_the_old_one() -> None:
    monitor = LocalizationQualityMonitor()
    monitor.set_active("amcl", True, 0)
    monitor.on_pose(pose(0.01), 0)
    monitor.set_active("aruco", True, 1 * S)
    monitor.set_active("amcl", False, 1 * S)
    [seen] = monitor.on_pose(pose(0.01), 2 * S)
    assert seen.subject == "aruco"
    assert [o.subject for o in monitor.current()] == ["aruco"]
    monitor.set_active("aruco", False, 3 * S)
    assert monitor.check(100 * S) == []  # nothing active: silence is expected


@pytest.mark.parametrize(("bad", "message"), [
    (PoseReading(math.nan, 0.0, covariance(0.1, 0.1), 0), "position"),
    (PoseReading(0.0, 0.0, covariance(math.nan, 0.1), 0), "not finite"),
    (PoseReading(0.0, 0.0, covariance(-0.1, 0.1), 0), "negative"),
    (PoseReading(0.0, 0.0, [0.0] * 35, 0), "36")])
def test_bad_estimates_are_refused(bad: PoseReading, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        LocalizationQualityMonitor().on_pose(bad, 0)


@pytest.mark.parametrize("kwargs", [{"ok_below_m": 2.0, "degraded_below_m": 1.0}, {"ok_below_m": 0.0},
                                    {"pose_timeout_s": 0.0}])
def test_bad_settings_are_refused(kwargs: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        LocalizationQualityMonitor(**kwargs)
