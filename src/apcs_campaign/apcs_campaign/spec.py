"""Campaign files: what to vary, how, how many runs, what to keep (docs/CAMPAIGN.md).

    apcs_campaign: 1
    name: boom_robustness
    system: ../systems/ets6.yaml        # relative to this file
    duration: 20.0                      # simulated seconds per run (0: the linear metrics only)
    samples: 200
    seed: 7
    plan: lhs                           # random | lhs | grid
    parameters:
      - {name: zeta_ASB, path: plant.boom.zeta, distribution: {kind: percent, percent: 30}}
      - {name: rf_noise, path: sensors.rf.noise,
         distribution: {kind: uniform, low: 1.0e-6, high: 4.0e-6}}
    metrics: [peak_after_disturbance_deg, reflector_share_deg, adcs_gain_change_db]
    budgets: {peak_after_disturbance_deg: 0.015, reflector_share_deg: 0.001}

Every key is checked when the file is read, before any run: unknown keys and paths, a
distribution whose values can leave the range a parameter allows (a negative mass or
frequency, a damping ratio outside [0, 1)), a sample count that is not an integer 1-1,000,000.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from apcs_bags.budget import PAPER_DEG
from apcs_common.errors import ConfigurationError
from apcs_common.yamlfile import read_mapping

PLANS = ('random', 'lhs', 'grid')
MAX_SAMPLES = 1_000_000       # runs of one campaign: its plan is drawn whole, in memory
KINDS = ('percent', 'uniform', 'normal', 'truncnormal', 'list')
ENGINES = ('inprocess', 'composed')
BOOM = ('zeta', 'slope', 'displacement')      # plant.boom.<name>: the paper's Table 3 trio
DEFAULT_METRICS = ('peak_after_disturbance_deg', 'rms_deg', 'reflector_share_deg')
DEFAULT_BUDGETS = {'peak_after_disturbance_deg': PAPER_DEG['total'],
                   'peak_deg': PAPER_DEG['total'],
                   'reflector_share_deg': PAPER_DEG['main_reflector']}


class CampaignError(ConfigurationError):
    """A campaign file that cannot be run (names the file, the key and the value)."""


@dataclass(frozen=True)
class Distribution:
    """How one parameter is drawn. ``relative``: the draw is a factor on the nominal value
    (``percent`` always is); else it is the value itself."""

    kind: str
    low: float = -math.inf
    high: float = math.inf
    mean: float = 0.0
    std: float = 0.0
    values: tuple = ()
    relative: bool = False
    levels: tuple = ()            # the grid plan's values (draws, as the other fields)

    def bounds(self) -> tuple[float, float]:
        """The smallest and largest draw."""
        if self.kind == 'list':
            numbers = [v for v in self.values if isinstance(v, (int, float))]
            return (min(numbers), max(numbers)) if numbers else (math.nan, math.nan)
        if self.kind == 'normal':
            return (-math.inf, math.inf) if self.std > 0 else (self.mean, self.mean)
        return self.low, self.high


@dataclass(frozen=True)
class Budget:
    """A metric's budget: the largest value allowed, or with ``lower`` the smallest."""

    bound: float
    lower: bool = False

    def met(self, value) -> bool:
        if value is None or not isinstance(value, (int, float)) or math.isnan(value):
            return False
        return value >= self.bound if self.lower else value <= self.bound

    def __str__(self) -> str:
        return f'>= {self.bound:g}' if self.lower else f'<= {self.bound:g}'


@dataclass(frozen=True)
class Parameter:
    name: str                     # the column of the results table
    path: str                     # plant.<...>, scenario.<...> or <node>.<parameter>
    distribution: Distribution
    where: str                    # 'parameters[i]', for messages


@dataclass(frozen=True)
class Campaign:
    name: str
    description: str
    path: Path
    system: Path
    duration: float
    samples: int
    seed: int
    plan: str
    parameters: tuple[Parameter, ...]
    metrics: tuple[str, ...]
    budgets: dict[str, 'Budget']
    references: dict[str, dict[str, float]] = field(default_factory=dict)  # metric -> label: x
    fixed: dict[str, dict[str, Any]] = field(default_factory=dict)   # node -> {param: value}
    noise_seeds: bool = True      # each run its own sensor noise (seeds from the run's seed)
    engine: str = 'inprocess'
    run_timeout: float = 600.0    # wall seconds one run may take
    keep_bags: int = 0
    scenario: Path | None = None  # a scenario file in place of the system's

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)


