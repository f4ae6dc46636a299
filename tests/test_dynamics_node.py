"""The dynamics node on real topics with a controller written from docs/LOCKSTEP.md alone:
lock-step, missing and dead controllers, bad commands."""

import os
import sys
import textwrap

import numpy as np
import pytest
import yaml

from apcs_dynamics.plant import Plant
from apcs_dynamics.simulator import Simulator
from launching import REPO, dynamics_node, launch, read_bag, write_system

# A controller written from docs/LOCKSTEP.md alone: RELIABLE + TRANSIENT_LOCAL, depth 1000;
# at each tick of its period, once the message stamped t has arrived on its input, publish one
# command stamped t. Its input here is truth/rate (any topic works); it commands a constant
# torque about z, with faults on request: NaN or out-of-range values at given ticks, dying.
CONTROLLER = textwrap.dedent('''
    import math, sys
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
    from geometry_msgs.msg import Vector3Stamped

    period, torque, nan_at, huge_at, die_after, mute_after = (float(a) for a in sys.argv[1:7])
    mark = sys.argv[7] if len(sys.argv) > 7 else ''   # a file created once t >= 1 s
    qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     history=HistoryPolicy.KEEP_LAST, depth=1000)
    rclpy.init()
    node = Node('acs', namespace='/apcs')
    pub = node.create_publisher(Vector3Stamped, 'acs/torque', qos)
    period_ns = round(period * 1e9)
    state = {'next': 0}

    def on_rate(msg):
        t = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        if t != state['next']:
            return                      # between ticks, or already answered
        if t > die_after * 1e9:
            raise SystemExit(0)
        if t > mute_after * 1e9:
            return                      # alive, subscribed, but silent
        if mark and t >= 10**9:
            open(mark, 'a').close()
        out = Vector3Stamped()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = 'body'
        value = torque
        if abs(t - nan_at * 1e9) < 1: value = math.nan
        if abs(t - huge_at * 1e9) < 1: value = 1.0e6
        out.vector.z = value
        pub.publish(out)
        state['next'] = t + period_ns

    node.create_subscription(Vector3Stamped, 'truth/rate', on_rate, qos)
    try:
        rclpy.spin(node)
    except (SystemExit, KeyboardInterrupt):
        pass
''')


def controller_node(tmp_path, period=0.1, torque=0.01, nan_at=-1.0, huge_at=-1.0,
                    die_after=1e9, mute_after=1e9, mark=''):
    script = tmp_path / 'controller.py'
    script.write_text(CONTROLLER)
    return {'name': 'acs', 'executable': sys.executable, 'parameters': {},
            'args': [str(script), *(str(v) for v in (period, torque, nan_at, huge_at, die_after,
                                                     mute_after, mark))]}


def acs_system(tmp_path, controller=True, on_node_exit='stop', **dynamics):
    nodes = [dynamics_node('apparatus1.yaml', input_topics=['acs/torque'], input_periods=[0.1],
                           input_limits=[5.0], **dynamics)]
    if controller:
        nodes.append(controller if isinstance(controller, dict) else controller_node(tmp_path))
    return write_system(tmp_path / 'system.yaml', nodes, on_node_exit=on_node_exit)


def expected_rates(torque_z, duration):
    """The same plant and constant torque integrated by the core alone, every 10 ms."""
    sim = Simulator(Plant.from_file(REPO / 'ros2_ws/config/plants/apparatus1.yaml'), 1_000_000)
    sim.set_input('T_ctrl', np.array([0.0, 0.0, torque_z]))
    rates = [sim.truth().rate[2]]
    for _ in range(int(round(duration / 0.01))):
        sim.advance(10)
        rates.append(sim.truth().rate[2])
    return np.array(rates)


def rates_of(bag):
    return np.array([msg.vector.z for _, msg in bag['/apcs/truth/rate']])


def test_lockstep_run_matches_the_core_bit_for_bit(tmp_path):
    run = launch(acs_system(tmp_path), '--duration', '2', record=tmp_path / 'bag')
    assert run.returncode == 0, run.output
    bag = read_bag(run.bag)
    stamps = [t for t, _ in bag['/apcs/truth/rate']]
    assert stamps == [k * 10_000_000 for k in range(201)]
    np.testing.assert_array_equal(rates_of(bag), expected_rates(0.01, 2.0))
    assert [t for t, _ in bag['/apcs/acs/torque']] == [k * 100_000_000 for k in range(21)]


