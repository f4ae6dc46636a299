"""The dynamics side of the lock-step rule (docs/LOCKSTEP.md section 4), without ROS.

:class:`InputSchedule` knows, for every required input, when a message is due, which ones
have arrived, which are overdue (wall-clock timeout) and which are lost (held). The node feeds
it messages and asks it whether the step that starts at t may be integrated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from apcs_common.lockstep import format_time


@dataclass
class RequiredInput:
    topic: str
    period: int                      # [ns]
    limit: float
    pending: dict[int, Any] = field(default_factory=dict)   # stamp -> message
    waiting_since: float | None = None                       # wall time [s]
    lost: bool = False


class InputSchedule:
    """Required inputs of the dynamics and their due messages."""

    def __init__(self, inputs: list[RequiredInput]):
        self.inputs = {inp.topic: inp for inp in inputs}

    def due(self, t_ns: int) -> list[RequiredInput]:
        return [inp for inp in self.inputs.values() if t_ns % inp.period == 0]

    def offer(self, topic: str, stamp: int, message: Any, t_ns: int) -> str | None:
        """Store a message; returns a problem description if it breaks the rule."""
        inp = self.inputs[topic]
        if stamp % inp.period:
            return (f'stamp {format_time(stamp)} is not on the {inp.period * 1e-9:g} s tick '
                    'grid of this input')
        if stamp < t_ns:
            return None          # older than the step being integrated: history, ignored
        inp.pending.setdefault(stamp, message)     # a second message with this stamp: ignored
        inp.lost = False
        return None

    def missing(self, t_ns: int) -> list[RequiredInput]:
        """Due inputs whose message stamped t has not arrived (lost inputs are not waited for)."""
        return [inp for inp in self.due(t_ns) if not inp.lost and t_ns not in inp.pending]

    def take(self, t_ns: int) -> dict[str, Any]:
        """The messages stamped t of the due inputs, removed from the store."""
        taken = {}
        for inp in self.due(t_ns):
            if t_ns in inp.pending:
                taken[inp.topic] = inp.pending.pop(t_ns)
            inp.waiting_since = None
            for stamp in [s for s in inp.pending if s < t_ns]:
                del inp.pending[stamp]
        return taken

    def overdue(self, t_ns: int, now: float, timeout: float) -> list[RequiredInput]:
        """Missing inputs that have waited longer than ``timeout`` wall seconds."""
        late = []
        for inp in self.missing(t_ns):
            if inp.waiting_since is None:
                inp.waiting_since = now
            elif now - inp.waiting_since > timeout:
                late.append(inp)
        return late

    def next_due(self, t_ns: int) -> int:
        """The first time after t at which some required input is due (math.inf if none)."""
        times = [(t_ns // inp.period + 1) * inp.period for inp in self.inputs.values()]
        return min(times) if times else math.inf
