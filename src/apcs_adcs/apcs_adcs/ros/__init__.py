"""ROS 2 adapter of the ADCS (the only part of apcs_adcs that imports rclpy and messages)."""