def test_a_controller_that_never_starts_is_reported_and_the_run_stops(tmp_path):
    system = acs_system(tmp_path, controller=False, on_timeout='stop', startup_timeout=2.0)
    run = launch(system, '--duration', '2', timeout=60)
    assert run.returncode != 0
    assert 'no message on /apcs/acs/torque stamped 0.000000 s within 2 s' in run.output
    assert 'dynamics exited with status 3' in run.output


def test_with_a_recorder_a_controller_that_never_starts_is_named_not_the_recorder(tmp_path):
    system = acs_system(tmp_path, controller=False, on_timeout='stop', startup_timeout=3.0)
    run = launch(system, '--duration', '2', record=tmp_path / 'bag', timeout=60)
    assert 'no message on /apcs/acs/torque stamped 0.000000 s within 3 s' in run.output
    assert 'did not subscribe' not in run.output     # the recorder did
    assert 'dynamics exited with status 3' in run.output and run.returncode == 1, run.output


def test_a_controller_that_dies_is_reported_within_its_timeout_and_the_run_holds(tmp_path):
    controller = controller_node(tmp_path, die_after=0.95)
    system = acs_system(tmp_path, controller=controller, on_node_exit='continue',
                        on_timeout='hold', input_timeout=1.0)
    run = launch(system, '--duration', '2', record=tmp_path / 'bag', timeout=90)
    assert 'acs exited with status 0' in run.output
    assert 'no message on /apcs/acs/torque stamped 1.000000 s within 1 s (wall); hold' \
        in run.output
    assert run.returncode != 0                  # a node died, even though the run completed
    bag = read_bag(run.bag)
    # the last command (0.01 N m) was held: the truth is that of a constant torque
    np.testing.assert_array_equal(rates_of(bag), expected_rates(0.01, 2.0))
    errors = [status.message for _, msg in bag['/diagnostics'] for status in msg.status
              if status.level == 2]
    assert any('/apcs/acs/torque' in text for text in errors)


def test_a_controller_lost_for_good_with_hold_ends_the_run_with_a_non_zero_status_naming_it(
        tmp_path):
    controller = controller_node(tmp_path, mute_after=0.95)       # alive but silent
    system = acs_system(tmp_path, controller=controller, on_timeout='hold', input_timeout=1.0)
    run = launch(system, '--duration', '2', record=tmp_path / 'bag', timeout=90)
    assert 'no message on /apcs/acs/torque stamped 1.000000 s within 1 s (wall); hold' \
        in run.output
    assert ('end_time 2.000000 s reached, but the run is incomplete: /apcs/acs/torque lost at '
            '1.000000 s and never came back') in run.output
    assert 'dynamics exited with status 4' in run.output and run.returncode == 1, run.output
    bag = read_bag(run.bag)                    # the run itself went on with the held value
    np.testing.assert_array_equal(rates_of(bag), expected_rates(0.01, 2.0))


@pytest.mark.parametrize('fault, text', [('nan_at', 'is not finite'),
                                         ('huge_at', 'exceeds the limit 5')])
def test_nan_and_out_of_range_commands_are_rejected_reported_and_not_integrated(tmp_path, fault,
                                                                                text):
    controller = controller_node(tmp_path, **{fault: 0.5})
    run = launch(acs_system(tmp_path, controller=controller), '--duration', '1',
                 record=tmp_path / 'bag')
    assert run.returncode == 0, run.output
    assert 'rejected /apcs/acs/torque stamped 0.500000 s' in run.output and text in run.output
    bag = read_bag(run.bag)
    np.testing.assert_array_equal(rates_of(bag), expected_rates(0.01, 1.0))


def test_a_sqlite3_recording_reads_back_like_an_mcap_one(tmp_path):
    run = launch(acs_system(tmp_path), '--duration', '1', '--storage', 'sqlite3',
                 record=tmp_path / 'bag')
    assert run.returncode == 0, run.output
    assert list((tmp_path / 'bag').glob('*.db3'))
    bag = read_bag(run.bag)
    assert [t for t, _ in bag['/apcs/truth/rate']] == [k * 10_000_000 for k in range(101)]


