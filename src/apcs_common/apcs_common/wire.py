"""The lock-step topics' messages in their wire form (CDR), without rclpy's message objects.

rclpy converts every message it publishes from Python objects to C structures and then to
CDR, and every message it takes back again; for the small messages of the lock-step loop that
costs more than the DDS transfer itself (benchmarks/lockstep.py prints both). apcs nodes
therefore publish CDR bytes (``Publisher.publish(bytes)``) and subscribe ``raw`` on the
lock-step topics:

- the encoders (``clock``, ``vector3_stamped``, ``quaternion_stamped``, ``joint_state``,
  ``imu``, ``float64_multi_array``) write exactly the bytes a DDS publish of the same rclpy
  message carries: XCDR1 little endian, every alignment padding byte zero, nothing after the
  last field (tests/test_wire.py checks them against ``serialize_message`` byte for byte);
- ``decode(msg_type, data)`` reads a message into a read-only view: named tuples with the
  message's field names (``view.header.stamp.sec``, ``view.vector.x``, ``view.name``,
  ``view.position``), so code that reads a message reads a view unchanged. Sequences are
  tuples. It reads XCDR1 in either byte order, whatever writer sent them (an rclcpp node,
  another host), and plain XCDR2 of the types without sequences of strings or structures
  (Clock, Vector3Stamped, QuaternionStamped, Imu: XCDR2 puts a DHEADER before those
  sequences, which this reader does not parse, so JointState and Float64MultiArray in XCDR2
  are refused by name); it raises ``WireError`` (a ValueError) naming the type and the defect
  for a truncated or garbled payload.

Types outside ``DECODERS`` (e.g. /diagnostics) stay rclpy messages.
"""

from __future__ import annotations

import functools
import struct
from collections import namedtuple
from collections.abc import Sequence


NS_PER_S = 1_000_000_000
ENCAPSULATION = b'\x00\x01\x00\x00'      # CDR little endian, options 0 (what rmw_fastrtps sends)
HEADER_SIZE = 4
# encapsulation kind (byte 1) -> (byte order, largest alignment): XCDR1 aligns 8-byte values
# to 8, plain XCDR2 to 4
ENCAPSULATIONS = {0x00: ('>', 8), 0x01: ('<', 8), 0x06: ('>', 4), 0x07: ('<', 4)}


class WireError(ValueError):
    """A payload that is not the CDR of the expected message type."""


Time = namedtuple('Time', 'sec nanosec')
Header = namedtuple('Header', 'stamp frame_id')
Vector3 = namedtuple('Vector3', 'x y z')
Quaternion = namedtuple('Quaternion', 'x y z w')
Clock = namedtuple('Clock', 'clock')
Vector3Stamped = namedtuple('Vector3Stamped', 'header vector')
QuaternionStamped = namedtuple('QuaternionStamped', 'header quaternion')
JointState = namedtuple('JointState', 'header name position velocity effort')
Imu = namedtuple('Imu', 'header orientation orientation_covariance angular_velocity '
                 'angular_velocity_covariance linear_acceleration linear_acceleration_covariance')
MultiArrayDimension = namedtuple('MultiArrayDimension', 'label size stride')
MultiArrayLayout = namedtuple('MultiArrayLayout', 'dim data_offset')
Float64MultiArray = namedtuple('Float64MultiArray', 'layout data')


# -- encoding (XCDR1, little endian) ---------------------------------------------------------
_U32 = struct.Struct('<I')
_TIME = struct.Struct('<iI')
_D3 = struct.Struct('<3d')
_D4 = struct.Struct('<4d')
_D37 = struct.Struct('<37d')
_ZEROS = bytes(8)
_frames: dict[str, bytes] = {}           # frame_id -> its CDR string (length, bytes, NUL)
_layouts: dict[tuple, bytes] = {}        # Float64MultiArray layout -> its CDR


def _stamp(t_ns: int) -> bytes:
    sec, nanosec = divmod(t_ns, NS_PER_S)
    try:
        return _TIME.pack(sec, nanosec)
    except struct.error as exc:
        raise WireError(f'stamp {t_ns!r} ns: {exc}; expected whole nanoseconds within '
                        'builtin_interfaces/Time (int32 seconds)') from None


def _string(text: str) -> bytes:
    raw = text.encode('utf-8') + b'\x00'
    return _U32.pack(len(raw)) + raw


