"""The liveness monitor on its own: states from beats and transition events, offline by timeout,
goodbye and never-heard, a restart as a new instance, and stale beats that must not undo an
event."""

from __future__ import annotations

import pytest

from probes.liveness import (
    ACTIVE,
    FINALIZED,
    INACTIVE,
    OFFLINE,
    UNCONFIGURED,
    Beat,
    Instant,
    LivenessMonitor,
    is_offline,
)
from probes.observation import COMPONENT, Observation

S = 1_000_000_000


def at(steady_s: float, sim_s: float = 0.0) -> Instant:
    """An instant whose system clock runs with the steady one (as on one machine)."""
    return Instant(steady_s=steady_s, system_ns=int(steady_s * S), sim_ns=int(sim_s * S))


def beat(node: str = "/amcl", instance: str = "i1", state_id: int = 2, label: str = "inactive",
         sent_s: float = 0.0, dying: bool = False) -> Beat:
    return Beat(node=node, instance_id=instance, state_id=state_id, state_label=label, dying=dying,
                wall_stamp_ns=int(sent_s * S))


def states(observations: list[Observation]) -> list[tuple[str, str]]:
    return [(o.subject, o.state) for o in observations]


def test_first_beat_reports_the_state_with_the_instance_and_the_sim_stamp() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0)
    [seen] = monitor.on_beat(beat(sent_s=0.1), at(0.1, sim_s=4.0))
    assert (seen.kind, seen.subject, seen.state, seen.items) == (COMPONENT, "amcl", INACTIVE, ("i1",))
    assert seen.stamp_ns == 4 * S
    assert monitor.on_beat(beat(sent_s=0.2), at(0.2)) == []  # the same again is no news


def test_silence_for_the_timeout_is_offline_and_not_before() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0, timeout_s=1.0)
    monitor.on_beat(beat(sent_s=0.5), at(0.5))
    assert monitor.check(at(1.45)) == []
    [gone] = monitor.check(at(1.5, sim_s=9.0))
    assert (gone.state, gone.stamp_ns) == (OFFLINE, 9 * S)
    assert gone.value == pytest.approx(1.0)
    assert monitor.check(at(2.0)) == []  # said once


def test_a_new_instance_after_offline_is_the_node_come_back() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0)
    monitor.on_beat(beat(instance="i1", state_id=3, label="active"), at(0.0))
    monitor.check(at(1.2))
    [back] = monitor.on_beat(beat(instance="i2", sent_s=2.0), at(2.0))
    assert (back.state, back.items) == (INACTIVE, ("i2",))
    assert "restarted" in back.detail


def test_a_restart_faster_than_the_timeout_is_still_news() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0)
    monitor.on_beat(beat(instance="i1"), at(0.0))
    [restarted] = monitor.on_beat(beat(instance="i2", sent_s=0.5), at(0.5))
    assert (restarted.state, restarted.items) == (INACTIVE, ("i2",))


def test_dying_beats_are_offline_at_once_and_late_beats_of_that_instance_are_ignored() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0)
    monitor.on_beat(beat(), at(0.0))
    [gone] = monitor.on_beat(beat(dying=True, sent_s=0.1), at(0.1))
    assert gone.state == OFFLINE and "goodbye" in gone.detail
    assert monitor.on_beat(beat(sent_s=0.05), at(0.2)) == []
    assert monitor.state_of("amcl") == OFFLINE


def test_transition_events_change_the_state_and_older_beats_do_not_undo_them() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0)
    monitor.on_beat(beat(sent_s=0.0), at(0.0))
    [active] = monitor.on_transition("/amcl", 3, at(0.30))
    assert active.state == ACTIVE
    # a beat sent before the event arrived, still saying inactive, arrives after it
    assert monitor.on_beat(beat(sent_s=0.29), at(0.31)) == []
    assert monitor.state_of("amcl") == ACTIVE
    # beats sent after it are believed again (and here they agree)
    assert monitor.on_beat(beat(state_id=3, label="active", sent_s=0.4), at(0.4)) == []
    [inactive] = monitor.on_beat(beat(sent_s=0.5), at(0.5))  # an event we missed
    assert inactive.state == INACTIVE


