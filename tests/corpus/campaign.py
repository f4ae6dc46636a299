"""Bad campaign files: each case damages one thing in the installed ets6_quick campaign,
writes it to the case's folder and runs ``apcs-campaign FILE --check`` (which runs nothing;
docs/CAMPAIGN.md)."""
from __future__ import annotations

import copy
from pathlib import Path

import yaml
from badinput import case

ROOT = Path(__file__).resolve().parents[2]
CAMPAIGNS = ROOT / 'ros2_ws' / 'config' / 'campaigns'
CONFIG = CAMPAIGNS.parent


def base() -> dict:
    data = yaml.safe_load((CAMPAIGNS / 'ets6_quick.yaml').read_text())
    data['system'] = str(CONFIG / 'systems' / 'ets6.yaml')
    return data


def damaged(mutate, extra=()):
    def build(folder: Path) -> list[str]:
        data = copy.deepcopy(base())
        mutate(data, folder)
        path = folder / 'campaign.yaml'
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return [str(path), '--check', *extra]
    return build


def c(id, mutate, *names, extra=()):
    return case(f'campaign/{id}', 'apcs-campaign', damaged(mutate, extra), *names)


def top(key, value):
    def mutate(data, folder):
        data[key] = value(folder) if callable(value) else value
    return mutate


def parameter(i, key, value):
    def mutate(data, folder):
        data['parameters'][i][key] = value
    return mutate


def distribution(i, **values):
    def mutate(data, folder):
        data['parameters'][i]['distribution'] = values
    return mutate


def _system(folder: Path, edit) -> str:
    """A copy of ets6.yaml beside the campaign, with ``edit(data)``."""
    source = CONFIG / 'systems' / 'ets6.yaml'
    data = yaml.safe_load(source.read_text())
    for node in data['nodes']:
        for key, value in (node.get('parameters') or {}).items():
            if key.endswith('_file') and '://' not in value:
                node['parameters'][key] = str((source.parent / value).resolve())
    edit(data)
    path = folder / 'system.yaml'
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def _dynamics(data):
    return next(n for n in data['nodes'] if n['name'] == 'dynamics')


def _system_with(edit):
    return top('system', lambda folder: _system(folder, edit))


def _add_parameter(name, key, value):
    def edit(data):
        node = next(n for n in data['nodes'] if n['name'] == name)
        node.setdefault('parameters', {})[key] = value
    return edit


