"""apcs-bag-salvage: recover every complete message of an MCAP bag cut short or damaged.

    apcs-bag-salvage BROKEN OUTPUT

A recorder that was killed leaves an MCAP file without its summary, footer or metadata.yaml,
which rosbag2 and rosbags will not open. The file is a sequence of records (opcode, uint64
length, content); rosbags writes schemas, channels and messages inside chunks of about 1 MiB.
This reads the records in order, keeps the schemas, channels and messages of every intact
chunk (its sizes and CRC checked, as ``apcs_bags.integrity`` checks them), drops a damaged
chunk and goes on past it while the records around it are whole, stops at the first record
that is cut off (or whose length is damaged), and writes what it kept to a new, complete bag at
OUTPUT, with a true metadata.yaml. What was in the writer's last, unwritten chunk is lost (at
most about 1 MiB), and so is every dropped chunk: the command names them.
"""

from __future__ import annotations

import argparse
import stat
import struct
import sys
from pathlib import Path
from typing import NamedTuple

from apcs_common.cliargs import entry_point, existing_path, new_folder

from .bag import TYPESTORE, BagError, BagWriter
from .integrity import (CHANNEL, CHUNK, HEADER, MAGIC, MESSAGE, SCHEMA, Cut, Damage, mcap_string,
                        parse_chunk, records)


class Salvaged(NamedTuple):
    messages: int
    chunks: int
    topics: dict[str, int]
    lost_bytes: int
    dropped: list[str]                    # the damaged chunks left out, each with why


def _complete(data: bytes, offset: int):
    """(opcode, content start, content end) of the complete records from ``offset``; stops
    at the first one cut off (or whose length runs past the file)."""
    try:
        for opcode, _, start, end in records(data, offset, len(data)):
            yield opcode, start, end
    except Cut:
        return


def _source(broken: Path) -> Path:
    """The one .mcap file of ``broken`` (the file itself, or the one in its folder)."""
    try:
        info = broken.stat()
    except FileNotFoundError:
        raise BagError(f'{broken}: no such bag folder or .mcap file') from None
    if stat.S_ISDIR(info.st_mode):
        files = sorted(broken.glob('*.mcap'))
        if not files:
            stores = sorted(p.name for p in broken.glob('*.db3'))
            if stores:
                raise BagError(f'{broken}: a sqlite3 bag ({", ".join(stores)}): salvage reads '
                               'MCAP files only (sqlite3 commits whole transactions: what it '
                               'holds is either readable or not there)')
            raise BagError(f'{broken}: no .mcap file to salvage in it')
        if len(files) > 1:
            raise BagError(f'{broken}: {len(files)} .mcap files in it '
                           f'({", ".join(p.name for p in files)}): give the one to salvage')
        broken = files[0]
        info = broken.stat()
    if stat.S_ISDIR(info.st_mode):
        raise BagError(f'{broken}: is a directory, expected an MCAP file')
    if not stat.S_ISREG(info.st_mode):
        raise BagError(f'{broken}: is not a regular file, expected an MCAP file')
    return broken


