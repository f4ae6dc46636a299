"""A node's computation without ROS: the gate API every apcs node core steps through.

A *core* is a plain object that takes messages as CDR bytes (the bytes a DDS publish
carries) and the current wall time, and returns what to do: a list of *items*, each

- ``(topic, data)``: publish these CDR bytes on this topic (relative to the node's namespace
  unless it starts with ``/``);
- a :class:`Diagnostic`: publish it on ``/diagnostics`` (a transport encodes it with
  ``wire.diagnostic_array``, one status per item) and log it at its level; the transport also
  republishes the latest status of each name at each whole second of simulated time
  (:class:`StatusBoard`);
- a :class:`Log`: a line in the node's log only.

A transport delivers every message of a core's ``inputs`` to ``receive``, publishes what comes
back, calls ``poll`` every ``poll_period`` wall seconds (when it is not None) and stops when
``exit_code`` is set. Three transports do so: one rclpy process per node and composed on the
in-process bus (``apcs_common.ros.core_node``: a thin ``BusNode`` adapter), and the in-process
engine without middleware (``apcs_bringup.engine``). Because the lock-step rule orders the
computation by stamps and every core sees the same bytes, the three give the same run, byte
for byte (docs/LOCKSTEP.md).

:class:`TickCore` is the computing node's side of the rule (docs/LOCKSTEP.md section 3): its
inputs are collected by a :class:`~apcs_common.lockstep.TickGate` and each complete tick is
handed to ``compute``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from . import wire
from .lockstep import (NS_PER_S, Diagnostic, Log, TickGate, format_time,  # noqa: F401 (items)
                       period_ns)

CLOCK_TYPE = 'rosgraph_msgs/msg/Clock'
_LITTLE_ENDIAN = b'\x00\x01'          # XCDR1 little endian, what rmw_fastrtps sends
DIAGNOSTICS = '/diagnostics'


HEADERLESS_TYPES = frozenset({'std_msgs/msg/Float64MultiArray'})
"""Message types of the contract whose CDR does not lead with a stamp (no header)."""
REPUBLISH_NS = NS_PER_S     # diagnostic_updater's period: 1 s (here of simulated time)


def _status(node_name: str, diagnostic: Diagnostic) -> tuple:
    values = [(str(k), str(v)) for k, v in (diagnostic.values or {}).items()]
    return (diagnostic.level, f'{node_name}: {diagnostic.name}', diagnostic.message, node_name,
            values)


def diagnostic_bytes(node_name: str, diagnostic: Diagnostic) -> bytes:
    """The CDR of the DiagnosticArray of one status, as every transport publishes it: status
    name '<node>: <name>', hardware_id the node's name (the name it runs under)."""
    return wire.diagnostic_array(diagnostic.t_ns, [_status(node_name, diagnostic)])


