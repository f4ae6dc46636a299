"""Antenna drive control system (ADCS) of the antenna pointing control simulator.

The pure core of this package (every module outside ``apcs_adcs/ros/``) computes the commanded
antenna pointing mechanism (APM) motor torques from the RF sensor's beam pointing error, the
measured APM drive angles and the pointing command, with state passed in and out explicitly; it
uses NumPy only, never rclpy or a message package. The ROS 2 adapter under ``apcs_adcs/ros/``
runs it as the ``adcs`` process: it subscribes to ``sensors/rf``, ``sensors/apm`` and
``adcs/command`` and publishes ``adcs/torque`` (docs/INTERFACES.md).
"""
