"""Conversions between messages and NumPy / integer-nanosecond time."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState

from ..lockstep import NS_PER_S

LEVELS = {'OK': DiagnosticStatus.OK, 'WARN': DiagnosticStatus.WARN,
          'ERROR': DiagnosticStatus.ERROR, 'STALE': DiagnosticStatus.STALE}


def time_ns(stamp) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def stamp_ns(header) -> int:
    """Integer nanoseconds of a header's stamp."""
    return time_ns(header.stamp)


def time_msg(t_ns: int) -> Time:
    return Time(sec=t_ns // NS_PER_S, nanosec=t_ns % NS_PER_S)


def vector3_stamped(t_ns: int, frame_id: str, values: Sequence[float]) -> Vector3Stamped:
    msg = Vector3Stamped()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = frame_id
    msg.vector.x, msg.vector.y, msg.vector.z = (float(v) for v in values)
    return msg


def vector3_array(msg: Vector3Stamped) -> np.ndarray:
    return np.array([msg.vector.x, msg.vector.y, msg.vector.z])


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


def joint_values(msg: JointState, field: str, names: Sequence[str]) -> np.ndarray:
    """Values of ``field`` ('position', 'velocity', 'effort') ordered as ``names``.

    Raises:
        ValueError: naming the joints that are missing or the field's length mismatch.
    """
    values = list(getattr(msg, field))
    if len(values) != len(msg.name):
        raise ValueError(f'{field} has {len(values)} values for {len(msg.name)} joint names')
    by_name = dict(zip(msg.name, values))
    missing = [name for name in names if name not in by_name]
    if missing:
        raise ValueError(f'joints {missing} missing (got {list(msg.name)})')
    return np.array([by_name[name] for name in names], dtype=float)


def diagnostic_array(t_ns: int, node_name: str, entries) -> DiagnosticArray:
    """A DiagnosticArray of (level, name, message, {key: value}) entries."""
    msg = DiagnosticArray()
    msg.header.stamp = time_msg(t_ns)
    for level, name, message, values in entries:
        status = DiagnosticStatus()
        status.level = LEVELS[level]
        status.name = f'{node_name}: {name}'
        status.message = message
        status.hardware_id = node_name
        status.values = [KeyValue(key=str(k), value=str(v)) for k, v in (values or {}).items()]
        msg.status.append(status)
    return msg
