"""The thin rclpy adapter of a node core (``apcs_common.core``): one class for every apcs node.

``CoreNode`` declares the core's parameters as ROS parameters (read-only, any type: the core
validates, so an integer where a double is expected is accepted), subscribes raw to the core's
inputs with the lock-step QoS, publishes what the core returns (CDR bytes as they are; a
``Diagnostic`` as a DiagnosticArray on ``/diagnostics``, also logged at its level; a ``Log``
in the log), calls the core's ``poll`` on a steady-clock timer, and leaves the process's spin
(``runner.run_nodes``) once the core sets ``exit_code``. Everything else is the core's.
"""

from __future__ import annotations

import functools
import importlib
import time
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType

from ..core import Core, Diagnostic, diagnostic_bytes
from ..lockstep import Log
from ..params import plain
from .local_bus import BusNode
from .log import log_at
from .qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from .runner import run_node


@functools.cache
def message_class(type_name: str):
    """The rclpy message class of 'package/msg/Name'."""
    package, _, name = type_name.partition('/msg/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class NodeParameters:
    """A parameter source (``apcs_common.params``) that declares ROS parameters on a node."""

    def __init__(self, node):
        self._node = node

    def get(self, name: str, default: Any, description: str = '', unit: str = '') -> Any:
        text = f'{description} [{unit}]' if unit else description
        descriptor = ParameterDescriptor(description=text, read_only=True, dynamic_typing=True,
                                         additional_constraints=f'unit: {unit}' if unit else '')
        default = list(default) if isinstance(default, tuple) else default
        return plain(self._node.declare_parameter(name, default, descriptor).value)


class CoreNode(BusNode):
    """A node that is its core. Subclasses set ``CORE`` (the core class) and, for the nodes
    of the ``/apcs`` namespace by default, ``NAMESPACE``; ``make_core`` may pass the core
    more than its parameters."""

    CORE: type[Core] = Core
    NAMESPACE: str | None = None

    def __init__(self, **kwargs):
        if self.NAMESPACE is not None:
            kwargs = {'namespace': self.NAMESPACE, **kwargs}
        super().__init__(self.CORE.NAME, **kwargs)
        self.core = self.make_core(NodeParameters(self))
        self._pubs = {topic: self.create_publisher(message_class(kind), topic, LOCKSTEP_QOS)
                      for topic, kind in self.core.outputs.items()}
        self._diagnostics = self.create_publisher(message_class(
            'diagnostic_msgs/msg/DiagnosticArray'), '/diagnostics', DIAGNOSTICS_QOS)
        for topic, kind in self.core.inputs.items():
            self.create_subscription(message_class(kind), topic,
                                     functools.partial(self._on_message, topic),
                                     LOCKSTEP_QOS, raw=True)
        if self.core.poll_period is not None:
            self.create_timer(self.core.poll_period, self._on_poll,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.emit(self.core.start(time.monotonic()))

    def make_core(self, params: NodeParameters) -> Core:
        return self.CORE(params, name=self.get_name(), namespace=self.get_namespace())

    @property
    def exit_code(self) -> int | None:
        return self.core.exit_code

    def _on_message(self, topic: str, data: bytes) -> None:
        self.emit(self.core.receive(topic, data, time.monotonic()))

    def _on_poll(self) -> None:
        if self.core.exit_code is None:
            self.emit(self.core.poll(time.monotonic()))

    def emit(self, items) -> None:
        """Publish and log what the core returned, in order."""
        for item in items:
            if type(item) is tuple:
                self.publish(*item)
            elif isinstance(item, Diagnostic):
                self._diagnostics.publish(diagnostic_bytes(self.get_name(), item))
                if item.log:
                    log_at(self.get_logger(), item.level, item.message)
            elif isinstance(item, Log):
                log_at(self.get_logger(), item.level, item.text)

    def publish(self, topic: str, data: bytes) -> None:
        publisher = self._pubs.get(topic)
        if publisher is None:
            self.get_logger().error(f'the core published on {topic!r}, which is not one of its '
                                    f'outputs {sorted(self._pubs)}; dropped')
            return
        publisher.publish(data)


def main_of(node_class: type[CoreNode]):
    """The ``main()`` of a node's console script."""
    def main(args: list[str] | None = None) -> int:
        return run_node(node_class, args)
    return main
