"""The spacecraft's frames for tf (``/tf``, ``/tf_static``): pure maths, no rclpy.

tf2_msgs has no PyPI wheel, so no apcs node can publish tf2_msgs/msg/TFMessage through
rclpy; the recorder writes these messages into the bag itself, and a live viewer may send
them itself. This module turns the truth of one tick into the CDR bytes of a TFMessage
(XCDR1 little endian, the bytes rosbags' ``serialize_cdr`` and rmw_fastrtps write).

The frame tree (docs/BAGS.md, "Frames"), REP 103/105: each transform names its parent in
``header.frame_id`` and its child in ``child_frame_id``, and its rotation is the rotation
from the parent to the child, the quaternion q (x, y, z, w, Hamilton) with
p_parent = R(q) p_child + translation_parent::

    reference -> body          truth/attitude (the quaternion as published: C_NB, body to
                               reference), no translation
    body -> apm                static (/tf_static): the APM's drive centre on the boom tip,
                               the boom frame's rotation (the plant's dcm_BA)
    apm -> subreflector        truth/apm: one rotation per drive axis of the plant, by its
                               angle, in the plant's order (ETS-VI: apm_az about y, then
                               apm_el about x, both in the apm frame), no translation
    body -> beam               truth/beam: the beam frame's z axis is the beam direction;
                               in the reference frame it is the rotation vector
                               (beam.x, beam.y, 0) (the beam angles are rotations about the
                               reference x and y axes, docs/MODEL.md Eq. 24 with S_body's
                               default), so body -> beam = q_att^-1 (x) q_beam; its origin is
                               ``Geometry.beam_B`` (a constant)

API (fixed; another package imports it):

- ``Geometry`` (NamedTuple): ``apm_B`` (3 floats [m], the APM drive centre, body frame),
  ``apm_rotation`` (x, y, z, w: the apm frame to the body frame), ``axes`` (joint name ->
  unit axis (3 floats) in the apm frame, in drive order), ``beam_B`` (3 floats [m], the
  beam frame's origin, body frame). ``DEFAULT_GEOMETRY``: ETS-VI's axes, zero translations.
- ``geometry_of_plant(plant_params)`` -> Geometry, from ``apcs_dynamics``' PlantParams;
  ``load_geometry(plant_file)`` reads a plant file (a path or package://) for it.
- ``static_tf(geometry=DEFAULT_GEOMETRY, stamp_ns=0) -> bytes``: the /tf_static message.
- ``tick_tf(stamp_ns, attitude=None, joints=None, beam=None, geometry=DEFAULT_GEOMETRY)
  -> bytes``: the /tf message of one tick, from field values: ``attitude`` (x, y, z, w),
  ``joints`` (a mapping joint name -> angle [rad]), ``beam`` (x, y [rad]). A part given as
  None is left out (body -> beam needs both attitude and beam); joints not in
  ``geometry.axes`` are ignored. None at all: a TFMessage with no transform.
- ``tick_tf_of_cdr(stamp_ns, attitude=None, apm=None, beam=None, geometry=DEFAULT_GEOMETRY)
  -> bytes``: the same from the truth messages' CDR (truth/attitude, truth/apm, truth/beam).
- ``tick_transforms``, ``static_transforms`` (lists of ``Transform``) and ``encode_tf``
  (stamp, transforms -> bytes) are the steps of the two above;
  ``quaternion_multiply``, ``quaternion_conjugate``, ``axis_angle_quaternion`` and ``rotate``
  the quaternion maths (a rotation vector's quaternion: ``apcs_common.rotations``).
- ``TF_TYPE``: 'tf2_msgs/msg/TFMessage'; ``TF_TOPIC``, ``TF_STATIC_TOPIC``: '/tf', '/tf_static'.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Mapping, Sequence
from typing import NamedTuple

from apcs_common import wire
from apcs_common.rotations import rotation_vector_to_quaternion

TF_TYPE = 'tf2_msgs/msg/TFMessage'
TF_TOPIC = '/tf'
TF_STATIC_TOPIC = '/tf_static'
REFERENCE, BODY, APM, SUBREFLECTOR, BEAM = 'reference', 'body', 'apm', 'subreflector', 'beam'

Vector = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]    # x, y, z, w


class Geometry(NamedTuple):
    apm_B: Vector                       # [m] APM drive centre, body frame
    apm_rotation: Quaternion            # the apm (boom) frame to the body frame
    axes: Mapping[str, Vector]          # joint name -> unit drive axis, apm frame, in order
    beam_B: Vector                      # [m] origin of the beam frame, body frame


ETS6_AXES = {'apm_az': (0.0, 1.0, 0.0), 'apm_el': (1.0, 0.0, 0.0)}
DEFAULT_GEOMETRY = Geometry((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), ETS6_AXES, (0.0, 0.0, 0.0))


class Transform(NamedTuple):
    parent: str
    child: str
    translation: Vector                 # [m] child origin in the parent frame
    rotation: Quaternion                # parent to child (x, y, z, w)


# -- quaternions (x, y, z, w), Hamilton ------------------------------------------------------

def quaternion_multiply(a: Sequence[float], b: Sequence[float]) -> Quaternion:
    """a (x) b: the rotation b, then a (R(a b) = R(a) R(b))."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quaternion_conjugate(q: Sequence[float]) -> Quaternion:
    x, y, z, w = q
    return (-x, -y, -z, w)


