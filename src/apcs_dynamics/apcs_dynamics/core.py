"""The dynamics node's core, without ROS: the plant, its time, its truth, the lock-step rule.

:class:`DynamicsCore` declares the node's parameters (through any parameter source,
``apcs_common.params``), loads the plant, and steps it through
:class:`apcs_common.lockstep.DynamicsGate` (docs/LOCKSTEP.md sections 4-8). It takes the
command and progress messages as CDR bytes and returns what to publish: ``/clock``, the truth
topics (``apcs_common.wire`` bytes) and ``/diagnostics`` statuses. The rclpy node
(``ros/node.py``) and the in-process engine (``apcs_bringup.engine``) both drive this class.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence

from apcs_common import wire
from apcs_common.core import Core, Diagnostic
from apcs_common.errors import ParameterError
from apcs_common.lockstep import (MAX_TIME_S, MODES, ON_TIMEOUT, DynamicsConfig, DynamicsGate,
                                  period_ns, seconds_to_ns)
from apcs_common.params import choice, number, numbers, string, strings

from .plant import Plant
from .simulator import INTEGRATORS, Simulator

NAME = 'dynamics'
COMMANDS = {  # topic -> (message type, plant input)
    'acs/torque': ('geometry_msgs/msg/Vector3Stamped', 'T_ctrl'),
    'adcs/torque': ('sensor_msgs/msg/JointState', 'T_AS'),
    'disturbance/torque': ('geometry_msgs/msg/Vector3Stamped', 'T_dist'),
}
TRUTH = {'attitude': 'geometry_msgs/msg/QuaternionStamped',
         'rate': 'geometry_msgs/msg/Vector3Stamped',
         'apm': 'sensor_msgs/msg/JointState',
         'beam': 'geometry_msgs/msg/Vector3Stamped',
         'modes': 'std_msgs/msg/Float64MultiArray'}
CLOCK = 'rosgraph_msgs/msg/Clock'
# published in this order each tick: what the lock-step chain waits on first (the RF and APM
# sensors, then the scenario's /clock), the rest after; about 1.6 x faster than the reverse
PUBLISH_ORDER = ('beam', 'apm', 'clock', 'rate', 'attitude', 'modes')
# the required inputs by default: topic -> (period [s], limit [N m]); apcs-launch derives the
# periods from the publishers' own parameters
DEFAULT_INPUTS = {'acs/torque': (0.1, 10.0), 'adcs/torque': (0.01, 1.0),
                  'disturbance/torque': (0.01, 100.0)}
POLL_LOCKSTEP = 0.05       # [s] wall: the watchdog
POLL_REALTIME = 0.002      # [s] wall: the pacing


class LockstepPlant:
    """The plant as the lock-step gate drives it (``apcs_common.lockstep.SteppedPlant``):
    commands validated and held, whole steps, the truth as CDR bytes."""

    def __init__(self, sim: Simulator, limits: dict[str, float]):
        self.sim = sim
        self.step_ns = sim.step_ns
        self._limits = limits
        self._modes_layout = tuple((name, 1, 1) for name in sim.mode_names)
        self._drive_axes = tuple(sim.drive_axes)

    @property
    def t_ns(self) -> int:
        return self.sim.t_ns

    def apply(self, topic: str, message) -> None:
        kind, plant_input = COMMANDS[topic]
        if topic == 'adcs/torque':
            values = wire.joint_values(message, 'effort', self._drive_axes)
        else:
            v = message.vector
            values = (v.x, v.y, v.z)
        values = self.sim.check_input(plant_input, values, self._limits.get(topic, math.inf))
        self.sim.set_input(plant_input, values)

    def advance(self, steps: int) -> None:
        self.sim.advance(steps)

    def outputs(self, names: Sequence[str]) -> list[tuple[str, bytes]]:
        t = self.sim.t_ns
        if names == ['clock']:
            return [('/clock', wire.clock(t))]
        attitude, rate, apm_angle, apm_rate, beam, modes = self.sim.truth_values()
        out = []
        for name in names:
            if name == 'clock':
                out.append(('/clock', wire.clock(t)))
            elif name == 'beam':
                out.append(('truth/beam', wire.vector3_stamped(t, 'beam', (*beam, 0.0))))
            elif name == 'apm':
                out.append(('truth/apm', wire.joint_state(t, self._drive_axes, apm_angle,
                                                          apm_rate, frame_id='apm')))
            elif name == 'rate':
                out.append(('truth/rate', wire.vector3_stamped(t, 'body', rate)))
            elif name == 'attitude':
                out.append(('truth/attitude', wire.quaternion_stamped(t, 'reference',
                                                                      attitude)))
            else:
                out.append(('truth/modes', wire.float64_multi_array(self._modes_layout, modes)))
        return out

    def digest(self) -> str:
        return hashlib.sha256(self.sim.x.tobytes()).hexdigest()[:16]


class DynamicsCore(Core):
    """The dynamics: parameters (as the README's dynamics table), plant, lock-step gate.

    Args:
        params: a parameter source (``apcs_common.params``).
        name: the node's name.
        namespace: the node's namespace (topics in diagnostics are named in it).
        observers_ready: the transport's check that the ``wait_for_nodes`` subscribe to
            every truth topic (None: they count as ready).
        admit: the transport's look at its domain before t = 0 is left, for ``run_nodes``
            (``apcs_common.ros.foreign``; None: not checked).
    """

    NAME = NAME

    def __init__(self, params, name: str | None = None, namespace: str = '/',
                 observers_ready=None, admit=None):
        super().__init__(name, namespace)
        p = params.get
        positive = number(above=0)
        plant_file = p('plant_file', '', 'plant file (YAML, docs/PLANT_FILE.md); required', '',
                       rule=string())
        step = period_ns(p('step', 0.001, 'integration step', 's', rule=positive), name='step')
        integrator = p('integrator', 'zoh', "'zoh' (linear, exact) or 'rk4' (nonlinear)", '',
                       rule=choice(INTEGRATORS))
        mode = p('mode', 'lockstep', "'lockstep' or 'realtime'", '', rule=choice(MODES))
        factor = p('realtime_factor', 1.0, 'simulated seconds per wall second', '',
                   rule=positive)
        end = p('end_time', -1.0, 'stop after this simulated time (< 0: never)', 's',
                rule=number(maximum=MAX_TIME_S, note='< 0: never'))
        topics = p('input_topics', list(DEFAULT_INPUTS), 'required command inputs (lock-step '
                   'waits for them)', '', rule=strings(choices=COMMANDS, unique=True))
        periods = p('input_periods', [], 'period of each required input (apcs-launch derives '
                    "them from the publishers; empty: each topic's default, acs/torque 0.1, "
                    'the others 0.01)', 's', kind='double[]', rule=numbers(above=0))
        limits = p('input_limits', [], "largest |value| of each input (empty: each topic's "
                   'default, acs/torque 10, adcs/torque 1, disturbance/torque 100)', 'N m',
                   kind='double[]', rule=numbers(above=0))
        if not periods:
            periods = [DEFAULT_INPUTS[topic][0] for topic in topics]
        if not limits:
            limits = [DEFAULT_INPUTS[topic][1] for topic in topics]
        timeout = p('input_timeout', 5.0, 'wall-clock wait for a due input', 's',
                    rule=positive)
        startup = p('startup_timeout', 60.0, 'wall-clock wait at t = 0', 's', rule=positive)
        on_timeout = p('on_timeout', 'hold', "'hold' (last value) or 'stop'", '',
                       rule=choice(ON_TIMEOUT))
        observers = tuple(p('wait_for_nodes', [], 'nodes (e.g. the recorder) that must '
                            'subscribe to every truth topic before t = 0 is left', '',
                            kind='string[]', rule=strings(nonempty=True, unique=True)))
        progress = tuple(p('progress_topics', [], 'topics (rosgraph_msgs/Clock) on which '
                           'observers report the time they have processed; the run waits for '
                           'them (docs/LOCKSTEP.md section 6)', '', kind='string[]',
                           rule=strings(nonempty=True, unique=True)))
        run_nodes = tuple(p('run_nodes', [], "every node of the run, by its full name "
                            "(apcs-launch sets it); before t = 0 is left the run stops with "
                            "status 2 if any other node or DDS participant is in its domain "
                            "(empty: not checked)", '', kind='string[]',
                            rule=strings(nonempty=True, unique=True)))
        window = seconds_to_ns(p('progress_window', 0.5, 'largest lead over the progress '
                                 'topics', 's', rule=number(minimum=0)), 'progress_window')
        truth_periods = {name: period_ns(p(f'truth.{name}_period', 0.01,
                                           f'period of truth/{name}', 's', rule=positive),
                                         step, f'truth.{name}_period') for name in TRUTH}
        clock_period = period_ns(p('clock_period', 0.01, 'period of /clock', 's',
                                   rule=positive), step, 'clock_period')

        if not (len(topics) == len(periods) == len(limits)):
            raise ParameterError(f'input_topics {list(topics)}, input_periods {list(periods)} '
                                 f'and input_limits {list(limits)}: expected one entry each')
        if not plant_file:
            raise ParameterError('parameter plant_file is empty; expected a plant file path')
        plant = Plant.from_file(plant_file)
        if 'adcs/torque' in topics and not plant.assembly.drive_axes:
            raise ParameterError(f'input_topics requires adcs/torque but {plant_file} has no '
                                 'APM drive axes; remove it from input_topics')
        sim = Simulator(plant, step, integrator)
        if not sim.drive_axes:
            truth_periods.pop('apm')
        periods_by_name = {**truth_periods, 'clock': clock_period}
        config = DynamicsConfig(
            inputs=tuple((topic, period_ns(period, step, f'input_periods ({topic})'))
                         for topic, period in zip(topics, periods)),
            output_periods={name: periods_by_name[name] for name in PUBLISH_ORDER
                            if name in periods_by_name},
            end_ns=period_ns(end, step, 'end_time') if end >= 0 else math.inf,
            mode=mode, realtime_factor=factor, input_timeout=timeout,
            startup_timeout=startup, on_timeout=on_timeout, observers=observers,
            progress_topics=progress, progress_window_ns=window, namespace=namespace,
            run_nodes=run_nodes)
        self.sim = sim
        self.plant = LockstepPlant(sim, dict(zip(topics, limits)))
        self.gate = DynamicsGate(self.plant, config, observers_ready, admit)
        self.mode = mode
        self.poll_period = POLL_LOCKSTEP if mode == 'lockstep' else POLL_REALTIME
        listened = topics if mode == 'lockstep' else tuple(COMMANDS)
        self.inputs = {topic: COMMANDS[topic][0] for topic in listened}
        self.inputs.update({topic: CLOCK for topic in progress})
        self._progress = set(progress)
        self.outputs = {'/clock': CLOCK, **{f'truth/{name}': TRUTH[name]
                                            for name in truth_periods}}
        self.output_periods = {('/clock' if name == 'clock' else f'truth/{name}'): period
                               for name, period in periods_by_name.items()}
        self._decoders = {topic: wire.decoder(kind) for topic, kind in self.inputs.items()}
        self._started = (f'{mode}, plant {plant.params.name}, step {step * 1e-9:g} s, '
                         f'integrator {integrator}')

    @property
    def exit_code(self) -> int | None:
        return self.gate.exit_code

    @property
    def t_ns(self) -> int:
        return self.sim.t_ns

    def start(self, now: float) -> list:
        return [Diagnostic(0, 'OK', 'started', self._started), *self.gate.start(now)]

    def receive(self, topic: str, data: bytes, now: float) -> list:
        try:
            view = self._decoders[topic](data)
        except wire.WireError as exc:
            return self.gate.reject(topic, str(exc))
        if topic in self._progress:
            return self.gate.progress(topic, wire.time_ns(view.clock), now)
        return self.gate.command(topic, wire.stamp_ns(view.header), view, now)

    def poll(self, now: float) -> list:
        return self.gate.poll(now)

    def deadline(self) -> float | None:
        return self.gate.deadline()
