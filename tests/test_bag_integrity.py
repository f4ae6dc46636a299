"""apcs_bags.integrity: a damaged bag is found, wherever the damage is, and a valid one passes.

References independent of the checker: Foxglove's MCAP library (its own record parser and CRC
validation), zlib.crc32 over a chunk's records as the MCAP spec defines the chunk CRC, plain
rosbags (its Writer for a bag without CRCs, its Reader to show what a lying metadata.yaml
costs), and the written messages themselves.
"""

from __future__ import annotations

import random
import shutil
import struct
import zlib

import numpy as np
import pytest
from mcap.records import Chunk, DataEnd, Footer
from mcap.stream_reader import CRCValidationError, StreamReader
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from apcs_bags.bag import BagError, BagWriter, read_raw
from apcs_bags.integrity import check_bag, seal_mcap
from apcs_bags.salvage import salvage
from bagdata import write_run_bag

MODES = '/apcs/truth/modes'
BEAM = '/apcs/truth/beam'


@pytest.fixture(scope='module')
def run_bag(tmp_path_factory):
    """Three chunks of four topics, 30 s (the corpus's base bag)."""
    return write_run_bag(tmp_path_factory.mktemp('integrity') / 'run')


def mcap_records(path, emit_chunks=True, validate=False):
    with open(path, 'rb') as stream:
        return list(StreamReader(stream, emit_chunks=emit_chunks, validate_crcs=validate).records)


def chunks_of(path) -> list[tuple[int, Chunk]]:
    """(offset of the record, Chunk) of every chunk, found by the MCAP library's parse."""
    data = path.read_bytes()
    found, at = [], 0
    for record in mcap_records(path):
        if isinstance(record, Chunk):
            at = data.index(b'\x06' + struct.pack('<QQQQ', len(record.data) + 40
                                                  + len(record.compression),
                                                  record.message_start_time,
                                                  record.message_end_time,
                                                  record.uncompressed_size), at)
            found.append((at, record))
    return found


def copy(bag, tmp_path, name='bag'):
    target = tmp_path / name
    shutil.copytree(bag, target)
    return target


def flip(path, at, bit=0):
    data = bytearray(path.read_bytes())
    data[at] ^= 1 << bit
    path.write_bytes(bytes(data))


def small_bag(path, count=40, storage='mcap', chunk_compression=''):
    writer = BagWriter(path, storage, chunk_compression)   # uncompressed: bytes flipped in it
    writer.add_topic('/x', 'std_msgs/msg/Float64MultiArray')
    from apcs_bags.bag import TYPESTORE
    msg = TYPESTORE.types['std_msgs/msg/Float64MultiArray']
    layout = TYPESTORE.types['std_msgs/msg/MultiArrayLayout'](dim=[], data_offset=0)
    payloads = [bytes(TYPESTORE.serialize_cdr(msg(layout=layout, data=np.arange(3.0) + k),
                                              'std_msgs/msg/Float64MultiArray'))
                for k in range(count)]
    for k, payload in enumerate(payloads):
        writer.write('/x', k * 10**8, payload)
    writer.close()
    return payloads


# -- a valid bag passes ------------------------------------------------------------------------
def test_a_bag_of_the_bag_writer_passes_with_the_counts_written(run_bag):
    checked = check_bag(run_bag)
    assert {name: (t.msgtype, t.count) for name, t in checked.topics.items()} == {
        BEAM: ('geometry_msgs/msg/Vector3Stamped', 1501),
        '/apcs/adcs/command': ('geometry_msgs/msg/Vector3Stamped', 1501),
        '/apcs/disturbance/torque': ('geometry_msgs/msg/Vector3Stamped', 1501),
        MODES: ('std_msgs/msg/Float64MultiArray', 1501)}
    assert (checked.start_ns, checked.end_ns, checked.storage) == (0, 30 * 10**9, 'mcap')
    # the .mcap file alone is a bag too
    assert check_bag(run_bag / 'run.mcap').topics == checked.topics


def test_a_metadata_yaml_without_a_final_newline_as_rosbag2_writes_it_passes(run_bag, tmp_path):
    # rosbag2 writes metadata.yaml with yaml-cpp, which ends the file without a newline
    bag = copy(run_bag, tmp_path)
    metadata = bag / 'metadata.yaml'
    metadata.write_text(metadata.read_text().rstrip('\n'))
    assert not metadata.read_text().endswith('\n')
    assert check_bag(bag).topics == check_bag(run_bag).topics


