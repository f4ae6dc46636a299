"""What a ROS 2 user expects of every apcs node executable (docs/NODES.md), checked on the real
executables:

1. ``--help`` / ``-h`` prints the usage and every parameter, exits 0 without starting ROS, and
   names exactly the parameters the node declares when it runs (its ``list_parameters``).
2. Every parameter is read-only: ``set_parameters`` from another node is refused, with a
   reason, and the value is unchanged.
3. An integer where a double is expected (``-p end_time:=10``, ``step:=1``, a parameter file
   with ``input_timeout: 10``, a list ``[0.1, 1, 0.01]``) is taken, as processes, composed
   (apcs-launch --compose) and from parameter files.
4. A refused configuration reaches /rosout (the node's logger) as well as the console (one
   line, no traceback), and the process exits with status 2.
5. /diagnostics statuses carry the node's real name, and every node republishes its latest
   statuses at each whole second of simulated time, the same on the three transports.

The nodes run as subprocesses on a private domain (``launching.domain_id``); a client node in
this process talks to them through the parameter services and topics.
"""

from __future__ import annotations

import os
import re
import subprocess
import time
from collections import defaultdict
from pathlib import Path

import pytest
import yaml

from apcs_common.environment import ensure_dds_environment

ensure_dds_environment()  # before rclpy loads the RMW

import rclpy  # noqa: E402
from rcl_interfaces.msg import Log, ParameterType, ParameterValue  # noqa: E402
from rcl_interfaces.msg import Parameter as ParameterMsg  # noqa: E402
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

from apcs_common.core import StatusBoard  # noqa: E402
from apcs_common.lockstep import Diagnostic  # noqa: E402
from apcs_common.ros.nodes import BEGIN, END, node_executables, reference  # noqa: E402
from apcs_common.ros.qos import DIAGNOSTICS_QOS  # noqa: E402
from launching import BIN, REPO, domain_id, launch, write_system  # noqa: E402

NODE_EXECUTABLES = {'apcs-dynamics', 'apcs-sensors', 'apcs-acs', 'apcs-adcs', 'apcs-mirror-pd',
                    'apcs-scenario', 'apcs-record', 'apcs-replay', 'apcs-view'}
RCLPY_OWN = {'use_sim_time', 'start_type_description_service'}   # every rclpy node's
PLANTS = REPO / 'ros2_ws/config/plants'
SCENARIO = REPO / 'ros2_ws/config/scenarios/apparatus2_step.yaml'
START_TIMEOUT_S = 30.0
CALL_TIMEOUT_S = 20.0
RESEND_S = 4.0
# the replayed bag's length: the replay must still run when its parameters are asked for,
# after seven other nodes started at once on two cores (the teardown stops it)
REPLAY_S = 40
S = 1_000_000_000
ROSOUT_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL,
                        history=HistoryPolicy.KEEP_LAST, depth=1000)


def child_env(domain: int | str) -> dict[str, str]:
    env = dict(os.environ)
    ensure_dds_environment(env)
    env['ROS_DOMAIN_ID'] = str(domain)
    return env


def help_names(text: str) -> list[str]:
    """The parameter names a --help lists (lines '  name  type ...' after 'parameters')."""
    lines = text.split('parameters (name', 1)[1].splitlines()[1:] if 'parameters (name' in text \
        else []
    return [m.group(1) for m in (re.match(r'^  (\S+)  ', line) for line in lines) if m]


def help_of(executable: str, *args: str, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / executable), *args], capture_output=True, text=True,
                          timeout=60, env=env, cwd=REPO, stdin=subprocess.DEVNULL)


def integer_spelled(declared) -> dict[str, str]:
    """``-p`` texts with integers where the defaults are integral doubles: a double as an
    integer (5.0 -> 5), a list of doubles with its integral entries as integers (a list of
    integers, or a mixed one such as [0, 0.35, 0.35, 0])."""
    out = {}
    for item in declared:
        if item.type == 'double' and float(item.default).is_integer():
            out[item.name] = str(int(item.default))
        elif item.type == 'double[]' and item.default and any(
                float(v).is_integer() for v in item.default):
            out[item.name] = '[' + ', '.join(str(int(v)) if float(v).is_integer() else repr(v)
                                             for v in item.default) + ']'
    return out


