"""The floor of the lock-step contract in rclpy: the ETS-VI loop's messages with no computation.

    python benchmarks/contract_floor.py [--seconds 5] [--compose]

Five nodes stand for dynamics, sensors, adcs, acs and scenario. Each publishes and takes what
its real counterpart does on every 10 ms cycle of ets6.yaml, with the lock-step QoS, as CDR
bytes (apcs_common.ros.wire, as the apcs nodes do) and use_sim_time (a /clock time source in
each node but the dynamics, as in apcs), and computes nothing:

- dynamics: publishes truth/beam, truth/apm, /clock, truth/rate, truth/attitude, truth/modes
  stamped t, then waits for adcs/torque and disturbance/torque stamped t (and acs/torque every
  tenth cycle) before the next cycle; it counts cycles;
- sensors: on truth/beam, truth/apm, truth/rate publishes sensors/rf, sensors/apm, sensors/gyro;
  on every tenth truth/attitude, sensors/attitude;
- adcs: once sensors/rf, sensors/apm and adcs/command stamped t are in, adcs/torque;
- scenario: on /clock, adcs/command and disturbance/torque;
- acs: every tenth cycle, once sensors/attitude and sensors/gyro are in, acs/torque.

Its cycle rate is what any implementation of the contract's message pattern gets from rclpy and
Fast DDS on this machine: one process per node, or composed on apcs's in-process bus
(``--compose``). benchmarks/lockstep.py prints the lock-step loop beside it.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ping_chain  # noqa: E402  (its process runner)

ROLES = ('dynamics', 'sensors', 'adcs', 'acs', 'scenario')
NS = 1_000_000_000
PERIOD = 10_000_000                 # one cycle: 10 ms simulated
ACS_EVERY = 10                      # the ACS and the earth sensor at 10 Hz
MODE_LAYOUT = tuple((f'mode{k}', 1, 1) for k in range(12))   # a tuple, as the dynamics has


def make_node(role: str, done: list):
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Float64MultiArray

    from apcs_common import wire
    from apcs_common.ros.local_bus import BusNode
    from apcs_common.ros.qos import LOCKSTEP_QOS

    # use_sim_time as in apcs: a /clock time source in every node but the dynamics, which
    # sets its own clock (apcs_dynamics.ros.node)
    node = BusNode(f'floor_{role}', namespace='/floor',
                   parameter_overrides=[Parameter('use_sim_time', value=role != 'dynamics')])
    pub = lambda kind, topic: node.create_publisher(kind, topic, LOCKSTEP_QOS)  # noqa: E731
    read = lambda kind, topic, callback: node.create_reader(  # noqa: E731
        kind, topic, callback, LOCKSTEP_QOS)
    stamp = lambda msg: msg.header.stamp.sec * NS + msg.header.stamp.nanosec  # noqa: E731
    axes = ('apm_az', 'apm_el')
    node.cycles = 0

    if role == 'dynamics':
        truth = [(pub(Vector3Stamped, 'truth/beam'), lambda t: wire.vector3_stamped(
                     t, 'beam', (0.0, 0.0, 0.0))),
                 (pub(JointState, 'truth/apm'), lambda t: wire.joint_state(
                     t, axes, (0.0, 0.0), (0.0, 0.0), frame_id='apm')),
                 (pub(Clock, '/clock'), wire.clock),
                 (pub(Vector3Stamped, 'truth/rate'), lambda t: wire.vector3_stamped(
                     t, 'body', (0.0, 0.0, 0.0))),
                 (pub(QuaternionStamped, 'truth/attitude'), lambda t: wire.quaternion_stamped(
                     t, 'reference', (0.0, 0.0, 0.0, 1.0))),
                 (pub(Float64MultiArray, 'truth/modes'), lambda t: wire.float64_multi_array(
                     MODE_LAYOUT, [0.0] * 12))]
        state = {'t': 0, 'got': {}}

        def publish(t):
            for publisher, encode in truth:
                publisher.publish(encode(t))

        def on_command(topic, msg):
            t = stamp(msg)
            state['got'].setdefault(t, set()).add(topic)
            need = {'adcs', 'disturbance'} | ({'acs'} if (t // PERIOD) % ACS_EVERY == 0 else set())
            if t == state['t'] and need <= state['got'][t]:
                del state['got'][t]
                state['t'] = t + PERIOD
                node.cycles += 1
                publish(state['t'])
        read(JointState, 'adcs/torque', lambda m: on_command('adcs', m))
        read(Vector3Stamped, 'disturbance/torque', lambda m: on_command('disturbance', m))
        read(Vector3Stamped, 'acs/torque', lambda m: on_command('acs', m))
        node.start = lambda: publish(0)
        node.ready = lambda: all(p.get_subscription_count() > 0 for p, _ in truth[:5])
    elif role == 'sensors':
        rf, apm = pub(Vector3Stamped, 'sensors/rf'), pub(JointState, 'sensors/apm')
        gyro, earth = pub(Imu, 'sensors/gyro'), pub(Vector3Stamped, 'sensors/attitude')
        absent = (-1.0,) + (0.0,) * 8
        read(Vector3Stamped, 'truth/beam', lambda m: rf.publish(
            wire.vector3_stamped(stamp(m), 'beam', (m.vector.x, m.vector.y, 0.0))))
        read(JointState, 'truth/apm', lambda m: apm.publish(
            wire.joint_state(stamp(m), axes, m.position, frame_id='apm')))
        read(Vector3Stamped, 'truth/rate', lambda m: gyro.publish(wire.imu(
            stamp(m), 'body', (0.0, 0.0, 0.0, 1.0), absent, m.vector, (0.0,) * 9,
            (0.0, 0.0, 0.0), absent)))

        def on_attitude(m):
            t = stamp(m)
            if (t // PERIOD) % ACS_EVERY == 0:
                earth.publish(wire.vector3_stamped(t, 'body', (0.0, 0.0, 0.0)))
        read(QuaternionStamped, 'truth/attitude', on_attitude)
    elif role in ('adcs', 'acs'):
        inputs = (('sensors/rf', Vector3Stamped), ('sensors/apm', JointState),
                  ('adcs/command', Vector3Stamped)) if role == 'adcs' else \
            (('sensors/attitude', Vector3Stamped), ('sensors/gyro', Imu))
        out = pub(JointState, 'adcs/torque') if role == 'adcs' else \
            pub(Vector3Stamped, 'acs/torque')
        pending: dict[int, int] = {}

        def on_input(msg):
            t = stamp(msg)
            if role == 'acs' and (t // PERIOD) % ACS_EVERY:
                return
            pending[t] = pending.get(t, 0) + 1
            if pending[t] == len(inputs):
                del pending[t]
                out.publish(wire.joint_state(t, axes, effort=(0.0, 0.0), frame_id='apm')
                            if role == 'adcs' else wire.vector3_stamped(t, 'body',
                                                                        (0.0, 0.0, 0.0)))
        for topic, kind in inputs:
            read(kind, topic, on_input)
    else:
        command = pub(Vector3Stamped, 'adcs/command')
        disturbance = pub(Vector3Stamped, 'disturbance/torque')

        def on_clock(msg):
            t = msg.clock.sec * NS + msg.clock.nanosec
            command.publish(wire.vector3_stamped(t, 'beam', (0.0, 0.0, 0.0)))
            disturbance.publish(wire.vector3_stamped(t, 'body', (0.0, 0.0, 0.0)))
        read(Clock, '/clock', on_clock)
    return node


def run(roles: list[str], seconds: float, compose: bool) -> None:
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment()
    import rclpy
    from rclpy.experimental import EventsExecutor

    from apcs_common.ros import local_bus
    bus = local_bus.install('matched') if compose else None
    rclpy.init()
    executor = EventsExecutor()
    done: list = []
    nodes = {role: make_node(role, done) for role in roles}
    for node in nodes.values():
        executor.add_node(node)

    def spin(timeout: float) -> None:
        if bus is not None and bus.pending():
            bus.dispatch()
            executor.spin_once(timeout_sec=0.0)
        else:
            executor.spin_once(timeout_sec=timeout)
    head = nodes.get('dynamics')
    try:
        if bus is not None:
            bus.start()
        if head is None:
            while rclpy.ok():
                spin(0.1)
            return
        deadline = time.monotonic() + 20
        while not head.ready() and time.monotonic() < deadline:
            spin(0.05)
        time.sleep(1.0 if bus is None else 0.0)           # let every reader match
        head.start()
        start = time.monotonic()
        while time.monotonic() - start < 0.5:
            spin(0.1)
        count, start = head.cycles, time.monotonic()
        while time.monotonic() - start < seconds:
            spin(0.1)
        print(f'{(head.cycles - count) / (time.monotonic() - start):.1f}', flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        rclpy.try_shutdown()


def measure(seconds: float, compose: bool) -> float:
    """Cycles per second of the contract's message pattern (run from another script too)."""
    me = [sys.executable, os.path.abspath(__file__), '--seconds', str(seconds)]
    return ping_chain.run_roles(me, list(ROLES), compose)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--seconds', type=float, default=5.0)
    parser.add_argument('--compose', action='store_true')
    parser.add_argument('--role', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.role is not None:
        roles = list(ROLES) if args.role == 'all' else [args.role]
        run(roles, args.seconds, args.role == 'all')
        return 0
    from apcs_common.lease import lease
    held = lease()                     # a domain of its own on this host, for its life
    os.environ['ROS_DOMAIN_ID'] = str(held.domain_id)     # its role processes inherit it
    rate = measure(args.seconds, args.compose)
    print(f'contract floor, {"composed on the bus" if args.compose else "one process per node"}:'
          f' {rate:,.0f} cycles/s = {rate * PERIOD / NS:.1f} x real time')
    return 0


if __name__ == '__main__':
    sys.exit(main())
