"""Experiments run on the pure parts (planner and headless simulator), no ROS: calibrating the
planner's edge statistics on our own simulator, comparing it with CMU's measurements, and the
paper's planner sweep (§4.1.2). The commands that drive them live in `coadapt/`."""
