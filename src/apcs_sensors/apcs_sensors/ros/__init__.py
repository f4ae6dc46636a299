"""ROS 2 adapter of the sensor models (the only part of apcs_sensors that imports rclpy)."""
