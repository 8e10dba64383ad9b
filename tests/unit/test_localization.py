"""The localization estimators against scans and marker sightings synthesised from a small room.

A 10 m × 6 m room with an L-shaped inner wall (so that a pose is observable from a scan), ArUco
markers on the walls, a pure-numpy ray caster for the lidar and a geometric camera model; the
robot drives a fixed route while its odometry drifts (scale error, heading bias, noise).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import pytest

from robot_sim.frames import wrap_angle
from robot_sim.localization import (
    AMCL_PARAMS,
    ARUCO_PARAMS,
    MRPT_PARAMS,
    LikelihoodField,
    LocalizationEstimate,
    MarkerLocalizer,
    ScanLocalizer,
    ScanLocalizerParams,
    likelihood_field_for,
)
from robot_sim.observations import FloatArray, LaserScan, MarkerDetection, MarkerObservation, Pose
from world_description import WorldMap
from world_description.loader import parse_map

ROOM_W, ROOM_H = 10.0, 6.0
INNER_WALLS = [(6.5, 2.5, 6.5, 4.5), (6.5, 2.5, 8.5, 2.5)]  # the L


def _room_map() -> WorldMap:
    walls = [(0.0, 0.0, ROOM_W, 0.0), (ROOM_W, 0.0, ROOM_W, ROOM_H), (ROOM_W, ROOM_H, 0.0, ROOM_H),
             (0.0, ROOM_H, 0.0, 0.0), *INNER_WALLS]
    markers: list[dict[str, float]] = []

    def line(x0: float, y0: float, x1: float, y1: float, step: float, yaw: float) -> None:
        count = int(math.hypot(x1 - x0, y1 - y0) / step)
        for i in range(1, count + 1):
            t = i / (count + 1)
            off = 0.01
            markers.append({"id": len(markers), "x": x0 + t * (x1 - x0) + off * math.cos(yaw),
                            "y": y0 + t * (y1 - y0) + off * math.sin(yaw), "yaw_rad": yaw})

    line(0.0, 0.0, ROOM_W, 0.0, 0.75, math.pi / 2)       # south wall, facing north
    line(ROOM_W, 0.0, ROOM_W, ROOM_H, 0.75, math.pi)     # east wall, facing west
    line(0.0, ROOM_H, ROOM_W, ROOM_H, 0.75, -math.pi / 2)  # north wall, facing south
    line(0.0, 0.0, 0.0, ROOM_H, 0.75, 0.0)               # west wall, facing east
    line(6.5, 2.5, 6.5, 4.5, 0.5, math.pi)               # the L's west face
    line(6.5, 2.5, 8.5, 2.5, 0.5, -math.pi / 2)          # the L's south face
    data = {
        "format": "coadapt-map", "version": 1, "name": "l-room",
        "waypoints": [{"id": "a", "x": 1.5, "y": 1.0}, {"id": "b", "x": 5.7, "y": 4.2}],
        "edges": [{"from": "a", "to": "b"}],
        "walls": [{"x1": a, "y1": b, "x2": c, "y2": d} for a, b, c, d in walls],
        "markers": markers,
    }
    return parse_map(data, "l-room.json")


ROOM = _room_map()
SEGMENTS: FloatArray = np.array([[w.start.x, w.start.y, w.end.x, w.end.y] for w in ROOM.walls], dtype=np.float64)


def _box_sides(cx: float, cy: float, half: float = 0.2) -> list[list[float]]:
    corners = [(cx - half, cy - half), (cx + half, cy - half), (cx + half, cy + half), (cx - half, cy + half)]
    return [[*corners[i], *corners[(i + 1) % 4]] for i in range(4)]


# Low boxes the map does not have: the kinect sees them, the lidar looks over them.
BOXES = [(4.0, 1.9), (3.0, 0.3), (5.0, 3.2), (6.0, 2.0)]
WITH_BOXES: FloatArray = np.vstack([SEGMENTS, np.array([side for box in BOXES for side in _box_sides(*box)])])


def cast(x: float, y: float, angles: FloatArray, segments: FloatArray = SEGMENTS) -> FloatArray:
    """Distance along each absolute angle from (x, y) to the first segment (inf when none)."""
    dx, dy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    ex, ey = (segments[:, 2] - segments[:, 0])[None, :], (segments[:, 3] - segments[:, 1])[None, :]
    wx, wy = (segments[:, 0] - x)[None, :], (segments[:, 1] - y)[None, :]
    denom = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / denom
        u = (wx * dy - wy * dx) / denom
    hit = (np.abs(denom) > 1e-12) & (t > 1e-9) & (u >= 0.0) & (u <= 1.0)
    result: FloatArray = np.where(hit, t, np.inf).min(axis=1)
    return result


def lidar_scan(pose: Pose, stamp_s: float, rng: np.random.Generator, noise_m: float = 0.02) -> LaserScan:
    """181 beams over 180°, 0.1–5.6 m, Gaussian noise; no return reports range_max."""
    angle_min, inc, rmin, rmax = -math.pi / 2, math.pi / 180, 0.1, 5.6
    rel: FloatArray = angle_min + inc * np.arange(181, dtype=np.float64)
    ranges = cast(pose.x, pose.y, pose.theta + rel) + noise_m * rng.standard_normal(181)
    ranges = np.where((ranges > rmax) | (ranges < rmin) | ~np.isfinite(ranges), rmax, ranges)
    return LaserScan(stamp_s, angle_min, inc, rmin, rmax, ranges)


def kinect_scan(pose: Pose, stamp_s: float, rng: np.random.Generator) -> LaserScan:
    """The kinect's depth as a scan (laserscan_nodelet): 59 beams over 58°, 0.5–4.5 m; it sees the boxes."""
    angle_min, inc, rmin, rmax = -math.radians(29), math.radians(1), 0.5, 4.5
    rel: FloatArray = angle_min + inc * np.arange(59, dtype=np.float64)
    ranges = cast(pose.x, pose.y, pose.theta + rel, WITH_BOXES) + 0.02 * rng.standard_normal(59)
    ranges = np.where((ranges > rmax) | (ranges < rmin) | ~np.isfinite(ranges), rmax, ranges)
    return LaserScan(stamp_s, angle_min, inc, rmin, rmax, ranges)


def camera(pose: Pose, stamp_s: float, rng: np.random.Generator, lit: bool = True) -> MarkerObservation:
    """Markers within 3 m and ±30°, facing the camera and not hidden behind a wall; noisy range/bearing."""
    detections = []
    if lit:
        for m in ROOM.markers:
            dx, dy = m.position.x - pose.x, m.position.y - pose.y
            r = math.hypot(dx, dy)
            bearing = wrap_angle(math.atan2(dy, dx) - pose.theta)
            facing = math.cos(m.yaw_rad) * -dx + math.sin(m.yaw_rad) * -dy > 0.0
            if r > 3.0 or abs(bearing) > math.radians(30) or not facing:
                continue
            if cast(pose.x, pose.y, np.array([math.atan2(dy, dx)]))[0] < r - 0.05:
                continue
            detections.append(MarkerDetection(m.id, r + (0.02 + 0.02 * r) * float(rng.standard_normal()),
                                              bearing + 0.02 * float(rng.standard_normal())))
    return MarkerObservation(stamp_s, tuple(detections), 300.0 if lit else 0.5)


# The route: east along y = 1, a left turn, north along x ≈ 5.7 (about 22 s at 0.1 s steps).
ROUTE = [(11.4, 0.35, 0.0), (3.2, 0.1, 0.5), (7.0, 0.35, 0.0)]
START = Pose(1.5, 1.0, 0.0)
DT = 0.1


@dataclass
class Step:
    stamp_s: float
    truth: Pose
    odom: Pose


