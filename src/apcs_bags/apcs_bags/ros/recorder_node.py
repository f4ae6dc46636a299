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

Parameter ``writer``: 'inline' writes the bag in this node; 'process' hands the messages to a
child process that writes it (``apcs_bags.writer_process``: every 0.1 s of simulated time or
1 MiB, and at the end), which takes the bag's cost off a composed container's one thread and
closes the bag even if the recorder is killed; 'auto' (default) is 'process' when the
recorder is composed on an in-process bus, 'inline' otherwise.
"""

from __future__ import annotations

import importlib
from collections import deque

from typing import NamedTuple

from rclpy.qos import HistoryPolicy, QoSProfile
from rosgraph_msgs.msg import Clock

from apcs_common import wire
from apcs_common.errors import ApcsError, ConfigurationError
from apcs_common.nodehelp import NodeHelp
from apcs_common.ros import local_bus
from apcs_common.ros.core_node import NodeParameters
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import NodeConfigurationError, run_node

from ..bag import STORAGES, BagWriter, header_stamp
from ..writer_process import BagWriterProcess
from ..topics import CONTRACT_TOPICS, HEADERLESS, absolute

# the lock-step QoS with a deep reader history, so that a burst is queued, not dropped
RECORDER_QOS = QoSProfile(reliability=LOCKSTEP_QOS.reliability, durability=LOCKSTEP_QOS.durability,
                          history=HistoryPolicy.KEEP_LAST, depth=10000)
WRITERS = ('auto', 'inline', 'process')
FLUSH_NS = 100_000_000      # a 'process' writer gets what was recorded every 0.1 s simulated


class RecorderSettings(NamedTuple):
    output: str
    storage: str
    writer: str                 # 'auto', 'inline' or 'process'
    headerless_every: int


def recorder_settings(params, name: str = 'recorder', namespace: str = '/') -> RecorderSettings:
    """The recorder's parameters, declared through a parameter source (``apcs_common.params``;
    the node's, or the one ``--help`` reads), every one before any is refused."""
    output = params.get('output', '', 'bag folder to create', '')
    storage = params.get('storage', 'mcap', "'mcap' or 'sqlite3'", '')
    writer = params.get('writer', 'auto', "'inline', 'process' (a child process writes the "
                        "bag) or 'auto' ('process' when composed on an in-process bus)", '')
    every = params.get('headerless_every', 1, 'a message without a header is published on '
                       'every n-th /clock tick (truth.modes_period / clock_period)', '')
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
    return RecorderSettings(output, storage, writer, every)


class RecorderNode(BusNode):
    SUMMARY = ('The recorder: writes every contract topic to a rosbag2 bag (MCAP by default) '
               'as it is published (serialised, unchanged), stamped with simulated time.')

    def __init__(self, **kwargs):
        super().__init__('recorder', **kwargs)
        self._bag = None                      # none yet: a refused node has nothing to close
        self._headerless: dict[str, tuple[int, deque]] = {}   # topic -> (count, waiting)
        try:
            output, storage, writer, every = recorder_settings(
                NodeParameters(self), self.get_name(), self.get_namespace())
        except ApcsError as exc:
            raise NodeConfigurationError(self, exc) from None
        if writer == 'auto':
            writer = 'process' if local_bus.current() is not None else 'inline'
        namespace = self.get_namespace()
        topics = {absolute(topic, namespace): msgtype for topic, msgtype in CONTRACT_TOPICS.items()}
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
        self.get_logger().info(f'recording {len(CONTRACT_TOPICS)} topics to {output} ({storage}, '
                               f'{writer} writer)')

    def _on(self, topic: str, data: bytes, headerless: bool) -> None:
        if headerless:
            if self._pairing is False:
                self._bag.write(topic, self._latest_clock, data)
                return
            count, waiting = self._headerless.setdefault(topic, (0, deque()))
            waiting.append(data)
            self._pair(topic)
            return
        stamp = header_stamp(data)
        self._bag.write(topic, stamp, data)
        if topic == '/clock':
            self._latest_clock = stamp
            if self._pairing is None:
                self._start_pairing(stamp)
            self._clocks.append(stamp)
            for name in self._headerless:
                self._pair(name)
            self._forget_paired()
            if self._flushed is not None and stamp - self._flushed >= FLUSH_NS:
                self._bag.flush()
                self._flushed = stamp
            self._progress.publish(wire.clock(stamp))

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
                self._bag.write(topic, first_clock, waiting.popleft())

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
            self._bag.write(topic, stamp, waiting.popleft())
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
        for topic, (count, waiting) in self._headerless.items():
            while waiting:                       # their /clock never came: the latest one
                self._bag.write(topic, self._latest_clock, waiting.popleft())
        self._bag.close()
        counts = ', '.join(f'{t} {n}' for t, n in sorted(self._bag.counts.items()))
        print(f'closed {self._bag.path}: {counts}', flush=True)   # rosout may be gone
        return super().destroy_node()


def main(args=None) -> int:
    return run_node(RecorderNode, args, node_help=main.node_help)


main.node_help = NodeHelp(RecorderNode.SUMMARY, 'recorder', '/', recorder_settings)


if __name__ == '__main__':
    raise SystemExit(main())
