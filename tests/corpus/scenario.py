"""Bad scenario files: each case damages one thing in the installed ets6_disturbance scenario,
as data (the YAML loader's own faults are in corpus/yaml.py), and runs ``apcs-launch SYSTEM
--check`` on a copy of the ets6 system whose scenario node reads it (nothing starts). The
format: apcs_bringup/scenario.py, docs/SYSTEM_FILE.md."""
from __future__ import annotations

import copy
import functools
import math
from pathlib import Path

import yaml
from badinput import case

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'ros2_ws' / 'config'


@functools.cache
def _base() -> dict:
    return yaml.safe_load((CONFIG / 'scenarios' / 'ets6_disturbance.yaml').read_text())


def _system(scenario: Path) -> str:
    text = (CONFIG / 'systems' / 'ets6.yaml').read_text()
    return text.replace('../scenarios/ets6_disturbance.yaml', str(scenario))


def damaged(mutate):
    def build(folder: Path) -> list[str]:
        data = copy.deepcopy(_base())
        mutate(data)
        scenario = folder / 'scenario.yaml'
        scenario.write_text(yaml.safe_dump(data, sort_keys=False))
        system = folder / 'system.yaml'
        system.write_text(_system(scenario))
        return [str(system), '--check']
    return build


def s(id, mutate, *names, file=True):
    """A case; ``file``: the error names the scenario file (not: a rule of the whole run)."""
    names = ('scenario.yaml', *names) if file else names
    return case(f'scenario/{id}', 'apcs-launch', damaged(mutate), *names)


def top(key, value):
    def mutate(data):
        data[key] = value
    return mutate


def drop(key):
    def mutate(data):
        del data[key]
    return mutate


def event(index, key, value):
    """mutate: events[index][key] = value (value None: the key removed)."""
    def mutate(data):
        if value is None:
            del data['events'][index][key]
        else:
            data['events'][index][key] = value
    return mutate


STEP, PULSE = 0, 1           # the ets6 scenario: a step on adcs/command, then a pulse
CHIRP = {'kind': 'chirp', 'topic': 'disturbance/torque', 'start': 0.0, 'duration': 10.0,
         'amplitude': [0.0, 0.0, 0.01], 'unit': 'N m', 'f0': 0.1, 'f1': 1.0}


def chirp(**changes):
    def mutate(data):
        data['events'].append({**CHIRP, **changes})
    return mutate


CASES = [
    s('no-events-key', drop('events'), 'events', 'missing'),
    s('events-null', top('events', None), 'events', 'None'),
    s('events-a-mapping', top('events', {'kind': 'step'}), 'events', 'list'),
    s('events-text', top('events', 'step'), 'events', "'step'"),
    s('no-apcs-scenario', drop('apcs_scenario'), 'apcs_scenario', 'None'),
    s('apcs-scenario-2', top('apcs_scenario', 2), 'apcs_scenario', '2'),
    s('apcs-scenario-true', top('apcs_scenario', True), 'apcs_scenario', 'True'),
    s('unknown-top-level-key', top('evnets', []), 'evnets'),
    s('period-text', top('period', '0.01'), 'period', "'0.01'", 'text'),
    s('period-true', top('period', True), 'period', 'True', 'boolean'),
    s('period-zero', top('period', 0.0), 'period', '0.0'),
    s('period-negative', top('period', -0.01), 'period', '-0.01'),
    s('period-nan', top('period', math.nan), 'period', 'nan'),
    s('period-inf', top('period', math.inf), 'period', 'inf'),
    # no events: a period off the dynamics' grid, whatever its events' times
    s('period-off-the-dynamics-grid', lambda d: d.update(period=0.0015, events=[]), '0.0015',
      'step', file=False),
    s('event-a-list', lambda d: d['events'].append([1, 2]), 'events[2]', 'mapping'),
    s('event-unknown-key', event(STEP, 'stat', 1.0), 'events[0]', 'stat'),
    s('event-kind-unknown', event(STEP, 'kind', 'ramp'), 'events[0].kind', "'ramp'"),
    s('event-kind-missing', event(STEP, 'kind', None), 'events[0].kind', 'None'),
    s('event-topic-unknown', event(STEP, 'topic', 'acs/command'), 'events[0].topic',
      "'acs/command'"),
    s('event-unit-wrong', event(STEP, 'unit', 'rad/s'), 'events[0].unit', "'rad/s'"),
    s('event-value-text-element', event(STEP, 'value', ['0.05', 0.0]), 'events[0].value',
      "'0.05'", 'text'),
    s('event-value-true-element', event(STEP, 'value', [True, 0.0]), 'events[0].value',
      'True', 'boolean'),
    s('event-value-nan', event(STEP, 'value', [math.nan, 0.0]), 'events[0].value', 'nan'),
    s('event-value-three-for-two', event(STEP, 'value', [0.05, 0.0, 0.0]), 'events[0].value',
      '2 finite numbers'),
    s('event-value-a-number', event(PULSE, 'value', 1.0), 'events[1].value', '3'),
    s('event-value-missing', event(PULSE, 'value', None), 'events[1].value', 'None'),
    s('event-start-text', event(STEP, 'start', '1.0'), 'events[0].start', "'1.0'", 'text'),
    s('event-start-negative', event(STEP, 'start', -1.0), 'events[0].start', '-1.0'),
    s('event-start-1e300', event(STEP, 'start', 1e300), 'events[0]', '1e+300'),
    s('event-start-missing', event(STEP, 'start', None), 'events[0].start', 'None'),
    s('pulse-duration-zero', event(PULSE, 'duration', 0.0), 'events[1].duration', '0.0'),
    s('pulse-duration-missing', event(PULSE, 'duration', None), 'events[1].duration', 'None'),
    s('pulse-duration-true', event(PULSE, 'duration', True), 'events[1].duration', 'True'),
    s('chirp-f1-zero', chirp(f1=0.0), 'events[2].f1', '0.0'),
    s('period-1e-10', top('period', 1e-10), 'period', '1e-10', '1 ns'),
    s('period-1e300', top('period', 1e300), 'period', '1e+300'),
    s('chirp-f1-above-nyquist', chirp(f1=100.0), 'events[2].f1', '100 Hz', 'Nyquist'),
    s('event-start-between-ticks', event(STEP, 'start', 1.005), 'events[0].start', '1.005',
      'multiple of the period'),
    s('pulse-duration-between-ticks', event(PULSE, 'duration', 0.405), 'events[1].duration',
      '0.405', 'multiple of the period'),
    s('chirp-f0-negative', chirp(f0=-0.1), 'events[2].f0', '-0.1'),
    s('chirp-f0-text', chirp(f0='0.1'), 'events[2].f0', "'0.1'"),
    s('chirp-amplitude-missing', chirp(amplitude=None), 'events[2].amplitude', 'None'),
]
