"""Recording, replay and offline analysis of apcs runs.

The pure part (``topics``, ``bag``) reads and writes rosbag2 bags with rosbags and needs no
ROS; ``apcs_bags.ros`` holds the recorder node.
"""
