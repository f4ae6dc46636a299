"""Is this bag intact? The one check every bag reader makes before it reads (docs/BAGS.md).

:func:`check_bag` takes what the bag tools accept, a rosbag2 bag folder (with
``metadata.yaml``) or one ``.mcap`` or ``.db3`` file alone, and gives a :class:`CheckedBag`
(its topics, types and counts as the file holds them) or raises :class:`BagError` with one
line: what is wrong, where, and whether ``apcs-bag-salvage`` can help. It checks:

- the path: it exists; a folder holds ``metadata.yaml`` (a folder with an .mcap file but
  without it is named as such, with the way out); every file is a regular file;
- ``metadata.yaml``: YAML (read by :mod:`apcs_common.yamlfile`, with its limits), rosbag2's
  keys with their types, version 1-9, storage ``mcap`` or ``sqlite3``, no compression, every
  listed file present;
- an MCAP file (https://mcap.dev/spec): the magic at both ends, the header (profile
  ``ros2``), every record within the file, every chunk (its sizes, its CRC when it has one,
  its records, its time range against its messages) and the message index after it, the data
  section's CRC, the footer, the summary's CRC, and the summary (schemas, channels, chunk
  indexes, statistics) against the data; the bags of :class:`apcs_bags.bag.BagWriter` carry
  every CRC (:func:`seal_mcap`);
- an SQLite file: its header, ``PRAGMA integrity_check``, the ``topics`` and ``messages``
  tables, every message's topic (SQLite has no checksum of its data: a flipped bit inside a
  message's bytes is not found);
- ``metadata.yaml`` against the files: every topic in both, with the same type,
  serialization format and offered QoS (rosbags skips the messages of a topic whose type or
  QoS differ, without a word), the message counts per topic, per file and in all, the start
  time and the duration.

No ROS, no rosbags reader: the file is parsed here, independently of the reader that follows.
"""

from __future__ import annotations

import mmap
import sqlite3
import stat
import struct
import sys
import zlib
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple
from urllib.parse import quote

import yaml

from apcs_common.yamlfile import describe, loads, read_mapping

from .errors import BagError

MAGIC = b'\x89MCAP0\r\n'
SQLITE_MAGIC = b'SQLite format 3\x00'
(HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX, CHUNK_INDEX, ATTACHMENT,
 ATTACHMENT_INDEX, STATISTICS, METADATA, METADATA_INDEX, SUMMARY_OFFSET, DATA_END) = range(1, 16)
RECORD_NAMES = {HEADER: 'header', FOOTER: 'footer', SCHEMA: 'schema', CHANNEL: 'channel',
                MESSAGE: 'message', CHUNK: 'chunk', MESSAGE_INDEX: 'message index',
                CHUNK_INDEX: 'chunk index', ATTACHMENT: 'attachment',
                ATTACHMENT_INDEX: 'attachment index', STATISTICS: 'statistics',
                METADATA: 'metadata', METADATA_INDEX: 'metadata index',
                SUMMARY_OFFSET: 'summary offset', DATA_END: 'data end'}
FOOTER_SIZE = 1 + 8 + 8 + 8 + 4          # opcode, length, summary start, offset start, CRC
MAX_VERSION = 9
MAX_CHUNK_BYTES = 2**30               # records of one chunk, uncompressed [bytes]
SALVAGE = 'apcs-bag-salvage {bag} NEW_BAG'


class Damage(Exception):
    """A fault found in a storage file: ``text`` says what and where; ``salvage`` what
    apcs-bag-salvage recovers from it (None: it cannot help)."""

    def __init__(self, text: str, salvage: str | None = None):
        super().__init__(text)
        self.text, self.salvage = text, salvage


class Cut(Damage):
    """A record that runs past the end of its file or chunk (cut short, or its length
    damaged)."""


class Topic(NamedTuple):
    name: str
    msgtype: str
    count: int


@dataclass(frozen=True)
class CheckedBag:
    """A bag that passed :func:`check_bag`: what its files hold."""

    path: Path                              # as given: the folder, or the storage file
    storage: str                            # 'mcap' or 'sqlite3'
    files: tuple[Path, ...]
    topics: dict[str, Topic] = field(default_factory=dict)
    message_count: int = 0
    start_ns: int | None = None             # earliest message [ns], None if no message
    end_ns: int | None = None               # latest message [ns]


class Channel(NamedTuple):
    id: int
    topic: str
    msgtype: str                            # its schema's name ('' if schemaless)
    encoding: str
    qos: str                                # the offered_qos_profiles text ('' if none)
    digest: str = ''


class Contents(NamedTuple):
    """What one storage file holds."""

    channels: dict[int, Channel]
    counts: dict[int, int]                  # channel id -> messages
    start_ns: int | None
    end_ns: int | None


class Chunk(NamedTuple):
    number: int                             # 1, 2, ... in file order
    offset: int                             # of its record
    length: int                             # of its record, 9-byte prefix included
    start_ns: int
    end_ns: int
    uncompressed_size: int
    crc: int
    compression: str
    compressed_size: int
    records: bytes                          # uncompressed, CRC verified


def seconds(t_ns: int) -> str:
    return f'{t_ns * 1e-9:.3f}'


def chunk_name(chunk_number: int, start_ns: int, end_ns: int) -> str:
    return f'chunk {chunk_number} (t {seconds(start_ns)}-{seconds(end_ns)} s)'


# -- MCAP ----------------------------------------------------------------------------------

def mcap_string(data, offset: int, end: int) -> tuple[str, int]:
    """An MCAP string (uint32 length, UTF-8) at ``offset``, ending before ``end``; and the
    offset after it."""
    if offset + 4 > end:
        raise struct.error('string length past the record')
    (size,) = struct.unpack_from('<I', data, offset)
    if offset + 4 + size > end:
        raise struct.error(f'string of {size} bytes past the record')
    return bytes(data[offset + 4:offset + 4 + size]).decode('utf-8'), offset + 4 + size


