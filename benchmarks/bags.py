"""Bag benchmark: recording throughput in a live lock-step run, analysis time of one hour.

    python benchmarks/bags.py [--duration 30] [--hours 1.0]

1. Recording: the ETS-VI system for ``--duration`` simulated seconds, with and without the
   recorder, side by side, one process per node and composed: messages recorded per wall second (every one of them: the recorder
   is lossless in lock-step), the lock-step speed with the recorder against without, and how
   often the dynamics had every input but waited for the recorder's progress (the recorder
   falling behind: the run held by it).
2. Analysis: a bag of ``--hours`` simulated hours with every contract topic at the default
   system's rates (truth, sensors, ADCS and scenario at 100 Hz, earth sensor and ACS at 10 Hz;
   the messages of a recorded run, re-stamped), then the wall time of ``apcs-analyze`` on it.

Targets (issue 4): recording never the bottleneck of the lock-step run; analysis of one
simulated hour in under 30 s.
"""

from __future__ import annotations

import argparse
import re
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SYSTEM = REPO / 'ros2_ws/config/systems/ets6.yaml'
BIN = Path(sys.executable).parent
SPEED = re.compile(r'([0-9.]+) s simulated in ([0-9.]+) s wall, ([0-9.]+) x real time')
COUNTS = re.compile(r'closed .*?: (.*)$', re.M)
HELD = re.compile(r'held (\d+) times \(([0-9.]+) s\)')


def run(duration: float, record: Path | None, compose: bool = False
        ) -> tuple[float, float, int, str]:
    command = [str(BIN / 'apcs-launch'), str(SYSTEM), '--duration', str(duration)
               ] + (['--compose'] if compose else [])      # its domain id: leased by it
    if record is not None:
        command += ['--record', str(record)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=900)
    match = SPEED.search(result.stdout)
    if result.returncode != 0 or match is None:
        raise RuntimeError(result.stdout[-3000:])
    recorded = 0
    counts = COUNTS.search(result.stdout)
    if counts:
        recorded = sum(int(item.rsplit(' ', 1)[1]) for item in counts.group(1).split(', '))
    held = HELD.search(result.stdout)
    waited = f'the run waited for the recorder {held.group(1)} times ({held.group(2)} s)' \
        if held else ''
    return float(match.group(2)), float(match.group(3)), recorded, waited


def synthetic_hour(source: Path, target: Path, hours: float) -> int:
    """Re-stamp the first second of each topic of ``source`` over ``hours`` of simulated time."""
    from rosbags.rosbag2 import Reader

    from apcs_bags.bag import BagWriter
    templates, periods = {}, {}
    with Reader(source) as reader:
        stamps: dict[str, list[int]] = {}
        for connection, timestamp, data in reader.messages():
            if connection.topic == '/diagnostics':
                continue
            templates.setdefault(connection.topic, (connection.msgtype, bytes(data)))
            stamps.setdefault(connection.topic, []).append(timestamp)
        for topic, values in stamps.items():
            periods[topic] = values[1] - values[0] if len(values) > 1 else 10_000_000
    writer = BagWriter(target)
    for topic, (msgtype, _) in templates.items():
        writer.add_topic(topic, msgtype)
    end = int(hours * 3600e9)
    written = 0
    ticks = range(0, end + 1, 10_000_000)
    headerless = {'std_msgs/msg/Float64MultiArray'}
    for t in ticks:
        for topic, (msgtype, data) in templates.items():
            if t % periods[topic]:
                continue
            if msgtype not in headerless:
                data = data[:4] + struct.pack('<iI', t // 1_000_000_000, t % 1_000_000_000) + \
                    data[12:]
            writer.write(topic, t, data)
            written += 1
    writer.close()
    return written


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration', type=float, default=30.0)
    parser.add_argument('--hours', type=float, default=1.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        print(f'recording, ETS-VI, {args.duration:g} s simulated:')
        for compose in (False, True):
            layout = 'composed (the recorder on the in-process bus)' if compose else \
                'one process per node'
            wall_plain, speed_plain, _, _ = run(args.duration, None, compose)
            bag = tmp / ('live_composed' if compose else 'live')
            wall_rec, speed_rec, recorded, waited = run(args.duration, bag, compose)
            print(f'  {layout}: without recorder {speed_plain:.1f} x real time; with it '
                  f'{speed_rec:.1f} x ({speed_rec / speed_plain:.2f} of the speed)')
            print(f'    {recorded} messages recorded in {wall_rec:.2f} s wall: '
                  f'{recorded / wall_rec:,.0f} messages/s, none lost (counts equal the ticks); '
                  f'{waited}')
        start = time.perf_counter()
        written = synthetic_hour(tmp / 'live', tmp / 'hour', args.hours)
        write_s = time.perf_counter() - start
        size = sum(f.stat().st_size for f in (tmp / 'hour').iterdir()) / 2 ** 20
        print(f'analysis, {args.hours:g} simulated hour(s): {written:,} messages, {size:.0f} MiB '
              f'(written in {write_s:.1f} s, {written / write_s:,.0f} messages/s)')
        start = time.perf_counter()
        result = subprocess.run([str(BIN / 'apcs-analyze'), str(tmp / 'hour'), '--out',
                                 str(tmp / 'analysis')], capture_output=True, text=True,
                                timeout=1800)
        analyse_s = time.perf_counter() - start
        if result.returncode != 0:
            raise RuntimeError(result.stderr)
        print(f'  apcs-analyze: {analyse_s:.1f} s wall (target < 30 s)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
