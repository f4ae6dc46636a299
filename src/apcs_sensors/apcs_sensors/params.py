"""Configuration of one sensor: a frozen, validated dataclass, and its flat (ROS) form.

:class:`SensorParams` holds seconds and per-axis tuples and refuses anything malformed with a
:class:`~apcs_sensors.errors.ParameterError` that names the parameter (``earth.period``), the
value and what was expected. :func:`params_from_values` builds it from the flat values a ROS
node reads (sentinels ``-1`` = never, ``[]`` = no dropout, a number for every axis);
:func:`flat_values` is its inverse, used for the node's defaults.
"""

from __future__ import annotations

import array
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import numpy as np

from apcs_common.lockstep import MAX_TIME_S, seconds_to_ns

from .errors import ParameterError

NEVER = -1.0
"""Flat value of ``stuck_at`` and ``bias_step_time`` meaning: the fault never happens."""

AXIS_UNIT = '<axis unit>'
"""Placeholder unit in :data:`PARAMETERS`: the unit of the sensor's axes (rad, rad/s)."""


class ParameterSpec(NamedTuple):
    """One flat parameter of a sensor: name, unit, what it means, what it accepts."""

    name: str
    unit: str
    description: str
    constraint: str


PARAMETERS = (
    ParameterSpec('period', 's', 'sample period: one output at every tick t = n period',
                  'finite > 0, a multiple of the truth period'),
    ParameterSpec('latency', 's', 'the output at t is the truth at t - latency, linearly '
                  'interpolated in the received truth samples', 'finite >= 0'),
    ParameterSpec('noise', AXIS_UNIT, 'white-noise standard deviation, per axis',
                  'finite >= 0, one per axis (or one for all)'),
    ParameterSpec('bias', AXIS_UNIT, 'constant bias, per axis', 'finite, one per axis'),
    ParameterSpec('scale_factor', '1', 'scale-factor error, per axis: gain 1 + scale_factor',
                  'finite > -1, one per axis'),
    ParameterSpec('quantization', AXIS_UNIT, 'quantisation step, per axis; 0 = none',
                  'finite >= 0, one per axis'),
    ParameterSpec('range', AXIS_UNIT, 'saturation limit, per axis: output clipped to '
                  '[-range, +range]', '> 0 (inf = no limit), one per axis'),
    ParameterSpec('seed', '1', 'seed of the noise generator (numpy.random.default_rng)',
                  'integer >= 0'),
    ParameterSpec('stuck_at', 's', 'from this time on the output is frozen at its last value; '
                  '-1 = never', 'finite >= 0, or -1'),
    ParameterSpec('dropout', 's', '[start, end]: output NaN (still published) for start <= t '
                  '< end; [] = never', 'empty, or 0 <= start < end (end may be inf)'),
    ParameterSpec('bias_step_time', 's', 'from this time on bias_step adds to the bias; '
                  '-1 = never', 'finite >= 0, or -1'),
    ParameterSpec('bias_step', AXIS_UNIT, 'bias added from bias_step_time on, per axis',
                  'finite, one per axis'),
)
PARAMETER_NAMES = tuple(spec.name for spec in PARAMETERS)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_))


def _is_sequence(value: Any) -> bool:
    return isinstance(value, (Sequence, array.array, np.ndarray)) and not isinstance(value, str)


def _where(name: str, field: str) -> str:
    return f'{name}.{field}'


def _vector(name: str, field: str, value: Any, size: int, expectation: str,
            ok=lambda v: math.isfinite(v)) -> tuple[float, ...]:
    """A tuple of ``size`` floats from a number (every axis) or a sequence of ``size``."""
    expected = f'{size} values {expectation} (one per axis) or one value for all axes'
    if _is_number(value):
        values = (float(value),) * size
    elif _is_sequence(value) and all(_is_number(v) for v in value):
        values = tuple(float(v) for v in value)
    else:
        raise ParameterError(f'{_where(name, field)} = {value!r}: expected {expected}')
    if len(values) != size or not all(ok(v) for v in values):
        raise ParameterError(f'{_where(name, field)} = {list(values)!r}: expected {expected}')
    return values


