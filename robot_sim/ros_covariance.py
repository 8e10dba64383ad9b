"""The covariance of the dead-reckoned odometry, propagated step by step with the same noise
model the simulated wheels drift by (RobotParams.odometry_alphas, as DiffDriveRobot.after_step
applies it), so that /odom says how far its pose may be off instead of claiming certainty.

The wheels also err systematically for a whole run (a turn-scale error and a curvature bias,
fixed per run: DiffDriveRobot's UMBmark-like errors). Those are constants, not noise: they are
carried as two more state variables (their variances from RobotParams, zero when not given),
so their heading error, and the position error it integrates into, grow as they really do.
"""

from __future__ import annotations

import math

Matrix3 = list[list[float]]

UNMEASURED_VARIANCE = 1e6
# A floor on the variances: even a robot that has not moved knows its odometry only to the
# encoders' resolution (1 mm, 1 mrad, 1 mm/s), and consumers reject a zero covariance.
MIN_POSITION_VARIANCE = 1e-6
MIN_YAW_VARIANCE = 1e-6
MIN_SPEED_VARIANCE = 1e-6


class OdometryCovariance:
    def __init__(self, alphas: tuple[float, float, float, float], turn_scale_std: float = 0.0,
                 curvature_bias_std: float = 0.0) -> None:
        self.alphas = alphas
        # (x, y, yaw, turn-scale error, curvature bias): the last two are the run's constants
        self._p: list[list[float]] = [[0.0] * 5 for _ in range(5)]
        self._p[3][3], self._p[4][4] = turn_scale_std**2, curvature_bias_std**2
        self.speed_variance = (0.0, 0.0)  # (v, omega) of the last step

    @property
    def pose(self) -> Matrix3:
        """The 3×3 covariance of (x, y, yaw)."""
        return [row[:3] for row in self._p[:3]]

    def advance(self, trans_m: float, rot_rad: float, yaw_after: float, dt_s: float) -> None:
        """One step of `trans_m` along the heading and `rot_rad` of turn, ending at `yaw_after`."""
        a1, a2, a3, a4 = self.alphas
        sigma_trans = a3 * abs(trans_m) + a4 * abs(rot_rad)
        sigma_rot = a1 * abs(rot_rad) + a2 * abs(trans_m)
        mid = yaw_after - rot_rad / 2
        c, s = math.cos(mid), math.sin(mid)
        # P <- F P F^T + G Q G^T: F the motion's Jacobian in the state (the turn's error is
        # rot * turn-scale error + trans * curvature bias, half of it before the step's middle),
        # G in the step's white (trans, rot) noise
        f = [[1.0, 0.0, -trans_m * s, -trans_m * s * rot_rad / 2, -trans_m * s * trans_m / 2],
             [0.0, 1.0, trans_m * c, trans_m * c * rot_rad / 2, trans_m * c * trans_m / 2],
             [0.0, 0.0, 1.0, rot_rad, trans_m],
             [0.0, 0.0, 0.0, 1.0, 0.0],
             [0.0, 0.0, 0.0, 0.0, 1.0]]
        g = [[c, -trans_m * s / 2], [s, trans_m * c / 2], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]]
        q = (sigma_trans**2, sigma_rot**2)
        n = range(5)
        fp = [[sum(f[i][k] * self._p[k][j] for k in n) for j in n] for i in n]
        self._p = [[sum(fp[i][k] * f[j][k] for k in n) + g[i][0] * g[j][0] * q[0] + g[i][1] * g[j][1] * q[1]
                    for j in n] for i in n]
        if dt_s > 0:
            self.speed_variance = (q[0] / dt_s**2, q[1] / dt_s**2)

    def pose_covariance(self) -> list[float]:
        """The 6×6 row-major covariance of (x, y, z, roll, pitch, yaw)."""
        out = [0.0] * 36
        index = (0, 1, 5)  # x, y, yaw in the 6-vector
        for i, a in enumerate(index):
            for j, b in enumerate(index):
                out[a * 6 + b] = self.pose[i][j]
        out[0] += MIN_POSITION_VARIANCE
        out[7] += MIN_POSITION_VARIANCE
        out[35] += MIN_YAW_VARIANCE
        for k in (2, 3, 4):
            out[k * 6 + k] = UNMEASURED_VARIANCE
        return out

    def twist_covariance(self) -> list[float]:
        """The 6×6 row-major covariance of (vx, vy, vz, wx, wy, wz): v and omega from the wheels,
        vy zero by construction (a differential drive cannot slide sideways on purpose)."""
        out = [0.0] * 36
        out[0] = self.speed_variance[0] + MIN_SPEED_VARIANCE
        out[7] = MIN_SPEED_VARIANCE
        out[35] = self.speed_variance[1] + MIN_SPEED_VARIANCE
        for k in (2, 3, 4):
            out[k * 6 + k] = UNMEASURED_VARIANCE
        return out
