"""Shared pieces of the apcs nodes.

The pure part (``lockstep``, ``environment``, ``errors``) imports no rclpy: the lock-step tick
rule of docs/LOCKSTEP.md and the loopback-only DDS environment. ``apcs_common.ros`` holds the
ROS adapters every node uses: QoS profiles, stamp and message conversions, diagnostics, the
``main()`` runner.
"""
