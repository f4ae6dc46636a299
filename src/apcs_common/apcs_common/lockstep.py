"""The lock-step tick rule (docs/LOCKSTEP.md), independent of ROS.

Times are integer nanoseconds. :class:`TickGate` is the rule of section 3 for a node with a
period and inputs: it collects messages by stamp and releases each tick, in order, once every
input has its message for that tick.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .errors import ConfigurationError, LockstepError

NS_PER_S = 1_000_000_000


def seconds_to_ns(seconds: float, name: str = 'time') -> int:
    """Seconds to integer nanoseconds, refusing NaN, infinities and negative values."""
    if not isinstance(seconds, (int, float)) or not math.isfinite(seconds) or seconds < 0:
        raise ConfigurationError(f'{name} {seconds!r} s is not a finite time >= 0')
    return int(round(seconds * NS_PER_S))


def period_ns(seconds: float, step_ns: int | None = None, name: str = 'period') -> int:
    """A positive period in nanoseconds; if ``step_ns`` is given it must divide the period."""
    value = seconds_to_ns(seconds, name)
    if value <= 0:
        raise ConfigurationError(f'{name} {seconds!r} s is not positive')
    if step_ns is not None and value % step_ns:
        raise ConfigurationError(f'{name} {seconds!r} s is not a multiple of the step '
                                 f'{step_ns / NS_PER_S!r} s')
    return value


def is_tick(t_ns: int, period: int) -> bool:
    return t_ns % period == 0


def format_time(t_ns: int) -> str:
    return f'{t_ns / NS_PER_S:.6f} s'


class TickGate:
    """Releases the ticks of a periodic node once all their inputs have arrived.

    Args:
        inputs: names of the input topics.
        period: the node's period [ns]; every input's publisher ticks on a grid that divides it.
        start: first tick [ns].
    """

    MAX_PENDING = 10_000     # ticks waiting for a missing input before it is an error

    def __init__(self, inputs: Sequence[str], period: int, start: int = 0):
        if not inputs:
            raise ConfigurationError('a tick gate needs at least one input')
        self.inputs = tuple(inputs)
        self.period = period
        self.next_tick = start
        self._pending: dict[int, dict[str, Any]] = {}

    def add(self, topic: str, stamp: int, value: Any) -> list[tuple[int, dict[str, Any]]]:
        """Record ``value`` of ``topic`` stamped ``stamp``; return the ticks now complete,
        in order, each with its inputs by topic. Stamps off the node's grid are not waited for
        and are dropped; stamps already answered are ignored; a second message with a stamp
        already received on that topic is ignored (the first one counts, whatever the timing).

        Raises:
            LockstepError: when MAX_PENDING ticks wait for an input that never comes.
        """
        if topic not in self.inputs:
            raise LockstepError(f'{topic!r} is not an input of this node ({list(self.inputs)})')
        if stamp < self.next_tick or stamp % self.period:
            return []
        self._pending.setdefault(stamp, {}).setdefault(topic, value)
        if len(self._pending) > self.MAX_PENDING:
            raise LockstepError(f'{len(self._pending)} ticks wait for {self.missing()} since '
                                f'{format_time(self.next_tick)}')
        ready = []
        while True:
            values = self._pending.get(self.next_tick)
            if values is None or len(values) < len(self.inputs):
                break
            del self._pending[self.next_tick]
            ready.append((self.next_tick, values))
            self.next_tick += self.period
        return ready

    def missing(self) -> list[str]:
        """Inputs not yet received for the next tick."""
        have = self._pending.get(self.next_tick, {})
        return [name for name in self.inputs if name not in have]
