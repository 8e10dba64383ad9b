"""When a driver gives up on a silent device (robot_sim.silence): 2 s of sim time after the last
reading or the activation, and never before half a wall second (five before the first reading
after an activation, which the simulator must first learn of)."""

from __future__ import annotations

import pytest

from robot_sim.silence import SilenceWatch


def test_not_watching_until_started() -> None:
    watch = SilenceWatch()
    watch.heard(1.0, 1.0)
    assert watch.silent_for(100.0, 100.0) is None


def test_silence_counts_from_the_activation_then_from_each_reading() -> None:
    watch = SilenceWatch(timeout_s=2.0, min_wall_s=0.5)
    watch.start(sim_s=10.0, wall_s=0.0)
    assert watch.silent_for(11.9, 5.0) is None
    assert watch.silent_for(12.0, 5.0) == pytest.approx(2.0)
    watch.heard(12.5, 6.0)
    assert watch.silent_for(14.4, 7.0) is None
    assert watch.silent_for(14.6, 7.0) == pytest.approx(2.1)


def test_a_high_real_time_factor_does_not_turn_latency_into_silence() -> None:
    watch = SilenceWatch(timeout_s=2.0, min_wall_s=0.5, first_wall_s=0.5)
    watch.start(sim_s=1.0, wall_s=100.0)
    assert watch.silent_for(4.0, 100.2) is None, "3 s of sim time in 0.2 s of wall time at 15x"
    assert watch.silent_for(9.0, 100.5) == pytest.approx(8.0)


def test_a_reading_stamped_before_the_activation_does_not_move_it_back() -> None:
    watch = SilenceWatch(timeout_s=2.0, min_wall_s=0.0)
    watch.start(sim_s=10.0, wall_s=0.0)
    watch.heard(9.0, 0.1)
    assert watch.silent_for(11.5, 1.0) is None


def test_stopped_watch_never_gives_up() -> None:
    watch = SilenceWatch()
    watch.start(0.0, 0.0)
    watch.stop()
    assert watch.silent_for(100.0, 100.0) is None


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="timeout_s > 0"):
        SilenceWatch(timeout_s=0.0)


def test_activated_before_the_clock_started_counts_from_its_first_reading() -> None:
    """A driver activated before /clock reached it reads sim time 0; the first clock may be far on."""
    watch = SilenceWatch(timeout_s=2.0, min_wall_s=0.5, first_wall_s=0.5)
    watch.start(sim_s=0.0, wall_s=10.0)
    assert watch.silent_for(0.0, 20.0) is None, "no simulated time has passed"
    assert watch.silent_for(27.0, 20.1) is None, "the clock just started at 27 s"
    assert watch.silent_for(28.9, 20.7) is None
    assert watch.silent_for(29.0, 20.7) == pytest.approx(2.0)


def test_the_first_reading_after_an_activation_gets_the_longer_wall_allowance() -> None:
    """On a graph just started, the simulator may learn of an activation seconds later: that is
    not a dead device; once readings have come, half a wall second of silence is."""
    watch = SilenceWatch(timeout_s=2.0, min_wall_s=0.5, first_wall_s=5.0)
    watch.start(sim_s=10.0, wall_s=0.0)
    assert watch.silent_for(40.0, 3.0) is None, "30 s of sim time but only 3 s of wall time, nothing heard yet"
    assert watch.silent_for(60.0, 5.0) == pytest.approx(50.0)
    watch.start(sim_s=100.0, wall_s=10.0)
    watch.heard(101.0, 10.5)
    assert watch.silent_for(103.5, 11.1) == pytest.approx(2.5), "heard once: the short allowance"
