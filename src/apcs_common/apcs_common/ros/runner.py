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
    ensure_dds_environment()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    rclpy.init(args=args)
    node = None
    try:
        try:
            node = factory()
        except ApcsError as exc:
            print(f'[apcs] configuration error: {exc}', file=sys.stderr, flush=True)
            return EXIT_CONFIGURATION
        executor = EventsExecutor()
        executor.add_node(node)
        while rclpy.ok() and getattr(node, 'exit_code', None) is None:
            executor.spin_once(timeout_sec=0.2)
        if rclpy.ok():
            # let DDS deliver the last messages (reliable writers resend until acknowledged)
            deadline = time.monotonic() + LINGER_S
            while rclpy.ok() and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
        return getattr(node, 'exit_code', None) or 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
