"""Sensor models of the antenna pointing control simulator.

The pure core of this package (every module outside ``apcs_sensors/ros/``) turns truth into
measurements: noise, bias, quantisation, latency, sample rate, range limits and faults, driven
by an explicit seed so that runs are reproducible; it uses NumPy only, never rclpy or a message
package. The ROS 2 adapter under ``apcs_sensors/ros/`` runs one process per sensor or sensor
group: it subscribes to the ``truth/*`` topics of the dynamics and publishes ``sensors/*``
(docs/INTERFACES.md).
"""
