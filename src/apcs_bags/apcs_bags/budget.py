"""Pointing budget files (``apcs-analyze --budget FILE``; docs/POINTING.md).

    apcs_budget: 1
    windows:                       # [s], each > 0 (the defaults below)
      mean_s: 10.0                 # MPE's window, and each of PDE's two windows
      relative_s: 1.0              # RPE's window
      drift_separation_s: 20.0     # PDE: from the first window's start to the second's
    budgets:                       # name -> what is bounded, and the bound
      total: {contributor: total, index: ape, bound_deg: 0.015}
      main_reflector: {contributor: reflectors, index: ape, bound_deg: 0.001}
      adcs_control: {contributor: total, index: ape, bound_deg: 0.002}

``contributor`` is one of :data:`CONTRIBUTORS`, ``index`` one of ``ape mpe rpe pde``,
``axis`` (optional) one of ``x y norm`` (default ``norm``), ``bound_deg`` a number > 0 [deg];
``source`` (optional) is text saying where the bound comes from. Every key and value is
checked when the file is read, before the bag is: an unknown key, a value of the wrong kind,
a negative or zero bound or window is one line naming the file, the key, the value and what
was expected.

Without a file the paper's budgets apply (:data:`PAPER`): 0.015 deg total antenna pointing
accuracy, 0.001 deg from the main reflectors, 0.002 deg ADCS pointing control accuracy. The
repository's ``ros2_ws/config/budgets/ets6.yaml`` holds the same, with the reasoning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from apcs_common.errors import ConfigurationError
from apcs_common.numbers import kind
from apcs_common.yamlfile import read_mapping

from .ecss import AXES, INDICES, Windows

#: what a budget can bound: the total beam error, or one of its parts (docs/POINTING.md)
CONTRIBUTORS = {
    'total': 'beam error, truth/beam - adcs/command',
    'body': 'body attitude, S_body theta (truth/attitude)',
    'drive': 'APM drive minus the command, K_B theta_AS - adcs/command (truth/apm)',
    'boom': 'boom modes, K_E eta (truth/modes)',
    'reflectors': 'reflector modes, sum of K_V xi (truth/modes)',
    'other_modes': 'modes of the other appendages, K_V xi (truth/modes), when they move the beam',
    'sensor_noise': 'RF sensor error, sensors/rf - truth/beam (not in the beam error)',
}


class BudgetError(ConfigurationError):
    """A budget file that cannot be used (names the file, the key and the value)."""


@dataclass(frozen=True)
class Budget:
    """One bound: ``index`` of ``contributor`` on ``axis`` at most ``bound_deg`` [deg]."""

    name: str
    contributor: str
    index: str
    bound_deg: float
    axis: str = 'norm'
    source: str = ''

    def met(self, value: float | None) -> bool | None:
        """True or False, or None when the index could not be evaluated."""
        return None if value is None else bool(value <= self.bound_deg)


@dataclass(frozen=True)
class BudgetFile:
    windows: Windows = Windows()
    budgets: tuple[Budget, ...] = field(default_factory=tuple)
    path: str = '(the paper\'s budgets, no --budget)'

    def named(self, name: str) -> Budget | None:
        """The budget of that name, or None."""
        return next((b for b in self.budgets if b.name == name), None)


# [deg] the paper's pointing budget, the one home of these three figures
PAPER_DEG = {'total': 0.015, 'main_reflector': 0.001, 'adcs_control': 0.002}

PAPER = BudgetFile(Windows(), (
    Budget('total', 'total', 'ape', PAPER_DEG['total'],
           source='paper: total antenna pointing accuracy'),
    Budget('main_reflector', 'reflectors', 'ape', PAPER_DEG['main_reflector'],
           source='paper: the main reflectors\' share'),
    Budget('adcs_control', 'total', 'ape', PAPER_DEG['adcs_control'],
           source='paper: ADCS pointing control accuracy'),
))

_TOP = ('apcs_budget', 'windows', 'budgets')
_ENTRY = ('contributor', 'index', 'bound_deg', 'axis', 'source')


def _fail(path, where: str, message: str) -> BudgetError:
    return BudgetError(f'{path}: {where}: {message}')


def _positive(path, where: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _fail(path, where, f'{value!r} is {kind(value)}; expected a number > 0 [{unit}]')
    if not math.isfinite(value) or not value > 0:
        raise _fail(path, where, f'got {value!r}; expected a finite number > 0 [{unit}]')
    return float(value)


def _choice(path, where: str, value, choices) -> str:
    if not isinstance(value, str) or value not in choices:
        raise _fail(path, where, f'got {value!r}; expected one of {", ".join(choices)}')
    return value


def parse_budget(data: dict, path: str | Path = '<memory>') -> BudgetFile:
    """A budget file's mapping, checked (:class:`BudgetError` on the first fault)."""
    unknown = [key for key in data if key not in _TOP]
    if unknown:
        raise _fail(path, '(top level)', f'unexpected key {unknown[0]!r}; expected some of '
                    f'{", ".join(_TOP)}')
    if 'apcs_budget' not in data:
        raise _fail(path, 'apcs_budget', 'missing; expected apcs_budget: 1 (the format)')
    if data['apcs_budget'] != 1 or isinstance(data['apcs_budget'], bool):
        raise _fail(path, 'apcs_budget', f'got {data["apcs_budget"]!r}; expected 1')
    raw_windows = data.get('windows', {})
    if not isinstance(raw_windows, dict):
        raise _fail(path, 'windows', f'{raw_windows!r} is {kind(raw_windows)}; expected a '
                    f'mapping of {", ".join(Windows._fields)}')
    for key in raw_windows:
        if key not in Windows._fields:
            raise _fail(path, f'windows.{key}', f'unexpected key; expected some of '
                        f'{", ".join(Windows._fields)}')
    windows = Windows(**{key: _positive(path, f'windows.{key}', value, 's')
                         for key, value in raw_windows.items()})
    raw = data.get('budgets')
    if not isinstance(raw, dict) or not raw:
        raise _fail(path, 'budgets', f'{raw!r} is {kind(raw)}; expected a mapping of at least '
                    'one budget name to {contributor, index, bound_deg}')
    budgets = []
    for name, entry in raw.items():
        where = f'budgets.{name}'
        if not isinstance(name, str) or not name.strip():
            raise _fail(path, where, f'budget name {name!r}: expected a name (text)')
        if not isinstance(entry, dict):
            raise _fail(path, where, f'{entry!r} is {kind(entry)}; expected a mapping with '
                        'contributor, index and bound_deg')
        for key in entry:
            if key not in _ENTRY:
                raise _fail(path, f'{where}.{key}', f'unexpected key; expected some of '
                            f'{", ".join(_ENTRY)}')
        for key in ('contributor', 'index', 'bound_deg'):
            if key not in entry:
                raise _fail(path, f'{where}.{key}', 'missing; expected it in every budget')
        source = entry.get('source', '')
        if not isinstance(source, str):
            raise _fail(path, f'{where}.source', f'{source!r} is {kind(source)}; expected text')
        budgets.append(Budget(
            name=name,
            contributor=_choice(path, f'{where}.contributor', entry['contributor'],
                                tuple(CONTRIBUTORS)),
            index=_choice(path, f'{where}.index', entry['index'], INDICES),
            bound_deg=_positive(path, f'{where}.bound_deg', entry['bound_deg'], 'deg'),
            axis=_choice(path, f'{where}.axis', entry.get('axis', 'norm'), AXES),
            source=source))
    return BudgetFile(windows, tuple(budgets), str(path))


def load_budget(path: str | Path) -> BudgetFile:
    """Read and check a budget file (the project's YAML reader: one-line errors)."""
    return parse_budget(read_mapping(path, 'budget file', BudgetError), path)
