"""A bounded, time-ordered history of truth samples with linear interpolation (latency).

Values are tuples of floats (a sample is a few components: plain floats are several times
faster than arrays here, and give the same numbers: the interpolation is the same IEEE
operation per component as NumPy's).
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right

from .errors import MeasurementError

MAX_SAMPLES = 100_000
"""Hard bound of a history; beyond it the oldest samples are dropped. The model already keeps
only what future ticks can need (latency / truth period + a few samples), so this bound is
reached only with a latency of about 100 s at a 1 ms truth period."""


class TruthHistory:
    """Truth samples (t [ns], value) in increasing t.

    Args:
        size: number of components of a value.
        max_samples: hard bound of the number of samples kept.
    """

    def __init__(self, size: int, max_samples: int = MAX_SAMPLES):
        self.size = size
        self.max_samples = max_samples
        self._times: list[int] = []
        self._values: list[tuple[float, ...]] = []

    def __len__(self) -> int:
        return len(self._times)

    @property
    def times(self) -> tuple[int, ...]:
        return tuple(self._times)

    def add(self, t_ns: int, value) -> bool:
        """Insert a sample (a sequence of floats, kept as a tuple) in time order; return False
        (and keep the first) for a stamp that is already stored."""
        if type(value) is not tuple:
            value = tuple(map(float, value))
        times = self._times
        if not times or t_ns > times[-1]:              # the usual case: the newest sample
            times.append(t_ns)
            self._values.append(value)
        else:
            i = bisect_left(times, t_ns)
            if times[i] == t_ns:
                return False
            times.insert(i, t_ns)
            self._values.insert(i, value)
        if len(self._times) > self.max_samples:
            del self._times[0], self._values[0]
        return True

    def at(self, t_ns: int) -> tuple[float, ...]:
        """The truth at ``t_ns``: the sample stamped t_ns if there is one (exactly), else the
        linear interpolation between the samples around it; before the first sample, the first
        sample (held).

        Raises:
            MeasurementError: the history is empty, or t_ns is after the newest sample (no
                extrapolation).
        """
        times = self._times
        if not times:
            raise MeasurementError(f'no truth sample stored (needed at t = {t_ns} ns)')
        i = bisect_left(times, t_ns)
        if i < len(times) and times[i] == t_ns:
            return self._values[i]
        if i == 0:
            return self._values[0]
        if i == len(times):
            raise MeasurementError(f'no truth sample at or after t = {t_ns} ns (the newest is '
                                   f'stamped {times[-1]} ns): the model does not extrapolate')
        t0, t1 = times[i - 1], times[i]
        v0, v1 = self._values[i - 1], self._values[i]
        weight = (t_ns - t0) / (t1 - t0)
        return tuple(a + weight * (b - a) for a, b in zip(v0, v1))

    def forget_before(self, t_ns: int) -> None:
        """Drop the samples that no interpolation at a time >= t_ns can use: all but the newest
        sample at or before t_ns, and those after it."""
        keep_from = bisect_right(self._times, t_ns) - 1
        if keep_from > 0:
            del self._times[:keep_from], self._values[:keep_from]
