"""The ``acs`` node: body control torque from the attitude and gyro measurements, in lock-step.

docs/LOCKSTEP.md section 3: a :class:`apcs_common.lockstep.TickGate` over ``sensors/attitude``
and ``sensors/gyro`` with the controller period releases each tick t = n T, in order, once both
messages stamped t have arrived; the node then makes one controller step and publishes one
``acs/torque`` stamped t. Messages off the tick grid or older than the last answered tick are
dropped by the gate. The controller (``apcs_acs.controller``) does all the work; this is the
adapter. See src/apcs_acs/README.md for the I/O and parameter tables.
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import ParameterDescriptor
from sensor_msgs.msg import Imu

from apcs_common.lockstep import TickGate, format_time, period_ns
from apcs_common.ros import wire
from apcs_common.ros.convert import diagnostic_array, stamp_ns
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import run_node

from ..controller import AttitudeController, StepInfo
from ..params import AXES, DEFAULTS, DESCRIPTIONS, UNITS, AcsParams, field_names
from .convert import attitude_rad, rate_rad_s

NODE_NAME = 'acs'
DEFAULT_NAMESPACE = '/apcs'
ATTITUDE, GYRO = 'sensors/attitude', 'sensors/gyro'
TORQUE_FRAME = 'body'


class AcsNode(BusNode):
    """The attitude controller node; keyword arguments go to ``rclpy.node.Node``. The
    namespace is ``/apcs`` unless given or remapped (``-r __ns:=...``)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **{'namespace': DEFAULT_NAMESPACE, **kwargs})
        values = {name: self._declare(name) for name in field_names()}
        self._params = AcsParams.from_mapping(
            values, source=f'parameters of {self.get_fully_qualified_name()}')
        self._controller = AttitudeController(self._params)
        self._gate = TickGate((ATTITUDE, GYRO), period_ns(self._params.period))
        self._status: tuple | None = None

        self._torque_pub = self.create_publisher(Vector3Stamped, 'acs/torque', LOCKSTEP_QOS)
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics',
                                                      DIAGNOSTICS_QOS)
        self.create_reader(Vector3Stamped, ATTITUDE,
                           lambda msg: self._on_input(ATTITUDE, msg, attitude_rad),
                           LOCKSTEP_QOS, on_error=self._on_wire_error)
        self.create_reader(Imu, GYRO, lambda msg: self._on_input(GYRO, msg, rate_rad_s),
                           LOCKSTEP_QOS, on_error=self._on_wire_error)
        text = (f'started: {ATTITUDE} + {GYRO} -> acs/torque every '
                f'{self._params.period:g} s')
        self._report(self.get_clock().now().nanoseconds,
                     [('OK', 'controller', text, self._params.as_mapping())])
        self.get_logger().info(text)

    def _declare(self, name: str):
        unit = UNITS[name]
        descriptor = ParameterDescriptor(
            description=f'{DESCRIPTIONS[name]} [{unit}]' if unit != '1' else DESCRIPTIONS[name],
            additional_constraints=f'unit: {unit}', dynamic_typing=True, read_only=True)
        return self.declare_parameter(name, DEFAULTS[name], descriptor).value

    def _on_wire_error(self, topic: str, error: Exception) -> None:
        text = f'{topic}: message dropped: {error}'
        self.get_logger().error(text)
        self._report(self.get_clock().now().nanoseconds, [('ERROR', topic, text, None)])

    def _on_input(self, topic: str, msg, convert) -> None:
        for t_ns, inputs in self._gate.add(topic, stamp_ns(msg.header), convert(msg)):
            torque = self._controller.step(inputs[ATTITUDE], inputs[GYRO])
            self._torque_pub.publish(wire.vector3_stamped(t_ns, TORQUE_FRAME,
                                                         [float(v) for v in torque]))
            self._report_status(t_ns, self._controller.info)

    def _report_status(self, t_ns: int, info: StepInfo) -> None:
        """A /diagnostics entry each time the set of saturated, holding or coasting axes
        changes (not every tick)."""
        status = tuple(tuple(AXES[i] for i in range(3) if flags[i]) for flags in
                       (info.saturated, info.missing & ~info.coasting, info.coasting))
        if status == self._status:
            return
        first = self._status is None
        self._status = status
        saturated, holding, coasting = status
        if first and not any(status):
            return
        parts = []
        if saturated:
            parts.append(f'torque saturated on {", ".join(saturated)} '
                         f'(limit {list(self._params.torque_limit)} N m)')
        if holding:
            parts.append(f'measurements missing on {", ".join(holding)}: holding the last '
                         'torque')
        if coasting:
            parts.append(f'measurements missing on {", ".join(coasting)} for more than '
                         f'{self._params.max_hold:g} s: coasting (zero torque)')
        text = '; '.join(parts) or 'nominal: no saturation, all measurements present'
        values = {'time': format_time(t_ns), 'saturated': ' '.join(saturated),
                  'holding': ' '.join(holding), 'coasting': ' '.join(coasting)}
        if any(status):
            self.get_logger().warning(f'at {format_time(t_ns)}: {text}')
        else:
            self.get_logger().info(f'at {format_time(t_ns)}: {text}')
        self._report(t_ns, [('WARN' if any(status) else 'OK', 'controller', text, values)])

    def _report(self, t_ns: int, entries) -> None:
        self._diagnostics_pub.publish(diagnostic_array(t_ns, self.get_name(), entries))


def main(args: list[str] | None = None) -> int:
    """Entry point ``apcs-acs``: run the node until Ctrl-C or SIGTERM."""
    return run_node(AcsNode, args)


if __name__ == '__main__':
    sys.exit(main())