def salvage(broken: str | Path, output: str | Path) -> Salvaged:
    """Write the complete messages of ``broken`` (an .mcap file or its bag folder) to a new
    bag at ``output``.

    Raises:
        BagError: nothing to salvage (not an MCAP file, no intact chunk...), or the output
            cannot be written.
    """
    source = _source(Path(broken))
    output = Path(output)
    if output.exists():
        raise BagError(f'{output}: exists already; a bag is never overwritten')
    if not output.parent.is_dir():
        raise BagError(f'{output.parent}: does not exist; expected the folder to write the new '
                       'bag in')
    data = source.read_bytes()
    if not data:
        raise BagError(f'{source}: the file is empty (0 bytes): nothing to salvage')
    if not data.startswith(MAGIC):
        raise BagError(f'{source}: not an MCAP file (magic {data[:8]!r}): nothing to salvage')
    if len(data) == len(MAGIC):
        raise BagError(f'{source}: the file holds only the MCAP magic (8 bytes): no record was '
                       'written, nothing to salvage')
    first = next(_complete(data, len(MAGIC)), None)
    if first is None or first[0] != HEADER:
        raise BagError(f'{source}: its header is cut short or damaged: nothing to salvage')
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    messages: list[tuple[int, int, bytes]] = []
    dropped: list[str] = []
    chunks = 0
    end = len(MAGIC)

    def take(opcode: int, content: bytes) -> None:
        # the first definition of an id holds (the summary repeats those of the data)
        if opcode == SCHEMA:
            (schema_id,) = struct.unpack_from('<H', content, 0)
            schemas.setdefault(schema_id, mcap_string(content, 2, len(content))[0])
        elif opcode == CHANNEL:
            channel_id, schema_id = struct.unpack_from('<HH', content, 0)
            topic, _ = mcap_string(content, 4, len(content))
            channels.setdefault(channel_id, (topic, schemas.get(schema_id, '')))
        elif opcode == MESSAGE:
            channel_id, _, log_time, _ = struct.unpack_from('<HIQQ', content, 0)
            messages.append((channel_id, log_time, content[22:]))

    number = 0
    for opcode, start, end in _complete(data, len(MAGIC)):
        if opcode == CHUNK:
            number += 1
            try:
                chunk = parse_chunk(data, number, start - 9, start, end)
                inner = [(op, chunk.records[s:e])
                         for op, _, s, e in records(chunk.records, 0, len(chunk.records))]
                kept = len(messages)
                for op, record in inner:
                    take(op, record)
            except Damage as damage:
                dropped.append(damage.text)
                continue
            except (struct.error, UnicodeDecodeError) as exc:
                del messages[kept:]
                dropped.append(f'chunk {number}: a damaged record ({exc})')
                continue
            chunks += 1
        elif opcode in (SCHEMA, CHANNEL, MESSAGE):
            try:
                take(opcode, data[start:end])
            except (struct.error, UnicodeDecodeError) as exc:
                dropped.append(f'a damaged record at byte {start - 9} ({exc})')
    known = [m for m in messages if m[0] in channels]
    if not known:
        found = f' ({"; ".join(dropped)})' if dropped else ''
        raise BagError(f'{source}: no complete chunk or message to recover{found}: nothing to '
                       'salvage')
    for topic, msgtype in channels.values():
        if msgtype not in TYPESTORE.types:
            raise BagError(f'{source}: channel {topic!r} has unknown type {msgtype!r} (not a '
                           'ROS 2 Jazzy message type): the new bag could not describe it')
    writer = BagWriter(output)
    counts: dict[str, int] = {}
    try:
        for channel_id, (topic, msgtype) in sorted(channels.items()):
            writer.add_topic(topic, msgtype)
            counts[topic] = 0
        for channel_id, log_time, payload in known:
            topic = channels[channel_id][0]
            writer.write(topic, log_time, payload)
            counts[topic] += 1
    finally:
        writer.close()
    return Salvaged(len(known), chunks, counts, len(data) - end, dropped)


@entry_point('apcs-bag-salvage')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-bag-salvage', description=__doc__.split('\n')[0])
    parser.add_argument('broken', type=existing_path,
                        help='the cut bag folder (or its .mcap file)')
    parser.add_argument('output', type=new_folder,
                        help='the new bag folder to write (it must not exist)')
    args = parser.parse_args(argv)
    try:
        result = salvage(args.broken, args.output)
    except BagError as exc:
        print(f'apcs-bag-salvage: error: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:
        print(f'apcs-bag-salvage: error: {exc.filename or args.broken}: '
              f'{exc.strerror or exc}', file=sys.stderr)
        return 2
    print(f'apcs-bag-salvage: {result.messages} complete messages from {result.chunks} chunks '
          f'written to {args.output}; {result.lost_bytes} bytes after the last complete record '
          'were not recoverable')
    for topic, count in sorted(result.topics.items()):
        print(f'  {topic}: {count}')
    for text in result.dropped:
        print(f'  dropped, damaged: {text}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
