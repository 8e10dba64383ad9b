"""Simulation parameters, one frozen dataclass per part, with Turtlebot 2 figures as defaults."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class RobotParams:
    radius_m: float = 0.177  # Kobuki base
    mass_kg: float = 6.3
    max_linear_accel: float = 0.8  # m/s^2
    max_angular_accel: float = 3.0  # rad/s^2
    max_angular_speed: float = 1.5  # rad/s (CP3's rotation speed)
    traction_force_n: float = 60.0  # what the wheels can push with before slipping
    traction_torque_nm: float = 20.0
    # Odometry noise (Probabilistic Robotics' alpha1..alpha4: rotation from rotation,
    # rotation from translation, translation from translation, translation from rotation).
    odometry_alphas: tuple[float, float, float, float] = (0.02, 0.01, 0.02, 0.01)
    odometry_curvature_bias_std: float = 0.05  # rad/m: about 1 % wheel diameter mismatch
    wheel_radius_error_std: float = 0.01
    odometry_turn_scale_std: float = 0.03


@dataclass(frozen=True)
class ScannerParams:
    """A planar range scanner; `sees_low_obstacles` tells a depth camera from a lidar."""

    fov_rad: float
    beams: int
    range_min: float
    range_max: float
    noise_std_m: float
    rate_hz: float
    sees_low_obstacles: bool


LIDAR = ScannerParams(fov_rad=math.pi, beams=181, range_min=0.1, range_max=8.0, noise_std_m=0.015,
                      rate_hz=10.0, sees_low_obstacles=False)
# Kinect depth as laserscan_nodelet turns it into a scan: narrower, shorter, but it sees boxes.
KINECT = ScannerParams(fov_rad=math.radians(58.0), beams=59, range_min=0.45, range_max=4.5, noise_std_m=0.02,
                       rate_hz=10.0, sees_low_obstacles=True)


@dataclass(frozen=True)
class CameraParams:
    """CP3's robot carried a 360-degree camera (front and back marker publishers); the
    headlamp lights only a cone ahead."""

    fov_rad: float = 2 * math.pi
    range_max: float = 3.0
    rate_hz: float = 5.0
    min_lux: float = 80.0  # CP3's illumination threshold for marker detection
    headlamp_lux: float = 250.0  # what the headlamp adds in its beam
    headlamp_range_m: float = 3.5
    headlamp_half_angle_rad: float = math.radians(40.0)
    detection_probability: float = 0.95
    range_noise_std_m: float = 0.03
    bearing_noise_std_rad: float = 0.02


@dataclass(frozen=True)
class LightingParams:
    """Each ceiling light that is on adds `peak_lux` within `reach_m` metres (measured on the
    floor plan) and nothing beyond. CP3's Gazebo lights have an 8 m range at 2 m height with
    constant attenuation (7.7 m on the floor); 7 m keeps the markers of CP3's lit corridors
    above the camera's threshold end to end, and its three dark ones dark but for their ends."""

    peak_lux: float = 300.0
    reach_m: float = 7.0
    ambient_lux: float = 10.0


@dataclass(frozen=True)
class SimParams:
    dt_s: float = 0.05  # physics step (20 Hz)
    substeps: int = 2
    robot: RobotParams = field(default_factory=RobotParams)
    lidar: ScannerParams = LIDAR
    kinect: ScannerParams = KINECT
    camera: CameraParams = field(default_factory=CameraParams)
    lighting: LightingParams = field(default_factory=LightingParams)
    marker_spacing_m: float = 2.0  # when a map lists no markers, one every this many metres of wall
