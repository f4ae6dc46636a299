"""apcs_bags.frames: the tf tree of the truth, against independent references (SciPy's
rotations, hand-checked 90 deg rotations, rosbags' and mcap-ros2-support's CDR)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from apcs_bags import frames
from apcs_bags.bag import TYPESTORE
from apcs_common import wire

RNG = np.random.default_rng(20261224)


def _random_quaternion():
    q = RNG.normal(size=4)
    return tuple(q / np.linalg.norm(q))


def _decode(data: bytes):
    return TYPESTORE.deserialize_cdr(data, frames.TF_TYPE)


def _by_child(data: bytes) -> dict:
    return {t.child_frame_id: t for t in _decode(data).transforms}


def test_quaternion_multiplication_composes_rotations_as_scipy_does():
    for _ in range(20):
        a, b = _random_quaternion(), _random_quaternion()
        expected = (Rotation.from_quat(a) * Rotation.from_quat(b)).as_matrix()
        got = Rotation.from_quat(frames.quaternion_multiply(a, b)).as_matrix()
        np.testing.assert_allclose(got, expected, atol=1e-12)
        v = RNG.normal(size=3)
        np.testing.assert_allclose(frames.rotate(a, frames.rotate(b, v)),
                                   frames.rotate(frames.quaternion_multiply(a, b), v), atol=1e-12)


def test_a_quaternion_times_its_conjugate_is_the_identity():
    q = _random_quaternion()
    np.testing.assert_allclose(frames.quaternion_multiply(q, frames.quaternion_conjugate(q)),
                               (0, 0, 0, 1), atol=1e-15)


def test_a_90_degree_apm_az_turns_the_subreflector_x_axis_to_minus_z():
    # apm_az turns about y (ETS-VI): R_y(+90 deg) x = -z, by the right-hand rule
    t = _by_child(frames.tick_tf(0, joints={'apm_az': math.pi / 2, 'apm_el': 0.0}))
    r = t['subreflector'].transform.rotation
    assert t['subreflector'].header.frame_id == 'apm'
    np.testing.assert_allclose(frames.rotate((r.x, r.y, r.z, r.w), (1, 0, 0)), (0, 0, -1),
                               atol=1e-15)
    # and apm_el about x: R_x(+90 deg) y = z
    t = _by_child(frames.tick_tf(0, joints={'apm_el': math.pi / 2}))
    r = t['subreflector'].transform.rotation
    np.testing.assert_allclose(frames.rotate((r.x, r.y, r.z, r.w), (0, 1, 0)), (0, 0, 1),
                               atol=1e-15)


def test_the_drive_rotation_is_azimuth_then_elevation_in_the_apm_frame():
    az, el = 0.3, -0.7
    t = _by_child(frames.tick_tf(0, joints={'apm_el': el, 'apm_az': az, 'other': 5.0}))
    r = t['subreflector'].transform.rotation
    expected = Rotation.from_rotvec([0, az, 0]) * Rotation.from_rotvec([el, 0, 0])
    np.testing.assert_allclose(Rotation.from_quat([r.x, r.y, r.z, r.w]).as_matrix(),
                               expected.as_matrix(), atol=1e-12)


def test_reference_to_body_is_the_attitude_quaternion_body_to_reference():
    # REP 103: a point p_child in the child frame is R(q) p_child in the parent frame; the
    # attitude is C_NB (body to reference), as apcs_dynamics.nonlinear.quaternion_to_dcm says
    from apcs_dynamics.nonlinear import quaternion_to_dcm
    q = _random_quaternion()
    t = _by_child(frames.tick_tf(0, attitude=q))['body']
    assert t.header.frame_id == 'reference'
    r = t.transform.rotation
    v = RNG.normal(size=3)
    np.testing.assert_allclose(frames.rotate((r.x, r.y, r.z, r.w), v), quaternion_to_dcm(q) @ v,
                               atol=1e-12)


def test_the_beam_frame_in_the_reference_frame_is_the_beam_rotation_vector():
    # reference -> body -> beam composes to rotvec(beam.x, beam.y, 0): its z axis is the beam
    q = _random_quaternion()
    beam = (1.0e-3, -2.5e-3)
    t = _by_child(frames.tick_tf(0, attitude=q, beam=beam))
    assert t['beam'].header.frame_id == 'body'
    rb = t['body'].transform.rotation
    rbeam = t['beam'].transform.rotation
    composed = Rotation.from_quat([rb.x, rb.y, rb.z, rb.w]) * \
        Rotation.from_quat([rbeam.x, rbeam.y, rbeam.z, rbeam.w])
    np.testing.assert_allclose(composed.as_rotvec(), (*beam, 0.0), atol=1e-12)
    # a beam error about x alone turns the boresight (+z) toward -y
    t = _by_child(frames.tick_tf(0, attitude=(0, 0, 0, 1), beam=(beam[0], 0.0)))['beam']
    r = t.transform.rotation
    np.testing.assert_allclose(frames.rotate((r.x, r.y, r.z, r.w), (0, 0, 1)),
                               (0, -math.sin(beam[0]), math.cos(beam[0])), atol=1e-15)


def test_the_beam_needs_the_attitude_and_a_missing_part_is_left_out():
    assert set(_by_child(frames.tick_tf(0, beam=(0.1, 0.2)))) == set()
    assert set(_by_child(frames.tick_tf(0, attitude=(0, 0, 0, 1)))) == {'body'}
    assert _decode(frames.tick_tf(0)).transforms == []


def test_the_cdr_is_the_one_rosbags_serialises_byte_for_byte():
    data = frames.tick_tf(1_234_567_891, attitude=_random_quaternion(),
                          joints={'apm_az': 0.01, 'apm_el': -0.02}, beam=(1e-4, 2e-4))
    assert TYPESTORE.serialize_cdr(_decode(data), frames.TF_TYPE) == data
    message = _decode(data)
    assert [(t.header.frame_id, t.child_frame_id) for t in message.transforms] == [
        ('reference', 'body'), ('apm', 'subreflector'), ('body', 'beam')]
    assert all((t.header.stamp.sec, t.header.stamp.nanosec) == (1, 234_567_891)
               for t in message.transforms)


def test_the_cdr_decodes_with_mcap_ros2_support_from_the_type_s_own_definition():
    from mcap_ros2._dynamic import generate_dynamic

    text, _ = TYPESTORE.generate_msgdef(frames.TF_TYPE, ros_version=2)
    decode = generate_dynamic(frames.TF_TYPE, text)[frames.TF_TYPE]
    geometry = frames.Geometry((1.4, 0.0, 1.78), (0.0, 0.0, 0.0, 1.0), frames.ETS6_AXES,
                               (0.1, 0.2, 0.3))
    message = decode(frames.static_tf(geometry))
    (t,) = message.transforms
    assert (t.header.frame_id, t.child_frame_id) == ('body', 'apm')
    assert (t.transform.translation.x, t.transform.translation.z) == (1.4, 1.78)
    message = decode(frames.tick_tf(5, (0, 0, 0, 1), {'apm_az': 0.0}, (0, 0), geometry))
    assert [x.child_frame_id for x in message.transforms] == ['body', 'subreflector', 'beam']
    assert message.transforms[2].transform.translation.y == 0.2


def test_the_ticks_cdr_form_equals_its_field_form():
    q, beam = _random_quaternion(), (3e-4, -1e-4, 0.0)
    cdr = frames.tick_tf_of_cdr(
        10_000_000, wire.quaternion_stamped(10_000_000, 'reference', q),
        wire.joint_state(10_000_000, ['apm_el', 'apm_az'], [0.2, 0.1]),
        wire.vector3_stamped(10_000_000, 'beam', beam))
    assert cdr == frames.tick_tf(10_000_000, q, {'apm_az': 0.1, 'apm_el': 0.2}, beam[:2])


def test_the_plant_geometry_puts_the_apm_at_the_boom_tip():
    from apcs_dynamics.plant import load_plant
    plant = load_plant('package://apcs_dynamics/config/plants/ets6.yaml')
    geometry = frames.geometry_of_plant(plant)
    sub = plant.subreflector
    np.testing.assert_allclose(geometry.apm_B,
                               sub.boom_origin_B + sub.boom_dcm_BA @ sub.tip_position)
    np.testing.assert_allclose(Rotation.from_quat(geometry.apm_rotation).as_matrix(),
                               sub.boom_dcm_BA, atol=1e-12)
    assert list(geometry.axes) == [a.name for a in sub.axes]
    apparatus = frames.load_geometry(
        'package://apcs_dynamics/config/plants/apparatus1.yaml')
    assert apparatus.axes == {}


@pytest.mark.parametrize('dcm', [Rotation.from_rotvec(v).as_matrix()
                                 for v in ([0, 0, 0], [3.1, 0, 0], [0, 3.1, 0], [0, 0, 3.1],
                                           [0.3, -1.2, 2.0])])
def test_a_rotation_matrix_becomes_the_quaternion_of_the_same_rotation(dcm):
    q = frames._dcm_quaternion(dcm)
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(), dcm, atol=1e-12)


# -- apcs_bags.tfstream: what a recorder writes beside the truth --------------------------------
def _truth(t_ns: int):
    q = _random_quaternion()
    return {'/apcs/truth/attitude': wire.quaternion_stamped(t_ns, 'reference', q),
            '/apcs/truth/apm': wire.joint_state(t_ns, ['apm_az', 'apm_el'], [1e-3 * t_ns / 1e7,
                                                                              2e-4]),
            '/apcs/truth/beam': wire.vector3_stamped(t_ns, 'beam', (1e-4, -2e-4, 0.0))}


def test_one_tf_per_tick_whatever_order_the_truth_comes_in_and_the_static_once():
    from apcs_bags.tfstream import TfStream
    stream = TfStream('/apcs')
    out, expected = [], []
    for k in range(20):
        t = k * 10_000_000
        parts = _truth(t)
        order = list(parts)
        RNG.shuffle(order)
        for topic in order:
            out += stream.take(topic, t, parts[topic])
        out += stream.take('/clock', t, wire.clock(t))
        expected.append(frames.tick_tf_of_cdr(t, *parts.values()))
    assert stream.finish() == []
    assert out[0] == (frames.TF_STATIC_TOPIC, 0, frames.static_tf())
    assert out[1:] == [(frames.TF_TOPIC, k * 10_000_000, data) for k, data in enumerate(expected)]


def test_a_part_missing_waits_max_pending_ticks_and_the_periods_say_which_part_is_due():
    from apcs_bags.tfstream import MAX_PENDING, TfStream
    stream = TfStream('/apcs')             # no periods known: every part at every tick
    out = []
    for k in range(MAX_PENDING + 5):
        t = k * 10_000_000
        out += stream.take('/apcs/truth/attitude', t, _truth(t)['/apcs/truth/attitude'])
    tf = [m for m in out if m[0] == frames.TF_TOPIC]
    assert [m[1] for m in tf] == [k * 10_000_000 for k in range(5)]     # the oldest, partial
    assert len(stream.finish()) == MAX_PENDING
    # the beam every 2nd tick (its period 20 ms): a tick without it is complete at once
    stream = TfStream('/apcs', expected={'/apcs/truth/attitude': 10_000_000,
                                         '/apcs/truth/beam': 20_000_000})
    first = stream.take('/apcs/truth/attitude', 10_000_000,
                        _truth(10_000_000)['/apcs/truth/attitude'])
    assert [m[0] for m in first] == [frames.TF_STATIC_TOPIC, frames.TF_TOPIC]
    assert [m[0] for m in stream.take('/apcs/truth/attitude', 20_000_000,
                                      _truth(20_000_000)['/apcs/truth/attitude'])] == []
    assert stream.finish()[0][1] == 20_000_000


def test_truth_that_does_not_decode_gives_no_tf_and_is_counted():
    from apcs_bags.tfstream import TfStream
    stream = TfStream('/apcs', expected={'/apcs/truth/attitude': 10_000_000})
    out = stream.take('/apcs/truth/attitude', 0, b'\x00\x01\x00\x00garbage')
    assert [m[0] for m in out] == [frames.TF_STATIC_TOPIC] and stream.undecodable == 1
