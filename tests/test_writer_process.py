"""The bag writer process under Ctrl-C: a KeyboardInterrupt while the recorder hands messages
over (the pipe full, the child busy writing) leaves a bag of whole messages, closed, with every
message whose ``write`` returned (apcs_bags.writer_process)."""

import json
import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from apcs_bags.bag import read_raw

# A parent that hands 4 KiB messages to the writer process as fast as it can (a flush every
# 16 messages, so that most Ctrl-Cs land in a hand-over), and at Ctrl-C closes the bag and
# prints how many writes returned. The child writes MCAP more slowly than the parent produces,
# so the pipe is full most of the time.
PARENT = r'''
import json, signal, sys
# Ctrl-C raises KeyboardInterrupt, as in a Python program started from a terminal, whatever
# this process inherited: a suite started in the background (`cmd &`, nohup) ignores SIGINT,
# and an ignored signal stays ignored across exec (the parent then never stopped: a 60 s hang)
signal.signal(signal.SIGINT, signal.default_int_handler)
from apcs_bags.writer_process import BagWriterProcess
from apcs_common import wire
writer = BagWriterProcess(sys.argv[1], 'mcap', {'/clock': 'rosgraph_msgs/msg/Clock',
                                                '/apcs/truth/modes': 'std_msgs/msg/String'})
text = b'\x00\x01\x00\x00' + (4097).to_bytes(4, 'little') + b'a' * 4096 + b'\x00'
written = 0
try:
    print('writing', flush=True)
    while True:
        writer.write('/apcs/truth/modes', written, text)
        writer.write('/clock', written, wire.clock(written))
        written += 1
        if written % 16 == 0:
            writer.flush()
except KeyboardInterrupt:
    writer.close()
    print(json.dumps({'written': written, 'counts': writer.counts}), flush=True)
'''


def test_ctrl_c_during_hand_overs_leaves_a_closed_bag_of_whole_messages(tmp_path):
    random.seed(15)
    for attempt in range(3):
        bag = tmp_path / f'bag{attempt}'
        parent = subprocess.Popen([sys.executable, '-c', PARENT, str(bag)],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                  cwd=Path(__file__).parent)
        try:
            assert parent.stdout.readline().strip() == 'writing', parent.stderr.read()
            time.sleep(0.1 + 0.4 * random.random())
            parent.send_signal(signal.SIGINT)
            out, err = parent.communicate(timeout=60)
        finally:
            if parent.poll() is None:
                parent.kill()
                parent.communicate()
        assert parent.returncode == 0 and 'Traceback' not in err, err[-3000:]
        result = json.loads(out.strip().splitlines()[-1])
        written = result['written']
        # the write the signal cut may or may not be in the bag; none before it is missing
        assert result['counts']['/clock'] in (written, written + 1), (result, err[-2000:])
        stamps = [wire_stamp(data) for data in read_raw(bag)['/clock']]
        assert stamps == list(range(len(stamps))) and len(stamps) == result['counts']['/clock']


def wire_stamp(data: bytes) -> int:
    from apcs_common import wire
    return wire.time_ns(wire.decoder('rosgraph_msgs/msg/Clock')(data).clock)


# A parent whose writer child is stopped (SIGSTOP: as a child stuck on a full or stalled disk)
# hands over messages until the pipe is full, then Ctrl-C: it must end, naming the child.
STALLED = r'''
import os, signal, sys
from apcs_bags import writer_process
from apcs_bags.errors import BagError
from apcs_bags.writer_process import BagWriterProcess
writer_process.STALLED_S = 1.0
writer = BagWriterProcess(sys.argv[1], 'mcap', {'/clock': 'rosgraph_msgs/msg/Clock'})
os.kill(writer._child.pid, signal.SIGSTOP)
print(writer._child.pid, flush=True)
try:
    try:
        while True:
            writer.write('/clock', 0, b'\x00' * 4096)
            writer.flush()
    finally:
        writer.close()
except KeyboardInterrupt as exc:
    print('interrupted:', exc.__context__, flush=True)
except BagError as exc:
    print('error:', exc, flush=True)
'''


def stalled(script: str, tmp_path: Path, interrupt: bool) -> tuple[int, int, str, str]:
    """Run ``script`` (it stops its writer child and prints the child's pid), SIGINT it once
    the pipe has filled if ``interrupt``; (status, child pid, stdout, stderr)."""
    parent = subprocess.Popen([sys.executable, '-c', script, str(tmp_path / 'bag')],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              cwd=Path(__file__).parent)
    child = None
    try:
        child = int(parent.stdout.readline())
        if interrupt:
            time.sleep(1.0)                              # the pipe fills, the parent waits
            assert parent.poll() is None
            parent.send_signal(signal.SIGINT)
        parent.wait(timeout=30)                          # STALLED_S or CLOSE_S = 1 s
    finally:
        if parent.poll() is None:
            parent.kill()
        if child is not None:                            # it holds the parent's stderr
            os.kill(child, signal.SIGKILL)
        out, err = parent.communicate()
    return parent.returncode, child, out, err


def test_ctrl_c_ends_a_hand_over_to_a_stalled_writer_child_naming_it(tmp_path):
    # before, the parent retried its blocked pipe write after each signal (PEP 475): Ctrl-C
    # and SIGTERM were ignored until SIGKILL
    status, child, out, err = stalled(STALLED, tmp_path, interrupt=True)
    assert status == 0 and 'Traceback' not in err, err[-3000:]
    line = out.strip().splitlines()[-1]
    assert re.search(r'the bag writer process \(pid %d\) took no data for 1\.\d s, and a '
                     r'stop came \(a full or stalled disk\?\): \d+ bytes not handed over' % child,
                     line), line


# A recorder stopped while idle closes its bag: the last messages fit in the pipe, so only the
# wait for the child to finish the bag can hang; it is bounded by CLOSE_S, no signal needed.
STALLED_CLOSE = r'''
import os, signal, sys
from apcs_bags import writer_process
from apcs_bags.errors import BagError
from apcs_bags.writer_process import BagWriterProcess
writer_process.CLOSE_S = 1.0
writer = BagWriterProcess(sys.argv[1], 'mcap', {'/clock': 'rosgraph_msgs/msg/Clock'})
os.kill(writer._child.pid, signal.SIGSTOP)
print(writer._child.pid, flush=True)
writer.write('/clock', 0, b'\x00' * 16)
try:
    writer.close()
except BagError as exc:
    print('error:', exc, flush=True)
'''


def test_closing_a_bag_whose_writer_child_is_stalled_gives_up_after_close_s(tmp_path):
    status, child, out, err = stalled(STALLED_CLOSE, tmp_path, interrupt=False)
    assert status == 0 and 'Traceback' not in err, err[-3000:]
    line = out.strip().splitlines()[-1]
    assert re.search(r'the bag writer process \(pid %d\) made no progress for 1\.\d s in closing '
                     r'the bag \(a full or stalled disk\?\)' % child, line), line
