"""ROS 2 adapter of the attitude controller: the ``acs`` node (the only part importing rclpy)."""
