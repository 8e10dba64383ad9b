"""The progress monitor on its own: waypoints of the mission's path reached in order within
the radius (a later one passes those before it), stalls while executing only, re-plans, and
paths or positions it cannot judge refused."""

from __future__ import annotations

import math

import pytest

from probes.observation import PROGRESS
from probes.progress import EXECUTING, REACHED, STALLED, MissionReading, ProgressMonitor
from world_description import load_map
from world_description.resources import default_map_path

S = 1_000_000_000
WAYPOINTS = {"a": (0.0, 0.0), "b": (10.0, 0.0), "c": (10.0, 10.0), "d": (20.0, 10.0)}


def executing(*path: str, last: str = "") -> MissionReading:
    return MissionReading(state=EXECUTING, path=path, last_waypoint=last)


def test_waypoints_are_reached_within_the_radius_in_path_order() -> None:
    monitor = ProgressMonitor(WAYPOINTS)
    monitor.on_mission(executing("a", "b", "c"), 0)
    [start] = monitor.on_pose(0.1, 0.1, 1 * S)
    assert (start.kind, start.subject, start.state, start.items) == (PROGRESS, "a", REACHED, ("b", "c"))
    assert start.value == pytest.approx(math.hypot(0.1, 0.1))
    assert monitor.on_pose(9.4, 0.0, 2 * S) == []  # 0.6 m short
    [b] = monitor.on_pose(9.6, 0.0, 3 * S)
    assert (b.subject, b.stamp_ns) == ("b", 3 * S)
    assert monitor.on_pose(9.6, 0.0, 4 * S) == []  # reached once
    assert monitor.current() == [b]


def test_a_later_waypoint_reached_passes_those_before_it() -> None:
    monitor = ProgressMonitor(WAYPOINTS)
    monitor.on_mission(executing("a", "b", "c"), 0)
    [c] = monitor.on_pose(10.0, 9.8, 1 * S)
    assert c.subject == "c" and "passing 2" in c.detail
    assert monitor.next_waypoint is None


def test_no_progress_for_thirty_seconds_while_executing_is_a_stall_said_once() -> None:
    monitor = ProgressMonitor(WAYPOINTS, stall_after_s=30.0)
    monitor.on_mission(executing("a", "b"), 0)
    monitor.on_pose(0.0, 0.0, 0)
    monitor.on_pose(3.0, 0.0, 10 * S)  # 7 m from b: progress at 10 s
    monitor.on_pose(3.2, 0.0, 20 * S)  # 0.2 m closer: not enough to count
    assert monitor.check(39 * S) == []
    [stalled] = monitor.check(40 * S)
    assert (stalled.subject, stalled.state, stalled.items) == ("b", STALLED, ("b",))
    assert stalled.value == pytest.approx(6.8)
    assert monitor.check(80 * S) == []
    monitor.on_pose(5.0, 0.0, 81 * S)  # moving again
    assert [o.state for o in monitor.check(111 * S)] == [STALLED]


def test_time_outside_executing_does_not_count_towards_a_stall() -> None:
    monitor = ProgressMonitor(WAYPOINTS)
    monitor.on_mission(MissionReading("adapting", ("a", "b"), ""), 0)
    assert monitor.check(100 * S) == []
    monitor.on_mission(executing("a", "b"), 100 * S)
    assert monitor.check(129 * S) == []
    assert [o.state for o in monitor.check(130 * S)] == [STALLED]


def test_a_new_path_starts_after_the_last_waypoint_reached() -> None:
    monitor = ProgressMonitor(WAYPOINTS)
    monitor.on_mission(executing("a", "b", "c"), 0)
    monitor.on_pose(0.0, 0.0, 0)
    monitor.on_pose(10.0, 0.0, 1 * S)
    monitor.on_mission(executing("a", "b", "d", last="b"), 2 * S)  # re-planned round c
    assert monitor.next_waypoint == "d"
    assert [o.subject for o in monitor.on_pose(20.0, 10.0, 3 * S)] == ["d"]


def test_the_shipped_map_gives_the_waypoint_table() -> None:
    world = load_map(default_map_path())
    table = {name: (w.position.x, w.position.y) for name, w in world.waypoints.items()}
    monitor = ProgressMonitor(table)
    first = next(iter(table))
    monitor.on_mission(executing(first), 0)
    assert [o.subject for o in monitor.on_pose(*table[first], 0)] == [first]


def test_paths_off_the_map_and_bad_positions_are_refused() -> None:
    monitor = ProgressMonitor(WAYPOINTS)
    with pytest.raises(ValueError, match="not on the map: zz"):
        monitor.on_mission(executing("a", "zz"), 0)
    with pytest.raises(ValueError, match="position"):
        monitor.on_pose(math.nan, 0.0, 0)


@pytest.mark.parametrize("setting", ["reach_radius_m", "stall_after_s", "min_progress_m"])
def test_bad_settings_are_refused_by_name(setting: str) -> None:
    with pytest.raises(ValueError, match=setting):
        ProgressMonitor(WAYPOINTS, **{setting: 0.0})
