"""One lock-step engine, three transports: the same run, byte for byte, whether the nodes are
one process each over DDS, composed in one process on the in-process bus, or their pure cores
in one loop without middleware (``apcs-launch --engine inprocess``).

For the default ETS-VI system and the apparatus-2 step system, 20 s each: every recorded
lock-step stream (all but /diagnostics, whose texts carry wall times) is compared message for
message, stamps and CDR bytes, and the final state digests are compared. Over DDS the answers
to the very last tick may or may not be recorded before the run stops; the in-process engine
always has them (it delivers everything before it ends), so it must hold exactly one message
per tick of every stream."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from apcs_bags.bag import read_raw
from launching import BIN, REPO, launch, write_system

DURATION = 20.0
SYSTEMS = {
    'ets6': REPO / 'ros2_ws/config/systems/ets6.yaml',
    'apparatus2_step': REPO / 'ros2_ws/config/systems/apparatus2_step.yaml',
}
TRANSPORTS = {'processes': (), 'composed': ('--compose',), 'inprocess': ('--engine', 'inprocess')}
MS = 1_000_000


def digest(output: str) -> str:
    found = re.findall(r'final state sha256 ([0-9a-f]{16})', output)
    assert len(found) == 1, output[-3000:]
    return found[0]


@pytest.fixture(scope='module', params=sorted(SYSTEMS))
def runs(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(request.param)
    out = {}
    for transport, args in TRANSPORTS.items():
        run = launch(SYSTEMS[request.param], '--duration', str(DURATION), *args,
                     record=folder / transport, timeout=300)
        assert run.returncode == 0, (transport, run.output[-5000:])
        out[transport] = run
    return request.param, out


def streams(bag):
    return {topic: messages for topic, messages in read_raw(bag).items()
            if topic != '/diagnostics'}


def periods(stream_stamps):
    return {b - a for a, b in zip(stream_stamps, stream_stamps[1:])}


def test_the_three_transports_record_the_same_streams_byte_for_byte(runs):
    name, by_transport = runs
    reference = streams(by_transport['inprocess'].bag)
    end = int(DURATION * 1e9)
    assert len(reference) >= 8, sorted(reference)
    from apcs_bags.bag import header_stamp, iter_raw
    stamps = {}
    for topic, _, stamp, _ in iter_raw(by_transport['inprocess'].bag):
        stamps.setdefault(topic, []).append(stamp)
    assert stamps['/tf_static'] == [0]              # once, at the start (docs/BAGS.md)
    for topic, messages in reference.items():
        if topic == '/tf_static':
            continue
        # exactly one message per tick, 0 .. end, in the engine's bag
        period, = periods(stamps[topic])
        assert stamps[topic] == list(range(0, end + 1, period)), topic
    for transport in ('processes', 'composed'):
        other = streams(by_transport[transport].bag)
        assert sorted(other) == sorted(reference), transport
        assert other['/tf_static'] == reference['/tf_static'], (name, transport)
        for topic, messages in reference.items():
            if topic == '/tf_static':
                continue
            period = stamps[topic][1] - stamps[topic][0]
            ticks = end // period               # every tick before the last one
            assert len(other[topic]) >= ticks, (transport, topic, len(other[topic]))
            assert other[topic][:ticks] == messages[:ticks], (name, transport, topic)
            assert other[topic] == messages[:len(other[topic])], (name, transport, topic)
    assert header_stamp(reference[next(t for t in reference if t.endswith('/clock'))][-1]) \
        == end


def test_the_three_transports_end_in_the_same_state(runs):
    name, by_transport = runs
    digests = {transport: digest(run.output) for transport, run in by_transport.items()}
    assert len(set(digests.values())) == 1, (name, digests)


def test_the_in_process_engine_loads_neither_rclpy_nor_dds(tmp_path):
    code = f'''
import sys
from apcs_bringup.engine import run_inprocess
from apcs_bringup.system import load_system
result = run_inprocess(load_system({str(SYSTEMS["ets6"])!r}), {{"dynamics": {{"end_time": 1.0}}}},
                       record={str(tmp_path / "bag")!r}, log=None)
assert result.exit_code == 0, result.status
loaded = sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rmw", "rpyutils")
                or m.startswith(("rosidl", "rmw_", "_rclpy")) or m.endswith("_msgs"))
print("loaded:", loaded)
'''
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'loaded: []' in result.stdout, result.stdout
    assert (tmp_path / 'bag' / 'metadata.yaml').exists()


def inprocess(*args: str, duration: str = '1'):
    """apcs-launch of the default system on the in-process engine."""
    return launch(SYSTEMS['ets6'], '--duration', duration, '--engine', 'inprocess', *args,
                  timeout=60)


def user_node(tmp_path):
    script = tmp_path / 'my_controller.py'
    script.write_text('import rclpy\n')
    return {'name': 'acs', 'executable': sys.executable, 'args': [str(script)]}


def test_a_node_without_a_pure_core_is_refused_naming_it_and_what_runs_it(tmp_path):
    system = write_system(tmp_path / 'mine.yaml', [
        {'name': 'dynamics', 'executable': 'apcs-dynamics', 'parameters': {
            'plant_file': str(REPO / 'ros2_ws/config/plants/apparatus1.yaml'),
            'input_topics': ['acs/torque'], 'input_periods': [0.1], 'input_limits': [1.0]}},
        user_node(tmp_path)])
    run = launch(system, '--duration', '1', '--engine', 'inprocess', timeout=60)
    assert run.returncode == 2, run.output
    assert "node 'acs'" in run.output and 'has no pure core' in run.output
    # it has no component either, so only one process per node can run it, and the message
    # says so rather than offering --compose
    assert 'run the system as one process per node' in run.output
    assert 'component' in run.output and 'Traceback' not in run.output


def test_a_stated_input_period_that_disagrees_with_its_publisher_is_refused(tmp_path):
    run = inprocess('--set', 'dynamics.input_periods=[0.05, 0.01, 0.01]')
    assert run.returncode == 2, run.output
    assert ("input_periods gives acs/torque a period of 0.05 s, but acs publishes it every "
            "0.1 s") in run.output
    run = launch(SYSTEMS['ets6'], '--duration', '1', '--set', 'acs.period=0.2', timeout=60)
    assert run.returncode == 0, run.output[-3000:]      # derived: the dynamics follows the acs


def test_an_unknown_parameter_is_refused_with_the_closest_name(tmp_path):
    run = inprocess('--set', 'dynamics.stepp=0.001')
    assert run.returncode == 2, run.output
    assert "unknown parameter 'stepp'; did you mean 'step'?" in run.output


def test_an_input_without_publisher_times_out_at_once_in_the_engine(tmp_path):
    spec = {'name': 'dynamics', 'executable': 'apcs-dynamics', 'parameters': {
        'plant_file': str(REPO / 'ros2_ws/config/plants/apparatus1.yaml'),
        'input_topics': ['disturbance/torque'], 'input_limits': [1.0],
        'startup_timeout': 60.0, 'on_timeout': 'stop'}}
    system = write_system(tmp_path / 'alone.yaml', [spec])
    run = launch(system, '--duration', '1', '--engine', 'inprocess', timeout=30)
    assert run.returncode == 1, run.output
    assert ('no message on /apcs/disturbance/torque stamped 0.000000 s within 60 s (wall); '
            'stop') in run.output
    spec['parameters']['on_timeout'] = 'hold'
    system = write_system(tmp_path / 'held.yaml', [spec])
    run = launch(system, '--duration', '1', '--engine', 'inprocess', timeout=30)
    assert 'lost: holding its last valid value' in run.output   # held at zero, as over DDS
    # to the end, but never came back: the run is incomplete, and says so
    assert run.returncode == 1, run.output
    assert ('end_time 1.000000 s reached, but the run is incomplete: /apcs/disturbance/torque '
            'lost at 0.000000 s and never came back') in run.output


def test_in_real_time_the_engine_paces_the_run_and_never_runs_ahead_of_the_wall_clock():
    from apcs_bringup.engine import run_inprocess
    from apcs_bringup.check import derive_input_periods
    from apcs_bringup.system import load_system
    system = load_system(SYSTEMS['ets6'])
    extra = derive_input_periods(system, {'dynamics': {
        'end_time': 1.0, 'mode': 'realtime', 'realtime_factor': 4.0}})
    result = run_inprocess(system, extra, log=None)
    assert result.exit_code == 0, result.status
    assert result.simulated_s == pytest.approx(1.0)
    assert result.wall_s >= 1.0 / 4.0 - 0.01        # paced: never faster than 4 x real time


def test_an_empty_input_periods_means_derived_too(tmp_path):
    run = inprocess('--set', 'acs.period=0.2', '--set', 'dynamics.input_periods=[]')
    assert run.returncode == 0, run.output


def test_a_topic_two_nodes_give_different_types_is_refused(tmp_path):
    run = inprocess('--set', 'scenario.tick_topic=truth/apm')
    assert run.returncode == 2, run.output
    assert ("node 'scenario' takes /apcs/truth/apm as geometry_msgs/msg/Vector3Stamped, but "
            "'dynamics' publishes sensor_msgs/msg/JointState on it") in run.output


def test_a_core_that_publishes_a_topic_it_did_not_declare_is_stopped_naming_it():
    from apcs_bringup.engine import Engine
    from apcs_bringup.system import load_system
    from apcs_common.errors import ConfigurationError
    engine = Engine(load_system(SYSTEMS['ets6']), {'dynamics': {'end_time': 0.5}}, log=None)
    scenario = engine.cores['scenario']
    scenario.outputs = {'adcs/command': 'geometry_msgs/msg/Vector3Stamped'}   # one left out
    engine._names[scenario] = {'adcs/command': '/apcs/adcs/command'}
    with pytest.raises(ConfigurationError, match="node 'scenario' published on "
                                                 "'disturbance/torque', which is not one of"):
        engine.run()


def test_ctrl_c_stops_the_engine_cleanly_with_the_bag_closed(tmp_path):
    import os
    import signal
    import time
    command = [str(BIN / 'apcs-launch'), str(SYSTEMS['ets6']), '--engine',
               'inprocess', '--record', str(tmp_path / 'bag')]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, env={**os.environ, 'PYTHONUNBUFFERED': '1'})
    lines = []
    for line in process.stdout:           # no --duration: it runs until interrupted, once
        lines.append(line)                # its nodes have started (the dynamics' first line)
        if '[dynamics]' in line:
            break
    time.sleep(1.0)
    process.send_signal(signal.SIGINT)
    rest, _ = process.communicate(timeout=60)
    output = ''.join(lines) + rest
    assert process.returncode == 0, output
    assert 'interrupted' in output and 'Traceback' not in output, output
    assert (tmp_path / 'bag' / 'metadata.yaml').exists()
    assert read_raw(tmp_path / 'bag')['/clock']
