"""The ``adcs`` node: APM torques from the RF sensor and the APM angle sensor, in lock-step.

Subscribes ``sensors/rf``, ``sensors/apm`` and ``adcs/command``; publishes ``adcs/torque`` and
``/diagnostics``. docs/LOCKSTEP.md section 3: a TickGate over the three inputs releases each
tick t = n T once all three have their message stamped t; the node then makes one controller
step and publishes one torque stamped t. A malformed sensors/apm message (joint missing) counts
as a missing measurement (the controller holds its torque) and is reported as an ERROR.
"""

from __future__ import annotations

import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import ParameterDescriptor
from sensor_msgs.msg import JointState

from apcs_common.lockstep import TickGate, format_time, period_ns
from apcs_common.ros.convert import diagnostic_array, stamp_ns
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.log import log_at
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import run_node

from ..controller import AdcsController
from ..params import AXES, DEFAULTS, DESCRIPTIONS, NODE_NAME, UNITS, AdcsParams
from .convert import apm_angles, beam_xy, torque_message

RF, APM, COMMAND = 'sensors/rf', 'sensors/apm', 'adcs/command'
DEFAULT_NAMESPACE = '/apcs'


class AdcsNode(BusNode):
    """Thin adapter around :class:`apcs_adcs.controller.AdcsController`; keyword arguments
    go to ``rclpy.node.Node`` (e.g. ``cli_args`` in a component container). The namespace is
    ``/apcs`` unless given or remapped (``-r __ns:=...``)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **{'namespace': DEFAULT_NAMESPACE, **kwargs})
        values = {}
        for name, default in DEFAULTS.items():
            descriptor = ParameterDescriptor(
                description=f'{DESCRIPTIONS[name]} [{UNITS[name]}]',
                additional_constraints=f'unit: {UNITS[name]}', read_only=True,
                dynamic_typing=True)
            values[name] = self.declare_parameter(name, default, descriptor).value
        self._params = AdcsParams.from_mapping(values, where=f'{NODE_NAME} parameters')
        self._controller = AdcsController(self._params)
        self._gate = TickGate((RF, APM, COMMAND), period_ns(self._params.period))
        self._condition = ('OK', 'running')
        self._torque_pub = self.create_publisher(JointState, 'adcs/torque', LOCKSTEP_QOS)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self._rf_sub = self.create_reader(Vector3Stamped, RF, self._on_rf, LOCKSTEP_QOS,
                                          on_error=self._on_wire_error)
        self._apm_sub = self.create_reader(JointState, APM, self._on_apm, LOCKSTEP_QOS,
                                           on_error=self._on_wire_error)
        self._command_sub = self.create_reader(Vector3Stamped, COMMAND, self._on_command,
                                               LOCKSTEP_QOS, on_error=self._on_wire_error)
        self._diagnose(0, 'OK', 'started', self._params.to_mapping())
        self.get_logger().info(f'adcs: period {self._params.period} s, inputs {RF}, {APM}, '
                               f'{COMMAND}; output adcs/torque')

    def _on_wire_error(self, topic: str, error: Exception) -> None:
        self._diagnose(self.get_clock().now().nanoseconds, 'ERROR',
                       f'{topic}: message dropped: {error}', {'topic': topic})

    def _on_rf(self, msg: Vector3Stamped) -> None:
        self._add(RF, stamp_ns(msg.header), beam_xy(msg))

    def _on_command(self, msg: Vector3Stamped) -> None:
        self._add(COMMAND, stamp_ns(msg.header), beam_xy(msg))

    def _on_apm(self, msg: JointState) -> None:
        t = stamp_ns(msg.header)
        try:
            angles = apm_angles(msg)
        except ValueError as exc:
            self._diagnose(t, 'ERROR', f'{APM} at {format_time(t)}: {exc}; taken as missing',
                           {'topic': APM, 'stamp_ns': t})
            angles = np.full(len(AXES), np.nan)
        self._add(APM, t, angles)

    def _add(self, topic: str, t_ns: int, value: np.ndarray) -> None:
        for tick, inputs in self._gate.add(topic, t_ns, value):
            torque = self._controller.step(inputs[RF], inputs[APM], inputs[COMMAND])
            self._torque_pub.publish(torque_message(tick, torque))
            self._report(tick)

    def _report(self, t_ns: int) -> None:
        """Diagnostics when the controller's condition changes (not on every tick)."""
        status = self._controller.status
        if status.coasting:
            condition = ('ERROR', 'measurements missing longer than max_hold: zero torque')
        elif status.held:
            condition = ('WARN', 'measurements missing (non-finite): last torque held')
        elif status.saturated.any():
            axes = [a for a, s in zip(AXES, status.saturated) if s]
            condition = ('WARN', f'torque saturated on {axes}')
        else:
            condition = ('OK', 'running')
        if status.command_ignored:
            self._diagnose(t_ns, 'WARN', f'{COMMAND} at {format_time(t_ns)} not finite; '
                           'previous command kept', {'stamp_ns': t_ns})
        if condition != self._condition:
            self._condition = condition
            self._diagnose(t_ns, *condition, {'stamp_ns': t_ns,
                                              'torque_Nm': list(self._controller.state.torque)})

    def _diagnose(self, t_ns: int, level: str, message: str, values: dict) -> None:
        self._diag_pub.publish(diagnostic_array(t_ns, NODE_NAME, [(level, 'control', message,
                                                                   values)]))
        log_at(self.get_logger(), level, f'{format_time(t_ns)}: {message}')


def main(args: list[str] | None = None) -> None:
    sys.exit(run_node(AdcsNode, args))


if __name__ == '__main__':
    main()
