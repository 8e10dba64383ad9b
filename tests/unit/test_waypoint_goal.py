"""One navigation goal's life, on a point robot that does exactly what it is told: it arrives
(and turns to a heading if asked), and is lost, blocked or out of time by its rules."""

from __future__ import annotations

import math

import pytest

from robot_sim.frames import wrap_angle
from robot_sim.observations import Pose
from robot_sim.waypoint_goal import (
    EstimateTracker,
    GoalLimits,
    GoalOutcome,
    GoalStep,
    WaypointGoal,
    speed_problem,
    target_problem,
)

DT = 0.1


def move(pose: Pose, step: GoalStep) -> Pose:
    theta = pose.theta + step.omega * DT
    return Pose(pose.x + step.v * DT * math.cos(theta), pose.y + step.v * DT * math.sin(theta), theta)


def run(goal: WaypointGoal, pose: Pose, seconds: float, now: float = 0.0) -> tuple[GoalStep, Pose, float]:
    step = goal.step(now, pose, None)
    while step.outcome is None and now < seconds:
        pose = move(pose, step)
        now += DT
        step = goal.step(now, pose, None)
    return step, pose, now


def test_it_drives_to_the_point_and_arrives() -> None:
    goal = WaypointGoal("w2", 6.0, 0.0, math.nan, 0.5, 0.0)
    step, pose, now = run(goal, Pose(0.0, 0.0, 0.0), 60.0)
    assert step.outcome is GoalOutcome.ARRIVED and step.status == "arrived"
    assert math.hypot(pose.x - 6.0, pose.y) <= 0.3
    assert (6.0 - 0.3) / 0.5 - DT <= now < 6.0 / 0.5 + 3.0, "at the speed asked for"
    assert (step.v, step.omega) == (0.0, 0.0)
    assert goal.step(now + 1.0, Pose(0.0, 0.0, 0.0), None).outcome is GoalOutcome.ARRIVED, "over is over"


def test_it_turns_to_the_heading_asked_for() -> None:
    goal = WaypointGoal("w8", 0.0, 3.0, -math.pi / 2, 0.5, 0.0)
    step, pose, _ = run(goal, Pose(0.0, 0.0, 0.0), 60.0)
    assert step.outcome is GoalOutcome.ARRIVED
    assert abs(wrap_angle(pose.theta + math.pi / 2)) <= goal.limits.heading_tolerance_rad


def test_without_a_pose_it_stands_still_then_is_lost() -> None:
    goal = WaypointGoal("w2", 6.0, 0.0, math.nan, 0.5, 10.0)
    waiting = goal.step(14.9, None, None)
    assert waiting.outcome is None and (waiting.v, waiting.omega) == (0.0, 0.0)
    assert waiting.status == "waiting for a pose" and math.isnan(waiting.distance_left_m)
    assert goal.step(15.0, None, None).outcome is GoalOutcome.LOST


def test_a_pose_resets_the_lost_clock() -> None:
    goal = WaypointGoal("w2", 6.0, 0.0, math.nan, 0.5, 0.0)
    assert goal.step(4.0, Pose(0.0, 0.0, 0.0), None).outcome is None
    assert goal.step(8.9, None, None).outcome is None
    assert goal.step(9.0, None, None).outcome is GoalOutcome.LOST


def test_no_progress_for_a_minute_is_blocked() -> None:
    goal = WaypointGoal("w2", 6.0, 0.0, math.nan, 0.5, 0.0)
    stuck = Pose(0.0, 0.0, 0.0)  # whatever it commands, it does not move
    now = 0.0
    while now < 59.9:
        assert goal.step(now, stuck, None).outcome is None
        now += DT
    assert goal.step(60.0, stuck, None).outcome is GoalOutcome.BLOCKED


def test_slow_progress_runs_out_of_time() -> None:
    limits = GoalLimits()
    goal = WaypointGoal("w2", 6.0, 0.0, math.nan, 0.5, 0.0, limits)
    allowed = limits.timeout_factor * 6.0 / 0.5 + limits.timeout_margin_s
    now, x = 0.0, 0.0
    step = goal.step(now, Pose(x, 0.0, 0.0), None)
    while step.outcome is None:
        now += 1.0
        x += 0.03  # 0.3 m closer every 10 s: progress, but far too slow
        step = goal.step(now, Pose(x, 0.0, 0.0), None)
    assert step.outcome is GoalOutcome.TIMEOUT and now == pytest.approx(allowed)


