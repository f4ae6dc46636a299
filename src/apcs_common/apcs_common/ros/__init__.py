"""ROS 2 adapters shared by the apcs nodes (the only part of apcs_common that imports rclpy)."""