def _header(t_ns: int, frame_id: str) -> bytes:
    """Encapsulation + std_msgs/Header; ends at an offset whose alignment the caller pads."""
    frame = _frames.get(frame_id)
    if frame is None:
        frame = _frames[frame_id] = _string(frame_id)
    return ENCAPSULATION + _stamp(t_ns) + frame


def _pad(data: bytes, size: int) -> bytes:
    return data + _ZEROS[:-(len(data) - HEADER_SIZE) % size]


def _doubles(data: bytes, values: Sequence[float]) -> bytes:
    """``data`` + a sequence<float64> (length, then the values aligned to 8 if any)."""
    count = len(values)
    data = _pad(data, 4) + _U32.pack(count)
    if not count:
        return data
    return _pad(data, 8) + struct.pack(f'<{count}d', *values)


# Each message is packed by one struct.Struct built once per layout (frame, joint names,
# sequence lengths): its constant parts (frame and name strings, sequence lengths, padding)
# are ``s`` fields given as bytes, the rest the stamp and the doubles. About 3 x faster than
# assembling the bytes piece by piece; tests/test_wire.py checks every encoder against
# ``serialize_message``.
_CACHE_LIMIT = 256
_structs: dict[tuple, tuple[struct.Struct, tuple[bytes, ...]]] = {}


def _template(key: tuple, head: bytes, counts: Sequence[int]):
    """(Struct, constant segments) of encapsulation, stamp, ``head`` (the bytes after the
    stamp up to the first sequence), then one sequence<float64> of each length in
    ``counts``: each segment holds the padding and length before its sequence's values."""
    found = _structs.get(key)
    if found is not None:
        return found
    segments, current, offset = [], bytearray(head), 8 + len(head)
    fmt = ['<4siI']
    for count in counts:
        pad = -offset % 4
        current += bytes(pad) + _U32.pack(count)
        offset += pad + 4
        if count:
            pad = -offset % 8
            current += bytes(pad)
            offset += pad
        segments.append(bytes(current))
        current.clear()
        fmt.append(f'{len(segments[-1])}s{count}d')
        offset += 8 * count
    found = (struct.Struct(''.join(fmt)), tuple(segments))
    if len(_structs) < _CACHE_LIMIT:
        _structs[key] = found
    return found


def _fixed(key: tuple, head: bytes, count: int) -> struct.Struct:
    """The Struct of encapsulation, stamp, ``head``, padding to 8, ``count`` doubles."""
    found = _structs.get(key)
    if found is None:
        pad = -(8 + len(head)) % 8
        found = (struct.Struct(f'<4siI{len(head) + pad}s{count}d'), (head + bytes(pad),))
        if len(_structs) < _CACHE_LIMIT:
            _structs[key] = found
    return found


def _frame(frame_id: str) -> bytes:
    frame = _frames.get(frame_id)
    if frame is None:
        frame = _string(frame_id)
        if len(_frames) < _CACHE_LIMIT:
            _frames[frame_id] = frame
    return frame


def _packed(st: struct.Struct, t_ns: int, *args) -> bytes:
    sec, nanosec = divmod(t_ns, NS_PER_S)
    try:
        return st.pack(ENCAPSULATION, sec, nanosec, *args)
    except struct.error:
        _stamp(t_ns)             # a stamp out of range is named; anything else is raised as is
        raise


def clock(t_ns: int) -> bytes:
    """rosgraph_msgs/Clock."""
    return ENCAPSULATION + _stamp(t_ns)


def vector3_stamped(t_ns: int, frame_id: str, values: Sequence[float]) -> bytes:
    """geometry_msgs/Vector3Stamped; ``values`` x, y, z."""
    st, (head,) = _fixed(('v3', frame_id), _frame(frame_id), 3)
    x, y, z = values
    return _packed(st, t_ns, head, x, y, z)


def quaternion_stamped(t_ns: int, frame_id: str, xyzw: Sequence[float]) -> bytes:
    """geometry_msgs/QuaternionStamped; ``xyzw`` x, y, z, w."""
    st, (head,) = _fixed(('q', frame_id), _frame(frame_id), 4)
    x, y, z, w = xyzw
    return _packed(st, t_ns, head, x, y, z, w)


