"""The acs node over real topics: lock-step ticks, stamps, values, diagnostics, bad parameters.

``apcs-acs`` runs as a subprocess on a private ROS domain; this test publishes the sensor
topics with the lock-step QoS and reads ``acs/torque`` and ``/diagnostics``. The expected
torques come from the pure controller fed the same measurements.
"""

from __future__ import annotations

import math
import os
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from apcs_common.environment import ensure_dds_environment, is_xmlparser_error
from launching import domain_id as leased_domain_id
from launching import executable

REPO = Path(__file__).resolve().parents[1]
EXECUTABLE = executable('apcs-acs')
PARAMS_FILE = REPO / 'src/apcs_acs/config/acs.yaml'
NAMESPACE = '/apcs_test'
PERIOD_NS = 100_000_000
TICKS = 12
TIMEOUT_S = 10.0


DOMAIN_ID = leased_domain_id()        # leased for this test process


def domain_id() -> int:
    return DOMAIN_ID


def child_environment() -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id())
    ensure_dds_environment(env)
    return env


def start_node(*ros_args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [str(EXECUTABLE), '--ros-args', '-r', f'__ns:={NAMESPACE}', '-p', 'use_sim_time:=true',
         *ros_args], env=child_environment(), cwd=REPO, text=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def stop(process: subprocess.Popen) -> tuple[str, str]:
    if process.poll() is None:
        process.terminate()
        try:
            return process.communicate(timeout=5)
        except subprocess.TimeoutExpired:
            process.kill()
    return process.communicate(timeout=5)


def measurements(n: int):
    """Deterministic sensor values for tick n: (attitude [rad], rate [rad/s])."""
    if n == 7:                                   # a dropout: NaN on every axis
        return [math.nan] * 3, [math.nan] * 3
    if n in (9, 10):                             # a large error and rate: saturates
        return [1.0, -1.0, 1.0], [1.0, -1.0, 1.0]
    return ([1e-3 * math.sin(0.3 * n + k) for k in range(3)],
            [1e-5 * math.cos(0.2 * n + k) for k in range(3)])


@pytest.fixture()
def ros():
    """A test node on the private domain, in its own rclpy context."""
    ensure_dds_environment()
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id())
    node = rclpy.create_node('acs_node_test', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)


def spin_until(executor, condition, timeout=TIMEOUT_S) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        executor.spin_once(timeout_sec=0.05)
    return condition()


def test_the_node_answers_each_tick_once_with_the_pure_controller_torque(ros):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    from sensor_msgs.msg import Imu

    from apcs_acs.controller import AttitudeController
    from apcs_acs.params import load_params_file
    from apcs_common.ros.convert import time_msg, vector3_stamped
    from apcs_common.wire import stamp_ns
    from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS

    node, executor = ros
    torques, diagnostics = [], []
    node.create_subscription(Vector3Stamped, f'{NAMESPACE}/acs/torque', torques.append,
                             LOCKSTEP_QOS)
    node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append,
                             DIAGNOSTICS_QOS)
    attitude_pub = node.create_publisher(Vector3Stamped, f'{NAMESPACE}/sensors/attitude',
                                         LOCKSTEP_QOS)
    gyro_pub = node.create_publisher(Imu, f'{NAMESPACE}/sensors/gyro', LOCKSTEP_QOS)

    def publish_attitude(t_ns, values):
        attitude_pub.publish(vector3_stamped(t_ns, 'body', values))

    def publish_gyro(t_ns, values):
        msg = Imu()
        msg.header.stamp = time_msg(t_ns)
        msg.header.frame_id = 'body'
        msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = values
        msg.orientation_covariance[0] = -1.0
        gyro_pub.publish(msg)

    process = start_node('--params-file', str(PARAMS_FILE))
    try:
        assert spin_until(executor, lambda: attitude_pub.get_subscription_count() > 0
                          and gyro_pub.get_subscription_count() > 0
                          and node.count_publishers(f'{NAMESPACE}/acs/torque') > 0), \
            'the acs node did not come up'
        for n in range(TICKS):
            attitude, rate = measurements(n)
            t_ns = n * PERIOD_NS
            if n % 2:                           # either order of arrival
                publish_gyro(t_ns, rate)
                publish_attitude(t_ns, attitude)
            else:
                publish_attitude(t_ns, attitude)
                publish_gyro(t_ns, rate)
            publish_attitude(t_ns + PERIOD_NS // 2, [9.0] * 3)    # off the grid: not a tick
            if n == 5:
                # a stamp older than the last answered tick (a late joiner's history): ignored
                assert spin_until(executor, lambda: len(torques) >= 6)
                publish_attitude(2 * PERIOD_NS, [9.0] * 3)
                publish_gyro(2 * PERIOD_NS, [9.0] * 3)
        assert spin_until(executor, lambda: len(torques) >= TICKS), \
            f'{len(torques)} of {TICKS} torques received'

        # the next tick is not answered before both of its inputs have arrived
        t_last = TICKS * PERIOD_NS
        attitude, rate = measurements(TICKS)
        publish_attitude(t_last, attitude)
        spin_until(executor, lambda: len(torques) > TICKS, timeout=1.0)
        assert len(torques) == TICKS
        publish_gyro(t_last, rate)
        assert spin_until(executor, lambda: len(torques) > TICKS)
        spin_until(executor, lambda: False, timeout=0.3)          # nothing more comes
        assert process.poll() is None, stop(process)
    finally:
        out, err = stop(process)
    assert not any(is_xmlparser_error(line) for line in (out + err).splitlines()), out + err

    assert [stamp_ns(m.header) for m in torques] == [n * PERIOD_NS for n in range(TICKS + 1)]
    assert {m.header.frame_id for m in torques} == {'body'}
    acs = AttitudeController(load_params_file(PARAMS_FILE))
    for n, msg in enumerate(torques):
        expected = acs.step(*measurements(n))
        got = np.array([msg.vector.x, msg.vector.y, msg.vector.z])
        np.testing.assert_array_equal(got, expected, err_msg=f'tick {n}')
    held = np.array([torques[7].vector.x, torques[7].vector.y, torques[7].vector.z])
    np.testing.assert_array_equal(held, [torques[6].vector.x, torques[6].vector.y,
                                         torques[6].vector.z])

    statuses = [s for msg in diagnostics for s in msg.status if s.hardware_id == 'acs']
    messages = [s.message for s in statuses]
    assert any('measurements missing on x, y, z' in m for m in messages), messages
    assert any('torque saturated on' in m for m in messages), messages
    assert any(m.startswith('nominal') for m in messages), messages
    assert {s.level for s in statuses} <= {b'\x00', b'\x01'}


def test_a_bad_parameter_stops_the_node_with_status_2_naming_it():
    process = start_node('-p', 'kp:=[1.0, -1.0, 1.0]')
    try:
        out, err = process.communicate(timeout=TIMEOUT_S)
    finally:
        stop(process)
    assert process.returncode == 2, out + err
    assert 'kp.y = -1.0 N m/rad; expected >= 0' in err
