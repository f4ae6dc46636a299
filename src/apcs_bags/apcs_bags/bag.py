"""Writing and reading rosbag2 bags of serialised (CDR) messages with rosbags."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from apcs_common.errors import ApcsError
from apcs_common.wire import leading_stamp

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


class BagError(ApcsError, ValueError):
    """A bag cannot be written or read."""


def lockstep_qos() -> Qos:
    """The offered QoS of the lock-step topics, as rosbag2 metadata records it."""
    infinite = QosTime(sec=0x7FFFFFFF, nsec=0xFFFFFFFF)
    return Qos(history=QosHistory.KEEP_LAST, depth=1000, reliability=QosReliability.RELIABLE,
               durability=QosDurability.TRANSIENT_LOCAL, deadline=infinite, lifespan=infinite,
               liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=infinite,
               avoid_ros_namespace_conventions=False)


header_stamp = leading_stamp   # stamp [ns] of a CDR message whose first field is a header


class BagWriter:
    """A rosbag2 bag being written: one connection per topic, counts per topic.

    Closing is idempotent; close it on every shutdown path (sqlite3 commits only at close)."""

    def __init__(self, path: str | Path, storage: str = 'mcap'):
        if storage not in STORAGES:
            raise BagError(f'storage {storage!r} unknown; expected one of {list(STORAGES)}')
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f'{self.path}: exists already; a bag is never overwritten')
        self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
        self._writer.open()
        self._connections = {}
        self.counts: dict[str, int] = defaultdict(int)
        self._open = True

    def add_topic(self, topic: str, msgtype: str) -> None:
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=TYPESTORE, offered_qos_profiles=[lockstep_qos()])

    def write(self, topic: str, t_ns: int, data: bytes) -> None:
        self._writer.write(self._connections[topic], t_ns, data)
        self.counts[topic] += 1

    def close(self) -> None:
        if self._open:
            self._open = False
            self._writer.close()


def read_messages(path: str | Path, topics: list[str] | None = None):
    """Yield (topic, bag timestamp [ns], message) of a bag, deserialised, in bag order."""
    path = Path(path)
    try:
        with Reader(path) as reader:
            connections = [c for c in reader.connections if topics is None or c.topic in topics]
            for connection, timestamp, data in reader.messages(connections=connections):
                yield connection.topic, timestamp, TYPESTORE.deserialize_cdr(data, connection.msgtype)
    except FileNotFoundError:
        raise BagError(f'{path}: not a bag (no metadata.yaml)') from None


def read_raw(path: str | Path) -> dict[str, list[bytes]]:
    """topic -> the serialised messages of a bag, in bag order (for exact comparisons)."""
    path = Path(path)
    topics: dict[str, list[bytes]] = defaultdict(list)
    try:
        with Reader(path) as reader:
            for connection, _, data in reader.messages():
                topics[connection.topic].append(bytes(data))
    except FileNotFoundError:
        raise BagError(f'{path}: not a bag (no metadata.yaml)') from None
    return topics


def iter_raw(path: str | Path, topics: list[str] | None = None):
    """Yield (topic, msgtype, bag timestamp [ns], serialised message) in bag time order.

    Raises:
        BagError: not a bag, or a selected topic is not in it.
    """
    path = Path(path)
    try:
        with Reader(path) as reader:
            known = {c.topic for c in reader.connections}
            missing = sorted(set(topics or ()) - known)
            if missing:
                raise BagError(f'{path}: no topic(s) {missing}; the bag has {sorted(known)}')
            connections = [c for c in reader.connections if topics is None or c.topic in topics]
            for connection, timestamp, data in reader.messages(connections=connections):
                yield connection.topic, connection.msgtype, timestamp, data
    except FileNotFoundError:
        raise BagError(f'{path}: not a bag (no metadata.yaml)') from None