def load_campaign(path: str | Path) -> Campaign:
    return parse_campaign(read_mapping(path, 'campaign file', CampaignError), Path(path))


def _fail(path, where: str, message: str) -> CampaignError:
    return CampaignError(f'{path}: {where}: {message}')


def _number(path, where: str, value, *, positive=False, minimum=None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _fail(path, where, f'got {value!r}, expected a finite number')
    if positive and not value > 0:
        raise _fail(path, where, f'got {value!r}, expected > 0')
    if minimum is not None and value < minimum:
        raise _fail(path, where, f'got {value!r}, expected >= {minimum:g}')
    return float(value)


def _integer(path, where: str, value, minimum: int, maximum: int | None = None) -> int:
    if (isinstance(value, bool) or not isinstance(value, int) or value < minimum
            or (maximum is not None and value > maximum)):
        expected = f'>= {minimum}' if maximum is None else f'{minimum}-{maximum:,}'
        raise _fail(path, where, f'got {value!r}, expected an integer {expected}')
    return value


def parse_campaign(data, path: str | Path = '<memory>') -> Campaign:
    path = Path(path)
    if not isinstance(data, dict):
        raise _fail(path, '(top level)', 'expected a mapping')
    known = {'apcs_campaign', 'name', 'description', 'system', 'duration', 'samples', 'seed',
             'plan', 'parameters', 'metrics', 'budgets', 'references', 'set', 'noise_seeds',
             'engine', 'run_timeout', 'keep_bags', 'scenario'}
    unknown = sorted(set(data) - known)
    if unknown:
        raise _fail(path, '(top level)', f'unexpected key(s) {unknown}; expected some of '
                    f'{sorted(known)}')
    if data.get('apcs_campaign') != 1:
        raise _fail(path, 'apcs_campaign', f'got {data.get("apcs_campaign")!r}, expected 1')
    system = data.get('system')
    if not isinstance(system, str) or not system:
        raise _fail(path, 'system', f'got {system!r}, expected the path of a system file')
    system_path = (path.parent / system).resolve()
    if not system_path.is_file():
        raise _fail(path, 'system', f'{system!r} is not a file (looked for {system_path})')
    scenario = data.get('scenario')
    scenario_path = None
    if scenario is not None:
        if not isinstance(scenario, str) or not scenario:
            raise _fail(path, 'scenario', f'got {scenario!r}, expected the path of a scenario '
                        'file')
        scenario_path = (path.parent / scenario).resolve()
        if not scenario_path.is_file():
            raise _fail(path, 'scenario', f'{scenario!r} is not a file (looked for '
                        f'{scenario_path})')
    plan = data.get('plan', 'random')
    if plan not in PLANS:
        raise _fail(path, 'plan', f'got {plan!r}, expected one of {list(PLANS)}')
    duration = _number(path, 'duration', data.get('duration', 20.0), minimum=0.0)
    seed = _integer(path, 'seed', data.get('seed', 0), 0)
    raw_parameters = data.get('parameters')
    if not isinstance(raw_parameters, list) or not raw_parameters:
        raise _fail(path, 'parameters', f'got {raw_parameters!r}, expected a list of at '
                    'least one parameter')
    parameters = tuple(_parameter(path, i, raw, plan) for i, raw in enumerate(raw_parameters))
    names = [p.name for p in parameters]
    if len(set(names)) != len(names):
        raise _fail(path, 'parameters', f'names {names} are not distinct')
    targets = [p.path for p in parameters]
    for k, target in enumerate(targets):
        if target in targets[:k]:
            raise _fail(path, f'parameters[{k}].path', f'{target!r} is parameters'
                        f'[{targets.index(target)}]\'s too; expected each path once')
    if plan == 'grid':
        count = math.prod(len(p.distribution.levels) for p in parameters)
        if count > MAX_SAMPLES:
            raise _fail(path, 'parameters', f'a full factorial grid of these levels has '
                        f'{count:,} runs; expected at most {MAX_SAMPLES:,}')
        samples = data.get('samples', count)
        if samples != count:
            raise _fail(path, 'samples', f'got {samples!r}; a full factorial grid of these '
                        f'levels has {count} runs (leave samples out)')
    else:
        samples = _integer(path, 'samples', data.get('samples'), 1, MAX_SAMPLES)
    from .metrics import METRICS, TIME_DOMAIN
    metrics = data.get('metrics', list(DEFAULT_METRICS))
    if (not isinstance(metrics, list) or not metrics
            or not all(isinstance(m, str) for m in metrics)):
        raise _fail(path, 'metrics', f'got {metrics!r}, expected a list of metric names')
    doubled = sorted({m for m in metrics if metrics.count(m) > 1})
    if doubled:
        raise _fail(path, 'metrics', f'{doubled} listed twice; expected each metric once')
    for metric in metrics:
        if metric not in METRICS:
            raise _fail(path, 'metrics', f'unknown metric {metric!r}; expected some of '
                        f'{sorted(METRICS)}')
        if duration == 0 and metric in TIME_DOMAIN:
            raise _fail(path, 'metrics', f'{metric!r} comes from the run, and duration is 0 '
                        '(the linear metrics only)')
    budgets = data.get('budgets', {})
    if not isinstance(budgets, dict):
        raise _fail(path, 'budgets', f'got {budgets!r}, expected metric: largest value')
    merged = {k: Budget(v) for k, v in DEFAULT_BUDGETS.items() if k in metrics}
    for metric, value in budgets.items():
        if metric not in metrics:
            raise _fail(path, f'budgets.{metric}', f'not one of the metrics {metrics}')
        if isinstance(value, dict):
            if len(value) != 1 or next(iter(value)) not in ('min', 'max'):
                raise _fail(path, f'budgets.{metric}', f'got {value!r}, expected a number '
                            '(the largest value), {max: x} or {min: x}')
            (side, bound), = value.items()
            merged[metric] = Budget(_number(path, f'budgets.{metric}.{side}', bound),
                                    side == 'min')
        else:
            merged[metric] = Budget(_number(path, f'budgets.{metric}', value))
    references = data.get('references', {})
    if not isinstance(references, dict):
        raise _fail(path, 'references', f'got {references!r}, expected metric: '
                    '{label: value}')
    for metric, values in references.items():
        if metric not in metrics or not isinstance(values, dict):
            raise _fail(path, f'references.{metric}', f'expected one of the metrics {metrics} '
                        'with {label: value}')
        for label, value in values.items():
            _number(path, f'references.{metric}.{label}', value)
    fixed = data.get('set', {})
    if not isinstance(fixed, dict) or not all(isinstance(v, dict) for v in fixed.values()):
        raise _fail(path, 'set', f'got {fixed!r}, expected node: {{parameter: value}}')
    noise_seeds = data.get('noise_seeds', True)
    if not isinstance(noise_seeds, bool):
        raise _fail(path, 'noise_seeds', f'got {noise_seeds!r}, expected true or false')
    engine = data.get('engine', 'inprocess')
    if engine not in ENGINES:
        raise _fail(path, 'engine', f'got {engine!r}, expected one of {list(ENGINES)}')
    name = data.get('name', path.stem)
    if (not isinstance(name, str) or name.strip() != name or name in ('', '.', '..')
            or re.search(r'[/\\\x00-\x1f]', name)):
        raise _fail(path, 'name', f'got {name!r}, expected a plain name: it names one folder, '
                    "out/campaigns/NAME (no '/' or '\\', no control characters, not '.' or '..')")
    return Campaign(
        name=name, description=str(data.get('description', '')),
        path=path, system=system_path, scenario=scenario_path, duration=duration,
        samples=samples, seed=seed,
        plan=plan, parameters=parameters, metrics=tuple(metrics), budgets=merged,
        references={m: {str(k): float(v) for k, v in r.items()} for m, r in references.items()},
        fixed={str(k): dict(v) for k, v in fixed.items()}, noise_seeds=noise_seeds,
        engine=engine,
        run_timeout=_number(path, 'run_timeout', data.get('run_timeout', 600.0), positive=True),
        keep_bags=_integer(path, 'keep_bags', data.get('keep_bags', 0), 0))


def _parameter(path, i: int, raw, plan: str) -> Parameter:
    where = f'parameters[{i}]'
    if not isinstance(raw, dict):
        raise _fail(path, where, f'got {raw!r}, expected a mapping with name, path, '
                    'distribution')
    extra = sorted(set(raw) - {'name', 'path', 'distribution'})
    if extra:
        raise _fail(path, where, f'unexpected key(s) {extra}; expected name, path, '
                    'distribution')
    target = raw.get('path')
    if not isinstance(target, str) or '.' not in target:
        raise _fail(path, f'{where}.path', f'got {target!r}, expected plant.<key>..., '
                    'scenario.events[i].<key> or <node>.<parameter>')
    name = raw.get('name', target)
    if not isinstance(name, str) or not name:
        raise _fail(path, f'{where}.name', f'got {name!r}, expected a column name')
    return Parameter(name, target, _distribution(path, f'{where}.distribution',
                                                 raw.get('distribution'), plan), where)


def _bounds(path, where: str, raw) -> dict[str, float]:
    low = _number(path, f'{where}.low', raw.get('low'))
    high = _number(path, f'{where}.high', raw.get('high'))
    if not high > low:
        raise _fail(path, where, f'low {low:g} >= high {high:g}')
    return {'low': low, 'high': high}


def _distribution(path, where: str, raw, plan: str) -> Distribution:
    if not isinstance(raw, dict) or raw.get('kind') not in KINDS:
        kind = raw.get('kind') if isinstance(raw, dict) else raw
        raise _fail(path, where, f'kind {kind!r}; expected a mapping with kind one of '
                    f'{list(KINDS)}')
    kind = raw['kind']
    allowed = {'percent': {'percent'}, 'uniform': {'low', 'high'}, 'normal': {'mean', 'std'},
               'truncnormal': {'mean', 'std', 'low', 'high'}, 'list': {'values'}}[kind]
    extra = sorted(set(raw) - allowed - {'kind', 'relative', 'levels'})
    if extra:
        raise _fail(path, where, f'unexpected key(s) {extra} for kind {kind}; expected '
                    f'{sorted(allowed)} (and relative, levels)')
    relative = raw.get('relative', kind == 'percent')
    if not isinstance(relative, bool) or (kind == 'percent' and not relative):
        raise _fail(path, f'{where}.relative', f'got {relative!r}, expected true or false '
                    '(percent is always relative)')
    fields: dict[str, Any] = {'kind': kind, 'relative': relative}
    if kind == 'percent':
        percent = _number(path, f'{where}.percent', raw.get('percent'), positive=True)
        fields.update(low=1.0 - percent / 100.0, high=1.0 + percent / 100.0)
    elif kind == 'uniform':
        fields.update(_bounds(path, where, raw))
    elif kind in ('normal', 'truncnormal'):
        fields.update(mean=_number(path, f'{where}.mean', raw.get('mean')),
                      std=_number(path, f'{where}.std', raw.get('std'), positive=True))
        if kind == 'truncnormal':
            fields.update(_bounds(path, where, raw))
    else:
        values = raw.get('values')
        if not isinstance(values, list) or not values:
            raise _fail(path, f'{where}.values', f'got {values!r}, expected a non-empty list')
        fields['values'] = tuple(values)
    levels = raw.get('levels')
    if plan == 'grid':
        if kind == 'list':
            fields['levels'] = tuple(fields['values'])
        elif isinstance(levels, int) and not isinstance(levels, bool) and levels >= 2 \
                and kind in ('percent', 'uniform', 'truncnormal'):
            low, high = fields['low'], fields['high']
            fields['levels'] = tuple(low + (high - low) * k / (levels - 1)
                                     for k in range(levels))
        elif isinstance(levels, list) and levels:
            fields['levels'] = tuple(_number(path, f'{where}.levels[{k}]', v)
                                     for k, v in enumerate(levels))
        else:
            raise _fail(path, f'{where}.levels', f'got {levels!r}; the grid plan needs a list '
                        'of levels, or a count >= 2 over the range of a percent, uniform or '
                        'truncnormal distribution')
    elif levels is not None:
        raise _fail(path, f'{where}.levels', 'levels are for the grid plan only')
    return Distribution(**fields)
