"""The project's ROS 2 plumbing shared by the managed system (robot_sim and its components) and the
managing system (probes, adaptation manager): QoS profiles by kind of data, heartbeats, and the
way every node process starts and stops. Message types live in msgs_schema/ (coadapt_msgs)."""
