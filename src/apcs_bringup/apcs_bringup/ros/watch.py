"""The end of a part of a system that runs without the dynamics (``apcs-launch --only`` of
nodes that do not include it: the dynamics runs in another launch, here or on another host).

    python -m apcs_bringup.ros.watch NAMESPACE NAME [SECONDS]

A hidden node (``NAME``: ``launch.watch_name``, one the dynamics' launch counts as the run's,
``launch.run_nodes``) that publishes and subscribes nothing: it exits with status 0 once a
``/clock`` publisher (the dynamics') has been seen and then has been gone for SECONDS (default
1): the dynamics has ended, so the run is over and apcs-launch stops the part's nodes. apcs-launch
starts it before the part's nodes: the dynamics does not leave t = 0 before it has their
outputs, so its /clock is seen. It waits as long as it takes for the dynamics to appear (its
other launch may start later); Ctrl-C or SIGTERM stops it as any node.
"""

from __future__ import annotations

import signal
import sys
import time

from ..launch import READY

GONE_S = 1.0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    namespace, name = argv[0], argv[1]
    gone_s = float(argv[2]) if len(argv) > 2 else GONE_S
    # apcs-launch starts it with SIGINT and SIGTERM blocked (as the nodes): a stop that came
    # while Python started waits for this handler, and ends it quietly while rclpy loads
    for number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(number, lambda *_: sys.exit(0))
    signal.pthread_sigmask(signal.SIG_UNBLOCK, (signal.SIGINT, signal.SIGTERM))
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=[])
    node = rclpy.create_node(name, namespace=namespace)
    seen = False
    since: float | None = None
    print(READY, flush=True)          # apcs-launch starts the part's nodes after this line
    try:
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
            present = node.count_publishers('/clock') > 0
            if present:
                if not seen:
                    print('the dynamics is there (/clock)', flush=True)
                seen, since = True, None
            elif seen:
                since = since if since is not None else time.monotonic()
                if time.monotonic() - since >= gone_s:
                    print('the dynamics has ended (/clock gone)', flush=True)
                    return 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