CASES = [
    # the file's own keys
    c('apcs-campaign-2', top('apcs_campaign', 2), 'apcs_campaign', '2'),
    c('unknown-key', top('sample', 3), 'sample'),
    c('system-missing', top('system', '/nonexistent/system.yaml'), 'system',
      '/nonexistent/system.yaml'),
    c('system-int', top('system', 5), 'system', '5'),
    c('system-directory', top('system', lambda f: str(f)), 'system'),
    c('scenario-missing', top('scenario', '/nonexistent/s.yaml'), 'scenario',
      '/nonexistent/s.yaml'),
    c('duration-negative', top('duration', -1.0), 'duration', '-1'),
    c('duration-nan', top('duration', float('nan')), 'duration', 'nan'),
    c('duration-text', top('duration', 'long'), 'duration', 'long'),
    c('duration-off-step', top('duration', 20.0005), 'end_time', '20.0005'),
    c('duration-1e300', top('duration', 1e300), 'duration', '1e+300'),
    c('samples-zero', top('samples', 0), 'samples', '0'),
    c('samples-float', top('samples', 2.5), 'samples', '2.5'),
    c('samples-1e11', top('samples', 10**11), 'samples', '100000000000', '1,000,000'),
    c('name-climbs-out', top('name', '../../etc'), 'name', "'../../etc'"),
    c('name-a-number', top('name', 5), 'name', '5'),
    c('metrics-twice', top('metrics', ['rms_deg', 'peak_deg', 'rms_deg']), 'metrics',
      "['rms_deg'] listed twice"),
    c('seed-negative', top('seed', -3), 'seed', '-3'),
    c('plan-unknown', top('plan', 'sobol'), 'plan', 'sobol'),
    c('engine-unknown', top('engine', 'processes'), 'engine', 'processes'),
    c('parameters-empty', top('parameters', []), 'parameters'),
    c('parameters-mapping', top('parameters', {'a': 1}), 'parameters'),
    c('metric-unknown', top('metrics', ['peak_deg', 'wobble']), 'wobble'),
    c('budget-not-a-metric', top('budgets', {'wobble': 1.0}), 'budgets.wobble'),
    c('budget-text', top('budgets', {'rms_deg': 'small'}), 'budgets.rms_deg', 'small'),
    c('run-timeout-zero', top('run_timeout', 0), 'run_timeout', '0'),
    c('keep-bags-negative', top('keep_bags', -1), 'keep_bags', '-1'),
    c('noise-seeds-text', top('noise_seeds', 'yes'), 'noise_seeds', 'yes'),
    c('set-a-list', top('set', [1]), 'set'),
    # the parameters varied
    c('parameter-path-unknown-node', parameter(3, 'path', 'sensorz.rf.noise'), 'sensorz'),
    c('parameter-path-unknown-parameter', parameter(3, 'path', 'sensors.rf.noize'),
      'rf.noize'),
    c('parameter-path-plant-key', parameter(0, 'path', 'plant.bom.zeta'), 'bom'),
    c('parameter-names-twice', parameter(1, 'name', 'zeta_ASB'), 'zeta_ASB'),
    c('parameter-path-twice', parameter(1, 'path', 'plant.boom.zeta'), 'parameters[1].path',
      "'plant.boom.zeta'", 'each path once'),
    c('distribution-kind', distribution(3, kind='beta', low=0, high=1), 'beta'),
    c('distribution-low-high', distribution(3, kind='uniform', low=4e-6, high=1e-6),
      'low', 'high'),
    c('distribution-negative-noise', distribution(3, kind='uniform', low=-1e-6, high=1e-6),
      'noise'),
    c('distribution-percent-150', distribution(0, kind='percent', percent=150), 'zeta'),
    c('distribution-scenario-start-list-off-grid', lambda data, folder: data['parameters'].append(
        {'name': 'pulse_start', 'path': 'scenario.events[1].start',
         'distribution': {'kind': 'list', 'values': [8.0, 8.005]}}),
      'scenario.events[1].start', '8.005', 'multiple of the period'),
    c('distribution-scenario-start-uniform', lambda data, folder: data['parameters'].append(
        {'name': 'pulse_start', 'path': 'scenario.events[1].start',
         'distribution': {'kind': 'uniform', 'low': 8.0, 'high': 12.0}}),
      'scenario.events[1].start', 'uniform', "scenario's ticks"),
    # the system through the launch check
    c('set-unknown-node', top('set', {'dynamix': {'step': 0.001}}), 'dynamix'),
    c('set-unknown-parameter', top('set', {'dynamics': {'stepp': 0.001}}), 'stepp',
      "'step'"),
    c('set-step-text', top('set', {'dynamics': {'step': 'abc'}}), 'step', 'abc'),
    c('set-input-period-disagrees', top('set', {'dynamics': {
        'input_periods': [0.1, 0.02, 0.01]}}), 'input_periods', 'adcs/torque'),
    c('set-acs-period-off-grid', top('set', {'acs': {'period': 0.1005}}), '0.1005'),
    c('system-unknown-parameter', _system_with(_add_parameter('dynamics', 'stepp', 0.001)),
      'stepp'),
    c('system-clock-off-grid', _system_with(_add_parameter('dynamics', 'clock_period',
                                                           0.0105)), 'clock_period'),
    c('system-bad-namespace', _system_with(lambda d: d.update(namespace='/a b')), '/a b'),
    c('system-node-name', _system_with(lambda d: d['nodes'][1].update(name='sen sors')),
      'sen sors'),
]
