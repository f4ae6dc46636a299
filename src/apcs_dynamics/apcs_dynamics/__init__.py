"""Dynamics of a satellite with flexible appendages and an antenna pointing mechanism (APM).

The pure core of this package (every module outside ``apcs_dynamics/ros/``) loads and
validates plant files, assembles the equations of motion of the rigid body, the flexible
appendages (modal coordinates) and the APM drive, and integrates them; it uses NumPy, SciPy and
PyYAML only, never rclpy or a message package. The ROS 2 adapter under ``apcs_dynamics/ros/``
runs it as the dynamics process: it owns simulation time, publishes ``/clock`` and the truth
topics and takes the torques commanded by the other processes (docs/INTERFACES.md).
"""
