"""Writing and reading rosbag2 bags of serialised (CDR) messages with rosbags."""

from __future__ import annotations

import struct
from collections import defaultdict
from pathlib import Path

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import (CompressionFormat, CompressionMode, Reader, ReaderError,
                             StoragePlugin, Writer)
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_typestore

from apcs_common.wire import leading_stamp

from .errors import BagError
from .integrity import CheckedBag, check_bag, seal_mcap

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
CHUNK_COMPRESSIONS = ('zstd', '')    # of an MCAP bag's chunks ('': none)
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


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

    Closing is idempotent; close it on every shutdown path (sqlite3 commits only at close).
    An MCAP bag is sealed at close: the CRCs of its chunks, data section and summary written
    (rosbags leaves them zero), so that a damaged bag is found (``integrity.check_bag``).

    ``chunk_compression`` (MCAP only): 'zstd' (the default: rosbags' storage compression, each
    chunk of about 1 MiB of records compressed with zstd at its default level 3; rosbag2's
    metadata.yaml then says no compression, as rosbag2's own MCAP plugin does with a
    compression preset), or '' (none)."""

    def __init__(self, path: str | Path, storage: str = 'mcap', chunk_compression: str = 'zstd'):
        if storage not in STORAGES:
            raise BagError(f'storage {storage!r} unknown; expected one of {list(STORAGES)}')
        if chunk_compression not in CHUNK_COMPRESSIONS:
            raise BagError(f'chunk compression {chunk_compression!r} unknown; expected one of '
                           f'{list(CHUNK_COMPRESSIONS)}')
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f'{self.path}: exists already; a bag is never overwritten')
        self.storage = storage
        self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
        if storage == 'mcap' and chunk_compression == 'zstd':
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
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
            if self.storage == 'mcap':
                seal_mcap(self.path / f'{self.path.name}.mcap')


def checked(bag: str | Path | CheckedBag) -> CheckedBag:
    """``bag`` checked whole (``integrity.check_bag``), once: a CheckedBag is taken as it is."""
    return bag if isinstance(bag, CheckedBag) else check_bag(bag)


def _raw(bag: CheckedBag, topics: list[str] | None):
    """(connection, timestamp, data) of a checked bag, rosbags' errors as BagError."""
    try:
        with Reader(bag.path) as reader:
            connections = [c for c in reader.connections if topics is None or c.topic in topics]
            if connections or topics is None:
                yield from reader.messages(connections=connections)
    except ReaderError as exc:
        raise BagError(f'{bag.path}: cannot read the bag: {" ".join(str(exc).split())}') \
            from None


def read_messages(path: str | Path | CheckedBag, topics: list[str] | None = None):
    """Yield (topic, bag timestamp [ns], message) of a bag, deserialised, in bag order.

    Raises:
        BagError: the bag is damaged (``integrity.check_bag``), a type is unknown, or a
            message does not decode as its type.
    """
    bag = checked(path)
    for name, topic in bag.topics.items():
        if (topics is None or name in topics) and topic.msgtype not in TYPESTORE.types:
            raise BagError(f'{bag.path}: topic {name!r} has type {topic.msgtype!r}, which the '
                           'ROS 2 Jazzy message types do not include')
    for connection, timestamp, data in _raw(bag, topics):
        try:
            message = TYPESTORE.deserialize_cdr(data, connection.msgtype)
        except (SerdeError, struct.error, IndexError, ValueError, UnicodeDecodeError) as exc:
            raise BagError(f'{bag.path}: the {connection.topic} message at t '
                           f'{timestamp * 1e-9:.3f} s does not decode as '
                           f'{connection.msgtype} ({exc}): damaged') from None
        yield connection.topic, timestamp, message


def read_raw(path: str | Path | CheckedBag) -> dict[str, list[bytes]]:
    """topic -> the serialised messages of a bag, in bag order (for exact comparisons)."""
    topics: dict[str, list[bytes]] = defaultdict(list)
    for connection, _, data in _raw(checked(path), None):
        topics[connection.topic].append(bytes(data))
    return topics


def iter_raw(path: str | Path | CheckedBag, topics: list[str] | None = None):
    """Yield (topic, msgtype, bag timestamp [ns], serialised message) in bag time order.

    Raises:
        BagError: the bag is damaged (``integrity.check_bag``), or a selected topic is not
            in it.
    """
    bag = checked(path)
    missing = sorted(set(topics or ()) - set(bag.topics))
    if missing:
        raise BagError(f'{bag.path}: no topic(s) {missing}; the bag has {sorted(bag.topics)}')
    for connection, timestamp, data in _raw(bag, topics):
        yield connection.topic, connection.msgtype, timestamp, data
