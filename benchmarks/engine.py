"""The in-process engine on the default ETS-VI system: speed, where the time goes, its floor.

    python benchmarks/engine.py [--duration 60] [--repeat 3]

Runs ros2_ws/config/systems/ets6.yaml (dynamics 1 ms, ADCS and sensors 100 Hz, ACS and earth
sensor 10 Hz, the scenario) with ``apcs_bringup.engine`` in this process, no rclpy, no DDS:

- speed without recording and recording every topic (the writer process), best of
  ``--repeat`` runs each, in simulated seconds per wall second;
- a profile of one run: the wall time per 10 ms cycle (one ADCS tick) spent inside each core's
  ``receive``/``poll`` (its own compute: decoding its inputs, its model, encoding its outputs),
  and the rest, which is the engine's (queue, routing, items). The sum of the cores' shares is
  the floor: what the cores cost for one cycle with no engine around them.

benchmarks/lockstep.py prints these beside the rclpy transports.
"""

from __future__ import annotations

import argparse
import functools
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SYSTEM = REPO / 'ros2_ws/config/systems/ets6.yaml'
CYCLES_PER_SIM_SECOND = 100          # the ADCS period is 10 ms


def _engine(duration: float, record: Path | None = None):
    from apcs_bringup.engine import Engine
    from apcs_bringup.check import derive_input_periods
    from apcs_bringup.system import load_system
    system = load_system(SYSTEM)
    extra = derive_input_periods(system, {'dynamics': {'end_time': float(duration)}})
    return Engine(system, extra, record=record, log=None)


def measure(duration: float, record: bool = False, repeat: int = 1) -> float:
    """Best simulated seconds per wall second over ``repeat`` runs (engine built outside the
    timing; recording: the bag's writer process started and closed inside it)."""
    best = 0.0
    for _ in range(repeat):
        folder = Path(tempfile.mkdtemp(prefix='apcs-bench-')) if record else None
        try:
            engine = _engine(duration, folder / 'bag' if folder else None)
            start = time.perf_counter()
            result = engine.run()
            wall = time.perf_counter() - start
            if result.exit_code != 0:
                raise RuntimeError(f'the run did not finish: {result.status}')
            best = max(best, duration / wall)
        finally:
            if folder is not None:
                shutil.rmtree(folder, ignore_errors=True)
    return best


def profile(duration: float) -> tuple[dict[str, float], float]:
    """(microseconds per cycle inside each core, total microseconds per cycle)."""
    engine = _engine(duration)
    spent = {name: 0.0 for name in engine.cores}
    clock = time.perf_counter

    def timed(name, method):
        @functools.wraps(method)
        def call(*args):
            start = clock()
            try:
                return method(*args)
            finally:
                spent[name] += clock() - start
        return call
    for name, core in engine.cores.items():
        core.receive = timed(name, core.receive)
        core.poll = timed(name, core.poll)
        core.start = timed(name, core.start)
    start = clock()
    engine.run()
    total = clock() - start
    cycles = duration * CYCLES_PER_SIM_SECOND
    return {name: 1e6 * t / cycles for name, t in spent.items()}, 1e6 * total / cycles


def report(duration: float, repeat: int) -> list[str]:
    plain = measure(duration, False, repeat)
    recorded = measure(duration, True, repeat)
    shares, total = profile(duration)
    floor = sum(shares.values())
    lines = [f'in-process engine, ETS-VI, {duration:g} s simulated, best of {repeat}:',
             f'  no recording          {plain:7.1f} x real time  (target >= 300)',
             f'  recording every topic {recorded:7.1f} x real time  (target >= 150)',
             f'  per 10 ms cycle (profiled run, {total:.1f} us):']
    for name, us in sorted(shares.items(), key=lambda item: -item[1]):
        lines.append(f'    {name:<12} {us:7.1f} us  {100 * us / total:5.1f} %')
    lines.append(f'    {"engine":<12} {total - floor:7.1f} us  {100 * (total - floor) / total:5.1f} %'
                 '  (queue, routing, items)')
    lines.append(f'  floor (the cores alone): {floor:.1f} us per cycle = '
                 f'{1e6 / floor / CYCLES_PER_SIM_SECOND:.0f} x real time; engine / floor '
                 f'{plain * floor * CYCLES_PER_SIM_SECOND / 1e6:.2f}')
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration', type=float, default=60.0, help='simulated seconds')
    parser.add_argument('--repeat', type=int, default=3, help='runs per figure (best kept)')
    args = parser.parse_args()
    print('\n'.join(report(args.duration, args.repeat)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