def joint_state(t_ns: int, names: Sequence[str], position: Sequence[float] = (),
                velocity: Sequence[float] = (), effort: Sequence[float] = (),
                frame_id: str = '') -> bytes:
    """sensor_msgs/JointState."""
    names = tuple(names)
    key = ('js', frame_id, names, len(position), len(velocity), len(effort))
    found = _structs.get(key)
    if found is None:
        head = bytearray(_frame(frame_id))
        head += bytes(-(8 + len(head)) % 4) + _U32.pack(len(names))
        for name in names:
            head += bytes(-(8 + len(head)) % 4) + _string(name)
        found = _template(key, bytes(head), key[3:])
    st, (a, b, c) = found
    return _packed(st, t_ns, a, *position, b, *velocity, c, *effort)


def imu(t_ns: int, frame_id: str, orientation: Sequence[float],
        orientation_covariance: Sequence[float], angular_velocity: Sequence[float],
        angular_velocity_covariance: Sequence[float], linear_acceleration: Sequence[float],
        linear_acceleration_covariance: Sequence[float]) -> bytes:
    """sensor_msgs/Imu (orientation x, y, z, w; covariances row-major 3 x 3)."""
    parts = (orientation, orientation_covariance, angular_velocity,
             angular_velocity_covariance, linear_acceleration, linear_acceleration_covariance)
    sizes = tuple(len(part) for part in parts)
    if sizes != (4, 9, 3, 9, 3, 9):
        raise WireError(f'sensor_msgs/Imu: component sizes {sizes}, expected (4, 9, 3, 9, 3, 9)')
    st, (head,) = _fixed(('imu', frame_id), _frame(frame_id), 37)
    return _packed(st, t_ns, head, *orientation, *orientation_covariance, *angular_velocity,
                   *angular_velocity_covariance, *linear_acceleration,
                   *linear_acceleration_covariance)


def float64_multi_array(dims: Sequence[tuple[str, int, int]], data: Sequence[float],
                        data_offset: int = 0) -> bytes:
    """std_msgs/Float64MultiArray; ``dims`` (label, size, stride) of the layout (a tuple of
    tuples is encoded once and kept: a publisher's layout does not change)."""
    key = (dims, data_offset)
    try:
        out = _layouts.get(key)           # a tuple of tuples: hashable, kept
    except TypeError:                     # lists: encoded each time
        key = out = None
    if out is None:
        out = ENCAPSULATION + _U32.pack(len(dims))
        for label, size, stride in dims:
            out = _pad(out, 4) + _string(label)
            out = _pad(out, 4) + struct.pack('<II', size, stride)
        out = _pad(out, 4) + _U32.pack(data_offset)
        if key is not None and len(_layouts) < 64:
            _layouts[key] = out
    count = len(data)
    shape = ('fma', len(out), count)
    st = _structs.get(shape)
    if st is None:
        pad = (-(len(out) - HEADER_SIZE + 4) % 8) if count else 0
        st = struct.Struct(f'<{len(out)}sI{pad}x{count}d')
        if len(_structs) < _CACHE_LIMIT:
            _structs[shape] = st
    return st.pack(out, count, *data)


DIAGNOSTIC_LEVELS = {'OK': 0, 'WARN': 1, 'ERROR': 2, 'STALE': 3}


def diagnostic_array(t_ns: int, statuses: Sequence[tuple[str, str, str, str, Sequence[tuple[str, str]]]]
                     ) -> bytes:
    """diagnostic_msgs/DiagnosticArray stamped t, frame ''; ``statuses`` (level 'OK', 'WARN',
    'ERROR' or 'STALE', name, message, hardware_id, [(key, value)])."""
    data = _pad(_header(t_ns, ''), 4) + _U32.pack(len(statuses))
    for level, name, text, hardware_id, values in statuses:
        data = data + bytes((DIAGNOSTIC_LEVELS[level],))
        for field in (name, text, hardware_id):
            data = _pad(data, 4) + _string(field)
        data = _pad(data, 4) + _U32.pack(len(values))
        for key, value in values:
            data = _pad(data, 4) + _string(key)
            data = _pad(data, 4) + _string(value)
    return data


