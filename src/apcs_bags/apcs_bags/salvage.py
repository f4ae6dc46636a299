"""apcs-bag-salvage: recover every complete message of an MCAP bag cut short or damaged.

    apcs-bag-salvage BROKEN OUTPUT

A recorder that was killed leaves an MCAP file without its summary, footer or metadata.yaml,
which rosbag2 and rosbags will not open. The file is a sequence of records; rosbags writes
schemas, channels and messages inside chunks of about 1 MiB of records (zstd-compressed, as
the recorder writes them, or not). This reads the file with the ``mcap`` library's
non-seeking ``StreamReader`` (it needs no summary or footer), record by record; it keeps the
schemas, channels and messages of every intact chunk (decompressed and its CRC validated by
the library, ``breakup_chunk``), drops a damaged chunk and goes on past it while the records
around it are whole, stops at the first record the library cannot read (cut off, or a damaged
length), and writes what it kept to a new, complete bag at OUTPUT, with a true metadata.yaml.

What a cut leaves: every chunk that ends before the cut, whole. The chunk the cut falls in is
lost entirely, compressed or not: the library reads a chunk record whole before it
decompresses it (a zstd frame cut short does not decompress), so at most about 1 MiB of
records (the writer's chunk size, about 5 s of the default run) is lost, plus what the
writer still held. The command names every dropped chunk and the bytes it could not read.
"""

from __future__ import annotations

import argparse
import io
import stat
import struct
import sys
from pathlib import Path
from typing import NamedTuple

import zstandard
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Footer, Header, Message, Schema
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk

from apcs_common.cliargs import entry_point, existing_path, new_folder

from .bag import TYPESTORE, BagError, BagWriter
from .integrity import MAGIC, MAX_CHUNK_BYTES, chunk_name

# what the mcap library raises on bytes that are not whole, valid records
UNREADABLE = (McapError, struct.error, UnicodeDecodeError, ValueError, MemoryError)
# ... and on a chunk whose records do not decompress or check (lz4 raises RuntimeError)
DAMAGED_CHUNK = (*UNREADABLE, CRCValidationError, zstandard.ZstdError, RuntimeError)


class Salvaged(NamedTuple):
    messages: int
    chunks: int
    topics: dict[str, int]
    lost_bytes: int
    dropped: list[str]                    # the damaged chunks left out, each with why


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
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    messages: list[tuple[int, int, bytes]] = []
    dropped: list[str] = []

    def take(record) -> None:
        # the first definition of an id holds (the summary repeats those of the data)
        if isinstance(record, Schema):
            schemas.setdefault(record.id, record.name)
        elif isinstance(record, Channel):
            channels.setdefault(record.id, (record.topic, schemas.get(record.schema_id, '')))
        elif isinstance(record, Message):
            messages.append((record.channel_id, record.log_time, bytes(record.data)))

    stream = io.BytesIO(data)
    records = StreamReader(stream, emit_chunks=True, record_size_limit=len(data)).records
    chunks = number = 0
    end = len(MAGIC)
    first = True
    while True:
        try:
            record = next(records)
        except StopIteration:
            break
        except UNREADABLE:
            if first:
                raise BagError(f'{source}: its header is cut short or damaged: nothing to '
                               'salvage') from None
            break                           # cut off here, or a damaged length: the end
        end = stream.tell()
        if first:
            first = False
            if not isinstance(record, Header):
                raise BagError(f'{source}: its header is cut short or damaged: nothing to '
                               'salvage')
        if isinstance(record, Chunk):
            number += 1
            name = chunk_name(number, record.message_start_time, record.message_end_time)
            if record.uncompressed_size > MAX_CHUNK_BYTES:
                dropped.append(f'{name}: its header says {record.uncompressed_size} bytes of '
                               f'records, more than {MAX_CHUNK_BYTES} (damaged)')
                continue
            try:
                inner = breakup_chunk(record, validate_crc=True)
            except CRCValidationError as exc:
                dropped.append(f'{name}: CRC mismatch (stored 0x{exc.expected:08x}, computed '
                               f'0x{exc.actual:08x})')
                continue
            except DAMAGED_CHUNK as exc:
                dropped.append(f'{name}: its records do not read ({type(exc).__name__}: '
                               f'{" ".join(str(exc).split()) or "damaged"})')
                continue
            for inner_record in inner:
                take(inner_record)
            chunks += 1
        elif isinstance(record, Footer):
            break
        else:
            take(record)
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
