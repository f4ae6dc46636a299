"""apcs-replay: publish a bag's topics with their recorded timing.

    apcs-replay BAG [--rate 1.0] [--topics T1,T2] [--remap FROM:=TO] [--no-clock] [--ros-args ...]

Messages are published serialised, unchanged, in bag order, paced so that bag time runs
``--rate`` times faster than the wall clock (``--rate 0``: as fast as possible), with
``/clock`` from the bag unless ``--no-clock`` (the bag's own /clock messages, or, when /clock
is not among the replayed topics, one /clock per distinct bag timestamp). The lock-step QoS
is used, so a node written to docs/LOCKSTEP.md consumes a replay exactly as a live run. The
node (``replay``) takes ROS arguments as any node (``--ros-args -r __ns:=/x``) and declares no
parameters. Ctrl-C or SIGTERM stops it as they stop a node (``runner.StopSignals``): the
replay ends between two messages, says how many it published, and exits 0.

At the end it waits 0.5 s (a reader matching late still gets the writers' history: the QoS
is TRANSIENT_LOCAL), then until every reader matched has acknowledged every message (the
reliable writers' ``wait_for_all_acked``), at most ``ACKED_S``, before its writers go: a
writer that is gone delivers nothing more, and a reader on a loaded machine can be some way
behind. A reader acknowledges at the writer's next heartbeat (Fast DDS: every 3 s), so the
end takes up to about 3 s. The topics of readers that have not acknowledged by then are named
on standard error.

``/tf`` and ``/tf_static``, which the recorder writes (tf2_msgs/msg/TFMessage, docs/BAGS.md),
cannot be published where tf2_msgs cannot be imported (no PyPI wheel): replaying every topic
then leaves them out, saying so; naming them in ``--topics`` is refused as any such type.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import time

from apcs_common.cliargs import entry_point, nonnegative_float, topic_names
from apcs_common.environment import ensure_dds_environment
from apcs_common.errors import ApcsError
from apcs_common.rosargs import split
from apcs_common.ros.runner import StopSignals
from apcs_common.rosnames import topic_problem

from ..bag import BagError, checked, iter_raw
from ..topics import TF_TOPICS


STOP_POLL_S = 0.1          # [s] wall: how often a wait looks for Ctrl-C / SIGTERM
ACKED_S = 10.0             # [s] wall: at most this long for the readers to acknowledge the end


def message_class(msgtype: str):
    """The Python message class of ``msgtype`` (``pkg/msg/Name``).

    Raises:
        BagError: no such message package or type here.
    """
    package, sep, name = msgtype.partition('/msg/')
    try:
        if not (package and sep and name):
            raise ImportError('not of the form pkg/msg/Name')
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError) as exc:
        raise BagError(f'message type {msgtype!r} cannot be imported here ({exc})') from None


def replay(bag: str, rate: float, topics: list[str] | None, remap: dict[str, str],
           clock: bool, start_delay: float = 1.0, ros_args: list[str] | None = None) -> int:
    # the bag checked whole, and every type found, before ROS starts
    checked_bag = checked(bag)
    missing = sorted(set(topics or ()) - set(checked_bag.topics))
    if missing:
        raise BagError(f'{bag}: no topic(s) {missing}; the bag has '
                       f'{sorted(checked_bag.topics)}')
    classes = {}
    left_out = []              # the recorder's tf topics, when every topic is replayed
    for name, topic in checked_bag.topics.items():
        if topics is None or name in topics:
            try:
                classes[topic.msgtype] = message_class(topic.msgtype)
            except BagError as exc:
                if topics is None and TF_TOPICS.get(name) == topic.msgtype:
                    left_out.append(name)
                    continue
                raise BagError(f'{bag}: topic {name!r}: {exc}') from None
    selected = topics
    if left_out:
        print(f'apcs-replay: not replaying {", ".join(left_out)}: {TF_TOPICS[left_out[0]]} '
              'cannot be imported here (tf2_msgs has no PyPI wheel)', file=sys.stderr)
        selected = [name for name in checked_bag.topics if name not in left_out]
    ensure_dds_environment()
    with StopSignals() as stop:
        return _publish(checked_bag, bag, classes, rate, topics, remap, clock, start_delay,
                        ros_args, stop, selected)


def _publish(checked_bag, bag: str, classes: dict, rate: float, topics: list[str] | None,
             remap: dict[str, str], clock: bool, start_delay: float,
             ros_args: list[str] | None, stop: StopSignals,
             selected: list[str] | None) -> int:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from rosgraph_msgs.msg import Clock

    from apcs_common.ros.convert import time_msg
    from apcs_common.ros.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS

    from rclpy.impl.implementation_singleton import rclpy_implementation
    try:
        rclpy.init(args=['apcs-replay', *(ros_args or [])],
                   signal_handler_options=SignalHandlerOptions.NO if stop.active else None)
    except rclpy_implementation.RCLError as exc:
        raise ApcsError(f'ROS could not start: {" ".join(str(exc).split())}') from None
    node = rclpy.create_node('replay')
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def wait(seconds: float) -> None:
        """Sleep, serving the node's services (parameters) meanwhile, until a stop."""
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0 and stop.received is None:
            executor.spin_once(timeout_sec=min(left, STOP_POLL_S))
    count = 0
    try:
        publishers = {}
        clock_pub = node.create_publisher(Clock, '/clock', LOCKSTEP_QOS) if clock else None
        wall0 = None
        last_clock = -1
        for topic, msgtype, stamp, data in iter_raw(checked_bag, selected):
            if stop.received is not None:
                break
            if topic == '/clock' and clock_pub is not None:
                publisher = clock_pub
            else:
                name = remap.get(topic, topic)
                publisher = publishers.get(name)
                if publisher is None:
                    qos = DIAGNOSTICS_QOS if topic == '/diagnostics' else LOCKSTEP_QOS
                    publisher = node.create_publisher(classes[msgtype], name, qos)
                    publishers[name] = publisher
            if wall0 is None:
                wait(start_delay)                # let readers match before the first message
                wall0 = time.monotonic() - stamp * 1e-9 / rate if rate > 0 else 0.0
            if rate > 0:
                delay = wall0 + stamp * 1e-9 / rate - time.monotonic()
                if delay > 0:
                    wait(delay)
            if stop.received is not None:
                break
            if clock_pub is not None and topic != '/clock' and stamp > last_clock \
                    and '/clock' not in (topics or ['/clock']):
                clock_pub.publish(Clock(clock=time_msg(stamp)))
            if topic == '/clock':
                last_clock = stamp
            publisher.publish(bytes(data))
            count += 1
        wait(0.5)                                 # a reader that matches only now
        writers = dict(publishers)
        if clock_pub is not None:
            writers['/clock'] = clock_pub
        _await_acknowledgements(writers, wait, stop)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    if stop.received is not None:
        print(f'apcs-replay: stopped ({signal.Signals(stop.received).name}): published {count} '
              f'messages from {bag}', flush=True)
    else:
        print(f'apcs-replay: published {count} messages from {bag}', flush=True)
    return 0