def _bytes(data, offset: int, end: int) -> tuple[bytes, int]:
    (size,) = struct.unpack_from('<I', data, offset)
    if offset + 4 + size > end:
        raise struct.error(f'byte array of {size} bytes past the record')
    return bytes(data[offset + 4:offset + 4 + size]), offset + 4 + size


def records(data, offset: int, end: int, where: str = ''):
    """(opcode, offset, content start, content end) of each record of ``data[offset:end]``.

    Raises:
        Cut: a record that runs past ``end`` (``salvage`` left to the caller).
    """
    while offset < end:
        if end - offset < 9:
            raise Cut(f'{where}{end - offset} bytes at byte {offset} are too few for a '
                         'record (cut short?)')
        opcode = data[offset]
        (length,) = struct.unpack_from('<Q', data, offset + 1)
        stop = offset + 9 + length
        if stop > end:
            name = RECORD_NAMES.get(opcode, f'opcode 0x{opcode:02x}')
            raise Cut(f'{where}the {name} record at byte {offset} says {length} bytes, '
                         f'{end - offset - 9} are left (cut short, or its length damaged)')
        yield opcode, offset, offset + 9, stop
        offset = stop


def parse_chunk(data, number: int, offset: int, start: int, end: int) -> Chunk:
    """The chunk record whose content is ``data[start:end]``, decompressed and its CRC
    checked.

    Raises:
        Damage: a size field that does not fit, an unknown compression, a CRC mismatch.
    """
    if end - start < 8 + 8 + 8 + 4 + 4 + 8:
        raise Damage(f'chunk {number} at byte {offset}: {end - start} bytes, too short for a '
                     'chunk header')
    start_ns, end_ns, uncompressed_size, crc = struct.unpack_from('<QQQI', data, start)
    name = chunk_name(number, start_ns, end_ns)
    try:
        compression, at = mcap_string(data, start + 28, end)
        (compressed_size,) = struct.unpack_from('<Q', data, at)
    except (struct.error, UnicodeDecodeError) as exc:
        raise Damage(f'{name}: its header is damaged ({exc})') from None
    at += 8
    if at + compressed_size != end:
        raise Damage(f'{name}: its header says {compressed_size} bytes of records, the record '
                     f'holds {end - at}')
    payload = bytes(data[at:end])
    if compression == '':
        raw = payload
    else:
        raw = _decompress(payload, compression, uncompressed_size, name)
    if len(raw) != uncompressed_size:
        raise Damage(f'{name}: its header says {uncompressed_size} bytes of records, it holds '
                     f'{len(raw)}')
    if crc:
        computed = zlib.crc32(raw)
        if computed != crc:
            raise Damage(f'{name}: CRC mismatch (stored 0x{crc:08x}, computed 0x{computed:08x})')
    return Chunk(number, offset, end - offset, start_ns, end_ns, uncompressed_size, crc,
                 compression, compressed_size, raw)


def _decompress(payload: bytes, compression: str, size: int, name: str) -> bytes:
    """The chunk compressions rosbags reads (lz4, zstd), with the libraries it uses; at most
    ``size`` + 1 bytes are made (a damaged or hostile chunk cannot fill the memory)."""
    if size > MAX_CHUNK_BYTES:
        raise Damage(f'{name}: its header says {size} bytes of records, more than '
                     f'{MAX_CHUNK_BYTES} (damaged)')
    if compression == 'lz4':
        import lz4.frame
        try:
            return lz4.frame.LZ4FrameDecompressor().decompress(payload, max_length=size + 1)
        except RuntimeError as exc:
            raise Damage(f'{name}: its lz4 data does not decompress ({exc})') from None
    if compression == 'zstd':
        if sys.version_info >= (3, 14):
            from compression import zstd
        else:
            from backports import zstd
        try:
            return zstd.ZstdDecompressor().decompress(payload, max_length=size + 1)
        except zstd.ZstdError as exc:
            raise Damage(f'{name}: its zstd data does not decompress ({exc})') from None
    raise Damage(f'{name}: unknown compression {compression!r} (expected none, lz4 or zstd)')


@dataclass
class _ChunkSeen:
    """A chunk of the data section as read: its messages' (log time, offset) and counts per
    channel, and the offsets of the message index records after it."""

    chunk: Chunk
    index: dict[int, list[tuple[int, int]]]
    counts: dict[int, int]
    index_offsets: dict[int, int] = field(default_factory=dict)


OTHER_CHUNKS = 'writes a new bag of the other chunks (this one\'s messages are lost)'


