"""The ``apcs-sensors`` node over real topics, run as a subprocess on a private ROS domain.

The test plays the dynamics of docs/LOCKSTEP.md: it publishes the truth of one tick (10 ms
grid; the RF truth also half-way between ticks), waits until every sensor due at that tick has
answered, then goes on. Zero-noise sensors are checked against analytic expectations; the gyro,
with noise, against the pure model fed the same truth (bit for bit: the seed makes the run
reproducible through ROS). Every wait has a timeout and the subprocess is killed in a finally.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from apcs_common.environment import ensure_dds_environment, is_xmlparser_error

ensure_dds_environment()  # before rclpy loads the RMW, also when this file runs alone

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

from apcs_common.ros.convert import joint_state, time_msg, vector3_stamped  # noqa: E402
from apcs_common.wire import stamp_ns  # noqa: E402
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS  # noqa: E402
from apcs_sensors.kinds import DEG, KINDS  # noqa: E402
from apcs_sensors.model import SensorModel  # noqa: E402
from apcs_sensors.params import params_from_values  # noqa: E402
from launching import NodeProcess, domain_id  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DOMAIN_ID = domain_id()              # leased for this test process
MS = 1_000_000
N_TICKS = 50                      # ticks 0 .. 0.5 s on the 10 ms grid
START_TIMEOUT_S = 20.0            # process start and discovery
TICK_TIMEOUT_S = 5.0              # answer to one tick
PERIOD_MS = {'earth': 100, 'gyro': 10, 'rf': 10, 'apm': 10}
OUTPUT_TOPIC = {'earth': 'sensors/attitude', 'gyro': 'sensors/gyro', 'rf': 'sensors/rf',
                'apm': 'sensors/apm'}
OUTPUT_TYPE = {'earth': Vector3Stamped, 'gyro': Imu, 'rf': Vector3Stamped, 'apm': JointState}

EARTH_BIAS = [1e-3, -2e-3, 0.0]
GYRO = {'noise': [1e-5, 2e-5, 3e-5], 'seed': 9, 'scale_factor': [0.01, 0.0, -0.01]}
RF_LATENCY_S = 0.005
RF_DROPOUT_S = (0.2, 0.25)
APM_STUCK_S = 0.3
PARAMETERS = [
    'use_sim_time:=true',
    'earth.noise:=[0.0, 0.0, 0.0]', 'earth.quantization:=[0.0, 0.0, 0.0]',
    f'earth.bias:={EARTH_BIAS}',
    f'gyro.noise:={GYRO["noise"]}', f'gyro.seed:={GYRO["seed"]}',
    f'gyro.scale_factor:={GYRO["scale_factor"]}',
    'rf.noise:=[0.0, 0.0]', 'rf.quantization:=[0.0, 0.0]', f'rf.latency:={RF_LATENCY_S}',
    f'rf.dropout:={list(RF_DROPOUT_S)}',
    f'apm.stuck_at:={APM_STUCK_S}',
]


# --- truth, analytic ----------------------------------------------------------------------------

def euler_truth(t: float) -> np.ndarray:
    """[roll, pitch, yaw] [rad] of the body: ramps."""
    return np.array([0.01, -0.02, 0.03]) * t


def rate_truth(t: float) -> np.ndarray:
    return np.array([1e-4, -2e-4, 3e-4]) + np.array([1e-3, 0.0, -1e-3]) * t


def beam_truth(t: float) -> np.ndarray:
    """x crosses the RF sensor's 0.1 deg range at t = 0.436 s."""
    return np.array([4e-3 * t, -1e-3 + 1e-3 * t])


def apm_truth(t: float) -> np.ndarray:
    """[apm_az, apm_el] [rad]."""
    return np.array([0.01 * t, -0.02 * t])


def truth_messages(t_ns: int) -> dict[str, object]:
    t = t_ns / 1e9
    roll, pitch, yaw = euler_truth(t)
    attitude = QuaternionStamped()
    attitude.header.stamp = time_msg(t_ns)
    attitude.header.frame_id = 'reference'
    q = attitude.quaternion
    q.x, q.y, q.z, q.w = Rotation.from_euler('ZYX', [yaw, pitch, roll]).as_quat()
    return {
        'earth': attitude,
        'gyro': vector3_stamped(t_ns, 'body', rate_truth(t)),
        'rf': vector3_stamped(t_ns, 'beam', [*beam_truth(t), 0.0]),
        # names in the other order, with rates: matched by name, position only
        'apm': joint_state(t_ns, ['apm_el', 'apm_az'], position=apm_truth(t)[::-1],
                           velocity=[-0.02, 0.01]),
    }


