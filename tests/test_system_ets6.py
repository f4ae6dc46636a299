"""The default ETS-VI system on real topics, real processes and real Fast DDS.

One recorded 40 s run of ros2_ws/config/systems/ets6.yaml (a 0.05 deg ADCS step at 1 s, 1 N m
for 0.4 s about body x at 10 s) serves the contract and closed-loop tests; shorter runs compare process,
composed and two-host runs for bit-for-bit equality."""

import math
import os
import re
import signal
import subprocess
import threading
import time

import pytest

from apcs_bags.bag import read_raw
from apcs_bags.pointing import load_series, pointing_figures
from launching import BIN, REPO, domain_id, launch, read_bag

SYSTEM = REPO / 'ros2_ws/config/systems/ets6.yaml'
NS = '/apcs'
MS = 1_000_000
PERIODS_MS = {  # topic -> period [ms] in the default system
    '/clock': 10, 'truth/attitude': 10, 'truth/rate': 10, 'truth/apm': 10, 'truth/beam': 10,
    'truth/modes': 10, 'sensors/attitude': 100, 'sensors/gyro': 10, 'sensors/rf': 10,
    'sensors/apm': 10, 'acs/torque': 100, 'adcs/torque': 10, 'adcs/command': 10,
    'disturbance/torque': 10}