# -- decoding ----------------------------------------------------------------------------------
class _Reader:
    __slots__ = ('data', 'pos', 'order', 'maxalign')

    def __init__(self, data: bytes) -> None:
        if len(data) < HEADER_SIZE:
            raise WireError(f'{len(data)} bytes, shorter than the 4-byte encapsulation header')
        if data[0] != 0 or data[1] not in ENCAPSULATIONS:
            raise WireError(f'encapsulation 0x{bytes(data[:2]).hex()} unknown; expected CDR '
                            '(0x0000, 0x0001) or plain XCDR2 (0x0006, 0x0007)')
        self.data = data
        self.pos = HEADER_SIZE
        self.order, self.maxalign = ENCAPSULATIONS[data[1]]

    def _take(self, size: int, count: int, code: str) -> tuple:
        if not count:
            return ()
        align = min(size, self.maxalign)
        pos = self.pos + (-(self.pos - HEADER_SIZE) % align)
        end = pos + size * count
        if end > len(self.data):
            raise WireError(f'truncated: {count} x {size} bytes needed at offset {pos}, the '
                            f'payload has {len(self.data)}')
        self.pos = end
        return struct.unpack_from(f'{self.order}{count}{code}', self.data, pos)

    def u32(self) -> int:
        return self._take(4, 1, 'I')[0]

    def count(self) -> int:
        count = self.u32()
        if count > len(self.data):
            raise WireError(f'sequence length {count} at offset {self.pos - 4} is longer than '
                            f'the payload ({len(self.data)} bytes)')
        return count

    def time(self) -> Time:
        sec, = self._take(4, 1, 'i')
        return Time(sec, self.u32())

    def string(self) -> str:
        size = self.count()
        start = self.pos
        end = start + size
        if size == 0 or end > len(self.data) or self.data[end - 1] != 0:
            raise WireError(f'string at offset {start - 4}: length {size} does not end in a '
                            f'NUL inside the payload ({len(self.data)} bytes)')
        self.pos = end
        try:
            return bytes(self.data[start:end - 1]).decode('utf-8')
        except UnicodeDecodeError as exc:
            raise WireError(f'string at offset {start - 4} is not UTF-8: {exc}') from None

    def doubles(self, count: int) -> tuple:
        return self._take(8, count, 'd')

    def double_sequence(self) -> tuple:
        return self.doubles(self.count())

    def header(self) -> Header:
        return Header(self.time(), self.string())


def _clock(r: _Reader) -> Clock:
    return Clock(r.time())


def _vector3_stamped(r: _Reader) -> Vector3Stamped:
    return Vector3Stamped(r.header(), Vector3(*r.doubles(3)))


def _quaternion_stamped(r: _Reader) -> QuaternionStamped:
    return QuaternionStamped(r.header(), Quaternion(*r.doubles(4)))


def _no_xcdr2_sequences(r: _Reader, name: str) -> None:
    if r.maxalign == 4:
        raise WireError(f'plain XCDR2 {name} (DHEADERs before its sequences) is not supported; '
                        'send XCDR1, as ROS 2 does by default')


def _joint_state(r: _Reader) -> JointState:
    _no_xcdr2_sequences(r, 'sensor_msgs/JointState')
    header = r.header()
    names = tuple(r.string() for _ in range(r.count()))
    return JointState(header, names, r.double_sequence(), r.double_sequence(),
                      r.double_sequence())


def _imu(r: _Reader) -> Imu:
    header = r.header()
    values = r.doubles(37)
    return Imu(header, Quaternion(*values[0:4]), values[4:13], Vector3(*values[13:16]),
               values[16:25], Vector3(*values[25:28]), values[28:37])


def _float64_multi_array(r: _Reader) -> Float64MultiArray:
    _no_xcdr2_sequences(r, 'std_msgs/Float64MultiArray')
    dims = []
    for _ in range(r.count()):
        label = r.string()
        dims.append(MultiArrayDimension(label, r.u32(), r.u32()))
    layout = MultiArrayLayout(tuple(dims), r.u32())
    return Float64MultiArray(layout, r.double_sequence())


DECODERS = {
    'rosgraph_msgs/msg/Clock': _clock,
    'geometry_msgs/msg/Vector3Stamped': _vector3_stamped,
    'geometry_msgs/msg/QuaternionStamped': _quaternion_stamped,
    'sensor_msgs/msg/JointState': _joint_state,
    'sensor_msgs/msg/Imu': _imu,
    'std_msgs/msg/Float64MultiArray': _float64_multi_array,
}


