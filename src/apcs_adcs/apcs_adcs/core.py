"""The cores of the antenna drive controllers, without ROS (docs/LOCKSTEP.md section 3).

- :class:`AdcsCore` (node ``adcs``): APM torques from ``sensors/rf``, ``sensors/apm`` and
  ``adcs/command``; a tick gate over the three releases each tick t = n T once all have their
  message stamped t, the controller (``controller.py``) makes one step and one
  ``adcs/torque`` stamped t is returned. A malformed ``sensors/apm`` message (joint missing)
  counts as a missing measurement (the controller holds its torque) and is reported as an
  ERROR.
- :class:`MirrorPdCore` (node ``mirror_pd``): apparatus 2's mirror drive PD (``mirror.py``)
  over ``sensors/apm`` (joint ``joint``) and ``adcs/command``. I/O and parameters:
  src/apcs_adcs/MIRROR_PD.md.
"""

from __future__ import annotations

import math


from apcs_common import wire
from apcs_common.core import Diagnostic, Log, TickCore
from apcs_common.lockstep import format_time
from apcs_common.params import checked_by

from . import mirror
from .controller import AdcsController
from .params import AXES, DEFAULTS, DESCRIPTIONS, NODE_NAME, RULES, UNITS, AdcsParams

RF, APM, COMMAND = 'sensors/rf', 'sensors/apm', 'adcs/command'
TORQUE = 'adcs/torque'
TORQUE_FRAME = 'apm'   # adcs/torque: motor torques about the APM drive axes
VECTOR3 = 'geometry_msgs/msg/Vector3Stamped'
JOINT_STATE = 'sensor_msgs/msg/JointState'


def beam_xy(msg) -> tuple[float, float]:
    """x, y of sensors/rf (beam pointing error) or adcs/command (target offset) [rad]."""
    v = msg.vector
    return v.x, v.y


def apm_angles(msg) -> tuple[float, float]:
    """Positions of apm_az, apm_el [rad], matched by joint name.

    Raises:
        ValueError: a joint is missing or the positions do not match the names.
    """
    return wire.joint_values(msg, 'position', AXES)


def torque_message(t_ns: int, torque) -> bytes:
    """adcs/torque stamped ``t_ns`` (its CDR): names apm_az, apm_el, the torques [N m] in
    effort."""
    return wire.joint_state(t_ns, AXES, effort=torque.tolist() if hasattr(torque, 'tolist')
                            else [float(v) for v in torque], frame_id=TORQUE_FRAME)


def _declare(params, defaults, descriptions, units, rules) -> dict:
    return {name: params.get(name, default, descriptions[name], units[name],
                             rule=checked_by(rules[name]))
            for name, default in defaults.items()}


class AdcsCore(TickCore):
    """The ADCS; parameters as :data:`apcs_adcs.params.DEFAULTS`."""

    NAME = NODE_NAME
    STATUS_NAME = 'control'

    def __init__(self, params, name: str | None = None, namespace: str = '/'):
        super().__init__(name, namespace)
        self.params = AdcsParams.from_mapping(
            _declare(params, DEFAULTS, DESCRIPTIONS, UNITS, RULES),
            where=f'{self.name} parameters')
        self.controller = AdcsController(self.params)
        self.tick_on(self.params.period, {
            RF: (VECTOR3, beam_xy, None), APM: (JOINT_STATE, apm_angles, (math.nan, math.nan)),
            COMMAND: (VECTOR3, beam_xy, None)})
        self.outputs = {TORQUE: JOINT_STATE}
        self.output_periods = {TORQUE: self.period_ns}
        self._condition = ('OK', 'running')

    def start(self, now: float) -> list:
        return [Diagnostic(0, 'OK', 'control', 'started', self.params.to_mapping()),
                Log('OK', f'{self.name}: period {self.params.period} s, inputs {RF}, {APM}, '
                    f'{COMMAND}; output {TORQUE}')]

    def compute(self, t_ns: int, values: dict) -> list:
        torque = self.controller.step(values[RF], values[APM], values[COMMAND])
        return [(TORQUE, torque_message(t_ns, torque)), *self._report(t_ns)]

    def _report(self, t_ns: int) -> list:
        """Statuses when the controller's condition changes (not on every tick)."""
        held, coasting, saturated, _, command_ignored = self.controller.flags
        if coasting:
            condition = ('ERROR', 'measurements missing longer than max_hold: zero torque')
        elif held:
            condition = ('WARN', 'measurements missing (non-finite): last torque held')
        elif saturated[0] or saturated[1]:
            axes = [a for a, s in zip(AXES, saturated) if s]
            condition = ('WARN', f'torque saturated on {axes}')
        else:
            condition = ('OK', 'running')
        out = []
        if command_ignored:
            out.append(Diagnostic(t_ns, 'WARN', 'control', f'{COMMAND} at {format_time(t_ns)} '
                                  'not finite; previous command kept', {'stamp_ns': t_ns}))
        if condition != self._condition:
            self._condition = condition
            level, text = condition
            out.append(Diagnostic(t_ns, level, 'control', text, {
                'stamp_ns': t_ns, 'torque_Nm': list(self.controller.torque)}))
        return out


class MirrorPdCore(TickCore):
    """The mirror drive PD; parameters as :data:`apcs_adcs.mirror.DEFAULTS`."""

    NAME = mirror.NODE_NAME
    STATUS_NAME = 'control'

    def __init__(self, params, name: str | None = None, namespace: str = '/'):
        super().__init__(name, namespace)
        self.params = mirror.MirrorPdParams.from_mapping(
            _declare(params, mirror.DEFAULTS, mirror.DESCRIPTIONS, mirror.UNITS,
                     mirror.RULES),
            where=f'{self.name} parameters')
        self.controller = mirror.MirrorPd(self.params)
        joint = (self.params.joint,)
        self.tick_on(self.params.period, {
            APM: (JOINT_STATE, lambda msg: float(wire.joint_values(msg, 'position', joint)[0]),
                  math.nan),
            COMMAND: (VECTOR3, lambda msg: float(msg.vector.x), None)})
        self.outputs = {TORQUE: JOINT_STATE}
        self.output_periods = {TORQUE: self.period_ns}
        self._condition = 'OK'

    def start(self, now: float) -> list:
        return [Diagnostic(0, 'OK', 'control', 'started', self.params.to_mapping())]

    def compute(self, t_ns: int, values: dict) -> list:
        c = self.controller
        torque = c.step(values[APM], values[COMMAND])
        out = [(TORQUE, wire.joint_state(t_ns, (self.params.joint,), effort=[float(torque)],
                                         frame_id=TORQUE_FRAME))]
        condition = 'WARN' if (c.saturated or c.held) else 'OK'
        if condition != self._condition:
            self._condition = condition
            what = ('torque saturated' if c.saturated else 'angle missing: torque held'
                    ) if condition == 'WARN' else 'running'
            out.append(Diagnostic(t_ns, condition, 'control', what, {'torque_Nm': torque}))
        return out
