"""The dynamics node: integrates the plant, owns simulation time, publishes /clock and truth.

Lock-step (docs/LOCKSTEP.md section 4): before integrating the step that starts at t it waits
for the message stamped t of every required input due at t; real-time mode paces against the
wall clock and never waits. See README "dynamics node" for the I/O and parameter tables.
"""

from __future__ import annotations

import hashlib
import math
import time

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.parameter import Parameter
from rclpy.time import Time as RosTime
from rosgraph_msgs.msg import Clock as ClockMsg
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from apcs_common.lockstep import format_time, period_ns, seconds_to_ns
from apcs_common.ros import wire
from apcs_common.ros.convert import diagnostic_array, joint_values, stamp_ns, time_ns, vector3_array
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.log import log_at
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import run_node

from ..errors import ModelError
from ..plant import Plant
from ..schedule import InputSchedule, RequiredInput
from ..simulator import Simulator

EXIT_STOPPED = 3
COMMANDS = {  # topic -> (message type, plant input)
    'acs/torque': (Vector3Stamped, 'T_ctrl'),
    'adcs/torque': (JointState, 'T_AS'),
    'disturbance/torque': (Vector3Stamped, 'T_dist'),
}
TRUTH = ('attitude', 'rate', 'apm', 'beam', 'modes')
# published in this order each tick: what the lock-step chain waits on first (the RF and APM
# sensors, then the scenario's /clock), the rest after; about 1.6 x faster than the reverse
PUBLISH_ORDER = ('beam', 'apm', 'clock', 'rate', 'attitude', 'modes')


