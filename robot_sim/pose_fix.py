"""A pose fix carried forward by odometry: where the robot was known to be (in the map frame)
when its odometry read a given pose, so that where it is now follows from the odometry since.

Localization publishes a fix a few times a second; navigation, the next localization to take
over and the headless simulator all need the pose in between, and compute it this one way.
"""

from __future__ import annotations

from dataclasses import dataclass

from robot_sim.frames import compose, relative
from robot_sim.observations import Pose


@dataclass(frozen=True)
class PoseFix:
    pose: Pose  # in the map frame
    odom: Pose  # what the odometry read at that moment (odometry frame)

    def now(self, odom: Pose) -> Pose:
        """The fix moved by the odometry from `self.odom` to `odom`."""
        return compose(self.pose, relative(self.odom, odom))
