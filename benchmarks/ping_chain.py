"""A bare rclpy ping chain: N nodes in a ring, each republishing what it receives.

    python benchmarks/ping_chain.py --hops 3 --seconds 5 [--compose] [--qos lockstep|volatile]

Node 0 sends a Vector3Stamped, every node forwards it to the next topic, node 0 counts the
returns: cycles per second of a chain with no computation, the floor that the lock-step
simulation is compared with (benchmarks/lockstep.py). One process per node unless --compose.
Every process uses the project's DDS environment (loopback only) and EventsExecutor.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time


def make_node(index: int, hops: int, qos_name: str):
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from apcs_common.ros.qos import LOCKSTEP_QOS
    qos = LOCKSTEP_QOS if qos_name == 'lockstep' else QoSProfile(
        depth=10, reliability=ReliabilityPolicy.RELIABLE)
    node = Node(f'ping{index}')
    pub = node.create_publisher(Vector3Stamped, f'ping/hop{(index + 1) % hops}', qos)
    node.cycles = 0

    def forward(msg):
        if index == 0:
            node.cycles += 1
        pub.publish(msg)
    node.create_subscription(Vector3Stamped, f'ping/hop{index}', forward, qos)
    node.kick = lambda: pub.publish(Vector3Stamped())
    node.ready = lambda: pub.get_subscription_count() > 0
    return node


def run(indices: list[int], hops: int, seconds: float, qos_name: str) -> None:
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment()
    import rclpy
    from rclpy.experimental import EventsExecutor
    rclpy.init()
    executor = EventsExecutor()
    nodes = [make_node(i, hops, qos_name) for i in indices]
    for node in nodes:
        executor.add_node(node)
    head = nodes[0] if indices[0] == 0 else None
    try:
        if head is None:
            while rclpy.ok():           # EventsExecutor.spin() delivered nothing here
                executor.spin_once(timeout_sec=0.1)
            return
        deadline = time.monotonic() + 20
        while not head.ready() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        time.sleep(1.0)                     # let every hop match
        head.kick()
        start = time.monotonic()
        while time.monotonic() - start < 0.5:
            executor.spin_once(timeout_sec=0.1)
        head.cycles = 0
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            executor.spin_once(timeout_sec=0.1)
        print(f'{head.cycles / (time.monotonic() - start):.1f}', flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        rclpy.try_shutdown()


def measure(hops: int, seconds: float, compose: bool, qos_name: str) -> float:
    """Cycles per second of a ``hops``-node ring (run from another script too)."""
    me = [sys.executable, os.path.abspath(__file__), '--hops', str(hops), '--seconds', str(seconds),
          '--qos', qos_name]
    return run_roles(me, [str(i) for i in range(hops)], compose)


def run_roles(command: list[str], roles: list[str], compose: bool) -> float:
    """Run ``command --role R`` for every role, each in its own process (the first one
    measures, the others serve until SIGINT), or once with ``--role all`` when ``compose``;
    return the number the measuring process prints last."""
    if compose:
        out = subprocess.run(command + ['--role', 'all'], capture_output=True, text=True,
                             timeout=120)
        return float(out.stdout.strip().splitlines()[-1])
    others = [subprocess.Popen(command + ['--role', role], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL) for role in roles[1:]]
    try:
        out = subprocess.run(command + ['--role', roles[0]], capture_output=True, text=True,
                             timeout=120)
        return float(out.stdout.strip().splitlines()[-1])
    finally:
        for process in others:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--hops', type=int, default=3)
    parser.add_argument('--seconds', type=float, default=5.0)
    parser.add_argument('--compose', action='store_true')
    parser.add_argument('--qos', choices=('lockstep', 'volatile'), default='lockstep')
    parser.add_argument('--role', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.role is not None:
        indices = list(range(args.hops)) if args.role == 'all' else [int(args.role)]
        run(indices, args.hops, args.seconds, args.qos)
        return 0
    from apcs_common.lease import lease
    held = lease()                     # a domain of its own on this host, for its life
    os.environ['ROS_DOMAIN_ID'] = str(held.domain_id)     # its role processes inherit it
    rate = measure(args.hops, args.seconds, args.compose, args.qos)
    print(f'{args.hops}-hop ring, {"one process" if args.compose else "one process per node"}, '
          f'{args.qos} QoS: {rate:,.0f} cycles/s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
