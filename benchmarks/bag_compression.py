"""Bag chunk compression: file size and write cost per message, uncompressed against zstd.

    python benchmarks/bag_compression.py [BAG] [--repeat 3]

BAG (default out/main/bag, what ``bash scripts/main`` records: the default run, 40 s) is
read once; its messages are then written again with ``apcs_bags.bag.BagWriter`` (rosbags'
MCAP writer, the seal of its CRCs included: what the recorder's writer child does), once per
chunk compression, ``--repeat`` times each, and the table printed side by side: the .mcap
size, the bytes of the chunks' records as written, and the wall time per message (best of the
repeats; the whole write, add_topic to close, divided by the message count). Every written
bag is read back and compared with the source, message for message. Last, the cost of making
/tf (``apcs_bags.tfstream``, on the recorder's thread): the bag's messages other than /tf and
/tf_static handed to a TfStream with the ETS-VI geometry, per /tf written (best of the repeats).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def write(messages: list, types: dict, path: Path, compression: str) -> float:
    from apcs_bags.bag import BagWriter
    start = time.perf_counter()
    writer = BagWriter(path, 'mcap', compression)
    for topic, msgtype in types.items():
        writer.add_topic(topic, msgtype)
    for topic, stamp, data in messages:
        writer.write(topic, stamp, data)
    writer.close()
    return time.perf_counter() - start


def chunk_bytes(path: Path) -> int:
    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader
    with open(path, 'rb') as stream:
        return sum(len(r.data) for r in StreamReader(stream, emit_chunks=True).records
                   if isinstance(r, Chunk))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('bag', nargs='?', default=str(REPO / 'out/main/bag'))
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    from apcs_bags.bag import iter_raw, read_raw
    messages, types = [], {}
    for topic, msgtype, stamp, data in iter_raw(args.bag):
        types.setdefault(topic, msgtype)
        messages.append((topic, stamp, bytes(data)))
    source = read_raw(args.bag)
    print(f'{args.bag}: {len(messages)} messages, {len(types)} topics, '
          f'{sum(len(m[2]) for m in messages) / 1e6:.2f} MB of CDR')
    print('| chunks | .mcap [MB] | chunk records [MB] | write [us/message] |')
    print('| --- | --- | --- | --- |')
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for compression in ('', 'zstd'):
            best = float('inf')
            for k in range(args.repeat):
                path = Path(tmp) / f'{compression or "none"}{k}'
                best = min(best, write(messages, types, path, compression))
            assert read_raw(path) == source, 'the bag written does not read back the same'
            size = (path / f'{path.name}.mcap').stat().st_size
            rows[compression] = size
            print(f'| {compression or "none"} | {size / 1e6:.2f} | '
                  f'{chunk_bytes(path / f"{path.name}.mcap") / 1e6:.2f} | '
                  f'{best / len(messages) * 1e6:.2f} |')
    print(f'zstd: the .mcap is {rows[""] / rows["zstd"]:.2f} x smaller')
    from apcs_bags.frames import load_geometry
    from apcs_bags.tfstream import TF_TOPICS, TfStream
    geometry = load_geometry('package://apcs_dynamics/config/plants/ets6.yaml')
    truth = [m for m in messages if m[0] not in TF_TOPICS]
    best, made = float('inf'), 0
    for _ in range(args.repeat):
        stream = TfStream('/apcs', geometry)
        start = time.perf_counter()
        made = sum(len(stream.take(*m)) for m in truth) + len(stream.finish())
        best = min(best, time.perf_counter() - start)
    print(f'/tf made from the truth: {made} messages, {best / made * 1e6:.1f} us each '
          f'(the {len(truth)} other messages handed over included)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
