"""Lock-step benchmark: the closed ETS-VI loop on the three transports, side by side.

    python benchmarks/lockstep.py [--duration 30] [--chain-seconds 5] [--repeat 3]

Runs ros2_ws/config/systems/ets6.yaml (dynamics at 1 kHz, ADCS at 100 Hz, ACS at 10 Hz, all
four sensors, the scenario) on each transport and prints simulated seconds per wall second:
first the in-process engine (``apcs-launch --engine inprocess``: no rclpy, no DDS), without
and with recording, with where its time goes per cycle and its floor (the cores' own compute:
benchmarks/engine.py); then through apcs-launch with one process per node and with every node
composed in one process (the dynamics measures the speed from leaving t = 0 to the end). In the same run it measures a bare rclpy
ping chain of the same number of hops as one lock-step cycle (dynamics -> sensors ->
controller -> dynamics: 3), one process per node and composed, and prints the ratio of the
chain's cycle rate to the lock-step cycle rate (100 ADCS cycles per simulated second). It also
measures the contract floor (benchmarks/contract_floor.py): the loop's own messages, the same
processes or the same composition, with no computation; its cycle rate bounds what any
implementation of the contract gets from rclpy and Fast DDS on the machine.

Targets: in-process >= 300 x real time (>= 150 x recording every topic), composed >= 50 x;
one process per node as close to the contract floor as it gets (loop / floor printed).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import contract_floor  # noqa: E402
import engine  # noqa: E402
import ping_chain  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SYSTEM = REPO / 'ros2_ws/config/systems/ets6.yaml'
CYCLES_PER_SIM_SECOND = 100          # the ADCS period is 10 ms
SPEED = re.compile(r'simulated in ([0-9.]+) s wall, ([0-9.]+) x real time')


def lockstep_speed(duration: float, compose: bool) -> float:
    command = [str(Path(sys.executable).parent / 'apcs-launch'), str(SYSTEM), '--duration',
               str(duration)]             # apcs-launch leases a free domain id
    if compose:
        command.append('--compose')
    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
    match = SPEED.search(result.stdout)
    if result.returncode != 0 or match is None:
        raise RuntimeError(f'apcs-launch failed ({result.returncode}):\n{result.stdout[-3000:]}')
    return float(match.group(2))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration', type=float, default=30.0, help='simulated seconds')
    parser.add_argument('--chain-seconds', type=float, default=5.0)
    parser.add_argument('--repeat', type=int, default=3,
                        help='in-process runs per figure (best kept)')
    args = parser.parse_args()
    from apcs_common.lease import lease
    held = lease()                     # a domain of its own on this host, for its life
    os.environ['ROS_DOMAIN_ID'] = str(held.domain_id)
    print('\n'.join(engine.report(args.duration, args.repeat)))
    print()
    rows = []
    for compose in (False, True):
        speed = lockstep_speed(args.duration, compose)
        chain = ping_chain.measure(3, args.chain_seconds, compose, 'lockstep')
        floor = contract_floor.measure(args.chain_seconds, compose)
        cycles = speed * CYCLES_PER_SIM_SECOND
        rows.append(('composed, one process' if compose else 'one process per node',
                     speed, cycles, chain, chain / cycles, floor))
    print(f'ETS-VI closed loop, {args.duration:g} s simulated; bare chain: 3 hops, '
          f'{args.chain_seconds:g} s')
    print(f'{"layout":<24} {"x real time":>11} {"cycles/s":>9} {"bare chain/s":>12} '
          f'{"chain/lock-step":>15} {"floor/s":>8} {"floor x RT":>10} {"lock-step/floor":>15}')
    for layout, speed, cycles, chain, ratio, floor in rows:
        print(f'{layout:<24} {speed:>11.1f} {cycles:>9.0f} {chain:>12.0f} {ratio:>15.2f} '
              f'{floor:>8.0f} {floor / CYCLES_PER_SIM_SECOND:>10.1f} {cycles / floor:>15.2f}')
    print('targets: >= 50 x composed; one process per node: lock-step/floor as close to 1 as '
          'it gets')
    print('floor: the contract\'s messages with no computation (benchmarks/contract_floor.py)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
