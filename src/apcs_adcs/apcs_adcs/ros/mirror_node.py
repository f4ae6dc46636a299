"""The ``mirror_pd`` node: the apparatus-2 mirror drive's PD (``apcs_adcs.mirror``), lock-step.

Subscribes ``sensors/apm`` (the drive angle, joint ``joint``) and ``adcs/command`` (beam
command x); publishes ``adcs/torque`` (joint ``joint``, torque in ``effort``) and
``/diagnostics``. docs/LOCKSTEP.md section 3: a TickGate over the two inputs releases each tick
t = n T once both have their message stamped t; one controller step, one torque stamped t.
I/O and parameters: src/apcs_adcs/MIRROR_PD.md.
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import ParameterDescriptor
from sensor_msgs.msg import JointState

from apcs_common.lockstep import TickGate, format_time, period_ns
from apcs_common.ros import wire
from apcs_common.ros.convert import diagnostic_array, joint_values, stamp_ns, vector3_array
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.log import log_at
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import run_node

from ..mirror import DEFAULTS, DESCRIPTIONS, NODE_NAME, UNITS, MirrorPd, MirrorPdParams

APM, COMMAND = 'sensors/apm', 'adcs/command'
DEFAULT_NAMESPACE = '/apcs'


class MirrorPdNode(BusNode):
    """Thin adapter around :class:`apcs_adcs.mirror.MirrorPd`."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **{'namespace': DEFAULT_NAMESPACE, **kwargs})
        values = {}
        for name, default in DEFAULTS.items():
            unit = f' [{UNITS[name]}]' if UNITS[name] else ''
            descriptor = ParameterDescriptor(description=DESCRIPTIONS[name] + unit,
                                             read_only=True, dynamic_typing=True)
            values[name] = self.declare_parameter(name, default, descriptor).value
        self._params = MirrorPdParams.from_mapping(values, where=f'{NODE_NAME} parameters')
        self._controller = MirrorPd(self._params)
        self._gate = TickGate((APM, COMMAND), period_ns(self._params.period))
        self._condition = 'OK'
        self._torque_pub = self.create_publisher(JointState, 'adcs/torque', LOCKSTEP_QOS)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self._apm_sub = self.create_reader(JointState, APM, self._on_apm, LOCKSTEP_QOS,
                                           on_error=self._on_wire_error)
        self._command_sub = self.create_reader(Vector3Stamped, COMMAND, self._on_command,
                                               LOCKSTEP_QOS, on_error=self._on_wire_error)
        self._diagnose(0, 'OK', 'started', self._params.to_mapping())

    def _on_wire_error(self, topic: str, error: Exception) -> None:
        self._diagnose(self.get_clock().now().nanoseconds, 'ERROR',
                       f'{topic}: message dropped: {error}', {'topic': topic})

    def _on_apm(self, msg: JointState) -> None:
        t = stamp_ns(msg.header)
        try:
            angle = float(joint_values(msg, 'position', (self._params.joint,))[0])
        except ValueError as exc:
            self._diagnose(t, 'ERROR', f'{APM} at {format_time(t)}: {exc}; taken as missing',
                           {'topic': APM})
            angle = float('nan')
        self._add(APM, t, angle)

    def _on_command(self, msg: Vector3Stamped) -> None:
        self._add(COMMAND, stamp_ns(msg.header), float(vector3_array(msg)[0]))

    def _add(self, topic: str, t_ns: int, value: float) -> None:
        for tick, inputs in self._gate.add(topic, t_ns, value):
            torque = self._controller.step(inputs[APM], inputs[COMMAND])
            self._torque_pub.publish(wire.joint_state(tick, (self._params.joint,),
                                                      effort=[float(torque)], frame_id='apm'))
            c = self._controller
            condition = 'WARN' if (c.saturated or c.held) else 'OK'
            if condition != self._condition:
                self._condition = condition
                what = ('torque saturated' if c.saturated else 'angle missing: torque held'
                        ) if condition == 'WARN' else 'running'
                self._diagnose(tick, condition, what, {'torque_Nm': torque})

    def _diagnose(self, t_ns: int, level: str, message: str, values: dict) -> None:
        self._diag_pub.publish(diagnostic_array(t_ns, NODE_NAME, [(level, 'control', message,
                                                                   values)]))
        log_at(self.get_logger(), level, f'{format_time(t_ns)}: {message}')


def main(args: list[str] | None = None) -> None:
    sys.exit(run_node(MirrorPdNode, args))


if __name__ == '__main__':
    main()
