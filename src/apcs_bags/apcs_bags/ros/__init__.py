"""ROS 2 adapters of apcs_bags: the recorder node."""
