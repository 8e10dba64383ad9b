"""The runner's pure parts: the perturbation schedule and the outcome of a run."""

from __future__ import annotations

import dataclasses
import json

import pytest

from adaptation_manager.analysis.mission import Adaptation
from coadapt.mission_outcome import (
    REACH_TOLERANCE_M,
    CollisionRecord,
    MissionState,
    PerturbationRecord,
    PerturbationSchedule,
    PoseSample,
    RunRecord,
    describe,
    summarize,
)
from coadapt.perturbation_syntax import PerturbationSpec, parse_scheduled


def test_the_schedule_gives_each_perturbation_once_when_its_time_comes() -> None:
    schedule = PerturbationSchedule([parse_scheduled(t) for t in ("20 kill amcl", "5 battery 100", "5 kill mrpt")])
    assert schedule.due(4.99) == []
    assert [p.describe() for p in schedule.due(5.0)] == ["5 battery 100", "5 kill mrpt"]
    assert schedule.due(19.0) == []
    assert [p.describe() for p in schedule.due(100.0)] == ["20 kill amcl"]
    assert schedule.due(1000.0) == [] and schedule.pending == ()


def _adaptation(t: float, observed_at: float, trigger: str = "component_offline",
                old_configuration: str = "amcl-kinect-68",
                new_configuration: str = "amcl-lidar-68") -> Adaptation:
    return Adaptation(trigger=trigger, detail="kinect offline", mode="coadapt",
                      old_configuration=old_configuration, new_configuration=new_configuration,
                      old_path=("w1", "w2", "w3"), new_path=("w2", "w9", "w3"), plan_status="ok", plan_id="",
                      planning_time_s=0.4, observed_at_s=observed_at, stamp_s=t)


def _record(**changes: object) -> RunRecord:
    record = RunRecord(target="w3", target_xy=(10.0, 0.0),
                       trajectory=[PoseSample(0.0, 0.0, 0.0), PoseSample(30.0, 5.0, 0.0), PoseSample(60.0, 9.7, 0.4)],
                       battery_mwh=1234.5, mission=MissionState(58.0, "reached"), end_t=61.0,
                       stop_reason="mission reached")
    for key, value in changes.items():
        setattr(record, key, value)
    return record


def test_a_mission_the_manager_reached_near_the_target_is_reached() -> None:
    outcome = summarize(_record())
    assert outcome.reached and outcome.mission_state == "reached"
    assert outcome.final_position_error_m == pytest.approx(0.5)
    assert outcome.mission_time_s == 58.0  # when the mission ended, not when the runner stopped
    assert outcome.energy_left_mwh == 1234.5


def test_reached_needs_the_robot_to_be_at_the_target() -> None:
    far = [PoseSample(0.0, 0.0, 0.0), PoseSample(60.0, 10.0 - REACH_TOLERANCE_M - 0.5, 0.0)]
    outcome = summarize(_record(trajectory=far))
    assert not outcome.reached
    assert "declared the target reached, but the robot is 1.50 m from w3" in outcome.message


def test_a_run_stopped_by_the_time_limit_takes_its_end_as_mission_time() -> None:
    outcome = summarize(_record(mission=MissionState(3.0, "executing"), end_t=300.0, stop_reason="time limit"))
    assert not outcome.reached and outcome.mission_time_s == 300.0


def test_harmful_collisions_are_counted_apart() -> None:
    collisions = [CollisionRecord(1.0, 0, 0, 0.3, "wall", True), CollisionRecord(2.0, 0, 0, 0.1, "box", False)]
    outcome = summarize(_record(collisions=collisions))
    assert (outcome.harmful_collisions, outcome.collisions) == (1, 2)


def test_detection_latency_is_from_the_perturbation_applied_before_the_observation() -> None:
    perturbations = [
        PerturbationRecord(10.0, PerturbationSpec("sensor_fail", "kinect"), True, "sensor kinect failed", "robot_sim"),
        PerturbationRecord(11.0, PerturbationSpec("lights_off", "x|y"), False, "unknown edge", "robot_sim"),
        PerturbationRecord(40.0, PerturbationSpec("node_kill", "amcl"), True, "killed", "runner"),
    ]
    adaptations = [_adaptation(2.0, 1.5, "initial"), _adaptation(12.6, 12.25), _adaptation(41.5, 41.0)]
    outcome = summarize(_record(perturbations=perturbations, adaptations=adaptations))
    first, second, third = outcome.adaptations
    assert first.detection_latency_s is None and first.perturbation == ""
    assert second.detection_latency_s == pytest.approx(2.25)  # the rejected one at 11 s does not count
    assert second.perturbation == "sensor-fail kinect"
    assert second.decision_latency_s == pytest.approx(0.35)
    assert second.planning_latency_s == 0.4
    assert third.detection_latency_s == pytest.approx(1.0) and third.perturbation == "kill amcl"
    assert (second.x, second.y) == (0.0, 0.0)  # the last pose at or before 12.6 s
    assert (third.x, third.y) == (5.0, 0.0)


