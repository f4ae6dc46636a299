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
  closes the bag with everything it received, so the bag needs no salvage (and ends with
  status 0 and no message: nobody is left to read its counts). The child ignores
  SIGINT and SIGTERM (a Ctrl-C reaches the whole process group): it stops at the end of its
  input only;
- a child that cannot open the bag, or dies, is an error of the parent (``BagError``; the
  child's own message is on the shared standard error), at the next ``flush`` or ``close``;
- a hand-over cut by a signal (a KeyboardInterrupt while the pipe is full) keeps count of the
  bytes the pipe took, and the next ``flush`` or ``close`` sends the rest, so the child reads
  whole frames only. (It re-sent the whole buffer: the child then read a frame header from the
  middle of a message and failed on its topic index, an IndexError seen at Ctrl-C.) A frame
  is added to the buffer in one operation, never a header without its payload;
- a child that takes nothing (a full or stalled disk, NFS) is not waited for for ever once the
  recording is to end: the pipe is written without blocking, and the parent gives up (a
  ``BagError`` naming the child and the bytes not handed over) when the child has made no
  progress for ``STALLED_S`` after a stop (SIGINT, SIGTERM) that came while it waited, or for
  ``CLOSE_S`` in ``close`` (taking no byte, or not ending once its input has). The child, whose
  input then ends, closes the bag with what it received once it can write. (``STALLED_S`` is
  below apcs-launch's 5 s between its stop signals, so the recorder says so before a SIGKILL.)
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

from apcs_common.cliargs import discard_output

from .bag import BagError, BagWriter

FRAME = struct.Struct('<HqI')        # topic index, bag timestamp [ns], payload length
COUNT = struct.Struct('<I')          # length of the topic table (JSON) that comes first
FLUSH_BYTES = 1 << 20                # hand over at least every 1 MiB
PIPE_CHUNK = 1 << 16                 # bytes per write to the pipe (a Linux pipe holds 64 KiB)
STALLED_S = 3.0                      # [s] wall: a child that takes nothing after a stop
CLOSE_S = 20.0                       # [s] wall: a child that makes no progress in close()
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
            if self._buffer:
                self._send_buffer(CLOSE_S)
        finally:
            try:
                self._child.stdin.close()
            except BrokenPipeError:
                # the child is gone with data unsent; its status is the error reported below
                self._buffer.clear()
            if self._stalled is None:
                out = self._result()                 # until the child closed the bag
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

    def _send_buffer(self, limit: float | None = None) -> None:
        """Write the buffer to the pipe from ``_sent`` on, counting each write's bytes, then
        clear it (os.write: a signal either interrupts a write before it took any byte or
        lets it return the count it took). ``limit``: give up after that long without
        progress [s], stop or not."""
        if self._stalled is not None:
            raise BagError(self._stalled)
        fd = self._child.stdin.fileno()
        buffer = self._buffer
        try:
            with _signals_deferred() as stops:
                self._write_out(fd, buffer, stops, limit)
        except BrokenPipeError:
            self._buffer.clear()
            self._sent = 0
            self._child.wait(timeout=30)
            raise BagError(f'{self.path}: the bag writer process ended with status '
                           f'{self._child.returncode} (its message is in the log above)') from None
        buffer.clear()
        self._sent = 0

    def _write_out(self, fd: int, buffer: bytearray, stops: list[int],
                   limit: float | None) -> None:
        """Write ``buffer`` from ``_sent`` on without blocking, waiting while the pipe is
        full; a child that takes no byte for STALLED_S after a stop (``stops`` not empty), or
        for ``limit``, is given up (BagError)."""
        idle = _Idle(stops, limit)
        poller = select.poll()
        poller.register(fd, select.POLLOUT)
        os.set_blocking(fd, False)
        try:
            while self._sent < len(buffer):
                try:
                    self._sent += os.write(fd, buffer[self._sent:self._sent + PIPE_CHUNK])
                    idle.moved()
                    continue
                except BlockingIOError:
                    pass
                if idle.over():
                    self._give_up(idle, f'took no data for {idle.waited_s:.1f} s',
                                  len(buffer) - self._sent)
                poller.poll(POLL_S * 1000)
        finally:
            os.set_blocking(fd, True)

    def _result(self) -> bytes:
        """The child's standard output once it has closed the bag and ended; a child that
        makes no progress for CLOSE_S (STALLED_S after a stop) is given up (BagError)."""
        stream = self._child.stdout
        poller = select.poll()
        poller.register(stream.fileno(), select.POLLIN)
        chunks = []
        with _signals_deferred() as stops:
            idle = _Idle(stops, CLOSE_S)
            while True:
                if poller.poll(POLL_S * 1000):
                    chunk = os.read(stream.fileno(), 1 << 16)
                    if not chunk:
                        break
                    chunks.append(chunk)
                    idle.moved()
                elif idle.over():
                    self._give_up(idle, f'made no progress for {idle.waited_s:.1f} s in closing '
                                  'the bag', 0)
        self._child.wait(timeout=CLOSE_S)
        return b''.join(chunks)

    def _give_up(self, idle: _Idle, what: str, unsent: int) -> None:
        when = ', and a stop came' if idle.stopped else ''
        self._stalled = (f'{self.path}: the bag writer process (pid {self._child.pid}) {what}'
                         f'{when} (a full or stalled disk?): {unsent} bytes not handed over; it '
                         'closes the bag with what it received once it can write')
        raise BagError(self._stalled)


class _Idle:
    """How long a wait for the child has made no progress, and whether that is too long:
    STALLED_S once a stop has come (``stops`` not empty), else ``limit`` (None: never)."""

    def __init__(self, stops: list[int], limit: float | None):
        self._stops = stops
        self._limit = limit
        self._since = time.monotonic()
        self.waited_s = 0.0

    @property
    def stopped(self) -> bool:
        return bool(self._stops)

    def moved(self) -> None:
        self._since = time.monotonic()

    def over(self) -> bool:
        self.waited_s = time.monotonic() - self._since
        return ((self.stopped and self.waited_s >= STALLED_S)
                or (self._limit is not None and self.waited_s >= self._limit))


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
    try:
        json.dump(dict(writer.counts), stdout)
        stdout.flush()
    except BrokenPipeError:
        # the parent is gone (killed): the bag is closed, and nobody is left to read its counts
        discard_output()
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