class DynamicsNode(BusNode):
    def __init__(self, **kwargs):
        super().__init__('dynamics', **kwargs)
        p = self._declare
        plant_file = p('plant_file', '', 'plant file (YAML, docs/PLANT_FILE.md)', '')
        step = period_ns(p('step', 0.001, 'integration step', 's'), name='step')
        integrator = p('integrator', 'zoh', "'zoh' (linear, exact) or 'rk4' (nonlinear)", '')
        self._mode = p('mode', 'lockstep', "'lockstep' or 'realtime'", '')
        self._factor = p('realtime_factor', 1.0, 'simulated seconds per wall second', '')
        end = p('end_time', -1.0, 'stop after this simulated time (< 0: never)', 's')
        topics = p('input_topics', ['acs/torque', 'adcs/torque', 'disturbance/torque'],
                   'required command inputs (lock-step waits for them)', '')
        periods = p('input_periods', [0.1, 0.01, 0.01], 'period of each required input', 's')
        limits = p('input_limits', [10.0, 1.0, 100.0], 'largest |value| of each input', 'N m')
        self._timeout = p('input_timeout', 5.0, 'wall-clock wait for a due input', 's')
        self._startup_timeout = p('startup_timeout', 60.0, 'wall-clock wait at t = 0', 's')
        self._on_timeout = p('on_timeout', 'hold', "'hold' (last value) or 'stop'", '')
        observers = self.declare_parameter(
            'wait_for_nodes', Parameter.Type.STRING_ARRAY, ParameterDescriptor(
                description='nodes (e.g. the recorder) that must subscribe to every truth topic '
                'before t = 0 is left')).value
        self._observers = [name for name in (observers or []) if name]
        progress = self.declare_parameter(
            'progress_topics', Parameter.Type.STRING_ARRAY, ParameterDescriptor(
                description='topics (rosgraph_msgs/Clock) on which observers report the time '
                'they have processed; the run waits for them (docs/LOCKSTEP.md section 6)')).value
        self._window = seconds_to_ns(p('progress_window', 0.5, 'largest lead over the '
                                       'progress topics', 's'), 'progress_window')
        self._progress = {topic: -1 for topic in (progress or []) if topic}
        self._progress_waiting_since: float | None = None
        self._held_count = 0        # times the run waited for a progress topic, all inputs in
        self._held_s = 0.0          # and the wall time it waited [s]
        truth_periods = {name: p(f'truth.{name}_period', 0.01, f'period of truth/{name}', 's')
                         for name in TRUTH}
        clock_period = period_ns(p('clock_period', 0.01, 'period of /clock', 's'), step,
                                 'clock_period')
        if self._mode not in ('lockstep', 'realtime'):
            raise ModelError(f"mode {self._mode!r} unknown; expected 'lockstep' or 'realtime'")
        if self._on_timeout not in ('hold', 'stop'):
            raise ModelError(f"on_timeout {self._on_timeout!r}; expected 'hold' or 'stop'")
        if not (len(topics) == len(periods) == len(limits)):
            raise ModelError('input_topics, input_periods and input_limits need one entry each')
        unknown = sorted(set(topics) - set(COMMANDS))
        if unknown:
            raise ModelError(f'input_topics {unknown} unknown; expected some of {list(COMMANDS)}')
        if not plant_file:
            raise ModelError('parameter plant_file is empty; expected a plant file path')
        plant = Plant.from_file(plant_file)
        if 'adcs/torque' in topics and not plant.assembly.drive_axes:
            raise ModelError(f'input_topics requires adcs/torque but {plant_file} has no APM '
                             'drive axes; remove it from input_topics')
        self._sim = Simulator(plant, step, integrator)
        self._end = period_ns(end, step, 'end_time') if end >= 0 else math.inf
        self._limits = dict(zip(topics, limits))
        self._schedule = InputSchedule([
            RequiredInput(topic, period_ns(period, step, f'input period of {topic}'), limit)
            for topic, period, limit in zip(topics, periods, limits)])
        self._truth_periods = {name: period_ns(value, step, f'truth.{name}_period')
                               for name, value in truth_periods.items()}
        if not self._sim.drive_axes:
            self._truth_periods.pop('apm')
        periods = {**self._truth_periods, 'clock': clock_period}
        self._publish_periods = {name: periods[name] for name in PUBLISH_ORDER if name in periods}
        self.exit_code: int | None = None
        self._wall_start: float | None = None     # wall time when t = 0 was left

        self._sets_own_clock = self._drop_own_clock_subscription()
        pub = self.create_publisher
        self._clock_pub = pub(ClockMsg, '/clock', LOCKSTEP_QOS)
        self._diag_pub = pub(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self._truth_pubs = {
            'attitude': pub(QuaternionStamped, 'truth/attitude', LOCKSTEP_QOS),
            'rate': pub(Vector3Stamped, 'truth/rate', LOCKSTEP_QOS),
            'apm': pub(JointState, 'truth/apm', LOCKSTEP_QOS),
            'beam': pub(Vector3Stamped, 'truth/beam', LOCKSTEP_QOS),
            'modes': pub(Float64MultiArray, 'truth/modes', LOCKSTEP_QOS)}
        self._mode_layout = tuple((name, 1, 1) for name in self._sim.mode_names)
        # lock-step takes only the required inputs (an input applied whenever it arrives would
        # make the run depend on timing); real-time takes every command topic
        listened = topics if self._mode == 'lockstep' else list(COMMANDS)
        for topic in listened:
            kind = COMMANDS[topic][0]
            self.create_reader(kind, topic, lambda msg, t=topic: self._on_command(t, msg),
                               LOCKSTEP_QOS, on_error=self._on_wire_error)
        for topic in self._progress:
            self.create_reader(ClockMsg, topic, lambda msg, t=topic: self._on_progress(t, msg),
                               LOCKSTEP_QOS, on_error=self._on_wire_error)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._wall0 = time.monotonic()
        if self._mode == 'lockstep':
            self.create_timer(0.05, self._on_watchdog, clock=steady)
        else:
            self.create_timer(0.002, self._on_realtime, clock=steady)
        self._diagnose('OK', 'started', f'{self._mode}, plant {self._sim.plant.params.name}, '
                       f'step {step * 1e-9:g} s, integrator {integrator}')
        self._publish_truth()
        if self._mode == 'lockstep':
            self._advance()

    def _drop_own_clock_subscription(self) -> bool:
        """With use_sim_time, rclpy's TimeSource subscribes the node to /clock; the dynamics
        publishes /clock, so it sets its clock itself each time it publishes instead of
        taking its own message back (one delivery per tick saved). True if it did so."""
        source = getattr(self, '_time_source', None)
        subscription = getattr(source, '_clock_sub', None)
        if source is None or not source.ros_time_is_active or subscription is None:
            return False
        self.destroy_subscription(subscription)
        source._clock_sub = None
        return True

    def _declare(self, name, default, description, unit):
        text = f'{description} [{unit}]' if unit else description
        return self.declare_parameter(name, default, ParameterDescriptor(description=text)).value

    # -- inputs ------------------------------------------------------------------------------
    def _on_command(self, topic: str, msg) -> None:
        stamp = stamp_ns(msg.header)
        if self._mode == 'realtime' or topic not in self._schedule.inputs:
            self._apply(topic, msg, stamp)
            return
        problem = self._schedule.offer(topic, stamp, msg, self._sim.t_ns)
        if problem:
            self._diagnose('ERROR', topic, f'rejected {self._name(topic)}: {problem}')
        self._advance()

    def _on_wire_error(self, topic: str, error: Exception) -> None:
        self._diagnose('ERROR', topic, f'rejected a message on {self._name(topic)}: {error}')

    def _apply(self, topic: str, msg, stamp: int) -> None:
        """Validate and apply one command; a bad one is reported and not integrated."""
        _, plant_input = COMMANDS[topic]
        try:
            if topic == 'adcs/torque':
                values = joint_values(msg, 'effort', self._sim.drive_axes)
            else:
                values = vector3_array(msg)
            values = self._sim.check_input(plant_input, values, self._limits.get(topic, math.inf))
        except (ModelError, ValueError) as exc:
            self._diagnose('ERROR', topic, f'rejected {self._name(topic)} stamped '
                           f'{format_time(stamp)}: {exc}; keeping the last valid value')
            return
        self._sim.set_input(plant_input, values)

    # -- lock-step ---------------------------------------------------------------------------
    def _advance(self) -> None:
        sim = self._sim
        while self.exit_code is None:
            t = sim.t_ns
            if t >= self._end:
                if not self._behind(t, 0):     # observers have caught up: nothing is cut off
                    self._finish()
                return
            if (self._schedule.missing(t) or (t == 0 and not self._observers_ready())
                    or self._behind(t, self._window)):
                return                      # wait: a callback or the watchdog calls again
            if self._progress_waiting_since is not None:    # an observer held the run
                self._held_count += 1
                self._held_s += time.monotonic() - self._progress_waiting_since
                self._progress_waiting_since = None
            for topic, msg in self._schedule.take(t).items():
                self._apply(topic, msg, t)
            if self._wall_start is None:
                self._wall_start = time.monotonic()
            self._integrate_to(min(self._schedule.next_due(t), self._next_truth(t), self._end))

    def _integrate_to(self, target: int) -> None:
        sim = self._sim
        while sim.t_ns < target:
            next_truth = self._next_truth(sim.t_ns)
            stop = min(target, next_truth)
            try:
                sim.advance((stop - sim.t_ns) // sim.step_ns)
            except ModelError as exc:
                self._diagnose('ERROR', 'plant', str(exc))
                self.exit_code = EXIT_STOPPED
                return
            self._publish_truth()

    def _on_progress(self, topic: str, msg: wire.Clock) -> None:
        self._progress[topic] = max(self._progress[topic], time_ns(msg.clock))
        self._advance()

    def _behind(self, t: int, window: int) -> bool:
        """True while an observer lags more than ``window`` [ns] behind t."""
        if self._progress and t - min(self._progress.values()) > window:
            if self._progress_waiting_since is None:
                self._progress_waiting_since = time.monotonic()
            return True
        return False

    def _observers_ready(self) -> bool:
        """True once every node of wait_for_nodes subscribes to every truth topic."""
        if not self._observers:
            return True
        for name in self._truth_periods:
            topic = self._truth_pubs[name].topic_name
            subscribers = {info.node_name for info in self.get_subscriptions_info_by_topic(topic)}
            if not set(self._observers) <= subscribers:
                return False
        self._observers = []
        return True

    def _next_truth(self, t: int) -> int:
        return min((t // period + 1) * period for period in self._publish_periods.values())

    def _on_watchdog(self) -> None:
        if self.exit_code is not None:
            return
        t = self._sim.t_ns
        timeout = self._startup_timeout if t == 0 else self._timeout
        if t == 0 and self._observers and time.monotonic() - self._wall0 > timeout:
            self._diagnose('ERROR', 'observers', f'nodes {self._observers} did not subscribe to '
                           f'the truth topics within {timeout:g} s (wall); stopping')
            self.exit_code = EXIT_STOPPED
            return
        waited = self._progress_waiting_since
        if waited is not None and time.monotonic() - waited > timeout:
            window = 0 if t >= self._end else self._window
            lagging = [topic for topic, done in self._progress.items() if t - done > window]
            self._diagnose('ERROR', 'progress', f'{lagging} fell more than '
                           f'{self._window * 1e-9:g} s behind {format_time(t)} for {timeout:g} s '
                           f'(wall); {self._on_timeout}')
            if self._on_timeout == 'stop':
                self.exit_code = EXIT_STOPPED
                return
            for topic in lagging:
                del self._progress[topic]
            self._progress_waiting_since = None
        for inp in self._schedule.overdue(t, time.monotonic(), timeout):
            self._diagnose('ERROR', inp.topic,
                           f'no message on {self._name(inp.topic)} stamped {format_time(t)} '
                           f'within {timeout:g} s (wall); {self._on_timeout}')
            if self._on_timeout == 'stop':
                self.exit_code = EXIT_STOPPED
                return
            inp.lost = True
            self._diagnose('WARN', inp.topic, f'{self._name(inp.topic)} lost: holding its last '
                           'valid value until it publishes again')
        self._advance()

    def _on_realtime(self) -> None:
        if self.exit_code is not None:
            return
        if self._wall_start is None:
            self._wall_start = self._wall0
        target = seconds_to_ns(self._factor * (time.monotonic() - self._wall0))
        step = self._sim.step_ns
        target = min(target - target % step, self._end)
        if target > self._sim.t_ns:
            self._integrate_to(target)
        if self._sim.t_ns >= self._end:
            self._finish()

    def _finish(self) -> None:
        simulated = self._sim.t_ns * 1e-9
        wall = time.monotonic() - (self._wall_start or time.monotonic())
        speed = f', {simulated / wall:.1f} x real time' if wall > 0 else ''
        digest = hashlib.sha256(self._sim.x.tobytes()).hexdigest()[:16]
        self._diagnose('OK', 'finished', f'end_time {format_time(self._sim.t_ns)} reached: '
                       f'{simulated:g} s simulated in {wall:.3f} s wall{speed}; '
                       f'final state sha256 {digest}' + (
                           f'; held {self._held_count} times ({self._held_s:.3f} s) by '
                           f'{sorted(self._progress)}' if self._progress else ''))
        self.exit_code = 0

    # -- outputs -----------------------------------------------------------------------------
    def _publish_truth(self) -> None:
        t = self._sim.t_ns
        due = [name for name, period in self._publish_periods.items() if t % period == 0]
        if not due:
            return
        truth = self._sim.truth() if due != ['clock'] else None
        for name in due:
            if name == 'clock':
                self._clock_pub.publish(wire.clock(t))
                if self._sets_own_clock:
                    self.get_clock().set_ros_time_override(RosTime(nanoseconds=t))
            else:
                self._truth_pubs[name].publish(self._truth_message(name, truth, t))

    def _truth_message(self, name: str, truth, t: int) -> bytes:
        """The CDR of truth/<name> stamped t (apcs_common.ros.wire)."""
        if name == 'attitude':
            return wire.quaternion_stamped(t, 'reference', truth.attitude.tolist())
        if name == 'rate':
            return wire.vector3_stamped(t, 'body', truth.rate.tolist())
        if name == 'beam':
            return wire.vector3_stamped(t, 'beam', (*truth.beam.tolist(), 0.0))
        if name == 'apm':
            return wire.joint_state(t, self._sim.drive_axes, truth.apm_angle.tolist(),
                                    truth.apm_rate.tolist(), frame_id='apm')
        return wire.float64_multi_array(self._mode_layout, truth.modes.tolist())

    def _diagnose(self, level: str, name: str, message: str) -> None:
        log_at(self.get_logger(), level, message)
        self._diag_pub.publish(diagnostic_array(self._sim.t_ns if hasattr(self, '_sim') else 0,
                                                self.get_name(), [(level, name, message, {})]))

    def _name(self, topic: str) -> str:
        namespace = self.get_namespace().rstrip('/')
        return f'{namespace}/{topic}'


def main(args=None) -> int:
    return run_node(DynamicsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
