"""The recorder node: writes every contract topic to a rosbag2 bag (MCAP by default).

Messages are taken serialised (raw) and written unchanged; the bag timestamp is the message's
header stamp (simulation time). A message without a header (truth/modes) gets the stamp of the
/clock the dynamics published with it: the dynamics publishes truth/modes on every
``headerless_every``-th /clock tick (truth.modes_period / clock_period; apcs-launch sets it
from the dynamics' parameters, default 1), so its k-th message is paired with /clock message
k x headerless_every, whatever the order in which DDS delivers the two topics (taking the
latest /clock instead stamped it a tick early whenever it overtook its /clock). A message
whose /clock has not arrived waits for it; at the end, any still waiting is written with the
latest /clock. The bag is closed on every exit path: end of run, Ctrl-C, SIGTERM.

Progress (``recorder/progress``, rosgraph_msgs/Clock, docs/LOCKSTEP.md section 6): the time up
to which every message of every *expected* topic has been handed to the bag writer. The
expected topics and their periods (``expected_topics``, ``expected_periods``; apcs-launch
--record sets them from the publishers' own parameters) are the lock-step streams of the run:
a topic of period P whose latest written message is stamped s is complete up to s + P - 1 ns,
and the progress is the least of these, so the dynamics, which never leads the progress by
more than its window and finishes only once the progress reaches end_time, waits for the
last message of every stream, not only for /clock. A topic whose publishers have all left
the graph after it published, or that has had no publisher since 2 s (wall) after the first
/clock past t = 0 (the dynamics leaves t = 0 only once every node of the run is in the graph,
docs/LOCKSTEP.md section 3: its node died at start-up, or never publishes it; without
apcs-launch's run_nodes, also a node never started), is no longer waited for (logged
once, by name: the run is not held by the recorder for it); a topic that holds the progress
back for 2 s (wall) is logged with its last stamp. Without expected topics the
progress is the latest /clock written.

Parameter ``writer``: 'process' (the default, also what 'auto' means) hands the messages to
a child process that writes the bag (``apcs_bags.writer_process``: every 0.1 s of simulated
time or 1 MiB, and at the end), which takes the bag's cost off the recorder's thread and
closes the bag even if the recorder is killed (SIGKILL included: the bag keeps what was handed
over and needs no salvage); 'inline' writes the bag in this node.

The recorder also writes ``/tf`` and ``/tf_static`` (tf2_msgs/msg/TFMessage), which no node
publishes (tf2_msgs has no PyPI wheel): ``apcs_bags.tfstream`` makes them from the truth it
records, one /tf per tick, and /tf_static once at the start; parameter ``plant_file`` (apcs-launch
--record passes the dynamics' plant) gives the APM's position and drive axes
(``apcs_bags.frames``; without it, ETS-VI's axes and the APM at the body origin).
"""

from __future__ import annotations

import importlib
import time
from collections import deque

from typing import NamedTuple

from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.qos import HistoryPolicy, QoSProfile
from rosgraph_msgs.msg import Clock

from apcs_common import wire
from apcs_common.errors import ApcsError, ConfigurationError
from apcs_common.nodehelp import NodeHelp
from apcs_common.ros.core_node import NodeParameters
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import NodeConfigurationError, run_node

from ..bag import STORAGES, BagWriter, header_stamp
from ..frames import DEFAULT_GEOMETRY, Geometry, load_geometry
from ..tfstream import TF_TOPICS, TfStream
from ..writer_process import BagWriterProcess
from ..topics import CONTRACT_TOPICS, HEADERLESS, absolute, expected_streams

# the lock-step QoS with a deep reader history, so that a burst is queued, not dropped
RECORDER_QOS = QoSProfile(reliability=LOCKSTEP_QOS.reliability, durability=LOCKSTEP_QOS.durability,
                          history=HistoryPolicy.KEEP_LAST, depth=10000)
WRITERS = ('auto', 'inline', 'process')
FLUSH_NS = 100_000_000      # a 'process' writer gets what was recorded every 0.1 s simulated
WATCH_S = 0.5               # [s] wall: how often publishers that left and stalls are looked for
STALL_S = 2.0               # [s] wall: a topic holding the progress this long is logged


