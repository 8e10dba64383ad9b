"""One thin rclpy node per probe, and the process that hosts them."""
