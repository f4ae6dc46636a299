"""The viewer node: forwards a run to Foxglove (``apcs_viewer.live.LiveServer``), docs/LIVE.md.

It subscribes to every contract topic serialised (``raw=True``) and hands each message's CDR
bytes, unchanged, to the WebSocket server, with its header stamp (simulated time) as log time;
a message without a header (truth/modes) gets the latest /clock. ``/tf`` and ``/tf_static`` are
made from the truth as the recorder makes them (``apcs_bags.tfstream``). Each /clock is also the
server's time, and the viewer's progress (``viewer/progress``, rosgraph_msgs/Clock): the
dynamics, which apcs-launch --live makes wait for it (``wait_for_nodes``,
``progress_topics``), never runs more than its ``progress_window`` ahead of what was forwarded.

Before the run starts it prints one line with the server's URL; once its ``wait`` is met (a
client has subscribed, every channel has, or at once) it prints ``live.ready_line`` and
apcs-launch starts the other nodes. foxglove-sdk's callbacks run on its own threads and
touch no ROS entity: a steady timer of this node looks at what they saw.
"""

from __future__ import annotations

import importlib
import time

from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.qos import HistoryPolicy, QoSProfile
from rosgraph_msgs.msg import Clock

from apcs_common import wire
from apcs_common.errors import ApcsError
from apcs_common.nodehelp import NodeHelp
from apcs_common.ros.core_node import NodeParameters
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import NodeConfigurationError, run_node

from apcs_bags.frames import TF_STATIC_TOPIC
from apcs_bags.tfstream import TfStream
from apcs_bags.topics import HEADERLESS

from ..live import LiveServer, ready_line, viewer_settings

# the lock-step QoS with a deep reader history, as the recorder's: a burst is queued
VIEWER_QOS = QoSProfile(reliability=LOCKSTEP_QOS.reliability, durability=LOCKSTEP_QOS.durability,
                        history=HistoryPolicy.KEEP_LAST, depth=10000)
LOOK_S = 0.05          # [s] wall: how often the subscriptions of the clients are looked at
# [s] wall: what the server's client queues get to drain before it stops (foxglove-sdk shows
# no way to see them empty; a client on loopback takes the last tick's messages in far less)
FLUSH_S = 0.5


class ViewerNode(BusNode):
    SUMMARY = ('The live viewer: a Foxglove WebSocket server (foxglove-sdk) with every contract '
               'topic as a channel (CDR as published, ros2msg schema), /clock as its time and '
               "the run's parameters, read-only.")

    def __init__(self, **kwargs):
        super().__init__('viewer', **kwargs)
        self._server = None                    # none yet: a refused node has nothing to stop
        try:
            params = NodeParameters(self)
            settings = viewer_settings(params, self.get_name(), self.get_namespace())
            params.check_unknown()
            self._server = LiveServer(settings, self.get_namespace())
        except ApcsError as exc:
            raise NodeConfigurationError(self, exc) from None
        self._clock = 0
        self._tf = TfStream(self.get_namespace(), settings.geometry, settings.expected)
        self._ready = False
        self._ready_line = ready_line(settings.wait)
        for name, msgtype in self._server.topics.items():
            qos = DIAGNOSTICS_QOS if name == '/diagnostics' else VIEWER_QOS
            package, _, type_name = msgtype.partition('/msg/')
            kind = getattr(importlib.import_module(f'{package}.msg'), type_name)
            self.create_subscription(
                kind, name, lambda data, n=name, h=msgtype in HEADERLESS: self._on(n, data, h),
                qos, raw=True)
        self._progress = self.create_publisher(Clock, 'viewer/progress', LOCKSTEP_QOS)
        what = {'first': 'waits for a Foxglove client to subscribe',
                'all': 'waits until every channel has a subscriber',
                'none': 'does not wait'}[settings.wait]
        print(f'live view: open Foxglove on {self._server.url} (the run {what}; '
              f'{len(self._server.channels)} channels)', flush=True)
        self._look = self.create_timer(LOOK_S, self._look_at_clients,
                                       clock=RosClock(clock_type=ClockType.STEADY_TIME))

    def _look_at_clients(self) -> None:
        if not self._ready and self._server.ready():
            self._ready = True
            print(self._ready_line, flush=True)
            self.destroy_timer(self._look)

    def _on(self, topic: str, data: bytes, headerless: bool) -> None:
        stamp = self._clock if headerless else wire.leading_stamp(data)
        self._server.forward(topic, data, stamp)
        self._forward_tf(self._tf.take(topic, stamp, data))
        if topic == '/clock':
            self._server.relatch()        # /tf_static again for a client that came later
            self._clock = stamp
            self._server.time(stamp)
            self._progress.publish(wire.clock(stamp))

    def _forward_tf(self, messages) -> None:
        for tf_topic, tf_stamp, tf_data in messages:
            if tf_topic == TF_STATIC_TOPIC:
                self._server.latch(tf_topic, tf_data, tf_stamp)
            else:
                self._server.forward(tf_topic, tf_data, tf_stamp)

    def destroy_node(self):
        try:
            if self._server is not None:
                self._forward_tf(self._tf.finish())
                time.sleep(FLUSH_S)
                self._server.stop()
                print(f'live view: stopped after {self._server.forwarded} messages',
                      flush=True)
        finally:
            super().destroy_node()


def main(args=None) -> int:
    return run_node(ViewerNode, args, node_help=main.node_help)


main.node_help = NodeHelp(ViewerNode.SUMMARY, 'viewer', '/', viewer_settings)


if __name__ == '__main__':
    raise SystemExit(main())
