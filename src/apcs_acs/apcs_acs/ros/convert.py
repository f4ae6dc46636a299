"""Messages -> NumPy for the acs node (the rest is in ``apcs_common.ros.convert``)."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import Imu


def attitude_rad(msg: Vector3Stamped) -> np.ndarray:
    """Measured roll, pitch, yaw attitude error [rad] (3,) of ``sensors/attitude``."""
    return np.array([msg.vector.x, msg.vector.y, msg.vector.z], dtype=float)


def rate_rad_s(msg: Imu) -> np.ndarray:
    """Measured body rate [rad/s] (3,): ``angular_velocity`` of ``sensors/gyro``."""
    w = msg.angular_velocity
    return np.array([w.x, w.y, w.z], dtype=float)
