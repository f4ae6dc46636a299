"""``main()`` of every apcs node: ``--help``, DDS environment, init, spin, clean shutdown.

- ``-h`` / ``--help`` (among the program's arguments, not the ROS ones) prints the node's help
  (``apcs_common.nodehelp``: usage and every parameter its core declares) and exits 0, before
  the DDS environment is set or rclpy initialised.
- The ROS arguments go through ``apcs_common.rosargs.normalised`` (the integers of a list of
  floats written as floats, which rcl would refuse) before rcl reads them; arguments rcl still
  refuses give a one-line error and exit status 2.
- A node whose parameters are refused (``NodeConfigurationError``) logs the error through its
  own rclpy logger, so that /rosout carries it as well as the console, keeps its /rosout
  writer up until a reader has had time to take it (at most ``ROSOUT_LINGER_S``), and the
  process exits with status 2.
- SIGINT (Ctrl-C) and SIGTERM only ask the process to stop (``StopSignals``: rclpy's own
  handlers are off): the spin loop sees the request between callbacks, lingers so that
  reliable writers deliver their last messages, destroys the nodes and exits 0. A signal
  therefore never raises inside a callback (a KeyboardInterrupt in a publish logged "[FATAL]
  Exception in 'subscriptions' callback" and a traceback) nor during start-up.
- An error of apcs raised while the nodes spin or are destroyed (the recorder's bag writer
  failed, or stalled after a stop: ``apcs_bags.writer_process``) ends the process with one
  line ``[apcs] error: ...`` on stderr and exit status 1, never a traceback.
"""

from __future__ import annotations

import signal
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

from ..environment import ensure_dds_environment
from ..errors import ApcsError, ConfigurationError
from ..nodehelp import NodeHelp
from ..nodehelp import text as help_text
from ..rosargs import normalised, split, wants_help

EXIT_CONFIGURATION = 2
EXIT_FAILED = 1             # an error of a node while it ran (its line on stderr)
LINGER_S = 0.5
# A refused node waits at most ROSOUT_LINGER_S for a /rosout reader, and ROSOUT_DELIVERY_S once
# one is there (the writer is reliable and transient local). Discovery of a reader took more
# than 2 s once on an otherwise idle CI machine (a fresh process among seven starting at once):
# the bounds leave room for a stalled machine; a node with a reader exits within about 1 s.
ROSOUT_LINGER_S = 5.0
ROSOUT_DELIVERY_S = 1.0


class StopSignals:
    """While active (``with StopSignals() as stop``), SIGINT and SIGTERM set ``stop.received``
    (the signal's number) instead of raising KeyboardInterrupt or shutting rclpy down; the
    previous handlers come back on exit. Outside the main thread (where Python cannot take
    signals) it does nothing and ``active`` is False."""

    NUMBERS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.received: int | None = None
        self.active = threading.current_thread() is threading.main_thread()
        self._previous: dict = {}

    def __enter__(self) -> StopSignals:
        if self.active:
            self._previous = {number: signal.signal(number, self._on_signal)
                              for number in self.NUMBERS}
            # apcs-launch starts its nodes with both blocked, so that one sent while the
            # process imports waits for this handler: unblocked, it arrives now
            signal.pthread_sigmask(signal.SIG_UNBLOCK, self.NUMBERS)
        return self

    def __exit__(self, *_exc) -> None:
        for number, handler in self._previous.items():
            signal.signal(number, handler)
        self._previous = {}

    def _on_signal(self, number: int, _frame) -> None:
        self.received = number


class NodeConfigurationError(ConfigurationError):
    """A node refused its parameters while it exists (so its logger reaches /rosout).

    Args:
        node: the node (created, not yet spinning).
        error: the refusal.
    """

    def __init__(self, node, error: Exception | str):
        super().__init__(str(error))
        self.node = node


def run_node(factory: Callable, args: list[str] | None = None,
             node_help: NodeHelp | None = None) -> int:
    """Create the node made by ``factory()`` and spin it on an EventsExecutor until Ctrl-C,
    SIGTERM or until the node asks to stop (``node.exit_code`` set).

    ``args``: the command line after the program's name (None: ``sys.argv[1:]``). With
    ``node_help``, ``-h`` / ``--help`` prints it and returns 0 without starting anything.
    A configuration error at start-up is logged and gives exit status 2.
    """
    argv = sys.argv[1:] if args is None else list(args)
    if node_help is not None and wants_help(argv):
        prog = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else node_help.name
        try:
            sys.stdout.write(help_text(prog, node_help, argv))
        except ApcsError as exc:
            print(f'{prog}: error: {exc}', file=sys.stderr)
            return EXIT_CONFIGURATION
        return 0
    program = split(argv)[0]
    if node_help is not None and program:          # a node's arguments are all rcl's
        prog = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else node_help.name
        print(f'{prog}: error: unexpected argument(s) {" ".join(program)!r}: a node takes only '
              'ROS arguments, after --ros-args (see --help)', file=sys.stderr)
        return EXIT_CONFIGURATION
    return run_nodes([('', factory)], argv)


