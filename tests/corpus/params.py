"""Bad ROS 2 parameter files: each case damages one thing in the acs node's installed
parameter file (src/apcs_acs/config/acs.yaml), as text or data (the YAML loader's own faults
are in corpus/yaml.py), and runs ``apcs-launch SYSTEM --check`` on a copy of the ets6 system
whose acs node reads it (nothing starts). The file format: docs/NODES.md; the values' rules:
each node's declared parameters (``apcs-acs --help``)."""
from __future__ import annotations

import copy
import functools
import math
from pathlib import Path

import yaml
from badinput import case

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'ros2_ws' / 'config'
ACS = ROOT / 'src' / 'apcs_acs' / 'config' / 'acs.yaml'


@functools.cache
def _base() -> dict:
    return yaml.safe_load(ACS.read_text())


def _system(params: Path) -> str:
    text = (CONFIG / 'systems' / 'ets6.yaml').read_text()
    text = text.replace('../scenarios/', f'{CONFIG / "scenarios"}/')
    return text.replace('package://apcs_acs/config/acs.yaml', str(params))


def _write(folder: Path, params_text: str) -> list[str]:
    params = folder / 'acs_params.yaml'
    params.write_text(params_text)
    system = folder / 'system.yaml'
    system.write_text(_system(params))
    return [str(system), '--check']


def damaged(mutate):
    def build(folder: Path) -> list[str]:
        data = copy.deepcopy(_base())
        mutate(data)
        return _write(folder, yaml.safe_dump(data, sort_keys=False))
    return build


def text(content: str):
    return lambda folder: _write(folder, content)


def p(id, mutate, *names):
    return case(f'params/{id}', 'apcs-launch', damaged(mutate), *names)


def t(id, content, *names):
    return case(f'params/{id}', 'apcs-launch', text(content), *names)


def value(name, new):
    def mutate(data):
        data['/**']['ros__parameters'][name] = new
    return mutate


def element(name, index, new):
    def mutate(data):
        data['/**']['ros__parameters'][name][index] = new
    return mutate


def rename_top(key):
    def mutate(data):
        data[key] = data.pop('/**')
    return mutate


CASES = [
    # the file's structure
    p('top-key-another-node', rename_top('acss'), 'acs_params.yaml', 'acs'),
    p('top-key-sensors', rename_top('sensors'), 'acs_params.yaml', 'acs'),
    p('no-ros-parameters', lambda d: d.update({'/**': {'parameters': {'period': 0.1}}}),
      'acs_params.yaml', 'ros__parameters'),
    p('ros-parameters-a-list', lambda d: d.update({'/**': {'ros__parameters': [1, 2]}}),
      'acs_params.yaml', 'ros__parameters'),
    p('ros-parameters-null', lambda d: d.update({'/**': {'ros__parameters': None}}),
      'acs_params.yaml', 'ros__parameters'),
    p('section-a-number', lambda d: d.update({'/**': 5}), 'acs_params.yaml',
      'ros__parameters'),
    t('flow-duplicate-parameter', '/**:\n  ros__parameters: {period: 0.1, period: 0.2}\n',
      'acs_params.yaml', 'duplicate key', "'period'"),
    # parameter names
    p('unknown-parameter', value('kpp', [1.0, 1.0, 1.0]), 'kpp'),
    p('unknown-parameter-close-to-period', value('perod', 0.1), 'perod', 'period'),
    # numbers that must be numbers
    p('period-text', value('period', '0.1'), 'period', '0.1'),
    p('period-true', value('period', True), 'period', 'True'),
    p('period-nan', value('period', math.nan), 'period', 'nan'),
    p('period-inf', value('period', math.inf), 'period', 'inf'),
    p('period-negative', value('period', -0.1), 'period', '-0.1'),
    p('period-zero', value('period', 0.0), 'period', '0.0'),
    p('period-a-list', value('period', [0.1]), 'period', '[0.1]'),
    p('period-null', value('period', None), 'period', 'None'),
    p('period-off-the-dynamics-grid', value('period', 0.0995), 'period', '0.0995'),
    p('kp-text-element', element('kp', 0, '35.5'), 'kp', '35.5'),
    p('kp-true-element', element('kp', 1, True), 'kp', 'True'),
    p('kp-nan-element', element('kp', 2, math.nan), 'kp', 'nan'),
    p('kp-two-elements', value('kp', [1.0, 2.0]), 'kp', '3'),
    p('kp-a-mapping', value('kp', {'x': 35.5}), "'kp.x'"),   # a mapping nests names
    p('torque-limit-negative', element('torque_limit', 0, -0.2), 'torque_limit', '-0.2'),
    p('max-hold-text', value('max_hold', 'forever'), 'max_hold', 'forever'),
    p('max-hold-nan', value('max_hold', math.nan), 'max_hold', 'nan'),
    t('period-base-60-text', '/**:\n  ros__parameters:\n    period: "0:06"\n',
      'period', '0:06'),
]