def _await_acknowledgements(writers: dict, wait, stop: StopSignals) -> None:
    """Until every matched reader has acknowledged every message of ``writers`` (topic ->
    publisher), at most ACKED_S, or a stop; the topics still unacknowledged then are named."""
    from rclpy.duration import Duration
    now = Duration(nanoseconds=0)
    deadline = time.monotonic() + ACKED_S
    pending = list(writers)
    while True:
        pending = [topic for topic in pending if not writers[topic].wait_for_all_acked(now)]
        if not pending or stop.received is not None or time.monotonic() >= deadline:
            break
        wait(STOP_POLL_S)
    if pending and stop.received is None:
        print(f'apcs-replay: warning: a reader of {", ".join(pending)} had not acknowledged '
              f'every message {ACKED_S:g} s after the last one; it may miss the last ones',
              file=sys.stderr, flush=True)


def _remap_rule(text: str) -> tuple[str, str]:
    """FROM:=TO: a topic of the bag (absolute) and the name to publish it under."""
    source, sep, target = text.partition(':=')
    if not (source and sep and target):
        raise argparse.ArgumentTypeError(f'{text!r}: expected FROM:=TO')
    topic_names(source)
    problem = topic_problem(target, '/', 'replay')
    if problem is not None:
        raise argparse.ArgumentTypeError(f'{text!r}: the topic name {target!r} {problem}')
    return source, target


@entry_point('apcs-replay')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='apcs-replay', description=__doc__.split('\n')[0],
        epilog="The node 'replay' declares no ROS parameters: these options configure it. "
        'ROS arguments follow them: --ros-args -r __ns:=NAMESPACE ...')
    parser.add_argument('bag', help='bag folder')
    parser.add_argument('--rate', type=nonnegative_float, default=1.0,
                        help='bag seconds per wall second (0: as fast as possible)')
    parser.add_argument('--topics', type=topic_names,
                        help='comma-separated topics to replay (default: all)')
    parser.add_argument('--remap', action='append', default=[], metavar='FROM:=TO',
                        type=_remap_rule, help='publish topic FROM of the bag as TO')
    parser.add_argument('--no-clock', action='store_true', help='do not publish /clock')
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(split(argv)[0])       # the ROS arguments are rcl's
    remap = dict(args.remap)
    try:
        return replay(args.bag, args.rate, args.topics, remap, not args.no_clock,
                      ros_args=argv)
    except (ApcsError, BagError) as exc:
        print(f'apcs-replay: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 0


if __name__ == '__main__':
    sys.exit(main())