class RecorderSettings(NamedTuple):
    output: str
    storage: str
    writer: str                 # 'auto', 'inline' or 'process'
    headerless_every: int
    expected: dict[str, int]    # absolute topic -> period [ns]
    geometry: Geometry          # of /tf and /tf_static (the plant's, or the default)


def recorder_settings(params, name: str = 'recorder', namespace: str = '/') -> RecorderSettings:
    """The recorder's parameters, declared through a parameter source (``apcs_common.params``;
    the node's, or the one ``--help`` reads), every one before any is refused."""
    output = params.get('output', '', 'bag folder to create', '')
    storage = params.get('storage', 'mcap', "'mcap' or 'sqlite3'", '')
    writer = params.get('writer', 'auto', "'process' (a child process writes the bag, and "
                        "closes it if the recorder dies), 'inline' or 'auto' (= 'process')", '')
    every = params.get('headerless_every', 1, 'a message without a header is published on '
                       'every n-th /clock tick (truth.modes_period / clock_period)', '')
    topics = params.get('expected_topics', [], 'the lock-step topics the progress waits for '
                        '(apcs-launch --record: every stream a node of the system publishes)',
                        '', kind='string[]')
    periods = params.get('expected_periods', [], 'the period of each expected topic', 's',
                         kind='double[]')
    plant_file = params.get('plant_file', '', "the plant file of the run, for /tf's geometry "
                            "(a path or package://; '': ETS-VI's drive axes, the APM at the "
                            'body origin)', '')
    if not isinstance(output, str) or not output:
        given = 'is empty' if output == '' else f'{output!r}'
        raise ConfigurationError(f'parameter output {given}; expected a bag folder path')
    if storage not in STORAGES:
        raise ConfigurationError(f'parameter storage {storage!r}; expected one of '
                                 f'{list(STORAGES)}')
    if writer not in WRITERS:
        raise ConfigurationError(f'parameter writer {writer!r}; expected one of {WRITERS}')
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ConfigurationError(f'parameter headerless_every {every!r}; expected an '
                                 'integer >= 1')
    if not isinstance(plant_file, str):
        raise ConfigurationError(f'parameter plant_file {plant_file!r}; expected a plant file '
                                 "path, or '' for none")
    try:
        geometry = load_geometry(plant_file) if plant_file else DEFAULT_GEOMETRY
    except ApcsError as exc:
        raise ConfigurationError(f'parameter plant_file: {exc}') from None
    return RecorderSettings(output, storage, writer, every,
                            expected_streams(list(topics or []), list(periods or []), namespace),
                            geometry)