def drive(seed: int, route: list[tuple[float, float, float]] = ROUTE) -> list[Step]:
    """True poses and drifting odometry (3 % scale error, 0.02 rad/s heading bias, noise) at 10 Hz."""
    rng = np.random.default_rng(seed)
    truth, odom = START, Pose(0.0, 0.0, 0.0)
    steps = [Step(0.0, truth, odom)]
    t = 0.0
    for duration, v, omega in route:
        for _ in range(round(duration / DT)):
            t += DT
            truth = Pose(truth.x + v * DT * math.cos(truth.theta + 0.5 * omega * DT),
                         truth.y + v * DT * math.sin(truth.theta + 0.5 * omega * DT),
                         wrap_angle(truth.theta + omega * DT))
            vo = v * (1.03 + 0.02 * float(rng.standard_normal()))
            wo = omega * 1.02 + 0.02 + 0.01 * float(rng.standard_normal())
            odom = Pose(odom.x + vo * DT * math.cos(odom.theta + 0.5 * wo * DT),
                        odom.y + vo * DT * math.sin(odom.theta + 0.5 * wo * DT),
                        wrap_angle(odom.theta + wo * DT))
            steps.append(Step(round(t, 6), truth, odom))
    return steps


Localizer = ScanLocalizer | MarkerLocalizer
Sense = Callable[[Localizer, Step, np.random.Generator], None]


def scans(loc: Localizer, step: Step, rng: np.random.Generator) -> None:
    assert isinstance(loc, ScanLocalizer)
    loc.update(lidar_scan(step.truth, step.stamp_s, rng))


def kinect_scans(loc: Localizer, step: Step, rng: np.random.Generator) -> None:
    assert isinstance(loc, ScanLocalizer)
    loc.update(kinect_scan(step.truth, step.stamp_s, rng))


def sightings(loc: Localizer, step: Step, rng: np.random.Generator) -> None:
    assert isinstance(loc, MarkerLocalizer)
    loc.update(camera(step.truth, step.stamp_s, rng))


def nothing(loc: Localizer, step: Step, rng: np.random.Generator) -> None:
    """A failed sensor, or darkness: no observation at all."""


