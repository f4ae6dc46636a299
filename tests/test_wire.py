"""The wire form of the lock-step messages (apcs_common.wire) against rclpy's own CDR
(``serialize_message``, the rmw type support), against hand-assembled payloads of the other
encapsulations, and on the bus and over DDS through ``BusNode.create_reader``."""

from __future__ import annotations

import random
import struct
import time

import pytest

from apcs_common.environment import ensure_dds_environment

ensure_dds_environment()  # before rclpy loads the RMW, also when this file runs alone

import rclpy  # noqa: E402
from builtin_interfaces.msg import Time  # noqa: E402
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from std_msgs.msg import Float64MultiArray, MultiArrayDimension  # noqa: E402

from apcs_common import wire  # noqa: E402
from apcs_common.ros import local_bus  # noqa: E402
from apcs_common.ros.cdr import canonical  # noqa: E402
from apcs_common.ros.qos import LOCKSTEP_QOS  # noqa: E402
from launching import domain_id  # noqa: E402

NS = 1_000_000_000


def cdr(msg) -> bytes:
    """What a DDS publish of ``msg`` carries (tests/test_local_bus.py checks this)."""
    return canonical(msg, serialize_message(msg))


def stamp(t_ns: int) -> Time:
    return Time(sec=t_ns // NS, nanosec=t_ns % NS)


def random_cases(seed: int, count: int = 200):
    rng = random.Random(seed)
    for _ in range(count):
        t = rng.randrange(0, 2**31 * NS)
        frame = ''.join(rng.choice('ab_é/') for _ in range(rng.randrange(0, 9)))
        values = [rng.uniform(-1e3, 1e3) for _ in range(37)]
        yield rng, t, frame, values


def test_encoders_write_the_bytes_dds_carries_for_random_messages():
    for rng, t, frame, v in random_cases(1):
        assert wire.clock(t) == cdr(Clock(clock=stamp(t)))
        msg = Vector3Stamped()
        msg.header.stamp, msg.header.frame_id = stamp(t), frame
        msg.vector.x, msg.vector.y, msg.vector.z = v[:3]
        assert wire.vector3_stamped(t, frame, v[:3]) == cdr(msg)
        msg = QuaternionStamped()
        msg.header.stamp, msg.header.frame_id = stamp(t), frame
        q = msg.quaternion
        q.x, q.y, q.z, q.w = v[:4]
        assert wire.quaternion_stamped(t, frame, v[:4]) == cdr(msg)

        n = rng.randrange(0, 4)
        names = [''.join(rng.choice('xyz_') for _ in range(rng.randrange(0, 7))) for _ in range(n)]
        position, velocity = v[:rng.choice([0, n])], v[5:5 + rng.choice([0, n])]
        effort = v[10:10 + rng.choice([0, n, 3])]
        msg = JointState()
        msg.header.stamp, msg.header.frame_id = stamp(t), frame
        msg.name, msg.position, msg.velocity, msg.effort = names, position, velocity, effort
        assert wire.joint_state(t, names, position, velocity, effort, frame) == cdr(msg)

        msg = Imu()
        msg.header.stamp, msg.header.frame_id = stamp(t), frame
        o, a, la = msg.orientation, msg.angular_velocity, msg.linear_acceleration
        o.x, o.y, o.z, o.w = v[:4]
        a.x, a.y, a.z = v[13:16]
        la.x, la.y, la.z = v[25:28]
        msg.orientation_covariance = v[4:13]
        msg.angular_velocity_covariance = v[16:25]
        msg.linear_acceleration_covariance = v[28:37]
        assert wire.imu(t, frame, v[:4], v[4:13], v[13:16], v[16:25], v[25:28], v[28:37]) == \
            cdr(msg)

        dims = [(''.join(rng.choice('ab/') for _ in range(rng.randrange(0, 6))),
                 rng.randrange(5), rng.randrange(5)) for _ in range(rng.randrange(0, 4))]
        data = v[:rng.randrange(0, 5)]
        msg = Float64MultiArray()
        msg.layout.dim = [MultiArrayDimension(label=label, size=size, stride=stride)
                          for label, size, stride in dims]
        msg.layout.data_offset = 3
        msg.data = data
        assert wire.float64_multi_array(dims, data, 3) == cdr(msg)
        for _ in range(2):                   # a tuple layout is encoded once, then kept
            assert wire.float64_multi_array(tuple(dims), data, 3) == cdr(msg)


def test_diagnostic_array_encoder_writes_the_bytes_dds_carries():
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    rng = random.Random(7)
    levels = list(wire.DIAGNOSTIC_LEVELS)

    def text():
        return ''.join(rng.choice('ab: é/') for _ in range(rng.randrange(0, 12)))
    for _ in range(200):
        t = rng.randrange(0, 2**31 * NS)
        statuses = [(rng.choice(levels), text(), text(), text(),
                     [(text(), text()) for _ in range(rng.randrange(0, 4))])
                    for _ in range(rng.randrange(0, 4))]
        msg = DiagnosticArray()
        msg.header.stamp = stamp(t)
        msg.status = [DiagnosticStatus(level=bytes((wire.DIAGNOSTIC_LEVELS[level],)), name=name,
                                       message=message, hardware_id=hardware,
                                       values=[KeyValue(key=k, value=v) for k, v in values])
                      for level, name, message, hardware, values in statuses]
        assert wire.diagnostic_array(t, statuses) == cdr(msg)


def test_decoders_read_a_bytearray_as_its_bytes():
    for kind, data in ((Vector3Stamped, wire.vector3_stamped(5, 'beam', (1, 2, 3))),
                       (JointState, wire.joint_state(5, ('a',), (1.0,), frame_id='apm')),
                       (Clock, wire.clock(5))):
        assert wire.decode(kind, bytearray(data)) == wire.decode(kind, data)


def test_decoders_read_what_rclpy_serialises_field_for_field():
    for rng, t, frame, v in random_cases(2):
        header = (t // NS, t % NS)
        msg = Vector3Stamped()
        msg.header.stamp, msg.header.frame_id = stamp(t), frame
        msg.vector.x, msg.vector.y, msg.vector.z = v[:3]
        view = wire.decode(Vector3Stamped, serialize_message(msg))
        assert (view.header.stamp, view.header.frame_id, view.vector) == \
            (header, frame, tuple(v[:3]))
        assert (view.header.stamp.sec, view.vector.z) == (msg.header.stamp.sec, msg.vector.z)

        msg = QuaternionStamped()
        msg.header.stamp, msg.header.frame_id = stamp(t), frame
        q = msg.quaternion
        q.x, q.y, q.z, q.w = v[:4]
        view = wire.decode(QuaternionStamped, serialize_message(msg))
        assert view.quaternion == tuple(v[:4]) and view.header.frame_id == frame

        n = rng.randrange(0, 4)
        msg = JointState()
        msg.header.stamp, msg.header.frame_id = stamp(t), frame
        msg.name = [f'joint{k}' * rng.randrange(1, 3) for k in range(n)]
        msg.position, msg.effort = v[:n], v[20:20 + rng.choice([0, n])]
        view = wire.decode(JointState, serialize_message(msg))
        assert view.name == tuple(msg.name) and view.position == tuple(v[:n])
        assert view.velocity == () and view.effort == tuple(msg.effort)

        msg = Imu()
        msg.header.stamp = stamp(t)
        msg.angular_velocity.y = v[0]
        msg.angular_velocity_covariance = v[1:10]
        msg.orientation_covariance[0] = -1.0
        view = wire.decode(Imu, serialize_message(msg))
        assert view.angular_velocity.y == v[0] and view.orientation.w == 1.0
        assert view.angular_velocity_covariance == tuple(v[1:10])
        assert view.orientation_covariance[0] == -1.0

        msg = Float64MultiArray()
        msg.layout.dim = [MultiArrayDimension(label=f'm{k}', size=k, stride=1) for k in range(n)]
        msg.data = v[:n]
        view = wire.decode(Float64MultiArray, serialize_message(msg))
        assert [(d.label, d.size, d.stride) for d in view.layout.dim] == \
            [(f'm{k}', k, 1) for k in range(n)]
        assert view.data == tuple(v[:n])

        assert wire.decode(Clock, serialize_message(Clock(clock=stamp(t)))).clock == header


def test_other_byte_orders_and_xcdr2_align_as_their_encapsulation_says():
    # Vector3Stamped, stamp 1 s 2 ns, frame 'abcd': the string ends 17 bytes into the body,
    # so XCDR1 pads the doubles to 24 (7 bytes), plain XCDR2 to 20 (3 bytes)
    def payload(kind: bytes, order: str, pad: int) -> bytes:
        body = struct.pack(f'{order}iII', 1, 2, 5) + b'abcd\x00' + bytes(pad)
        return kind + b'\x00\x00' + body + struct.pack(f'{order}3d', 0.5, -1.5, 2.25)
    cases = {'XCDR1 BE': payload(b'\x00\x00', '>', 7), 'XCDR1 LE': payload(b'\x00\x01', '<', 7),
             'XCDR2 BE': payload(b'\x00\x06', '>', 3), 'XCDR2 LE': payload(b'\x00\x07', '<', 3)}
    assert cases['XCDR1 LE'] == wire.vector3_stamped(NS + 2, 'abcd', (0.5, -1.5, 2.25))
    for name, data in cases.items():
        view = wire.decode(Vector3Stamped, data)
        assert view.header == ((1, 2), 'abcd'), name
        assert view.vector == (0.5, -1.5, 2.25), name
    with pytest.raises(wire.WireError, match='encapsulation 0x000a unknown'):
        wire.decode(Vector3Stamped, b'\x00\x0a' + cases['XCDR1 LE'][2:])
    # XCDR2 puts a DHEADER before sequences of strings or structures: refused by name
    joints = wire.joint_state(0, ('a',), (1.0,))
    modes = wire.float64_multi_array((('m', 1, 1),), (1.0,))
    for kind, data in ((JointState, joints), (Float64MultiArray, modes)):
        with pytest.raises(wire.WireError, match='plain XCDR2 .* not supported'):
            wire.decode(kind, b'\x00\x07' + data[2:])


@pytest.mark.parametrize('msg_type, data', [
    (JointState, wire.joint_state(5 * NS, ('apm_az', 'apm_el'), (0.1, 0.2), (0.3, 0.4), (),
                                  'apm')),
    (Vector3Stamped, wire.vector3_stamped(5 * NS, 'beam', (1.0, 2.0, 0.0))),
    (Imu, wire.imu(5, 'body', (0, 0, 0, 1), (0,) * 9, (1, 2, 3), (0,) * 9, (0,) * 3, (0,) * 9)),
    (Float64MultiArray, wire.float64_multi_array([('boom/1', 1, 1)], (0.5,))),
    (Clock, wire.clock(7)),
])
def test_every_truncation_of_a_payload_is_a_wire_error_naming_the_type(msg_type, data):
    full = wire.decode(msg_type, data)
    for cut in range(len(data)):
        with pytest.raises(wire.WireError, match=wire.type_name(msg_type)):
            view = wire.decode(msg_type, data[:cut])
            # a cut inside trailing padding or an empty tail may still decode: then it must
            # decode to the full message, never to something else
            assert view == full
            raise wire.WireError(wire.type_name(msg_type))


def test_a_string_length_past_the_end_or_without_its_nul_is_a_wire_error():
    data = bytearray(wire.vector3_stamped(0, 'beam', (1.0, 2.0, 3.0)))
    data[12:16] = struct.pack('<I', 10_000)
    with pytest.raises(wire.WireError, match='longer than the payload'):
        wire.decode(Vector3Stamped, bytes(data))
    data[12:16] = struct.pack('<I', 4)                   # 'beam' without its NUL
    with pytest.raises(wire.WireError, match='NUL'):
        wire.decode(Vector3Stamped, bytes(data))
    with pytest.raises(wire.WireError, match='not UTF-8'):
        wire.decode(Vector3Stamped, wire.vector3_stamped(0, 'beam', (1, 2, 3)).replace(
            b'beam', b'b\xffam'))


def test_a_stamp_outside_builtin_time_is_refused_by_name():
    with pytest.raises(wire.WireError, match='within builtin_interfaces/Time'):
        wire.vector3_stamped(2**31 * NS, 'body', (0.0, 0.0, 0.0))
    with pytest.raises(wire.WireError, match=r'component sizes \(4, 9, 2, 9, 3, 9\)'):
        wire.imu(0, 'body', (0, 0, 0, 1), (0,) * 9, (1, 2), (0,) * 9, (0,) * 3, (0,) * 9)


def test_message_gives_rclpy_messages_for_typed_readers():
    assert local_bus.typed_message(Clock, wire.clock(3 * NS + 4)) == Clock(clock=Time(sec=3, nanosec=4))
    data = wire.joint_state(NS, ('a',), effort=(2.5,), frame_id='apm')
    assert local_bus.typed_message(JointState, data) == deserialize_message(data, JointState)


# -- readers on the bus and over DDS -----------------------------------------------------------
@pytest.fixture
def context(monkeypatch):
    monkeypatch.setattr(local_bus, '_bus', None)
    made = []

    def make(bus: bool):
        bus_ = local_bus.install('always') if bus else None
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=domain_id())
        executor = SingleThreadedExecutor(context=ctx)
        made.append((ctx, executor, []))
        return ctx, executor, made[-1][2], bus_
    yield make
    for ctx, executor, nodes in made:
        for node in nodes:
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown(context=ctx)


def spin_until(executor, bus, condition, what: str, wait_s: float = 5.0) -> None:
    deadline = time.monotonic() + wait_s
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f'timed out after {wait_s} s waiting for {what}')
        if bus is not None:
            bus.dispatch()
        executor.spin_once(timeout_sec=0.01)


