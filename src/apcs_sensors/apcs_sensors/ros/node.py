"""The ``sensors`` node: hosts a group of sensors, each answering the ticks of its truth topic.

Each sensor subscribes to its ``truth/*`` topic, stores every truth sample (also between
ticks) in its model, and at each tick of its period, once the truth stamped with the tick has
arrived, publishes one measurement stamped with the tick on ``sensors/*`` (docs/LOCKSTEP.md
section 3). The model (``apcs_sensors.model``) does all the work; this is the adapter.
"""

from __future__ import annotations

import sys
from typing import Any, NamedTuple

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterDescriptor

from apcs_common.lockstep import format_time
from apcs_common.ros.convert import diagnostic_array, stamp_ns
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import run_node

from ..errors import ParameterError
from ..kinds import DEFAULT_SENSORS, KINDS, SensorKind, kind_named
from ..model import Measurement, SensorModel
from ..params import AXIS_UNIT, PARAMETERS, describe, flat_values, params_from_values
from .convert import CODECS, Codec

NODE_NAME = 'sensors'
DEFAULT_NAMESPACE = '/apcs'


class Channel(NamedTuple):
    """One hosted sensor: its kind, message codec, model and publisher."""

    kind: SensorKind
    codec: Codec
    model: SensorModel
    publisher: Any


class SensorsNode(BusNode):
    """The sensors named by the parameter ``sensors``, with parameters ``<sensor>.<name>``.

    Keyword arguments go to ``rclpy.node.Node`` (e.g. ``cli_args`` from a component
    container); the namespace is ``/apcs`` unless given or remapped (``-r __ns:=...``).
    """

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **{'namespace': DEFAULT_NAMESPACE, **kwargs})
        names = self._declare('sensors', list(DEFAULT_SENSORS), '',
                              f'sensors hosted by this node, some of {list(KINDS)}',
                              'distinct names, at least one')
        names = [names] if isinstance(names, str) else list(names)
        if not names or len(set(names)) != len(names):
            raise ParameterError(f'sensors = {names!r}: expected distinct names, at least one, '
                                 f'of {list(KINDS)}')
        models = {}
        for name in names:
            kind = kind_named(name)
            params = params_from_values(kind.defaults, self._declare_sensor(kind))
            models[name] = SensorModel(params)

        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics',
                                                      DIAGNOSTICS_QOS)
        self._channels: list[Channel] = []
        self._truth_errors: dict[str, str] = {}   # sensor -> error of its last truth message
        for name, model in models.items():
            codec = CODECS[name]
            channel = Channel(kind_named(name), codec, model, self.create_publisher(
                codec.output_type, codec.output_topic, LOCKSTEP_QOS))
            self._channels.append(channel)
            self.create_reader(codec.truth_type, codec.truth_topic,
                               lambda msg, c=channel: self._on_truth(c, msg), LOCKSTEP_QOS,
                               on_error=self._on_wire_error)
        self._report(self.get_clock().now().nanoseconds, [
            ('OK', c.kind.name, f'started: {c.codec.truth_topic} -> {c.codec.output_topic}',
             describe(c.model.params)) for c in self._channels])
        self.get_logger().info(f'sensors {names} started')

    def _declare(self, name: str, default, unit: str, description: str, constraint: str):
        descriptor = ParameterDescriptor(
            description=f'{description} [{unit}]' if unit else description,
            additional_constraints=constraint, dynamic_typing=True, read_only=True)
        return self.declare_parameter(name, default, descriptor).value

    def _declare_sensor(self, kind: SensorKind) -> dict[str, Any]:
        defaults = flat_values(kind.defaults)
        axes = ', '.join(kind.axes)
        values = {}
        for spec in PARAMETERS:
            unit = kind.unit if spec.unit == AXIS_UNIT else spec.unit
            values[spec.name] = self._declare(
                f'{kind.name}.{spec.name}', defaults[spec.name], unit,
                f'{kind.title} ({axes}): {spec.description}', spec.constraint)
        return values

    def _on_wire_error(self, topic: str, error: Exception) -> None:
        text = f'{self.resolve_topic_name(topic)}: message dropped: {error}'
        self.get_logger().error(text)
        self._report(self.get_clock().now().nanoseconds, [('ERROR', topic, text, None)])

    def _on_truth(self, channel: Channel, msg) -> None:
        t_ns = stamp_ns(msg.header)
        name = channel.kind.name
        try:
            truth = channel.codec.truth(msg)
            self._truth_errors.pop(name, None)
        except ValueError as exc:
            truth = np.full(channel.kind.size, np.nan)
            if self._truth_errors.get(name) != str(exc):  # report once, not every message
                self._truth_errors[name] = str(exc)
                text = (f'{channel.codec.truth_topic} stamped {format_time(t_ns)}: {exc}; '
                        'taken as NaN')
                self.get_logger().error(text)
                self._report(t_ns, [('ERROR', name, text, None)])
        for measurement in channel.model.receive(t_ns, truth):
            channel.publisher.publish(channel.codec.output(measurement, channel.model.params))
            if measurement.changed:
                self._report_faults(channel, measurement)

    def _report_faults(self, channel: Channel, m: Measurement) -> None:
        active = sorted(fault.value for fault in m.faults)
        text = f'faults active: {", ".join(active)}' if active else 'no fault active'
        line = f'{channel.kind.name} at {format_time(m.t_ns)}: {text}'
        if active:
            self.get_logger().warning(line)
        else:
            self.get_logger().info(line)
        self._report(m.t_ns, [('WARN' if active else 'OK', channel.kind.name, text,
                               {'time': format_time(m.t_ns), 'faults': ' '.join(active)})])

    def _report(self, t_ns: int, entries) -> None:
        self._diagnostics_pub.publish(diagnostic_array(t_ns, self.get_name(), entries))


def main(args: list[str] | None = None) -> int:
    """Entry point ``apcs-sensors``: run the node until Ctrl-C or SIGTERM."""
    return run_node(SensorsNode, args)


if __name__ == '__main__':
    sys.exit(main())
