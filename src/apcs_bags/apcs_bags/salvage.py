"""apcs-bag-salvage: recover every complete message of an MCAP bag cut short by a crash.

    apcs-bag-salvage BROKEN OUTPUT

A recorder that was killed leaves an MCAP file without its summary, footer or metadata.yaml,
which rosbag2 and rosbags will not open. The file is a sequence of records (opcode, uint64
length, content); rosbags writes schemas, channels and messages inside chunks of about 1 MiB.
This reads the records in order, keeps the schemas, channels and messages of every complete
chunk, stops at the first record that is cut off, and writes them to a new, complete bag at
OUTPUT. What was still in the writer's last, unwritten chunk is lost (at most about 1 MiB).
"""

from __future__ import annotations

import argparse
import struct
import sys
import zlib
from pathlib import Path
from typing import NamedTuple

from .bag import TYPESTORE, BagError, BagWriter

MAGIC = b'\x89MCAP0\r\n'
SCHEMA, CHANNEL, MESSAGE, CHUNK = 0x03, 0x04, 0x05, 0x06


class Salvaged(NamedTuple):
    messages: int
    chunks: int
    topics: dict[str, int]
    lost_bytes: int


def _string(data: bytes, offset: int) -> tuple[str, int]:
    (size,) = struct.unpack_from('<I', data, offset)
    return data[offset + 4:offset + 4 + size].decode('utf-8'), offset + 4 + size


def _records(data: bytes, offset: int = 0):
    """(opcode, content) of the complete records from ``offset``; stops at a cut record."""
    while offset + 9 <= len(data):
        opcode = data[offset]
        (length,) = struct.unpack_from('<Q', data, offset + 1)
        end = offset + 9 + length
        if end > len(data):
            return
        yield opcode, data[offset + 9:end], end
        offset = end


def _chunk_records(content: bytes) -> bytes:
    offset = 8 + 8 + 8
    (crc,) = struct.unpack_from('<I', content, offset)
    compression, offset = _string(content, offset + 4)
    (size,) = struct.unpack_from('<Q', content, offset)
    records = content[offset + 8:offset + 8 + size]
    if compression:
        raise BagError(f'chunk compression {compression!r} is not supported by the salvage '
                       '(the recorder writes uncompressed chunks)')
    if crc and zlib.crc32(records) != crc:
        raise BagError('a chunk fails its CRC check')
    return records


def salvage(broken: str | Path, output: str | Path) -> Salvaged:
    """Write the complete messages of ``broken`` (an .mcap file or its bag folder) to a new
    bag at ``output``."""
    broken = Path(broken)
    files = sorted(broken.glob('*.mcap')) if broken.is_dir() else [broken]
    if not files:
        raise BagError(f'{broken}: no .mcap file to salvage')
    data = files[0].read_bytes()
    if not data.startswith(MAGIC):
        raise BagError(f'{files[0]}: not an MCAP file (magic {data[:8]!r})')
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    messages: list[tuple[int, int, bytes]] = []
    chunks = 0
    end = len(MAGIC)

    def take(opcode: int, content: bytes) -> None:
        if opcode == SCHEMA:
            (schema_id,) = struct.unpack_from('<H', content, 0)
            schemas[schema_id], _ = _string(content, 2)
        elif opcode == CHANNEL:
            channel_id, schema_id = struct.unpack_from('<HH', content, 0)
            topic, _ = _string(content, 4)
            channels[channel_id] = (topic, schemas.get(schema_id, ''))
        elif opcode == MESSAGE:
            channel_id, _, log_time, _ = struct.unpack_from('<HIQQ', content, 0)
            messages.append((channel_id, log_time, content[22:]))

    for opcode, content, end in _records(data, len(MAGIC)):
        if opcode == CHUNK:
            for inner, record, _ in _records(_chunk_records(content)):
                take(inner, record)
            chunks += 1
        else:
            take(opcode, content)
    writer = BagWriter(output)
    counts: dict[str, int] = {}
    try:
        for channel_id, (topic, msgtype) in sorted(channels.items()):
            if msgtype not in TYPESTORE.types:
                raise BagError(f'{files[0]}: channel {topic!r} has unknown type {msgtype!r}')
            writer.add_topic(topic, msgtype)
            counts[topic] = 0
        for channel_id, log_time, payload in messages:
            topic = channels[channel_id][0]
            writer.write(topic, log_time, payload)
            counts[topic] += 1
    finally:
        writer.close()
    return Salvaged(len(messages), chunks, counts, len(data) - end)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-bag-salvage', description=__doc__.split('\n')[0])
    parser.add_argument('broken', help='the cut bag folder (or its .mcap file)')
    parser.add_argument('output', help='the new bag folder to write')
    args = parser.parse_args(argv)
    try:
        result = salvage(args.broken, args.output)
    except (BagError, OSError, struct.error) as exc:
        print(f'apcs-bag-salvage: error: {exc}', file=sys.stderr)
        return 2
    print(f'apcs-bag-salvage: {result.messages} complete messages from {result.chunks} chunks '
          f'written to {args.output}; {result.lost_bytes} bytes after the last complete record '
          'were not recoverable')
    for topic, count in sorted(result.topics.items()):
        print(f'  {topic}: {count}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