def test_slowing_down_gives_the_goal_more_time() -> None:
    goal = WaypointGoal("w2", 6.0, 0.0, math.nan, 1.0, 0.0)
    goal.step(0.0, Pose(0.0, 0.0, 0.0), None)
    goal.set_speed(0.1, 1.0)
    assert goal.speed_mps == 0.1
    assert goal.step(80.0, Pose(0.5, 0.0, 0.0), None).outcome is None, "3 × 6 m / 1 m/s + 60 s has passed"
    with pytest.raises(ValueError, match="speed: must be > 0"):
        goal.set_speed(0.0, 2.0)


def test_finish_ends_it_with_the_node_s_outcome() -> None:
    goal = WaypointGoal("w2", 6.0, 0.0, math.nan, 0.5, 0.0)
    step = goal.finish(GoalOutcome.CANCELED)
    assert step.outcome is GoalOutcome.CANCELED and (step.v, step.omega) == (0.0, 0.0)
    assert goal.finish(GoalOutcome.LOST).outcome is GoalOutcome.CANCELED, "the first outcome stays"


@pytest.mark.parametrize(("speed", "problem"), [
    (0.35, None), (1, None), (1.0, None),
    (0.0, "speed: must be > 0 and <= 1 m/s, got 0.0"), (-1.0, "got -1.0"), (5.0, "got 5.0"),
    (math.nan, "got nan"), (True, "must be a number"), ("fast", "must be a number"),
])
def test_speed_rules(speed: object, problem: str | None) -> None:
    said = speed_problem(speed)
    assert (said is None) if problem is None else (said is not None and problem in said)


def test_target_rules() -> None:
    assert target_problem(1.0, 2.0, math.nan) is None
    assert target_problem(1.0, 2.0, 0.5) is None
    assert "not a point" in str(target_problem(math.nan, 2.0, 0.0))
    assert "not a point" in str(target_problem(1.0, math.inf, 0.0))
    assert "not an angle" in str(target_problem(1.0, 2.0, math.inf))
    with pytest.raises(ValueError, match="not a point"):
        WaypointGoal("x", math.nan, 0.0, math.nan, 0.5, 0.0)


def test_the_tracker_carries_a_good_estimate_until_it_is_stale() -> None:
    tracker = EstimateTracker(stale_after_s=1.0)
    tracker.on_estimate(Pose(5.0, 5.0, 0.0), lost=False, now_s=0.0)
    assert tracker.pose(0.0) is None, "no odometry to carry it by yet"
    tracker.on_odometry(Pose(0.0, 0.0, 0.0))
    tracker.on_estimate(Pose(5.0, 5.0, 0.0), lost=False, now_s=1.0)
    tracker.on_odometry(Pose(0.5, 0.0, 0.0))
    carried = tracker.pose(1.5)
    assert carried is not None and (carried.x, carried.y) == pytest.approx((5.5, 5.0))
    assert tracker.pose(2.1) is None, "stale"
    assert tracker.pose(0.5) is None, "from the future: time went back"
    tracker.on_estimate(Pose(5.0, 5.0, 0.0), lost=True, now_s=2.2)
    assert tracker.pose(2.2) is None, "lost is not driven on"


def test_with_a_wall_clock_a_middleware_delay_is_not_a_lost_robot() -> None:
    """At 10x real time, 5 s of sim time without a pose is half a wall second: lost only once
    the wall-time floor has passed as well; and an estimate is stale only after both clocks say so."""
    goal = WaypointGoal("w2", 5.0, 0.0, math.nan, 0.35, now_s=0.0)
    goal.step(0.0, Pose(0.0, 0.0, 0.0), None, wall_s=100.0)
    assert goal.step(6.0, None, None, wall_s=100.6).outcome is None
    assert goal.step(7.0, None, None, wall_s=102.1).outcome is GoalOutcome.LOST
    tracker = EstimateTracker(stale_after_s=1.0, stale_after_wall_s=0.5)
    tracker.on_odometry(Pose(0.0, 0.0, 0.0))
    tracker.on_estimate(Pose(1.0, 1.0, 0.0), lost=False, now_s=10.0, wall_s=50.0)
    assert tracker.pose(12.0, wall_s=50.2) is not None, "2 s of sim time but 0.2 s of wall time"
    assert tracker.pose(12.0, wall_s=50.6) is None