def _time(name: str, field: str, value: Any, *, positive: bool = False,
          optional: bool = False) -> float | None:
    """A finite time [s], >= 0 (> 0 if ``positive``); None allowed if ``optional``."""
    if value is None and optional:
        return None
    bound = '> 0' if positive else '>= 0'
    expected = f'a finite time {bound} [s]' + (' or None (never)' if optional else '')
    if not _is_number(value) or not math.isfinite(value) or value < 0 or (
            positive and value <= 0):
        raise ParameterError(f'{_where(name, field)} = {value!r}: expected {expected}')
    if value > MAX_TIME_S:
        raise ParameterError(f'{_where(name, field)} = {value!r}: expected a time <= '
                             f'{MAX_TIME_S} s (the last time a stamp holds, int32 seconds)')
    return float(value)


@dataclass(frozen=True)
class SensorParams:
    """Validated configuration of one sensor. Times in seconds, values in the axes' unit.

    Every per-axis field accepts a number (the same for every axis) or one value per axis and
    is stored as a tuple of ``size`` floats.

    Attributes:
        name: the sensor's name (``earth``); errors name parameters as ``<name>.<field>``.
        size: number of axes.
        period: sample period [s]; ticks are t = n period.
        latency: delay of the output [s]: the output at t measures the truth at t - latency.
        noise: white-noise standard deviation per axis.
        bias: constant bias per axis.
        scale_factor: scale-factor error per axis (the gain is 1 + scale_factor).
        quantization: quantisation step per axis, 0 = none.
        range: saturation limit per axis (inf = none).
        seed: seed of ``numpy.random.default_rng``.
        stuck_at: time [s] from which the output is frozen, None = never.
        dropout: (start, end) [s]: output NaN for start <= t < end, None = never.
        bias_step_time: time [s] from which ``bias_step`` adds to the bias, None = never.
        bias_step: bias step per axis.
    """

    name: str
    size: int
    period: float
    latency: float = 0.0
    noise: Any = 0.0
    bias: Any = 0.0
    scale_factor: Any = 0.0
    quantization: Any = 0.0
    range: Any = math.inf
    seed: int = 0
    stuck_at: float | None = None
    dropout: tuple[float, float] | None = None
    bias_step_time: float | None = None
    bias_step: Any = 0.0

    def __post_init__(self):
        name = self.name
        if not isinstance(name, str) or not name:
            raise ParameterError(f'sensor name {name!r}: expected a non-empty string')
        if isinstance(self.size, bool) or not isinstance(self.size, int) or self.size < 1:
            raise ParameterError(f'{name}.size = {self.size!r}: expected an integer >= 1')
        n = self.size
        fix = self._fix
        fix('period', _time(name, 'period', self.period, positive=True))
        if seconds_to_ns(self.period, f'{name}.period') < 1:
            raise ParameterError(f'{name}.period = {self.period!r}: expected at least 1 ns')
        fix('latency', _time(name, 'latency', self.latency))
        fix('noise', _vector(name, 'noise', self.noise, n, 'finite >= 0',
                             lambda v: math.isfinite(v) and v >= 0))
        fix('bias', _vector(name, 'bias', self.bias, n, 'finite'))
        fix('scale_factor', _vector(name, 'scale_factor', self.scale_factor, n,
                                    'finite > -1', lambda v: math.isfinite(v) and v > -1))
        fix('quantization', _vector(name, 'quantization', self.quantization, n,
                                    'finite >= 0 (0 = none)',
                                    lambda v: math.isfinite(v) and v >= 0))
        fix('range', _vector(name, 'range', self.range, n, '> 0 (inf = no limit)',
                             lambda v: v > 0))
        seed = self.seed
        if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
            raise ParameterError(f'{name}.seed = {seed!r}: expected an integer >= 0')
        fix('seed', int(seed))
        fix('stuck_at', _time(name, 'stuck_at', self.stuck_at, optional=True))
        fix('dropout', self._check_dropout())
        fix('bias_step_time', _time(name, 'bias_step_time', self.bias_step_time,
                                    optional=True))
        fix('bias_step', _vector(name, 'bias_step', self.bias_step, n, 'finite'))

    def _fix(self, field: str, value: Any) -> None:
        object.__setattr__(self, field, value)

    def _check_dropout(self) -> tuple[float, float] | None:
        value = self.dropout
        if value is None:
            return None
        expected = 'None (never) or (start, end) [s] with 0 <= start < end, start finite'
        where = _where(self.name, 'dropout')
        if not _is_sequence(value) or len(value) != 2 or not all(_is_number(v) for v in value):
            raise ParameterError(f'{where} = {value!r}: expected {expected}')
        start, end = (float(v) for v in value)
        if not (math.isfinite(start) and start >= 0 and end > start):  # end > start: not NaN
            raise ParameterError(f'{where} = {[start, end]!r}: expected {expected}')
        if start > MAX_TIME_S or (math.isfinite(end) and end > MAX_TIME_S):
            raise ParameterError(f'{where} = {[start, end]!r}: expected times <= {MAX_TIME_S} s '
                                 '(the last time a stamp holds, int32 seconds), or end inf')
        return (start, end)

    # Integer nanoseconds (docs/LOCKSTEP.md section 1: stamps are compared as integers).

    @property
    def period_ns(self) -> int:
        return seconds_to_ns(self.period)

    @property
    def latency_ns(self) -> int:
        return seconds_to_ns(self.latency)

    @property
    def stuck_at_ns(self) -> int | None:
        return None if self.stuck_at is None else seconds_to_ns(self.stuck_at)

    @property
    def bias_step_time_ns(self) -> int | None:
        return None if self.bias_step_time is None else seconds_to_ns(self.bias_step_time)

    @property
    def dropout_ns(self) -> tuple[int, float] | None:
        """(start [ns], end [ns]); the end may be inf (a float)."""
        if self.dropout is None:
            return None
        start, end = self.dropout
        return seconds_to_ns(start), (end if math.isinf(end) else seconds_to_ns(end))