# --- 1. the executables and --help ------------------------------------------------------------

def test_the_node_executables_are_the_console_scripts_of_the_ros_subpackages():
    assert set(node_executables()) == NODE_EXECUTABLES


@pytest.mark.parametrize('executable', sorted(NODE_EXECUTABLES))
def test_help_exits_0_without_starting_ros_and_lists_every_parameter(executable):
    # a ROS_DOMAIN_ID that rcl refuses: anything that initialised rclpy would fail
    env = child_env('not-a-number')
    result = help_of(executable, '--help', env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'Traceback' not in result.stdout + result.stderr
    assert result.stdout.startswith('usage: ')
    assert help_of(executable, '-h', env=env).stdout == result.stdout
    node = node_executables()[executable]
    if node is None:                     # apcs-replay: options only
        assert 'declares no ROS parameters' in ' '.join(result.stdout.split())
        return
    declared = node.parameters()[2]
    assert help_names(result.stdout) == [item.name for item in declared]
    for item in declared:               # name, type, unit and default on one line
        unit = f'  [{item.unit}]' if item.unit else ''
        assert re.search(rf'^  {re.escape(item.name)}  {re.escape(item.type)}{re.escape(unit)}'
                         r'  \S', result.stdout, re.M), item


def test_the_same_environment_stops_a_node_that_starts_ros_in_one_line():
    result = subprocess.run([str(BIN / 'apcs-acs')], capture_output=True, text=True, timeout=60,
                            env=child_env('not-a-number'), stdin=subprocess.DEVNULL)
    assert result.returncode == 2, result.stdout + result.stderr
    assert 'Traceback' not in result.stderr
    # refused by apcs before rcl reads it (rcl's own words were 'ROS_DOMAIN_ID is not an
    # integral number'), in one line naming the variable
    assert result.stderr.strip().splitlines()[-1] == (
        "[apcs] error: ROS_DOMAIN_ID='not-a-number': expected an integer 0-232")


def test_help_follows_the_given_values_of_a_parameter_that_shapes_the_others():
    result = help_of('apcs-sensors', '--help', '--ros-args', '-p', 'sensors:=[mirror]')
    names = help_names(result.stdout)
    assert names[0] == 'sensors' and names[1:] and all(n.startswith('mirror.') for n in names[1:])


def test_docs_nodes_md_holds_the_generated_parameter_reference():
    text = (REPO / 'docs/NODES.md').read_text()
    assert BEGIN in text and END in text
    start = text.index(BEGIN)
    assert text[start:text.index(END) + len(END) + 1] == reference(), \
        'docs/NODES.md is out of step: regenerate it with python -m apcs_common.ros.nodes'


# --- the nodes running: parameters, read-only, integers, names -------------------------------

class Client:
    """A node on the private domain, in its own context, with what it has received."""

    def __init__(self, domain: int):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('conventions_client', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.diagnostics = []            # (stamp [ns], status)
        self.rosout: list[Log] = []
        from diagnostic_msgs.msg import DiagnosticArray
        self.node.create_subscription(DiagnosticArray, '/diagnostics', lambda msg: self
                                      .diagnostics.extend((msg.header.stamp.sec * S
                                                           + msg.header.stamp.nanosec, s)
                                                          for s in msg.status), DIAGNOSTICS_QOS)
        self.node.create_subscription(Log, '/rosout', self.rosout.append, ROSOUT_QOS)

    def spin_until(self, condition, timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise AssertionError(f'timed out waiting for {what}')
            self.executor.spin_once(timeout_sec=0.05)

    def call(self, kind, service: str, request):
        """The answer of one service call. A request sent while the server has not yet matched
        the client's answer reader (discovery under load) is lost, not queued: it is sent
        again every RESEND_S (these services are idempotent) until CALL_TIMEOUT_S."""
        client = self.node.create_client(kind, service)
        try:
            self.spin_until(client.service_is_ready, START_TIMEOUT_S, service)
            deadline = time.monotonic() + CALL_TIMEOUT_S
            while True:
                future = client.call_async(request)
                try:
                    self.spin_until(future.done, min(RESEND_S, deadline - time.monotonic()),
                                    f'the answer of {service}')
                    return future.result()
                except AssertionError:
                    client.remove_pending_request(future)
                    if time.monotonic() >= deadline:
                        raise
        finally:
            self.node.destroy_client(client)

    def list_parameters(self, node: str) -> set[str]:
        return set(self.call(ListParameters, f'{node}/list_parameters',
                             ListParameters.Request()).result.names)

    def get_parameters(self, node: str, names: list[str]) -> dict[str, ParameterValue]:
        answer = self.call(GetParameters, f'{node}/get_parameters',
                           GetParameters.Request(names=names))
        return dict(zip(names, answer.values))

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def plain_value(value: ParameterValue):
    kind = value.type
    return {ParameterType.PARAMETER_BOOL: lambda: value.bool_value,
            ParameterType.PARAMETER_INTEGER: lambda: value.integer_value,
            ParameterType.PARAMETER_DOUBLE: lambda: value.double_value,
            ParameterType.PARAMETER_STRING: lambda: value.string_value,
            ParameterType.PARAMETER_BYTE_ARRAY: lambda: list(value.byte_array_value),
            ParameterType.PARAMETER_BOOL_ARRAY: lambda: list(value.bool_array_value),
            ParameterType.PARAMETER_INTEGER_ARRAY: lambda: list(value.integer_array_value),
            ParameterType.PARAMETER_DOUBLE_ARRAY: lambda: list(value.double_array_value),
            ParameterType.PARAMETER_STRING_ARRAY: lambda: list(value.string_array_value),
            }.get(kind, lambda: None)()


def changed(value: ParameterValue) -> ParameterValue:
    """Another value of the same type (a double array for an empty array)."""
    kind = value.type
    if kind == ParameterType.PARAMETER_BOOL:
        return ParameterValue(type=kind, bool_value=not value.bool_value)
    if kind == ParameterType.PARAMETER_INTEGER:
        return ParameterValue(type=kind, integer_value=value.integer_value + 1)
    if kind == ParameterType.PARAMETER_DOUBLE:
        return ParameterValue(type=kind, double_value=value.double_value + 1.0)
    if kind == ParameterType.PARAMETER_STRING:
        return ParameterValue(type=kind, string_value=value.string_value + '_changed')
    if kind == ParameterType.PARAMETER_INTEGER_ARRAY:
        return ParameterValue(type=kind, integer_array_value=[*value.integer_array_value, 1])
    if kind == ParameterType.PARAMETER_STRING_ARRAY:
        return ParameterValue(type=kind, string_array_value=[*value.string_array_value, 'x'])
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                          double_array_value=[*(plain_value(value) or []), 1.0])


def write_clock_bag(path: Path, seconds: int) -> Path:
    from apcs_bags.bag import BagWriter
    from apcs_common import wire
    bag = BagWriter(path, 'mcap')
    bag.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    for k in range(2 * seconds + 1):
        bag.write('/clock', k * S // 2, wire.clock(k * S // 2))
    bag.close()
    return path


def running_specs(tmp: Path) -> dict[str, dict]:
    """key -> {executable, node (fully qualified), args}: every node executable, configured
    with integers wherever its defaults are integral doubles."""
    helps = node_executables()

    def ints(executable, **given):
        values = integer_spelled(helps[executable].parameters()[2])
        values.update(given)
        return values

    truth = {f'truth.{n}_period': '1' for n in ('attitude', 'rate', 'apm', 'beam', 'modes')}
    params_file = tmp / 'dynamics.yaml'
    params_file.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'plant_file': str(PLANTS / 'apparatus2.yaml'), 'input_timeout': 10, 'end_time': 10,
        'input_periods': [0.1, 1, 0.01]}}}))
    specs = {
        # an all-integer configuration: 1 s step and periods, end at 10 s
        'dynamics_ints': ('apcs-dynamics', '/cv_a', 'dynamics', ints(
            'apcs-dynamics', plant_file=str(PLANTS / 'apparatus1.yaml'),
            input_topics='[acs/torque]', step='1', clock_period='1', **truth,
            input_periods='[1]', input_limits='[10]', end_time='10', input_timeout='10',
            progress_window='1'), []),
        # a parameter file with integers (also in a list), a mixed list on the command line
        'dynamics_file': ('apcs-dynamics', '/cv_b', 'dynamics',
                          {'input_limits': '[10, 0.5, 100]'}, ['--params-file', str(params_file)]),
        'sensors': ('apcs-sensors', '/cv', 'sensors', ints('apcs-sensors'), []),
        'acs': ('apcs-acs', '/cv', 'acs', ints('apcs-acs'), []),
        'adcs': ('apcs-adcs', '/cv', 'adcs_left', ints('apcs-adcs'), []),
        'mirror_pd': ('apcs-mirror-pd', '/cv', 'mirror_right', ints('apcs-mirror-pd'), []),
        'scenario': ('apcs-scenario', '/cv', 'scenario', {'scenario_file': str(SCENARIO)}, []),
        'recorder': ('apcs-record', '/cv', 'recorder', {'output': str(tmp / 'recorded')}, []),
    }
    out = {}
    for key, (executable, namespace, name, values, extra) in specs.items():
        args = ['--ros-args', '-r', f'__ns:={namespace}', '-r', f'__node:={name}', *extra]
        for param, text in values.items():
            args += ['-p', f'{param}:={text}']
        out[key] = {'executable': executable, 'node': f'{namespace}/{name}', 'args': args,
                    'values': values}
    return out


