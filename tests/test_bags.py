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


def test_a_recorder_killed_mid_run_leaves_a_bag_that_salvages_to_a_clean_prefix(tmp_path):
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
    assert not (bag / 'metadata.yaml').exists()
    with pytest.raises(BagError):
        read_raw(bag)
    result = salvage(bag, tmp_path / 'saved')
    assert result.chunks >= 2
    saved = read_raw(tmp_path / 'saved')
    stamps = [TYPESTORE.deserialize_cdr(data, 'geometry_msgs/msg/Vector3Stamped').header.stamp
              for data in saved['/apcs/truth/beam']]
    ticks = [s.sec * 10 ** 9 + s.nanosec for s in stamps]
    assert len(ticks) > 500
    assert ticks == [k * 10_000_000 for k in range(len(ticks))]   # no gap: a clean prefix
