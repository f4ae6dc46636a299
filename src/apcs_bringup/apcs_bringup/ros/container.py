"""A component container: several apcs nodes in one process, on one EventsExecutor.

    python -m apcs_bringup.ros.container '[{"name": ..., "component": "pkg.mod:Class", "args": [...]}]'

Each node gets its own ``--ros-args`` (namespace, name, parameters) as in a separate process,
so the composed system computes exactly what the distributed one does: the lock-step rule
orders the computation by message stamps, not by process boundaries. The container exits when
a node sets ``exit_code`` (the dynamics when it finishes), with that status.
"""

from __future__ import annotations

import importlib
import json
import sys
import time

from apcs_common.environment import ensure_dds_environment
from apcs_common.errors import ApcsError
from apcs_common.ros.runner import EXIT_CONFIGURATION, LINGER_S


def load_class(path: str):
    module, _, name = path.partition(':')
    return getattr(importlib.import_module(module), name)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    specs = json.loads(argv[0])
    ensure_dds_environment()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    rclpy.init()
    nodes = []
    try:
        executor = EventsExecutor()
        for spec in specs:
            try:
                node = load_class(spec['component'])(cli_args=spec['args'])
            except ApcsError as exc:
                print(f'[apcs] {spec["name"]}: configuration error: {exc}', file=sys.stderr,
                      flush=True)
                return EXIT_CONFIGURATION
            nodes.append(node)
            executor.add_node(node)

        def finished():
            return next((n.exit_code for n in nodes if getattr(n, 'exit_code', None) is not None),
                        None)
        while rclpy.ok() and finished() is None:
            executor.spin_once(timeout_sec=0.2)
        deadline = time.monotonic() + LINGER_S
        while rclpy.ok() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        return finished() or 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
