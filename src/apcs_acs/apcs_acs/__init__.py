"""Attitude control system (ACS) of the antenna pointing control simulator.

The pure core of this package (every module outside ``apcs_acs/ros/``) computes the commanded
body control torque from the measured attitude error and angular rate, with state passed in and
out explicitly; it uses NumPy only, never rclpy or a message package. The ROS 2 adapter under
``apcs_acs/ros/`` runs it as the ``acs`` process: it subscribes to ``sensors/attitude`` and
``sensors/gyro`` and publishes ``acs/torque`` in lock-step with the dynamics (docs/INTERFACES.md).
"""