def test_every_crc_of_a_bag_writer_bag_is_written_and_agrees_with_zlib_and_the_mcap_library(
        run_bag):
    mcap = run_bag / 'run.mcap'
    chunks = [r for r in mcap_records(mcap) if isinstance(r, Chunk)]
    assert len(chunks) == 3
    for chunk in chunks:               # the spec: CRC-32 of the uncompressed records
        assert chunk.compression == '' and chunk.uncompressed_crc != 0
        assert zlib.crc32(chunk.data) == chunk.uncompressed_crc
    end = next(r for r in mcap_records(mcap) if isinstance(r, DataEnd))
    footer = next(r for r in mcap_records(mcap) if isinstance(r, Footer))
    data = mcap.read_bytes()
    assert end.data_section_crc == zlib.crc32(data[:data.rindex(b'\x0f\x04' + 7 * b'\0')])
    assert footer.summary_crc == zlib.crc32(data[footer.summary_start:len(data) - 12])
    # and the MCAP library validates the chunks and the data section itself
    assert len(mcap_records(mcap, emit_chunks=False, validate=True)) > 6000


def test_a_bag_written_by_plain_rosbags_without_crcs_passes(tmp_path):
    store = get_typestore(Stores.ROS2_JAZZY)
    with Writer(tmp_path / 'plain', version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/c', 'std_msgs/msg/String', typestore=store)
        for k in range(5):
            writer.write(connection, k, store.serialize_cdr(
                store.types['std_msgs/msg/String'](data=f'm{k}'), 'std_msgs/msg/String'))
    assert all(r.uncompressed_crc == 0 for r in mcap_records(tmp_path / 'plain' / 'plain.mcap')
               if isinstance(r, Chunk))
    assert check_bag(tmp_path / 'plain').topics['/c'].count == 5


def test_a_sqlite3_bag_passes_and_its_database_file_alone_too(tmp_path):
    small_bag(tmp_path / 'db', storage='sqlite3')
    assert check_bag(tmp_path / 'db').topics['/x'].count == 40
    assert check_bag(tmp_path / 'db' / 'db.db3').topics['/x'].count == 40


@pytest.mark.parametrize('compression', ['LZ4', 'ZSTD', 'NONE'])
def test_an_mcap_file_of_the_mcap_librarys_writer_passes_and_a_flipped_bit_in_it_is_found(
        tmp_path, compression):
    # another writer (its own chunking, indexes and summary), chunks compressed or not
    from mcap.writer import CompressionType
    from mcap.writer import Writer as McapWriter
    store = get_typestore(Stores.ROS2_JAZZY)
    path = tmp_path / 'other.mcap'
    with open(path, 'wb') as stream:
        writer = McapWriter(stream, compression=CompressionType[compression], chunk_size=400)
        writer.start(profile='ros2', library='test')
        schema = writer.register_schema('std_msgs/msg/String', 'ros2msg', b'string data')
        channel = writer.register_channel('/s', 'cdr', schema)
        for k in range(60):
            data = bytes(store.serialize_cdr(store.types['std_msgs/msg/String'](data=f'm{k}'),
                                             'std_msgs/msg/String'))
            writer.add_message(channel, log_time=k * 10**7, data=data, publish_time=k * 10**7)
        writer.finish()
    checked = check_bag(path)
    assert (checked.topics['/s'].count, checked.start_ns, checked.end_ns) == (60, 0, 59 * 10**7)
    (offset, chunk), *_ = chunks_of(path)
    flip(path, offset + 9 + 40 + len(chunk.compression) + len(chunk.data) // 2)
    with pytest.raises(BagError, match='chunk 1 '):
        check_bag(path)


def test_a_damaged_message_of_a_bag_without_crcs_reads_or_is_one_bag_error_naming_it(tmp_path):
    # no CRC can find a flipped bit in such a bag: decoding must then fail cleanly
    from apcs_bags.bag import read_messages
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    payloads = []
    with Writer(tmp_path / 'plain', version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/v', 'geometry_msgs/msg/Vector3Stamped',
                                           typestore=store)
        for k in range(3):
            msg = types['geometry_msgs/msg/Vector3Stamped'](
                header=types['std_msgs/msg/Header'](
                    stamp=types['builtin_interfaces/msg/Time'](sec=k, nanosec=0), frame_id='beam'),
                vector=types['geometry_msgs/msg/Vector3'](x=1.0, y=2.0, z=3.0))
            payloads.append(bytes(store.serialize_cdr(msg, 'geometry_msgs/msg/Vector3Stamped')))
            writer.write(connection, k, payloads[-1])
    mcap = tmp_path / 'plain' / 'plain.mcap'
    data = mcap.read_bytes()
    at = data.index(payloads[1])
    refused = []
    for k in range(len(payloads[1])):
        for bit in (0, 7):
            mcap.write_bytes(data[:at + k] + bytes([data[at + k] ^ (1 << bit)])
                             + data[at + k + 1:])
            try:
                assert len(list(read_messages(mcap))) == 3
            except BagError as exc:
                refused.append(str(exc))
    assert refused and all('/v message at t ' in text and 'does not decode' in text
                           and '\n' not in text for text in refused)


def test_sealing_twice_changes_nothing(tmp_path):
    small_bag(tmp_path / 'b')
    mcap = tmp_path / 'b' / 'b.mcap'
    before = mcap.read_bytes()
    seal_mcap(mcap)
    assert mcap.read_bytes() == before


# -- damage is found ----------------------------------------------------------------------------
def test_a_flipped_bit_in_each_chunk_is_a_crc_mismatch_named_with_the_chunks_time_range(
        run_bag, tmp_path):
    for number, (offset, chunk) in enumerate(chunks_of(run_bag / 'run.mcap'), start=1):
        bag = copy(run_bag, tmp_path, f'flip{number}')
        flip(bag / 'run.mcap', offset + 9 + 40 + len(chunk.data) // 3, 5)
        with pytest.raises(CRCValidationError):   # the MCAP library agrees: damaged
            mcap_records(bag / 'run.mcap', emit_chunks=False, validate=True)
        span = (f'chunk {number} (t {chunk.message_start_time * 1e-9:.3f}-'
                f'{chunk.message_end_time * 1e-9:.3f} s): CRC mismatch')
        with pytest.raises(BagError, match=r'apcs-bag-salvage .* the other chunks') as error:
            check_bag(bag)
        assert span in str(error.value) and '\n' not in str(error.value)


def test_one_flipped_bit_anywhere_in_a_small_bag_is_found(tmp_path):
    # every byte of the first and last 64 (magic, header, footer), every 4th outside the
    # chunk's records (message index, data end, summary), every 61st inside them (its CRC)
    small_bag(tmp_path / 'b', count=4)
    mcap = tmp_path / 'b' / 'b.mcap'
    data = mcap.read_bytes()
    (offset, chunk), = chunks_of(mcap)
    records = range(offset + 9 + 40, offset + 9 + 40 + len(chunk.data))
    positions = [at for at in range(len(data))
                 if at < 64 or at >= len(data) - 64
                 or (at % 61 == 0 if at in records else at % 4 == 0)]
    missed = []
    for at in positions:
        mcap.write_bytes(data[:at] + bytes([data[at] ^ (1 << (at % 8))]) + data[at + 1:])
        try:
            check_bag(mcap)
        except BagError:
            continue
        missed.append(at)
    assert not missed, f'flips at bytes {missed} of {len(data)} passed'
    mcap.write_bytes(data)
    check_bag(tmp_path / 'b')


def test_a_bag_cut_anywhere_is_refused_and_salvage_is_offered_once_a_chunk_is_complete(
        run_bag, tmp_path):
    data = (run_bag / 'run.mcap').read_bytes()
    first_chunk_end = chunks_of(run_bag / 'run.mcap')[1][0]
    rng = random.Random(15)
    for cut in [8, 9, 30, first_chunk_end - 1, first_chunk_end + 3, len(data) - 1,
                len(data) - 30, *rng.sample(range(9, len(data)), 20)]:
        bag = tmp_path / f'cut{cut}'
        shutil.copytree(run_bag, bag)
        (bag / 'run.mcap').write_bytes(data[:cut])
        with pytest.raises(BagError) as error:
            check_bag(bag)
        text = str(error.value)
        assert '\n' not in text
        if cut > first_chunk_end + 100:
            assert f'apcs-bag-salvage {bag} NEW_BAG' in text, text


def test_a_metadata_yaml_that_lies_about_the_qos_is_refused_where_rosbags_skips_the_topic(
        run_bag, tmp_path):
    bag = copy(run_bag, tmp_path)
    text = (bag / 'metadata.yaml').read_text()
    (bag / 'metadata.yaml').write_text(text.replace('reliability: reliable',
                                                    'reliability: best_effort', 1))
    with Reader(bag) as reader:                # what rosbags alone does: a silent skip
        assert sum(1 for _ in reader.messages()) == 1501 * 3
    with pytest.raises(BagError, match=f"topic '{BEAM}': offered QoS"):
        check_bag(bag)


def test_a_metadata_yaml_that_lies_about_a_type_names_the_topic_and_both_types(run_bag,
                                                                                tmp_path):
    bag = copy(run_bag, tmp_path)
    text = (bag / 'metadata.yaml').read_text()
    (bag / 'metadata.yaml').write_text(text.replace(
        'type: std_msgs/msg/Float64MultiArray', 'type: std_msgs/msg/Float32MultiArray'))
    with pytest.raises(BagError) as error:
        check_bag(bag)
    assert all(part in str(error.value) for part in (
        MODES, "'std_msgs/msg/Float32MultiArray'", "'std_msgs/msg/Float64MultiArray'"))


def test_a_damaged_sqlite3_bag_is_refused(tmp_path):
    small_bag(tmp_path / 'db', count=2000, storage='sqlite3')
    db3 = tmp_path / 'db' / 'db.db3'
    data = bytearray(db3.read_bytes())
    page = struct.unpack_from('>H', data, 16)[0]
    data[2 * page:2 * page + 8] = b'\xff' * 8         # the third page's header
    db3.write_bytes(bytes(data))
    with pytest.raises(BagError, match='SQLite'):
        check_bag(tmp_path / 'db')


# -- the readers and salvage --------------------------------------------------------------------
def test_salvage_drops_a_damaged_chunk_and_keeps_the_others_message_for_message(run_bag,
                                                                                tmp_path):
    (offset, chunk), = [c for n, c in enumerate(chunks_of(run_bag / 'run.mcap')) if n == 1]
    bag = copy(run_bag, tmp_path)
    flip(bag / 'run.mcap', offset + 9 + 40 + 100)
    result = salvage(bag, tmp_path / 'saved')
    assert result.chunks == 2 and len(result.dropped) == 1
    assert 'chunk 2 (t ' in result.dropped[0] and 'CRC mismatch' in result.dropped[0]
    saved = read_raw(tmp_path / 'saved')
    original = read_raw(run_bag)
    with Reader(run_bag) as reader:          # the messages of the dropped chunk's time range
        stamps = {c.topic: [] for c in reader.connections}
        for connection, stamp, _ in reader.messages():
            stamps[connection.topic].append(stamp)
    for topic, payloads in original.items():
        kept = [p for p, t in zip(payloads, stamps[topic])
                if not chunk.message_start_time <= t <= chunk.message_end_time]
        assert saved[topic] == kept
    check_bag(tmp_path / 'saved')


def test_apcs_replay_refuses_a_damaged_bag_before_ros_starts(run_bag, tmp_path, monkeypatch):
    import rclpy

    from apcs_bags.ros import replay_node

    def started(*args, **kwargs):
        raise AssertionError('rclpy.init was called')
    monkeypatch.setattr(rclpy, 'init', started)
    bag = copy(run_bag, tmp_path)
    (bag / 'metadata.yaml').write_text((bag / 'metadata.yaml').read_text().replace(
        f'name: {BEAM}', 'name: /apcs/truth/beem'))
    with pytest.raises(BagError, match='/apcs/truth/beem'):
        replay_node.replay(str(bag), 0.0, None, {}, True)


# -- zstd chunks (what the recorder writes) ------------------------------------------------------
@pytest.fixture(scope='module')
def zstd_bag(tmp_path_factory):
    return write_run_bag(tmp_path_factory.mktemp('zstd') / 'run', chunk_compression='zstd')


def test_a_zstd_bag_has_every_chunk_compressed_with_the_crc_of_its_records(zstd_bag, run_bag):
    import zstandard
    chunks = [r for r in mcap_records(zstd_bag / 'run.mcap') if isinstance(r, Chunk)]
    assert len(chunks) == 3 and all(c.compression == 'zstd' for c in chunks)
    for chunk in chunks:              # zstandard (the mcap library's), not rosbags' backports
        records = zstandard.ZstdDecompressor().decompress(chunk.data, chunk.uncompressed_size)
        assert zlib.crc32(records) == chunk.uncompressed_crc != 0
        assert len(chunk.data) < len(records) / 3
    mcap_records(zstd_bag / 'run.mcap', emit_chunks=False, validate=True)  # no CRC error
    assert read_raw(zstd_bag) == read_raw(run_bag)       # the same messages as uncompressed
    assert check_bag(zstd_bag).topics == check_bag(run_bag).topics


def test_a_flipped_bit_in_a_zstd_chunk_is_found_and_salvage_keeps_the_other_chunks(
        zstd_bag, tmp_path):
    (offset, chunk), = [c for n, c in enumerate(chunks_of(zstd_bag / 'run.mcap')) if n == 1]
    bag = copy(zstd_bag, tmp_path)
    flip(bag / 'run.mcap', offset + 9 + 40 + len(chunk.compression) + len(chunk.data) // 2, 3)
    with pytest.raises(BagError, match=r'chunk 2 \(t .*apcs-bag-salvage'):
        check_bag(bag)
    result = salvage(bag, tmp_path / 'saved')
    assert result.chunks == 2 and len(result.dropped) == 1 and 'chunk 2 (t ' in result.dropped[0]
    original = read_raw(zstd_bag)
    saved = read_raw(tmp_path / 'saved')
    with Reader(zstd_bag) as reader:
        stamps = {c.topic: [s for c2, s, _ in reader.messages() if c2.topic == c.topic]
                  for c in reader.connections}
    for topic, payloads in original.items():
        assert saved[topic] == [p for p, t in zip(payloads, stamps[topic])
                                if not chunk.message_start_time <= t <= chunk.message_end_time]
