"""Our bags read by readers other than rosbags (no ros2 CLI here to run `ros2 bag info`).

- The MCAP file through Foxglove's `mcap` reader and its ROS 2 decoder (`mcap-ros2-support`),
  which decodes every message from the `ros2msg` schema text stored in the file itself, as
  rosbag2's MCAP storage plugin and Foxglove Studio do: the file must be a valid MCAP with the
  `ros2` profile, and every message must decode to the values rosbags reads.
- `metadata.yaml` against the decoding rules of rosbag2's Jazzy reader
  (rosbag2_storage/include/rosbag2_storage/yaml.hpp, `convert<BagMetadata>::decode` and the
  topic/file decoders; rosbag2_storage/src/rosbag2_storage/qos.cpp for the QoS profiles, whose
  policies are names from version 9 on): every key a version-9 reader takes, with the type it
  converts to. This is not `ros2 bag info` itself (no ros2 CLI in the PyPI wheels).
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest
import yaml

from apcs_bags.bag import read_messages
from launching import REPO, launch

SYSTEM = REPO / 'ros2_ws/config/systems/ets6.yaml'
# the names rmw's qos_string_conversions accept (rmw_qos_*_policy_from_str)
HISTORY = {'system_default', 'keep_last', 'keep_all'}
RELIABILITY = {'system_default', 'reliable', 'best_effort', 'best_available'}
DURABILITY = {'system_default', 'transient_local', 'volatile', 'best_available'}
LIVELINESS = {'system_default', 'automatic', 'manual_by_topic', 'best_available'}


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('compat') / 'bag'
    run = launch(SYSTEM, '--duration', '3', record=path, timeout=180)
    assert run.returncode == 0, run.output[-5000:]
    return path


def _metadata(bag):
    return yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']


def test_metadata_has_every_key_a_jazzy_reader_decodes_with_its_type(bag):
    info = _metadata(bag)
    assert info['version'] == 9                      # Jazzy writes and reads version 9
    assert info['storage_identifier'] == 'mcap'
    assert isinstance(info['duration']['nanoseconds'], int)
    assert isinstance(info['starting_time']['nanoseconds_since_epoch'], int)
    assert isinstance(info['message_count'], int)
    assert isinstance(info['compression_format'], str)     # version >= 3
    assert isinstance(info['compression_mode'], str)
    assert all(isinstance(p, str) for p in info['relative_file_paths'])
    for entry in info['files']:                              # version >= 5
        assert (bag / entry['path']).is_file()
        assert isinstance(entry['starting_time']['nanoseconds_since_epoch'], int)
        assert isinstance(entry['duration']['nanoseconds'], int)
        assert isinstance(entry['message_count'], int)
    # version >= 6: a string map, or null (what rosbag2 Jazzy itself writes when empty)
    assert info['custom_data'] is None or all(
        isinstance(k, str) and isinstance(v, str) for k, v in info['custom_data'].items())
    assert isinstance(info['ros_distro'], str)               # version >= 8
    for topic in info['topics_with_message_count']:
        meta = topic['topic_metadata']
        assert isinstance(topic['message_count'], int)
        for key in ('name', 'type', 'serialization_format'):
            assert isinstance(meta[key], str), key
        assert meta['serialization_format'] == 'cdr'
        profiles = meta['offered_qos_profiles']             # version >= 4; 9: a list
        assert isinstance(profiles, list) and profiles, meta['name']
        for qos in profiles:                                 # qos.cpp, version 9 decoding
            assert qos['history'] in HISTORY or isinstance(qos['history'], int)
            assert qos['reliability'] in RELIABILITY
            assert qos['durability'] in DURABILITY
            assert qos['liveliness'] in LIVELINESS
            assert isinstance(qos['depth'], int)
            for key in ('deadline', 'lifespan', 'liveliness_lease_duration'):
                assert isinstance(qos[key]['sec'], int) and isinstance(qos[key]['nsec'], int)
            assert isinstance(qos['avoid_ros_namespace_conventions'], bool)
        assert isinstance(meta['type_description_hash'], str)   # version >= 7
    assert info['message_count'] == sum(t['message_count']
                                        for t in info['topics_with_message_count'])


def test_the_mcap_file_reads_with_the_mcap_library_and_its_ros2_decoder(bag):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    info = _metadata(bag)
    counts = Counter()
    decoded = {}
    with open(bag / info['relative_file_paths'][0], 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == 'ros2'
        summary = reader.get_summary()
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert channel.message_encoding == 'cdr'
            assert schema.encoding == 'ros2msg'
        for schema, channel, message, ros_msg in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            decoded.setdefault(channel.topic, []).append((message.log_time, ros_msg))
    expected = {t['topic_metadata']['name']: t['message_count']
                for t in info['topics_with_message_count']}
    assert dict(counts) == {k: v for k, v in expected.items() if v}
    types = {t['topic_metadata']['name']: t['topic_metadata']['type']
             for t in info['topics_with_message_count']}
    assert types['/apcs/truth/beam'] == 'geometry_msgs/msg/Vector3Stamped'

    # the same values as rosbags reads, field by field, on three kinds of message
    ours = {}
    for topic, stamp, msg in read_messages(bag):
        ours.setdefault(topic, []).append((stamp, msg))
    for (t1, a), (t2, b) in zip(decoded['/apcs/truth/beam'], ours['/apcs/truth/beam']):
        assert t1 == t2
        assert (a.vector.x, a.vector.y, a.header.stamp.sec, a.header.stamp.nanosec) == \
            (b.vector.x, b.vector.y, b.header.stamp.sec, b.header.stamp.nanosec)
    for (_, a), (_, b) in zip(decoded['/apcs/adcs/torque'], ours['/apcs/adcs/torque']):
        assert list(a.name) == list(b.name) and list(a.effort) == list(b.effort)
    for (_, a), (_, b) in zip(decoded['/apcs/truth/modes'], ours['/apcs/truth/modes']):
        assert [d.label for d in a.layout.dim] == [d.label for d in b.layout.dim]
        assert all(math.isclose(x, y, rel_tol=0, abs_tol=0) for x, y in zip(a.data, b.data))
    assert len(decoded['/apcs/truth/beam']) == len(ours['/apcs/truth/beam']) > 0


def test_a_recorded_bag_passes_the_integrity_check_with_every_crc_written(bag):
    import zlib

    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader

    from apcs_bags.integrity import check_bag

    info = _metadata(bag)
    checked = check_bag(bag)
    assert {name: (t.msgtype, t.count) for name, t in checked.topics.items()} == {
        t['topic_metadata']['name']: (t['topic_metadata']['type'], t['message_count'])
        for t in info['topics_with_message_count']}
    # the recorder's writer seals the file: the MCAP library validates every chunk's CRC and
    # the data section's, and each chunk's equals zlib's CRC-32 of its records (the spec)
    # of its records uncompressed: the recorder's chunks are zstd
    import zstandard
    with open(bag / info['relative_file_paths'][0], 'rb') as stream:
        records = list(StreamReader(stream, emit_chunks=True, validate_crcs=True).records)
    chunks = [r for r in records if isinstance(r, Chunk)]
    assert chunks and all(c.compression == 'zstd' for c in chunks)
    assert all(c.uncompressed_crc == zlib.crc32(zstandard.ZstdDecompressor().decompress(
        c.data, c.uncompressed_size)) != 0 for c in chunks)
    assert info['compression_mode'] == '' and info['compression_format'] == ''  # as rosbag2's


def test_the_bag_has_tf_of_every_tick_that_the_mcap_ros2_decoder_reads_as_the_truth(bag):
    # /tf and /tf_static decoded by mcap-ros2-support from the schema in the file, against
    # the truth topics rosbags reads, and the ETS-VI plant's APM mounting (the dynamics' plant)
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from apcs_bags.frames import rotate
    from apcs_dynamics.plant import load_plant

    tf, static = {}, []
    with open(bag / _metadata(bag)['relative_file_paths'][0], 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for schema, channel, message, ros in reader.iter_decoded_messages(
                topics=['/tf', '/tf_static']):
            assert schema.name == 'tf2_msgs/msg/TFMessage'
            if channel.topic == '/tf_static':
                static.append(ros)
            else:
                assert message.log_time not in tf            # one /tf per tick
                tf[message.log_time] = {t.child_frame_id: t for t in ros.transforms}
    truth = {}
    for topic, stamp, msg in read_messages(bag, ['/apcs/truth/attitude', '/apcs/truth/apm',
                                                 '/apcs/truth/beam']):
        truth.setdefault(stamp, {})[topic.rsplit('/', 1)[1]] = msg
    assert set(tf) == set(truth) and len(tf) > 200
    sub = load_plant(REPO / 'ros2_ws/config/plants/ets6.yaml').subreflector
    (mount,) = [t for m in static for t in m.transforms]
    assert len(static) == 1 and (mount.header.frame_id, mount.child_frame_id) == ('body', 'apm')
    p = mount.transform.translation
    np.testing.assert_allclose((p.x, p.y, p.z),
                               sub.boom_origin_B + sub.boom_dcm_BA @ sub.tip_position)
    for stamp, frames in tf.items():
        att = truth[stamp]['attitude'].quaternion
        body = frames['body']
        assert body.header.frame_id == 'reference'
        assert (body.header.stamp.sec * 10**9 + body.header.stamp.nanosec) == stamp
        r = body.transform.rotation
        assert (r.x, r.y, r.z, r.w) == pytest.approx((att.x, att.y, att.z, att.w), abs=1e-15)
        apm = truth[stamp]['apm']
        angles = dict(zip(apm.name, apm.position))
        r = frames['subreflector'].transform.rotation
        x = rotate((r.x, r.y, r.z, r.w), (1.0, 0.0, 0.0))    # x turned by apm_az about y
        assert x[2] == pytest.approx(-math.sin(angles['apm_az']), abs=1e-9)
        # the beam frame's z axis in the reference frame: the beam angles (small)
        r = frames['beam'].transform.rotation
        z = rotate((att.x, att.y, att.z, att.w), rotate((r.x, r.y, r.z, r.w), (0, 0, 1)))
        beam = truth[stamp]['beam'].vector
        assert (-z[1], z[0]) == pytest.approx((beam.x, beam.y), abs=1e-9)
