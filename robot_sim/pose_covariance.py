"""How a localization's covariance travels in geometry_msgs/PoseWithCovarianceStamped, and how a
lost localization says so: with its x and y variances raised to LOST_VARIANCE_M2, so that a
probe (or navigation) tells a lost estimate from a good one by the covariance alone.

Pure: plain floats. The message's 6×6 row-major matrix is over (x, y, z, roll, pitch, yaw); a
planar localization measures x, y and yaw and marks the rest as unmeasured.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from robot_sim.ros_covariance import UNMEASURED_VARIANCE
from ros_interfaces.conventions import LOST_VARIANCE_M2

_PLANAR = (0, 1, 5)  # x, y, yaw in the 6-vector
_X, _Y = 0, 7  # their variances in the 6×6 row-major matrix


def pose_covariance(planar: Sequence[float], lost: bool) -> list[float]:
    """The message's 36 values from the 3×3 row-major (x, y, theta) covariance; a lost
    estimate's x and y variances are raised to at least LOST_VARIANCE_M2."""
    if len(planar) != 9:
        raise ValueError(f"a planar covariance has 9 values, got {len(planar)}")
    out = [0.0] * 36
    for i, a in enumerate(_PLANAR):
        for j, b in enumerate(_PLANAR):
            out[a * 6 + b] = float(planar[i * 3 + j])
    for k in (2, 3, 4):
        out[k * 6 + k] = UNMEASURED_VARIANCE
    if lost:
        out[_X] = max(out[_X], LOST_VARIANCE_M2)
        out[_Y] = max(out[_Y], LOST_VARIANCE_M2)
    return out


def says_lost(covariance: Sequence[float]) -> bool:
    """Whether a published pose is one not to drive on: lost, or a covariance that is no number."""
    if len(covariance) != 36:
        return True
    x, y = covariance[_X], covariance[_Y]
    return not (math.isfinite(x) and math.isfinite(y)) or max(x, y) >= LOST_VARIANCE_M2
