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
  child's own message is on the shared standard error), at the next ``flush`` or ``close``;
- a hand-over cut by a signal (a KeyboardInterrupt while the pipe is full) keeps count of the
  bytes the pipe took, and the next ``flush`` or ``close`` sends the rest, so the child reads
  whole frames only. (It re-sent the whole buffer: the child then read a frame header from the
  middle of a message and failed on its topic index, an IndexError seen at Ctrl-C.) A frame
  is added to the buffer in one operation, never a header without its payload;
- a stop (SIGINT, SIGTERM) that arrives while the child takes nothing (a full or stalled disk,
  NFS) does not wait for it for ever: the pipe is written without blocking, and once the child
  has taken no byte for ``STALLED_S`` after the stop, the hand-over gives up (``BagError``
  naming the child and the bytes not handed over), ``close`` neither sends nor waits, and the
  child, whose input then ends, closes the bag with what it received once it can write.
"""

from __future__ import annotations

import contextlib
import json
import os
import select
import signal
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Iterator, Mapping
from pathlib import Path

from .bag import BagError, BagWriter

FRAME = struct.Struct('<HqI')        # topic index, bag timestamp [ns], payload length
COUNT = struct.Struct('<I')          # length of the topic table (JSON) that comes first
FLUSH_BYTES = 1 << 20                # hand over at least every 1 MiB
PIPE_CHUNK = 1 << 16                 # bytes per write to the pipe (a Linux pipe holds 64 KiB)
STALLED_S = 10.0                     # [s] wall: a child that takes nothing after a stop
POLL_S = 0.1                         # [s] wall: how often a full pipe is looked at


class BagWriterProcess:
    """``BagWriter``'s interface (``write``, ``close``, ``counts``, ``path``), written by a
    child process."""

    def __init__(self, path: str | Path, storage: str, topics: Mapping[str, str]) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f'{self.path}: exists already; a bag is never overwritten')
        self._index = {topic: k for k, topic in enumerate(topics)}
        self._buffer = bytearray()
        self._sent = 0                  # bytes at the front of _buffer the pipe already took
        self._stalled: str | None = None  # why the child was given up (STALLED_S)
        self.counts: dict[str, int] = {}
        self._child = subprocess.Popen(
            [sys.executable, '-m', 'apcs_bags.writer_process', str(self.path), storage],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE,    # its stderr is ours: the log
            start_new_session=True)   # out of the recorder's process group: a launcher that
        #                               SIGKILLs the group leaves it to close the bag
        table = json.dumps(list(topics.items())).encode()
        self._send(COUNT.pack(len(table)) + table)

    def write(self, topic: str, t_ns: int, data: bytes) -> None:
        self._buffer += FRAME.pack(self._index[topic], t_ns, len(data)) + data    # one frame
        if len(self._buffer) >= FLUSH_BYTES:
            self.flush()

    def flush(self) -> None:
        """Hand what is buffered to the child (waits while the pipe is full). An exception
        on the way (KeyboardInterrupt) leaves the buffer and the count of what was sent as
        they are: the next call goes on where the pipe stopped."""
        if self._buffer:
            self._send_buffer()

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
            if self._stalled is None:
                out = self._child.stdout.read()      # until the child closed the bag
                self._child.wait(timeout=120)
        if self._stalled is not None:
            raise BagError(self._stalled)
        if self._child.returncode != 0:
            raise BagError(f'{self.path}: the bag writer process failed with status '
                           f'{self._child.returncode} (its message is in the log above)')
        self.counts = json.loads(out.decode())

    def _send(self, data: bytes) -> None:
        """Send ``data`` after what is buffered, all of it."""
        self._buffer += data
        self._send_buffer()

    def _send_buffer(self) -> None:
        """Write the buffer to the pipe from ``_sent`` on, counting each write's bytes, then
        clear it (os.write: a signal either interrupts a write before it took any byte or
        lets it return the count it took)."""
        if self._stalled is not None:
            raise BagError(self._stalled)
        fd = self._child.stdin.fileno()
        buffer = self._buffer
        try:
            with _signals_deferred() as stops:
                self._write_out(fd, buffer, stops)
        except BrokenPipeError:
            self._buffer.clear()
            self._sent = 0
            self._child.wait(timeout=30)
            raise BagError(f'{self.path}: the bag writer process ended with status '
                           f'{self._child.returncode} (its message is in the log above)') from None
        buffer.clear()
        self._sent = 0

    def _write_out(self, fd: int, buffer: bytearray, stops: list[int]) -> None:
        """Write ``buffer`` from ``_sent`` on without blocking, waiting while the pipe is
        full; once a stop has come (``stops`` not empty), a child that takes no byte for
        STALLED_S is given up (BagError)."""
        idle_since: float | None = None
        os.set_blocking(fd, False)
        try:
            while self._sent < len(buffer):
                try:
                    self._sent += os.write(fd, buffer[self._sent:self._sent + PIPE_CHUNK])
                    idle_since = None
                    continue
                except BlockingIOError:
                    pass
                if stops:
                    now = time.monotonic()
                    idle_since = now if idle_since is None else idle_since
                    if now - idle_since >= STALLED_S:
                        self._stalled = (
                            f'{self.path}: the bag writer process (pid {self._child.pid}) took '
                            f'no data for {STALLED_S:g} s after the stop (a full or stalled '
                            f'disk?): {len(buffer) - self._sent} bytes not handed over; it '
                            'closes the bag with what it received once it can write')
                        raise BagError(self._stalled)
                select.select([], [fd], [], POLL_S)
        finally:
            os.set_blocking(fd, True)


@contextlib.contextmanager
def _signals_deferred() -> Iterator[list[int]]:
    """SIGINT and SIGTERM that arrive inside take effect at its end: their handler (a
    KeyboardInterrupt, the engine's SIGTERM) runs once the bytes the pipe took are counted.
    It yields the list of the signals received so far. Only in the main thread (Python runs
    handlers there only); elsewhere, nothing (the list stays empty)."""
    if threading.current_thread() is not threading.main_thread():
        yield []
        return
    received: list[int] = []
    numbers = (signal.SIGINT, signal.SIGTERM)
    previous = {number: signal.signal(number, lambda n, _f: received.append(n))
                for number in numbers}
    try:
        yield received
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        for number in dict.fromkeys(received):
            handler = previous[number]
            if callable(handler):
                handler(number, None)
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), number)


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
            if index >= len(names):          # not a frame: the stream is out of step
                print(f'{path}: the recorder sent a frame of topic {index}, not one of the '
                      f'{len(names)} topics; the bag keeps the {sum(writer.counts.values())} '
                      'messages before it', file=sys.stderr)
                break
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
