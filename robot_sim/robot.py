"""The Turtlebot body: a differential drive taking (v, omega), driven the pymunk top-down way.

A kinematic control body carries the commanded velocity; a pivot joint and a gear joint with
bounded forces drag the robot's dynamic body along (the traction of the wheels), so the
robot follows its commands on a clear floor and still stops, slips and pushes physically
when it meets a wall or a box (pymunk's examples/tank.py idiom).
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from robot_sim.frames import wrap_angle
from robot_sim.observations import Odometry, Pose
from robot_sim.params import RobotParams
from robot_sim.world import ROBOT


class DiffDriveRobot:
    def __init__(self, space: pymunk.Space, params: RobotParams, pose: Pose, rng: np.random.Generator) -> None:
        self.params = params
        self.rng = rng
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control.position = (pose.x, pose.y)
        self.body = pymunk.Body(params.mass_kg, pymunk.moment_for_circle(params.mass_kg, 0, params.radius_m))
        self.body.position = (pose.x, pose.y)
        self.body.angle = pose.theta
        self.shape = pymunk.Circle(self.body, params.radius_m)
        self.shape.collision_type = ROBOT
        self.shape.friction = 0.5
        pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        pivot.max_bias = 0.0
        pivot.max_force = params.traction_force_n
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.max_bias = 0.0
        gear.max_force = params.traction_torque_nm
        space.add(self.control, self.body, self.shape, pivot, gear)
        self.commanded = (0.0, 0.0)
        self.setpoint = (0.0, 0.0)  # after acceleration limits
        self.motors_on = True
        self._odom = pose
        self._odom_stamp = 0.0
        # Systematic odometry error, fixed for a run (UMBmark's unequal wheel diameters and
        # wheelbase error): the encoders read a curve where the robot drives straight, and a
        # turn a few per cent off.
        self.odometry_curvature_bias = float(rng.normal(0.0, params.odometry_curvature_bias_std))
        self.odometry_turn_scale = 1.0 + float(rng.normal(0.0, params.odometry_turn_scale_std))
        # The wheels' real radius is not the nominal one (tyres, load): the motor controller
        # holds the wheels' turning speed, so the ground speed is off by the same factor.
        self.ground_speed_scale = 1.0 + float(rng.normal(0.0, params.wheel_radius_error_std))

    @property
    def pose(self) -> Pose:
        return Pose(self.body.position.x, self.body.position.y, wrap_angle(self.body.angle))

    @property
    def forward_speed(self) -> float:
        """Speed along the heading (negative when reversing)."""
        heading = self.body.angle
        return float(self.body.velocity.x * math.cos(heading) + self.body.velocity.y * math.sin(heading))

    @property
    def speed(self) -> float:
        return float(self.body.velocity.length)

    @property
    def angular_speed(self) -> float:
        return float(self.body.angular_velocity)

    def command(self, v: float, omega: float) -> None:
        limit = self.params.max_angular_speed
        self.commanded = (float(v), max(-limit, min(limit, float(omega))))

    def before_step(self, dt: float) -> None:
        """Ramp the setpoint toward the command within the acceleration limits; move the
        control body with it."""
        target_v, target_w = self.commanded if self.motors_on else (0.0, 0.0)
        v, w = self.setpoint
        dv = self.params.max_linear_accel * dt
        dw = self.params.max_angular_accel * dt
        v += max(-dv, min(dv, target_v - v))
        w += max(-dw, min(dw, target_w - w))
        self.setpoint = (v, w)
        heading = self.body.angle
        ground = v * self.ground_speed_scale
        self.control.velocity = (ground * math.cos(heading), ground * math.sin(heading))
        self.control.angular_velocity = w

    def after_step(self, dt: float, stamp_s: float) -> None:
        """Integrate wheel odometry from the motion that happened, with drift."""
        a1, a2, a3, a4 = self.params.odometry_alphas
        trans = self.forward_speed * dt
        rot = self.angular_speed * dt
        if trans == 0.0 and rot == 0.0:
            self._odom_stamp = stamp_s
            return
        noisy_trans = trans + self.rng.normal(0.0, a3 * abs(trans) + a4 * abs(rot) + 1e-12)
        noisy_rot = (rot * self.odometry_turn_scale + trans * self.odometry_curvature_bias
                     + self.rng.normal(0.0, a1 * abs(rot) + a2 * abs(trans) + 1e-12))
        o = self._odom
        mid = o.theta + noisy_rot / 2
        self._odom = Pose(o.x + noisy_trans * math.cos(mid), o.y + noisy_trans * math.sin(mid),
                          wrap_angle(o.theta + noisy_rot))
        self._odom_stamp = stamp_s

    def odometry(self) -> Odometry:
        return Odometry(self._odom_stamp, self._odom, self.forward_speed, self.angular_speed)
