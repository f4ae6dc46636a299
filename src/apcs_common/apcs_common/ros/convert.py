"""rclpy messages from values and integer-nanosecond time (for tests and tools that publish
rclpy messages; the nodes publish CDR bytes, ``apcs_common.wire``)."""

from __future__ import annotations

from collections.abc import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState

from ..lockstep import NS_PER_S


def time_msg(t_ns: int) -> Time:
    return Time(sec=t_ns // NS_PER_S, nanosec=t_ns % NS_PER_S)


def vector3_stamped(t_ns: int, frame_id: str, values: Sequence[float]) -> Vector3Stamped:
    msg = Vector3Stamped()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = frame_id
    msg.vector.x, msg.vector.y, msg.vector.z = (float(v) for v in values)
    return msg


def joint_state(t_ns: int, names: Sequence[str], position=None, velocity=None,
                effort=None, frame_id: str = '') -> JointState:
    msg = JointState()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = frame_id
    msg.name = list(names)
    if position is not None:
        msg.position = [float(v) for v in position]
    if velocity is not None:
        msg.velocity = [float(v) for v in velocity]
    if effort is not None:
        msg.effort = [float(v) for v in effort]
    return msg