def run(loc: Localizer, steps: list[Step], sense: Sense, seed: int = 7,
        every: int = 2) -> list[tuple[Step, LocalizationEstimate]]:
    """Feed odometry at 10 Hz and observations at 10 / `every` Hz; the estimate after each step."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(1, len(steps)):
        loc.predict(steps[i - 1].odom, steps[i].odom, steps[i].stamp_s)
        if i % every == 0:
            sense(loc, steps[i], rng)
        out.append((steps[i], loc.estimate()))
    return out


def errors(history: list[tuple[Step, LocalizationEstimate]], after_s: float = 0.0) -> tuple[float, float]:
    """The largest position and heading error over the history (from `after_s` on)."""
    pos = [math.hypot(e.pose.x - s.truth.x, e.pose.y - s.truth.y) for s, e in history if s.stamp_s >= after_s]
    ang = [abs(wrap_angle(e.pose.theta - s.truth.theta)) for s, e in history if s.stamp_s >= after_s]
    return max(pos), max(ang)


@pytest.fixture(scope="module")
def field() -> LikelihoodField:
    return likelihood_field_for(ROOM)


@pytest.fixture(scope="module")
def steps() -> list[Step]:
    return drive(seed=3)


# --- the likelihood field ---------------------------------------------------------------------------


def test_field_distances(field: LikelihoodField) -> None:
    on_walls = field.distance([3.0, 0.0, 6.5, 7.7], [0.0, 2.0, 3.3, 2.5])
    assert np.all(on_walls <= field.resolution_m)
    centre = field.distance(np.array([3.0]), np.array([ROOM_H / 2]))  # 3 m from the west, south, north walls
    assert centre[0] == pytest.approx(ROOM_H / 2, abs=2 * field.resolution_m)
    outside = field.distance([-50.0, 5.0, 100.0], [3.0, 40.0, 100.0])
    assert np.all(outside == field.max_distance_m)
    assert field.max_distance_m >= ROOM_H / 2
    assert field.nbytes == 4 * field.width * field.height


def test_field_is_built_once_per_map(field: LikelihoodField) -> None:
    assert likelihood_field_for(ROOM) is field
    assert ScanLocalizer(ROOM, MRPT_PARAMS).field is field  # a map in place of its field: the shared one
    assert LikelihoodField(ROOM.walls).distance([1.0], [1.0])[0] == pytest.approx(1.0, abs=0.1)


def test_field_without_walls_is_everywhere_far() -> None:
    empty = LikelihoodField(())
    assert np.all(np.isinf(empty.distance([0.0, 3.0], [0.0, 1.0])))


# --- amcl and mrpt -----------------------------------------------------------------------------------


@pytest.mark.parametrize("params", [AMCL_PARAMS, MRPT_PARAMS], ids=["amcl", "mrpt"])
def test_scan_localizer_tracks_the_route(field: LikelihoodField, steps: list[Step],
                                         params: ScanLocalizerParams) -> None:
    loc = ScanLocalizer(field, params, rng=11, initial_pose=START, initial_spread_m=0.05, initial_spread_rad=0.03)
    history = run(loc, steps, scans)
    pos, ang = errors(history)
    assert pos < 0.2 and ang < 0.1, (pos, ang)
    final = history[-1][1]
    assert not final.lost and final.quality > 0.3
    # Dead reckoning alone would be far off by now (odometry drift), so the scans did the work.
    odom_only = run(ScanLocalizer(field, params, rng=11, initial_pose=START), steps, nothing)
    assert errors(odom_only)[0] > 2 * pos


@pytest.mark.parametrize("params", [AMCL_PARAMS, MRPT_PARAMS], ids=["amcl", "mrpt"])
def test_scan_localizer_tracks_with_the_kinect_past_unmapped_boxes(field: LikelihoodField, steps: list[Step],
                                                                   params: ScanLocalizerParams) -> None:
    """A narrow view, and returns from boxes the map does not have: looser, but still on track."""
    loc = ScanLocalizer(field, params, rng=11, initial_pose=START, initial_spread_m=0.05, initial_spread_rad=0.03)
    history = run(loc, steps, kinect_scans)
    pos, ang = errors(history)
    assert pos < 0.3 and ang < 0.2, (pos, ang)
    assert not any(e.lost for _, e in history)


def test_scanner_mounted_off_centre(field: LikelihoodField, steps: list[Step]) -> None:
    """The kinect sits ahead of the base's centre: the filter places the scan at `sensor_pose`."""
    mount = Pose(0.12, 0.0, 0.0)

    def mounted(loc: Localizer, step: Step, rng: np.random.Generator) -> None:
        assert isinstance(loc, ScanLocalizer)
        t = step.truth
        at = Pose(t.x + mount.x * math.cos(t.theta), t.y + mount.x * math.sin(t.theta), t.theta)
        loc.update(lidar_scan(at, step.stamp_s, rng))

    loc = ScanLocalizer(field, MRPT_PARAMS, rng=3, initial_pose=START, sensor_pose=mount)
    pos, ang = errors(run(loc, steps, mounted))
    assert pos < 0.2 and ang < 0.1, (pos, ang)


def test_noise_free_prediction_composes_odometry_exactly(field: LikelihoodField) -> None:
    """Forward, backward and turning motion, sampled in steps, lands where the odometry says."""
    exact = replace(AMCL_PARAMS, alphas=(0.0, 0.0, 0.0, 0.0))
    loc = ScanLocalizer(field, exact, rng=0, initial_pose=Pose(2.0, 2.0, math.pi / 2), initial_spread_m=0.0,
                        initial_spread_rad=0.0)
    # Odometry in its own frame, rotated against the map: only the relative motion matters.
    odoms = [Pose(10.0, 10.0, 0.0), Pose(11.0, 10.0, 0.0), Pose(10.5, 10.0, 0.0), Pose(10.5, 10.0, math.pi / 2),
             Pose(10.5, 10.3, math.pi / 2), Pose(10.5, 10.31, math.pi / 2)]
    for i in range(1, len(odoms)):
        loc.predict(odoms[i - 1], odoms[i], float(i))
    pose = loc.estimate().pose
    # Map: start (2, 2) facing north; +1 forward, -0.5 back, turn left to face west, 0.31 forward.
    assert (pose.x, pose.y) == pytest.approx((2.0 - 0.31, 2.5), abs=1e-9)
    assert abs(wrap_angle(pose.theta - math.pi)) < 1e-9
    assert np.allclose(loc.particles()[:, :2], [2.0 - 0.3, 2.5])  # the last 1 cm is still pending


