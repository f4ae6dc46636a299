"""The /tf and /tf_static messages a recorder writes beside the truth (pure, no rclpy).

A recorder (``apcs_bags.ros.recorder_node``, the in-process engine's) hands ``TfStream.take``
every message it writes; ``take`` returns the tf messages to write with it (topic, bag stamp
[ns], TFMessage CDR, from ``apcs_bags.frames``):

- ``/tf_static`` once, with the first /clock or truth message taken (its stamp, simulated
  time, 0 for a recording from the start; /diagnostics may come earlier, stamped by a wall
  clock): body -> apm, the APM's mounting (rosbag2 records a TRANSIENT_LOCAL topic's one
  message the same way);
- ``/tf`` once per tick, when the truth/attitude, truth/apm and truth/beam of that stamp
  that are *needed* have all come, in whatever order DDS delivered them: those of the
  expected streams of the run (apcs-launch --record names them, with their periods) whose
  period divides the stamp, else all three.
  A tick still incomplete when ``MAX_PENDING`` newer ticks are waiting (a publisher that
  died) is written with what it has, and so is every waiting tick at ``finish``.

A truth message that does not decode as its type gives no /tf (counted in ``undecodable``);
the message itself is recorded unchanged by the recorder.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from apcs_common.wire import WireError

from . import frames
from .topics import TF_TOPICS, absolute

__all__ = ['TF_TOPICS', 'TRUTH_PARTS', 'TfStream']
TRUTH_PARTS = {'truth/attitude': 'attitude', 'truth/apm': 'apm', 'truth/beam': 'beam'}
MAX_PENDING = 100            # ticks waiting for a part before the oldest is written without it


class TfStream:
    def __init__(self, namespace: str = '/', geometry: frames.Geometry = frames.DEFAULT_GEOMETRY,
                 expected: Mapping[str, int] | None = None):
        """``expected``: the expected streams of the run, absolute name -> period [ns]
        (empty or None: none known, every part needed at every stamp)."""
        self.geometry = geometry
        self._parts = {absolute(topic, namespace): part for topic, part in TRUTH_PARTS.items()}
        periods = {part: expected[topic] for topic, part in self._parts.items()
                   if topic in (expected or {})}
        self._periods = periods or {part: 1 for part in TRUTH_PARTS.values()}
        self._uniform = len(set(self._periods.values())) == 1   # every part due together
        self._pending: dict[int, dict[str, bytes]] = {}
        self._static = False
        self.undecodable = 0

    def take(self, topic: str, stamp: int, data: bytes) -> Sequence[tuple[str, int, bytes]]:
        """The tf messages to write with the message ``data`` of ``topic`` at ``stamp``."""
        part = self._parts.get(topic)
        if part is None and (self._static or topic != '/clock'):
            return ()                          # the usual case: nothing to add
        out = []
        if not self._static:
            self._static = True
            out.append((frames.TF_STATIC_TOPIC, stamp, frames.static_tf(self.geometry, stamp)))
        if part is None:
            return out
        entry = self._pending.get(stamp)
        if entry is None:
            entry = self._pending[stamp] = {}
        entry[part] = data
        if (len(entry) == len(self._periods) if self._uniform and stamp % self._periods[part] == 0
                else all(name in entry for name, period in self._periods.items()
                         if stamp % period == 0)):
            self._emit(stamp, out)
        while len(self._pending) > MAX_PENDING:
            self._emit(min(self._pending), out)
        return out

    def finish(self) -> list[tuple[str, int, bytes]]:
        """Every tick still waiting, in stamp order, with what it has."""
        out = []
        for stamp in sorted(self._pending):
            self._emit(stamp, out)
        return out

    def _emit(self, stamp: int, out: list) -> None:
        parts = self._pending.pop(stamp)
        try:
            out.append((frames.TF_TOPIC, stamp, frames.tick_tf_of_cdr(
                stamp, parts.get('attitude'), parts.get('apm'), parts.get('beam'),
                self.geometry)))
        except WireError:
            self.undecodable += 1
