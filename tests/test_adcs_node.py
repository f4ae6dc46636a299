"""The ``apcs-adcs`` node over real topics, run as a subprocess on a private ROS domain.

The test plays the sensors and the scenario of docs/LOCKSTEP.md: for each tick t = k 10 ms it
publishes ``sensors/rf``, ``sensors/apm`` and ``adcs/command`` stamped t (LOCKSTEP_QOS) and
waits for the node's ``adcs/torque`` stamped t. The torques must be those of the pure controller
fed the same inputs, bit for bit; a tick is answered only once all three inputs are in; an
off-grid message is not waited for; NaN (dropout) and a malformed APM message are missing
measurements reported on /diagnostics. Every wait has a timeout; the subprocess is killed in a
finally.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from apcs_common.environment import ensure_dds_environment, is_xmlparser_error

ensure_dds_environment()  # before rclpy loads the RMW, also when this file runs alone

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import Vector3Stamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from apcs_adcs.controller import AdcsController  # noqa: E402
from apcs_adcs.params import AdcsParams  # noqa: E402
from apcs_common.ros.convert import joint_state, vector3_stamped  # noqa: E402
from apcs_common.wire import stamp_ns  # noqa: E402
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS  # noqa: E402
from launching import NodeProcess, domain_id  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DOMAIN_ID = domain_id()          # leased for this test process
NAMESPACE = '/apcs_test'
MS = 1_000_000
N_TICKS = 40                   # ticks 0 .. 0.4 s on the node's 10 ms grid
START_TIMEOUT_S = 15.0         # process start and discovery
TICK_TIMEOUT_S = 5.0           # answer to one tick
QUIET_S = 0.2                  # how long a tick that must not be answered yet is watched
HELD_TICK = 3                  # its command comes last, after QUIET_S
DROPOUT_TICKS = (20, 21)       # sensors/rf NaN
BAD_APM_TICK = 30              # sensors/apm without apm_el
STEP_TICK = 10                 # 0.05 deg step of the command on beam x
DEG = math.pi / 180.0


def inputs(k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rf x, y [rad], APM angles az, el [rad], command x, y [rad]) of tick k."""
    rf = np.array([1e-4 * math.sin(k / 5.0), -2e-4 + 1e-5 * k])
    if k in DROPOUT_TICKS:
        rf[:] = np.nan
    apm = np.array([1e-5 * k, -2e-5 * k])
    command = np.array([0.05 * DEG if k >= STEP_TICK else 0.0, 0.0])
    return rf, apm, command


def messages(k: int) -> dict[str, object]:
    t_ns = k * 10 * MS
    rf, apm, command = inputs(k)
    if k == BAD_APM_TICK:
        apm_msg = joint_state(t_ns, ['apm_az'], position=apm[:1], frame_id='apm')
    else:  # names in the other order: matched by name
        apm_msg = joint_state(t_ns, ['apm_el', 'apm_az'], position=apm[::-1], frame_id='apm')
    return {'sensors/rf': vector3_stamped(t_ns, 'beam', [*rf, 0.0]), 'sensors/apm': apm_msg,
            'adcs/command': vector3_stamped(t_ns, 'beam', [*command, 0.0])}


INPUT_TYPES = {'sensors/rf': Vector3Stamped, 'sensors/apm': JointState,
               'adcs/command': Vector3Stamped}


def expected_torques() -> np.ndarray:
    """The pure controller with the default parameters on the same inputs."""
    controller = AdcsController(AdcsParams())
    out = []
    for k in range(N_TICKS + 1):
        rf, apm, command = inputs(k)
        if k == BAD_APM_TICK:
            apm = np.full(2, np.nan)
        out.append(controller.step(rf, apm, command))
    return np.array(out)




class Run:
    """What the node published."""

    def __init__(self):
        self.torques: list[JointState] = []
        self.diagnostics: list[tuple[int, DiagnosticStatus]] = []
        self.answered_early = False
        self.exit_status: int | None = None
        self.log = ''

    def stamps(self) -> list[int]:
        return [stamp_ns(msg.header) for msg in self.torques]


