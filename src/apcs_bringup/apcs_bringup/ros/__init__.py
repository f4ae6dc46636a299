"""ROS 2 adapters of apcs_bringup: the scenario node."""