# Fast paths for what rmw_fastrtps sends (XCDR1 little endian): several times faster than
# the reader above; anything else, or any inconsistency, goes to the reader, which names it.
# The frame strings and (for JointState) the layouts seen are kept: a publisher's frame and
# joint names do not change, so most messages are read by one unpack after a prefix compare.
_HEAD = struct.Struct('<iII')
_LE = b'\x00\x01'
_frame_names: dict[bytes, str] = {}


def _frame_at(data: bytes, end: int) -> str | None:
    raw = data[16:end - 1]
    frame = _frame_names.get(raw)
    if frame is None:
        try:
            frame = raw.decode('utf-8')
        except UnicodeDecodeError:
            return None
        if len(_frame_names) < _CACHE_LIMIT:
            _frame_names[raw] = frame
    return frame


_new = tuple.__new__       # a named tuple made from a tuple at C speed (no __new__ call)


def _fixed_decoder(read, count: int, build):
    """A decoder of a header and then ``count`` doubles; ``build(header, values)``."""
    unpack = struct.Struct(f'<{count}d').unpack_from
    size8 = 8 * count
    head = _HEAD.unpack_from
    frames = _frame_names

    def decode_fast(data: bytes):
        if type(data) is not bytes:
            data = bytes(data)
        n = len(data)
        if data[:2] == _LE and n >= 16:
            sec, nanosec, size = head(data, 4)
            end = 16 + size
            if size and end <= n and data[end - 1] == 0:
                frame = frames.get(data[16:end - 1])
                if frame is None:
                    frame = _frame_at(data, end)
                pos = end + (-(end - HEADER_SIZE) % 8)
                if frame is not None and pos + size8 <= n:
                    return build(_new(Header, (_new(Time, (sec, nanosec)), frame)),
                                 unpack(data, pos))
        return read(data)
    return decode_fast


class _JointLayout:
    """A JointState layout seen before: the bytes from the frame string to the first
    sequence's length, the names, where each sequence's length and values are."""

    __slots__ = ('prefix', 'frame', 'names', 'struct', 'counts')

    def __init__(self, prefix, frame, names, fmt, counts):
        self.prefix, self.frame, self.names = prefix, frame, names
        self.struct, self.counts = struct.Struct(fmt), counts


_joint_layouts: dict[int, _JointLayout] = {}     # by payload size


def _fast_joint_state(data: bytes, slow):
    if type(data) is not bytes:
        data = bytes(data)
    n = len(data)
    layout = _joint_layouts.get(n)
    if layout is not None and data[:2] == _LE and data.startswith(layout.prefix, 12):
        values = layout.struct.unpack_from(data, 12 + len(layout.prefix))
        p, v, e = layout.counts
        if values[0] == p and values[1 + p] == v and values[2 + p + v] == e:
            return _new(JointState, (
                _new(Header, (_new(Time, _TIME.unpack_from(data, 4)), layout.frame)),
                layout.names, values[1:1 + p], values[2 + p:2 + p + v], values[3 + p + v:]))
    if data[:2] != _LE or n < 16:
        return slow(data)
    try:
        sec, nanosec, size = _HEAD.unpack_from(data, 4)
        pos = 16 + size
        if size == 0 or pos > n or data[pos - 1] != 0:
            raise WireError
        frame = data[16:pos - 1].decode('utf-8')
        pos += -pos % 4                     # offsets from 0 here: the header is 4 bytes
        count, = _U32.unpack_from(data, pos)
        pos += 4
        names = []
        for _ in range(count):
            pos += -pos % 4
            length, = _U32.unpack_from(data, pos)
            end = pos + 4 + length
            if length == 0 or end > n or data[end - 1] != 0:
                raise WireError
            names.append(data[pos + 4:end - 1].decode('utf-8'))
            pos = end
        names_end = pos
        sequences, fmt, counts = [], ['<'], []
        for _ in range(3):
            pad = -pos % 4
            pos += pad
            length, = _U32.unpack_from(data, pos)
            pos += 4
            fmt.append(f'{pad}xI')
            if length:
                pad8 = -(pos - HEADER_SIZE) % 8
                pos += pad8
                sequences.append(struct.unpack_from(f'<{length}d', data, pos))
                fmt.append(f'{pad8}x{length}d')
                pos += 8 * length
            else:
                sequences.append(())
            counts.append(length)
    except (struct.error, WireError, UnicodeDecodeError):
        return slow(data)                       # names the defect
    view = JointState(Header(Time(sec, nanosec), frame), tuple(names), *sequences)
    if pos == n and len(_joint_layouts) < _CACHE_LIMIT:
        # the struct reads from the end of the names (the first pad included); the prefix
        # is everything between the stamp and there
        _joint_layouts[n] = _JointLayout(bytes(data[12:names_end]), frame, view.name,
                                         ''.join(fmt), tuple(counts))
    return view