class RecorderNode(BusNode):
    SUMMARY = ('The recorder: writes every contract topic to a rosbag2 bag (MCAP with zstd '
               'chunks by default) as it is published (serialised, unchanged), stamped with '
               'simulated time, and /tf, /tf_static made from the truth.')

    def __init__(self, **kwargs):
        super().__init__('recorder', **kwargs)
        self._bag = None                      # none yet: a refused node has nothing to close
        self._headerless: dict[str, tuple[int, deque]] = {}   # topic -> (count, waiting)
        try:
            params = NodeParameters(self)
            output, storage, writer, every, expected, geometry = recorder_settings(
                params, self.get_name(), self.get_namespace())
            params.check_unknown()         # a misspelled name, refused as by the other nodes
        except ApcsError as exc:
            raise NodeConfigurationError(self, exc) from None
        if writer == 'auto':
            writer = 'process'
        namespace = self.get_namespace()
        topics = {absolute(topic, namespace): msgtype for topic, msgtype in CONTRACT_TOPICS.items()}
        topics.update(TF_TOPICS)                 # written by the recorder itself
        self._tf = TfStream(namespace, geometry, expected)
        try:
            if writer == 'process':
                self._bag = BagWriterProcess(output, storage, topics)
            else:
                self._bag = BagWriter(output, storage)
                for name, msgtype in topics.items():
                    self._bag.add_topic(name, msgtype)
        except ApcsError as exc:            # the output folder exists already, ...
            raise NodeConfigurationError(self, f'parameter output: {exc}') from None
        self._flushed = 0 if writer == 'process' else None
        self._latest_clock = 0
        # wall time [s] of the first /clock past t = 0: the dynamics has all its inputs and
        # (with apcs-launch's run_nodes) every node of the run is in the graph
        self._first_clock_wall: float | None = None
        self._every = every
        self._pairing: bool | None = None     # known at the first /clock: stamped 0 or not
        self._clocks: list[int] = []          # /clock stamps not yet paired with every topic
        self._clock_base = 0                  # index of _clocks[0] among all /clock messages
        for topic, msgtype in CONTRACT_TOPICS.items():
            name = absolute(topic, namespace)
            qos = DIAGNOSTICS_QOS if topic == '/diagnostics' else RECORDER_QOS
            package, _, name_ = msgtype.partition('/msg/')
            kind = getattr(importlib.import_module(f'{package}.msg'), name_)
            self.create_subscription(
                kind, name, lambda data, n=name, h=msgtype in HEADERLESS: self._on(n, data, h),
                qos, raw=True)
        self._progress = self.create_publisher(Clock, 'recorder/progress', LOCKSTEP_QOS)
        # topic -> (period [ns], stamp of its latest message written, -1: none yet)
        self._streams = {topic: [period, -1] for topic, period in expected.items()}
        self._gone: set[str] = set()          # expected topics whose publishers all left
        self._reported = -1                   # the progress last published [ns]
        self._moved = time.monotonic()        # wall time it last moved [s]
        self._stall_logged: set[str] = set()
        if self._streams:
            self.create_timer(WATCH_S, self._watch,
                              clock=RosClock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f'recording {len(CONTRACT_TOPICS)} topics to {output} ({storage}, {writer} writer)'
            + (f'; progress covers {len(self._streams)} streams' if self._streams else ''))

    def _write(self, topic: str, stamp: int, data: bytes) -> None:
        """Hand one message to the bag writer, and count it in its stream's progress."""
        self._bag.write(topic, stamp, data)
        for tf_topic, tf_stamp, tf_data in self._tf.take(topic, stamp, data):
            self._bag.write(tf_topic, tf_stamp, tf_data)
        stream = self._streams.get(topic)
        if stream is not None and stamp > stream[1]:
            stream[1] = stamp
            if topic in self._gone:               # it publishes again: waited for again
                self._gone.discard(topic)

    def complete_ns(self) -> int:
        """The time [ns] up to which every message of every expected topic is written (-1:
        not yet known); without expected topics, the latest /clock written."""
        if not self._streams:
            return self._latest_clock if self._pairing is not None else -1
        ends = [last + period - 1 if last >= 0 else -1
                for topic, (period, last) in self._streams.items() if topic not in self._gone]
        return min(ends) if ends else self._latest_clock

    def _report(self) -> None:
        """Publish the progress if it moved."""
        done = self.complete_ns()
        if done > self._reported:
            self._reported = done
            self._moved = time.monotonic()
            self._progress.publish(wire.clock(done))

    def _watch(self) -> None:
        """Expected topics whose publishers all left are no longer waited for; a topic that
        holds the progress back for STALL_S, a whole period or more behind /clock, is logged
        once, with its last stamp."""
        started = self._first_clock_wall
        for topic, (period, last) in self._streams.items():
            if topic in self._gone:
                continue
            if last < 0:                 # never published: waited for STALL_S after /clock
                if (started is None or time.monotonic() - started < STALL_S
                        or self.count_publishers(topic) > 0):
                    continue
                self._gone.add(topic)
                self.get_logger().warning(
                    f'{topic} has had no publisher since t = 0 was left ({STALL_S:g} s '
                    'wall, no message yet): the progress no longer waits for it')
                continue
            if last + period - 1 >= self._latest_clock:
                continue                 # not behind /clock
            if self.count_publishers(topic) == 0:
                self._gone.add(topic)
                self.get_logger().warning(
                    f'{topic} has no publisher any more (last message stamped {last * 1e-9:.6f}'
                    ' s): the progress no longer waits for it')
        self._report()
        if time.monotonic() - self._moved < STALL_S:
            return
        for topic, (period, last) in self._streams.items():
            done = last + period - 1 if last >= 0 else -1
            if (topic not in self._gone and topic not in self._stall_logged
                    and done == self._reported and self._pairing is not None
                    and self._latest_clock - done >= period):     # a tick or more behind
                self._stall_logged.add(topic)
                since = f'last message stamped {last * 1e-9:.6f} s' if last >= 0 else \
                    'no message yet'
                self.get_logger().warning(
                    f'the progress ({self._reported * 1e-9:.6f} s) waits for {topic} ({since};'
                    f' /clock at {self._latest_clock * 1e-9:.6f} s) for {STALL_S:g} s (wall)')

    def _on(self, topic: str, data: bytes, headerless: bool) -> None:
        if headerless:
            if self._pairing is False:
                self._write(topic, self._latest_clock, data)
                self._report()
                return
            count, waiting = self._headerless.setdefault(topic, (0, deque()))
            waiting.append(data)
            self._pair(topic)
            self._report()
            return
        stamp = header_stamp(data)
        self._write(topic, stamp, data)
        if topic == '/clock':
            self._latest_clock = stamp
            if self._pairing is None:
                self._start_pairing(stamp)
            if self._first_clock_wall is None and stamp > 0:
                self._first_clock_wall = time.monotonic()
            self._clocks.append(stamp)
            for name in self._headerless:
                self._pair(name)
            self._forget_paired()
            if self._flushed is not None and stamp - self._flushed >= FLUSH_NS:
                self._bag.flush()
                self._flushed = stamp
        self._report()

    def _start_pairing(self, first_clock: int) -> None:
        """Pairing by count needs the run from t = 0; a recorder that joined later (its first
        /clock is stamped later) stamps headerless messages with the latest /clock."""
        self._pairing = first_clock == 0
        if self._pairing:
            return
        self.get_logger().warning(
            f'the first /clock is stamped {first_clock} ns, not 0: the recorder joined a '
            'running system, so messages without a header (truth/modes) get the stamp of the '
            'latest /clock, which may be a tick early')
        for topic, (count, waiting) in self._headerless.items():
            while waiting:
                self._write(topic, first_clock, waiting.popleft())

    def _pair(self, topic: str) -> None:
        """Write the waiting messages of a headerless topic whose /clock has arrived."""
        count, waiting = self._headerless[topic]
        while waiting:
            index = count * self._every - self._clock_base
            if index >= len(self._clocks):
                break
            # a topic that first appears after 100,000 /clock ticks has lost its pairs: the
            # latest /clock then
            stamp = self._clocks[index] if index >= 0 else self._latest_clock
            self._write(topic, stamp, waiting.popleft())
            count += 1
        self._headerless[topic] = (count, waiting)

    def _forget_paired(self) -> None:
        """Drop the /clock stamps every headerless topic is past (kept until one appears)."""
        if not self._headerless:
            if len(self._clocks) > 100_000:      # no headerless topic yet: keep a bounded tail
                drop = len(self._clocks) - 10_000
                del self._clocks[:drop]
                self._clock_base += drop
            return
        needed = min(count * self._every for count, _ in self._headerless.values())
        drop = needed - self._clock_base
        if drop > 1000:
            del self._clocks[:drop]
            self._clock_base += drop

    def destroy_node(self):
        if self._bag is None:
            return super().destroy_node()
        try:
            for topic, (count, waiting) in self._headerless.items():
                while waiting:                   # their /clock never came: the latest one
                    self._bag.write(topic, self._latest_clock, waiting.popleft())
            for tf_topic, tf_stamp, tf_data in self._tf.finish():
                self._bag.write(tf_topic, tf_stamp, tf_data)
            self._bag.close()
        finally:                                 # a bag error is the runner's to report
            super().destroy_node()
        counts = ', '.join(f'{t} {n}' for t, n in sorted(self._bag.counts.items()))
        print(f'closed {self._bag.path}: {counts}', flush=True)   # rosout may be gone
        if self._tf.undecodable:
            print(f'{self._tf.undecodable} ticks of truth did not decode: no /tf for them',
                  flush=True)


def main(args=None) -> int:
    return run_node(RecorderNode, args, node_help=main.node_help)


main.node_help = NodeHelp(RecorderNode.SUMMARY, 'recorder', '/', recorder_settings)


if __name__ == '__main__':
    raise SystemExit(main())
