"""The odometry covariance the node publishes matches how the simulated odometry really drifts:
many robots with the same motion and different seeds spread as the propagated covariance says."""

from __future__ import annotations

import numpy as np
import pymunk

from robot_sim.observations import Pose
from robot_sim.params import RobotParams
from robot_sim.robot import DiffDriveRobot
from robot_sim.ros_covariance import MIN_POSITION_VARIANCE, UNMEASURED_VARIANCE, OdometryCovariance

DT = 0.05


def test_propagated_covariance_matches_the_drift_of_real_odometry() -> None:
    params = RobotParams()
    finals = []
    covariance = OdometryCovariance(params.odometry_alphas, params.odometry_turn_scale_std,
                                    params.odometry_curvature_bias_std)
    for seed in range(300):
        space = pymunk.Space()
        robot = DiffDriveRobot(space, params, Pose(0.0, 0.0, 0.0), np.random.default_rng(seed))
        robot.command(0.4, 0.3)
        for _ in range(120):  # 6 s of a curve on an empty floor
            robot.before_step(DT)
            space.step(DT / 2)
            space.step(DT / 2)
            robot.after_step(DT, 0.0)
            if seed == 0:
                odom = robot.odometry()
                covariance.advance(odom.v * DT, odom.omega * DT, odom.pose.theta, DT)
        o = robot.odometry().pose
        finals.append((o.x, o.y, o.theta))
    sample = np.cov(np.array(finals).T)
    model = np.array(covariance.pose_covariance()).reshape(6, 6)[np.ix_([0, 1, 5], [0, 1, 5])]
    for i in range(3):
        assert 0.6 < model[i, i] / sample[i, i] < 1.6, (i, model[i, i], sample[i, i])
    correlation_model = model[0, 1] / np.sqrt(model[0, 0] * model[1, 1])
    correlation_sample = sample[0, 1] / np.sqrt(sample[0, 0] * sample[1, 1])
    assert abs(correlation_model - correlation_sample) < 0.25


def test_a_robot_at_rest_is_not_certain_and_planar_axes_are_unmeasured() -> None:
    covariance = OdometryCovariance(RobotParams().odometry_alphas)
    pose = covariance.pose_covariance()
    assert pose[0] == pose[7] == MIN_POSITION_VARIANCE and pose[35] > 0
    assert pose[14] == pose[21] == pose[28] == UNMEASURED_VARIANCE
    twist = covariance.twist_covariance()
    assert twist[0] > 0 and twist[35] > 0 and twist[14] == UNMEASURED_VARIANCE
    matrix = np.array(pose).reshape(6, 6)
    assert np.allclose(matrix, matrix.T)