def _slow(name: str):
    """The reader of a type, its errors naming the type."""
    read = DECODERS[name]

    def decode_slow(data: bytes):
        try:
            return read(_Reader(data))
        except WireError as exc:
            raise WireError(f'{name}: {exc}') from None
    return decode_slow


def _fast_clock(slow):
    unpack = _TIME.unpack_from

    def decode_fast(data: bytes):
        if data[:2] == _LE and len(data) >= 12:
            return _new(Clock, (_new(Time, unpack(data, 4)),))
        return slow(data)
    return decode_fast


def _fast_joint_state_of(slow):
    def decode_fast(data: bytes):
        return _fast_joint_state(data, slow)
    return decode_fast


_FAST = {
    'rosgraph_msgs/msg/Clock': _fast_clock,
    'sensor_msgs/msg/JointState': _fast_joint_state_of,
    'geometry_msgs/msg/Vector3Stamped': lambda slow: _fixed_decoder(
        slow, 3, lambda header, v: _new(Vector3Stamped, (header, _new(Vector3, v)))),
    'geometry_msgs/msg/QuaternionStamped': lambda slow: _fixed_decoder(
        slow, 4, lambda header, v: _new(QuaternionStamped, (header, _new(Quaternion, v)))),
    'sensor_msgs/msg/Imu': lambda slow: _fixed_decoder(
        slow, 37, lambda header, v: _new(Imu, (header, _new(Quaternion, v[0:4]), v[4:13],
                                               _new(Vector3, v[13:16]), v[16:25],
                                               _new(Vector3, v[25:28]), v[28:37]))),
}


def type_name(msg_type) -> str:
    """'package/msg/Name' of an rclpy message class (a name given as such is returned)."""
    if isinstance(msg_type, str):
        return msg_type
    package = msg_type.__module__.split('.')[0]
    return f'{package}/msg/{msg_type.__name__}'


@functools.cache
def decoder(msg_type):
    """The decoder of a message type, an rclpy message class or its name
    ('geometry_msgs/msg/Vector3Stamped'): ``data -> view``; KeyError if there is none."""
    name = type_name(msg_type)
    slow = _slow(name)
    fast = _FAST.get(name)
    return slow if fast is None else fast(slow)


# -- reading views (and rclpy messages, which have the same field names) ----------------------
def leading_stamp(data: bytes) -> int:
    """The stamp [ns] that leads the CDR (XCDR1 little endian, what rmw_fastrtps sends) of a
    message whose first field is a header or a builtin_interfaces/Time (rosgraph_msgs/Clock)."""
    sec, nanosec = _TIME.unpack_from(data, 4)
    return sec * NS_PER_S + nanosec


def time_ns(stamp) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time (a view or a message)."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def stamp_ns(header) -> int:
    """Integer nanoseconds of a header's stamp."""
    return header.stamp.sec * NS_PER_S + header.stamp.nanosec


def joint_values(msg, field: str, names: Sequence[str]) -> tuple[float, ...]:
    """Values of a JointState's ``field`` ('position', 'velocity', 'effort') ordered as
    ``names``.

    Raises:
        ValueError: naming the joints that are missing or the field's length mismatch.
    """
    values = getattr(msg, field)
    joints = msg.name
    if len(values) != len(joints):
        raise ValueError(f'{field} has {len(values)} values for {len(joints)} joint names')
    if tuple(joints) == tuple(names):            # the usual case: already in that order
        return tuple(map(float, values))
    by_name = dict(zip(joints, values))
    missing = [name for name in names if name not in by_name]
    if missing:
        raise ValueError(f'joints {missing} missing (got {list(joints)})')
    return tuple(float(by_name[name]) for name in names)


def decode(msg_type, data: bytes):
    """``data`` (CDR) as a read-only view of ``msg_type`` (an rclpy message class or its
    name)."""
    return decoder(msg_type)(data)
