"""apcs-analyze on bags written in the test with known content (analytic references), and its
errors on bad input."""

import json
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from apcs_bags.bag import TYPESTORE, BagWriter
from launching import BIN, launch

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


# -- a recorded run of the default system (in-process engine: 14 s simulated in about 1 s) --
REPO = Path(__file__).resolve().parents[1]
PLANT = REPO / 'ros2_ws/config/plants/ets6.yaml'
BUDGET = REPO / 'ros2_ws/config/budgets/ets6.yaml'


@pytest.fixture(scope='module')
def recorded_run(tmp_path_factory):
    bag = tmp_path_factory.mktemp('ets6_inprocess') / 'bag'
    run = launch(REPO / 'ros2_ws/config/systems/ets6.yaml', '--engine', 'inprocess',
                 '--duration', '14', record=bag, timeout=120)
    assert run.returncode == 0, run.output[-3000:]
    return bag


def test_the_parts_of_a_recorded_beam_error_add_up_to_it(recorded_run):
    from apcs_bags.analyze import _load_plant, contributors, load
    from apcs_bags.pointing import _held
    from apcs_sensors.kinds import KINDS

    data = load(recorded_run, '/apcs', {})
    command = _held(data['command'], data['beam'].time)
    parts = contributors(data, command, _load_plant(PLANT))
    # Eq. 24: beam - command = body + (drive - command) + boom + reflectors, sample by sample
    total = sum(parts[k] for k in ('body', 'drive', 'boom', 'reflectors'))
    np.testing.assert_allclose(total, parts['total'], rtol=0, atol=1e-9)
    assert all(np.abs(parts[k]).max() > 1e-7 for k in ('body', 'drive', 'boom', 'reflectors'))
    # the RF sensor's error is its white noise: the standard deviation it was configured with
    sigma = np.degrees(KINDS['rf'].defaults.noise)
    np.testing.assert_allclose(parts['sensor_noise'].std(axis=0), sigma, rtol=0.1)


def test_the_report_of_a_recorded_run_ends_with_its_verdict(recorded_run, tmp_path):
    run = analyze(recorded_run, '--plant', PLANT, '--budget', BUDGET, '--out', tmp_path)
    assert run.returncode == 0, run.stderr
    figures = json.loads((tmp_path / 'analysis.json').read_text())
    text = (tmp_path / 'analysis.md').read_text()
    assert run.stdout.rstrip('\n') == text.rstrip('\n')
    verdict = text[text.index('## Verdict'):]
    assert figures['verdict'] and len(figures['verdict']) == 3
    failed = []
    for v in figures['verdict']:
        index = figures['ecss'][v['contributor']][v['index']][v['axis']]['value_deg']
        assert v['measured_deg'] == index          # JSON keeps the float whole
        assert v['met'] is (index <= v['bound_deg'])
        row = next(line for line in verdict.splitlines() if line.startswith(f'| {v["budget"]} |'))
        assert row.endswith('| NOT met |' if not v['met'] else '| met |')
        if not v['met']:
            failed.append(v['budget'])
    last = text.strip().splitlines()[-1]
    if failed:
        assert last.startswith('**Budget NOT met: ') and all(name in last for name in failed)
    else:
        assert last == 'Every budget is met.'
    # numbers to their meaning: no float written with its 16 digits
    assert not re.search(r'\d\.\d{7,}', text), re.search(r'.*\d\.\d{7,}.*', text).group(0)
    # the observation leaves out the step's transient, up to its settling time
    (step,) = figures['steps']
    excluded = figures['observation']['excluded_transients_s']
    np.testing.assert_allclose(excluded, [[step['time_s'],
                                           step['time_s'] + step['settling_time_s']]])
    assert figures['modal_frequencies_hz'] and figures['plots'] == ['pointing_psd.png',
                                                                    'modes_psd.png']