def test_readers_on_the_bus_get_views_and_typed_subscribers_messages_of_published_bytes(context):
    ctx, executor, nodes, bus = context(bus=True)
    bus.start()
    a = local_bus.BusNode('a', context=ctx)
    b = local_bus.BusNode('b', context=ctx,
                          parameter_overrides=[Parameter('use_sim_time', value=True)])
    nodes += [a, b]
    for node in nodes:
        executor.add_node(node)
    clock_pub = a.create_publisher(Clock, '/clock', LOCKSTEP_QOS)
    views, raw = [], []
    b.create_reader(Clock, '/clock', views.append, LOCKSTEP_QOS)
    b.create_subscription(Clock, '/clock', raw.append, LOCKSTEP_QOS, raw=True)
    clock_pub.publish(wire.clock(12 * NS + 5))
    spin_until(executor, bus, lambda: views and raw, 'the reader and the raw subscriber')
    assert views == [wire.Clock(wire.Time(12, 5))]
    assert raw == [wire.clock(12 * NS + 5)]
    assert b.get_clock().now().nanoseconds == 12 * NS + 5       # b's TimeSource, typed


@pytest.mark.parametrize('bus', [False, True], ids=['dds', 'bus'])
def test_a_payload_that_does_not_decode_is_reported_by_topic_and_not_delivered(context, bus):
    ctx, executor, nodes, bus_ = context(bus=bus)
    if bus_ is not None:
        bus_.start()
    writer = Node('writer', context=ctx) if not bus else local_bus.BusNode('writer', context=ctx)
    reader = local_bus.BusNode('reader', context=ctx)
    nodes += [writer, reader]
    for node in nodes:
        executor.add_node(node)
    pub = writer.create_publisher(Vector3Stamped, 'sensors/rf', LOCKSTEP_QOS)
    got, errors = [], []
    reader.create_reader(Vector3Stamped, 'sensors/rf', got.append, LOCKSTEP_QOS,
                         on_error=lambda topic, exc: errors.append((topic, str(exc))))
    spin_until(executor, bus_, lambda: pub.get_subscription_count() >= 1, 'the reader')
    good = wire.vector3_stamped(NS, 'beam', (1.0, 2.0, 0.0))
    pub.publish(good[:30])                  # cut inside the doubles (from byte 24)
    pub.publish(good)
    spin_until(executor, bus_, lambda: got and errors, 'the good message and the error')
    assert [view.vector for view in got] == [(1.0, 2.0, 0.0)]
    assert len(errors) == 1
    topic, text = errors[0]
    assert topic == 'sensors/rf'
    assert 'geometry_msgs/msg/Vector3Stamped' in text and 'truncated' in text
