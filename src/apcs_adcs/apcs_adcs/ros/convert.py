"""Messages of the adcs node <-> the controller's arrays (docs INTERFACES.md)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState

from apcs_common.ros import wire
from apcs_common.ros.convert import joint_values, vector3_array

from ..params import AXES

TORQUE_FRAME = 'apm'   # adcs/torque: motor torques about the APM drive axes


def beam_xy(msg: Vector3Stamped) -> np.ndarray:
    """x, y of sensors/rf (beam pointing error) or adcs/command (target offset) [rad]."""
    return vector3_array(msg)[:2]


def apm_angles(msg: JointState) -> np.ndarray:
    """Positions of apm_az, apm_el [rad], matched by joint name.

    Raises:
        ValueError: a joint is missing or the positions do not match the names.
    """
    return joint_values(msg, 'position', AXES)


def torque_message(t_ns: int, torque: Sequence[float]) -> bytes:
    """adcs/torque stamped ``t_ns`` (its CDR, apcs_common.ros.wire): names apm_az, apm_el, the
    torques [N m] in effort."""
    return wire.joint_state(t_ns, AXES, effort=[float(v) for v in torque],
                            frame_id=TORQUE_FRAME)
