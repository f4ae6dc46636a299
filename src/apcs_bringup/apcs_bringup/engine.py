"""The in-process engine: the cores of a system file in one Python loop, without middleware.

``apcs-launch SYSTEM --engine inprocess`` (and campaigns) run here. Every node of the system
is its pure core (``apcs_common.core``: the class named by the node's ``core`` key, or the
``apcs.cores`` entry point of its executable), built from the same parameters a ROS 2 node
would get (``apcs_common.params.resolve``: parameter files, the system file's ``parameters``,
``--set``). Messages are the same CDR bytes as on DDS; they go through one FIFO queue in
publication order to every core that takes their topic. Neither rclpy nor DDS is loaded.

Time. Simulation time is the dynamics' as on every transport. The wall clock the cores see is
the real one, except that when nothing is left to deliver and the dynamics still waits (an
input that will never come: its publisher is missing or off the grid), the engine moves the
wall clock it gives the cores to the dynamics' next deadline at once, so the timeout rule
(``on_timeout``: hold or stop) acts as it would over DDS, without the wait. In real-time mode
the engine paces against the real clock instead.

Recording (``record``): every message of a contract topic (``apcs_bags.topics``) is written
with the recorder's stamps (the header stamp; truth/modes, which has none, the stamp of the
/clock published with it), by a writer process by default (the bag is written on another core
and closed even if this process is killed), so the bag holds the same streams, byte for byte,
as one recorded over DDS.
"""

from __future__ import annotations

import functools
import importlib
import math
import time
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from apcs_common.core import Core, Diagnostic, StatusBoard, diagnostic_bytes
from apcs_common.errors import ApcsError, ConfigurationError
from apcs_common.lockstep import Log
from apcs_common.params import Parameters, resolve
from apcs_common.wire import leading_stamp

from .system import NodeSpec, System

CORE_GROUP = 'apcs.cores'
LEVEL_NAMES = {'OK': 'INFO', 'WARN': 'WARN', 'ERROR': 'ERROR'}
CLOCK = '/clock'
JUMP_S = 1e-6          # beyond a deadline, so that a timeout (strictly longer) has expired


class RunTimeout(ApcsError, TimeoutError):
    """A run that took longer than its wall-clock limit."""


def core_path(spec: NodeSpec) -> str | None:
    """'module:Class' of a node's pure core: its ``core`` key, else the ``apcs.cores`` entry
    point of its executable (None: the node has none)."""
    if spec.core:
        return spec.core
    return _core_entry_points().get(Path(spec.executable).name)


@functools.cache
def _core_entry_points() -> dict[str, str]:
    """Executable name -> 'module:Class' of the ``apcs.cores`` entry points, read once (a scan
    of every distribution's metadata: 60 ms, and --check asks for each node twice)."""
    found: dict[str, str] = {}
    for point in entry_points(group=CORE_GROUP):
        found.setdefault(point.name, point.value)
    return found


def load_core_class(path: str, where: str) -> type[Core]:
    module, _, name = path.partition(':')
    try:
        cls = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ConfigurationError(f'{where}: core {path!r} cannot be loaded: {exc}') from None
    if not (isinstance(cls, type) and issubclass(cls, Core)):
        raise ConfigurationError(f'{where}: core {path!r} is not an apcs_common.core.Core')
    return cls


def build_core(system: System, spec: NodeSpec, overrides: Mapping[str, Any] | None = None,
               check_unknown: bool = True) -> Core:
    """The pure core of one node of the system, with its resolved parameters.

    Raises:
        ConfigurationError: the node has no pure core (naming the node and what runs it),
            or a parameter is unknown (with the closest declared name) or refused.
    """
    where = f'{system.path}: node {spec.name!r}'
    path = core_path(spec)
    if path is None:
        raise ConfigurationError(
            f'{where} (executable {spec.executable!r}) has no pure core (no "core" key, and '
            f'no {CORE_GROUP!r} entry point of that name), so the in-process engine cannot '
            'run it; run the system as one process per node (the default), which runs any ROS 2 '
            'node' + ('' if spec.component else ', or give the node a "component" class to '
                      'compose it with --compose'))
    cls = load_core_class(path, where)
    params = Parameters(resolve(spec.name, system.namespace, spec.params_files,
                                spec.parameters, overrides), where=f'node {spec.name!r}')
    try:
        core = cls(params, name=spec.name, namespace=system.namespace)
    except ApcsError as exc:
        raise ConfigurationError(f'{where}: {exc}') from None
    if check_unknown:
        params.check_unknown()
    return core


