"""Bad system files: each case damages one thing in an installed system file (ets6 unless
said), writes it to the case's folder, and runs ``apcs-launch FILE --check`` (which starts
nothing; docs/SYSTEM_FILE.md)."""
from __future__ import annotations

import copy
from pathlib import Path

import yaml
from badinput import case

ROOT = Path(__file__).resolve().parents[2]
SYSTEMS = ROOT / 'ros2_ws' / 'config' / 'systems'


def base(name: str = 'ets6') -> dict:
    """An installed system file as data, its relative paths made absolute (the case's file is
    written in another folder)."""
    path = SYSTEMS / f'{name}.yaml'
    data = yaml.safe_load(path.read_text())
    for node in data['nodes']:
        for key, value in (node.get('parameters') or {}).items():
            if key.endswith('_file') and isinstance(value, str) and '://' not in value:
                node['parameters'][key] = str((path.parent / value).resolve())
    return data


def node(data: dict, name: str) -> dict:
    return next(n for n in data['nodes'] if n['name'] == name)


def damaged(mutate, system: str = 'ets6', extra: tuple[str, ...] = ()):
    """``build``: the system with ``mutate(data, folder)`` applied, checked."""
    def build(folder: Path) -> list[str]:
        data = copy.deepcopy(base(system))
        mutate(data, folder)
        path = folder / 'system.yaml'
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return [str(path), '--check', *extra]
    return build


def text(mutate, system: str = 'ets6'):
    """``build``: the system file's text with ``mutate(text, folder)`` applied (for what YAML
    data cannot say), its relative paths made absolute."""
    def build(folder: Path) -> list[str]:
        source = (SYSTEMS / f'{system}.yaml').read_text()
        source = source.replace('../scenarios/', f'{SYSTEMS.parent / "scenarios"}/')
        path = folder / 'system.yaml'
        path.write_text(mutate(source, folder))
        return [str(path), '--check']
    return build


def params_file(folder: Path, content: str, name: str = 'p.yaml') -> str:
    path = folder / name
    path.write_text(content)
    return str(path)


def s(id, mutate, *names, system='ets6', extra=()):
    return case(f'system/{id}', 'apcs-launch', damaged(mutate, system, extra), *names)


def setter(where, key, value):
    """mutate: ``data[where...][key] = value`` (where: None: the top, a node's name)."""
    def mutate(data, folder):
        target = data if where is None else node(data, where)
        target[key] = value(folder) if callable(value) else value
    return mutate


def param(name, key, value):
    def mutate(data, folder):
        node(data, name).setdefault('parameters', {})[key] = (
            value(folder) if callable(value) else value)
    return mutate


def _scenario(folder: Path, **changes) -> str:
    """A copy of ets6's scenario with top-level ``changes``."""
    source = SYSTEMS.parent / 'scenarios' / 'ets6_disturbance.yaml'
    data = yaml.safe_load(source.read_text())
    data.update(changes)
    path = folder / 'scenario.yaml'
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def drop(where, key):
    def mutate(data, folder):
        (data if where is None else node(data, where)).pop(key, None)
    return mutate


def _two(data, folder):
    data['nodes'].append(copy.deepcopy(node(data, 'acs')))


def _second_scenario(data, folder):
    second = copy.deepcopy(node(data, 'scenario'))
    second['name'] = 'scenario2'
    data['nodes'].append(second)


def _no_dynamics(data, folder):
    data['nodes'] = [n for n in data['nodes'] if n['name'] != 'dynamics']


def _remap(rule):
    return setter('acs', 'args', ['--ros-args', '-r', rule])


def _path_executable(value):
    """mutate: the acs node's executable a path (so without its package)."""
    def mutate(data, folder):
        node(data, 'acs').pop('package')
        node(data, 'acs')['executable'] = value(folder)
    return mutate


def _containers(value):
    return setter(None, 'containers', value)