def axis_angle_quaternion(axis: Sequence[float], angle_rad: float) -> Quaternion:
    """The rotation by ``angle_rad`` about the unit vector ``axis`` (right hand)."""
    half = 0.5 * float(angle_rad)
    s = math.sin(half)
    return (s * axis[0], s * axis[1], s * axis[2], math.cos(half))


def rotate(q: Sequence[float], v: Sequence[float]) -> Vector:
    """R(q) v."""
    x, y, z, _ = quaternion_multiply(quaternion_multiply(q, (*v, 0.0)), quaternion_conjugate(q))
    return (x, y, z)


def _normalised(q: Sequence[float]) -> Quaternion:
    x, y, z, w = float(q[0]), float(q[1]), float(q[2]), float(q[3])
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not norm > 0 or not math.isfinite(norm):
        return (0.0, 0.0, 0.0, 1.0)       # no rotation known: identity (never NaN in a tf)
    return (x / norm, y / norm, z / norm, w / norm)


def _dcm_quaternion(dcm) -> Quaternion:
    """The quaternion of a proper rotation matrix (Shepperd's method)."""
    m = [[float(dcm[i][j]) for j in range(3)] for i in range(3)]
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, s / 4)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2])
        q = (s / 4, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s)
    elif m[1][1] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2])
        q = ((m[0][1] + m[1][0]) / s, s / 4, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1])
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, s / 4, (m[1][0] - m[0][1]) / s)
    return _normalised(q)


# -- geometry ---------------------------------------------------------------------------------

def geometry_of_plant(plant) -> Geometry:
    """The frames' geometry of a plant (``apcs_dynamics.params.PlantParams``): the APM at the
    boom tip (boom origin + dcm_BA tip_position), the boom frame's rotation, the drive axes;
    the beam frame at the body origin. A plant without a subreflector: no drive axes."""
    sub = plant.subreflector
    if sub is None:
        return Geometry((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), {}, (0.0, 0.0, 0.0))
    dcm = sub.boom_dcm_BA
    tip = [sum(float(dcm[i][j]) * float(sub.tip_position[j]) for j in range(3))
           for i in range(3)]
    apm_B = tuple(float(sub.boom_origin_B[i]) + tip[i] for i in range(3))
    axes = {axis.name: tuple(float(v) for v in axis.axis) for axis in sub.axes}
    return Geometry(apm_B, _dcm_quaternion(dcm), axes, (0.0, 0.0, 0.0))


def load_geometry(plant_file) -> Geometry:
    """``geometry_of_plant`` of a plant file (a path or package://<pkg>/<path>).

    Raises:
        ParameterError, ConfigurationError: as ``apcs_dynamics.plant.load_plant``.
    """
    from apcs_dynamics.plant import load_plant
    return geometry_of_plant(load_plant(plant_file))


# -- transforms -------------------------------------------------------------------------------

def static_transforms(geometry: Geometry = DEFAULT_GEOMETRY) -> list[Transform]:
    return [Transform(BODY, APM, tuple(map(float, geometry.apm_B)),
                      _normalised(geometry.apm_rotation))]


