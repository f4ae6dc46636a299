"""Canonical CDR bytes of an rclpy message: ``rclpy.serialization.serialize_message`` with
its alignment padding zeroed.

``serialize_message`` grows its buffer without clearing it, so the padding bytes that CDR
puts before an aligned primitive (after a string, say) hold whatever was in memory: the values
are right, the bytes differ from run to run. A DDS publish writes zeros there. Recorded bags
must be the same bit for bit, so a message serialised in-process (the in-process bus's raw
readers, i.e. a composed recorder) has its padding zeroed by walking the message's fields in
CDR order (XCDR1, as rmw_fastrtps writes: a 4-byte encapsulation header, then every primitive
aligned to its size, at most 8, from the end of the header; strings and sequences a uint32
length first).
"""

from __future__ import annotations

from rosidl_parser.definition import (AbstractNestedType, AbstractSequence, AbstractString,
                                      AbstractWString, Array, BasicType, NamespacedType)

HEADER = 4
SIZES = {'boolean': 1, 'octet': 1, 'char': 1, 'uint8': 1, 'int8': 1, 'int16': 2, 'uint16': 2,
         'wchar': 2, 'int32': 4, 'uint32': 4, 'float': 4, 'int64': 8, 'uint64': 8,
         'double': 8, 'long double': 8}


def canonical(msg, data: bytes) -> bytes:
    """``data`` (the CDR of ``msg``) as a DDS publish writes it: every alignment padding byte
    zero, cut after the last field (``serialize_message`` may leave up to 8 bytes more, e.g.
    after an empty sequence of doubles). Checked byte for byte against the DDS payloads of
    every contract topic but /diagnostics (wall-clock content, left out) of a recorded run
    (tests/test_local_bus.py); the one difference seen: Fast DDS once gave a large
    /diagnostics message one trailing zero byte more."""
    buf = bytearray(data)
    end = _message(msg, buf, HEADER)
    if end > len(buf):
        raise ValueError(f'{type(msg).__name__}: CDR of {len(buf)} bytes is shorter than its '
                         f'fields ({end} bytes)')
    del buf[end:]
    return bytes(buf)


def _align(buf: bytearray, pos: int, size: int) -> int:
    pad = -(pos - HEADER) % size
    if pad:
        buf[pos:pos + pad] = bytes(pad)
    return pos + pad


def _message(msg, buf: bytearray, pos: int) -> int:
    for slot, kind in zip(msg.__slots__, msg.SLOT_TYPES):
        pos = _field(kind, getattr(msg, slot), buf, pos)
    return pos


def _field(kind, value, buf: bytearray, pos: int) -> int:
    if isinstance(kind, BasicType):
        size = SIZES[kind.typename]
        return _align(buf, pos, size) + size
    if isinstance(kind, AbstractWString):
        raise ValueError('wstring fields are not supported')
    if isinstance(kind, AbstractString):
        return _align(buf, pos, 4) + 4 + len(value.encode('utf-8')) + 1
    if isinstance(kind, NamespacedType):
        return _message(value, buf, pos)
    if isinstance(kind, AbstractNestedType):
        if isinstance(kind, AbstractSequence):
            pos = _align(buf, pos, 4) + 4
        elif not isinstance(kind, Array):
            raise ValueError(f'unsupported field type {kind!r}')
        element = kind.value_type
        if isinstance(element, BasicType):
            size = SIZES[element.typename]
            count = len(value)
            return (_align(buf, pos, size) if count else pos) + size * count
        for item in value:
            pos = _field(element, item, buf, pos)
        return pos
    raise ValueError(f'unsupported field type {kind!r}')