def test_sigterm_to_a_running_system_stops_it_and_closes_the_bag(tmp_path):
    import signal
    import subprocess
    import time

    from launching import BIN, domain_id
    mark = tmp_path / 'one-second'
    system = acs_system(tmp_path, controller=controller_node(tmp_path, mark=str(mark)))
    process = subprocess.Popen([str(BIN / 'apcs-launch'), str(system), '--domain-id',
                                str(domain_id()), '--record', str(tmp_path / 'bag')],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        # no end_time: it would run for ever. Stopped once the controller has seen t = 1 s
        # (a fixed wall-clock wait saw only t = 0 on a loaded machine: still starting)
        deadline = time.monotonic() + 120
        while not mark.exists():
            assert time.monotonic() < deadline and process.poll() is None, 'no progress'
            time.sleep(0.1)
        process.send_signal(signal.SIGTERM)
        output, _ = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert 'SIGTERM: stopping every node' in output
    assert process.returncode == 0, output[-3000:]
    assert (tmp_path / 'bag' / 'metadata.yaml').exists()     # closed properly
    stamps = [t for t, _ in read_bag(tmp_path / 'bag')['/apcs/truth/rate']]
    assert len(stamps) > 50 and stamps == [k * 10_000_000 for k in range(len(stamps))]


# An observer that reports its progress slowly: for each /clock message it sleeps, then
# publishes the same time on observer/progress; it prints the largest lead of /clock over the
# progress it had reported when the message came.
SLOW_OBSERVER = textwrap.dedent('''
    import time
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
    from rosgraph_msgs.msg import Clock

    qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     history=HistoryPolicy.KEEP_LAST, depth=1000)
    rclpy.init()
    node = Node('observer', namespace='/apcs')
    pub = node.create_publisher(Clock, 'observer/progress', qos)
    state = {'reported': 0, 'lead': 0}

    def on_clock(msg):
        t = msg.clock.sec * 10**9 + msg.clock.nanosec
        state['lead'] = max(state['lead'], t - state['reported'])
        time.sleep(0.004)
        pub.publish(msg)
        state['reported'] = t
        print(f'max lead {state["lead"]}', flush=True)

    node.create_subscription(Clock, '/clock', on_clock, qos)
    try:
        rclpy.spin(node)
    except (SystemExit, KeyboardInterrupt):
        pass
''')


def test_a_slow_observer_holds_the_run_within_its_progress_window(tmp_path):
    script = tmp_path / 'observer.py'
    script.write_text(SLOW_OBSERVER)
    observer = {'name': 'observer', 'executable': sys.executable, 'parameters': {},
                'args': [str(script)]}
    system = write_system(tmp_path / 'system.yaml', [
        dynamics_node('apparatus1.yaml', input_topics=['acs/torque'], input_periods=[0.1],
                      input_limits=[5.0], progress_topics=['observer/progress'],
                      progress_window=0.05, end_time=1.0),
        controller_node(tmp_path), observer])
    run = launch(system, timeout=120)
    assert run.returncode == 0, run.output[-3000:]
    import re
    held = re.search(r'held (\d+) times \(([0-9.]+) s\) by \[.observer/progress.\]', run.output)
    assert held and int(held.group(1)) > 0, run.output[-3000:]
    leads = [int(v) for v in re.findall(r'max lead (\d+)', run.output)]
    assert leads, run.output[-3000:]
    # /clock t is published only once t - 10 ms was within the window of the reported progress
    assert max(leads) <= 50_000_000 + 10_000_000


def test_with_sim_time_the_dynamics_sets_its_own_clock_instead_of_taking_its_clock_back():
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment()
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from apcs_common import wire
    from apcs_dynamics.ros.node import DynamicsNode
    from launching import domain_id
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id())
    try:
        node = DynamicsNode(context=context, parameter_overrides=[
            Parameter('use_sim_time', value=True),
            Parameter('plant_file', value=str(REPO / 'ros2_ws/config/plants/apparatus1.yaml')),
            Parameter('input_topics', Parameter.Type.STRING_ARRAY, ['disturbance/torque']),
            Parameter('input_periods', value=[0.01]), Parameter('input_limits', value=[1.0])])
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        executor.spin_once(timeout_sec=0.1)
        readers = {info.node_name for info in node.get_subscriptions_info_by_topic('/clock')}
        assert 'dynamics' not in readers             # no subscription to its own /clock
        assert node.get_clock().ros_time_is_active
        assert node.get_clock().now().nanoseconds == 0    # t = 0 published, clock set
        for t in (0, 10_000_000, 20_000_000):     # the inputs of 0, 10, 20 ms: on to 30 ms
            node._on_message('disturbance/torque', wire.vector3_stamped(t, 'body', (0, 0, 0)))
        assert node.core.t_ns == 30_000_000               # /clock every 10 ms
        assert node.get_clock().now().nanoseconds == 30_000_000
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


