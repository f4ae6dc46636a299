"""The viewer's rclpy node (the only module of apcs_viewer that imports ROS)."""
