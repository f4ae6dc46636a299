"""The thin rclpy adapter of a node core (``apcs_common.core``): one class for every apcs node.

``CoreNode`` declares the core's parameters as ROS parameters (read-only, any type: each
declaration's rule checks the value, ``apcs_common.params.Rule``, so an integer where a double
is expected is accepted), refuses a parameter given to the node (``-p``, a params file) that
its core does not declare, naming the closest declared name, subscribes raw to the core's
inputs with the lock-step QoS, publishes what the core returns (CDR bytes as they are; a
``Diagnostic`` as a DiagnosticArray on ``/diagnostics``, also logged at its level; a ``Log``
in the log; the latest statuses again at each whole second of simulated time,
``core.StatusBoard``), calls the core's ``poll`` on a steady-clock timer, and leaves the
process's spin (``runner.run_nodes``) once the core sets ``exit_code``. A core that refuses
its parameters raises ``runner.NodeConfigurationError`` (the runner logs it through the
node's logger, so /rosout has it). ``main_of`` gives the console script, with ``--help``
from the core's own declarations (``apcs_common.nodehelp``). Everything else is the core's.
"""

from __future__ import annotations

import functools
import importlib
import time
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType

from ..core import Core, Diagnostic, StatusBoard, diagnostic_bytes
from ..errors import ApcsError
from ..lockstep import Log
from ..nodehelp import NodeHelp
from ..params import ROS_KEYS, Declared, Rule, check_unknown
from .local_bus import BusNode
from .log import log_at
from .qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from .runner import NodeConfigurationError, run_node


@functools.cache
def message_class(type_name: str):
    """The rclpy message class of 'package/msg/Name'."""
    package, _, name = type_name.partition('/msg/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class NodeParameters:
    """A parameter source (``apcs_common.params``) that declares ROS parameters on a node."""

    def __init__(self, node):
        self._node = node
        self._declared: list[str] = []

    def get(self, name: str, default: Any, description: str = '', unit: str = '',
            kind: str = '', rule: Rule | None = None) -> Any:
        text = f'{description} [{unit}]' if unit else description
        declared = Declared(name, default, description, unit, kind, rule)
        kind = declared.type
        constraints = [f'type: {kind}' + (' (an integer is accepted)' if 'double' in kind
                                          else '')]
        if unit:
            constraints.append(f'unit: {unit}')
        if declared.expected:
            constraints.append(f'accepts: {declared.expected}')
        descriptor = ParameterDescriptor(description=text, read_only=True, dynamic_typing=True,
                                         additional_constraints='; '.join(constraints))
        default = list(default) if isinstance(default, tuple) else default
        self._declared.append(name)
        return declared.check(self._node.declare_parameter(name, default, descriptor).value)

    def check_unknown(self) -> None:
        """Refuse a parameter the node was given (``-p``, a params file) that its core does
        not declare and that is not one of ROS's own (``params.ROS_KEYS``, as without ROS),
        naming the closest declared name."""
        node = self._node
        # rclpy keeps the values given to this node (its -p and params-file sections) in
        # _parameter_overrides, and has no public accessor for them (rclpy 7, Jazzy)
        given = getattr(node, '_parameter_overrides', {})
        known = set(self._declared) | ROS_KEYS
        check_unknown(node.get_name(), [name for name in given if name not in known],
                      self._declared)


class CoreNode(BusNode):
    """A node that is its core. Subclasses set ``CORE`` (the core class) and, for the nodes
    of the ``/apcs`` namespace by default, ``NAMESPACE``; ``make_core`` may pass the core
    more than its parameters."""

    CORE: type[Core] = Core
    NAMESPACE: str | None = None
    SUMMARY = ''                # one paragraph for --help (default: the class's docstring)
    NOTES = ''                  # more for --help (e.g. parameters that depend on others)

    def __init__(self, **kwargs):
        if self.NAMESPACE is not None:
            kwargs = {'namespace': self.NAMESPACE, **kwargs}
        super().__init__(self.CORE.NAME, **kwargs)
        params = NodeParameters(self)
        try:
            self.core = self.make_core(params)
            params.check_unknown()
        except ApcsError as exc:
            raise NodeConfigurationError(self, exc) from None
        self._board = StatusBoard(self.get_name(), self.core.outputs)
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
        """Publish and log what the core returned, in order; then the latest statuses if a
        whole second of simulated time has passed."""
        for item in items:
            if type(item) is tuple:
                self.publish(*item)
            elif isinstance(item, Diagnostic):
                self._diagnostics.publish(diagnostic_bytes(self.get_name(), item))
                if item.log:
                    log_at(self.get_logger(), item.level, item.message)
            elif isinstance(item, Log):
                log_at(self.get_logger(), item.level, item.text)
        statuses = self._board.after(items)
        if statuses is not None:
            self._diagnostics.publish(statuses)

    def publish(self, topic: str, data: bytes) -> None:
        publisher = self._pubs.get(topic)
        if publisher is None:
            self.get_logger().error(f'the core published on {topic!r}, which is not one of its '
                                    f'outputs {sorted(self._pubs)}; dropped')
            return
        publisher.publish(data)


def node_help(node_class: type[CoreNode]) -> NodeHelp:
    """What ``--help`` says of a core node: its parameters are those its core declares (the
    core's constructor, called as the node calls it, with a recording source)."""
    core = node_class.CORE
    summary = node_class.SUMMARY or ' '.join(
        (node_class.__doc__ or core.__doc__ or '').strip().split('\n\n')[0].split())
    return NodeHelp(summary, core.NAME, node_class.NAMESPACE or '/',
                    lambda params, name, namespace: core(params, name=name,
                                                         namespace=namespace),
                    node_class.NOTES)


def main_of(node_class: type[CoreNode]):
    """The ``main()`` of a node's console script (``main.node_help``: its ``--help``)."""
    def main(args: list[str] | None = None) -> int:
        return run_node(node_class, args, node_help=main.node_help)
    main.node_help = node_help(node_class)
    return main
