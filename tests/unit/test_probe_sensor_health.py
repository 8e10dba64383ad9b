"""The sensor-health monitor on its own: rates over a sliding window of simulation time, judged
only while (and a window after) the producer is active, per sensor; and its producer table
agrees with the architecture style."""

from __future__ import annotations

import json

import pytest

from probes.observation import SENSOR
from probes.sensor_health import OK, SILENT, STREAMS, SensorHealthMonitor
from world_description.resources import config_dir

S = 1_000_000_000
MS = 1_000_000


def feed(monitor: SensorHealthMonitor, topic: str, start_ms: int, end_ms: int, period_ms: int = 100) -> None:
    for t in range(start_ms, end_ms, period_ms):
        monitor.on_message(topic, t * MS)


def test_the_stream_table_is_the_architecture_styles() -> None:
    style = json.loads((config_dir() / "architecture" / "cp3_style.json").read_text(encoding="utf-8"))
    published = {(topic, c["name"]) for c in style["components"] for topic in c["publishes"]}
    sensor_topics = {"scan", "depth", "image", "markers"}
    assert {(s.topic, s.producer) for s in STREAMS} == {p for p in published if p[0] in sensor_topics}
    sensing = {c["name"] for c in style["components"] if c["type"] == "sensing"}
    assert {s.sensor for s in STREAMS} == sensing


def test_nothing_is_judged_until_the_producer_has_been_active_for_a_window() -> None:
    monitor = SensorHealthMonitor(window_s=1.0)
    assert monitor.check(5 * S) == []  # lidar not active: its silence means nothing
    monitor.set_active("lidar", True, 5 * S)
    feed(monitor, "scan", 5100, 5600)
    assert monitor.check(5 * S + 500 * MS) == []
    feed(monitor, "scan", 5600, 6100)
    [ok] = monitor.check(6 * S)
    assert (ok.kind, ok.subject, ok.state, ok.items) == (SENSOR, "lidar", OK, ())
    assert ok.value == pytest.approx(10.0)
    assert ok.stamp_ns == 6 * S


def test_a_sensor_that_stops_is_silent_within_a_window_and_ok_again_when_it_resumes() -> None:
    monitor = SensorHealthMonitor(window_s=1.0, min_rate_hz=1.0)
    monitor.set_active("lidar", True, 0)
    feed(monitor, "scan", 0, 3000)
    assert [o.state for o in monitor.check(3 * S)] == [OK]
    assert monitor.check(3 * S + 800 * MS) == []  # the last scan still in the window
    [silent] = monitor.check(4 * S)
    assert (silent.state, silent.items, silent.value) == (SILENT, ("scan",), 0.0)
    feed(monitor, "scan", 4100, 4300)
    [back] = monitor.check(4300 * MS)
    assert back.state == OK


def test_the_kinect_is_judged_on_depth_and_on_scan_through_laserscan_nodelet() -> None:
    monitor = SensorHealthMonitor()
    monitor.set_active("kinect", True, 0)
    monitor.set_active("laserscan_nodelet", True, 0)
    feed(monitor, "depth", 100, 2100)
    [broken_relay] = monitor.check(2 * S)
    assert (broken_relay.subject, broken_relay.state, broken_relay.items) == ("kinect", SILENT, ("scan",))
    assert broken_relay.value == pytest.approx(10.0)  # the depth rate: the kinect itself publishes
    assert "depth 10.0 Hz" in broken_relay.detail and "scan 0.0 Hz" in broken_relay.detail


def test_a_deactivated_producer_is_no_longer_judged_and_its_last_state_stays() -> None:
    monitor = SensorHealthMonitor()
    monitor.set_active("camera", True, 0)
    feed(monitor, "image", 0, 1000, period_ms=200)
    assert [o.state for o in monitor.check(1 * S)] == [OK]
    monitor.set_active("camera", False, 1 * S)
    assert monitor.check(5 * S) == []
    assert [(o.subject, o.state) for o in monitor.current()] == [("camera", OK)]


def test_time_going_back_voids_what_was_counted() -> None:
    monitor = SensorHealthMonitor()
    monitor.set_active("lidar", True, 0)
    feed(monitor, "scan", 0, 10_000)
    monitor.check(10 * S)
    monitor.on_message("scan", 1 * S)  # the simulator restarted
    assert monitor.check(1 * S + 500 * MS) == []  # a fresh window is needed


@pytest.mark.parametrize(("kwargs", "message"), [({"window_s": 0.0}, "window_s"), ({"min_rate_hz": -1.0}, "min_rate")])
def test_bad_settings_are_refused_by_name(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        SensorHealthMonitor(**kwargs)
