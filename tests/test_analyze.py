"""apcs-analyze on bags written in the test with known content (analytic references), and its
errors on bad input."""

import json
import math
import subprocess

import numpy as np

from apcs_bags.bag import TYPESTORE, BagWriter
from launching import BIN

TAU = 0.5          # [s] first-order beam response to the command step
STEP = math.radians(0.05)


def vector3(t_ns, x, y=0.0, z=0.0, frame='beam'):
    types = TYPESTORE.types
    header = types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=t_ns // 10**9, nanosec=t_ns % 10**9),
        frame_id=frame)
    msg = types['geometry_msgs/msg/Vector3Stamped'](
        header=header, vector=types['geometry_msgs/msg/Vector3'](x=x, y=y, z=z))
    return bytes(TYPESTORE.serialize_cdr(msg, 'geometry_msgs/msg/Vector3Stamped'))


def write_step_bag(path, duration=20.0, step_at=2.0):
    writer = BagWriter(path)
    for topic in ('/apcs/truth/beam', '/apcs/adcs/command', '/apcs/disturbance/torque'):
        writer.add_topic(topic, 'geometry_msgs/msg/Vector3Stamped')
    for k in range(int(duration * 100) + 1):
        t = k * 10_000_000
        seconds = k / 100
        beam = 0.0 if seconds < step_at else STEP * (1 - math.exp(-(seconds - step_at) / TAU))
        command = 0.0 if seconds < step_at else STEP
        writer.write('/apcs/truth/beam', t, vector3(t, beam))
        writer.write('/apcs/adcs/command', t, vector3(t, command))
        writer.write('/apcs/disturbance/torque', t, vector3(t, 0.0, frame='body'))
    writer.close()


def analyze(*args):
    return subprocess.run([str(BIN / 'apcs-analyze'), *map(str, args)], capture_output=True,
                          text=True, timeout=120)


def test_step_figures_of_a_first_order_response_match_the_analytic_ones(tmp_path):
    write_step_bag(tmp_path / 'bag')
    run = analyze(tmp_path / 'bag', '--json', '--out', tmp_path / 'out')
    assert run.returncode == 0, run.stderr
    figures = json.loads(run.stdout)
    (step,) = figures['steps']
    assert step['time_s'] == 2.0 and abs(step['size_deg'] - 0.05) < 1e-12
    # 10-90 % rise of 1 - exp(-t/tau) is tau ln 9; within 5 % after tau ln 20; no overshoot
    np.testing.assert_allclose(step['rise_time_s'], TAU * math.log(9), atol=0.011)
    np.testing.assert_allclose(step['settling_time_s'], TAU * math.log(20), atol=0.011)
    assert step['overshoot_percent'] == 0.0
    assert abs(step['steady_state_offset_deg']) < 1e-9
    assert (tmp_path / 'out' / 'analysis.md').read_text().startswith('# Analysis of')
    assert json.loads((tmp_path / 'out' / 'analysis.json').read_text())['steps']
    assert (tmp_path / 'out' / 'pointing_psd.png').read_bytes()[:4] == b'\x89PNG'


def test_bad_inputs_are_named(tmp_path):
    run = analyze(tmp_path / 'nothing')
    assert run.returncode == 2 and 'not a bag' in run.stderr and 'nothing' in run.stderr
    write_step_bag(tmp_path / 'bag', duration=2.0)
    run = analyze(tmp_path / 'bag', '--start', '50', '--end', '60')
    assert run.returncode == 2 and 'no samples between 50.0 s and 60.0 s' in run.stderr
    run = analyze(tmp_path / 'bag', '--excitation', '/apcs/missing:vector.x', '--response',
                  '/apcs/truth/beam:vector.x')
    assert run.returncode == 2 and 'no messages on /apcs/missing' in run.stderr
    run = analyze(tmp_path / 'bag', '--excitation', 'nofield', '--response', 'x:y')
    assert run.returncode == 2 and 'expected TOPIC:FIELD' in run.stderr
    mcap = next((tmp_path / 'bag').glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[:200])       # truncated, metadata.yaml still there
    run = analyze(tmp_path / 'bag')
    assert run.returncode == 2 and str(tmp_path / 'bag') in run.stderr
    assert 'Traceback' not in run.stderr