TYPES = {
    '/clock': 'rosgraph_msgs/msg/Clock', 'truth/attitude': 'geometry_msgs/msg/QuaternionStamped',
    'truth/rate': 'geometry_msgs/msg/Vector3Stamped', 'truth/apm': 'sensor_msgs/msg/JointState',
    'truth/beam': 'geometry_msgs/msg/Vector3Stamped', 'truth/modes': 'std_msgs/msg/Float64MultiArray',
    'sensors/attitude': 'geometry_msgs/msg/Vector3Stamped', 'sensors/gyro': 'sensor_msgs/msg/Imu',
    'sensors/rf': 'geometry_msgs/msg/Vector3Stamped', 'sensors/apm': 'sensor_msgs/msg/JointState',
    'acs/torque': 'geometry_msgs/msg/Vector3Stamped', 'adcs/torque': 'sensor_msgs/msg/JointState',
    'adcs/command': 'geometry_msgs/msg/Vector3Stamped',
    'disturbance/torque': 'geometry_msgs/msg/Vector3Stamped',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray'}
DETERMINISTIC = [t for t in PERIODS_MS]          # every stream but /diagnostics (wall times)
DURATION = 40.0


def full(topic):
    return topic if topic.startswith('/') else f'{NS}/{topic}'


@pytest.fixture(scope='module')
def default_run(tmp_path_factory):
    bag = tmp_path_factory.mktemp('ets6') / 'bag'
    run = launch(SYSTEM, '--duration', str(DURATION), record=bag, timeout=240)
    assert run.returncode == 0, run.output[-5000:]
    return run


@pytest.fixture(scope='module')
def reference_run(tmp_path_factory):
    bag = tmp_path_factory.mktemp('ets6_ref') / 'bag'
    run = launch(SYSTEM, '--duration', '8', record=bag, timeout=180)
    assert run.returncode == 0, run.output[-5000:]
    return run


def test_every_topic_of_the_contract_exists_with_its_type(default_run):
    from rosbags.rosbag2 import Reader
    with Reader(default_run.bag) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        counts = {c.topic: c.msgcount for c in reader.connections}
    for topic, msgtype in TYPES.items():
        assert types[full(topic)] == msgtype
        assert counts[full(topic)] > 0, topic


def test_every_stream_has_one_message_per_tick_of_its_rate(default_run):
    bag = read_bag(default_run.bag)
    for topic, period in PERIODS_MS.items():
        stamps = [t for t, _ in bag[full(topic)]]
        expected = list(range(0, int(DURATION * 1000) + 1, period))
        if topic in ('acs/torque', 'adcs/torque', 'adcs/command', 'disturbance/torque',
                     'sensors/attitude', 'sensors/gyro', 'sensors/rf', 'sensors/apm'):
            # the controllers, sensors and scenario answer every tick the dynamics reached;
            # the last one they may answer after the end is not waited for
            assert [s // MS for s in stamps][:len(expected) - 1] == expected[:-1], topic
        else:
            assert [s // MS for s in stamps] == expected, topic


def test_frames_and_units_are_those_of_the_contract(default_run):
    bag = read_bag(default_run.bag)
    frames = {'truth/attitude': 'reference', 'truth/rate': 'body', 'truth/beam': 'beam',
              'acs/torque': 'body', 'disturbance/torque': 'body', 'sensors/rf': 'beam'}
    for topic, frame in frames.items():
        assert {msg.header.frame_id for _, msg in bag[full(topic)]} == {frame}, topic
    apm = bag[full('truth/apm')][-1][1]
    assert list(apm.name) == ['apm_az', 'apm_el']
    assert sorted(bag[full('adcs/torque')][-1][1].name) == ['apm_az', 'apm_el']
    gyro = bag[full('sensors/gyro')][-1][1]
    assert gyro.orientation_covariance[0] == -1
    # radians and N m: the 1 N m pulse is there in N m, and attitudes are small angles in rad
    peak_disturbance = max(abs(msg.vector.x) for _, msg in bag[full('disturbance/torque')])
    assert peak_disturbance == 1.0
    quaternions = [msg.quaternion for _, msg in bag[full('truth/attitude')]]
    assert all(abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1) < 1e-9 for q in quaternions)
    command = max(msg.vector.x for _, msg in bag[full('adcs/command')])
    assert command == pytest.approx(math.radians(0.05), rel=1e-12)
    modes = bag[full('truth/modes')][-1][1]
    assert [d.label for d in modes.layout.dim][0].startswith('xi.')
    assert len(modes.data) == len(modes.layout.dim)


def test_closed_loop_keeps_the_beam_within_0_015_deg_after_the_disturbance(default_run):
    figures = pointing_figures(load_series(default_run.bag))
    (disturbance,) = figures['disturbances']
    assert disturbance['start_s'] == pytest.approx(10.0)
    assert disturbance['duration_s'] == pytest.approx(0.4)
    assert disturbance['peak_error_deg'] < 0.015
    assert disturbance['peak_error_deg'] > 1e-4         # the disturbance did reach the beam


def test_the_0_05_deg_adcs_step_settles_within_5_percent_in_4_s(default_run):
    # criterion: |beam - command| <= 5 % of the step (0.0025 deg) for good, within 4 s
    figures = pointing_figures(load_series(default_run.bag))
    (step,) = figures['steps']
    assert step['time_s'] == pytest.approx(1.0)
    assert step['size_deg'] == pytest.approx(0.05, rel=1e-9)
    assert step['settling_time_s'] is not None and step['settling_time_s'] < 4.0


def assert_same_streams(first_bag, second_bag, duration=8.0):
    """Every deterministic stream identical, byte for byte, up to the end of the run (the
    answers to the very last tick may or may not be recorded before the run stops)."""
    first, second = read_raw(first_bag), read_raw(second_bag)
    for topic in DETERMINISTIC:
        ticks = int(round(duration * 1000)) // PERIODS_MS[topic]      # before the last one
        a, b = first[full(topic)], second[full(topic)]
        assert len(a) >= ticks and len(b) >= ticks, (topic, len(a), len(b), ticks)
        assert a[:ticks] == b[:ticks], topic


def test_two_runs_record_identical_truth_and_command_streams(reference_run, tmp_path):
    again = launch(SYSTEM, '--duration', '8', record=tmp_path / 'bag', timeout=180)
    assert again.returncode == 0, again.output[-5000:]
    assert_same_streams(reference_run.bag, again.bag)


def test_nodes_composed_in_one_process_record_the_same_data(reference_run, tmp_path):
    composed = launch(SYSTEM, '--duration', '8', '--compose', record=tmp_path / 'bag',
                      timeout=180)
    assert composed.returncode == 0, composed.output[-5000:]
    assert 'container' in composed.output
    assert_same_streams(reference_run.bag, composed.bag)


def _final_digest(output):
    found = re.findall(r'final state sha256 ([0-9a-f]{16})', output)
    assert len(found) == 1, output[-3000:]
    return found[0]


def test_composed_nodes_on_the_in_process_bus_end_in_the_same_state(tmp_path):
    # no recorder: everything is in one container, so messages between the nodes go through
    # the in-process bus only (DDS only for outside readers); the result must not change
    apart = launch(SYSTEM, '--duration', '6', timeout=180)
    composed = launch(SYSTEM, '--duration', '6', '--compose', timeout=180)
    assert apart.returncode == 0, apart.output[-5000:]
    assert composed.returncode == 0, composed.output[-5000:]
    assert 'in-process bus, DDS for matched outside readers only' in composed.output
    assert _final_digest(apart.output) == _final_digest(composed.output)


# An ADCS written from docs/LOCKSTEP.md alone (rclpy and standard messages only): at each 10 ms
# tick, once sensors/rf, sensors/apm and adcs/command stamped t have arrived, publish one
# adcs/torque stamped t. Its law is a plain PID per drive axis on the drive-equivalent beam
# error (K_B^-1 (rf - command), K_B from ets6.yaml: apm_az steers beam y, apm_el beam x), with
# the rate from the APM angle difference; the integral removes the offset of the flexure.
REPLACEMENT_ADCS = '''
import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import JointState

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL,
                 history=HistoryPolicy.KEEP_LAST, depth=1000)
PERIOD_NS, DT, K_B = 10_000_000, 0.01, 0.3501642
I_AS, K_P = 0.11256, 0.0111
WN, ZETA = 1.0, 0.7
P = 0.3
KP, KD = I_AS * (WN * WN + 2 * ZETA * WN * P) - K_P, I_AS * (2 * ZETA * WN + P)
KI = I_AS * WN * WN * P

rclpy.init()
node = Node('adcs')
pub = node.create_publisher(JointState, 'adcs/torque', QOS)
inbox = {}
state = {'next': 0, 'last': None, 'integral': {'apm_az': 0.0, 'apm_el': 0.0}}

def stamp(msg):
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec

def offer(name, msg):
    t = stamp(msg)
    if t < state['next'] or t % PERIOD_NS:
        return
    inbox.setdefault(t, {}).setdefault(name, msg)
    while len(inbox.get(state['next'], {})) == 3:
        tick = state['next']
        got = inbox.pop(tick)
        rf, apm, cmd = got['rf'], got['apm'], got['cmd']
        angle = dict(zip(apm.name, apm.position))
        error = {'apm_az': (rf.vector.y - cmd.vector.y) / K_B,
                 'apm_el': (rf.vector.x - cmd.vector.x) / K_B}
        last = state['last'] or angle
        for a in error:
            state['integral'][a] += error[a] * DT
        out = JointState()
        out.header.stamp = rf.header.stamp
        out.name = ['apm_az', 'apm_el']
        out.effort = [-KP * error[a] - KI * state['integral'][a] - KD * (angle[a] - last[a]) / DT
                      for a in out.name]
        pub.publish(out)
        state['last'] = angle
        state['next'] = tick + PERIOD_NS

node.create_subscription(Vector3Stamped, 'sensors/rf', lambda m: offer('rf', m), QOS)
node.create_subscription(JointState, 'sensors/apm', lambda m: offer('apm', m), QOS)
node.create_subscription(Vector3Stamped, 'adcs/command', lambda m: offer('cmd', m), QOS)
try:
    rclpy.spin(node)
except KeyboardInterrupt:
    pass
'''


def test_an_adcs_written_from_the_documented_rule_alone_closes_the_loop(tmp_path):
    import sys
    import yaml
    script = tmp_path / 'my_adcs.py'
    script.write_text(REPLACEMENT_ADCS)
    from apcs_common.resources import resolve_path
    data = yaml.safe_load(SYSTEM.read_text())
    for node in data['nodes']:
        for key in ('plant_file', 'scenario_file'):
            if key in node.get('parameters', {}):
                node['parameters'][key] = str(resolve_path(node['parameters'][key], SYSTEM.parent))
        if 'params_file' in node:
            node['params_file'] = str(resolve_path(node['params_file'], SYSTEM.parent))
        if node['name'] == 'adcs':
            node.update(executable=sys.executable, args=[str(script)])
            node.pop('component', None)
            node.pop('package', None)
            node.pop('params_file', None)
    system = tmp_path / 'system.yaml'
    system.write_text(yaml.safe_dump(data))
    run = launch(system, '--duration', '20', record=tmp_path / 'bag', timeout=240)
    assert run.returncode == 0, run.output[-5000:]
    figures = pointing_figures(load_series(tmp_path / 'bag'))
    (step,) = figures['steps']
    assert step['settling_time_s'] is not None and step['settling_time_s'] < 9.0
    (disturbance,) = figures['disturbances']
    assert disturbance['peak_error_deg'] < 0.015


# Replay: the recorded sensor topics of a run, replayed into a fresh adcs node, give the
# commands of the original run, byte for byte.
INPUTS = ['/apcs/sensors/rf', '/apcs/sensors/apm', '/apcs/adcs/command']


def test_replayed_sensor_streams_drive_a_fresh_adcs_to_the_original_commands(reference_run,
                                                                             tmp_path):
    domain = str(domain_id())
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    adcs = subprocess.Popen([str(BIN / 'apcs-launch'), str(SYSTEM), '--domain-id', domain,
                             '--only', 'adcs', '--record', str(tmp_path / 'bag')],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(adcs.stdout), daemon=True)
    reader.start()
    try:
        # the replay's writers keep no history once it exits: start it once both listen
        deadline = time.monotonic() + 60
        while not (any('recording' in line for line in lines)
                   and any('[adcs]' in line and 'started' in line for line in lines)):
            assert time.monotonic() < deadline and adcs.poll() is None, ''.join(lines)
            time.sleep(0.1)
        replay = subprocess.run(
            [str(BIN / 'apcs-replay'), str(reference_run.bag), '--topics', ','.join(INPUTS),
             '--rate', '4', '--no-clock'], env={**env, 'ROS_DOMAIN_ID': domain},
            capture_output=True, text=True, timeout=120)
        assert replay.returncode == 0, replay.stdout + replay.stderr
        assert 'warning' not in replay.stderr, replay.stderr
        # the replay returns once the ADCS and the recorder have acknowledged every message,
        # i.e. hold them in their readers; on a loaded machine their callbacks can still be
        # behind the 4 x replay (CI once: 719 of the 800 torques, 772 of the APM angles), and
        # the SIGINT would stop them before they got there
        time.sleep(2.0)
    finally:
        adcs.send_signal(signal.SIGINT)
        adcs.wait(timeout=60)
        reader.join(timeout=10)
    output = ''.join(lines)
    original = read_raw(reference_run.bag)['/apcs/adcs/torque']
    replayed = read_raw(tmp_path / 'bag')['/apcs/adcs/torque']
    ticks = 800                      # 8 s at 100 Hz; the last tick may be missing in either
    assert len(replayed) >= ticks, output[-3000:]
    assert replayed[:ticks] == original[:ticks]


def test_the_main_reflector_moves_the_beam_far_less_than_0_001_deg(default_run):
    # paper, Fig. 11: the 3.5 m reflector's share under 1 N m for 0.4 s is far below 0.001 deg
    from apcs_bags.analyze import analyse, load
    data = load(default_run.bag, NS, {})
    figures = analyse(data, plant_file=REPO / 'ros2_ws/config/plants/ets6.yaml')
    share = figures['reflectors']['main_reflector']['peak_deviation_deg']
    assert 1e-6 < share < 0.001
