"""The sensor model: truth in, one measurement per tick out (docs/LOCKSTEP.md section 3).

At each tick t = n T (T = ``period``), in this order:

1. latency:      y = truth(t - L), linearly interpolated between the stored truth samples
                 around t - L (exact at a sample); before the first sample, the first sample;
2. scale factor: y = (1 + s) y                       (s = ``scale_factor``, per axis)
3. bias:         y = y + b + (b_step if t >= t_step)  (``bias``, ``bias_step``,
                 ``bias_step_time``)
4. noise:        y = y + sigma w_n,  w_n ~ N(0, I)   (one draw of ``size`` standard normals per
                 tick from ``numpy.random.default_rng(seed)``: the n-th output uses the n-th
                 draw, whatever the wall timing and the faults)
5. saturation:   y = clip(y, -r, +r)                 (r = ``range``)
6. quantisation: y = q rint(y / q) where q > 0      (round half to even; a saturated output
                 is quantised too, so |y| <= r + q / 2)
7. faults:       stuck   (t >= t_stuck): y = the value of steps 1-6 output at the last tick
                         before t_stuck (or, if there is none, at the first tick), frozen;
                 dropout (t0 <= t < t1): y = NaN (the sensor still publishes).

All fault times compare with the output time t (the stamp). The state is explicit and depends
only on the truth samples received and the configuration, so a run is reproducible bit for bit.

The arithmetic is per axis in plain floats (a sensor has one to three axes: about five times
faster than the same operations on arrays); each step is the same IEEE operation NumPy makes
per element, so the outputs equal an array implementation of the steps bit for bit
(tests/test_sensors.py checks one). The normal draws are taken ``NOISE_BLOCK`` ticks at a
time: a Generator's stream does not depend on how its draws are grouped.
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple

import numpy as np

from apcs_common.lockstep import TickGate, format_time

from .errors import MeasurementError
from .history import MAX_SAMPLES, TruthHistory
from .params import SensorParams

TRUTH = 'truth'
"""Name of the model's single input in its tick gate."""
NOISE_BLOCK = 1024
"""Ticks of normal draws taken from the generator at once."""
NO_FAULTS: frozenset = frozenset()


class Fault(enum.Enum):
    """Injectable faults (the bias step is reported as one)."""

    BIAS_STEP = 'bias_step'
    STUCK = 'stuck'
    DROPOUT = 'dropout'


class Measurement(NamedTuple):
    """One output of a sensor.

    Attributes:
        t_ns: the tick, the output's stamp [ns].
        value: measured value per axis (NaN in a dropout).
        faults: faults active at t_ns.
        changed: the set of active faults differs from the previous output's (no fault
            before the first output).
    """

    t_ns: int
    value: tuple[float, ...]
    faults: frozenset[Fault]
    changed: bool


