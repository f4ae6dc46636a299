"""``main()`` of every apcs node: DDS environment, init, spin, clean shutdown."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

from ..environment import ensure_dds_environment
from ..errors import ApcsError

EXIT_CONFIGURATION = 2
LINGER_S = 0.5


def run_node(factory: Callable, args: list[str] | None = None) -> int:
    """Create the node made by ``factory()`` and spin it on an EventsExecutor until Ctrl-C,
    SIGTERM or until the node asks to stop (``node.exit_code`` set).

    A configuration error at start-up is logged and gives exit status 2.
    """
    return run_nodes([('', factory)], args)


def run_nodes(factories: list[tuple[str, Callable]], args: list[str] | None = None) -> int:
    """Several nodes in one process on one EventsExecutor (a component container): spin until
    one of them sets ``exit_code`` (its status is returned) or Ctrl-C / SIGTERM; then linger so
    that reliable writers deliver their last messages."""
    ensure_dds_environment()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    from .local_bus import current
    bus = current()
    rclpy.init(args=args)
    nodes = []

    def finished():
        return next((n.exit_code for n in nodes if getattr(n, 'exit_code', None) is not None),
                    None)
    try:
        executor = EventsExecutor()
        for label, factory in factories:
            try:
                node = factory()
            except ApcsError as exc:
                where = f'{label}: ' if label else ''
                print(f'[apcs] {where}configuration error: {exc}', file=sys.stderr, flush=True)
                return EXIT_CONFIGURATION
            nodes.append(node)
            executor.add_node(node)
        if bus is None:
            while rclpy.ok() and finished() is None:
                executor.spin_once(timeout_sec=0.2)
        else:
            bus.start()
            while rclpy.ok() and finished() is None:
                if bus.pending():
                    bus.dispatch()
                    executor.spin_once(timeout_sec=0.0)
                else:
                    bus.refresh_matches()      # an outside reader may have joined meanwhile
                    executor.spin_once(timeout_sec=0.2)
        # let DDS deliver the last messages (reliable writers resend until acknowledged)
        deadline = time.monotonic() + LINGER_S
        while rclpy.ok() and time.monotonic() < deadline:
            if bus is not None and bus.pending():
                bus.dispatch()
            executor.spin_once(timeout_sec=0.05)
        return finished() or 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
