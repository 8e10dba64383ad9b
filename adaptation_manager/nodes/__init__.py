"""Thin rclpy nodes over the adaptation manager: the manager, the planner service and the executor."""