class SensorModel:
    """One sensor: stores truth samples and outputs a measurement at each of its ticks.

    Args:
        params: the configuration (validated).
        max_history: hard bound of the stored truth samples.
    """

    def __init__(self, params: SensorParams, max_history: int = MAX_SAMPLES):
        self.params = params
        self._history = TruthHistory(params.size, max_history)
        self._gate = TickGate([TRUTH], params.period_ns)
        self._rng = np.random.default_rng(params.seed)
        self._normals: list[float] = []
        self._normal_at = 0
        self._size = params.size
        self._axes = range(params.size)
        self._gain = tuple(1.0 + v for v in params.scale_factor)
        self._bias = tuple(params.bias)
        self._bias_step = tuple(params.bias_step)
        self._sigma = tuple(params.noise)
        self._range = tuple(params.range)
        self._low = tuple(-v for v in params.range)
        self._q = tuple(params.quantization)
        self._any_q = any(q > 0 for q in self._q)
        self._period = params.period_ns
        self._latency = params.latency_ns
        self._stuck_at = params.stuck_at_ns
        self._dropout = params.dropout_ns
        self._step_at = params.bias_step_time_ns
        self._any_fault = (self._stuck_at is not None or self._dropout is not None
                           or self._step_at is not None)
        self._last_tick: int | None = None
        self._last_value: tuple[float, ...] | None = None
        self._stuck_value: tuple[float, ...] | None = None
        self._faults: frozenset[Fault] = NO_FAULTS

    @property
    def last_tick(self) -> int | None:
        """The last tick output [ns], None before the first."""
        return self._last_tick

    @property
    def next_tick(self) -> int:
        """The tick the model waits for [ns]."""
        return self._gate.next_tick

    @property
    def history_length(self) -> int:
        return len(self._history)

    def receive(self, t_ns: int, truth) -> list[Measurement]:
        """Store a truth sample stamped ``t_ns``; return the measurements of the ticks it
        completes (none, or the tick t_ns when it is on the grid), in order.

        Samples between ticks are stored for the latency interpolation but not waited for;
        samples older than the last tick output are ignored (LOCKSTEP.md section 3.3).

        Raises:
            MeasurementError: ``truth`` does not have ``size`` components.
        """
        try:
            value = tuple(map(float, truth))
        except (TypeError, ValueError):
            value = None
        if value is None or len(value) != self._size:
            raise MeasurementError(f'{self.params.name}: truth stamped {format_time(t_ns)} has '
                                   f'shape {np.shape(truth)}, expected ({self._size},)')
        if self._last_tick is not None and t_ns < self._last_tick:
            return []
        self._history.add(t_ns, value)
        return [self.measure(tick) for tick, _ in self._gate.add(TRUTH, t_ns, None)]

    def faults_at(self, t_ns: int) -> frozenset[Fault]:
        """The faults configured to be active at t_ns."""
        active = set()
        if self._step_at is not None and t_ns >= self._step_at:
            active.add(Fault.BIAS_STEP)
        if self._stuck_at is not None and t_ns >= self._stuck_at:
            active.add(Fault.STUCK)
        if self._dropout is not None and self._dropout[0] <= t_ns < self._dropout[1]:
            active.add(Fault.DROPOUT)
        return frozenset(active)

    def measure(self, t_ns: int) -> Measurement:
        """The output at tick t_ns (steps 1-7 of the module docstring); ticks must increase.
        :meth:`receive` calls it once the truth of the tick is stored.

        Raises:
            MeasurementError: t_ns is off the period grid or not after the last tick, or the
                history has no truth at or after t_ns - latency.
        """
        name = self.params.name
        if t_ns % self._period:
            raise MeasurementError(f'{name}: {format_time(t_ns)} is not a tick of the period '
                                   f'{format_time(self._period)}')
        if self._last_tick is not None and t_ns <= self._last_tick:
            raise MeasurementError(f'{name}: tick {format_time(t_ns)} is not after the last '
                                   f'output {format_time(self._last_tick)}')
        sample_t = t_ns - self._latency
        if self._any_fault:
            faults = self.faults_at(t_ns)
            step, stuck, dropout = (Fault.BIAS_STEP in faults, Fault.STUCK in faults,
                                    Fault.DROPOUT in faults)
        else:
            faults, step, stuck, dropout = NO_FAULTS, False, False, False
        truth = self._history.at(sample_t)
        normals = self._draw()
        gain, bias, bias_step, sigma = self._gain, self._bias, self._bias_step, self._sigma
        low, high, q = self._low, self._range, self._q
        y = []
        for i in self._axes:            # steps 2-6, in the order an array implementation has
            v = gain[i] * truth[i] + bias[i]
            if step:
                v = v + bias_step[i]
            v = min(max(v + sigma[i] * normals[i], low[i]), high[i])
            y.append(_quantise(v, q[i]) if q[i] > 0 else v)
        y = tuple(y)
        if stuck:
            if self._stuck_value is None:
                self._stuck_value = y if self._last_value is None else self._last_value
            y = self._stuck_value
        self._last_value = y
        if dropout:
            y = (math.nan,) * self._size
        changed = faults != self._faults
        self._faults = faults
        self._last_tick = t_ns
        self._history.forget_before(sample_t + self._period)
        return Measurement(t_ns, y, faults, changed)

    def _draw(self) -> list[float]:
        """The next tick's ``size`` standard normals (the n-th tick's are the n-th draw)."""
        at = self._normal_at
        if at + self._size > len(self._normals):
            self._normals = self._rng.standard_normal(self._size * NOISE_BLOCK).tolist()
            at = 0
        self._normal_at = at + self._size
        return self._normals[at:at + self._size]


def _quantise(value: float, step: float) -> float:
    """step * rint(value / step), half to even, as NumPy's (keeps the sign of a zero)."""
    x = value / step
    if not math.isfinite(x):
        return step * x
    r = round(x)
    return step * r if r else step * math.copysign(0.0, x)
