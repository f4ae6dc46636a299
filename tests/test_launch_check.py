"""apcs-launch --check: the one validation of a run, before anything starts
(apcs_bringup/check.py).

The bad inputs it refuses are in the corpus (tests/corpus/system.py, launch.py, campaign.py);
here: what it accepts, that it starts nothing, and that every launch path runs it first."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from apcs_bringup import launch
from apcs_bringup.check import check
from apcs_bringup.system import load_system
from apcs_common.errors import ConfigurationError
from apcs_common.resources import system_file

SYSTEMS = ('ets6', 'apparatus1_chirp', 'apparatus2_step')


@pytest.mark.parametrize('engine', launch.ENGINES)
@pytest.mark.parametrize('system', SYSTEMS)
def test_every_installed_system_passes_the_check_on_every_engine(system, engine, capsys):
    assert launch.main([system, '--check', '--engine', engine, '--duration', '2']) == 0
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f'apcs-launch: ok: {system} ') and not err
    assert f'engine {engine}' in lines[0] and 'duration 2 s' in lines[0]


# Runs apcs-launch --check for each engine in a fresh interpreter in which every way of
# starting a process and the domain-id lease raise; reports the modules loaded (no rclpy).
# numpy.testing runs a program at its import (numpy 2's check_support_sve, which SciPy's
# array API layer imports): it is imported first, as a library's business, not the check's.
PROBE = r'''
import json, os, subprocess, sys
import numpy.testing
def refuse(*args, **kwargs):
    raise AssertionError('the check started something')
subprocess.Popen.__init__ = refuse
os.fork = os.posix_spawn = os.posix_spawnp = os.execv = os.execve = refuse
import apcs_common.lease
apcs_common.lease.lease = refuse
from apcs_bringup.launch import main
codes = [main(['ets6', '--check', '--engine', e, '--record', 'bag']) for e in sys.argv[1:]]
codes.append(main(['ets6', '--check', '--only', 'acs,adcs']))
print(json.dumps({'codes': codes, 'modules': sorted(m for m in sys.modules
                  if m.partition('.')[0] in ('rclpy', 'rpyutils', 'rosidl_runtime_py'))}))
'''


def test_the_check_starts_no_process_loads_no_rclpy_and_takes_no_lease(tmp_path):
    import psutil
    # children of earlier tests (multiprocessing's resource tracker lives as long as we do)
    before = set(psutil.Process().children(recursive=True))
    result = subprocess.run([sys.executable, '-c', PROBE, *launch.ENGINES], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.splitlines()[-1])
    assert report['codes'] == [0] * (len(launch.ENGINES) + 1), result.stdout
    assert report['modules'] == []          # no rclpy: no context, no DDS participant
    assert not (tmp_path / 'bag').exists()
    assert set(psutil.Process().children(recursive=True)) - before == set()


@pytest.mark.parametrize('engine', launch.ENGINES)
def test_a_launch_that_fails_the_check_starts_nothing_and_leaves_the_record_folder(
        engine, tmp_path, monkeypatch, capsys):
    started = []
    monkeypatch.setattr(launch, 'run_system', lambda *a, **k: started.append(a) or 0)
    monkeypatch.setattr(launch, 'run_engine', lambda *a, **k: started.append(a) or 0)
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'metadata.yaml').write_text('recorded before\n')
    assert launch.main(['ets6', '--engine', engine, '--duration', '1',
                        '--record', str(bag)]) == 2
    assert 'exists' in capsys.readouterr().err
    new = tmp_path / 'new'
    assert launch.main(['ets6', '--engine', engine, '--duration', '1', '--record', str(new),
                        '--set', 'dynamics.stepp=0.01']) == 2
    assert "did you mean 'step'" in capsys.readouterr().err
    assert started == [] and not new.exists()
    assert sorted(p.name for p in bag.iterdir()) == ['metadata.yaml']
    assert (bag / 'metadata.yaml').read_text() == 'recorded before\n'


@pytest.mark.parametrize('engine', launch.ENGINES)
def test_every_launch_path_runs_the_plan_the_check_made(engine, tmp_path, monkeypatch):
    runs = []
    monkeypatch.setattr(launch, 'run_system', lambda system, duration, compose, domain, rt,
                        extra: runs.append((system, extra)) or 0)
    monkeypatch.setattr(launch, 'run_engine', lambda system, duration, rt, extra, record,
                        storage: runs.append((system, extra)) or 0)
    assert launch.main(['ets6', '--engine', engine, '--duration', '3',
                        '--record', str(tmp_path / 'bag')]) == 0
    (system, extra), = runs
    # the derived input periods (acs/torque from the ACS's own 0.1 s) and the duration
    assert extra['dynamics']['input_periods'] == [0.1, 0.01, 0.01]
    assert extra['dynamics']['end_time'] == 3.0
    names = [spec.name for spec in system.nodes]
    assert ('recorder' in names) == (engine != 'inprocess')


def test_an_integer_is_a_valid_double_and_an_unknown_name_gets_the_closest(capsys):
    assert launch.main(['ets6', '--check', '--set', 'dynamics.input_timeout=10']) == 0
    capsys.readouterr()
    assert launch.main(['ets6', '--check', '--set', 'acs.perod=0.1']) == 2
    line = capsys.readouterr().err.strip()
    assert "unknown parameter 'perod'; did you mean 'period'?" in line
    assert line.count('\n') == 0


def test_only_keeps_the_named_nodes_and_the_others_run_elsewhere():
    system = load_system(system_file('ets6'))
    plan = check(system, only='acs,adcs')
    assert [spec.name for spec in plan.system.nodes] == ['acs', 'adcs']
    assert set(plan.system.elsewhere) == {'dynamics', 'sensors', 'scenario'}
    assert 'elsewhere: dynamics, sensors, scenario' in plan.summary()


def _system(tmp_path: Path, edit) -> Path:
    source = system_file('ets6')
    data = yaml.safe_load(Path(source).read_text())
    for node in data['nodes']:
        for key, value in (node.get('parameters') or {}).items():
            if key.endswith('_file') and '://' not in value:
                node['parameters'][key] = str((Path(source).parent / value).resolve())
    edit(data)
    path = tmp_path / 'system.yaml'
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_nested_parameters_are_flattened_as_in_a_parameter_file(tmp_path):
    def edit(data):
        data['nodes'][0]['parameters']['truth'] = {'modes_period': 0.02}
    system = load_system(_system(tmp_path, edit))
    assert system.node('dynamics').parameters['truth.modes_period'] == 0.02
    check(system)


def test_a_node_without_a_pure_core_is_named_as_not_checked(tmp_path):
    def edit(data):
        data['nodes'].append({'name': 'mine', 'executable': '/bin/true'})
    plan = check(load_system(_system(tmp_path, edit)))
    assert plan.unchecked == ('mine',)
    assert 'no pure core (not checked here): mine' in plan.summary()
    with pytest.raises(ConfigurationError, match="'mine'.*no pure core"):
        check(load_system(_system(tmp_path, edit)), engine='inprocess')


@pytest.mark.slow
def test_a_part_without_the_dynamics_ends_when_the_dynamics_has_ended():
    """``--only`` without the dynamics (the other part of a two-host run, here on one host):
    it used to run until Ctrl-C; it ends with status 0 once the dynamics' /clock has gone. The
    dynamics runs 4 s of wall time (--realtime): a run of 1 s simulated as fast as it goes was
    once over before the part's watcher, on a loaded host, had discovered it
    (docs/SYSTEM_FILE.md "A part of a system")."""
    import os

    from launching import BIN, domain_id, stop
    domain = str(domain_id())
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    launcher = str(BIN / 'apcs-launch')
    part = subprocess.Popen([launcher, 'ets6', '--domain-id', domain, '--only',
                             'sensors,acs,adcs,scenario'], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        dynamics = subprocess.run([launcher, 'ets6', '--domain-id', domain, '--only',
                                   'dynamics', '--duration', '4', '--realtime'], env=env,
                                  capture_output=True, text=True, timeout=240)
        try:
            output, _ = part.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            output = 'still running 60 s after the dynamics ended\n' + stop(part)[0]
    finally:
        if part.poll() is None:
            stop(part)
    assert dynamics.returncode == 0, dynamics.stdout[-2000:] + output[-2000:]
    assert part.returncode == 0, output[-2000:]
    assert 'the dynamics (run elsewhere) has ended' in output


def test_a_part_is_not_refused_for_a_program_that_runs_elsewhere(tmp_path):
    def edit(data):
        data['nodes'][2]['executable'] = 'apcs-acs-on-another-host'     # acs
    system = load_system(_system(tmp_path, edit))
    check(system, only='dynamics,sensors,adcs,scenario')
    with pytest.raises(ConfigurationError, match='apcs-acs-on-another-host'):
        check(system)


@pytest.mark.parametrize('name', ['ets6_quick', 'table3'])
def test_every_installed_campaign_passes_its_check_and_runs_nothing(name, tmp_path, capsys,
                                                                    monkeypatch):
    from apcs_campaign import cli, execute
    from launching import REPO
    monkeypatch.setattr(execute, 'execute', lambda *a, **k: pytest.fail('a run started'))
    path = REPO / 'ros2_ws' / 'config' / 'campaigns' / f'{name}.yaml'
    assert cli.main([str(path), '--check', '--out', str(tmp_path / 'out')]) == 0
    out, _ = capsys.readouterr()
    assert out.startswith(f'apcs-campaign: ok: {name} ') and out.count('\n') == 1
    assert list(tmp_path.iterdir()) == []


def test_a_program_argument_is_not_taken_for_a_ros_argument(tmp_path):
    def edit(data, args):
        data['nodes'].append({'name': 'mine', 'executable': '/bin/true', 'args': args})
    check(load_system(_system(tmp_path, lambda d: edit(d, ['-r', 'not a remap']))))
    with pytest.raises(ConfigurationError, match="remap 'a b:=c'"):
        check(load_system(_system(tmp_path, lambda d: edit(d, ['--ros-args', '-r', 'a b:=c']))))


@pytest.mark.parametrize('engine', launch.ENGINES)
def test_a_parameter_rclpy_declares_on_every_node_is_not_unknown(engine, capsys):
    """``start_type_description_service`` (rclpy 7) and ``use_sim_time``: as under rclpy,
    where the node has them (``params.ROS_KEYS``, also core_node's exemption)."""
    for name in ('start_type_description_service=false', 'use_sim_time=true'):
        assert launch.main(['ets6', '--check', '--engine', engine, '--set', f'acs.{name}']) \
            == 0, capsys.readouterr().err
    capsys.readouterr()


def test_a_user_node_takes_the_parameter_names_rcl_reads_and_its_own_ros_arguments(tmp_path):
    """QoS overrides (a '/' in a part) in ``parameters`` and --set, and -p in ``args`` of a
    node without a pure core (apcs does not check its parameters); -p in the args of a node
    whose parameters are checked is still refused, and so is a name rcl does not read."""
    def edit(data, args=('--ros-args', '-p', 'rate:=10')):
        data['nodes'].append({'name': 'mine', 'executable': '/bin/true', 'args': list(args),
                              'parameters': {'qos_overrides': {'/chatter': {
                                  'publisher': {'depth': 5}}}}})
    system = load_system(_system(tmp_path, edit))
    assert system.node('mine').parameters == {'qos_overrides./chatter.publisher.depth': 5}
    plan = check(system, sets=['mine.qos_overrides./chatter.subscription.depth=3'])
    assert plan.unchecked == ('mine',)
    assert plan.extra['mine'] == {'qos_overrides./chatter.subscription.depth': '3'}
    with pytest.raises(ConfigurationError, match=r"parameter name 'gains\.0\.kp' has a part "
                                                 'that starts with a digit'):
        check(system, sets=['mine.gains.0.kp=1'])

    def acs_args(data):
        edit(data)
        next(n for n in data['nodes'] if n['name'] == 'acs')['args'] = ['--ros-args', '-p',
                                                                       'period:=0.1']
    with pytest.raises(ConfigurationError, match=r"node 'acs': args: -p period:=0\.1"):
        check(load_system(_system(tmp_path, acs_args)))


# --- the live view (--live, docs/LIVE.md) -----------------------------------------------------

def _free_port() -> int:
    import socket
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        return sock.getsockname()[1]


def _viewer_parameters(spec) -> dict:
    """The viewer's parameters, run_parameters read back from its quoted -p text."""
    params = dict(spec.parameters)
    text = params['run_parameters']
    assert text.startswith("'") and text.endswith("'")
    params['run_parameters'] = json.loads(text[1:-1].replace("''", "'"))
    return params


def test_live_adds_the_viewer_first_and_the_dynamics_waits_for_it_and_the_recorder(tmp_path):
    port = _free_port()
    plan = check(load_system(system_file('ets6')), duration=3, live=str(port),
                 record=tmp_path / 'bag')
    names = [spec.name for spec in plan.system.nodes]
    assert names[0] == 'viewer' and 'recorder' in names
    dynamics = plan.system.node('dynamics').parameters
    assert dynamics['wait_for_nodes'] == ['recorder', 'viewer']
    assert dynamics['progress_topics'] == ['recorder/progress', 'viewer/progress']
    viewer = _viewer_parameters(plan.system.node('viewer'))
    assert (viewer['host'], viewer['port'], viewer['wait']) == ('127.0.0.1', port, 'first')
    shown = viewer['run_parameters']
    assert shown['/apcs/dynamics.end_time'] == 3.0
    assert shown['/apcs/dynamics.wait_for_nodes'] == ['recorder', 'viewer']
    assert shown['/apcs/recorder.output'] == str(tmp_path / 'bag')
    assert viewer['plant_file'] == shown['/apcs/dynamics.plant_file']
    assert 'apcs/truth/beam' in ' '.join(viewer['expected_topics'])
    assert plan.live == f'ws://127.0.0.1:{port}'


def test_live_keeps_the_viewer_in_a_part_of_a_system():
    plan = check(load_system(system_file('ets6')), live=str(_free_port()), only='acs,adcs')
    assert [spec.name for spec in plan.system.nodes] == ['viewer', 'acs', 'adcs']


@pytest.mark.parametrize('args, text', [
    (['--live', '0'], "--live 0: expected a TCP port 1-65535"),
    (['--live', '65536'], "--live 65536: expected a TCP port 1-65535"),
    (['--live', 'eighty'], "--live eighty: expected a TCP port 1-65535"),
    (['--live', '--live-host', 'localhost'], "--live-host 'localhost': expected an IP address"),
    (['--live', '--live-host', '127.0.0.300'], "--live-host '127.0.0.300': expected an IP"),
    (['--live-host', '127.0.0.1'], '--live-host and --live-wait go with --live [PORT]'),
    (['--live', '--compose'], '--live and --engine composed: the live view forwards'),
    (['--live', '--engine', 'inprocess'], '--live and --engine inprocess: the live view'),
])
def test_live_refuses_a_bad_port_host_or_engine_in_one_line(args, text, capsys):
    assert launch.main(['ets6', '--check', *args]) == 2
    out, err = capsys.readouterr()
    assert not out and len(err.splitlines()) == 1 and err.startswith(f'apcs-launch: error: {text}')


def test_live_refuses_a_port_something_listens_on(capsys):
    import socket
    with socket.socket() as busy:
        busy.bind(('127.0.0.1', 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert launch.main(['ets6', '--check', '--live', str(port)]) == 2
    out, err = capsys.readouterr()
    assert err == (f'apcs-launch: error: --live {port} on 127.0.0.1: cannot listen there '
                   '(Address already in use); expected a free port\n')
