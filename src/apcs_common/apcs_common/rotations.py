"""Rotation maths shared by the plant's truth and the frames tools read (plain floats: faster
than NumPy arrays for one rotation at a time)."""

from __future__ import annotations

import math


def rotation_vector_to_quaternion(theta) -> list[float]:
    """Quaternion x, y, z, w of a rotation vector (three floats: plain floats beat arrays)."""
    x, y, z = theta
    x, y, z = float(x), float(y), float(z)
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-12:
        return [0.5 * x, 0.5 * y, 0.5 * z, 1.0]
    half = math.sin(angle / 2)
    return [half * (x / angle), half * (y / angle), half * (z / angle), math.cos(angle / 2)]
