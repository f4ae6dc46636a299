"""Scenarios: timed commands and disturbances, read from a YAML file (no ROS).

    apcs_scenario: 1
    name: ets6_disturbance
    description: ...
    period: 0.01                       # s, the scenario node's tick
    events:
      - {kind: pulse, topic: disturbance/torque, start: 1.0, duration: 0.4,
         value: [1.0, 0.0, 0.0], unit: N m}
      - {kind: step, topic: adcs/command, start: 30.0, value: [0.05, 0.0], unit: deg}
      - {kind: chirp, topic: disturbance/torque, start: 0.0, duration: 200.0,
         amplitude: [0.0, 0.0, 0.02], unit: N m, f0: 0.05, f1: 3.0}

The value of a topic at time t is the sum of its active events: a step holds its value from
``start`` on, a pulse between ``start`` and ``start + duration``, a chirp is
amplitude * sin(2 pi (f0 tau + (f1 - f0) tau^2 / (2 duration))), tau = t - start, a linear
frequency sweep from f0 to f1 [Hz] over its duration. Angles may be given in deg (converted to
rad); everything else in SI. ``events`` is required: ``events: []`` for a scenario without
events (a file cut before its events must not read as one). Every number is a YAML number:
text (``start: "1.0"``) and booleans are refused (``apcs_common.numbers``). The node publishes
at its ticks only, so an event's ``start`` (and a pulse's ``duration``) must be a multiple of
``period``, and a chirp's f0 and f1 below the Nyquist frequency 1 / (2 period): an event off
the grid would be moved, and a sweep above it would alias, without a word.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from apcs_common.core import CLOCK_TYPE as CLOCK
from apcs_common.core import Diagnostic, TickCore
from apcs_common.errors import ConfigurationError, ParameterError
from apcs_common.numbers import describe_not_number, not_a_number, number
from apcs_common.lockstep import MAX_TIME_S, NS_PER_S
from apcs_common.params import string
from apcs_common.yamlfile import read_mapping

from apcs_common import wire

TOPICS = {'disturbance/torque': (3, ('N m',)), 'adcs/command': (2, ('rad', 'deg'))}
FRAMES = {'disturbance/torque': 'body', 'adcs/command': 'beam'}   # published in this order
VECTOR3 = 'geometry_msgs/msg/Vector3Stamped'
KINDS = ('step', 'pulse', 'chirp')


@dataclass(frozen=True)
class Event:
    kind: str
    topic: str
    start: float
    duration: float
    value: tuple[float, ...]     # step/pulse value or chirp amplitude, SI
    f0: float = 0.0
    f1: float = 0.0

    def __post_init__(self):
        start = round(self.start * NS_PER_S)
        end = math.inf if self.duration == math.inf else start + round(self.duration * NS_PER_S)
        object.__setattr__(self, '_span', (start, end))
        object.__setattr__(self, '_zero', tuple(0.0 * v for v in self.value))

    def at(self, t_ns: int) -> tuple[float, ...]:
        """Value at t [ns]; times are compared as integer nanoseconds, so a 0.4 s pulse is
        active on exactly 0.4 s worth of ticks."""
        start, end = self._span
        if t_ns < start:
            return self._zero
        if self.kind == 'step':
            return self.value
        if t_ns >= end:
            return self._zero
        if self.kind == 'pulse':
            return self.value
        tau = (t_ns - start) / NS_PER_S
        phase = 2 * math.pi * (self.f0 * tau + (self.f1 - self.f0) * tau * tau
                               / (2 * self.duration))
        sine = math.sin(phase)
        return tuple(v * sine for v in self.value)


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    period: float
    events: tuple[Event, ...]

    def value(self, topic: str, t_ns: int) -> tuple[float, ...]:
        """The sum of the topic's events at t [ns] (plain floats, summed in event order)."""
        total = (0.0,) * TOPICS[topic][0]
        for event in self.events:
            if event.topic == topic:
                total = tuple(a + b for a, b in zip(total, event.at(t_ns)))
        return total


def load_scenario(path: str | Path) -> Scenario:
    path = Path(path)
    return parse_scenario(read_mapping(path, 'scenario file'), path)


