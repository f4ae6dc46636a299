"""In-process delivery between nodes composed in one process (rclcpp's "intra-process
communication", which rclpy lacks).

A container installs one ``LocalBus`` (``install``) before it creates its nodes. Every apcs
node derives from ``BusNode``, whose ``create_publisher`` and ``create_subscription`` then
register with the bus:

- ``publish(msg)`` queues ``msg`` for each subscription of the same topic inside the process;
  the container's spin loop (``runner.run_nodes``) delivers queued messages, in publication
  order, before it waits on DDS. The message object itself is shared: callbacks must not
  modify the messages they receive (no apcs node does).
- The message also goes out over DDS when some reader outside the process may want it: always
  with ``dds='always'`` (apcs-launch chooses it when anything runs outside the container: a
  recorder, another process, a replacement node), and with ``dds='matched'`` only while a
  reader other than the process's own is matched.
- A subscription inside the process ignores DDS copies of a topic that the process publishes
  itself (it had the message from the bus). A second publisher of such a topic in another
  process is therefore not heard inside the container: give each topic one publisher, as the
  lock-step contract does.
- What is published before the spin starts (while nodes are still being created) is kept,
  up to HISTORY messages per topic, and delivered to subscriptions made later, as
  TRANSIENT_LOCAL durability would.

Without a bus (one process per node) ``BusNode`` is rclpy's Node, unchanged.
"""

from __future__ import annotations

from collections import defaultdict, deque
from collections.abc import Callable

from rclpy.node import Node

DDS_MODES = ('always', 'matched')
HISTORY = 1000       # messages per topic kept for late subscriptions before the spin starts

_bus: 'LocalBus | None' = None


class LocalBus:
    def __init__(self, dds: str = 'always') -> None:
        if dds not in DDS_MODES:
            raise ValueError(f'local bus dds mode {dds!r}, expected one of {DDS_MODES}')
        self.dds = dds
        self._subscribers: dict[str, list[Callable]] = defaultdict(list)
        self._published: set[str] = set()
        self._queue: deque = deque()
        self._history: dict[str, deque] = {}
        self.spinning = False
        self.delivered = 0

    def pending(self) -> bool:
        return bool(self._queue)

    def dispatch(self, limit: int = 10_000) -> int:
        """Deliver up to ``limit`` queued messages (including those queued meanwhile)."""
        count = 0
        queue = self._queue
        while queue and count < limit:
            callback, msg = queue.popleft()
            callback(msg)
            count += 1
        self.delivered += count
        return count


class _LocalPublisher:
    """An rclpy Publisher that also delivers inside the process."""

    def __init__(self, publisher, bus: LocalBus, topic: str) -> None:
        self._publisher = publisher
        self._bus = bus
        self._subscribers = bus._subscribers[topic]
        self._topic = topic

    def publish(self, msg) -> None:
        bus = self._bus
        queue = bus._queue
        for callback in self._subscribers:
            queue.append((callback, msg))
        if not bus.spinning:          # before the spin: kept for subscriptions made later
            bus._history.setdefault(self._topic, deque(maxlen=HISTORY)).append(msg)
        if self._bus.dds == 'always' or \
                self._publisher.get_subscription_count() > len(self._subscribers):
            self._publisher.publish(msg)

    def __getattr__(self, name):
        return getattr(self._publisher, name)


def install(dds: str = 'always') -> LocalBus:
    """Install the process's bus (before the nodes are created)."""
    global _bus
    _bus = LocalBus(dds)
    return _bus


def current() -> LocalBus | None:
    return _bus


class BusNode(Node):
    """rclpy's Node, with publishers and subscriptions on the process's LocalBus if any."""

    def create_publisher(self, msg_type, topic, qos_profile, **kwargs):
        publisher = super().create_publisher(msg_type, topic, qos_profile, **kwargs)
        bus = _bus
        if bus is None:
            return publisher
        name = publisher.topic_name
        bus._published.add(name)
        return _LocalPublisher(publisher, bus, name)

    def create_subscription(self, msg_type, topic, callback, qos_profile, **kwargs):
        bus = _bus
        if bus is None or kwargs.get('raw'):
            return super().create_subscription(msg_type, topic, callback, qos_profile,
                                               **kwargs)
        name = self.resolve_topic_name(topic)
        bus._subscribers[name].append(callback)
        for msg in bus._history.get(name, ()):     # published before this subscription
            bus._queue.append((callback, msg))
        published = bus._published

        def from_dds(msg, name=name, callback=callback):
            if name not in published:
                callback(msg)
        return super().create_subscription(msg_type, topic, from_dds, qos_profile, **kwargs)