def test_transition_states_and_unknown_nodes_change_nothing() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0)
    monitor.on_beat(beat(), at(0.0))
    assert monitor.on_transition("/amcl", 13, at(0.1)) == []  # activating: passing
    assert monitor.on_transition("/mrpt", 3, at(0.1)) == []
    assert monitor.on_beat(beat(node="/mrpt"), at(0.1)) == []
    assert monitor.state_of("amcl") == INACTIVE


def test_a_new_instance_in_a_transition_state_is_unconfigured() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0)
    [seen] = monitor.on_beat(beat(state_id=10, label="configuring"), at(0.0))
    assert seen.state == UNCONFIGURED


def test_finalized_is_its_own_state_counts_as_offline_and_can_still_die() -> None:
    monitor = LivenessMonitor(["lidar"], started_s=0.0)
    monitor.on_beat(beat(node="/lidar", state_id=3, label="active"), at(0.0))
    [final] = monitor.on_beat(beat(node="/lidar", state_id=4, label="finalized", sent_s=0.1), at(0.1))
    assert final.state == FINALIZED and is_offline(final.state)
    assert not is_offline(ACTIVE) and not is_offline(INACTIVE)
    [dead] = monitor.check(at(1.2))
    assert dead.state == OFFLINE


def test_a_plain_node_is_active_while_it_beats() -> None:
    monitor = LivenessMonitor(["executor"], started_s=0.0)
    [seen] = monitor.on_beat(beat(node="/executor", state_id=0, label=""), at(0.0))
    assert seen.state == ACTIVE


def test_a_node_never_heard_from_goes_offline_after_the_startup_grace() -> None:
    monitor = LivenessMonitor(["amcl", "mrpt"], started_s=10.0, startup_grace_s=5.0)
    monitor.on_beat(beat(sent_s=11.0), at(11.0))
    assert monitor.check(at(11.5)) == []
    monitor.on_beat(beat(sent_s=14.9), at(14.9))
    assert states(monitor.check(at(15.0))) == [("mrpt", OFFLINE)]
    [first] = monitor.on_beat(beat(node="/mrpt", instance="m1", sent_s=15.5), at(15.5))
    assert first.state == INACTIVE


def test_current_is_every_judged_node_for_the_re_emission() -> None:
    monitor = LivenessMonitor(["amcl", "mrpt", "aruco"], started_s=0.0)
    monitor.on_beat(beat(node="/mrpt"), at(0.0))
    monitor.on_beat(beat(node="/amcl", state_id=3, label="active"), at(0.0))
    assert states(monitor.current()) == [("amcl", ACTIVE), ("mrpt", INACTIVE)]


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"watched": []}, "watched"), ({"watched": ["/"]}, "watched"), ({"timeout_s": 0.0}, "timeout_s"),
    ({"startup_grace_s": -1.0}, "startup_grace_s")])
def test_bad_settings_are_refused_by_name(kwargs: dict[str, object], message: str) -> None:
    arguments: dict[str, object] = {"watched": ["amcl"], "started_s": 0.0, **kwargs}
    with pytest.raises(ValueError, match=message):
        LivenessMonitor(**arguments)  # type: ignore[arg-type]


def test_a_late_beat_of_a_replaced_instance_does_not_bring_it_back() -> None:
    monitor = LivenessMonitor(["amcl"], started_s=0.0)
    monitor.on_beat(beat(instance="i1"), at(0.0))
    monitor.on_beat(beat(instance="i2", sent_s=0.5), at(0.5))
    assert monitor.on_beat(beat(instance="i1", sent_s=0.45), at(0.6)) == []
    assert [o.items for o in monitor.current()] == [("i2",)]
