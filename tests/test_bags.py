"""Bags: written and read back with rosbags; a bag cut short is salvaged."""

import subprocess

import numpy as np
import pytest

from apcs_bags.bag import TYPESTORE, BagError, BagWriter, read_raw
from apcs_bags.salvage import salvage
from launching import BIN


def float_array(values):
    msg = TYPESTORE.types['std_msgs/msg/Float64MultiArray']
    layout = TYPESTORE.types['std_msgs/msg/MultiArrayLayout'](dim=[], data_offset=0)
    return bytes(TYPESTORE.serialize_cdr(msg(layout=layout, data=np.asarray(values, float)),
                                         'std_msgs/msg/Float64MultiArray'))


def write_bag(path, count):
    writer = BagWriter(path)
    writer.add_topic('/apcs/truth/modes', 'std_msgs/msg/Float64MultiArray')
    payloads = [float_array(np.arange(100) + k) for k in range(count)]
    for k, payload in enumerate(payloads):
        writer.write('/apcs/truth/modes', k * 10_000_000, payload)
    writer.close()
    return payloads


def test_a_written_bag_reads_back_message_for_message(tmp_path):
    payloads = write_bag(tmp_path / 'bag', 50)
    assert read_raw(tmp_path / 'bag')['/apcs/truth/modes'] == payloads


def test_a_bag_is_never_overwritten(tmp_path):
    write_bag(tmp_path / 'bag', 1)
    with pytest.raises(BagError, match='exists already'):
        BagWriter(tmp_path / 'bag')


def test_a_bag_cut_short_gives_back_every_complete_chunk(tmp_path):
    # 4000 messages of ~850 bytes: about three 1 MiB chunks; cut the file in the last one and
    # drop metadata.yaml, as a killed recorder leaves it
    payloads = write_bag(tmp_path / 'bag', 4000)
    mcap = next((tmp_path / 'bag').glob('*.mcap'))
    data = mcap.read_bytes()
    cut = tmp_path / 'cut'
    cut.mkdir()
    (cut / mcap.name).write_bytes(data[:int(len(data) * 0.8)])
    with pytest.raises(BagError, match='no metadata.yaml'):
        read_raw(cut)
    result = salvage(cut, tmp_path / 'saved')
    saved = read_raw(tmp_path / 'saved')['/apcs/truth/modes']
    assert result.chunks >= 2
    assert 1000 < len(saved) < len(payloads)
    assert saved == payloads[:len(saved)]          # a prefix, every message complete


