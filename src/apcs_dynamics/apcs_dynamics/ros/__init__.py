"""ROS 2 adapter of the dynamics core: the dynamics node."""