TRUTH_TOPIC = {'earth': 'truth/attitude', 'gyro': 'truth/rate', 'rf': 'truth/beam',
               'apm': 'truth/apm'}
TRUTH_TYPE = {'earth': QuaternionStamped, 'gyro': Vector3Stamped, 'rf': Vector3Stamped,
              'apm': JointState}


# --- processes and waiting ----------------------------------------------------------------------



class Ros:
    """The test's own rclpy context, node and executor on the private domain."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=DOMAIN_ID)
        self.node = rclpy.create_node('sensors_node_test', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def wait_for(self, condition: Callable[[], bool], timeout: float, what: str,
                 process: NodeProcess | None = None) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            if process is not None and process.process.poll() is not None:
                pytest.fail(f'apcs-sensors exited ({process.process.returncode}) while waiting '
                            f'for {what}\n{process.output()}')
            if time.monotonic() > deadline:
                log = process.output() if process else ''
                pytest.fail(f'timed out after {timeout} s waiting for {what}\n{log}')
            self.executor.spin_once(timeout_sec=0.005)

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.005)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture(scope='module')
def ros():
    ros = Ros()
    try:
        yield ros
    finally:
        ros.close()


class Run:
    """What the node published in the lock-step run."""

    def __init__(self):
        self.outputs: dict[str, list] = {name: [] for name in OUTPUT_TOPIC}
        self.diagnostics: list[tuple[int, DiagnosticStatus]] = []
        self.early: list[str] = []
        self.exit_status: int | None = None
        self.log = ''

    def stamps(self, name: str) -> list[int]:
        return [stamp_ns(msg.header) for msg in self.outputs[name]]


@pytest.fixture(scope='module')
def run(ros, tmp_path_factory) -> Run:
    namespace = '/apcs_test'
    result = Run()
    node = ros.node
    publishers = {name: node.create_publisher(TRUTH_TYPE[name], f'{namespace}/{topic}',
                                              LOCKSTEP_QOS) for name, topic in TRUTH_TOPIC.items()}
    subscriptions = [node.create_subscription(
        OUTPUT_TYPE[name], f'{namespace}/{topic}',
        lambda msg, name=name: result.outputs[name].append(msg), LOCKSTEP_QOS)
        for name, topic in OUTPUT_TOPIC.items()]
    subscriptions.append(node.create_subscription(
        DiagnosticArray, '/diagnostics', lambda msg: result.diagnostics.extend(
            (stamp_ns(msg.header), status) for status in msg.status), DIAGNOSTICS_QOS))
    process = NodeProcess('apcs-sensors', namespace, PARAMETERS,
                          tmp_path_factory.mktemp('sensors') / 'node.log', DOMAIN_ID)
    try:
        ros.wait_for(lambda: all(p.get_subscription_count() >= 1 for p in publishers.values())
                     and all(node.count_publishers(f'{namespace}/{t}') >= 1
                             for t in OUTPUT_TOPIC.values())
                     and node.count_publishers('/diagnostics') >= 1,
                     START_TIMEOUT_S, 'the node\'s topics to match', process)
        for k in range(N_TICKS + 1):
            t_ns = k * 10 * MS
            for name in OUTPUT_TOPIC:
                if any(s >= t_ns for s in result.stamps(name)):
                    result.early.append(f'{name} published >= {t_ns} ns before its truth')
            if k > 0:  # between ticks: only the RF sensor's latency uses it
                publishers['rf'].publish(truth_messages(t_ns - 5 * MS)['rf'])
            for name, msg in truth_messages(t_ns).items():
                publishers[name].publish(msg)
            due = [name for name in OUTPUT_TOPIC if t_ns % (PERIOD_MS[name] * MS) == 0]
            ros.wait_for(lambda: all(result.stamps(n) and result.stamps(n)[-1] >= t_ns
                                     for n in due), TICK_TIMEOUT_S,
                         f'the answers of {due} to tick {t_ns} ns', process)
        ros.spin_for(0.3)  # anything extra would arrive now
        result.exit_status = process.stop()
    finally:
        process.stop()
        result.log = process.output()
        for entity in [*publishers.values()]:
            node.destroy_publisher(entity)
        for entity in subscriptions:
            node.destroy_subscription(entity)
    return result


def ticks_s(name: str) -> np.ndarray:
    return np.arange(0, N_TICKS * 10 + 1, PERIOD_MS[name]) / 1e3


# --- tests --------------------------------------------------------------------------------------

def test_each_sensor_answers_every_tick_of_its_period_once_stamped_with_the_tick(run):
    for name in OUTPUT_TOPIC:
        expected = list(range(0, N_TICKS * 10 * MS + 1, PERIOD_MS[name] * MS))
        assert run.stamps(name) == expected, name
    assert len(run.stamps('earth')) == 6 and len(run.stamps('gyro')) == 51


def test_no_measurement_is_published_before_the_truth_of_its_tick(run):
    assert run.early == []


def test_the_node_logs_no_dds_profile_error_and_exits_cleanly_on_sigint(run):
    assert not [line for line in run.log.splitlines() if is_xmlparser_error(line)], run.log
    assert run.exit_status == 0, run.log


def test_the_earth_sensor_publishes_the_delayed_biased_3_2_1_angles_in_the_body_frame(run):
    latency = KINDS['earth'].defaults.latency  # 0.1 s, the default
    t = ticks_s('earth')
    expected = np.array([euler_truth(max(ti - latency, 0.0)) for ti in t]) + EARTH_BIAS
    got = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in run.outputs['earth']])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-13)
    assert {m.header.frame_id for m in run.outputs['earth']} == {'body'}


def test_the_gyro_publishes_the_model_output_bit_for_bit_with_its_noise_covariance(run):
    model = SensorModel(params_from_values(KINDS['gyro'].defaults, GYRO))
    expected = [m.value for k in range(N_TICKS + 1)
                for m in model.receive(k * 10 * MS, rate_truth(k * 0.01))]
    got = [[m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z]
           for m in run.outputs['gyro']]
    np.testing.assert_array_equal(got, expected)
    assert not np.allclose(got, [rate_truth(t) for t in ticks_s('gyro')], rtol=0, atol=1e-7)
    for msg in run.outputs['gyro']:
        np.testing.assert_allclose(msg.angular_velocity_covariance,
                                   np.diag([1e-10, 4e-10, 9e-10]).ravel(), rtol=1e-12)
        assert msg.orientation_covariance[0] == -1.0
        assert msg.linear_acceleration_covariance[0] == -1.0
        assert msg.header.frame_id == 'body'


def test_the_rf_sensor_delays_saturates_and_publishes_nan_during_its_dropout(run):
    t = ticks_s('rf')
    delayed = np.array([beam_truth(max(ti - RF_LATENCY_S, 0.0)) for ti in t])
    limit = 0.1 * DEG
    expected = np.clip(delayed, -limit, limit)
    inside = (t >= RF_DROPOUT_S[0] - 1e-9) & (t < RF_DROPOUT_S[1] - 1e-9)
    expected[inside] = np.nan
    got = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in run.outputs['rf']])
    np.testing.assert_allclose(got[:, :2], expected, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(got[:, 2], 0.0)
    assert inside.sum() == 5 and (got[:, 0] == limit).sum() == 6
    assert {m.header.frame_id for m in run.outputs['rf']} == {'beam'}


def test_the_apm_sensor_quantises_the_angles_by_name_and_sticks_at_its_fault_time(run):
    step = 2 * np.pi / 2 ** 19
    t = ticks_s('apm')
    held = np.where(t < APM_STUCK_S - 1e-9, t, APM_STUCK_S - 0.01)
    expected = step * np.round(np.array([apm_truth(ti) for ti in held]) / step)
    got = np.array([list(m.position) for m in run.outputs['apm']])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)
    for msg in run.outputs['apm']:
        assert list(msg.name) == ['apm_az', 'apm_el']
        assert len(msg.velocity) == 0 and len(msg.effort) == 0


def test_faults_becoming_active_and_ending_are_reported_on_diagnostics(run):
    reports = [(t_ns, s.name, s.level, s.message) for t_ns, s in run.diagnostics
               if s.message.startswith(('faults', 'no fault'))]
    assert reports == [
        (200 * MS, 'sensors: rf', DiagnosticStatus.WARN, 'faults active: dropout'),
        (250 * MS, 'sensors: rf', DiagnosticStatus.OK, 'no fault active'),
        (300 * MS, 'sensors: apm', DiagnosticStatus.WARN, 'faults active: stuck'),
    ]


@pytest.fixture(scope='module')
def apm_only(ros, tmp_path_factory):
    """A node hosting only the APM sensor, fed a truth message without apm_el at 0 and 10 ms,
    then a good one at 20 ms; returns (topics, outputs, diagnostics)."""
    namespace = '/apcs_test_apm'
    node = ros.node
    outputs, diagnostics = [], []
    publisher = node.create_publisher(JointState, f'{namespace}/truth/apm', LOCKSTEP_QOS)
    subscriptions = [
        node.create_subscription(JointState, f'{namespace}/sensors/apm', outputs.append,
                                 LOCKSTEP_QOS),
        node.create_subscription(DiagnosticArray, '/diagnostics',
                                 lambda msg: diagnostics.extend(msg.status), DIAGNOSTICS_QOS)]
    process = NodeProcess('apcs-sensors', namespace, ['use_sim_time:=true', 'sensors:=[apm]'],
                          tmp_path_factory.mktemp('apm') / 'node.log', DOMAIN_ID)
    try:
        ros.wait_for(lambda: publisher.get_subscription_count() >= 1
                     and node.count_publishers(f'{namespace}/sensors/apm') >= 1
                     and node.count_publishers('/diagnostics') >= 1,
                     START_TIMEOUT_S, 'the APM sensor\'s topics', process)
        ros.spin_for(0.3)
        topics = sorted(name for name, _ in node.get_topic_names_and_types()
                        if name.startswith(namespace + '/'))
        for k, names in enumerate([['apm_az'], ['apm_az'], ['apm_az', 'apm_el']]):
            publisher.publish(joint_state(k * 10 * MS, names, position=[0.5] * len(names)))
            ros.wait_for(lambda: len(outputs) > k, TICK_TIMEOUT_S, f'apm tick {k}', process)
        ros.spin_for(0.3)
    finally:
        process.stop()
        node.destroy_publisher(publisher)
        for entity in subscriptions:
            node.destroy_subscription(entity)
    return topics, outputs, diagnostics


def test_the_sensors_parameter_chooses_the_hosted_sensors(apm_only):
    topics, _, _ = apm_only
    assert topics == ['/apcs_test_apm/sensors/apm', '/apcs_test_apm/truth/apm']


def test_a_malformed_truth_message_gives_nan_and_one_error_on_diagnostics(apm_only):
    _, outputs, diagnostics = apm_only
    assert [stamp_ns(m.header) for m in outputs] == [0, 10 * MS, 20 * MS]
    assert np.isnan([list(m.position) for m in outputs[:2]]).all()
    np.testing.assert_allclose(list(outputs[2].position), [0.5, 0.5], atol=1e-5)
    errors = [s for s in diagnostics if s.level == DiagnosticStatus.ERROR]
    assert len(errors) == 1, [s.message for s in errors]
    assert errors[0].name == 'sensors: apm'
    assert errors[0].message.startswith("truth/apm stamped 0.000000 s: joints ['apm_el'] missing")


def test_a_bad_parameter_stops_the_node_with_status_2_naming_it(tmp_path):
    process = NodeProcess('apcs-sensors', '/apcs_test_bad', ['gyro.noise:=[1.0e-5, -1.0, 0.0]'],
                          tmp_path / 'log', DOMAIN_ID)
    try:
        status = process.process.wait(timeout=START_TIMEOUT_S)
    finally:
        process.stop()
    assert status == 2, process.output()
    assert 'gyro.noise = [1e-05, -1.0, 0.0]: expected 3 values finite >= 0' in process.output()