class StatusBoard:
    """The latest status of each name a node has published, republished at 1 Hz of simulated
    time as diagnostic_updater republishes its statuses (so that an aggregator never shows
    them stale): every transport hands it each list of items its core returned (``after``),
    and publishes the DiagnosticArray it returns, after those items.

    Simulated time is that of the node's own outputs: the stamp of the last stamped message
    of a list (every apcs output but truth/modes is stamped; the ticks of /clock). The first
    list whose stamp reaches the next whole second gives one DiagnosticArray stamped with it,
    holding the latest status of every name (in the order the names first appeared). This
    follows the computation only, never a clock of the transport, so the three transports
    republish the same statuses at the same stamps, and no other message changes.

    Args:
        node_name: the node's name (as in ``diagnostic_bytes``).
        outputs: the core's outputs (topic -> message type).
    """

    def __init__(self, node_name: str, outputs: dict[str, str]):
        self.node_name = node_name
        self._stamped = frozenset(topic for topic, kind in outputs.items()
                                  if kind not in HEADERLESS_TYPES)
        self._latest: dict[str, Diagnostic] = {}
        self._due = REPUBLISH_NS

    def after(self, items) -> bytes | None:
        """Note the statuses among ``items``; the DiagnosticArray to publish after them (the
        latest statuses, when their stamp reaches the next whole second), or None."""
        last = None
        for item in items:
            if type(item) is tuple:
                if item[0] in self._stamped:
                    last = item[1]
            elif isinstance(item, Diagnostic):
                self._latest[item.name] = item
        if last is None or not self._latest:
            return None
        t_ns = wire.leading_stamp(last)
        if t_ns < self._due:
            return None
        self._due = (t_ns // REPUBLISH_NS + 1) * REPUBLISH_NS
        return wire.diagnostic_array(t_ns, [_status(self.node_name, d)
                                            for d in self._latest.values()])


def stamp_of(type_name: str) -> Callable[[Any], int]:
    """The function that reads a view's stamp [ns]: ``clock`` for rosgraph_msgs/Clock, the
    header's for the others."""
    if type_name == CLOCK_TYPE:
        return lambda view: wire.time_ns(view.clock)
    return lambda view: wire.stamp_ns(view.header)


class Core:
    """Base of the node cores. Subclasses set ``inputs`` and ``outputs`` (topic -> message
    type name) and ``output_periods`` (topic -> period [ns]: what the launcher derives the
    dynamics' input periods from), and implement ``receive``.

    Every core is built as ``CoreClass(params, name=..., namespace=...)``: ``params`` a
    parameter source (``apcs_common.params``) that it declares its parameters through.

    Args:
        name: the node's name (diagnostics are '<name>: ...').
        namespace: the node's namespace.
    """

    NAME = 'node'
    poll_period: float | None = None        # wall seconds between polls; None: never polled
    exit_code: int | None = None            # set when the node's run is over (its status)

    def __init__(self, name: str | None = None, namespace: str = '/'):
        self.name = name or self.NAME
        self.namespace = namespace
        self.inputs: dict[str, str] = {}
        self.outputs: dict[str, str] = {}
        self.output_periods: dict[str, int] = {}

    def start(self, now: float) -> list:
        """What the node publishes when it starts (before any message)."""
        return []

    def receive(self, topic: str, data: bytes, now: float) -> list:
        raise NotImplementedError

    def poll(self, now: float) -> list:
        """Called every ``poll_period`` wall seconds."""
        return []

    def deadline(self) -> float | None:
        """The next wall time at which ``poll`` has something to do (None: nothing), so that
        a transport with nothing left to deliver can move a virtual wall clock there."""
        return None


class TickCore(Core):
    """A node with a period and input topics: each tick t = n T, once every input has its
    message stamped t, is handed to ``compute(t, values)`` (values by topic, each converted
    by its input's converter). A payload that does not decode is dropped and reported; a
    converter that raises ValueError gives the input's ``missing`` value for that message
    (a measurement taken as missing) and an ERROR naming the topic and the stamp.

    Subclasses call :meth:`tick_on` once with the period and the inputs, then implement
    ``compute``. Input errors are reported under the status name ``STATUS_NAME`` (None: the
    input's topic).
    """

    STATUS_NAME: str | None = None

    def tick_on(self, period: float, inputs: Mapping[str, tuple[str, Callable[[Any], Any],
                                                                   Any]]) -> None:
        """``inputs``: topic -> (message type name, converter view -> value, value when the
        converter refuses the message)."""
        self.period_ns = period_ns(period, name='period')
        self._gate = TickGate(tuple(inputs), self.period_ns)
        self.inputs = {topic: spec[0] for topic, spec in inputs.items()}
        self._readers = {topic: (wire.decoder(kind), stamp_of(kind), convert, missing)
                         for topic, (kind, convert, missing) in inputs.items()}
        self._reported: dict[str, str] = {}

    @property
    def next_tick(self) -> int:
        return self._gate.next_tick

    def receive(self, topic: str, data: bytes, now: float) -> list:
        if data[:2] == _LITTLE_ENDIAN and len(data) >= 12:
            # the stamp leads every input type (a header, or Clock's Time): a message that
            # the gate would drop (off the grid, or already answered) is not even decoded
            t_ns = wire.leading_stamp(data)
            if t_ns % self.period_ns or t_ns < self._gate.next_tick:
                return []
        decode, stamp, convert, missing = self._readers[topic]
        try:
            view = decode(data)
        except wire.WireError as exc:
            return [Diagnostic(self._gate.next_tick, 'ERROR', self.STATUS_NAME or topic,
                               f'{topic}: message dropped: {exc}', {'topic': topic})]
        t_ns = stamp(view)
        out = []
        try:
            value = convert(view)
        except ValueError as exc:
            value = missing
            out.append(Diagnostic(t_ns, 'ERROR', self.STATUS_NAME or topic,
                                  f'{topic} at {format_time(t_ns)}: {exc}; taken as missing',
                                  {'topic': topic, 'stamp_ns': t_ns}))
        for tick, values in self._gate.add(topic, t_ns, value):
            out.extend(self.compute(tick, values))
        return out

    def compute(self, t_ns: int, values: dict[str, Any]) -> list:
        raise NotImplementedError
