"""Simulated sensors: the planar lidar and the kinect's depth scan (which alone sees low boxes),
and the camera's marker detections (which need light, or the headlamp)."""

from __future__ import annotations

import math

import numpy as np

from robot_sim.frames import wrap_angles
from robot_sim.geometry import blocked, cast_rays, segments_within
from robot_sim.observations import LaserScan, MarkerDetection, MarkerObservation, Pose
from robot_sim.params import CameraParams, ScannerParams
from robot_sim.world import SimWorld

MAX_VIEW_ANGLE_RAD = math.radians(70.0)  # beyond this a marker is seen too edge-on to decode


def scan(world: SimWorld, pose: Pose, params: ScannerParams, stamp_s: float, rng: np.random.Generator) -> LaserScan:
    """A scan centred on the heading; walls always, boxes only for a depth sensor."""
    increment = params.fov_rad / (params.beams - 1)
    angle_min = -params.fov_rad / 2
    angles = pose.theta + angle_min + increment * np.arange(params.beams, dtype=np.float64)
    starts, ends = world.wall_starts, world.wall_ends
    if params.sees_low_obstacles and world.obstacles:
        box_starts, box_ends = world.obstacle_segments()
        starts, ends = np.vstack([starts, box_starts]), np.vstack([ends, box_ends])
    ranges = cast_rays(pose.x, pose.y, angles, starts, ends, params.range_max)
    hit = ranges < params.range_max
    noisy = ranges + rng.normal(0.0, params.noise_std_m, size=ranges.shape)
    ranges = np.where(hit, np.clip(noisy, params.range_min, params.range_max), params.range_max)
    return LaserScan(stamp_s, angle_min, increment, params.range_min, params.range_max, ranges)


def illuminance(world: SimWorld, x: float, y: float, headlamp_on: bool, params: CameraParams,
                distance_m: float = 0.0, bearing_rad: float = 0.0, facing_rad: float | None = None) -> float:
    """Lux on a point the camera looks at (on a surface facing `facing_rad`, if given): the
    ceiling lights, plus the headlamp where its beam reaches (within range, inside its cone
    ahead)."""
    lux = world.lighting.lux(x, y, facing_rad)
    if headlamp_on and distance_m <= params.headlamp_range_m and abs(bearing_rad) <= params.headlamp_half_angle_rad:
        lux += params.headlamp_lux
    return lux


def detect_markers(world: SimWorld, pose: Pose, params: CameraParams, headlamp_on: bool, stamp_s: float,
                   rng: np.random.Generator) -> MarkerObservation:
    """Markers in the field of view, in range, in line of sight, facing the camera, and lit."""
    here_lux = illuminance(world, pose.x, pose.y, headlamp_on, params)
    if not len(world.markers):
        return MarkerObservation(stamp_s, (), here_lux)
    dx = world.marker_positions[:, 0] - pose.x
    dy = world.marker_positions[:, 1] - pose.y
    distance = np.hypot(dx, dy)
    bearing = wrap_angles(np.arctan2(dy, dx) - pose.theta)
    # the marker faces the camera: its normal points back toward the robot
    facing = np.cos(world.marker_yaws) * -dx + np.sin(world.marker_yaws) * -dy
    candidates = np.flatnonzero(
        (distance <= params.range_max) & (np.abs(bearing) <= params.fov_rad / 2)
        & (facing > distance * math.cos(MAX_VIEW_ANGLE_RAD)))
    near = segments_within(pose.x, pose.y, world.wall_starts, world.wall_ends, params.range_max)
    starts, ends = world.wall_starts[near], world.wall_ends[near]
    detections = []
    for i in candidates:
        mx, my = world.marker_positions[i]
        if blocked(pose.x, pose.y, float(mx), float(my), starts, ends):
            continue
        lux = illuminance(world, float(mx), float(my), headlamp_on, params, float(distance[i]), float(bearing[i]),
                          float(world.marker_yaws[i]))
        if lux < params.min_lux:
            continue
        if rng.random() > params.detection_probability:
            continue
        detections.append(MarkerDetection(
            world.markers[i].id,
            float(distance[i] + rng.normal(0.0, params.range_noise_std_m)),
            float(bearing[i] + rng.normal(0.0, params.bearing_noise_std_rad)),
        ))
    return MarkerObservation(stamp_s, tuple(detections), here_lux)
