"""The ``sensors`` node's core, without ROS: a group of sensors, each answering the ticks of
its truth topic.

Each sensor takes the messages of its ``truth/*`` topic, stores every truth sample (also
between ticks) in its model, and at each tick of its period, once the truth stamped with the
tick has arrived, returns one measurement stamped with the tick on ``sensors/*``
(docs/LOCKSTEP.md section 3). The model (``model.py``) does the work; the message forms are in
``codecs.py``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import math

from apcs_common import wire
from apcs_common.core import Core, Diagnostic, Log
from apcs_common.lockstep import format_time
from apcs_common.params import checked_by

from .codecs import CODECS, Codec
from .errors import ParameterError
from .kinds import DEFAULT_SENSORS, KINDS, SensorKind, kind_named
from .model import Measurement, SensorModel
from .params import AXIS_UNIT, PARAMETERS, describe, flat_values, params_from_values

NAME = 'sensors'


class Channel(NamedTuple):
    """One hosted sensor: its kind, message codec and model."""

    kind: SensorKind
    codec: Codec
    model: SensorModel


class SensorsCore(Core):
    """The sensors named by the parameter ``sensors``, with parameters ``<sensor>.<name>``."""

    NAME = NAME

    def __init__(self, params, name: str | None = None, namespace: str = '/'):
        super().__init__(name, namespace)
        names = params.get('sensors', list(DEFAULT_SENSORS),
                           f'sensors hosted by this node, some of {list(KINDS)}', '',
                           rule=checked_by('a list of distinct sensor names, at least one, '
                                           f'each one of {", ".join(map(repr, KINDS))}'))
        names = [names] if isinstance(names, str) else names
        if (not isinstance(names, list) or not names or len(set(map(repr, names))) != len(names)
                or not all(isinstance(n, str) for n in names)):
            raise ParameterError(f'sensors = {names!r}: expected distinct names, at least one, '
                                 f'of {list(KINDS)}')
        self.channels: list[Channel] = []
        for sensor in names:
            kind = kind_named(sensor)
            model = SensorModel(params_from_values(kind.defaults, self._declare(params, kind)))
            self.channels.append(Channel(kind, CODECS[sensor], model))
        self._by_topic: dict[str, list[Channel]] = {}
        for channel in self.channels:
            codec = channel.codec
            self._by_topic.setdefault(codec.truth_topic, []).append(channel)
            self.inputs[codec.truth_topic] = codec.truth_type
            self.outputs[codec.output_topic] = codec.output_type
            self.output_periods[codec.output_topic] = channel.model.params.period_ns
        self._decoders = {topic: wire.decoder(kind) for topic, kind in self.inputs.items()}
        self._truth_errors: dict[str, str] = {}   # sensor -> error of its last truth message
        self._names = names
        self._t_ns = 0

    @staticmethod
    def _declare(params, kind: SensorKind) -> dict[str, Any]:
        defaults = flat_values(kind.defaults)
        axes = ', '.join(kind.axes)
        values = {}
        for spec in PARAMETERS:
            unit = kind.unit if spec.unit == AXIS_UNIT else spec.unit
            default = defaults[spec.name]
            values[spec.name] = params.get(
                f'{kind.name}.{spec.name}', default,
                f'{kind.title} ({axes}): {spec.description}',
                '' if unit == '1' else unit,
                # the one empty list, dropout, is a list of times
                kind='double[]' if isinstance(default, list) and not default else '',
                rule=checked_by(spec.constraint))
        return values

    def start(self, now: float) -> list:
        return [*(Diagnostic(0, 'OK', c.kind.name, f'started: {c.codec.truth_topic} -> '
                             f'{c.codec.output_topic}', describe(c.model.params), log=False)
                  for c in self.channels),
                Log('OK', f'sensors {self._names} started')]

    def receive(self, topic: str, data: bytes, now: float) -> list:
        try:
            view = self._decoders[topic](data)
        except wire.WireError as exc:
            name = topic if topic.startswith('/') else f'{self.namespace.rstrip("/")}/{topic}'
            return [Diagnostic(self._t_ns, 'ERROR', topic, f'{name}: message dropped: {exc}')]
        t_ns = wire.stamp_ns(view.header)
        self._t_ns = max(self._t_ns, t_ns)
        out = []
        for channel in self._by_topic[topic]:
            name = channel.kind.name
            try:
                truth = channel.codec.truth(view)
                self._truth_errors.pop(name, None)
            except ValueError as exc:
                truth = (math.nan,) * channel.kind.size
                if self._truth_errors.get(name) != str(exc):  # report once, not every message
                    self._truth_errors[name] = str(exc)
                    out.append(Diagnostic(t_ns, 'ERROR', name, f'{topic} stamped '
                                          f'{format_time(t_ns)}: {exc}; taken as NaN'))
            for measurement in channel.model.receive(t_ns, truth):
                out.append((channel.codec.output_topic,
                            channel.codec.output(measurement, channel.model.params)))
                if measurement.changed:
                    out.extend(self._faults(channel, measurement))
        return out

    @staticmethod
    def _faults(channel: Channel, m: Measurement) -> list:
        active = sorted(fault.value for fault in m.faults)
        text = f'faults active: {", ".join(active)}' if active else 'no fault active'
        level = 'WARN' if active else 'OK'
        return [Diagnostic(m.t_ns, level, channel.kind.name, text,
                           {'time': format_time(m.t_ns), 'faults': ' '.join(active)}, log=False),
                Log(level, f'{channel.kind.name} at {format_time(m.t_ns)}: {text}')]
