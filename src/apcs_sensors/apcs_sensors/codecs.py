"""Messages (CDR bytes, ``apcs_common.wire`` views) <-> arrays for each sensor kind (topics and
types: docs/INTERFACES.md)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from apcs_common import wire
from apcs_common.wire import joint_values

from .attitude import euler_321
from .model import Measurement
from .params import SensorParams

APM_JOINTS = ('apm_az', 'apm_el')


class Codec(NamedTuple):
    """How one sensor kind talks: truth topic and type in, measurement topic and type out."""

    truth_topic: str
    truth_type: str                 # message type name
    output_topic: str
    output_type: str
    truth: Callable[[Any], tuple]
    """truth message -> truth vector of the model (raises ValueError on a malformed one)"""
    output: Callable[[Measurement, SensorParams], bytes]
    """measurement -> the CDR of its message, stamped with its tick (apcs_common.wire)"""


def earth_truth(msg) -> tuple:
    """[roll, pitch, yaw] [rad]: 3-2-1 Euler angles of the body relative to the reference."""
    q = msg.quaternion
    return euler_321((q.x, q.y, q.z, q.w))


def earth_output(m: Measurement, params: SensorParams) -> bytes:
    return wire.vector3_stamped(m.t_ns, 'body', m.value)


ABSENT = (-1.0,) + (0.0,) * 8       # covariance of a field the message does not carry
ZERO3 = (0.0, 0.0, 0.0)
IDENTITY = (0.0, 0.0, 0.0, 1.0)     # geometry_msgs/Quaternion's default


@functools.lru_cache(maxsize=16)
def _rate_covariance(noise: tuple[float, ...]) -> list[float]:
    return np.diag(np.square(noise)).ravel().tolist()


def gyro_output(m: Measurement, params: SensorParams) -> bytes:
    """sensor_msgs/Imu: angular_velocity [rad/s], its covariance diag(noise^2); orientation
    and linear acceleration marked absent (covariance[0] = -1, sensor_msgs/Imu convention)."""
    covariance = _rate_covariance(tuple(params.noise))
    return wire.imu(m.t_ns, 'body', IDENTITY, ABSENT, m.value,
                    covariance, ZERO3, ABSENT)


def gyro_truth(msg) -> tuple:
    """Body rate [x, y, z] [rad/s]."""
    v = msg.vector
    return v.x, v.y, v.z


def rf_truth(msg) -> tuple:
    """Beam pointing error [x, y] [rad] (z is 0 by contract and not used)."""
    v = msg.vector
    return v.x, v.y


def rf_output(m: Measurement, params: SensorParams) -> bytes:
    x, y = m.value
    return wire.vector3_stamped(m.t_ns, 'beam', (x, y, 0.0))


def apm_truth(msg) -> tuple:
    """[apm_az, apm_el] drive angles [rad], matched by joint name."""
    return joint_values(msg, 'position', APM_JOINTS)


def apm_output(m: Measurement, params: SensorParams) -> bytes:
    return wire.joint_state(m.t_ns, APM_JOINTS, position=m.value, frame_id='apm')


MIRROR_JOINTS = ('mirror',)   # apparatus 2's one drive axis (plants/apparatus2.yaml)


def mirror_truth(msg) -> tuple:
    """[mirror] drive angle [rad] of apparatus 2, matched by joint name."""
    return joint_values(msg, 'position', MIRROR_JOINTS)


def mirror_output(m: Measurement, params: SensorParams) -> bytes:
    return wire.joint_state(m.t_ns, MIRROR_JOINTS, position=m.value, frame_id='apm')


QUATERNION = 'geometry_msgs/msg/QuaternionStamped'
VECTOR3 = 'geometry_msgs/msg/Vector3Stamped'
IMU = 'sensor_msgs/msg/Imu'
JOINT_STATE = 'sensor_msgs/msg/JointState'

CODECS: dict[str, Codec] = {
    'earth': Codec('truth/attitude', QUATERNION, 'sensors/attitude', VECTOR3,
                   earth_truth, earth_output),
    'gyro': Codec('truth/rate', VECTOR3, 'sensors/gyro', IMU, gyro_truth,
                  gyro_output),
    'rf': Codec('truth/beam', VECTOR3, 'sensors/rf', VECTOR3, rf_truth,
                rf_output),
    'apm': Codec('truth/apm', JOINT_STATE, 'sensors/apm', JOINT_STATE, apm_truth, apm_output),
    'mirror': Codec('truth/apm', JOINT_STATE, 'sensors/apm', JOINT_STATE, mirror_truth,
                    mirror_output),
}
