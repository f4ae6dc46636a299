"""In-process delivery between nodes composed in one process (rclcpp's "intra-process
communication", which rclpy lacks).

A container installs one ``LocalBus`` (``install``) before it creates its nodes. Every apcs
node derives from ``BusNode``, whose ``create_publisher`` and ``create_subscription`` then
register with the bus:

- ``publish(msg)`` queues ``msg`` for each subscription of the same topic inside the process;
  the container's spin loop (``runner.run_nodes``) delivers queued messages, in publication
  order (one queue for every topic: a message published by a callback comes after every
  message queued before it), before it waits on DDS.
- The message object itself is shared, and kept until it is delivered: callbacks must not
  modify the messages they receive, and publishers must not modify a message after
  publishing it (build a new one each time; no apcs node does either). Over DDS both would be
  harmless, since the message is serialised at ``publish``.
- The message also goes out over DDS when some reader outside the bus may want it: always
  with ``dds='always'`` (apcs-launch chooses it when anything runs outside the container:
  another process, a replacement node, the nodes of another launch), and with
  ``dds='matched'`` only while the
  publisher has more matched DDS readers than the topic has subscriptions on the bus (the
  matched count is read at the start of every dispatch round, at most DISPATCH_LIMIT
  deliveries: about 0.1 s of a composed ETS-VI run, on every wait of an idle container, and
  whenever the publisher's
  ``get_subscription_count`` is called; asking DDS on every publish cost 5 % of a composed
  run). Readers
  the bus does not deliver to count as outside readers: other processes, plain rclpy nodes in
  this process, and callbacks that take a MessageInfo (these bypass the bus and read DDS).
  A publisher may publish a message or its CDR bytes (``wire.py``; rclpy's ``publish``
  takes both), a subscription may be typed or ``raw``: the bus converts once per message
  when a subscriber wants the other form. A ``raw`` subscriber (a reader made by
  ``create_reader``, the recorder) of a published message gets it serialised in the
  publishing process (``rclpy.serialization.serialize_message``, the rmw's own CDR, with its
  padding zeroed and its length cut as a DDS publish has them: ``cdr.py``), the bytes DDS
  would have carried; a typed subscriber of published bytes gets ``typed_message``'s
  (``deserialize_message``'s) message. rclpy's own subscriptions go through the node, so a
  TimeSource's ``/clock`` subscription is on the bus like any other. A bus subscription whose QoS does not
  match the publisher's is not matched over DDS but still counted: an outside reader of that
  topic is then missed in 'matched' mode (apcs's publishers and subscriptions use the same
  profiles).
- A subscription inside the process ignores DDS copies of a topic while the process has a
  publisher of it (it had the message from the bus). A second publisher of such a topic in
  another process is therefore not heard inside the container: give each topic one publisher,
  as the lock-step contract does.
- What is published before the spin starts (while nodes are still being created) is kept,
  up to HISTORY messages per topic, and delivered to subscriptions made later, as
  TRANSIENT_LOCAL durability would; the spin's start (``LocalBus.start``) drops it.
- ``destroy_subscription`` takes the subscription off the bus (with what was queued for it),
  ``destroy_publisher`` accepts the publisher ``create_publisher`` returned.

Without a bus (one process per node) ``BusNode`` is rclpy's Node, plus ``create_reader``.
"""

from __future__ import annotations

import functools
import inspect
from collections import Counter, defaultdict, deque
from collections.abc import Callable

from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message

from .. import wire
from .cdr import canonical

DDS_MODES = ('always', 'matched')
HISTORY = 1000       # messages per topic kept for late subscriptions before the spin starts
DISPATCH_LIMIT = 2000   # deliveries per dispatch round ('matched' re-reads DDS matches between)

_bus: 'LocalBus | None' = None


class LocalBus:
    def __init__(self, dds: str = 'always') -> None:
        if dds not in DDS_MODES:
            raise ValueError(f'local bus dds mode {dds!r}, expected one of {DDS_MODES}')
        self.dds = dds
        # topic -> [(delivery, raw)]: raw deliveries take CDR bytes, the others messages
        self._subscribers: dict[str, list[tuple[Callable, bool]]] = defaultdict(list)
        self._published: Counter[str] = Counter()     # topic -> live publishers in the process
        self._publishers: list['_LocalPublisher'] = []
        self._queue: deque = deque()
        self._history: dict[str, deque] = {}
        self.spinning = False
        self.delivered = 0

    def start(self) -> None:
        """The spin starts: what was kept for late subscriptions is dropped."""
        self.spinning = True
        self._history.clear()

    def pending(self) -> bool:
        return bool(self._queue)

    def refresh_matches(self) -> None:
        """'matched' mode: read every publisher's DDS match count again."""
        if self.dds == 'matched':
            for publisher in self._publishers:
                publisher.get_subscription_count()

    def dispatch(self, limit: int = DISPATCH_LIMIT) -> int:
        """Deliver up to ``limit`` queued messages (including those queued meanwhile)."""
        self.refresh_matches()
        count = 0
        queue = self._queue
        while queue and count < limit:
            callback, msg = queue.popleft()
            callback(msg)
            count += 1
        self.delivered += count
        return count

    def _remove(self, topic: str, delivery: Callable) -> None:
        subscribers = self._subscribers[topic]
        subscribers[:] = [entry for entry in subscribers if entry[0] is not delivery]
        kept = [item for item in self._queue if item[0] is not delivery]
        self._queue.clear()                 # in place: dispatch() may be draining this deque
        self._queue.extend(kept)


