"""Bad plant files: each case damages one thing in an installed plant file (ets6 unless said),
as data (the YAML loader's own faults are in corpus/yaml.py), and runs ``apcs-linear PLANT
--list`` (which reads, validates and assembles the plant, and builds its linear model; no
run). The rules: docs/PLANT_FILE.md."""
from __future__ import annotations

import copy
import functools
import math
from pathlib import Path

import yaml
from badinput import case

ROOT = Path(__file__).resolve().parents[2]
PLANTS = ROOT / 'ros2_ws' / 'config' / 'plants'


@functools.cache
def _base(name: str) -> dict:
    return yaml.safe_load((PLANTS / f'{name}.yaml').read_text())


def damaged(mutate, plant: str = 'ets6'):
    def build(folder: Path) -> list[str]:
        data = copy.deepcopy(_base(plant))
        mutate(data)
        path = folder / 'plant.yaml'
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return [str(path), '--list']
    return build


def p(id, mutate, *names, plant='ets6'):
    return case(f'plant/{id}', 'apcs-linear', damaged(mutate, plant), *names)


def _at(data, where: str):
    """The mapping at a dotted path; ``appendages[1]`` picks a list item."""
    target = data
    for part in where.split('.'):
        if part.endswith(']'):
            key, _, index = part[:-1].partition('[')
            target = target[key][int(index)]
        else:
            target = target[part]
    return target


def setv(where: str, value):
    """mutate: the ``value`` of the quantity at ``where`` (``body.mass``) becomes ``value``."""
    def mutate(data):
        parent, _, key = where.rpartition('.')
        _at(data, parent)[key]['value'] = value
    return mutate


def setk(where: str, value):
    """mutate: the key at ``where`` becomes ``value`` (a whole entry)."""
    def mutate(data):
        parent, _, key = where.rpartition('.')
        (_at(data, parent) if parent else data)[key] = value
    return mutate


def drop(where: str):
    def mutate(data):
        parent, _, key = where.rpartition('.')
        del (_at(data, parent) if parent else data)[key]
    return mutate


def element(where: str, index: tuple[int, ...], value):
    """mutate: one element of the value of the quantity at ``where``."""
    def mutate(data):
        parent, _, key = where.rpartition('.')
        target = _at(data, parent)[key]['value']
        for i in index[:-1]:
            target = target[i]
        target[index[-1]] = value
    return mutate


NAN, INF = math.nan, math.inf
MASS = 'body.mass'
PADDLE = 'appendages[0]'

