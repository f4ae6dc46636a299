"""The recorder node: writes every contract topic to a rosbag2 bag (MCAP by default).

Messages are taken serialised (raw) and written unchanged; the bag timestamp is the message's
header stamp (simulation time), or the latest /clock for messages without a header
(truth/modes). The bag is closed on every exit path: end of run, Ctrl-C, SIGTERM.

Parameter ``writer``: 'inline' writes the bag in this node; 'process' hands the messages to a
child process that writes it (``apcs_bags.writer_process``: every 0.1 s of simulated time or
1 MiB, and at the end), which takes the bag's cost off a composed container's one thread and
closes the bag even if the recorder is killed; 'auto' (default) is 'process' when the
recorder is composed on an in-process bus, 'inline' otherwise.
"""

from __future__ import annotations

import importlib

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.qos import HistoryPolicy, QoSProfile
from rosgraph_msgs.msg import Clock

from apcs_common.errors import ConfigurationError
from apcs_common.ros import wire
from apcs_common.ros import local_bus
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import run_node

from ..bag import BagWriter, header_stamp
from ..writer_process import BagWriterProcess
from ..topics import CONTRACT_TOPICS, HEADERLESS, absolute

# the lock-step QoS with a deep reader history, so that a burst is queued, not dropped
RECORDER_QOS = QoSProfile(reliability=LOCKSTEP_QOS.reliability, durability=LOCKSTEP_QOS.durability,
                          history=HistoryPolicy.KEEP_LAST, depth=10000)
WRITERS = ('auto', 'inline', 'process')
FLUSH_NS = 100_000_000      # a 'process' writer gets what was recorded every 0.1 s simulated


class RecorderNode(BusNode):
    def __init__(self, **kwargs):
        super().__init__('recorder', **kwargs)
        output = self.declare_parameter('output', '', ParameterDescriptor(
            description='bag folder to create')).value
        storage = self.declare_parameter('storage', 'mcap', ParameterDescriptor(
            description="'mcap' or 'sqlite3'")).value
        writer = self.declare_parameter('writer', 'auto', ParameterDescriptor(
            description="'inline', 'process' (a child process writes the bag) or 'auto' "
            "('process' when composed on an in-process bus)")).value
        if not output:
            raise ConfigurationError('parameter output is empty; expected a bag folder path')
        if writer not in WRITERS:
            raise ConfigurationError(f'parameter writer {writer!r}; expected one of {WRITERS}')
        if writer == 'auto':
            writer = 'process' if local_bus.current() is not None else 'inline'
        namespace = self.get_namespace()
        topics = {absolute(topic, namespace): msgtype for topic, msgtype in CONTRACT_TOPICS.items()}
        if writer == 'process':
            self._bag = BagWriterProcess(output, storage, topics)
        else:
            self._bag = BagWriter(output, storage)
            for name, msgtype in topics.items():
                self._bag.add_topic(name, msgtype)
        self._flushed = 0 if writer == 'process' else None
        self._clock = 0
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
        stamp = self._clock if headerless else header_stamp(data)
        self._bag.write(topic, stamp, data)
        if topic == '/clock':
            self._clock = stamp
            if self._flushed is not None and stamp - self._flushed >= FLUSH_NS:
                self._bag.flush()
                self._flushed = stamp
            self._progress.publish(wire.clock(stamp))

    def destroy_node(self):
        self._bag.close()
        counts = ', '.join(f'{t} {n}' for t, n in sorted(self._bag.counts.items()))
        print(f'closed {self._bag.path}: {counts}', flush=True)   # rosout may be gone
        return super().destroy_node()


def main(args=None) -> int:
    return run_node(RecorderNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