class _LocalPublisher:
    """An rclpy Publisher that also delivers inside the process."""

    def __init__(self, publisher, bus: LocalBus, topic: str) -> None:
        self._publisher = publisher
        self._bus = bus
        self._subscribers = bus._subscribers[topic]
        self._topic = topic
        self._matched = publisher.get_subscription_count()

    def get_subscription_count(self) -> int:
        """Matched DDS readers (rclpy's count; also refreshes what 'matched' mode uses)."""
        self._matched = self._publisher.get_subscription_count()
        return self._matched

    def publish(self, msg) -> None:
        """Publish ``msg``: an rclpy message of the publisher's type, or its CDR bytes."""
        bus = self._bus
        queue = bus._queue
        forms = [None, None]            # [typed, raw]: each converted once, when first wanted
        for callback, raw in self._subscribers:
            form = forms[raw]
            if form is None:
                form = forms[raw] = _form(self._publisher.msg_type, msg, raw)
            queue.append((callback, form))
        if not bus.spinning:          # before the spin: kept for subscriptions made later
            bus._history.setdefault(self._topic, deque(maxlen=HISTORY)).append(
                (self._publisher.msg_type, msg))
        if bus.dds == 'always' or self._matched > len(self._subscribers):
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


def _form(msg_type, msg, raw: bool):
    """``msg`` (a message or its CDR) in the form a raw or a typed subscriber takes."""
    if isinstance(msg, bytes):
        return msg if raw else typed_message(msg_type, msg)
    return canonical(msg, serialize_message(msg)) if raw else msg


def typed_message(msg_type, data: bytes):
    """``data`` (CDR) as an rclpy message of ``msg_type``: ``deserialize_message``, with a fast
    path for rosgraph_msgs/Clock (every node's TimeSource takes /clock typed)."""
    if msg_type.__name__ == 'Clock' and wire.type_name(msg_type) == 'rosgraph_msgs/msg/Clock':
        from builtin_interfaces.msg import Time as TimeMsg
        stamp = wire.decoder(msg_type)(data).clock
        return msg_type(clock=TimeMsg(sec=stamp.sec, nanosec=stamp.nanosec))
    return deserialize_message(data, msg_type)


def _takes_message_info(callback: Callable) -> bool:
    """rclpy's rule: a callback that cannot take the message alone takes (msg, MessageInfo)."""
    try:
        inspect.signature(callback).bind(object())
    except TypeError:
        return True
    except ValueError:              # no signature to inspect (a builtin): rclpy passes msg
        return False
    return False


class BusNode(Node):
    """rclpy's Node, with publishers and subscriptions on the process's LocalBus if any."""

    def _bus_entries(self) -> dict:
        # created on first use: Node.__init__ makes its /parameter_events publisher (through
        # create_publisher) before a subclass could set anything up
        entries = self.__dict__.get('_bus_registry')
        if entries is None:
            entries = self.__dict__['_bus_registry'] = {}
        return entries

    def create_publisher(self, msg_type, topic, qos_profile, **kwargs):
        publisher = super().create_publisher(msg_type, topic, qos_profile, **kwargs)
        bus = _bus
        if bus is None:
            return publisher
        name = publisher.topic_name
        bus._published[name] += 1
        local = _LocalPublisher(publisher, bus, name)
        bus._publishers.append(local)
        self._bus_entries()[publisher] = local
        return local

    def destroy_publisher(self, publisher) -> bool:
        real = publisher._publisher if isinstance(publisher, _LocalPublisher) else publisher
        local = self._bus_entries().pop(real, None)
        destroyed = super().destroy_publisher(real)
        if local is not None and destroyed:
            local._bus._published[local._topic] -= 1
            local._bus._publishers.remove(local)
        return destroyed

    def create_subscription(self, msg_type, topic, callback, qos_profile, **kwargs):
        bus = _bus
        if bus is None or _takes_message_info(callback):
            return super().create_subscription(msg_type, topic, callback, qos_profile,
                                               **kwargs)
        name = self.resolve_topic_name(topic)
        raw = bool(kwargs.get('raw'))
        delivery = functools.partial(callback)      # this subscription's own entry on the bus
        bus._subscribers[name].append((delivery, raw))
        for published_type, msg in bus._history.get(name, ()):  # published before it
            bus._queue.append((delivery, _form(published_type, msg, raw)))
        published = bus._published

        def from_dds(msg, name=name, callback=callback):
            if not published[name]:
                callback(msg)
        subscription = super().create_subscription(msg_type, topic, from_dds, qos_profile,
                                                   **kwargs)
        self._bus_entries()[subscription] = (bus, name, delivery)
        return subscription

    def create_reader(self, msg_type, topic, callback, qos_profile, on_error=None, **kwargs):
        """A raw subscription whose ``callback`` gets each message as a ``wire`` view (the
        fast path of the lock-step topics: no rclpy message conversion). A payload that does
        not decode is not delivered: ``on_error(topic, WireError)`` is called, by default an
        ERROR in the log naming the topic and the defect."""
        decode = wire.decoder(msg_type)
        report = on_error or self._log_wire_error

        def read(data: bytes, topic=topic) -> None:
            try:
                view = decode(data)
            except wire.WireError as exc:
                report(topic, exc)
                return
            callback(view)
        return self.create_subscription(msg_type, topic, read, qos_profile, raw=True, **kwargs)

    def _log_wire_error(self, topic: str, error: Exception) -> None:
        self.get_logger().error(f'{self.resolve_topic_name(topic)}: message dropped: {error}')

    def destroy_subscription(self, subscription) -> bool:
        entry = self._bus_entries().pop(subscription, None)
        if entry is not None:
            bus, name, delivery = entry
            bus._remove(name, delivery)
        return super().destroy_subscription(subscription)