class _Mcap:
    """The parse of one MCAP file (``data``: its bytes, or a map of them)."""

    def __init__(self, data, size: int):
        self.data, self.size = data, size
        self.schemas: dict[int, tuple[str, str, bytes]] = {}
        self.channels: dict[int, Channel] = {}
        self.counts: Counter = Counter()
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        self.chunks: list[_ChunkSeen] = []

    # what salvage says for a fault in the data section
    def _recovers(self) -> str | None:
        count = len(self.chunks)
        if not count:
            return None
        last = self.chunks[-1].chunk
        return (f'recovers the {count} complete chunk{"s" if count > 1 else ""} before it '
                f'(t up to {seconds(last.end_ns)} s)')

    def parse(self) -> None:
        data, size = self.data, self.size
        if size == 0:
            raise Damage('the file is empty (0 bytes)')
        if size < len(MAGIC) or bytes(data[:8]) != MAGIC:
            raise Damage(f'not an MCAP file (it starts with {bytes(data[:8])!r}, expected '
                         f'{MAGIC!r})')
        if size == len(MAGIC):
            raise Damage('the file holds only the MCAP magic (8 bytes): no record was written, '
                         'nothing to recover')
        offset = self._header()
        offset = self._data_section(offset)
        self._summary(offset)

    def _header(self) -> int:
        data, size = self.data, self.size
        try:
            opcode, _, start, end = next(records(data, 8, size))
        except Damage as damage:
            raise Damage(f'its header is cut short or damaged: {damage.text}') from None
        if opcode != HEADER:
            raise Damage(f'the first record is opcode 0x{opcode:02x}, expected the header '
                         '(0x01)')
        try:
            profile, _ = mcap_string(data, start, end)
        except (struct.error, UnicodeDecodeError) as exc:
            raise Damage(f'its header is damaged ({exc})') from None
        if profile != 'ros2':
            raise Damage(f'its profile is {profile!r}, expected \'ros2\' (a rosbag2 MCAP file)')
        return end

    def _data_section(self, offset: int) -> int:
        """Every record up to the data end; returns where the summary starts."""
        data, size = self.data, self.size
        chunk_number = 0
        try:
            for opcode, at, start, end in records(data, offset, size):
                if opcode == CHUNK:
                    chunk_number += 1
                    try:
                        chunk = parse_chunk(data, chunk_number, at, start, end)
                    except Damage as damage:
                        raise Damage(damage.text, OTHER_CHUNKS) from None
                    self._chunk(chunk)
                elif opcode == MESSAGE_INDEX:
                    self._message_index(at, start, end)
                elif opcode in (SCHEMA, CHANNEL, MESSAGE):
                    self._record(opcode, data, at, start, end, None, None)
                elif opcode == DATA_END:
                    (crc,) = struct.unpack_from('<I', data, start)
                    if crc:
                        computed = zlib.crc32(data[:at])
                        if computed != crc:
                            raise Damage(f'the data section (bytes 0-{at}) fails its CRC '
                                         f'(stored 0x{crc:08x}, computed 0x{computed:08x}) while '
                                         'every chunk passes its own: a message index or a '
                                         'record between chunks is damaged',
                                         'writes a new bag from its chunks')
                    return end
                elif opcode == FOOTER:
                    raise Damage(f'a footer at byte {at} without the data end before it',
                                 'writes a new bag from its chunks')
                elif opcode == HEADER:
                    raise Damage(f'a second header at byte {at}', self._recovers())
        except Cut as cut:
            raise Damage(cut.text, self._recovers()) from None
        raise Damage(f'the file ends after {len(self.chunks)} chunks without its data end, '
                     'summary and footer (cut short: a recorder killed before it closed the '
                     'bag, or one still writing it?)', self._recovers())

    def _record(self, opcode: int, data, at: int, start: int, end: int,
                chunk: Chunk | None, index: dict | None) -> None:
        where = (chunk_name(chunk.number, chunk.start_ns, chunk.end_ns) if chunk
                 else f'byte {at}')
        try:
            if opcode == MESSAGE:
                if end - start < 22:
                    raise Damage(f'{where}: a message record of {end - start} bytes (at least 22)')
                channel_id, _, log_time, _ = struct.unpack_from('<HIQQ', data, start)
                if channel_id not in self.channels:
                    raise Damage(f'{where}: a message on channel {channel_id}, which no channel '
                                 'record defines before it')
                self.counts[channel_id] += 1
                self.start_ns = log_time if self.start_ns is None else min(self.start_ns, log_time)
                self.end_ns = log_time if self.end_ns is None else max(self.end_ns, log_time)
                if index is not None:
                    index[channel_id].append((log_time, at))
            elif opcode == SCHEMA:
                (schema_id,) = struct.unpack_from('<H', data, start)
                name, at2 = mcap_string(data, start + 2, end)
                encoding, at2 = mcap_string(data, at2, end)
                body, _ = _bytes(data, at2, end)
                self._define(self.schemas, schema_id, (name, encoding, body), 'schema', where)
            elif opcode == CHANNEL:
                self._define(self.channels, *self._channel(data, start, end), 'channel', where)
        except (struct.error, UnicodeDecodeError) as exc:
            raise Damage(f'{where}: a damaged {RECORD_NAMES[opcode]} record at byte {at} '
                         f'({exc})') from None

    def _channel(self, data, start: int, end: int) -> tuple[int, Channel]:
        channel_id, schema_id = struct.unpack_from('<HH', data, start)
        topic, at = mcap_string(data, start + 4, end)
        encoding, at = mcap_string(data, at, end)
        (map_size,) = struct.unpack_from('<I', data, at)
        at, stop = at + 4, at + 4 + map_size
        if stop > end:
            raise struct.error(f'metadata of {map_size} bytes past the record')
        qos = ''
        while at < stop:
            key, at = mcap_string(data, at, stop)
            value, at = mcap_string(data, at, stop)
            if key == 'offered_qos_profiles':
                qos = value
        if schema_id and schema_id not in self.schemas:
            raise struct.error(f'channel {topic!r} names schema {schema_id}, not defined before')
        msgtype = self.schemas[schema_id][0] if schema_id else ''
        return channel_id, Channel(channel_id, topic, msgtype, encoding, qos)

    @staticmethod
    def _define(table: dict, key: int, value, what: str, where: str) -> None:
        if key in table and table[key] != value:
            raise Damage(f'{where}: {what} {key} defined twice, differently ({table[key][:2]} and '
                         f'{value[:2]})')
        table[key] = value

    def _chunk(self, chunk: Chunk) -> None:
        name = chunk_name(chunk.number, chunk.start_ns, chunk.end_ns)
        index: dict[int, list[tuple[int, int]]] = defaultdict(list)
        before = dict(self.counts)
        first, last = self.start_ns, self.end_ns
        self.start_ns = self.end_ns = None
        raw = chunk.records
        try:
            for opcode, at, start, end in records(raw, 0, len(raw), f'{name}: '):
                if opcode == CHUNK:
                    raise Damage(f'{name}: a chunk inside a chunk')
                self._record(opcode, raw, at, start, end, chunk, index)
        except Damage as damage:
            raise Damage(damage.text, OTHER_CHUNKS) from None
        if self.start_ns is not None and (self.start_ns, self.end_ns) != (chunk.start_ns,
                                                                           chunk.end_ns):
            raise Damage(f'{name}: its header says t {chunk.start_ns}-{chunk.end_ns} ns, its '
                         f'messages are at {self.start_ns}-{self.end_ns} ns',
                         'writes a new bag from its messages')
        counts = {k: v - before.get(k, 0) for k, v in self.counts.items() if v - before.get(k, 0)}
        self.start_ns = _min(first, self.start_ns)
        self.end_ns = _max(last, self.end_ns)
        self.chunks.append(_ChunkSeen(chunk, dict(index), counts))

    def _message_index(self, at: int, start: int, end: int) -> None:
        data = self.data
        if not self.chunks:
            raise Damage(f'a message index at byte {at} before any chunk',
                         'writes a new bag from its chunks')
        seen = self.chunks[-1]
        chunk, index = seen.chunk, seen.index
        name = chunk_name(chunk.number, chunk.start_ns, chunk.end_ns)
        try:
            channel_id, length = struct.unpack_from('<HI', data, start)
        except struct.error:
            raise Damage(f'{name}: a damaged message index at byte {at}', 'writes a new bag from '
                         'its chunks') from None
        if start + 6 + length != end or length % 16:
            raise Damage(f'{name}: its message index at byte {at} holds {length} bytes of '
                         f'entries in a record of {end - start}', 'writes a new bag from its '
                         'chunks')
        entries = sorted(struct.iter_unpack('<QQ', data[start + 6:end]))
        held = sorted(index.get(channel_id, []))
        if entries != held:
            if len(entries) != len(held):
                wrong = f'lists {len(entries)} messages, the chunk holds {len(held)}'
            else:
                k = next(k for k, (a, b) in enumerate(zip(entries, held)) if a != b)
                wrong = (f'entry {k + 1} says t {seconds(entries[k][0])} s at byte '
                         f'{entries[k][1]}, the chunk\'s message is at t {seconds(held[k][0])} s, '
                         f'byte {held[k][1]}')
            raise Damage(f'{name}: its message index of channel {channel_id} {wrong}',
                         'writes a new bag from its chunks')
        seen.index_offsets[channel_id] = at

    def _summary(self, summary_start: int) -> None:
        data, size = self.data, self.size
        salvage = 'writes a new bag from its data, which is intact'
        if size - summary_start < FOOTER_SIZE + len(MAGIC) or \
                bytes(data[size - 8:]) != MAGIC:
            raise Damage('its end is damaged or cut short: no footer and closing magic after '
                         f'the data end at byte {summary_start}', salvage)
        footer = size - 8 - FOOTER_SIZE
        if data[footer] != FOOTER or struct.unpack_from('<Q', data, footer + 1)[0] != 20:
            raise Damage(f'its footer at byte {footer} is damaged', salvage)
        start, offset_start, crc = struct.unpack_from('<QQI', data, footer + 9)
        if start not in (0, summary_start):
            raise Damage(f'its footer says the summary starts at byte {start}, it starts at '
                         f'{summary_start}', salvage)
        if crc:
            computed = zlib.crc32(data[summary_start:footer + 9 + 16])
            if computed != crc:
                raise Damage(f'its summary (bytes {summary_start}-{footer}) fails its CRC (stored '
                             f'0x{crc:08x}, computed 0x{computed:08x})', salvage)
        if not start:
            if footer != summary_start:
                raise Damage(f'{footer - summary_start} bytes between the data end and the '
                             'footer, which says there is no summary', salvage)
            return
        groups: dict[int, list[tuple[int, int]]] = defaultdict(list)
        chunk_indexes, statistics, seen = [], None, []
        try:
            for opcode, at, rstart, rend in records(data, summary_start, footer, 'its summary: '):
                seen.append((opcode, at, rend))
                groups[opcode].append((at, rend))
                if opcode == SCHEMA or opcode == CHANNEL:
                    before = (dict(self.schemas), dict(self.channels))
                    self._record(opcode, data, at, rstart, rend, None, None)
                    if (dict(self.schemas), dict(self.channels)) != before:
                        raise Damage(f'its summary defines a {RECORD_NAMES[opcode]} the data does '
                                     'not', salvage)
                elif opcode == CHUNK_INDEX:
                    chunk_indexes.append(self._chunk_index(data, rstart, rend))
                elif opcode == STATISTICS:
                    statistics = struct.unpack_from('<QHIIIIQQ', data, rstart)
                    (length,) = struct.unpack_from('<I', data, rstart + 42)
                    statistics = statistics + (dict(struct.iter_unpack(
                        '<HQ', data[rstart + 46:rstart + 46 + length])),)
                elif opcode == SUMMARY_OFFSET:
                    group, group_start, group_length = struct.unpack_from('<BQQ', data, rstart)
                    self._group(group, group_start, group_length, summary_start, salvage)
        except struct.error as exc:
            raise Damage(f'its summary is damaged ({exc})', salvage) from None
        except Damage as damage:
            raise Damage(damage.text, damage.salvage or salvage) from None
        if offset_start and not any(op == SUMMARY_OFFSET and at == offset_start
                                    for op, at, _ in seen):
            raise Damage(f'its footer says the summary offsets start at byte {offset_start}, '
                         'no summary offset record is there', salvage)
        self._compare_index(chunk_indexes, salvage)
        if statistics is not None:
            self._compare_statistics(statistics, salvage)

    def _group(self, group: int, start: int, length: int, summary_start: int,
               salvage: str) -> None:
        name = RECORD_NAMES.get(group, f'opcode 0x{group:02x}')
        if start < summary_start or start + length > self.size:
            raise Damage(f'its summary offset of the {name} records points outside the summary',
                         salvage)
        for opcode, at, _, _ in records(self.data, start, start + length, 'its summary: '):
            if opcode != group:
                raise Damage(f'its summary offset of the {name} records covers a '
                             f'{RECORD_NAMES.get(opcode, hex(opcode))} record at byte {at}',
                             salvage)

    @staticmethod
    def _chunk_index(data, start: int, end: int) -> tuple:
        start_ns, end_ns, offset, length = struct.unpack_from('<QQQQ', data, start)
        (size,) = struct.unpack_from('<I', data, start + 32)
        at = start + 36 + size
        if at > end:
            raise struct.error('chunk index offsets past the record')
        offsets = dict(struct.iter_unpack('<HQ', data[start + 36:at]))
        (index_length,) = struct.unpack_from('<Q', data, at)
        compression, at = mcap_string(data, at + 8, end)
        compressed, uncompressed = struct.unpack_from('<QQ', data, at)
        return start_ns, end_ns, offset, length, offsets, index_length, compression, \
            compressed, uncompressed

    def _compare_index(self, indexes: list[tuple], salvage: str) -> None:
        if not indexes:
            return                                # a summary without chunk indexes: a scan
        if len(indexes) != len(self.chunks):
            raise Damage(f'its summary indexes {len(indexes)} chunks, the data holds '
                         f'{len(self.chunks)}', salvage)
        for seen, index in zip(self.chunks, indexes):
            chunk, counts, offsets = seen.chunk, seen.counts, seen.index_offsets
            end = chunk.offset + chunk.length
            index_length = (max(offsets.values()) - end + self._record_size(max(offsets.values()))
                            if offsets else 0)
            expected = (chunk.start_ns, chunk.end_ns, chunk.offset, chunk.length, offsets,
                        index_length, chunk.compression, chunk.compressed_size,
                        chunk.uncompressed_size)
            if index != expected:
                fields = ('start time', 'end time', 'offset', 'length', 'message index offsets',
                          'message index length', 'compression', 'compressed size',
                          'uncompressed size')
                wrong = next(f for f, a, b in zip(fields, index, expected) if a != b)
                name = chunk_name(chunk.number, chunk.start_ns, chunk.end_ns)
                raise Damage(f'its summary\'s index of {name} has a wrong {wrong} '
                             f'({_short(index[fields.index(wrong)])}, the chunk: '
                             f'{_short(expected[fields.index(wrong)])})', salvage)
            # rosbags reads a chunk only for the channels its index counts
            # (the gaps between message index offsets): they must be the chunk's
            derived = _rosbags_counts(index)
            if derived != counts:
                name = chunk_name(chunk.number, chunk.start_ns, chunk.end_ns)
                raise Damage(f'its summary\'s index of {name} counts {derived} messages per '
                             f'channel, the chunk holds {counts}', salvage)

    def _record_size(self, at: int) -> int:
        return 9 + struct.unpack_from('<Q', self.data, at + 1)[0]

    def _compare_statistics(self, statistics: tuple, salvage: str) -> None:
        (messages, schemas, channels, _, _, chunks, start_ns, end_ns, counts) = statistics
        total = sum(self.counts.values())
        facts = [('message count', messages, total),
                 ('schema count', schemas, len(self.schemas)),
                 ('channel count', channels, len(self.channels)),
                 ('chunk count', chunks, len(self.chunks))]
        if total:
            facts += [('start time', start_ns, self.start_ns), ('end time', end_ns, self.end_ns)]
        facts.append(('message counts per channel', {k: v for k, v in counts.items() if v},
                      dict(self.counts)))
        for what, stored, actual in facts:
            if stored != actual:
                raise Damage(f'its summary statistics say {what} {stored}, the data holds '
                             f'{actual}', salvage)