# amcl's flat sum-of-cubes weighting converges much more slowly than mrpt's product.
@pytest.mark.parametrize(("params", "converged_by_s"), [(AMCL_PARAMS, 17.0), (MRPT_PARAMS, 5.0)],
                         ids=["amcl", "mrpt"])
def test_scan_localizer_recovers_from_an_offset_start(field: LikelihoodField, steps: list[Step],
                                                      params: ScanLocalizerParams, converged_by_s: float) -> None:
    wrong = Pose(START.x + 0.4, START.y + 0.3, START.theta + 0.15)  # 0.5 m and 0.15 rad off
    loc = ScanLocalizer(field, params, rng=5)
    loc.reset(wrong, spread_m=0.5, spread_rad=0.2)
    history = run(loc, steps, scans)
    assert history[0][1].position_std_m > 0.3
    assert errors(history)[0] > 0.4
    pos, ang = errors(history, after_s=converged_by_s)
    assert pos < 0.2 and ang < 0.1, (pos, ang)
    assert not history[-1][1].lost


def test_no_scans_while_moving_makes_it_lost_after_the_timeout(field: LikelihoodField, steps: list[Step]) -> None:
    loc = ScanLocalizer(field, AMCL_PARAMS, rng=2, initial_pose=START, initial_spread_m=0.05)
    start_std = loc.estimate().position_std_m
    history = run(loc, steps, nothing)
    before = [e for s, e in history if s.stamp_s <= AMCL_PARAMS.timeout_s - 0.05]
    after = [e for s, e in history if s.stamp_s > AMCL_PARAMS.timeout_s + 0.05]
    assert before and not any(e.lost for e in before)
    assert after and all(e.lost and e.quality == 0.0 for e in after)
    assert after[0].lost_reason == "timeout"
    assert history[-1][1].position_std_m > 2 * start_std  # the cloud spreads under prediction alone


def test_scans_without_returns_are_not_usable(field: LikelihoodField, steps: list[Step]) -> None:
    """A blind sensor still publishes scans, but every beam reads range_max."""
    loc = ScanLocalizer(field, MRPT_PARAMS, rng=2, initial_pose=START)

    def blind(loc: Localizer, step: Step, rng: np.random.Generator) -> None:
        assert isinstance(loc, ScanLocalizer)
        assert not loc.update(LaserScan(step.stamp_s, -math.pi / 2, math.pi / 180, 0.1, 5.6, np.full(181, 5.6)))

    history = run(loc, steps[:round((MRPT_PARAMS.timeout_s + 2.0) / DT)], blind)
    assert history[-1][1].lost and history[-1][1].lost_reason == "timeout"


def test_scan_localizer_stops_being_lost_when_scans_resume(field: LikelihoodField, steps: list[Step]) -> None:
    loc = ScanLocalizer(field, AMCL_PARAMS, rng=4, initial_pose=START, initial_spread_m=0.05)
    last = round((AMCL_PARAMS.timeout_s + 1.0) / DT)
    run(loc, steps[:last + 1], nothing)
    assert loc.estimate().lost
    rng = np.random.default_rng(1)
    assert loc.update(lidar_scan(steps[last].truth, steps[last].stamp_s, rng))
    assert not loc.estimate().lost


def test_a_wide_cloud_is_lost_by_spread(field: LikelihoodField) -> None:
    loc = ScanLocalizer(field, AMCL_PARAMS, rng=1)
    loc.reset(Pose(5.0, 3.0, 0.0), spread_m=2.0, spread_rad=1.0)
    estimate = loc.estimate()
    assert estimate.lost and estimate.lost_reason == "spread" and estimate.position_std_m > 1.0


