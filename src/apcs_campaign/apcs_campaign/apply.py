"""From a sample to a run: the system, its plant and scenario mappings and its overrides.

Paths (``parameters[i].path``):

- ``plant.<key>...``: a value of the plant file (docs/PLANT_FILE.md); dotted keys, ``[i]``
  for a list element, an appendage by its name (``plant.appendages.main_reflector.damping``);
  a quantity's ``value`` is implied. A relative draw scales every element of a list or matrix.
- ``plant.boom.zeta``, ``plant.boom.slope``, ``plant.boom.displacement``: the paper's Table 3
  critical parameters of the subreflector boom, as ``apcs_adcs.design.boom_variant`` applies
  them: the damping of every boom mode, and of each drive axis' mode its tip rotation about
  the axis (Phi'_AS) and tip translation along the axis' displacement direction (Phi_AS).
- ``scenario.events[i].<key>``: a value of the scenario file (``start``, ``duration``,
  ``value``, ``amplitude``, ``f0``, ``f1``).
- ``<node>.<parameter>``: a parameter of a node of the system (``sensors.rf.noise``,
  ``acs.kp``); its nominal value is the one the node would get, or its declared default.

:func:`nominal` checks every path against the base system and returns the nominal values;
:func:`check_ranges` refuses a distribution that can take a value out of the parameter's
allowed range. Both run when the campaign is prepared, before any run.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from apcs_bringup.engine import core_path, load_core_class
from apcs_bringup.system import System, load_system
from apcs_common.errors import ConfigurationError
from apcs_common.params import Parameters, resolve
from apcs_common.yamlfile import read_mapping

from .spec import BOOM, Campaign, CampaignError, Parameter

TOKEN = re.compile(r'([^.\[\]]+)|\[(\d+)\]')
# allowed ranges by the last key of a path: (low, high, low inclusive, high inclusive, what)
RANGES = {
    'damping': (0.0, 1.0, True, False, 'a damping ratio in [0, 1)'),
    'zeta': (0.0, 1.0, True, False, 'a damping ratio in [0, 1)'),
    'frequencies': (0.0, math.inf, False, False, 'a frequency > 0'),
    'mass': (0.0, math.inf, False, False, 'a mass > 0'),
    'bearing_stiffness': (0.0, math.inf, True, False, 'a stiffness >= 0'),
    'bearing_damping': (0.0, math.inf, True, False, 'a damping >= 0'),
    'noise': (0.0, math.inf, True, False, 'a standard deviation >= 0'),
    'quantization': (0.0, math.inf, True, False, 'a step >= 0'),
    'latency': (0.0, math.inf, True, False, 'a latency >= 0'),
    'range': (0.0, math.inf, False, False, 'a range > 0'),
    'period': (0.0, math.inf, False, False, 'a period > 0'),
    'torque_limit': (0.0, math.inf, False, False, 'a limit > 0'),
    'kp': (0.0, math.inf, True, False, 'a gain >= 0'),
    'ki': (0.0, math.inf, True, False, 'a gain >= 0'),
    'kd': (0.0, math.inf, True, False, 'a gain >= 0'),
    'start': (0.0, math.inf, True, False, 'a time >= 0'),
    'duration': (0.0, math.inf, False, False, 'a duration > 0'),
}


def _is_boom(steps: list) -> bool:
    """plant.boom.<zeta|slope|displacement>: one of the Table 3 trio."""
    return steps[:2] == ['plant', 'boom'] and len(steps) == 3 and steps[2] in BOOM


def tokens(path: str) -> list[str | int]:
    out: list[str | int] = []
    for key, index in TOKEN.findall(path):
        out.append(int(index) if index else key)
    return out


@dataclass
class Base:
    """The base configuration of a campaign: system, plant and scenario mappings."""

    system: System
    plant_file: Path
    plant: dict
    scenario_file: Path | None
    scenario: dict | None
    node_values: dict[str, dict]          # node -> the parameters it would get
    node_defaults: dict[str, dict]        # node -> its declared defaults


def base(campaign: Campaign) -> Base:
    """Read the campaign's system and the files it names; every node's declared parameters
    from its pure core (built once here)."""
    system = load_system(campaign.system)
    values, defaults = {}, {}
    for spec in system.nodes:
        resolved = resolve(spec.name, system.namespace, spec.params_files, spec.parameters,
                           campaign.fixed.get(spec.name))
        values[spec.name] = resolved
        path = core_path(spec)
        if path is None:
            raise CampaignError(f'{campaign.path}: node {spec.name!r} of {system.path} has no '
                                'pure core; a campaign runs on the in-process engine')
        source = Parameters(resolved, where=f'node {spec.name!r}')
        load_core_class(path, f'{system.path}: node {spec.name!r}')(
            source, name=spec.name, namespace=system.namespace)
        defaults[spec.name] = {name: d.default for name, d in source.declared.items()}
    for node in campaign.fixed:
        if node not in values:
            raise CampaignError(f'{campaign.path}: set: no node {node!r} in {system.path} '
                                f'(nodes: {sorted(values)})')
    plant_file = Path(values.get('dynamics', {}).get('plant_file', ''))
    plant = _yaml(plant_file, 'plant file')
    scenario_file = None
    scenario = None
    for spec in system.nodes:
        if 'scenario_file' in values[spec.name]:
            scenario_file = Path(campaign.scenario or values[spec.name]['scenario_file'])
            scenario = _yaml(scenario_file, 'scenario file')
    if campaign.scenario is not None and scenario is None:
        raise CampaignError(f'{campaign.path}: scenario: {system.path} has no scenario node '
                            'to give it to')
    return Base(system, plant_file, plant, scenario_file, scenario, values, defaults)


def _yaml(path: Path, what: str) -> dict:
    return read_mapping(path, what, CampaignError)


# -- finding a value ---------------------------------------------------------------------------
def _walk(root, steps: list, where: str):
    """(container, key) of the value that ``steps`` name in ``root``."""
    node, parent, key = root, None, None
    for step in steps:
        if isinstance(node, dict) and 'value' in node and not isinstance(step, int) \
                and step not in node:
            node = node['value']           # a quantity: its value, then the index
        if isinstance(step, int):
            if isinstance(node, dict) and 'value' in node:
                parent, key, node = node, 'value', node['value']
            if not isinstance(node, list) or step >= len(node):
                raise CampaignError(f'{where}: index [{step}] is not in {_short(node)}')
            parent, key, node = node, step, node[step]
        elif isinstance(node, list):
            named = [item for item in node if isinstance(item, dict) and item.get('name') == step]
            if not named:
                names = [item.get('name') for item in node if isinstance(item, dict)]
                raise CampaignError(f'{where}: no element named {step!r} (names: {names})')
            parent, key, node = node, node.index(named[0]), named[0]
        elif isinstance(node, dict):
            if step not in node:
                raise CampaignError(f'{where}: no key {step!r} (keys: {sorted(node)})')
            parent, key, node = node, step, node[step]
        else:
            raise CampaignError(f'{where}: {step!r} does not name anything in {_short(node)}')
    if isinstance(node, dict) and 'value' in node:
        parent, key, node = node, 'value', node['value']
    return parent, key


def _short(value) -> str:
    text = repr(value)
    return text if len(text) < 60 else text[:57] + '...'


def _numeric(value, where: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise CampaignError(f'{where}: the value {_short(value)} is not numeric') from None
    return array


def nominal(campaign: Campaign, found: Base) -> dict[str, Any]:
    """Parameter name -> its nominal value in the base configuration (checks every path)."""
    out = {}
    for parameter in campaign.parameters:
        where = f'{campaign.path}: {parameter.where}.path {parameter.path!r}'
        steps = tokens(parameter.path)
        head = steps[0]
        if head == 'plant':
            if _is_boom(steps):
                out[parameter.name] = _boom_nominal(found.plant, steps[2], where)
                continue
            parent, key = _walk(found.plant, steps[1:], where)
            out[parameter.name] = copy.deepcopy(parent[key])
        elif head == 'scenario':
            if found.scenario is None:
                raise CampaignError(f'{where}: the system has no scenario node')
            parent, key = _walk(found.scenario, steps[1:], where)
            out[parameter.name] = copy.deepcopy(parent[key])
        elif head in found.node_values:
            name = parameter.path[len(head) + 1:]
            values, defaults = found.node_values[head], found.node_defaults[head]
            if name not in defaults:
                import difflib
                close = difflib.get_close_matches(name, list(defaults), n=1)
                hint = f'; did you mean {close[0]!r}?' if close else ''
                raise CampaignError(f'{where}: node {head!r} has no parameter {name!r}{hint}')
            out[parameter.name] = copy.deepcopy(values.get(name, defaults[name]))
        else:
            raise CampaignError(f'{where}: {head!r} is not plant, scenario or a node of '
                                f'{found.system.path} ({sorted(found.node_values)})')
        if parameter.distribution.kind != 'list':
            _numeric(out[parameter.name], where)
    return out


def _boom_nominal(plant: dict, name: str, where: str) -> list[float]:
    """The nominal value of a Table 3 parameter on each drive axis (zeta: of each boom mode)."""
    from apcs_adcs.design import axis_modes
    try:
        sub = plant['subreflector']
        boom = sub['boom']
        if name == 'zeta':
            return [float(v) for v in boom['damping']['value']]
        rotation = np.array(boom['tip_rotation']['value'], dtype=float)
        translation = np.array(boom['tip_translation']['value'], dtype=float)
        return [float(a @ rotation[:, mode]) if name == 'slope' else
                float(d @ translation[:, mode]) for mode, a, d in axis_modes(sub)]
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise CampaignError(f'{where}: the plant has no subreflector boom with drive axes '
                            f'({exc})') from None


def check_ranges(campaign: Campaign, nominal_values: Mapping[str, Any],
                 scenario: Mapping[str, Any] | None = None) -> None:
    """Refuse a distribution that can give a value out of its parameter's allowed range; a
    draw of the base ``scenario`` (its mapping) is checked by the scenario file's own rules
    (``apcs_bringup.scenario``: the tick grid, Nyquist, ...), and a scenario time that must
    sit on the tick grid (an event's start, a pulse's duration) cannot be drawn from a
    continuous distribution."""
    for parameter in campaign.parameters:
        last = [t for t in tokens(parameter.path) if isinstance(t, str)][-1].split('.')[-1]
        allowed = RANGES.get(last)
        dist = parameter.distribution
        where = f'{campaign.path}: {parameter.where} ({parameter.path})'
        nominal_value = nominal_values[parameter.name]
        if _on_the_tick_grid(parameter, scenario) and dist.kind != 'list' and not dist.levels:
            raise CampaignError(f'{where}: a {dist.kind} draw of a scenario time falls between '
                                "the scenario's ticks, which its file refuses; expected kind "
                                'list (or grid levels) of multiples of its period')
        if dist.kind == 'list':
            draws = list(dist.values)
        else:
            low, high = dist.bounds()
            draws = [low, high] + (list(dist.levels) if dist.levels else [])
        candidates = []
        for draw in draws:
            if dist.relative:
                candidates.append(_numeric(nominal_value, where) * _numeric(draw, where))
            else:
                value = _numeric(draw, where)
                steps = tokens(parameter.path)
                in_file = steps[0] in ('plant', 'scenario') and not _is_boom(steps)
                if in_file and np.ndim(nominal_value) and not np.ndim(value) \
                        and dist.kind != 'list':
                    raise CampaignError(f'{where}: an absolute {dist.kind} draw is one number, '
                                        f'but the nominal value {_short(nominal_value)} is a '
                                        'list: make it relative, or name one element [i]')
                candidates.append(value)
        if scenario is not None and tokens(parameter.path)[0] == 'scenario':
            _check_scenario_draws(parameter, scenario, candidates, where)
        if allowed is None:
            continue
        low, high, low_in, high_in, what = allowed
        for value in candidates:
            flat = np.ravel(value)
            below = (flat < low) if low_in else (flat <= low)
            above = (flat > high) if high_in else (flat >= high)
            if np.isnan(flat).any() or below.any() or above.any():
                kind = ('a normal distribution is unbounded' if dist.kind == 'normal'
                        else f'its {dist.kind} draws reach {_short(value.tolist())}')
                raise CampaignError(f'{where}: {kind}, and {last} must be {what} (use '
                                    'truncnormal, or narrow the range)')


def _on_the_tick_grid(parameter, scenario: Mapping[str, Any] | None) -> bool:
    """Whether ``parameter`` is a scenario time that must be a multiple of its period: an
    event's start, or a pulse's duration."""
    steps = tokens(parameter.path)
    if steps[0] != 'scenario' or len(steps) != 4 or steps[1] != 'events':
        return False
    if steps[3] == 'start':
        return True
    events = (scenario or {}).get('events') or []
    index = steps[2]
    return (steps[3] == 'duration' and isinstance(index, int) and index < len(events)
            and isinstance(events[index], dict) and events[index].get('kind') == 'pulse')


def _check_scenario_draws(parameter, scenario: Mapping[str, Any], candidates, where: str):
    """Each candidate draw put in a copy of the scenario, which must then pass its file's
    rules."""
    from apcs_bringup.scenario import parse_scenario
    for value in candidates:
        trial = copy.deepcopy(dict(scenario))
        parent, key = _walk(trial, tokens(parameter.path)[1:], where)
        parent[key] = value.tolist() if isinstance(value, np.ndarray) else value
        try:
            parse_scenario(trial, 'the scenario')
        except ConfigurationError as exc:
            raise CampaignError(f'{where}: a draw of {_short(parent[key])} is refused: {exc}') \
                from None


# -- applying a sample -------------------------------------------------------------------------
@dataclass
class RunConfig:
    """What one run needs: the plant and scenario mappings to write, node overrides."""

    plant: dict
    scenario: dict | None
    overrides: dict[str, dict]


def configure(campaign: Campaign, found: Base, nominal_values: Mapping[str, Any],
              sample: Mapping[str, Any], seed: int | None) -> RunConfig:
    plant = copy.deepcopy(found.plant)
    scenario = copy.deepcopy(found.scenario)
    overrides: dict[str, dict] = {node: dict(values) for node, values in campaign.fixed.items()}
    for parameter in campaign.parameters:
        draw = sample[parameter.name]
        base_value = nominal_values[parameter.name]
        value = _drawn(base_value, draw, parameter)
        steps = tokens(parameter.path)
        where = f'{parameter.where}.path'
        if steps[0] == 'plant':
            if _is_boom(steps):
                _set_boom(plant, steps[2], value)
            else:
                parent, key = _walk(plant, steps[1:], where)
                parent[key] = value
        elif steps[0] == 'scenario':
            parent, key = _walk(scenario, steps[1:], where)
            parent[key] = value
        else:
            overrides.setdefault(steps[0], {})[parameter.path[len(steps[0]) + 1:]] = value
    if campaign.noise_seeds and seed is not None:
        for node, values in found.node_values.items():
            sensors = values.get('sensors', found.node_defaults[node].get('sensors'))
            if 'sensors' not in found.node_defaults[node]:
                continue
            for k, sensor in enumerate([sensors] if isinstance(sensors, str) else sensors):
                overrides.setdefault(node, {}).setdefault(f'{sensor}.seed', seed + k)
    return RunConfig(plant, scenario, overrides)


def _drawn(base_value, draw, parameter: Parameter):
    if not parameter.distribution.relative:
        return draw.item() if hasattr(draw, 'item') else draw
    scaled = np.array(base_value, dtype=float) * float(draw)
    return scaled.tolist() if scaled.ndim else float(scaled)


def _set_boom(plant: dict, name: str, value) -> None:
    from apcs_adcs.design import axis_modes
    sub = plant['subreflector']
    boom = sub['boom']
    values = value if isinstance(value, list) else None
    if name == 'zeta':
        count = len(boom['damping']['value'])
        boom['damping']['value'] = list(values) if values else [float(value)] * count
        return
    key = 'tip_rotation' if name == 'slope' else 'tip_translation'
    matrix = np.array(boom[key]['value'], dtype=float)
    for i, (mode, a, d) in enumerate(axis_modes(sub)):
        direction = a if name == 'slope' else d
        target = values[i] if values else float(value)
        matrix[:, mode] += (target - direction @ matrix[:, mode]) * direction
    boom[key]['value'] = matrix.tolist()


def write_run_files(config: RunConfig, found: Base, folder: Path) -> dict[str, dict]:
    """Write the run's plant (and scenario) into ``folder``; the overrides that point the
    dynamics (and the scenario node) at them."""
    overrides = {node: dict(values) for node, values in config.overrides.items()}
    plant_file = folder / found.plant_file.name
    plant_file.write_text(yaml.safe_dump(config.plant, sort_keys=False), encoding='utf-8')
    overrides.setdefault('dynamics', {})['plant_file'] = str(plant_file)
    if config.scenario is not None and found.scenario_file is not None:
        scenario_file = folder / found.scenario_file.name
        scenario_file.write_text(yaml.safe_dump(config.scenario, sort_keys=False),
                                 encoding='utf-8')
        for node, values in found.node_values.items():
            if 'scenario_file' in values:
                overrides.setdefault(node, {})['scenario_file'] = str(scenario_file)
    return overrides