def _rosbags_counts(index: tuple) -> dict[int, int]:
    """Messages per channel of a chunk as rosbags derives them from its chunk index (the
    lengths of its message index records; ``storage_mcap.McapReader.read_index``)."""
    _, _, offset, length, offsets, index_length, *_ = index
    ordered = sorted((v, k) for k, v in offsets.items())
    bounds = [v for v, _ in ordered] + [offset + length + index_length]
    return {channel: (bounds[i + 1] - at - 15) // 16
            for i, (at, channel) in enumerate(ordered) if bounds[i + 1] - at - 15}


def _short(value) -> str:
    text = repr(value)
    return text if len(text) < 80 else text[:77] + '...'


def _min(a, b):
    return b if a is None else a if b is None else min(a, b)


def _max(a, b):
    return b if a is None else a if b is None else max(a, b)


def check_mcap(path: Path) -> Contents:
    """The channels and counts of an MCAP file, every structure and CRC checked.

    Raises:
        Damage: what is wrong and what salvage recovers.
        OSError: the file cannot be read.
    """
    with open(path, 'rb') as stream:
        size = stream.seek(0, 2)
        if size == 0:
            raise Damage('the file is empty (0 bytes)')
        with mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ) as mapped:
            view = memoryview(mapped)
            parse = _Mcap(view, size)
            try:
                parse.parse()
            finally:
                parse.data = None
                view.release()
    return Contents(parse.channels, dict(parse.counts), parse.start_ns, parse.end_ns)