def parse_scenario(data, path: str | Path = '<memory>') -> Scenario:
    def fail(where: str, message: str) -> ConfigurationError:
        return ConfigurationError(f'{path}: {where}: {message}')

    if not isinstance(data, dict):
        raise fail('(top level)', 'expected a mapping')
    known = {'apcs_scenario', 'name', 'description', 'period', 'events'}
    unknown = sorted(set(data) - known)
    if unknown:
        raise fail('(top level)', f'unexpected key(s) {unknown}; expected {sorted(known)}')
    if isinstance(data.get('apcs_scenario'), bool) or data.get('apcs_scenario') != 1:
        raise fail('apcs_scenario', f'got {data.get("apcs_scenario")!r}, expected 1')
    period = _number(data.get('period', 0.01), fail, 'period', positive=True)
    if period > MAX_TIME_S or round(period * NS_PER_S) < 1:
        raise fail('period', f'got {period!r} s, expected a tick of at least 1 ns and at most '
                   f'{MAX_TIME_S} s')
    if 'events' not in data:
        raise fail('events', 'missing required key; expected a list of events (events: [] '
                   'for none)')
    if not isinstance(data['events'], list):
        raise fail('events', f'got {data["events"]!r}, expected a list of events (events: [] '
                   'for none)')
    events = []
    for i, raw in enumerate(data['events']):
        where = f'events[{i}]'
        if not isinstance(raw, dict):
            raise fail(where, f'expected a mapping, got {raw!r}')
        allowed = {'kind', 'topic', 'start', 'duration', 'value', 'amplitude', 'unit', 'f0', 'f1'}
        extra = sorted(set(raw) - allowed)
        if extra:
            raise fail(where, f'unexpected key(s) {extra}; expected some of {sorted(allowed)}')
        kind = raw.get('kind')
        if kind not in KINDS:
            raise fail(f'{where}.kind', f'got {kind!r}, expected one of {list(KINDS)}')
        topic = raw.get('topic')
        if topic not in TOPICS:
            raise fail(f'{where}.topic', f'got {topic!r}, expected one of {list(TOPICS)}')
        size, units = TOPICS[topic]
        unit = raw.get('unit', units[0])
        if unit not in units:
            raise fail(f'{where}.unit', f'got {unit!r}, expected one of {list(units)}')
        key = 'amplitude' if kind == 'chirp' else 'value'
        bad = not_a_number(raw.get(key))
        if bad is not None:
            raise fail(f'{where}.{key}', f'{describe_not_number(bad)}; expected {size} '
                       f'numbers [{unit}]')
        try:
            value = np.array(raw.get(key), dtype=float)
        except (TypeError, ValueError):
            raise fail(f'{where}.{key}', f'{raw.get(key)!r} is not a list of numbers') from None
        if value.shape != (size,) or not np.all(np.isfinite(value)):
            raise fail(f'{where}.{key}', f'got {raw.get(key)!r}, expected {size} finite numbers')
        if unit == 'deg':
            value = np.radians(value)
        start = _number(raw.get('start'), fail, f'{where}.start', minimum=0.0)
        duration = math.inf if kind == 'step' else _number(raw.get('duration'), fail,
                                                           f'{where}.duration', positive=True)
        if start + (0.0 if duration == math.inf else duration) > MAX_TIME_S:
            raise fail(where, f'start {start:g} s + duration {duration:g} s is beyond '
                       f'{MAX_TIME_S} s, the last time a stamp holds (int32 seconds)')
        _on_grid(start, period, fail, f'{where}.start', 'the event would begin at')
        if kind == 'pulse':
            _on_grid(duration, period, fail, f'{where}.duration', 'the pulse would last')
        f0 = f1 = 0.0
        if kind == 'chirp':
            f0 = _number(raw.get('f0'), fail, f'{where}.f0', minimum=0.0)
            f1 = _number(raw.get('f1'), fail, f'{where}.f1', positive=True)
            nyquist = 0.5 / period
            for name, frequency in (('f0', f0), ('f1', f1)):
                if frequency >= nyquist:
                    raise fail(f'{where}.{name}', f'{frequency:g} Hz is at or above {nyquist:g} '
                               f'Hz, the Nyquist frequency of the scenario\'s period {period:g} '
                               's: the sweep, sampled at each tick, would alias (expected a '
                               'lower frequency, or a shorter period)')
        events.append(Event(kind, topic, start, duration, tuple(value.tolist()), f0, f1))
    return Scenario(str(data.get('name', Path(str(path)).stem)), str(data.get('description', '')),
                    period, tuple(events))


def _on_grid(seconds: float, period: float, fail, where: str, effect: str) -> None:
    """Refuse a time that is not a whole number of scenario ticks: the node publishes at its
    ticks only, so the event would be moved without a word."""
    time_ns, period_ns = round(seconds * NS_PER_S), round(period * NS_PER_S)
    if time_ns % period_ns:
        moved = -(-time_ns // period_ns) * period_ns / NS_PER_S
        raise fail(where, f'{seconds!r} s is not a multiple of the period {period!r} s (the '
                   f'scenario\'s tick): {effect} {moved!r} s; expected a multiple')


def _number(value, fail, where, positive=False, minimum=None) -> float:
    try:
        return number(value, '', positive=positive, minimum=minimum)
    except ParameterError as exc:
        raise fail(where, str(exc)) from None


class ScenarioCore(TickCore):
    """The scenario node's core: ``disturbance/torque`` and ``adcs/command`` on every tick of
    its period, ticking on ``/clock`` (docs/LOCKSTEP.md section 3, with /clock as its only
    input) or on a truth topic (``tick_topic``); each is the scenario's value at the tick."""

    NAME = 'scenario'

    def __init__(self, params, name: str | None = None, namespace: str = '/'):
        super().__init__(name, namespace)
        # every parameter declared before any is refused (the --help lists them all)
        path = params.get('scenario_file', '', 'scenario file (YAML)', '', rule=string())
        tick_topic = params.get('tick_topic', '/clock', "topic it ticks on: '/clock' or a "
                                'truth topic (Vector3Stamped)', '', rule=string(nonempty=True))
        if not path:
            raise ConfigurationError("scenario_file = '': expected the path of a scenario file")
        self.scenario = load_scenario(path)
        kind = CLOCK if tick_topic == '/clock' else VECTOR3
        self.tick_on(self.scenario.period, {tick_topic: (kind, _nothing, None)})
        self._tick_topic = tick_topic
        self.outputs = {topic: VECTOR3 for topic in FRAMES}
        self.output_periods = {topic: self.period_ns for topic in FRAMES}

    def start(self, now: float) -> list:
        s = self.scenario
        return [Diagnostic(0, 'OK', 'started', f'scenario {s.name}: {len(s.events)} events, '
                           f'period {s.period:g} s', log=False)]

    def compute(self, t_ns: int, values: dict) -> list:
        out = []
        for topic, frame in FRAMES.items():
            value = self.scenario.value(topic, t_ns)
            out.append((topic, wire.vector3_stamped(t_ns, frame, (*value, 0.0)[:3])))
        return out


def _nothing(view) -> None:
    return None