def run_nodes(factories: list[tuple[str, Callable]], args: list[str] | None = None) -> int:
    """Several nodes in one process on one EventsExecutor (a component container): spin until
    one of them sets ``exit_code`` (its status is returned) or Ctrl-C / SIGTERM; then linger so
    that reliable writers deliver their last messages.

    ``args``: the process's command line after the program's name (None: ``sys.argv[1:]``)."""
    with StopSignals() as stop, tempfile.TemporaryDirectory(prefix='apcs-params-') as folder:
        argv = normalised(sys.argv[1:] if args is None else list(args), folder)
        errors: list[str] = []
        status = _run(factories, argv, stop, errors)
        for error in dict.fromkeys(errors):        # a stalled bag writer: raised twice
            print(f'[apcs] error: {error}', file=sys.stderr, flush=True)
        return EXIT_FAILED if errors and not status else status


def _run(factories: list[tuple[str, Callable]], argv: list[str], stop: StopSignals,
         errors: list[str]) -> int:
    """Run the nodes; an error of apcs raised while they spin or are destroyed (a bag
    writer that failed) is appended to ``errors`` instead of raising."""
    try:
        ensure_dds_environment()
    except ConfigurationError as exc:     # the DDS environment the user gave: one line
        print(f'[apcs] error: {exc}', file=sys.stderr, flush=True)
        return EXIT_CONFIGURATION
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.impl.implementation_singleton import rclpy_implementation
    from rclpy.signals import SignalHandlerOptions
    RCLError = rclpy_implementation.RCLError

    from .local_bus import current
    bus = current()
    try:
        rclpy.init(args=[sys.argv[0] if sys.argv else 'apcs', *argv],
                   signal_handler_options=(SignalHandlerOptions.NO if stop.active else None))
    except RCLError as exc:
        print(f'[apcs] error: ROS could not start (the ROS arguments or environment): '
              f'{one_line(exc)}', file=sys.stderr, flush=True)
        return EXIT_CONFIGURATION
    nodes = []

    def finished():
        return next((n.exit_code for n in nodes if getattr(n, 'exit_code', None) is not None),
                    None)

    def running():
        return stop.received is None and rclpy.ok() and finished() is None
    try:
        executor = EventsExecutor()
        for label, factory in factories:
            where = f'{label}: ' if label else ''
            if stop.received is not None:           # stopped while starting: nothing to run
                return 0
            try:
                node = factory()
            except NodeConfigurationError as exc:
                report_refusal(exc.node, exc, stop)
                return EXIT_CONFIGURATION
            except ApcsError as exc:
                print(f'[apcs] {where}configuration error: {exc}', file=sys.stderr, flush=True)
                return EXIT_CONFIGURATION
            except RCLError as exc:
                print(f'[apcs] {where}error: the ROS arguments are refused: {one_line(exc)}',
                      file=sys.stderr, flush=True)
                return EXIT_CONFIGURATION
            nodes.append(node)
            executor.add_node(node)
        if bus is None:
            while running():
                executor.spin_once(timeout_sec=0.2)
        else:
            bus.start()
            while running():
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
    except ApcsError as exc:               # raised by a node's callback
        errors.append(str(exc))
        return EXIT_FAILED
    finally:
        for node in nodes:
            try:
                node.destroy_node()
            except ApcsError as exc:       # the recorder closing its bag
                errors.append(str(exc))
        rclpy.try_shutdown()


def one_line(error: Exception) -> str:
    """An rcl error's text on one line."""
    return ' '.join(str(error).split())


def report_refusal(node, error: Exception, stop: StopSignals | None = None) -> None:
    """Log a node's refused configuration through its logger (console and /rosout), keep the
    node until a /rosout reader has had time to take the message (the rosout writer is
    reliable and transient local: a reader that matches while it exists gets it), then
    destroy it. Ctrl-C or SIGTERM cuts the wait short."""
    node.get_logger().error(f'configuration error: {error}')
    start = time.monotonic()
    seen = None
    try:
        while stop is None or stop.received is None:
            now = time.monotonic()
            if seen is None and node.count_subscribers('/rosout') > 0:
                seen = now
            if now - start >= ROSOUT_LINGER_S or (seen is not None
                                                  and now - seen >= ROSOUT_DELIVERY_S):
                break
            time.sleep(0.05)
    except KeyboardInterrupt:
        return
    finally:
        node.destroy_node()