def check_topics(system: System, cores: Mapping[str, Core]) -> None:
    """A topic has one publisher and one message type (the run's check and the engine's):
    two publishers of one stream make its messages race, and a subscriber whose input type is
    not its publisher's would read one type's bytes as another's (over DDS they do not match,
    and the subscriber waits forever).

    Raises:
        ConfigurationError: naming the topic and both nodes.
    """
    published: dict[str, tuple[str, str]] = {}
    for name, core in cores.items():
        for topic, kind in core.outputs.items():
            full = absolute(topic, system.namespace)
            if full in published:
                raise ConfigurationError(
                    f'{system.path}: nodes {published[full][0]!r} and {name!r} both publish '
                    f'{full}; expected one publisher per topic (remap one of them)')
            published[full] = (name, kind)
    for name, core in cores.items():
        for topic, kind in core.inputs.items():
            found = published.get(absolute(topic, system.namespace))
            if found is not None and found[1] != kind:
                raise ConfigurationError(
                    f'{system.path}: node {name!r} takes {absolute(topic, system.namespace)} '
                    f'as {kind}, but {found[0]!r} publishes {found[1]} on it')


def absolute(topic: str, namespace: str) -> str:
    return topic if topic.startswith('/') else f'{namespace.rstrip("/")}/{topic}'


@dataclass
class Result:
    """How an in-process run ended."""

    exit_code: int
    status: str                                  # the dynamics' last status line
    simulated_s: float
    wall_s: float
    delivered: int                               # messages handed to cores
    bag: Path | None = None
    counts: dict[str, int] = field(default_factory=dict)   # recorded messages per topic

    @property
    def speed(self) -> float:
        return self.simulated_s / self.wall_s if self.wall_s > 0 else float('inf')


def print_log(node: str, level: str, text: str) -> None:
    print(f'[{node}] [{LEVEL_NAMES.get(level, level)}] {text}', flush=True)