# A node with a pure core (so apcs-launch knows its stream and period) that answers each
# truth/rate tick with sensors/rf stamped t, but takes `delay` wall seconds per message: no
# one in the run waits for it, so it falls further and further behind /clock.
SLOW_CORE = textwrap.dedent('''
    import time
    from apcs_common import wire
    from apcs_common.core import TickCore

    class SlowEcho(TickCore):
        NAME = 'echo'

        def __init__(self, params, name=None, namespace='/'):
            super().__init__(name, namespace)
            self.delay = params.get('delay', 0.0, 'wall time per message', 's')
            self.tick_on(0.01, {'truth/rate': ('geometry_msgs/msg/Vector3Stamped',
                                               lambda view: view.vector.z, 0.0)})
            self.outputs = {'sensors/rf': 'geometry_msgs/msg/Vector3Stamped'}
            self.output_periods = {'sensors/rf': self.period_ns}

        def compute(self, t_ns, values):
            time.sleep(self.delay)
            return [('sensors/rf', wire.vector3_stamped(t_ns, 'body',
                                                        [0.0, 0.0, values['truth/rate']]))]
''')
SLOW_NODE = textwrap.dedent('''
    import sys
    import time
    time.sleep(float(sys.argv.pop(1)))        # a node that takes this long to start [s]
    from apcs_common.ros.core_node import CoreNode, main_of
    from slow_echo import SlowEcho

    class SlowEchoNode(CoreNode):
        CORE = SlowEcho
        NAMESPACE = '/apcs'

    sys.exit(main_of(SlowEchoNode)())
''')


def test_the_recording_waits_for_a_stream_that_starts_late_and_lags_behind_the_clock(
        tmp_path, monkeypatch):
    from apcs_bags.ros.recorder_node import STALL_S
    (tmp_path / 'slow_echo.py').write_text(SLOW_CORE)
    (tmp_path / 'slow_node.py').write_text(SLOW_NODE)
    monkeypatch.setenv('PYTHONPATH', os.pathsep.join(
        [str(tmp_path), *filter(None, [os.environ.get('PYTHONPATH')])]))
    # no input of the dynamics comes from it: only the run's wait for all its nodes at t = 0
    # keeps the run (and the recorder, which gives up a stream with no publisher STALL_S after
    # t = 0 is left) from leaving without it (CI once saw a loaded machine start it so late)
    echo = {'name': 'echo', 'executable': sys.executable, 'core': 'slow_echo:SlowEcho',
            'args': [str(tmp_path / 'slow_node.py'), str(STALL_S + 1.0)],
            'parameters': {'delay': 0.02}}
    system = acs_system(tmp_path)
    nodes = yaml.safe_load(system.read_text())['nodes'] + [echo]
    system = write_system(tmp_path / 'slow.yaml', nodes)
    run = launch(system, '--duration', '1', record=tmp_path / 'bag', timeout=120)
    assert run.returncode == 0, run.output[-4000:]
    bag = read_bag(run.bag)
    # 101 ticks of 20 ms each: 2 s of wall time behind a run that computes 1 s in a fraction
    # of that; every one is in the bag, equal to the truth it echoes
    assert [t for t, _ in bag['/apcs/sensors/rf']] == [k * 10_000_000 for k in range(101)], \
        run.output[-4000:]
    np.testing.assert_array_equal([msg.vector.z for _, msg in bag['/apcs/sensors/rf']],
                                  rates_of(bag))