CASES = [
    # -- the file's structure: keys and their types
    s('unknown-top-key', setter(None, 'nodez', []), 'nodez'),
    s('unknown-node-key', setter('acs', 'param', {}), 'param'),
    s('apcs-system-2', setter(None, 'apcs_system', 2), 'apcs_system', '2'),
    s('apcs-system-missing', drop(None, 'apcs_system'), 'apcs_system'),
    s('apcs-system-text', setter(None, 'apcs_system', '1'), 'apcs_system', "'1'"),
    s('on-node-exit-halt', setter(None, 'on_node_exit', 'halt'), 'on_node_exit', 'halt'),
    s('nodes-missing', drop(None, 'nodes'), 'nodes'),
    s('nodes-empty', setter(None, 'nodes', []), 'nodes'),
    s('nodes-mapping', setter(None, 'nodes', {'dynamics': {'executable': 'x'}}), 'nodes',
      'list'),
    s('nodes-text', setter(None, 'nodes', 'dynamics'), 'nodes', 'list'),
    s('node-is-a-list', lambda d, f: d['nodes'].append(['acs']), 'nodes[5]'),
    s('node-without-name', drop('acs', 'name'), 'nodes[2]', 'name'),
    s('node-without-executable', drop('acs', 'executable'), 'nodes[2]', 'executable'),
    s('node-name-int', setter('acs', 'name', 5), 'name', '5'),
    s('executable-int', setter('acs', 'executable', 5), 'executable', '5'),
    s('executable-directory', _path_executable(lambda f: str(f)), 'executable', 'directory'),
    s('executable-missing-path', _path_executable(lambda f: str(f / 'nothere')), 'executable',
      'nothere'),
    s('executable-unknown-name', setter('acs', 'executable', 'apcs-nonexistent'),
      'apcs-nonexistent'),
    s('executable-not-executable', _path_executable(lambda f: params_file(
        f, 'not a program\n', 'prog')), 'executable', 'prog'),
    s('package-bad-name', setter('acs', 'package', 'apcs-acs'), 'package', 'apcs-acs'),
    s('package-int', setter('acs', 'package', 5), 'package', '5'),
    s('package-with-path', setter('acs', 'executable', '/bin/true'), 'package', '/bin/true'),
    s('component-int', setter('acs', 'component', 5), 'component', '5'),
    s('component-no-colon', setter('acs', 'component', 'apcs_acs.ros.node'), 'component',
      'apcs_acs.ros.node'),
    s('core-not-found', setter('acs', 'core', 'apcs_acs.nothere:Core'), 'core',
      'apcs_acs.nothere:Core'),
    s('core-not-a-core', setter('acs', 'core', 'apcs_common.errors:ApcsError'), 'core',
      'apcs_common.errors:ApcsError'),
    s('core-int', setter('acs', 'core', 7), 'core', '7'),
    s('args-int', setter('acs', 'args', 5), 'args', '5'),
    s('args-mapping', setter('acs', 'args', {'a': 1}), 'args'),
    s('args-nested-list', setter('acs', 'args', [['x']]), 'args'),
    s('params-file-int', setter('acs', 'params_file', 5), 'params_file', '5'),
    s('params-file-list-of-int', setter('acs', 'params_file', [5]), 'params_file', '5'),
    s('params-file-missing', setter('acs', 'params_file', lambda f: str(f / 'none.yaml')),
      'params_file', 'none.yaml'),
    s('params-file-directory', setter('acs', 'params_file', lambda f: str(f)), 'directory'),
    s('parameters-list', setter('dynamics', 'parameters', [1, 2]), 'parameters', 'mapping'),
    s('parameters-text', setter('dynamics', 'parameters', 'step: 0.001'), 'parameters',
      'mapping'),
    s('parameters-int-key', param('dynamics', 5, 1.0), 'parameters', '5'),
    s('parameters-null-value', param('dynamics', 'step', None), 'step', 'null'),
    s('parameters-bad-name', param('dynamics', 'bad name', 1.0), 'bad name'),
    s('parameters-file-int', param('dynamics', 'plant_file', 5), 'plant_file', '5'),
    s('parameters-file-missing', param('dynamics', 'plant_file', '/nonexistent/p.yaml'),
      'plant_file', '/nonexistent/p.yaml'),
    s('description-list', setter(None, 'description', ['a']), 'description'),
    s('name-mapping', setter(None, 'name', {'a': 1}), 'name'),
    # -- domain id and namespace
    s('domain-id-true', setter(None, 'domain_id', True), 'domain_id', 'True'),
    s('domain-id-300', setter(None, 'domain_id', 300), 'domain_id', '300'),
    s('domain-id-minus-1', setter(None, 'domain_id', -1), 'domain_id', '-1'),
    s('domain-id-text', setter(None, 'domain_id', '5'), 'domain_id', "'5'"),
    s('domain-id-float', setter(None, 'domain_id', 5.0), 'domain_id', '5.0'),
    s('namespace-space', setter(None, 'namespace', '/a b'), 'namespace', '/a b'),
    s('namespace-relative', setter(None, 'namespace', 'apcs'), 'namespace', 'apcs'),
    s('namespace-trailing-slash', setter(None, 'namespace', '/apcs/'), 'namespace', '/apcs/'),
    s('namespace-digit', setter(None, 'namespace', '/1apcs'), 'namespace', '/1apcs'),
    s('namespace-double-slash', setter(None, 'namespace', '/a//b'), 'namespace', '/a//b'),
    s('namespace-int', setter(None, 'namespace', 5), 'namespace', '5'),
    s('namespace-tilde', setter(None, 'namespace', '/~a'), 'namespace', '/~a'),
    # -- node names
    s('node-name-space', setter('sensors', 'name', 'sen sors'), 'sen sors'),
    s('node-name-digit', setter('sensors', 'name', '1sensors'), '1sensors'),
    s('node-name-slash', setter('sensors', 'name', 'a/sensors'), 'a/sensors'),
    s('node-name-empty', setter('sensors', 'name', ''), 'nodes[1]', 'name'),
    s('node-name-dash', setter('sensors', 'name', 'sen-sors'), 'sen-sors'),
    s('node-names-duplicate', _two, 'acs', 'twice'),
    s('no-dynamics', _no_dynamics, 'dynamics'),
    s('node-named-recorder-with-record', setter('sensors', 'name', 'recorder'), 'recorder',
      extra=('--record', 'bag')),
    s('dynamics-renamed', setter('dynamics', 'name', 'plant'), 'dynamics'),
    # -- remaps in a node's args
    s('remap-to-bad-name', _remap('acs/torque:=bad name'), 'bad name'),
    s('remap-from-bad-name', _remap('a b:=acs/torque'), 'a b'),
    s('remap-without-target', _remap('acs/torque'), 'acs/torque', ':='),
    s('remap-empty-target', _remap('acs/torque:='), 'acs/torque:='),
    s('remap-node-name', _remap('__node:=other'), '__node:=other'),
    s('remap-namespace', _remap('__ns:=/x'), '__ns:=/x'),
    s('remap-digit-token', _remap('acs/torque:=acs/1torque'), 'acs/1torque'),
    s('remap-trailing-slash', _remap('acs/torque:=acs/'), 'acs/'),
    s('remap-flag-last', setter('acs', 'args', ['--ros-args', '-r']), '-r'),
    s('param-in-args', setter('acs', 'args', ['--ros-args', '-p', 'period:=abc']),
      'period:=abc', 'parameters'),
    s('params-file-in-args', setter('acs', 'args', ['--ros-args', '--params-file', 'x.yaml']),
      'x.yaml', 'params_file'),
    # -- containers
    s('containers-mapping', _containers({'all': ['dynamics', 'acs']}), 'containers', 'list'),
    s('containers-list-of-text', _containers(['dynamics']), 'containers[0]'),
    s('containers-text', _containers('everything'), 'containers', 'list'),
    s('container-unknown-node', _containers([{'name': 'c', 'nodes': ['dynamics', 'ghost']}]),
      'ghost'),
    s('container-unknown-key', _containers([{'name': 'c', 'nodes': ['acs'], 'x': 1}]),
      'containers[0]', 'x'),
    s('container-nodes-text', _containers([{'name': 'c', 'nodes': 'acs'}]), 'containers[0]',
      'nodes', 'list'),
    s('container-without-name', _containers([{'nodes': ['acs']}]), 'containers[0]', 'name'),
    s('container-name-space', _containers([{'name': 'a b', 'nodes': ['acs']}]), 'a b'),
    s('container-names-duplicate', _containers([{'name': 'c', 'nodes': ['acs']},
                                                {'name': 'c', 'nodes': ['adcs']}]), "'c'"),
    s('container-node-twice', _containers([{'name': 'c', 'nodes': ['acs']},
                                           {'name': 'd', 'nodes': ['acs', 'adcs']}]), 'acs',
      'two containers'),
    s('container-empty', _containers([{'name': 'c', 'nodes': []}]), 'containers[0]', 'nodes'),
    # -- params files
    s('params-file-other-node', setter('acs', 'params_file', lambda f: params_file(
        f, 'acss:\n  ros__parameters:\n    period: 0.1\n')), 'p.yaml', 'acs'),
    s('params-file-no-ros-parameters', setter('acs', 'params_file', lambda f: params_file(
        f, 'acs:\n  period: 0.1\n')), 'p.yaml', 'ros__parameters'),
    s('params-file-unknown-parameter', setter('acs', 'params_file', lambda f: params_file(
        f, '/**:\n  ros__parameters:\n    perod: 0.1\n')), 'perod'),
    # -- parameters against what the cores declare
    s('unknown-parameter', param('dynamics', 'stepp', 0.001), 'stepp', "'step'"),
    s('unknown-parameter-sensors', param('sensors', 'sensorz', ['rf']), 'sensorz'),
    s('unknown-parameter-scenario', param('scenario', 'scenario', 'x'), "'scenario'"),
    # -- topics: one publisher and one type each
    s('two-publishers-of-a-topic', _second_scenario, 'scenario', 'scenario2',
      '/apcs/disturbance/torque'),
    s('subscriber-type-differs', param('scenario', 'tick_topic', 'truth/apm'), 'truth/apm',
      'JointState'),
    s('tick-topic-bad-name', param('scenario', 'tick_topic', 'truth apm'), 'tick_topic',
      'truth apm'),
    # -- the timing grid
    s('input-period-disagrees', param('dynamics', 'input_periods', [0.1, 0.02, 0.01]),
      'input_periods', 'adcs/torque'),
    s('step-off-truth-grid', param('dynamics', 'step', 0.003), 'step'),
    s('clock-period-off-grid', param('dynamics', 'clock_period', 0.0105), 'clock_period'),
    s('acs-period-off-grid', param('acs', 'period', 0.1005), 'acs', '0.1005'),
    s('scenario-period-off-grid', param('scenario', 'scenario_file', lambda f: _scenario(
        f, period=0.0105, events=[])), 'disturbance/torque', '0.0105'),
    s('scenario-period-off-clock', param('scenario', 'scenario_file', lambda f: _scenario(
        f, period=0.015, events=[])), 'scenario', '0.015'),
    s('adcs-period-off-sensors', param('adcs', 'period', 0.025), 'adcs', '0.025'),
    s('apparatus2-mirror-pd-off-sensors', param('mirror_pd', 'period', 0.015), 'mirror_pd',
      '0.015', system='apparatus2_step'),
]