class Engine:
    """A system's cores wired together in one process.

    Args:
        system: the system description (every node needs a pure core).
        overrides: node name -> parameter overrides (``--set``; the launcher's end_time, mode,
            derived input periods).
        record: a bag folder to create, or None.
        storage: 'mcap' or 'sqlite3'.
        writer: 'process' (a child process writes the bag) or 'inline'.
        log: ``log(node, level, text)`` for the nodes' log lines; None: silent.
        tap: ``tap(topic, cdr_bytes)`` for every message published (absolute topic), e.g. to
            compute figures from a run without recording it.
    """

    def __init__(self, system: System, overrides: Mapping[str, Mapping[str, Any]] | None = None,
                 record: str | Path | None = None, storage: str = 'mcap',
                 writer: str = 'process',
                 log: Callable[[str, str, str], None] | None = print_log,
                 tap: Callable[[str, bytes], None] | None = None):
        overrides = overrides or {}
        self.tap = tap
        names = {spec.name for spec in system.nodes}
        if 'dynamics' not in names:
            raise ConfigurationError(f'{system.path}: no node named dynamics; the run needs '
                                     f'one (nodes: {sorted(names)})')
        self.system = system
        self.log = log
        self.cores: dict[str, Core] = {}
        for spec in system.nodes:
            self.cores[spec.name] = build_core(system, spec, overrides.get(spec.name))
        self.dynamics = self.cores['dynamics']
        namespace = system.namespace
        # absolute topic -> [(core, the topic as the core names it)]
        self._subscribers: dict[str, list[tuple[Core, str]]] = {}
        for core in self.cores.values():
            for topic in core.inputs:
                self._subscribers.setdefault(absolute(topic, namespace), []).append((core, topic))
        self._names = {core: {topic: absolute(topic, namespace) for topic in core.outputs}
                       for core in self.cores.values()}
        check_topics(system, self.cores)
        self._queue: deque = deque()
        self.delivered = 0
        self._offset = 0.0            # virtual wall clock = real + offset
        self._bag = None
        self._recorded: dict[str, bool] = {}      # absolute topic -> headerless
        self._latest_clock = 0
        # the statuses each node republishes at 1 Hz of simulated time, as over DDS (recorded)
        self._boards = {core: StatusBoard(core.name, core.outputs)
                        for core in self.cores.values()}
        if record is not None:
            self._open_bag(Path(record), storage, writer)

    def _open_bag(self, path: Path, storage: str, writer: str) -> None:
        from apcs_bags.bag import BagWriter
        from apcs_bags.frames import DEFAULT_GEOMETRY, geometry_of_plant
        from apcs_bags.tfstream import TF_TOPICS, TfStream
        from apcs_bags.topics import CONTRACT_TOPICS, HEADERLESS
        from apcs_bags.writer_process import BagWriterProcess
        topics = {absolute(topic, self.system.namespace): kind
                  for topic, kind in CONTRACT_TOPICS.items()}
        sim = getattr(self.dynamics, 'sim', None)       # /tf and /tf_static, as the recorder's
        geometry = DEFAULT_GEOMETRY if sim is None else geometry_of_plant(sim.plant.params)
        self._tf = TfStream(self.system.namespace, geometry,
                            {absolute(topic, self.system.namespace): period
                             for core in self.cores.values()
                             for topic, period in core.output_periods.items()})
        recorded = topics
        topics = {**topics, **TF_TOPICS}
        if writer == 'process':
            self._bag = BagWriterProcess(path, storage, topics)
        elif writer == 'inline':
            self._bag = BagWriter(path, storage)
            for topic, kind in topics.items():
                self._bag.add_topic(topic, kind)
        else:
            raise ConfigurationError(f"writer {writer!r}; expected 'process' or 'inline'")
        self._recorded = {topic: kind in HEADERLESS for topic, kind in recorded.items()}
        self._flushed = 0

    # -- the loop ----------------------------------------------------------------------------
    def now(self) -> float:
        return time.monotonic() + self._offset

    def run(self, wall_limit: float | None = None) -> Result:
        """Run until the dynamics ends (end_time reached, or stopped by its rule).

        Raises:
            RunTimeout: the run took longer than ``wall_limit`` wall seconds.
        """
        dynamics = self.dynamics
        realtime = getattr(dynamics, 'mode', 'lockstep') == 'realtime'
        polled = [core for core in self.cores.values() if core.poll_period is not None]
        start = time.monotonic()
        try:
            for core in self.cores.values():
                self._emit(core, core.start(self.now()))
            queue = self._queue
            subscribers = self._subscribers
            now = self.now
            emit = self._emit
            limit = math.inf if wall_limit is None else start + wall_limit
            count = 0
            while dynamics.exit_code is None:
                count += 1
                if not count & 0xFFF and time.monotonic() > limit:
                    raise RunTimeout(f'the run took longer than {wall_limit:g} s (wall) at '
                                     f't = {getattr(dynamics, "t_ns", 0) * 1e-9:g} s')
                if queue:
                    topic, data = queue.popleft()
                    wall = now()
                    for core, name in subscribers[topic]:
                        emit(core, core.receive(name, data, wall))
                        self.delivered += 1
                    continue
                self._idle(polled, realtime)
            self._drain()
        finally:
            counts = self._close_bag()
        wall = time.monotonic() - start
        status = getattr(getattr(dynamics, 'gate', None), 'status', '')
        return Result(dynamics.exit_code or 0, status, getattr(dynamics, 't_ns', 0) * 1e-9,
                      wall, self.delivered, getattr(self._bag, 'path', None), counts)

    def _idle(self, polled: list[Core], realtime: bool) -> None:
        """Nothing to deliver: poll; in lock-step, move the wall clock to the next deadline
        when the polls had nothing to do (nothing else can arrive)."""
        now = self.now()
        for core in polled:
            self._emit(core, core.poll(now))
        if self._queue or self.dynamics.exit_code is not None:
            return
        deadlines = [d for d in (core.deadline() for core in polled) if d is not None]
        if realtime:
            wait = min([*deadlines, now + min(core.poll_period for core in polled)]) - now
            if wait > 0:
                time.sleep(wait)
            return
        if not deadlines:
            waiting = getattr(getattr(self.dynamics, 'gate', None), 'waiting_for', [])
            raise ConfigurationError(f'{self.system.path}: the run is stalled: nothing left to '
                                     f'deliver and the dynamics waits for {waiting} with no '
                                     'timeout pending')
        self._offset += max(0.0, min(deadlines) - now) + JUMP_S

    def _drain(self) -> None:
        """After the end: deliver what is still queued (the answers to the last truth)."""
        queue = self._queue
        while queue:
            topic, data = queue.popleft()
            for core, name in self._subscribers[topic]:
                self._emit(core, core.receive(name, data, self.now()))

    def _emit(self, core: Core, items) -> None:
        for item in items:
            if type(item) is tuple:
                topic = self._names[core].get(item[0])
                if topic is None:
                    raise ConfigurationError(
                        f'node {core.name!r} published on {item[0]!r}, which is not one of its '
                        f'outputs {sorted(core.outputs)} (a core names every topic it '
                        'publishes in outputs)')
                data = item[1]
                if topic in self._subscribers:
                    self._queue.append((topic, data))
                if self.tap is not None:
                    self.tap(topic, data)
                if self._bag is not None:
                    self._record(topic, data)
            elif isinstance(item, Diagnostic):
                if self._bag is not None:
                    self._record('/diagnostics', diagnostic_bytes(core.name, item))
                if item.log and self.log is not None:
                    self.log(core.name, item.level, item.message)
            elif isinstance(item, Log) and self.log is not None:
                self.log(core.name, item.level, item.text)
        if self._bag is not None:
            statuses = self._boards[core].after(items)
            if statuses is not None:
                self._record('/diagnostics', statuses)

    # -- recording ---------------------------------------------------------------------------
    def _record(self, topic: str, data: bytes) -> None:
        headerless = self._recorded.get(topic)
        if headerless is None:
            return
        if headerless:
            stamp = self._latest_clock
        else:
            stamp = leading_stamp(data)
            if topic == CLOCK:
                self._latest_clock = stamp
        self._bag.write(topic, stamp, data)
        for tf_topic, tf_stamp, tf_data in self._tf.take(topic, stamp, data):
            self._bag.write(tf_topic, tf_stamp, tf_data)

    def _close_bag(self) -> dict[str, int]:
        if self._bag is None:
            return {}
        for tf_topic, tf_stamp, tf_data in self._tf.finish():
            self._bag.write(tf_topic, tf_stamp, tf_data)
        self._bag.close()
        return dict(self._bag.counts)



def run_inprocess(system: System, overrides: Mapping[str, Mapping[str, Any]] | None = None,
                  record: str | Path | None = None, storage: str = 'mcap',
                  writer: str = 'process',
                  log: Callable[[str, str, str], None] | None = print_log,
                  tap: Callable[[str, bytes], None] | None = None,
                  wall_limit: float | None = None) -> Result:
    """Build the engine of a system and run it (see :class:`Engine`)."""
    return Engine(system, overrides, record, storage, writer, log, tap).run(wall_limit)
