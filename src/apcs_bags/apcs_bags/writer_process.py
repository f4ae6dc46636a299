"""A bag written by a separate process: the recorder hands it framed messages over a pipe.

A recorder composed with the other nodes shares their one Python thread; writing the bag
(rosbags' MCAP writer, about 3 us per message) there cost the composed lock-step run about a
fifth of its speed. ``BagWriterProcess`` moves that work to a child process, which on a
machine with two cores runs beside the container:

- the parent appends each message to a buffer (``write``: topic index, stamp and length packed
  in front of the CDR bytes) and hands the buffer to the child (``flush``) through the child's
  standard input, a blocking pipe: a child that falls behind makes ``flush`` wait, it never
  drops a message;
- the child (``python -m apcs_bags.writer_process BAG STORAGE``) reads the topic table first,
  opens the bag, writes every message in order and, at the end of its input, closes the bag
  and prints the message count per topic as JSON on its standard output;
- the end of its input is also what a dead parent leaves (even after SIGKILL): the child then
  closes the bag with everything it received, so the bag needs no salvage. The child ignores
  SIGINT and SIGTERM (a Ctrl-C reaches the whole process group): it stops at the end of its
  input only;
- a child that cannot open the bag, or dies, is an error of the parent (``BagError``; the
  child's own message is on the shared standard error), at the next ``flush`` or ``close``.
"""

from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path

from .bag import BagError, BagWriter

FRAME = struct.Struct('<HqI')        # topic index, bag timestamp [ns], payload length
COUNT = struct.Struct('<I')          # length of the topic table (JSON) that comes first
FLUSH_BYTES = 1 << 20                # hand over at least every 1 MiB


class BagWriterProcess:
    """``BagWriter``'s interface (``write``, ``close``, ``counts``, ``path``), written by a
    child process."""

    def __init__(self, path: str | Path, storage: str, topics: Mapping[str, str]) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f'{self.path}: exists already; a bag is never overwritten')
        self._index = {topic: k for k, topic in enumerate(topics)}
        self._buffer = bytearray()
        self.counts: dict[str, int] = {}
        self._child = subprocess.Popen(
            [sys.executable, '-m', 'apcs_bags.writer_process', str(self.path), storage],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE,    # its stderr is ours: the log
            start_new_session=True)   # out of the recorder's process group: a launcher that
        #                               SIGKILLs the group leaves it to close the bag
        table = json.dumps(list(topics.items())).encode()
        self._send(COUNT.pack(len(table)) + table)

    def write(self, topic: str, t_ns: int, data: bytes) -> None:
        buffer = self._buffer
        buffer += FRAME.pack(self._index[topic], t_ns, len(data))
        buffer += data
        if len(buffer) >= FLUSH_BYTES:
            self.flush()

    def flush(self) -> None:
        """Hand what is buffered to the child (waits while the pipe is full)."""
        if self._buffer:
            self._send(bytes(self._buffer))
            self._buffer.clear()

    def close(self) -> None:
        """Flush, end the child's input and wait for it to close the bag."""
        if self._child.stdin is None or self._child.stdin.closed:
            return
        try:
            self.flush()
        finally:
            try:
                self._child.stdin.close()
            except BrokenPipeError:
                # the child is gone with data unsent; its status is the error reported below
                self._buffer.clear()
            out = self._child.stdout.read()          # until the child closed the bag
            self._child.wait(timeout=120)
        if self._child.returncode != 0:
            raise BagError(f'{self.path}: the bag writer process failed with status '
                           f'{self._child.returncode} (its message is in the log above)')
        self.counts = json.loads(out.decode())

    def _send(self, data: bytes) -> None:
        try:
            self._child.stdin.write(data)
            self._child.stdin.flush()
        except BrokenPipeError:
            self._buffer.clear()
            self._child.wait(timeout=30)
            raise BagError(f'{self.path}: the bag writer process ended with status '
                           f'{self._child.returncode} (its message is in the log above)') from None


def _read_exactly(stream, size: int) -> bytes | None:
    """``size`` bytes, or None at the end of the input (a frame cut by the parent's death is
    dropped: the bag keeps only whole messages)."""
    data = stream.read(size)
    return data if len(data) == size else None


def serve(path: str, storage: str, stdin=None, stdout=None) -> int:
    stdin = stdin or sys.stdin.buffer
    stdout = stdout or sys.stdout
    head = _read_exactly(stdin, COUNT.size)
    if head is None:
        print('no topic table on standard input', file=sys.stderr)
        return 2
    table = _read_exactly(stdin, COUNT.unpack(head)[0])
    topics = json.loads(table) if table is not None else []
    try:
        writer = BagWriter(path, storage)
        for topic, msgtype in topics:
            writer.add_topic(topic, msgtype)
    except BagError as exc:
        print(exc, file=sys.stderr)
        return 2
    names = [topic for topic, _ in topics]
    try:
        while (frame := _read_exactly(stdin, FRAME.size)) is not None:
            index, stamp, size = FRAME.unpack(frame)
            data = _read_exactly(stdin, size)
            if data is None:
                break
            writer.write(names[index], stamp, data)
    finally:
        writer.close()
    json.dump(dict(writer.counts), stdout)
    stdout.flush()
    return 0


def main(argv: list[str] | None = None) -> int:
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # stop at the end of the input only
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print('usage: python -m apcs_bags.writer_process BAG STORAGE', file=sys.stderr)
        return 2
    return serve(args[0], args[1], os.fdopen(sys.stdin.fileno(), 'rb', buffering=1 << 20))


if __name__ == '__main__':
    sys.exit(main())
