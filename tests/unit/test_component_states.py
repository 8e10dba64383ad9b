"""The simulator's view of which components run (robot_sim.component_states): active and alive,
from transition events and heartbeats, whichever arrives first and in either order."""

from __future__ import annotations

import pytest

from robot_sim.component_states import ComponentStates


@pytest.fixture
def states() -> ComponentStates:
    return ComponentStates(["lidar", "camera"], timeout_s=1.0)


def test_nothing_runs_until_heard(states: ComponentStates) -> None:
    assert states.enabled(0.0) == frozenset()
    assert states.state("lidar") == "" and not states.alive("lidar", 0.0)


def test_active_and_alive_is_enabled(states: ComponentStates) -> None:
    states.beat("lidar", "i1", "inactive", False, sent_s=10.0, received_s=10.0)
    assert states.enabled(10.0) == frozenset()
    states.transition("lidar", "activating", 10.1)
    assert states.enabled(10.1) == frozenset(), "a transitional state is not active"
    states.transition("lidar", "active", 10.1)
    assert states.enabled(10.1) == {"lidar"}
    states.beat("lidar", "i1", "active", False, sent_s=10.2, received_s=10.2)
    states.transition("lidar", "deactivating", 10.3)
    assert states.enabled(10.3) == frozenset()


def test_a_late_beat_does_not_undo_a_newer_transition(states: ComponentStates) -> None:
    states.beat("lidar", "i1", "inactive", False, sent_s=10.0, received_s=10.0)
    states.transition("lidar", "active", received_s=10.05)
    # sent before the activation reached us, taken from the queue after it
    states.beat("lidar", "i1", "inactive", False, sent_s=10.04, received_s=10.06)
    assert states.enabled(10.06) == {"lidar"} and states.state("lidar") == "active"
    # a beat sent after it says what the component is now
    states.beat("lidar", "i1", "inactive", False, sent_s=10.1, received_s=10.1)
    assert states.enabled(10.1) == frozenset()


def test_the_beats_state_is_enough_for_a_late_starter(states: ComponentStates) -> None:
    """A simulator started after the components hears no transition: the beats tell it."""
    states.beat("camera", "i7", "active", False, sent_s=5.0, received_s=5.0)
    assert states.enabled(5.0) == {"camera"} and states.state("camera") == "active"


def test_silence_beyond_the_timeout_is_gone(states: ComponentStates) -> None:
    states.beat("lidar", "i1", "active", False, sent_s=1.0, received_s=1.0)
    assert states.enabled(2.0) == {"lidar"}, "exactly the timeout: still alive"
    assert states.enabled(2.01) == frozenset(), "a SIGKILLed process stops beating"
    states.beat("lidar", "i1", "active", False, sent_s=3.0, received_s=3.0)
    assert states.enabled(3.0) == {"lidar"}, "a stalled process that beats again is back"


def test_dying_beats_are_gone_at_once_and_late_beats_do_not_revive(states: ComponentStates) -> None:
    states.beat("lidar", "i1", "active", False, sent_s=1.0, received_s=1.0)
    states.beat("lidar", "i1", "active", True, sent_s=1.1, received_s=1.1)
    assert states.enabled(1.1) == frozenset()
    assert not states.beat("lidar", "i1", "active", False, sent_s=1.05, received_s=1.15), "reordered beat"
    assert states.enabled(1.15) == frozenset()


def test_a_restarted_process_starts_from_its_own_state(states: ComponentStates) -> None:
    states.beat("lidar", "old", "active", False, sent_s=1.0, received_s=1.0)
    states.transition("lidar", "active", 1.0)
    # the old process was killed; the new one configures (its events first, then its beats)
    states.transition("lidar", "inactive", 5.0)
    assert states.enabled(5.0) == frozenset()
    states.beat("lidar", "new", "inactive", False, sent_s=5.1, received_s=5.1)
    assert states.enabled(5.1) == frozenset() and states.state("lidar") == "inactive"
    states.transition("lidar", "active", 6.0)
    states.beat("lidar", "new", "active", False, sent_s=6.1, received_s=6.1)
    assert states.enabled(6.1) == {"lidar"}


def test_a_new_instance_is_not_alive_on_an_old_ones_beats(states: ComponentStates) -> None:
    states.beat("lidar", "old", "active", False, sent_s=1.0, received_s=1.0)
    states.beat("lidar", "old", "active", True, sent_s=1.5, received_s=1.5)
    states.transition("lidar", "active", 1.6)  # the new process, before its first beat
    assert states.enabled(1.6) == frozenset()


def test_unknown_components_are_ignored(states: ComponentStates) -> None:
    assert not states.transition("sonar", "active", 1.0)
    assert not states.beat("sonar", "i", "active", False, 1.0, 1.0)
    assert states.names == ("lidar", "camera")
    assert states.enabled(1.0) == frozenset()


def test_the_timeout_must_be_positive() -> None:
    with pytest.raises(ValueError, match="timeout_s: must be positive"):
        ComponentStates(["lidar"], timeout_s=0.0)


def test_a_restarted_processs_early_beat_does_not_undo_its_activation(states: ComponentStates) -> None:
    states.beat("lidar", "old", "active", False, sent_s=1.0, received_s=1.0)
    states.beat("lidar", "old", "active", True, sent_s=1.5, received_s=1.5)
    states.transition("lidar", "inactive", 3.0)  # the new process configures
    states.transition("lidar", "active", 3.2)  # and is activated before its first beat reached us
    states.beat("lidar", "new", "inactive", False, sent_s=3.1, received_s=3.25)
    assert states.enabled(3.25) == {"lidar"}
