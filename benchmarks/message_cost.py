"""CPU per message of one Vector3Stamped stream between two processes: rclpy messages against
CDR bytes (apcs_common.ros.wire), side by side.

    python benchmarks/message_cost.py [--count 20000]

A publisher process sends ``--count`` messages with the lock-step QoS (in bursts of 200, 10 ms
apart, so that the reader keeps up) to a reader process on an EventsExecutor, first as rclpy
messages built per message and taken typed, then as wire bytes published with
``publish(bytes)`` and taken ``raw`` into a wire view. Each process prints its CPU time (user +
system, all threads) per message; the sum is the cost of one delivery.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time

BURST, PAUSE_S = 200, 0.01


def cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def reader(mode: str, count: int) -> None:
    import rclpy
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.experimental import EventsExecutor

    from apcs_common import wire
    from apcs_common.ros.qos import LOCKSTEP_QOS
    rclpy.init()
    node = rclpy.create_node('cost_reader')
    got = {'n': 0, 'start': None}
    decode = wire.decoder(Vector3Stamped)

    def on_message(msg) -> None:
        if got['start'] is None:
            got['start'] = cpu_s()
        view = decode(msg) if mode == 'wire' else msg
        got['n'] += 1
        got['last'] = view.vector.x
    node.create_subscription(Vector3Stamped, 'cost', on_message, LOCKSTEP_QOS,
                             raw=mode == 'wire')
    executor = EventsExecutor()
    executor.add_node(node)
    quiet_since = time.monotonic()
    seen = 0
    while time.monotonic() - quiet_since < 2.0 and got['n'] < count:
        executor.spin_once(timeout_sec=0.2)
        if got['n'] != seen:
            seen, quiet_since = got['n'], time.monotonic()
    spent = cpu_s() - (got['start'] or cpu_s())
    print(f'{got["n"]} {spent / max(got["n"], 1) * 1e6:.1f}', flush=True)
    rclpy.try_shutdown()


def writer(mode: str, count: int) -> None:
    import rclpy
    from geometry_msgs.msg import Vector3Stamped

    from apcs_common import wire
    from apcs_common.ros.convert import vector3_stamped
    from apcs_common.ros.qos import LOCKSTEP_QOS
    rclpy.init()
    node = rclpy.create_node('cost_writer')
    pub = node.create_publisher(Vector3Stamped, 'cost', LOCKSTEP_QOS)
    deadline = time.monotonic() + 20
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    encode = wire.vector3_stamped if mode == 'wire' else vector3_stamped
    start = cpu_s()
    for k in range(count):
        pub.publish(encode(k * 10_000_000, 'body', (1.0, 2.0, 3.0)))
        if k % BURST == BURST - 1:
            time.sleep(PAUSE_S)
    print(f'{(cpu_s() - start) / count * 1e6:.1f}', flush=True)
    time.sleep(1.0)
    rclpy.try_shutdown()


def measure(mode: str, count: int) -> tuple[float, float, int]:
    """(writer, reader) CPU per message [us] and the messages the reader got."""
    me = [sys.executable, os.path.abspath(__file__), '--count', str(count), '--mode', mode]
    read = subprocess.Popen(me + ['--role', 'reader'], stdout=subprocess.PIPE, text=True)
    time.sleep(0.3)
    written = subprocess.run(me + ['--role', 'writer'], capture_output=True, text=True,
                             timeout=300, check=True).stdout.split()[-1]
    out, _ = read.communicate(timeout=60)
    got, per_message = out.split()[-2:]
    return float(written), float(per_message), int(got)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--count', type=int, default=20000)
    parser.add_argument('--mode', choices=('message', 'wire'), help=argparse.SUPPRESS)
    parser.add_argument('--role', choices=('reader', 'writer'), help=argparse.SUPPRESS)
    args = parser.parse_args()
    from apcs_common.environment import ensure_dds_environment
    if args.role is None:              # its role processes inherit the domain it leased
        from apcs_common.lease import lease
        held = lease()                 # a domain of its own on this host, for its life
        os.environ['ROS_DOMAIN_ID'] = str(held.domain_id)
    ensure_dds_environment()
    if args.role == 'reader':
        reader(args.mode, args.count)
        return 0
    if args.role == 'writer':
        writer(args.mode, args.count)
        return 0
    rows = [(mode, *measure(mode, args.count)) for mode in ('message', 'wire')]
    print(f'Vector3Stamped, {args.count} messages, lock-step QoS, two processes')
    print(f'{"form":<8} {"writer us/msg":>13} {"reader us/msg":>13} {"sum":>6} {"received":>9}')
    for mode, written, read, got in rows:
        print(f'{mode:<8} {written:>13.1f} {read:>13.1f} {written + read:>6.1f} {got:>9}')
    print(f'wire / message: {(rows[1][1] + rows[1][2]) / (rows[0][1] + rows[0][2]):.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
