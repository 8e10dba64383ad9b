"""The localization runner (what the localization nodes and the headless simulator both drive),
the pose fix carried by odometry, and the covariance a lost localization publishes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robot_sim.localization import ScanLocalizer
from robot_sim.localization_runner import LocalizationRunner, known_markers, make_localizer
from robot_sim.observations import LaserScan, Pose
from robot_sim.params import SimParams
from robot_sim.pose_covariance import pose_covariance, says_lost
from robot_sim.pose_fix import PoseFix
from robot_sim.simulation import Simulation
from robot_sim.world import SimWorld
from ros_interfaces.conventions import LOST_VARIANCE_M2
from world_description import WorldMap, load_map
from world_description.resources import default_map_path

START = Pose(6.0, 6.0, 0.0)  # w1, facing w2 down the corridor


@pytest.fixture(scope="module")
def building() -> WorldMap:
    return load_map(default_map_path())


def drive(sim: Simulation, runner: LocalizationRunner, seconds: float, v: float = 0.4,
          sensor: str = "lidar") -> int:
    """Drive straight on, ticking the runner every step as RobotSoftware does; the updates made."""
    updates = 0
    sim.command(v, 0.0)
    for _ in range(round(seconds / sim.params.dt_s)):
        sim.step()
        odom = sim.robot.odometry().pose
        readings = sim.readings
        updates += runner.tick(sim.time_s, odom, scan=readings.lidar if sensor == "lidar" else None,
                               markers=readings.markers)
    return updates


def distance(a: Pose, b: Pose) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


@pytest.mark.parametrize("component", ["amcl", "mrpt"])
def test_a_scan_localization_tracks_the_robot_at_5_hz(building: WorldMap, component: str) -> None:
    sim = Simulation(building, START, seed=3)
    sim.set_enabled({"lidar"})
    runner = LocalizationRunner(make_localizer(component, building, 3))
    runner.start(START, sim.robot.odometry().pose, sim.time_s)
    updates = drive(sim, runner, 10.0)
    assert 49 <= updates <= 51
    estimate = runner.estimate
    assert estimate is not None and not estimate.lost
    assert distance(estimate.pose, sim.robot.pose) < 0.3


def test_aruco_tracks_from_markers(building: WorldMap) -> None:
    sim = Simulation(building, START, seed=4)
    sim.set_enabled({"camera", "headlamp"})
    runner = LocalizationRunner(make_localizer("aruco", building, 4, markers=sim.world.markers))
    runner.start(START, sim.robot.odometry().pose, sim.time_s)
    drive(sim, runner, 10.0, sensor="camera")
    assert runner.estimate is not None and not runner.estimate.lost
    assert distance(runner.estimate.pose, sim.robot.pose) < 0.5


def test_between_updates_the_estimate_is_carried_by_odometry(building: WorldMap) -> None:
    runner = LocalizationRunner(make_localizer("amcl", building, 0))
    runner.start(START, Pose(0.0, 0.0, 0.0), 0.0)
    assert runner.pose(Pose(0.0, 0.0, 0.0)) is None, "no estimate before the first update"
    estimate = runner.update(0.0, Pose(0.0, 0.0, 0.0))
    carried = runner.pose(Pose(1.0, 0.0, math.pi / 2))
    assert carried is not None
    assert carried.x == pytest.approx(estimate.pose.x + math.cos(estimate.pose.theta), abs=1e-9)
    assert carried.y == pytest.approx(estimate.pose.y + math.sin(estimate.pose.theta), abs=1e-9)
    assert not runner.tick(0.1, Pose(0.0, 0.0, 0.0)), "the next update is 0.2 s later"
    assert runner.tick(0.2, Pose(0.0, 0.0, 0.0))


def test_an_observation_is_used_once_and_silence_makes_it_lost(building: WorldMap) -> None:
    sim = Simulation(building, START, seed=1)
    sim.set_enabled({"lidar"})
    sim.run_for(0.5)
    scan = sim.readings.lidar
    assert scan is not None
    localizer = make_localizer("amcl", building, 0)
    assert isinstance(localizer, ScanLocalizer)
    runner = LocalizationRunner(localizer)
    odom = sim.robot.odometry().pose
    runner.start(START, odom, scan.stamp_s)
    first = runner.update(scan.stamp_s, odom, scan=scan)
    assert first.since_observation_s == pytest.approx(0.0)
    # the same scan again (a node's timer fires before the next one arrived): not news
    later = runner.update(scan.stamp_s + 1.0, odom, scan=scan)
    assert later.since_observation_s == pytest.approx(1.0)
    lost = runner.update(scan.stamp_s + localizer.params.timeout_s + 0.5, odom, scan=scan)
    assert lost.lost and lost.lost_reason == "timeout"


def test_restarting_forgets_the_old_estimate(building: WorldMap) -> None:
    runner = LocalizationRunner(make_localizer("mrpt", building, 0))
    runner.start(START, Pose(0.0, 0.0, 0.0), 0.0)
    runner.update(0.0, Pose(0.0, 0.0, 0.0))
    elsewhere = Pose(36.0, 6.0, math.pi)
    runner.start(elsewhere, Pose(0.0, 0.0, 0.0), 1.0)
    assert runner.estimate is None and runner.fix is None
    assert runner.tick(1.0, Pose(0.0, 0.0, 0.0)), "due at once after a start"
    assert runner.estimate is not None and distance(runner.estimate.pose, elsewhere) < 0.1


def test_updating_before_a_start_is_an_error(building: WorldMap) -> None:
    runner = LocalizationRunner(make_localizer("amcl", building, 0))
    empty = LaserScan(0.0, -1.0, 0.1, 0.1, 8.0, np.full(21, 8.0))
    with pytest.raises(RuntimeError, match="start the runner"):
        runner.update(0.0, Pose(0.0, 0.0, 0.0), scan=empty)
    with pytest.raises(ValueError, match="rate_hz"):
        LocalizationRunner(runner.localizer, rate_hz=0.0)


def test_unknown_localization_is_refused(building: WorldMap) -> None:
    with pytest.raises(ValueError, match=r"unknown localization 'gps' \(known: amcl, aruco, mrpt\)"):
        make_localizer("gps", building, 0)


def test_aruco_knows_the_markers_the_simulator_puts_on_a_map_without_any(cp3_map_path: Path) -> None:
    cp3 = load_map(cp3_map_path)
    assert not cp3.markers
    assert known_markers(cp3) == SimWorld(cp3, SimParams()).markers


def test_a_pose_fix_moves_with_the_odometry() -> None:
    fix = PoseFix(Pose(10.0, 5.0, math.pi / 2), Pose(1.0, 1.0, 0.0))
    assert fix.now(Pose(1.0, 1.0, 0.0)) == Pose(10.0, 5.0, math.pi / 2)
    ahead = fix.now(Pose(3.0, 1.0, 0.0))  # 2 m forward in the odometry: 2 m north in the map
    assert (ahead.x, ahead.y, ahead.theta) == pytest.approx((10.0, 7.0, math.pi / 2))


def test_the_published_covariance_says_lost_by_its_variance() -> None:
    planar = [0.04, 0.01, 0.0, 0.01, 0.09, 0.0, 0.0, 0.0, 0.02]
    good = pose_covariance(planar, lost=False)
    assert len(good) == 36
    assert (good[0], good[1], good[6], good[7], good[35]) == (0.04, 0.01, 0.01, 0.09, 0.02)
    assert good[14] > 1e5 and good[21] > 1e5 and good[28] > 1e5, "z, roll, pitch are not measured"
    assert not says_lost(good)
    lost = pose_covariance(planar, lost=True)
    assert lost[0] == lost[7] == LOST_VARIANCE_M2 and lost[35] == 0.02
    assert says_lost(lost)
    wide = pose_covariance([400.0, 0, 0, 0, 400.0, 0, 0, 0, 1.0], lost=True)
    assert wide[0] == 400.0, "a wider cloud is not made to look tighter"
    assert says_lost([math.nan] * 36) and says_lost([0.0] * 5)
    with pytest.raises(ValueError, match="9 values"):
        pose_covariance([0.0] * 4, lost=False)
