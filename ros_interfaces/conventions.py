"""Conventions carried in standard messages that both sides of the stack must read the same way
(pure constants, no ROS import)."""

# A localization that knows it is lost publishes its PoseWithCovarianceStamped with the x and y
# variances raised to at least this ((10 m)²): nobody should drive on a pose that uncertain, and
# the localization probe reports such a pose as lost.
LOST_VARIANCE_M2 = 100.0