class Running:
    def __init__(self, client, specs, processes, logs):
        self.client, self.specs, self.processes, self.logs = client, specs, processes, logs

    def output(self, key: str) -> str:
        return self.logs[key].read_text(errors='replace')


@pytest.fixture(scope='module')
def running(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('conventions')
    domain = domain_id()
    client = Client(domain)
    specs = running_specs(tmp)
    bag = write_clock_bag(tmp / 'replayed', REPLAY_S)
    commands = {key: [str(BIN / spec['executable']), *spec['args']] for key, spec in specs.items()}
    commands['replay'] = [str(BIN / 'apcs-replay'), str(bag), '--no-clock', '--remap',
                          '/clock:=/cv_replay/clock', '--ros-args', '-r', '__ns:=/cv_replay']
    processes, logs = {}, {}
    try:
        for key, command in commands.items():
            logs[key] = tmp / f'{key}.log'
            with open(logs[key], 'w') as out:
                processes[key] = subprocess.Popen(command, env=child_env(domain), cwd=REPO,
                                                  stdout=out, stderr=subprocess.STDOUT,
                                                  stdin=subprocess.DEVNULL)
        # the replay lives 1 s + REPLAY_S: read its parameters first
        replay_names = client.list_parameters('/cv_replay/replay')
        yield Running(client, specs, processes, logs), replay_names
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.terminate()
        for process in processes.values():
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        client.close()


@pytest.mark.parametrize('key', ['dynamics_ints', 'dynamics_file', 'sensors', 'acs', 'adcs',
                                 'mirror_pd', 'scenario', 'recorder'])
def test_help_names_the_parameters_a_running_node_declares(running, key):
    run, _ = running
    spec = run.specs[key]
    declared = run.client.list_parameters(spec['node']) - RCLPY_OWN
    result = help_of(spec['executable'], '--help', *spec['args'])
    assert result.returncode == 0, result.stderr
    assert set(help_names(result.stdout)) == declared, run.output(key)
    assert len(help_names(result.stdout)) == len(declared)


def test_the_replay_declares_no_parameters_of_its_own(running):
    _, replay_names = running
    assert replay_names == RCLPY_OWN


@pytest.mark.parametrize('key', ['dynamics_ints', 'dynamics_file', 'sensors', 'acs', 'adcs',
                                 'mirror_pd', 'scenario', 'recorder'])
def test_every_parameter_is_read_only_a_change_is_refused_with_a_reason(running, key):
    run, _ = running
    client, node = run.client, run.specs[key]['node']
    names = sorted(client.list_parameters(node) - RCLPY_OWN)
    before = client.get_parameters(node, names)
    request = SetParameters.Request(parameters=[
        ParameterMsg(name=name, value=changed(before[name])) for name in names])
    results = client.call(SetParameters, f'{node}/set_parameters', request).results
    assert len(results) == len(names)
    for name, result in zip(names, results):
        assert result.successful is False, (key, name)
        assert result.reason, (key, name)
    after = client.get_parameters(node, names)
    assert {n: plain_value(v) for n, v in after.items()} == \
        {n: plain_value(v) for n, v in before.items()}
    assert run.processes[key].poll() is None, run.output(key)


@pytest.mark.parametrize('key', ['dynamics_ints', 'dynamics_file', 'sensors', 'acs', 'adcs',
                                 'mirror_pd'])
def test_integers_where_doubles_are_expected_are_taken(running, key):
    run, _ = running
    spec = run.specs[key]
    given = {name: yaml.safe_load(text) for name, text in spec['values'].items()
             if name not in ('plant_file', 'input_topics')}
    if key == 'dynamics_file':
        given.update({'input_timeout': 10, 'end_time': 10, 'input_periods': [0.1, 1, 0.01]})
    values = run.client.get_parameters(spec['node'], sorted(given))
    for name, expected in given.items():
        got = plain_value(values[name])
        assert got == expected and got is not None, (name, got, expected)
    assert run.processes[key].poll() is None, run.output(key)     # started, still running
    assert 'Traceback' not in run.output(key)
    assert 'configuration error' not in run.output(key), run.output(key)


def test_diagnostics_name_the_node_it_runs_as(running):
    run, _ = running
    client = run.client
    client.spin_until(lambda: {'adcs_left', 'mirror_right'} <= {
        s.hardware_id for _, s in client.diagnostics}, START_TIMEOUT_S, 'both statuses')
    names = {(s.hardware_id, s.name) for _, s in client.diagnostics}
    assert ('adcs_left', 'adcs_left: control') in names
    assert ('mirror_right', 'mirror_right: control') in names
    # no node runs as adcs or mirror_pd here: no status may claim those names
    assert not [n for n in names if n[0] in ('adcs', 'mirror_pd')
                or n[1].startswith(('adcs:', 'mirror_pd:'))], names


# --- 4. refused configurations on /rosout -----------------------------------------------------

BAD = {   # executable -> (node name, a refused configuration, the text the error names)
    'apcs-dynamics': ('dynamics', [], 'parameter plant_file is empty'),
    'apcs-sensors': ('sensors', ['gyro.noise:=[1.0e-5, -1.0, 0.0]'], 'gyro.noise'),
    'apcs-acs': ('acs', ['kp:=[1.0, -1.0, 1.0]'], 'kp.y = -1.0'),
    'apcs-adcs': ('adcs', ['torque_limit:=[-1.0, 1.0]'], 'torque_limit'),
    'apcs-mirror-pd': ('mirror_pd', ['torque_limit:=-1'], 'torque_limit'),
    'apcs-scenario': ('scenario', [], 'scenario_file'),
    'apcs-record': ('recorder', [], 'parameter output is empty'),
}


def test_a_refused_configuration_reaches_rosout_and_the_console_in_one_line(tmp_path):
    """Seven refused nodes started at once, then (/rosout from a node that exits at once is
    best effort: delivered to the readers matched while it lingers) a node whose error did not
    arrive is started once more, alone; each must reach /rosout in one of the two."""
    domain = domain_id()
    client = Client(domain)
    processes, outputs, codes = {}, {}, {}

    def start(executable):
        name, params, _ = BAD[executable]
        args = [str(BIN / executable), '--ros-args', '-r', f'__ns:=/bad_{name}']
        for param in params:
            args += ['-p', param]
        processes[executable] = subprocess.Popen(args, env=child_env(domain), cwd=REPO,
                                                 stdout=subprocess.PIPE,
                                                 stderr=subprocess.STDOUT, text=True,
                                                 stdin=subprocess.DEVNULL)

    def finish(executables):
        deadline = time.monotonic() + 60
        waiting = set(executables)
        while waiting and time.monotonic() < deadline:
            client.executor.spin_once(timeout_sec=0.05)
            for executable in list(waiting):
                process = processes[executable]
                if process.poll() is not None:
                    outputs[executable] = process.stdout.read()
                    codes[executable] = process.returncode
                    waiting.discard(executable)

    def missing():
        return sorted(e for e, (name, _, _) in BAD.items()
                      if f'bad_{name}.{name}' not in {m.name for m in client.rosout})

    try:
        for executable in BAD:
            start(executable)
        finish(BAD)
        try:
            client.spin_until(lambda: not missing(), 5.0, 'the errors on /rosout')
        except AssertionError:
            for executable in missing():           # once more, alone
                start(executable)
                finish([executable])
                client.spin_until(lambda: executable not in missing(), 5.0,
                                  f'the error of {executable} on /rosout, alone: outputs '
                                  f'{outputs}')
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.kill()
            process.wait()
        client.close()
    for executable, (name, _, text) in BAD.items():
        output = outputs[executable]
        assert codes[executable] == 2, output
        assert 'Traceback' not in output, output
        lines = [line for line in output.splitlines() if 'configuration error' in line]
        assert len(lines) == 1 and text in lines[0], output
        logged = [m for m in client.rosout if m.name == f'bad_{name}.{name}'
                  and m.level == Log.ERROR]
        assert logged, (executable, [(m.name, m.msg) for m in client.rosout])
        assert all(lines[0].endswith(m.msg) for m in logged), (lines[0], logged)


# --- 3 and 5 through apcs-launch: integers, republished statuses, three transports -----------

def system_with_integers(tmp: Path) -> Path:
    """Apparatus 2 closed loop (as systems/apparatus2_step.yaml: a step command at 1 s), with
    integers where doubles are expected (input_timeout 10, mixed lists), and statuses that
    change between whole seconds: an RF dropout from 1.5 s to 2 s, a torque limit that the
    step saturates."""
    return write_system(tmp / 'a2_integers.yaml', [
        {'name': 'dynamics', 'executable': 'apcs-dynamics',
         'component': 'apcs_dynamics.ros.node:DynamicsNode',
         'parameters': {'plant_file': str(PLANTS / 'apparatus2.yaml'),
                        'input_topics': ['adcs/torque'], 'input_limits': [0.1],
                        'input_timeout': 10, 'on_timeout': 'stop'}},
        {'name': 'sensors', 'executable': 'apcs-sensors',
         'component': 'apcs_sensors.ros.node:SensorsNode',
         'parameters': {'sensors': ['rf', 'mirror'], 'rf.noise': [0, 0.0],
                        'rf.quantization': 0, 'mirror.stuck_at': -1,
                        'rf.dropout': [1.5, 2]}},
        {'name': 'mirror_pd', 'executable': 'apcs-mirror-pd',
         'component': 'apcs_adcs.ros.mirror_node:MirrorPdNode',
         'parameters': {'drive_ratio': 1, 'rate_filter_frequency': 60,
                        'torque_limit': 1.0e-5}},
        {'name': 'scenario', 'executable': 'apcs-scenario',
         'component': 'apcs_bringup.ros.scenario_node:ScenarioNode',
         'parameters': {'scenario_file': str(SCENARIO)}},
    ], namespace='/apcs', on_node_exit='stop')


DURATION_S = 3.5


@pytest.fixture(scope='module')
def transports(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('transports')
    system = system_with_integers(tmp)
    bags = {}
    for transport, args in {'processes': (), 'composed': ('--compose',),
                            'inprocess': ('--engine', 'inprocess')}.items():
        run = launch(system, '--duration', str(DURATION_S), *args, record=tmp / transport,
                     timeout=180)
        assert run.returncode == 0, (transport, run.output[-4000:])
        assert 'Traceback' not in run.output, run.output[-4000:]
        bags[transport] = run.bag
    return bags


def statuses_by_node(bag: Path) -> dict[str, list[tuple[int, list]]]:
    """hardware_id -> [(stamp, [(name, level, message)])] of its DiagnosticArrays, bag order."""
    from apcs_bags.bag import read_messages
    out = defaultdict(list)
    for _, _, msg in read_messages(bag, ['/diagnostics']):
        stamp = msg.header.stamp.sec * S + msg.header.stamp.nanosec
        for hardware_id in {s.hardware_id for s in msg.status}:
            out[hardware_id].append((stamp, [(s.name, s.level, s.message) for s in msg.status
                                             if s.hardware_id == hardware_id]))
    return out


@pytest.mark.parametrize('transport', ['processes', 'composed', 'inprocess'])
def test_every_status_is_republished_at_each_whole_second_of_simulated_time(transports,
                                                                          transport):
    nodes = statuses_by_node(transports[transport])
    assert set(nodes) == {'dynamics', 'sensors', 'mirror_pd', 'scenario'}, sorted(nodes)
    end = int(DURATION_S * S)
    for node, arrays in nodes.items():
        ordered = sorted(arrays, key=lambda a: a[0])
        for k in range(1, int(DURATION_S) + 1):
            seen = {name for stamp, statuses in ordered if stamp < k * S
                    for name, _, _ in statuses}
            at_k = [statuses for stamp, statuses in ordered if stamp == k * S]
            assert any({name for name, _, _ in statuses} >= seen for statuses in at_k), \
                (transport, node, k, seen, at_k)
            # what is republished is each name's latest status before k s, or one stamped k s
            for statuses in at_k:
                for name, level, message in statuses:
                    before = [(lv, msg) for stamp, sts in ordered if stamp < k * S
                              for n, lv, msg in sts if n == name]
                    at = [(lv, msg) for stamp, sts in ordered if stamp == k * S
                          for n, lv, msg in sts if n == name]
                    assert (level, message) in before[-1:] + at, (node, name, k, before, at)
        stamps = defaultdict(list)
        for stamp, statuses in ordered:
            for name, _, _ in statuses:
                stamps[name].append(stamp)
        for name, times in stamps.items():       # never stale for an aggregator
            gaps = [b - a for a, b in zip(times, times[1:])]
            assert max(gaps, default=0) <= S and end - times[-1] <= S, (node, name, times)


def test_the_republications_are_the_same_on_the_three_transports(transports):
    def republished(bag):
        return {node: [(stamp, sorted(name for name, _, _ in statuses))
                       for stamp, statuses in sorted(arrays, key=lambda a: a[0])
                       if stamp and stamp % S == 0 and len(statuses) > 1]
                for node, arrays in statuses_by_node(bag).items()}
    reference_ = republished(transports['inprocess'])
    assert any(reference_.values())
    for transport in ('processes', 'composed'):
        assert republished(transports[transport]) == reference_, transport


def test_the_other_streams_are_unchanged_byte_for_byte_across_transports(transports):
    from apcs_bags.bag import read_raw
    reference_ = {t: m for t, m in read_raw(transports['inprocess']).items()
                  if t != '/diagnostics'}
    assert len(reference_) >= 6
    for transport in ('processes', 'composed'):
        other = {t: m for t, m in read_raw(transports[transport]).items() if t != '/diagnostics'}
        assert sorted(other) == sorted(reference_)
        for topic, messages in reference_.items():
            n = min(len(messages), len(other[topic]))
            assert n >= len(messages) - 2 and other[topic][:n] == messages[:n], \
                (transport, topic)


# --- the status board on its own ---------------------------------------------------------------

def decode_array(data: bytes):
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message
    msg = deserialize_message(data, DiagnosticArray)
    return (msg.header.stamp.sec * S + msg.header.stamp.nanosec,
            [(s.name, s.level, s.message, s.hardware_id) for s in msg.status])


def test_the_board_republishes_the_latest_status_of_each_name_once_per_simulated_second():
    from apcs_common import wire
    board = StatusBoard('n1', {'out': 'geometry_msgs/msg/Vector3Stamped',
                               'truth/modes': 'std_msgs/msg/Float64MultiArray'})

    def out(t_ns):
        return ('out', wire.vector3_stamped(t_ns, 'body', (0.0, 0.0, 0.0)))

    assert board.after([Diagnostic(0, 'OK', 'a', 'started'), out(0)]) is None
    assert board.after([out(S // 2), Diagnostic(S // 2, 'WARN', 'b', 'saturated')]) is None
    # a message without a header is no time (its first bytes would read as 9e18 ns)
    modes = wire.float64_multi_array([('m', 1, 1)], [1e300])
    assert board.after([('truth/modes', modes)]) is None
    assert board.after([out(S - 10_000_000)]) is None
    first = decode_array(board.after([Diagnostic(S, 'OK', 'a', 'running'), out(S)]))
    assert first == (S, [('n1: a', b'\x00', 'running', 'n1'),
                         ('n1: b', b'\x01', 'saturated', 'n1')])
    assert board.after([out(S + 10_000_000)]) is None
    # a jump over several seconds: one array, then the next whole second
    late = decode_array(board.after([out(3 * S + 200_000_000)]))
    assert late[0] == 3 * S + 200_000_000 and [s[0] for s in late[1]] == ['n1: a', 'n1: b']
    assert board.after([out(4 * S - 1)]) is None
    assert decode_array(board.after([out(4 * S)]))[0] == 4 * S