@pytest.fixture(scope='module')
def run(tmp_path_factory) -> Run:
    result = Run()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    node = rclpy.create_node('adcs_node_test', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    process = NodeProcess('apcs-adcs', NAMESPACE, ['use_sim_time:=true'],
                          tmp_path_factory.mktemp('adcs') / 'node.log', DOMAIN_ID)

    def wait_for(condition: Callable[[], bool], timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            if process.process.poll() is not None:
                pytest.fail(f'apcs-adcs exited ({process.process.returncode}) while waiting '
                            f'for {what}\n{process.output()}')
            if time.monotonic() > deadline:
                pytest.fail(f'timed out after {timeout} s waiting for {what}\n'
                            f'{process.output()}')
            executor.spin_once(timeout_sec=0.005)

    def spin_for(seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.005)

    try:
        publishers = {topic: node.create_publisher(kind, f'{NAMESPACE}/{topic}', LOCKSTEP_QOS)
                      for topic, kind in INPUT_TYPES.items()}
        node.create_subscription(JointState, f'{NAMESPACE}/adcs/torque', result.torques.append,
                                 LOCKSTEP_QOS)
        node.create_subscription(DiagnosticArray, '/diagnostics', lambda msg: result.diagnostics
                                 .extend((stamp_ns(msg.header), s) for s in msg.status),
                                 DIAGNOSTICS_QOS)
        wait_for(lambda: all(p.get_subscription_count() >= 1 for p in publishers.values())
                 and node.count_publishers(f'{NAMESPACE}/adcs/torque') >= 1
                 and node.count_publishers('/diagnostics') >= 1,
                 START_TIMEOUT_S, 'the node\'s topics to match')
        for k in range(N_TICKS + 1):
            t_ns = k * 10 * MS
            msgs = messages(k)
            if k == 5:   # off the 10 ms grid: not waited for, not answered
                publishers['sensors/rf'].publish(vector3_stamped(t_ns + 5 * MS, 'beam',
                                                                 [1.0, 1.0, 0.0]))
            if k == HELD_TICK:
                publishers['sensors/rf'].publish(msgs['sensors/rf'])
                publishers['sensors/apm'].publish(msgs['sensors/apm'])
                spin_for(QUIET_S)
                result.answered_early = bool(result.stamps()) and result.stamps()[-1] >= t_ns
                publishers['adcs/command'].publish(msgs['adcs/command'])
            else:
                for topic, msg in msgs.items():
                    publishers[topic].publish(msg)
            wait_for(lambda: bool(result.stamps()) and result.stamps()[-1] >= t_ns,
                     TICK_TIMEOUT_S, f'the torque of tick {t_ns} ns')
        spin_for(0.3)   # anything extra would arrive now
        result.exit_status = process.stop()
    finally:
        process.stop()
        result.log = process.output()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    return result


def test_the_node_answers_every_tick_once_stamped_with_the_tick(run):
    assert run.stamps() == [k * 10 * MS for k in range(N_TICKS + 1)]


def test_a_tick_is_answered_only_when_all_three_inputs_have_arrived(run):
    assert not run.answered_early


def test_the_torques_are_those_of_the_pure_controller_for_the_same_inputs(run):
    got = np.array([list(msg.effort) for msg in run.torques])
    np.testing.assert_array_equal(got, expected_torques())
    assert np.all(got[STEP_TICK:] != 0.0)
    for msg in run.torques:
        assert list(msg.name) == ['apm_az', 'apm_el']
        assert msg.header.frame_id == 'apm'
        assert len(msg.position) == 0 and len(msg.velocity) == 0


def test_missing_measurements_hold_the_torque_and_are_reported_on_diagnostics(run):
    got = np.array([list(msg.effort) for msg in run.torques])
    for k in (*DROPOUT_TICKS, BAD_APM_TICK):
        np.testing.assert_array_equal(got[k], got[DROPOUT_TICKS[0] - 1 if k != BAD_APM_TICK
                                                  else BAD_APM_TICK - 1])
    reports = [(t, s.level, s.message) for t, s in run.diagnostics if s.name == 'adcs: control']
    held = [t for t, level, message in reports if level == DiagnosticStatus.WARN
            and 'missing' in message]
    assert held[:1] == [DROPOUT_TICKS[0] * 10 * MS], reports
    bad = [t for t, level, message in reports if level == DiagnosticStatus.ERROR
           and 'sensors/apm' in message and 'apm_el' in message]
    assert bad == [BAD_APM_TICK * 10 * MS], reports
    assert any(level == DiagnosticStatus.OK for t, level, _ in reports
               if t == (DROPOUT_TICKS[-1] + 1) * 10 * MS), reports


def test_the_node_logs_its_start_no_dds_profile_error_and_exits_cleanly_on_sigint(run):
    assert 'started' in run.log
    assert not [line for line in run.log.splitlines() if is_xmlparser_error(line)], run.log
    assert run.exit_status == 0, run.log