def seal_mcap(path: Path) -> None:
    """Write, in place, the CRCs rosbags' MCAP writer leaves at zero (none available): of
    every chunk (of its records uncompressed, as the spec says: a compressed chunk is
    decompressed for it), of the data section and of the summary. The file's size and
    every other byte stay; any prefix of this work leaves a valid file (zero: no CRC).

    Raises:
        BagError: the file is not the MCAP file rosbags writes (it is left as it is, or with
            some of its CRCs written, valid either way).
    """
    try:
        _seal(path)
    except (Cut, Damage, struct.error, UnicodeDecodeError, ValueError) as exc:
        raise BagError(f'{path}: cannot write its CRCs ({exc}); the bag is as rosbags wrote it') \
            from None


def _seal(path: Path) -> None:
    with open(path, 'r+b') as stream:
        size = stream.seek(0, 2)
        with mmap.mmap(stream.fileno(), 0) as data:
            offset = 8
            summary = None
            for opcode, at, start, end in records(data, offset, size):
                if opcode == CHUNK:
                    (crc,) = struct.unpack_from('<I', data, start + 24)
                    compression, at2 = mcap_string(data, start + 28, end)
                    if not crc and not compression:
                        struct.pack_into('<I', data, start + 24,
                                         zlib.crc32(memoryview(data)[at2 + 8:end]))
                    elif not crc:            # the CRC is of the uncompressed records
                        (length,) = struct.unpack_from('<Q', data, start + 16)
                        raw = _decompress(data[at2 + 8:end], compression, length, 'a chunk')
                        struct.pack_into('<I', data, start + 24, zlib.crc32(raw))
                elif opcode == DATA_END:
                    struct.pack_into('<I', data, start, zlib.crc32(memoryview(data)[:at]))
                    summary = end
                    break
            footer = size - 8 - FOOTER_SIZE
            if summary is not None and data[footer] == FOOTER:
                start, _ = struct.unpack_from('<QQ', data, footer + 9)
                if start:
                    struct.pack_into('<I', data, footer + 25,
                                     zlib.crc32(memoryview(data)[start:footer + 25]))
            data.flush()


