"""The ``acs`` node's core, without ROS: body control torque from the attitude and gyro
measurements, in lock-step.

docs/LOCKSTEP.md section 3: a tick gate over ``sensors/attitude`` and ``sensors/gyro`` with the
controller period releases each tick t = n T, in order, once both messages stamped t have
arrived; the core then makes one controller step and returns one ``acs/torque`` stamped t.
Messages off the tick grid or older than the last answered tick are dropped by the gate. The
controller (``controller.py``) does the work. See src/apcs_acs/README.md for the I/O and
parameter tables.
"""

from __future__ import annotations

import math

from apcs_common import wire
from apcs_common.core import Diagnostic, Log, TickCore
from apcs_common.lockstep import format_time
from apcs_common.params import checked_by

from .controller import AttitudeController, StepInfo
from .params import AXES, DEFAULTS, DESCRIPTIONS, RULES, UNITS, AcsParams, field_names

NAME = 'acs'
ATTITUDE, GYRO = 'sensors/attitude', 'sensors/gyro'
TORQUE = 'acs/torque'
TORQUE_FRAME = 'body'
VECTOR3 = 'geometry_msgs/msg/Vector3Stamped'


def attitude_rad(msg) -> tuple[float, float, float]:
    """Measured roll, pitch, yaw attitude error [rad] of ``sensors/attitude``."""
    v = msg.vector
    return v.x, v.y, v.z


def rate_rad_s(msg) -> tuple[float, float, float]:
    """Measured body rate [rad/s]: ``angular_velocity`` of ``sensors/gyro``."""
    w = msg.angular_velocity
    return w.x, w.y, w.z


class AcsCore(TickCore):
    """The attitude controller; parameters as :data:`apcs_acs.params.DEFAULTS`."""

    NAME = NAME

    def __init__(self, params, name: str | None = None, namespace: str = '/'):
        super().__init__(name, namespace)
        values = {}
        for field in field_names():
            unit = UNITS[field]
            values[field] = params.get(field, DEFAULTS[field], DESCRIPTIONS[field],
                                       '' if unit == '1' else unit,
                                       rule=checked_by(RULES[field]))
        self.params = AcsParams.from_mapping(values, source=f'parameters of {self.name}')
        self.controller = AttitudeController(self.params)
        nan3 = (math.nan,) * 3
        self.tick_on(self.params.period, {
            ATTITUDE: (VECTOR3, attitude_rad, nan3),
            GYRO: ('sensor_msgs/msg/Imu', rate_rad_s, nan3)})
        self.outputs = {TORQUE: VECTOR3}
        self.output_periods = {TORQUE: self.period_ns}
        self._status: tuple | None = None

    def start(self, now: float) -> list:
        text = f'started: {ATTITUDE} + {GYRO} -> {TORQUE} every {self.params.period:g} s'
        return [Diagnostic(0, 'OK', 'controller', text, self.params.as_mapping())]

    def compute(self, t_ns: int, values: dict) -> list:
        torque = self.controller.step(values[ATTITUDE], values[GYRO])
        out = [(TORQUE, wire.vector3_stamped(t_ns, TORQUE_FRAME, torque.tolist()))]
        out.extend(self._report_status(t_ns, self.controller.info))
        return out

    def _report_status(self, t_ns: int, info: StepInfo) -> list:
        """A status each time the set of saturated, holding or coasting axes changes (not
        every tick)."""
        status = tuple(tuple(AXES[i] for i in range(3) if flags[i]) for flags in
                       (info.saturated, info.missing & ~info.coasting, info.coasting))
        if status == self._status:
            return []
        first = self._status is None
        self._status = status
        saturated, holding, coasting = status
        if first and not any(status):
            return []
        parts = []
        if saturated:
            parts.append(f'torque saturated on {", ".join(saturated)} '
                         f'(limit {list(self.params.torque_limit)} N m)')
        if holding:
            parts.append(f'measurements missing on {", ".join(holding)}: holding the last '
                         'torque')
        if coasting:
            parts.append(f'measurements missing on {", ".join(coasting)} for more than '
                         f'{self.params.max_hold:g} s: coasting (zero torque)')
        text = '; '.join(parts) or 'nominal: no saturation, all measurements present'
        values = {'time': format_time(t_ns), 'saturated': ' '.join(saturated),
                  'holding': ' '.join(holding), 'coasting': ' '.join(coasting)}
        level = 'WARN' if any(status) else 'OK'
        return [Diagnostic(t_ns, level, 'controller', text, values, log=False),
                Log(level, f'at {format_time(t_ns)}: {text}')]