def _never(name: str, field: str, value: Any) -> Any:
    """The flat form's -1 = never becomes None; other negative numbers are refused here with
    the flat form's expectation."""
    if _is_number(value) and value == NEVER:
        return None
    if _is_number(value) and value < 0:
        raise ParameterError(f'{_where(name, field)} = {value!r}: expected a finite time '
                             f'>= 0 [s], or {NEVER:g} for never')
    return value


def params_from_values(defaults: SensorParams, values: Mapping[str, Any]) -> SensorParams:
    """:class:`SensorParams` from flat values (names of :data:`PARAMETERS`), the rest from
    ``defaults``.

    Flat conventions: ``stuck_at`` and ``bias_step_time`` -1 = never; ``dropout`` an empty
    sequence = never, else [start, end]; integers are accepted for floats.

    Raises:
        ParameterError: an unknown name, or a value that :class:`SensorParams` refuses.
    """
    name = defaults.name
    unknown = sorted(set(values) - set(PARAMETER_NAMES))
    if unknown:
        raise ParameterError(f'{name}: unknown parameters {unknown} (expected some of '
                             f'{list(PARAMETER_NAMES)})')
    kwargs = {spec.name: getattr(defaults, spec.name) for spec in PARAMETERS}
    for key, value in values.items():
        if key in ('stuck_at', 'bias_step_time'):
            value = _never(name, key, value)
        elif key == 'dropout' and _is_sequence(value) and len(value) == 0:
            value = None
        kwargs[key] = value
    return SensorParams(name=name, size=defaults.size, **kwargs)


def flat_values(params: SensorParams) -> dict[str, Any]:
    """The flat values of ``params`` (floats and lists of floats, ``seed`` an int), such that
    ``params_from_values(params, flat_values(params)) == params``."""
    out: dict[str, Any] = {}
    for spec in PARAMETERS:
        value = getattr(params, spec.name)
        if spec.name in ('stuck_at', 'bias_step_time'):
            value = NEVER if value is None else value
        elif spec.name == 'dropout':
            value = [] if value is None else list(value)
        elif isinstance(value, tuple):
            value = list(value)
        out[spec.name] = value
    return out


def describe(params: SensorParams) -> dict[str, str]:
    """Human-readable parameter values (for diagnostics and logs)."""
    return {f.name: repr(getattr(params, f.name)) for f in fields(params)}