def tick_transforms(attitude: Sequence[float] | None = None,
                    joints: Mapping[str, float] | None = None,
                    beam: Sequence[float] | None = None,
                    geometry: Geometry = DEFAULT_GEOMETRY) -> list[Transform]:
    """The dynamic transforms of one tick (module docstring); a part None is left out."""
    out = []
    zero = (0.0, 0.0, 0.0)
    q_att = None
    if attitude is not None:
        q_att = _normalised(attitude)
        out.append(Transform(REFERENCE, BODY, zero, q_att))
    if joints is not None and geometry.axes:
        q = None
        for name, axis in geometry.axes.items():
            angle = joints.get(name)
            if angle is not None and math.isfinite(angle):
                turn = axis_angle_quaternion(axis, angle)
                q = turn if q is None else quaternion_multiply(q, turn)
        out.append(Transform(APM, SUBREFLECTOR, zero,
                             (0.0, 0.0, 0.0, 1.0) if q is None else _normalised(q)))
    if beam is not None and q_att is not None:
        q_beam = rotation_vector_to_quaternion((beam[0], beam[1], 0.0))
        out.append(Transform(BODY, BEAM, geometry.beam_B,
                             _normalised(quaternion_multiply(quaternion_conjugate(q_att),
                                                             q_beam))))
    return out


# -- CDR (XCDR1 little endian; alignment counted from after the 4-byte encapsulation) ---------

_layouts: dict[tuple, tuple[struct.Struct, list[bytes]]] = {}   # frame names -> layout


def _layout(names: tuple) -> tuple[struct.Struct, list[bytes]]:
    """The layout of a TFMessage whose transforms have these (parent, child) names: a Struct
    of the encapsulation, the count and, per transform, its stamp, its two strings (constant
    bytes: length, text, NUL, and the padding between them) and seven doubles, with the
    alignment padding (``x``) CDR puts between them (counted from after the encapsulation);
    and the strings' bytes of each transform."""
    layout = _layouts.get(names)
    if layout is None:
        fmt, size, constants = '<4sI', 8, []
        for parent, child in names:
            pad = -(size - 4) % 4
            fmt += f'{pad}xiI'
            size += pad + 8
            strings = b''
            for text in (parent, child):
                raw = text.encode() + b'\x00'
                gap = -(size - 4) % 4
                strings += bytes(gap) + struct.pack('<I', len(raw)) + raw
                size += gap + 4 + len(raw)
            pad = -(size - 4) % 8
            fmt += f'{len(strings)}s{pad}x7d'
            size += pad + 56
            constants.append(strings)
        layout = _layouts[names] = (struct.Struct(fmt), constants)
    return layout


def encode_tf(stamp_ns: int, transforms: Sequence[Transform]) -> bytes:
    """The CDR of a tf2_msgs/msg/TFMessage: every transform stamped ``stamp_ns``."""
    sec, nanosec = divmod(int(stamp_ns), wire.NS_PER_S)
    template, constants = _layout(tuple((t.parent, t.child) for t in transforms))
    values: list = [wire.ENCAPSULATION, len(transforms)]
    for t, strings in zip(transforms, constants):
        values += (sec, nanosec, strings, *t.translation, *t.rotation)
    return template.pack(*values)


def static_tf(geometry: Geometry = DEFAULT_GEOMETRY, stamp_ns: int = 0) -> bytes:
    """The /tf_static TFMessage (CDR): the APM's mounting, body -> apm."""
    return encode_tf(stamp_ns, static_transforms(geometry))


def tick_tf(stamp_ns: int, attitude: Sequence[float] | None = None,
            joints: Mapping[str, float] | None = None, beam: Sequence[float] | None = None,
            geometry: Geometry = DEFAULT_GEOMETRY) -> bytes:
    """The /tf TFMessage (CDR) of one tick from the truth's field values."""
    return encode_tf(stamp_ns, tick_transforms(attitude, joints, beam, geometry))


def tick_tf_of_cdr(stamp_ns: int, attitude: bytes | None = None, apm: bytes | None = None,
                   beam: bytes | None = None, geometry: Geometry = DEFAULT_GEOMETRY) -> bytes:
    """The /tf TFMessage (CDR) of one tick from the CDR of truth/attitude
    (QuaternionStamped), truth/apm (JointState: ``position`` by ``name``) and truth/beam
    (Vector3Stamped).

    Raises:
        apcs_common.wire.WireError: a payload that is not the CDR of its type.
    """
    q = v = joints = None
    if attitude is not None:
        m = wire.decode('geometry_msgs/msg/QuaternionStamped', attitude).quaternion
        q = (m.x, m.y, m.z, m.w)
    if apm is not None:
        m = wire.decode('sensor_msgs/msg/JointState', apm)
        joints = dict(zip(m.name, m.position))
    if beam is not None:
        m = wire.decode('geometry_msgs/msg/Vector3Stamped', beam).vector
        v = (m.x, m.y)
    return tick_tf(stamp_ns, q, joints, v, geometry)