# -- SQLite --------------------------------------------------------------------------------

def check_sqlite(path: Path) -> Contents:
    """The topics and counts of a rosbag2 SQLite file, ``PRAGMA integrity_check`` passed.

    Raises:
        Damage: what is wrong.
        OSError: the file cannot be read.
    """
    with open(path, 'rb') as stream:
        head = stream.read(len(SQLITE_MAGIC))
    if not head:
        raise Damage('the file is empty (0 bytes)')
    if head != SQLITE_MAGIC:
        raise Damage(f'not an SQLite database (it starts with {head!r}, expected '
                     f'{SQLITE_MAGIC!r})')
    uri = f'file:{quote(str(path.resolve()))}?mode=ro&immutable=1'
    try:
        connection = sqlite3.connect(uri, uri=True)
    except sqlite3.Error as exc:
        raise Damage(f'SQLite cannot open it: {exc}') from None
    try:
        problems = [row[0] for row in connection.execute('PRAGMA integrity_check')]
        if problems != ['ok']:
            raise Damage(f'SQLite\'s integrity check fails ({len(problems)} problem'
                         f'{"s" if len(problems) > 1 else ""}; the first: '
                         f'{" ".join(str(problems[0]).split())})')
        tables = {row[0] for row in connection.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        if not {'topics', 'messages'} <= tables:
            raise Damage(f'no {sorted({"topics", "messages"} - tables)} table: not a rosbag2 '
                         'database')
        columns = {row[1] for row in connection.execute('PRAGMA table_info(topics)')}
        qos = 'offered_qos_profiles' if 'offered_qos_profiles' in columns else "''"
        digest = 'type_description_hash' if 'type_description_hash' in columns else "''"
        channels = {}
        for row in connection.execute(f'SELECT id, name, type, serialization_format, {qos}, '
                                      f'{digest} FROM topics'):
            channels[row[0]] = Channel(*(str(v) if i else v for i, v in enumerate(row)))
        counts, start_ns, end_ns = {}, None, None
        for topic_id, count, first, last in connection.execute(
                'SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages '
                'GROUP BY topic_id'):
            if topic_id not in channels:
                raise Damage(f'{count} messages of topic id {topic_id}, which the topics table '
                             'does not have')
            counts[topic_id] = count
            start_ns, end_ns = _min(start_ns, first), _max(end_ns, last)
    except sqlite3.Error as exc:
        raise Damage(f'SQLite cannot read it: {" ".join(str(exc).split())}') from None
    finally:
        connection.close()
    return Contents(channels, counts, start_ns, end_ns)


# -- the bag -------------------------------------------------------------------------------

def _storage(path: Path, bag: Path, storage: str) -> Contents:
    """Contents of one storage file, its damage as a BagError naming the bag."""
    try:
        info = path.stat()
    except FileNotFoundError:
        raise BagError(f'{path}: no such file (the bag\'s metadata.yaml lists it)') from None
    except OSError as exc:
        raise BagError(f'{path}: cannot read it: {exc.strerror or exc}') from None
    if stat.S_ISDIR(info.st_mode):
        raise BagError(f'{path}: is a directory, expected the bag\'s {storage} file')
    if not stat.S_ISREG(info.st_mode):
        raise BagError(f'{path}: is not a regular file, expected the bag\'s {storage} file')
    try:
        return check_mcap(path) if storage == 'mcap' else check_sqlite(path)
    except Damage as damage:
        raise BagError(damaged(path, bag, damage)) from None
    except OSError as exc:
        raise BagError(f'{path}: cannot read it: {exc.strerror or exc}') from None


def damaged(path: Path, bag: Path, damage: Damage) -> str:
    """The one line of a damaged storage file, with what salvage can do."""
    if path.suffix == '.mcap':
        hint = _salvage_hint(bag, damage)
    else:
        hint = 'apcs-bag-salvage cannot help (it reads MCAP files only)'
    return f'{path}: damaged bag: {damage.text}; {hint}'


def _storage_kind(path: Path) -> str | None:
    return {'.mcap': 'mcap', '.db3': 'sqlite3'}.get(path.suffix)


def check_bag(path: str | Path) -> CheckedBag:
    """The bag at ``path`` (a bag folder, or an .mcap or .db3 file alone), checked whole.

    Raises:
        BagError: one line: what is wrong and whether apcs-bag-salvage can help.
    """
    path = Path(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise BagError(f'{path}: not a bag: no such file or folder (expected a bag folder, or '
                       'an .mcap or .db3 file)') from None
    except OSError as exc:
        raise BagError(f'{path}: cannot read it: {exc.strerror or exc}') from None
    if not stat.S_ISDIR(info.st_mode):
        storage = _storage_kind(path)
        if storage is None:
            raise BagError(f'{path}: not a bag: expected a bag folder (with metadata.yaml), or '
                           'an .mcap or .db3 file')
        contents = _storage(path, path, storage)
        return _checked(path, storage, (path,), [contents])
    metadata = path / 'metadata.yaml'
    if not metadata.exists():
        raise BagError(_without_metadata(path))
    try:
        info = _metadata(metadata)
    except BagError as exc:
        raise BagError(f'{exc}{_intact_mcap(path)}') from None
    storage = info['storage_identifier']
    files = tuple(path / Path(name).name for name in info['relative_file_paths'])
    missing = [file for file in files if not file.exists()]
    unlisted = sorted(p.name for p in path.iterdir() if _storage_kind(p) and p not in files)
    if unlisted and not missing:          # a listed file missing is the error to name first
        verb = 'is' if len(unlisted) == 1 else 'are'
        raise BagError(f'{path}: {", ".join(unlisted)} in the bag folder {verb} not among the '
                       f'files metadata.yaml lists ({", ".join(f.name for f in files)}): '
                       'readers would skip its messages; move it out (a file of another bag?)')
    contents = [_storage(file, path, storage) for file in files]
    checked = _checked(path, storage, files, contents)
    _compare(metadata, info, checked, files, contents)
    return checked


def _without_metadata(path: Path) -> str:
    stores = sorted(p for p in path.iterdir() if _storage_kind(p))
    if not stores:
        return (f'{path}: not a bag: no metadata.yaml and no .mcap or .db3 file in it '
                '(an empty folder?)')
    store = stores[0]
    if store.suffix == '.mcap' and store.is_file():
        try:
            check_mcap(store)
        except Damage as damage:
            return (f'{path}: no metadata.yaml, and {store.name} in it is damaged: '
                    f'{damage.text}; {_salvage_hint(path, damage)}')
        except OSError as exc:
            return f'{path}: no metadata.yaml, and {store} cannot be read: {exc.strerror}'
        return (f'{path}: not a complete bag: no metadata.yaml (its {store.name} is intact: '
                f'give the file\'s path, or {SALVAGE.format(bag=path)} writes a complete bag)')
    return (f'{path}: not a complete bag: no metadata.yaml (give the path of {store.name} '
            'itself)')


def _salvage_hint(bag: Path, damage: Damage) -> str:
    if damage.salvage:
        return f'{SALVAGE.format(bag=bag)} {damage.salvage}'
    return 'apcs-bag-salvage cannot help'


def _intact_mcap(bag: Path) -> str:
    """The salvage hint for a bag folder whose metadata.yaml is unusable: its one .mcap file
    intact ('' otherwise)."""
    stores = sorted(bag.glob('*.mcap'))
    if len(stores) != 1 or not stores[0].is_file():
        return ''
    try:
        check_mcap(stores[0])
    except (Damage, OSError):
        return ''
    return f'; {SALVAGE.format(bag=bag)} writes a complete bag from {stores[0].name} (intact)'


def _metadata(metadata: Path) -> dict:
    """rosbag2_bagfile_information of a metadata.yaml, its keys and their types checked."""
    # rosbag2 (yaml-cpp) writes it without a final newline; a cut is found against the files
    document = read_mapping(metadata, 'bag metadata file', BagError, written_by_program=True)
    info = document.get('rosbag2_bagfile_information')
    where = f'{metadata}: rosbag2_bagfile_information'
    if not isinstance(info, dict):
        raise BagError(f'{metadata}: no rosbag2_bagfile_information mapping (keys: '
                       f'{sorted(map(str, document))}): not a rosbag2 metadata file')

    def need(mapping, key, kind, where):
        if key not in mapping:
            raise BagError(f'{where}: no {key!r}')
        value = mapping[key]
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            raise BagError(f'{where}.{key}: {value!r} is not {_kind(kind)}')
        return value

    version = need(info, 'version', int, where)
    if not 1 <= version <= MAX_VERSION:
        raise BagError(f'{where}.version: {version}; expected 1-{MAX_VERSION} (rosbag2 up to '
                       'Jazzy)')
    storage = need(info, 'storage_identifier', str, where)
    if storage not in ('mcap', 'sqlite3'):
        raise BagError(f'{where}.storage_identifier: {storage!r}; expected mcap or sqlite3')
    paths = need(info, 'relative_file_paths', list, where)
    if not paths or not all(isinstance(p, str) and p for p in paths):
        raise BagError(f'{where}.relative_file_paths: {paths!r}; expected a list of file names')
    doubled = sorted({Path(p).name for p in paths if [Path(q).name for q in paths].count(
        Path(p).name) > 1})
    if doubled:
        raise BagError(f'{where}.relative_file_paths: {doubled} listed twice')
    for name in paths:
        if _storage_kind(Path(name)) not in (storage, None):
            raise BagError(f'{where}.relative_file_paths: {name!r} is not a {storage} file')
    mode = info.get('compression_mode', '') or ''
    if str(mode).lower() not in ('', 'none'):
        raise BagError(f'{where}.compression_mode: {mode!r}; the apcs tools read uncompressed '
                       'bags (what apcs-launch records)')
    need(info, 'message_count', int, where)
    need(need(info, 'duration', dict, where), 'nanoseconds', int, f'{where}.duration')
    need(need(info, 'starting_time', dict, where), 'nanoseconds_since_epoch', int,
         f'{where}.starting_time')
    topics = need(info, 'topics_with_message_count', list, where)
    names = set()
    for k, entry in enumerate(topics):
        at = f'{where}.topics_with_message_count[{k}]'
        if not isinstance(entry, dict):
            raise BagError(f'{at}: {entry!r} is not a mapping')
        meta = need(entry, 'topic_metadata', dict, at)
        need(entry, 'message_count', int, at)
        name = need(meta, 'name', str, f'{at}.topic_metadata')
        need(meta, 'type', str, f'{at}.topic_metadata')
        need(meta, 'serialization_format', str, f'{at}.topic_metadata')
        if name in names:
            raise BagError(f'{at}.topic_metadata.name: topic {name!r} listed twice')
        names.add(name)
    return info


def _kind(kind: type) -> str:
    return {int: 'an integer', str: 'text', list: 'a list', dict: 'a mapping'}[kind]


def _checked(path: Path, storage: str, files: tuple[Path, ...],
             contents: list[Contents]) -> CheckedBag:
    topics: dict[str, Topic] = {}
    for file, content in zip(files, contents):
        for channel_id, channel in content.channels.items():
            count = content.counts.get(channel_id, 0)
            known = topics.get(channel.topic)
            if known and known.msgtype != channel.msgtype:
                raise BagError(f'{file}: topic {channel.topic!r} has two types, '
                               f'{known.msgtype!r} and {channel.msgtype!r}; the apcs tools '
                               'expect one type per topic')
            topics[channel.topic] = Topic(channel.topic, channel.msgtype,
                                          count + (known.count if known else 0))
    starts = [c.start_ns for c in contents if c.start_ns is not None]
    ends = [c.end_ns for c in contents if c.end_ns is not None]
    return CheckedBag(path, storage, files, topics, sum(t.count for t in topics.values()),
                      min(starts) if starts else None, max(ends) if ends else None)


def _compare(metadata: Path, info: dict, bag: CheckedBag, files: tuple[Path, ...],
             contents: list[Contents]) -> None:
    """metadata.yaml against what the files hold: disagreement is an error naming the topic
    and both values (rosbags would skip such a topic's messages without a word)."""
    salvage = (f'; {SALVAGE.format(bag=bag.path)} writes a bag with a true metadata.yaml'
               if bag.storage == 'mcap' else '; apcs-bag-salvage cannot help (it reads MCAP '
               'files only)')
    listed = {e['topic_metadata']['name']: e for e in info['topics_with_message_count']}
    for name, entry in listed.items():
        meta = entry['topic_metadata']
        if name not in bag.topics:
            raise BagError(f'{metadata}: lists topic {name!r} ({meta["type"]}, '
                           f'{entry["message_count"]} messages), the bag\'s files have no such '
                           f'topic (they have {sorted(bag.topics)}){salvage}')
    for file, content in zip(files, contents):
        for channel_id, channel in content.channels.items():
            entry = listed.get(channel.topic)
            count = content.counts.get(channel_id, 0)
            if entry is None:
                raise BagError(f'{metadata}: does not list topic {channel.topic!r} '
                               f'({channel.msgtype}, {count} messages in {file.name}): its '
                               f'messages would be skipped{salvage}')
            meta = entry['topic_metadata']
            facts = [('type', meta['type'], channel.msgtype),
                     ('serialization format', meta['serialization_format'], channel.encoding)]
            if meta.get('type_description_hash') and channel.digest:
                facts.append(('type description hash', meta['type_description_hash'],
                              channel.digest))
            for what, said, held in facts:
                if said != held:
                    raise BagError(f'{metadata}: topic {channel.topic!r}: {what} {said!r}, '
                                   f'{file.name} says {held!r}: its messages would be '
                                   f'skipped{salvage}')
            said, held = _qos(meta.get('offered_qos_profiles', []), metadata), \
                _qos(channel.qos, file)
            if said != held:
                raise BagError(f'{metadata}: topic {channel.topic!r}: offered QoS '
                               f'{_qos_difference(said, held, file.name)}: its messages would '
                               f'be skipped{salvage}')
    for name, entry in listed.items():
        if entry['message_count'] != bag.topics[name].count:
            raise BagError(f'{metadata}: topic {name!r}: message_count '
                           f'{entry["message_count"]}, the files hold {bag.topics[name].count}'
                           f'{salvage}')
    if info['message_count'] != bag.message_count:
        raise BagError(f'{metadata}: message_count {info["message_count"]}, the files hold '
                       f'{bag.message_count}{salvage}')
    for k, entry in enumerate(info.get('files') or []):
        count = entry.get('message_count') if isinstance(entry, dict) else None
        if not isinstance(count, int) or isinstance(count, bool):
            raise BagError(f'{metadata}: files[{k}].message_count: {_short(count)} is not an '
                           f'integer{salvage}')
        name = Path(str(entry.get('path', ''))).name
        if name not in [f.name for f in files]:
            raise BagError(f'{metadata}: files: {name!r} is not in relative_file_paths')
        content = contents[[f.name for f in files].index(name)]
        held = sum(content.counts.values())
        if entry['message_count'] != held:
            raise BagError(f'{metadata}: files: {name}: message_count {entry["message_count"]}, '
                           f'the file holds {held}{salvage}')
        start = (entry.get('starting_time') or {}).get('nanoseconds_since_epoch')
        duration = (entry.get('duration') or {}).get('nanoseconds')
        if held and (start, duration) != (content.start_ns, content.end_ns - content.start_ns):
            raise BagError(f'{metadata}: files: {name}: starting_time {start} ns and duration '
                           f'{duration} ns, its messages span {content.start_ns} ns + '
                           f'{content.end_ns - content.start_ns} ns{salvage}')
    if bag.message_count:
        start = info['starting_time']['nanoseconds_since_epoch']
        duration = info['duration']['nanoseconds']
        if (start, duration) != (bag.start_ns, bag.end_ns - bag.start_ns):
            raise BagError(f'{metadata}: starting_time {start} ns and duration {duration} ns, '
                           f'the messages span {bag.start_ns} ns + '
                           f'{bag.end_ns - bag.start_ns} ns{salvage}')


def _qos_difference(said: list, held: list, name: str) -> str:
    """The first field in which two lists of QoS profiles differ, both values."""
    if len(said) != len(held):
        return f'{len(said)} profiles, {name} says {len(held)}'
    for k, (a, b) in enumerate(zip(said, held)):
        for key in a.__dataclass_fields__ if hasattr(a, '__dataclass_fields__') else a._fields:
            x, y = getattr(a, key), getattr(b, key)
            if x != y:
                show = (lambda v: v.name.lower() if hasattr(v, 'name') else v)
                return f'{key} {show(x)!r} (profile {k + 1}), {name} says {show(y)!r}'
    return f'{said}, {name} says {held}'


def _qos(value, where: Path) -> list:
    """Offered QoS profiles (rosbag2's YAML text, or its list) as rosbags compares them."""
    from rosbags.rosbag2.errors import ReaderError
    from rosbags.rosbag2.metadata import parse_qos
    if isinstance(value, str):
        try:
            value = loads(value) if value.strip() else []
        except yaml.YAMLError as exc:
            raise BagError(f'{where}: offered_qos_profiles is not YAML: {describe(exc)}') \
                from None
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise BagError(f'{where}: offered_qos_profiles: {_short(value)} is not a list of '
                       'profiles')
    try:
        return parse_qos(value)
    except (ReaderError, KeyError, TypeError, ValueError, AttributeError) as exc:
        raise BagError(f'{where}: offered_qos_profiles: {_short(value)}: {exc}') from None
