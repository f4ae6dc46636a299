"""Attitude conversions of the earth sensor: quaternion to 3-2-1 Euler angles."""

from __future__ import annotations

import math
from collections.abc import Sequence



def euler_321(quat: Sequence[float]) -> tuple[float, float, float]:
    """3-2-1 (yaw, then pitch, then roll) Euler angles of a quaternion.

    Args:
        quat: (x, y, z, w), Hamilton, scalar last, body B relative to the pointing reference
            frame R (the convention of ``truth/attitude`` and of apcs_dynamics): the DCM it
            gives maps body components to reference components, C_RB = R3(yaw) R2(pitch)
            R1(roll) as active rotations. It is normalised first; q and -q give the same
            angles.

    Returns:
        (roll, pitch, yaw) [rad]: roll and yaw in (-pi, pi], pitch in [-pi/2, pi/2]; all NaN
        for a zero or non-finite quaternion. For small rotations they are twice the vector
        part of the quaternion (the rotation vector).
    """
    if len(quat) != 4:
        raise ValueError(f'a quaternion has 4 components (x, y, z, w), got {len(quat)}')
    x, y, z, w = (float(v) for v in quat)    # plain floats: 4 components, no arrays
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not (math.isfinite(norm) and norm > 0.0):
        return (math.nan, math.nan, math.nan)
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(min(1.0, max(-1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw
