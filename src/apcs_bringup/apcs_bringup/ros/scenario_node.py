"""The scenario node: publishes disturbance/torque and adcs/command on every tick of /clock.

Lock-step (docs/LOCKSTEP.md section 3) with /clock as its only input: at each tick t of its
period it publishes both topics stamped t with the scenario's value at t.
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import ParameterDescriptor
from rosgraph_msgs.msg import Clock

from apcs_common.errors import ConfigurationError
from apcs_common.lockstep import TickGate, period_ns
from apcs_common.ros import wire
from apcs_common.ros.convert import diagnostic_array, stamp_ns, time_ns
from apcs_common.ros.local_bus import BusNode
from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from apcs_common.ros.runner import run_node

from ..scenario import load_scenario


class ScenarioNode(BusNode):
    def __init__(self, **kwargs):
        super().__init__('scenario', **kwargs)
        path = self.declare_parameter(
            'scenario_file', '', ParameterDescriptor(description='scenario file (YAML)')).value
        if not path:
            raise ConfigurationError('parameter scenario_file is empty; expected a path')
        self._scenario = load_scenario(path)
        tick_topic = self.declare_parameter('tick_topic', '/clock', ParameterDescriptor(
            description="topic it ticks on: '/clock' or a truth topic (Vector3Stamped)")).value
        self._gate = TickGate(['tick'], period_ns(self._scenario.period, name='period'))
        self._pubs = {topic: self.create_publisher(Vector3Stamped, topic, LOCKSTEP_QOS)
                      for topic in ('disturbance/torque', 'adcs/command')}
        if tick_topic == '/clock':
            self.create_reader(Clock, '/clock', lambda m: self._on_tick(time_ns(m.clock)),
                               LOCKSTEP_QOS)
        else:
            self.create_reader(Vector3Stamped, tick_topic, lambda m: self._on_tick(
                stamp_ns(m.header)), LOCKSTEP_QOS)
        diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        diagnostics.publish(diagnostic_array(0, self.get_name(), [
            ('OK', 'started', f'scenario {self._scenario.name}: '
             f'{len(self._scenario.events)} events, period {self._scenario.period:g} s', {})]))

    def _on_tick(self, t: int) -> None:
        for tick, _ in self._gate.add('tick', t, None):
            for topic, pub in self._pubs.items():
                frame = 'body' if topic == 'disturbance/torque' else 'beam'
                value = self._scenario.value(topic, tick)
                pub.publish(wire.vector3_stamped(tick, frame, [float(v) for v in
                                                               (*value, 0.0)[:3]]))


def main(args=None) -> int:
    return run_node(ScenarioNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
