"""The dynamics node: the rclpy adapter of ``apcs_dynamics.core.DynamicsCore``.

The core integrates the plant, owns simulation time and applies the lock-step rule
(docs/LOCKSTEP.md sections 4-8); this adapter adds only what needs ROS: the graph query that
tells whether the ``wait_for_nodes`` subscribe to every truth topic, the look at its domain
for foreign participants before t = 0 is left (``apcs_common.ros.foreign``), and the node's own
clock (with ``use_sim_time`` it sets its clock from each ``/clock`` it publishes instead of
taking its own message back). See README "dynamics node" for the I/O and parameter tables.
"""

from __future__ import annotations

from rclpy.time import Time as RosTime

from apcs_common import wire
from apcs_common.ros.core_node import CoreNode, main_of
from apcs_common.ros.foreign import Admission

from ..core import DynamicsCore


class DynamicsNode(CoreNode):
    CORE = DynamicsCore
    SUMMARY = ('The dynamics: integrates the plant of plant_file, owns simulated time (/clock) '
               'and publishes the truth (truth/*), in lock-step with its command inputs '
               '(docs/LOCKSTEP.md).')

    def __init__(self, **kwargs):
        self._sets_own_clock = False
        super().__init__(**kwargs)

    def make_core(self, params) -> DynamicsCore:
        self._sets_own_clock = self._drop_own_clock_subscription()
        return DynamicsCore(params, name=self.get_name(), namespace=self.get_namespace(),
                            observers_ready=self._observers_ready, admit=Admission(self))

    def _drop_own_clock_subscription(self) -> bool:
        """With use_sim_time, rclpy's TimeSource subscribes the node to /clock; the dynamics
        publishes /clock, so it sets its clock itself each time it publishes instead of
        taking its own message back (one delivery per tick saved). True if it did so."""
        source = getattr(self, '_time_source', None)
        subscription = getattr(source, '_clock_sub', None)
        if source is None or not source.ros_time_is_active or subscription is None:
            return False
        self.destroy_subscription(subscription)
        source._clock_sub = None
        return True

    def publish(self, topic: str, data: bytes) -> None:
        super().publish(topic, data)
        if topic == '/clock' and self._sets_own_clock:
            self.get_clock().set_ros_time_override(RosTime(nanoseconds=wire.leading_stamp(data)))

    def _observers_ready(self, names) -> bool:
        """Whether every node of ``names`` subscribes to every truth topic."""
        for topic in self.core.outputs:
            if topic == '/clock':
                continue
            subscribers = {info.node_name for info in self.get_subscriptions_info_by_topic(
                self.resolve_topic_name(topic))}
            if not set(names) <= subscribers:
                return False
        return True


main = main_of(DynamicsNode)


if __name__ == '__main__':
    raise SystemExit(main())
