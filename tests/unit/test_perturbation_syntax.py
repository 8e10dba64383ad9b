"""The perturbation language of `coadapt run --perturb` and `coadapt perturb`."""

from __future__ import annotations

import pytest

from coadapt.perturbation_syntax import (
    PerturbationSpec,
    PerturbationSyntaxError,
    ScheduledPerturbation,
    obstacle_id,
    parse_perturbation,
    parse_scheduled,
)


@pytest.mark.parametrize(("text", "expected"), [
    ("lights-off w13 w3", PerturbationSpec("lights_off", "w13|w3")),
    ("lights-on w13 w3", PerturbationSpec("lights_on", "w13|w3")),
    ("lights-off L7", PerturbationSpec("lights_off", "L7")),
    ("sensor-fail kinect", PerturbationSpec("sensor_fail", "kinect")),
    ("sensor-restore lidar", PerturbationSpec("sensor_restore", "lidar")),
    ("kill amcl", PerturbationSpec("node_kill", "amcl")),
    ("kill /amcl", PerturbationSpec("node_kill", "amcl")),
    ("obstacle w2 w3", PerturbationSpec("obstacle_place", "w2|w3")),
    ("obstacle 12.5 -3", PerturbationSpec("obstacle_place", obstacle_id(12.5, -3.0), x=12.5, y=-3.0)),
    ("obstacle-remove w2|w3", PerturbationSpec("obstacle_remove", "w2|w3")),
    ("battery 1500", PerturbationSpec("battery_set", value=1500.0)),
    ("battery 0", PerturbationSpec("battery_set", value=0.0)),
])
def test_each_kind_parses_to_its_message_fields(text: str, expected: PerturbationSpec) -> None:
    assert parse_perturbation(text) == expected
    assert parse_perturbation(text.split()) == expected


@pytest.mark.parametrize("text", ["lights-off w13 w3", "sensor-fail kinect", "kill amcl", "obstacle w2 w3",
                                  "obstacle 12.5 -3", "battery 1500", "obstacle-remove box"])
def test_a_perturbation_is_written_back_as_it_parses(text: str) -> None:
    assert parse_perturbation(parse_perturbation(text).describe()) == parse_perturbation(text)


def test_a_scheduled_perturbation_has_its_simulated_time() -> None:
    expected = ScheduledPerturbation(12.5, PerturbationSpec("lights_off", "w13|w3"))
    assert parse_scheduled("12.5 lights-off w13 w3") == expected
    assert parse_scheduled("0 kill amcl").describe() == "0 kill amcl"


def test_two_coordinates_name_a_different_obstacle_from_two_others() -> None:
    assert parse_perturbation("obstacle 1 2").target != parse_perturbation("obstacle 2 1").target


@pytest.mark.parametrize(("text", "named"), [
    ("", "empty perturbation"),
    ("lights-of w1 w2", "'lights-of': unknown perturbation"),
    ("lights-off", "lights-off: takes 1 or 2 argument(s), got 0"),
    ("lights-off a b c", "got 3"),
    ("lights-off w1 w1", "two different waypoints"),
    ("lights-off w1 'w 2'", "'w 2' is not a valid id"),
    ("sensor-fail sonar", "'sonar' is not a sensor"),
    ("sensor-fail", "sensor-fail: takes 1"),
    ("kill 9lives", "'9lives' is not a node name"),
    ("kill a b", "kill: takes 1"),
    ("obstacle w1 3", "two waypoints or two coordinates"),
    ("obstacle 1 nan", "two waypoints or two coordinates"),
    ("obstacle 1", "obstacle: takes 2"),
    ("battery lots", "battery MWH: 'lots' is not a number"),
    ("battery -1", "must be at least 0"),
    ("battery inf", "must be a finite number"),
    ("lights-off 'w1", "No closing quotation"),
    ("obstacle-remove ''", "is not an obstacle id"),
])
def test_malformed_perturbations_name_the_token(text: str, named: str) -> None:
    with pytest.raises(PerturbationSyntaxError, match=named.replace("(", r"\(").replace(")", r"\)")):
        parse_perturbation(text)


@pytest.mark.parametrize(("text", "named"), [
    ("", "expected 'T KIND ARGS'"),
    ("soon kill amcl", "T: 'soon' is not a number"),
    ("-1 kill amcl", "T must be at least 0"),
    ("nan kill amcl", "T: must be a finite number"),
    ("5 explode", "'explode': unknown perturbation"),
    ("5", "empty perturbation"),
])
def test_malformed_schedules_name_the_token(text: str, named: str) -> None:
    with pytest.raises(PerturbationSyntaxError, match=named):
        parse_scheduled(text)