def test_timeout_runs_on_the_caller_clock_too(field: LikelihoodField) -> None:
    loc = ScanLocalizer(field, AMCL_PARAMS, rng=1, initial_pose=START)
    assert not loc.estimate(now_s=1.0).lost
    assert loc.estimate(now_s=AMCL_PARAMS.timeout_s + 0.5).lost_reason == "timeout"


# --- aruco ------------------------------------------------------------------------------------------


def test_marker_localizer_tracks_the_route(steps: list[Step]) -> None:
    loc = MarkerLocalizer(ROOM.markers, ARUCO_PARAMS, rng=11, initial_pose=START, initial_spread_m=0.05,
                          initial_spread_rad=0.03)
    history = run(loc, steps, sightings)
    pos, ang = errors(history)
    assert pos < 0.2 and ang < 0.1, (pos, ang)
    assert not any(e.lost for _, e in history)


def test_marker_localizer_in_the_dark_is_lost_after_the_timeout(steps: list[Step]) -> None:
    loc = MarkerLocalizer(ROOM.markers, ARUCO_PARAMS, rng=11, initial_pose=START, initial_spread_m=0.05)

    def dark(loc: Localizer, step: Step, rng: np.random.Generator) -> None:
        assert isinstance(loc, MarkerLocalizer)
        assert not loc.update(camera(step.truth, step.stamp_s, rng, lit=False))

    history = run(loc, steps, dark)
    assert not any(e.lost for s, e in history if s.stamp_s < ARUCO_PARAMS.timeout_s - 0.05)
    late = [e for s, e in history if s.stamp_s > ARUCO_PARAMS.timeout_s + 0.05]
    assert late and all(e.lost for e in late)


def test_unknown_markers_are_ignored() -> None:
    loc = MarkerLocalizer(ROOM.markers, ARUCO_PARAMS, rng=1, initial_pose=START)
    before = loc.estimate()
    stranger = MarkerObservation(0.5, (MarkerDetection(999, 1.0, 0.0),), 300.0)
    assert not loc.update(stranger)
    assert loc.estimate(now_s=0.5).pose == before.pose


# --- determinism ---------------------------------------------------------------------------


def test_same_seed_gives_identical_estimates(field: LikelihoodField, steps: list[Step]) -> None:
    def scan_run(seed: int) -> list[LocalizationEstimate]:
        return [e for _, e in run(ScanLocalizer(field, AMCL_PARAMS, rng=seed, initial_pose=START), steps[:80], scans)]

    def marker_run(seed: int) -> list[LocalizationEstimate]:
        gen = np.random.default_rng(seed)
        return [e for _, e in run(MarkerLocalizer(ROOM, rng=gen, initial_pose=START), steps[:80], sightings)]

    assert scan_run(9) == scan_run(9)
    assert scan_run(9) != scan_run(10)
    assert marker_run(9) == marker_run(9)


def test_a_lost_cloud_corrects_at_a_standstill_until_it_is_found(field: LikelihoodField) -> None:
    """A robot that stopped because it is lost (navigation does not drive on a lost pose) must
    not stay lost for want of motion: while the cloud is too wide, every usable scan corrects it
    (amcl's no-motion update), and it tightens on the robot. amcl's flat sum-of-cubes weight
    needs several corrections for that (mrpt's product, one)."""
    loc = ScanLocalizer(field, AMCL_PARAMS, rng=2)
    loc.reset(START, spread_m=1.5, spread_rad=0.3)
    assert loc.estimate().lost_reason == "spread"
    rng = np.random.default_rng(5)
    used = [loc.update(lidar_scan(START, 0.2 * i, rng)) for i in range(1, 31)]
    found = loc.estimate()
    assert not found.lost, found
    assert math.hypot(found.pose.x - START.x, found.pose.y - START.y) < 0.3
    assert sum(used) > 1, "corrected more than the once a reset forces"
    assert not loc.update(lidar_scan(START, 6.2, rng)), "found and standing still: no more corrections"