def test_the_outcome_is_json_and_text() -> None:
    perturbations = [PerturbationRecord(10.0, PerturbationSpec("sensor_fail", "kinect"), True, "", "robot_sim")]
    outcome = summarize(_record(perturbations=perturbations, adaptations=[_adaptation(12.6, 12.25)],
                                restarts={"executor": 1}))
    data = json.loads(json.dumps(outcome.to_json()))
    assert data["reached"] is True
    assert data["adaptations"][0]["new_path"] == ["w2", "w9", "w3"]
    assert data["perturbations"][0]["perturbation"] == "sensor-fail kinect"
    text = describe(outcome, "w3")
    assert text.splitlines()[0].startswith("REACHED w3: final position error 0.50 m, mission time 58.0 s")
    assert "configuration amcl-kinect-68 -> amcl-lidar-68" in text
    assert "detection 2.25 s after sensor-fail kinect" in text
    assert "restarted executor 1 time" in text


def test_a_run_without_any_record_is_not_reached() -> None:
    outcome = summarize(RunRecord(target="w3", target_xy=(0.0, 0.0), end_t=5.0, stop_reason="interrupted"))
    assert not outcome.reached and outcome.final_position_error_m is None and outcome.energy_left_mwh is None
    assert "NOT REACHED w3: final position error unknown" in describe(outcome, "w3")


def test_wall_figures_adaptation_latency_real_time_factor_and_mission_time_from_its_start() -> None:
    """Adaptation latency is wall time from hearing of the perturbation to the new plan's first
    command; the real-time factor and the mission time count from the mission's start."""
    perturbation = PerturbationRecord(20.0, PerturbationSpec("sensor_fail", "kinect"), True, "failed", "robot_sim",
                                      wall_s=1000.0)
    adaptation = dataclasses.replace(_adaptation(22.0, 21.5), plan_id="m-2")
    unplanned = dataclasses.replace(_adaptation(30.0, 29.0), plan_id="m-3")
    record = _record(perturbations=[perturbation], adaptations=[adaptation, unplanned], mission_start_t=10.0,
                     mission_start_wall_s=990.0, end_wall_s=1000.2, plan_started_wall_s={"m-2": 1000.75})
    outcome = summarize(record)
    assert outcome.adaptations[0].adaptation_latency_wall_s == pytest.approx(0.75)
    assert outcome.adaptations[1].adaptation_latency_wall_s is None, "its plan never ran"
    assert outcome.mission_time_s == pytest.approx(48.0)  # reached at 58 s, begun at 10 s
    assert outcome.real_time_factor == pytest.approx((61.0 - 10.0) / 10.2)
    assert "first command of the new plan 0.75 s" in describe(outcome, "w3")


def test_an_adaptation_that_stops_using_a_failed_component_answers_the_failure_whatever_its_trigger() -> None:
    """The manager folds a collision heard while it planned for the kinect into one plan, under
    the obstacle's trigger: that plan is the kinect's answer all the same."""
    perturbations = [PerturbationRecord(10.0, PerturbationSpec("sensor_fail", "kinect"), True, "failed", "robot_sim")]
    adaptations = [_adaptation(9.0, 8.5, "obstacle", "amcl-kinect-68", "amcl-lidar-68"),  # before the failure
                   _adaptation(12.0, 11.5, "obstacle", "amcl-kinect-68", "amcl-lidar-24"),
                   _adaptation(20.0, 19.5, "obstacle", "amcl-lidar-24", "amcl-lidar-68"),
                   _adaptation(30.0, 29.5, "obstacle", "mrpt-kinect-68", "mrpt-kinect-24")]  # keeps the kinect
    before, answer, later, kept = summarize(_record(perturbations=perturbations, adaptations=adaptations)).adaptations
    assert answer.perturbation == "sensor-fail kinect" and answer.detection_latency_s == pytest.approx(1.5)
    assert before.perturbation == later.perturbation == kept.perturbation == ""


def test_an_adaptation_is_caused_only_by_a_perturbation_that_can_set_its_trigger_off() -> None:
    perturbations = [PerturbationRecord(10.0, PerturbationSpec("lights_off", "w1|w2"), True, "off", "robot_sim")]
    adaptations = [_adaptation(30.0, 29.0, "obstacle", "aruco-camera-68"),
                   _adaptation(31.0, 30.5, "dark_ahead", "aruco-camera-68"),
                   _adaptation(40.0, 39.5, "localization_lost", "amcl-kinect-68"),
                   _adaptation(41.0, 40.5, "localization_lost", "aruco-camera-headlamp-68"),
                   _adaptation(42.0, 41.5, "localization_lost", "aruco-camera-35")]
    bump, dark, kinect, headlamp, camera = summarize(
        _record(perturbations=perturbations, adaptations=adaptations)).adaptations
    assert bump.perturbation == "" and bump.detection_latency_s is None
    assert dark.perturbation == "lights-off w1 w2" and dark.detection_latency_s == pytest.approx(20.5)
    # darkness cannot lose a robot that does not need the light
    assert kinect.perturbation == "" and headlamp.perturbation == ""
    assert camera.perturbation == "lights-off w1 w2"
