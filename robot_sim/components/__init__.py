"""The managed robot's software components as ROS 2 lifecycle nodes, one process each (DESIGN.md §1):
drivers (lidar, kinect, camera, headlamp), auxiliaries (laserscan_nodelet, marker_recognizer),
localizations (amcl, mrpt, aruco) and navigation. Enable = activate, disable = deactivate."""