CASES = [
    # required keys and sections
    p('missing-apcs-plant', drop('apcs_plant'), 'apcs_plant', 'missing'),
    p('missing-name', drop('name'), 'name', 'missing'),
    p('missing-body', drop('body'), 'body', 'missing'),
    p('missing-body-mass', drop('body.mass'), 'body.mass', 'missing'),
    p('missing-body-inertia', drop('body.inertia'), 'body.inertia', 'missing'),
    p('missing-body-center-of-mass', drop('body.center_of_mass'), 'body.center_of_mass',
      'missing'),
    p('missing-appendage-frequencies', drop(f'{PADDLE}.frequencies'),
      'appendages[0].frequencies', 'missing'),
    p('missing-appendage-damping', drop(f'{PADDLE}.damping'), 'appendages[0].damping',
      'missing'),
    p('missing-appendage-P', drop(f'{PADDLE}.P'), 'appendages[0].P', 'missing'),
    p('missing-appendage-mass', drop(f'{PADDLE}.mass'), 'appendages[0].mass', 'missing'),
    p('missing-subreflector-boom', drop('subreflector.boom'), 'subreflector.boom', 'missing'),
    p('missing-subreflector-gamma', drop('subreflector.gamma'), 'subreflector.gamma',
      'missing'),
    p('missing-value', drop(f'{MASS}.value'), 'body.mass.value', 'missing'),
    p('missing-unit', drop(f'{MASS}.unit'), 'body.mass.unit', 'missing'),
    p('missing-source', drop(f'{MASS}.source'), 'body.mass.source', 'missing'),
    p('empty-source', setk(f'{MASS}.source', ' '), 'body.mass', 'source'),
    p('beam-without-a-value', setk('beam', None), 'beam', 'mapping'),
    p('appendages-without-a-value', setk('appendages', None), 'appendages', 'list'),
    p('subreflector-without-a-value', setk('subreflector', None), 'subreflector', 'mapping'),
    p('body-is-a-list', setk('body', [1, 2]), 'body', 'mapping'),
    p('unknown-top-level-key', setk('bodyy', {}), 'bodyy'),
    p('unknown-body-key', setk('body.mas', {}), 'mas'),
    p('unknown-quantity-key', setk(f'{MASS}.values', 1.0), 'values'),
    # versions and texts
    p('apcs-plant-2', setk('apcs_plant', 2), 'apcs_plant', '2'),
    p('apcs-plant-true', setk('apcs_plant', True), 'apcs_plant', 'True'),
    p('apcs-plant-text', setk('apcs_plant', '1'), 'apcs_plant', "'1'"),
    p('name-a-number', setk('name', 5), 'name', '5'),
    p('name-empty', setk('name', ''), 'name', "''"),
    # numbers that must be numbers
    p('mass-text', setv(MASS, '2000'), 'body.mass', "'2000'", 'text'),
    p('mass-true', setv(MASS, True), 'body.mass', 'True', 'boolean'),
    p('mass-null', setv(MASS, None), 'body.mass', 'None'),
    p('mass-a-mapping', setv(MASS, {'a': 1}), 'body.mass', "{'a': 1}"),
    p('mass-a-list', setv(MASS, [2000.0]), 'body.mass', 'shape'),
    p('mass-nan', setv(MASS, NAN), 'body.mass', 'nan'),
    p('mass-inf', setv(MASS, INF), 'body.mass', 'inf'),
    p('mass-negative', setv(MASS, -2000.0), 'body.mass', '-2000'),
    p('mass-zero', setv(MASS, 0.0), 'body.mass', '0'),
    p('mass-unit-g', setk(f'{MASS}.unit', 'g'), 'body.mass', "'g'"),
    p('center-of-mass-text-element', element('body.center_of_mass', (1,), '0.0'),
      'body.center_of_mass', "'0.0'"),
    p('center-of-mass-two-elements', setv('body.center_of_mass', [0.0, 0.0]),
      'body.center_of_mass', 'shape'),
    p('inertia-nan', element('body.inertia', (0, 0), NAN), 'body.inertia', 'nan'),
    p('inertia-ragged', element('body.inertia', (1,), [1.0, 2.0]), 'body.inertia',
      'rectangular'),
    p('inertia-not-symmetric', element('body.inertia', (0, 1), 100.0), 'body.inertia',
      'symmetric'),
    p('inertia-not-positive-definite', setv('body.inertia', [[1.0, 0, 0], [0, -1.0, 0],
                                                              [0, 0, 1.0]]),
      'body.inertia', 'positive definite'),
    p('wheel-momentum-true', element('body.wheels.momentum', (0,), True),
      'body.wheels.momentum', 'True'),
    p('dofs-unknown', setk('body.dofs', ['rx', 'qq']), 'body.dofs', 'qq'),
    p('dofs-twice', setk('body.dofs', ['rx', 'rx']), 'body.dofs', "'rx'"),
    # modes
    p('frequency-1e200', element(f'{PADDLE}.frequencies', (0,), 1e200),
      'appendages[0].frequencies', '1e+200'),
    p('frequency-1e7', element(f'{PADDLE}.frequencies', (0,), 1e7),
      'appendages[0].frequencies', '1e+07'),
    p('frequency-zero', element(f'{PADDLE}.frequencies', (0,), 0.0),
      'appendages[0].frequencies', '0'),
    p('frequency-negative', element(f'{PADDLE}.frequencies', (0,), -1.0),
      'appendages[0].frequencies', '-1'),
    p('frequency-text', element(f'{PADDLE}.frequencies', (0,), '0.75'),
      'appendages[0].frequencies', "'0.75'"),
    p('frequency-true', element(f'{PADDLE}.frequencies', (0,), True),
      'appendages[0].frequencies', 'True'),
    p('frequency-inf', element(f'{PADDLE}.frequencies', (0,), INF),
      'appendages[0].frequencies', 'inf'),
    p('frequencies-empty', setv(f'{PADDLE}.frequencies', []), 'appendages[0].frequencies'),
    p('damping-one', element(f'{PADDLE}.damping', (0,), 1.0), 'appendages[0].damping', '1'),
    p('damping-negative', element(f'{PADDLE}.damping', (0,), -0.1), 'appendages[0].damping',
      '-0.1'),
    p('damping-one-too-few', lambda d: _at(d, f'{PADDLE}.damping')['value'].pop(),
      'appendages[0].damping', 'shape'),
    p('P-nan', element(f'{PADDLE}.P', (2, 0), NAN), 'appendages[0].P', 'nan'),
    p('P-1e200', element(f'{PADDLE}.P', (2, 0), 1e200), 'mass matrix', 'positive definite'),
    p('P-one-column-too-few', lambda d: [row.pop() for row in _at(d, f'{PADDLE}.P')['value']],
      'appendages[0].P', 'shape'),
    p('boom-frequency-1e200', element('subreflector.boom.frequencies', (0,), 1e200),
      'subreflector.boom.frequencies', '1e+200'),
    p('bearing-stiffness-1e100', element('subreflector.bearing_stiffness', (0,), 1e100),
      'natural frequency', 'theta_AS.apm_az'),
    p('bearing-stiffness-1e308', element('subreflector.bearing_stiffness', (0,), 1e308),
      'not finite'),
    p('bearing-damping-1e100', element('subreflector.bearing_damping', (0,), 1e100),
      'damping rate'),
    p('gamma-inf', setv('subreflector.gamma', INF), 'subreflector.gamma', 'inf'),
    p('appendage-names-twice', lambda d: d['appendages'].append(copy.deepcopy(
        d['appendages'][0])), 'paddle_north', 'more than once'),
    p('apparatus1-mass-text', setv('body.mass', '10.0'), 'body.mass', "'10.0'",
      plant='apparatus1'),
]
