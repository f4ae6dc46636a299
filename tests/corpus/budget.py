"""Bad pointing budget files (``apcs-analyze BAG --budget FILE``, docs/POINTING.md): each case
damages one thing in the repository's ros2_ws/config/budgets/ets6.yaml, and names a bag that
does not exist: the budget must be refused first, before the bag is read (an error about the
bag would not name what the case expects). Also the window options' bad values."""
from __future__ import annotations

import copy
from pathlib import Path

import yaml
from badinput import case

ROOT = Path(__file__).resolve().parents[2]
BUDGET = ROOT / 'ros2_ws' / 'config' / 'budgets' / 'ets6.yaml'


def base() -> dict:
    return yaml.safe_load(BUDGET.read_text())


def damaged(mutate):
    def build(folder: Path) -> list[str]:
        data = copy.deepcopy(base())
        mutate(data)
        path = folder / 'budget.yaml'
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return [str(folder / 'no-bag'), '--budget', str(path)]
    return build


def text(body: str):
    def build(folder: Path) -> list[str]:
        path = folder / 'budget.yaml'
        path.write_text(body)
        return [str(folder / 'no-bag'), '--budget', str(path)]
    return build


def c(id, build, *names):
    return case(f'budget/{id}', 'apcs-analyze', build, *names)


def entry(name, key, value):
    def mutate(data):
        data['budgets'][name][key] = value
    return mutate


def windows(key, value):
    def mutate(data):
        data['windows'][key] = value
    return mutate


def top(key, value):
    def mutate(data):
        data[key] = value
    return mutate


def drop(name, key):
    def mutate(data):
        del data['budgets'][name][key]
    return mutate


CASES = [
    c('bound-negative', damaged(entry('total', 'bound_deg', -0.015)), 'budgets.total.bound_deg',
      '-0.015', '> 0'),
    c('bound-zero', damaged(entry('adcs_control', 'bound_deg', 0)), 'adcs_control.bound_deg',
      '0', '> 0'),
    c('bound-text', damaged(entry('total', 'bound_deg', '0.015')), 'bound_deg', "'0.015'",
      'text'),
    c('bound-boolean', damaged(entry('total', 'bound_deg', True)), 'bound_deg', 'True',
      'a boolean'),
    c('bound-nan', damaged(entry('total', 'bound_deg', float('nan'))), 'bound_deg', 'nan',
      'finite'),
    c('bound-missing', damaged(drop('main_reflector', 'bound_deg')),
      'budgets.main_reflector.bound_deg', 'missing'),
    c('bound-list', damaged(entry('total', 'bound_deg', [0.015])), 'bound_deg', 'a list'),
    c('entry-unknown-key', damaged(entry('total', 'bound', 0.015)), 'budgets.total.bound',
      'unexpected key'),
    c('contributor-unknown', damaged(entry('total', 'contributor', 'thermal')), 'contributor',
      "'thermal'", 'total, body'),
    c('index-unknown', damaged(entry('total', 'index', 'rms')), 'index', "'rms'",
      'ape, mpe, rpe, pde'),
    c('index-upper-case', damaged(entry('total', 'index', 'APE')), 'index', "'APE'"),
    c('axis-unknown', damaged(entry('total', 'axis', 'z')), 'axis', "'z'", 'x, y, norm'),
    c('source-number', damaged(entry('total', 'source', 3)), 'source', '3', 'text'),
    c('entry-not-mapping', damaged(lambda d: d['budgets'].update(total=0.015)),
      'budgets.total', '0.015', 'a number'),
    c('budgets-empty', damaged(top('budgets', {})), 'budgets', 'at least one'),
    c('budgets-list', damaged(top('budgets', [0.015])), 'budgets', 'a list'),
    c('window-negative', damaged(windows('mean_s', -10.0)), 'windows.mean_s', '-10.0', '> 0'),
    c('window-zero', damaged(windows('relative_s', 0)), 'windows.relative_s', '0', '> 0'),
    c('window-text', damaged(windows('drift_separation_s', '20 s')),
      'windows.drift_separation_s', "'20 s'", 'text'),
    c('window-infinite', damaged(windows('mean_s', float('inf'))), 'windows.mean_s', 'inf',
      'finite'),
    c('window-unknown-key', damaged(windows('mean', 10.0)), 'windows.mean', 'unexpected key'),
    c('windows-not-mapping', damaged(top('windows', 10.0)), 'windows', '10.0', 'a number'),
    c('top-unknown-key', damaged(top('budget', {})), "'budget'", 'unexpected key'),
    c('version-missing', damaged(lambda d: d.pop('apcs_budget')), 'apcs_budget', 'missing'),
    c('version-2', damaged(top('apcs_budget', 2)), 'apcs_budget', '2', 'expected 1'),
    c('duplicate-key', text('apcs_budget: 1\nbudgets:\n  total: {contributor: total, index: '
                            'ape, bound_deg: 0.015}\n  total: {contributor: total, index: ape, '
                            'bound_deg: 0.002}\n'), 'duplicate key', "'total'"),
    c('yaml11-boolean', text('apcs_budget: 1\nbudgets:\n  total: {contributor: total, index: '
                             'ape, bound_deg: yes}\n'), "'yes'", 'YAML 1.1'),
    c('not-yaml', text('apcs_budget: 1\nbudgets: {total: [\n'), 'budget.yaml', 'not valid YAML'),
    c('empty-file', text(''), 'budget.yaml', 'empty'),
    c('top-level-list', text('- 0.015\n'), 'budget.yaml', 'a mapping'),
    c('missing-file', lambda folder: [str(folder / 'no-bag'), '--budget',
                                      str(folder / 'nothing.yaml')], '--budget', 'nothing.yaml'),
    # the window options, on the command line
    c('option-mean-window-zero', lambda folder: [str(folder / 'no-bag'), '--mean-window', '0'],
      '--mean-window', '0'),
    c('option-relative-window-negative', lambda folder: [str(folder / 'no-bag'),
                                                         '--relative-window', '-1'],
      '--relative-window', '-1'),
    c('option-drift-separation-nan', lambda folder: [str(folder / 'no-bag'),
                                                     '--drift-separation', 'nan'],
      '--drift-separation', 'nan'),
]