def test_a_zstd_bag_cut_inside_a_chunk_keeps_exactly_the_chunks_before_the_cut(tmp_path):
    # the mcap library's own reader says which chunks end before the cut and what they hold
    import io

    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader, breakup_chunk
    payloads = write_bag(tmp_path / 'bag', 4000)
    data = (tmp_path / 'bag' / 'bag.mcap').read_bytes()
    stream = io.BytesIO(data)
    ends = []                                   # (end offset, message count) of each chunk
    for record in StreamReader(stream, emit_chunks=True).records:
        if isinstance(record, Chunk):
            assert record.compression == 'zstd'
            ends.append((stream.tell(), sum(type(r).__name__ == 'Message'
                                            for r in breakup_chunk(record))))
    assert len(ends) >= 3
    start_of_last = ends[-2][0] + 1000          # past chunk n-1 and its message index
    for cut_at in (start_of_last + 200, (start_of_last + ends[-1][0]) // 2, ends[-1][0] - 1):
        cut = tmp_path / f'cut{cut_at}.mcap'
        cut.write_bytes(data[:cut_at])
        result = salvage(cut, tmp_path / f'saved{cut_at}')
        whole = [count for end, count in ends if end <= cut_at]
        assert (result.chunks, result.messages) == (len(whole), sum(whole))
        assert read_raw(tmp_path / f'saved{cut_at}')['/apcs/truth/modes'] == \
            payloads[:sum(whole)]


def test_the_salvage_command_reports_what_it_recovered(tmp_path):
    write_bag(tmp_path / 'bag', 3000)
    mcap = next((tmp_path / 'bag').glob('*.mcap'))
    broken = tmp_path / 'broken.mcap'
    broken.write_bytes(mcap.read_bytes()[:-5000])
    run = subprocess.run([str(BIN / 'apcs-bag-salvage'), str(broken), str(tmp_path / 'out')],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert 'complete messages' in run.stdout and '/apcs/truth/modes' in run.stdout
    garbage = tmp_path / 'garbage.mcap'
    garbage.write_bytes(b'not a bag at all')
    bad = subprocess.run([str(BIN / 'apcs-bag-salvage'), str(garbage), str(tmp_path / 'x')],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and 'not an MCAP file' in bad.stderr


def test_a_recorder_killed_mid_run_leaves_a_closed_bag_of_a_clean_prefix(tmp_path):
    # the recorder writes through its writer process (one process per node): SIGKILLed, it
    # leaves the child to close the bag with what it was handed; no salvage needed
    import os
    import signal
    import time

    from launching import REPO, domain_id
    bag = tmp_path / 'live'
    launch = subprocess.Popen(
        [str(BIN / 'apcs-launch'), str(REPO / 'ros2_ws/config/systems/ets6.yaml'),
         '--duration', '120', '--domain-id', str(domain_id()), '--record', str(bag)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:      # wait for two complete 1 MiB chunks
            files = list(bag.glob('*.mcap')) if bag.exists() else []
            if files and files[0].stat().st_size > 2.2 * 2 ** 20:
                break
            time.sleep(0.2)
        else:
            raise AssertionError('the recording did not grow')
        recorder = subprocess.run(['pgrep', '-f', f'apcs-record.*output:={bag}'],
                                  capture_output=True, text=True).stdout.split()
        assert recorder, 'recorder process not found'
        os.kill(int(recorder[0]), signal.SIGKILL)
        output, _ = launch.communicate(timeout=120)
    finally:
        if launch.poll() is None:
            launch.kill()
            launch.communicate()
    assert launch.returncode != 0 and 'recorder exited with status -9' in output
    deadline = time.monotonic() + 30             # the orphaned writer closes the bag
    while not (bag / 'metadata.yaml').exists():
        assert time.monotonic() < deadline, 'the writer process did not close the bag'
        time.sleep(0.1)
    time.sleep(0.5)
    raw = read_raw(bag)
    stamps = [TYPESTORE.deserialize_cdr(data, 'geometry_msgs/msg/Vector3Stamped').header.stamp
              for data in raw['/apcs/truth/beam']]
    ticks = [s.sec * 10 ** 9 + s.nanosec for s in stamps]
    assert len(ticks) > 500
    assert ticks == [k * 10_000_000 for k in range(len(ticks))]   # no gap: a clean prefix


# -- the bag written by a child process (apcs_bags.writer_process) ----------------------------
TOPICS = {'/apcs/truth/modes': 'std_msgs/msg/Float64MultiArray', '/clock': 'rosgraph_msgs/msg/Clock'}


def test_a_bag_written_by_the_writer_process_equals_one_written_inline(tmp_path):
    from apcs_bags.writer_process import FLUSH_BYTES, BagWriterProcess
    from apcs_common import wire
    messages = [('/apcs/truth/modes', k * 10_000_000, float_array(np.arange(100) + k))
                for k in range(3000)]                  # 2.6 MiB: several automatic flushes
    messages += [('/clock', k * 10_000_000, wire.clock(k * 10_000_000)) for k in range(3000)]
    assert sum(len(m[2]) for m in messages) > 2 * FLUSH_BYTES
    inline, child = BagWriter(tmp_path / 'inline'), BagWriterProcess(tmp_path / 'child', 'mcap',
                                                                     TOPICS)
    for topic, msgtype in TOPICS.items():
        inline.add_topic(topic, msgtype)
    for k, message in enumerate(messages):
        inline.write(*message)
        child.write(*message)
        if k % 500 == 0:
            child.flush()
    inline.close()
    child.close()
    assert child.counts == dict(inline.counts) == {'/apcs/truth/modes': 3000, '/clock': 3000}
    assert read_raw(tmp_path / 'child') == read_raw(tmp_path / 'inline')
    with pytest.raises(BagError, match='exists already'):
        BagWriterProcess(tmp_path / 'child', 'mcap', TOPICS)


def test_a_killed_recorder_leaves_the_writer_process_a_closed_bag_of_what_it_was_handed(
        tmp_path):
    script = f'''
import os, signal
import numpy as np
from apcs_bags.writer_process import BagWriterProcess
from test_bags import TOPICS, float_array
writer = BagWriterProcess({str(tmp_path / "bag")!r}, 'mcap', TOPICS)
for k in range(2000):
    writer.write('/apcs/truth/modes', k * 10_000_000, float_array(np.arange(100) + k))
writer.flush()                                # handed over: 2000 messages
writer.write('/apcs/truth/modes', 2000 * 10_000_000, float_array(np.arange(100)))   # buffered
print('handed', flush=True)
os.kill(os.getpid(), signal.SIGKILL)
'''
    import sys
    from pathlib import Path
    result = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                            timeout=120, cwd=Path(__file__).parent)
    assert result.returncode == -9 and 'handed' in result.stdout, result.stderr[-2000:]
    # its standard error is the child's too (read until the child ended): the child, whose
    # counts nobody reads any more, ends without a traceback (BrokenPipeError on its output)
    assert 'Traceback' not in result.stderr and 'Error' not in result.stderr, result.stderr
    import time
    deadline = time.monotonic() + 30             # the orphaned child closes the bag
    while not (tmp_path / 'bag' / 'metadata.yaml').exists():
        assert time.monotonic() < deadline, 'the writer process did not close the bag'
        time.sleep(0.1)
    time.sleep(0.5)
    raw = read_raw(tmp_path / 'bag')
    assert len(raw['/apcs/truth/modes']) == 2000        # all it was handed, not the buffered one
    assert raw['/apcs/truth/modes'][1999] == float_array(np.arange(100) + 1999)


def test_a_writer_process_that_cannot_write_is_an_error_naming_the_bag(tmp_path):
    from apcs_bags.writer_process import BagWriterProcess
    writer = BagWriterProcess(tmp_path / 'bag', 'parquet', TOPICS)    # no such storage
    with pytest.raises(BagError, match=r'bag: the bag writer process (failed|ended) with status 2'):
        for k in range(50_000):
            writer.write('/clock', k, b'\x00\x01\x00\x00' + bytes(8))
        writer.close()


def make_recorder(tmp_path, every=1, **extra):
    import rclpy
    from rclpy.parameter import Parameter

    from apcs_bags.ros.recorder_node import RecorderNode
    from launching import domain_id
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id())
    try:
        node = RecorderNode(context=context, namespace='/apcs', parameter_overrides=[
            Parameter('output', value=str(tmp_path / 'bag')),
            Parameter('headerless_every', value=every), Parameter('writer', value='inline'),
            *(Parameter(name, value=value) for name, value in extra.items())])
    except BaseException:
        rclpy.try_shutdown(context=context)
        raise
    return context, node


def modes_stamps(bag):
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        return sorted((timestamp, bytes(data)) for connection, timestamp, data
                      in reader.messages() if connection.topic == '/apcs/truth/modes')


def test_a_recorder_that_joins_a_running_system_stamps_truth_modes_with_the_latest_clock(
        tmp_path):
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment()
    import rclpy

    from apcs_common import wire
    context, node = make_recorder(tmp_path)
    try:
        tick = 10_000_000
        modes = [float_array([k]) for k in range(3)]
        node._on('/apcs/truth/modes', modes[0], True)     # history of a running system
        for k, mode in ((5, modes[1]), (6, modes[2])):
            node._on('/clock', wire.clock(k * tick), False)
            node._on('/apcs/truth/modes', mode, True)
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    # no pairing by count (its first /clock is not t = 0): the latest /clock, never a wait
    assert modes_stamps(tmp_path / 'bag') == [(5 * tick, modes[0]), (5 * tick, modes[1]),
                                              (6 * tick, modes[2])]


def test_an_invalid_recorder_parameter_leaves_no_bag_behind(tmp_path):
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment()

    from apcs_common.errors import ConfigurationError
    with pytest.raises(ConfigurationError, match='headerless_every 0'):
        make_recorder(tmp_path, every=0)
    assert not (tmp_path / 'bag').exists()
    with pytest.raises(ConfigurationError, match='parameter plant_file: .*nosuch.yaml'):
        make_recorder(tmp_path, plant_file=str(tmp_path / 'nosuch.yaml'))
    assert not (tmp_path / 'bag').exists()


@pytest.mark.parametrize('every', [1, 2])
def test_the_recorder_stamps_truth_modes_with_its_own_clock_whatever_arrives_first(tmp_path,
                                                                                    every):
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment()
    import rclpy

    from apcs_common import wire
    context, node = make_recorder(tmp_path, every)
    try:
        modes = [float_array([k]) for k in range(4)]
        tick = 10_000_000
        clock = lambda k: node._on('/clock', wire.clock(k * tick), False)  # noqa: E731
        mode = lambda k: node._on('/apcs/truth/modes', modes[k], True)     # noqa: E731
        # DDS may deliver a truth/modes message before or after the /clock published with it
        events = [lambda: mode(0), lambda: clock(0), lambda: clock(1), lambda: mode(1),
                  lambda: mode(2), lambda: clock(2), lambda: clock(3)]
        events += [lambda k=k: clock(k) for k in range(4, 7)] + [lambda: mode(3)]
        for event in events:
            event()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    assert modes_stamps(tmp_path / 'bag') == [(k * every * tick, modes[k]) for k in range(4)]


def test_apcs_launch_pairs_truth_modes_by_the_dynamics_periods_from_every_source(tmp_path):
    from apcs_bringup.check import with_recorder
    from apcs_bringup.system import load_system
    from apcs_common.errors import ConfigurationError
    from launching import write_system
    params = tmp_path / 'dynamics.yaml'
    params.write_text('/**:\n  ros__parameters:\n    clock_period: 0.01\n'
                      '    truth:\n      modes_period: 0.03\n')
    path = write_system(tmp_path / 'system.yaml', [
        {'name': 'dynamics', 'executable': 'apcs-dynamics',
         'component': 'apcs_dynamics.ros.node:DynamicsNode', 'params_file': 'dynamics.yaml'}])

    def every(extra=None, inline=None):
        system = load_system(path)
        if inline:
            import dataclasses
            spec = dataclasses.replace(system.nodes[0], parameters=inline)
            system = dataclasses.replace(system, nodes=(spec,))
        recorder = with_recorder(system, tmp_path / 'bag', 'mcap', extra).nodes[0]
        assert recorder.name == 'recorder'
        return recorder.parameters['headerless_every']
    assert every() == 3                                            # the params file
    assert every(inline={'truth.modes_period': 0.02}) == 2         # the system file wins
    assert every({'dynamics': {'truth.modes_period': '0.05'}}) == 5   # --set wins
    with pytest.raises(ConfigurationError, match='whole multiple'):
        every({'dynamics': {'truth.modes_period': '0.015'}})


def test_apcs_replay_of_a_recorded_bag_leaves_out_the_tf_topics_it_cannot_publish(tmp_path):
    # tf2_msgs has no PyPI wheel: rclpy cannot publish the recorder's /tf and /tf_static
    import os

    from apcs_bags import frames
    from apcs_common import wire
    from launching import domain_id
    writer = BagWriter(tmp_path / 'bag')
    writer.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    for topic in (frames.TF_TOPIC, frames.TF_STATIC_TOPIC):
        writer.add_topic(topic, frames.TF_TYPE)
    writer.write(frames.TF_STATIC_TOPIC, 0, frames.static_tf())
    for k in range(5):
        writer.write('/clock', k * 10_000_000, wire.clock(k * 10_000_000))
        writer.write(frames.TF_TOPIC, k * 10_000_000,
                     frames.tick_tf(k * 10_000_000, attitude=(0.0, 0.0, 0.0, 1.0)))
    writer.close()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id()))
    run = subprocess.run([str(BIN / 'apcs-replay'), str(tmp_path / 'bag'), '--rate', '0',
                          '--no-clock', '--remap', '/clock:=/tf_replay/clock'],
                         capture_output=True, text=True, timeout=120, env=env)
    assert run.returncode == 0, run.stderr
    assert 'not replaying /tf, /tf_static' in run.stderr and 'Traceback' not in run.stderr
    assert run.stdout.strip().endswith(f'published 5 messages from {tmp_path / "bag"}')
    named = subprocess.run([str(BIN / 'apcs-replay'), str(tmp_path / 'bag'), '--topics', '/tf'],
                           capture_output=True, text=True, timeout=120, env=env)
    assert named.returncode == 2 and "topic '/tf'" in named.stderr and 'cannot be imported' \
        in named.stderr


# A reader of one topic, in its own process: prints 'ready' once it subscribes, then the count
# of messages received after each one; it ends after 60 s or at SIGINT.
READER = r'''
import sys, time
import rclpy
from std_msgs.msg import Float64MultiArray
from apcs_common.ros.qos import LOCKSTEP_QOS
rclpy.init()
node = rclpy.create_node('slow_reader')
count = [0]
def got(_msg):
    count[0] += 1
    print(count[0], flush=True)
node.create_subscription(Float64MultiArray, sys.argv[1], got, LOCKSTEP_QOS, raw=True)
print('ready', flush=True)
end = time.monotonic() + 60
try:
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.1)
except KeyboardInterrupt:
    pass
'''


@pytest.mark.parametrize('stopped', [False, True])
def test_apcs_replay_ends_once_its_readers_acknowledged_every_message(tmp_path, stopped):
    # before, it left 0.5 s after the last message: a reader further behind (a loaded machine)
    # lost the rest with the writer, silently. A reader that takes nothing more (here
    # SIGSTOPped once it got the first message) is named after ACKED_S (2 s here), and the
    # replay ends all the same
    import os
    import signal
    import sys
    from pathlib import Path

    from launching import domain_id
    writer = BagWriter(tmp_path / 'bag')
    writer.add_topic('/ack/modes', 'std_msgs/msg/Float64MultiArray')
    for k in range(200):
        writer.write('/ack/modes', k * 10_000_000, float_array(np.arange(100) + k))
    writer.close()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id()))
    reader = subprocess.Popen([sys.executable, '-c', READER, '/ack/modes'], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    replay = None
    try:
        assert reader.stdout.readline().strip() == 'ready', reader.stderr.read()
        # a reader acknowledges at the writer's next heartbeat (Fast DDS: every 3 s), so the
        # healthy reader gets the default ACKED_S, 10 s, the stopped one 2 s
        script = ('import sys; from apcs_bags.ros import replay_node; '
                  f'replay_node.ACKED_S = {2.0 if stopped else 10.0}; '
                  'sys.exit(replay_node.main(sys.argv[1:]))')
        replay = subprocess.Popen([sys.executable, '-c', script, str(tmp_path / 'bag'),
                                   '--rate', '1', '--no-clock'], stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True, env=env,
                                  cwd=Path(__file__).parent)
        counts = [int(reader.stdout.readline())]         # 2 s of messages: the first came
        if stopped:
            reader.send_signal(signal.SIGSTOP)
        else:
            for line in reader.stdout:
                counts.append(int(line))
                if counts[-1] == 200:
                    break
        out, err = replay.communicate(timeout=120)
        assert replay.returncode == 0 and 'Traceback' not in err, err
        assert out.strip().endswith(f'published 200 messages from {tmp_path / "bag"}'), out
        if stopped:
            assert ('apcs-replay: warning: a reader of /ack/modes had not acknowledged every '
                    'message 2 s after the last one') in err, err
        else:
            assert err == '' and counts == list(range(1, 201)), (err, counts[-3:])
    finally:
        if replay is not None and replay.poll() is None:
            replay.kill()
            replay.communicate()
        if stopped:
            reader.send_signal(signal.SIGCONT)
        reader.kill()
        reader.communicate()
