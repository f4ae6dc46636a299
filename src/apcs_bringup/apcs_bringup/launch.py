"""apcs-launch: run every node of a system description, on one of three transports.

    apcs-launch SYSTEM.yaml [--duration SECONDS] [--engine processes|composed|inprocess]
                            [--compose] [--domain-id N] [--realtime] [--record DIR]
                            [--live [PORT] [--live-host ADDRESS] [--live-wait first|all|none]]

Transports (``--engine``; all give the same run, byte for byte, docs/LOCKSTEP.md):

- ``processes`` (default): one process per node over DDS;
- ``composed`` (``--compose``, or the system's ``containers``): nodes in one process on one
  executor, as ROS 2 component containers do, on the in-process bus;
- ``inprocess``: the nodes' pure cores in one Python loop, no rclpy, no DDS
  (``engine.py``); a node without a pure core is refused, naming it.

Before anything starts, every launch runs the one check of the run (``check.py``, also
``--check`` alone: the system file, parameters, ROS names, the timing grid, the run's limits)
and runs the plan it returns: the dynamics' input periods derived from the publishers' own
parameters, the recorder added (``--record``), the nodes of ``--only``. A part of a system
without the dynamics (``--only``) ends when the dynamics, run by another launch, has ended
(``ros/watch.py``). Over DDS:

- every process gets the project's DDS environment (loopback-only profile unless
  APCS_DDS_PROFILE names another) and one ROS_DOMAIN_ID, chosen per run unless given;
- their output is forwarded line by line, prefixed with the node's name; a Fast DDS
  "XMLPARSER Error" line is fatal (the profile was ignored);
- Ctrl-C or SIGTERM stops them all (SIGINT, then SIGTERM, then SIGKILL after grace periods);
- with ``--live`` the viewer (``apcs_viewer``, docs/LIVE.md) starts first, and the other
  nodes only once it prints its ready line (a Foxglove client has subscribed, by default);
  it is stopped last, with the recorder, after the drain;
- the run ends when the dynamics exits: status 0 when it finished (end_time reached) and no
  node died, else the failing node is named and the status is non-zero. Another node dying
  ends the run at once (``on_node_exit: stop``, the default) or is reported and left to the
  dynamics' timeout rule (``on_node_exit: continue``; the status is still non-zero);
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from apcs_common.cliargs import entry_point
from apcs_common.environment import ensure_dds_environment, is_xmlparser_error
from apcs_common.errors import ApcsError
from apcs_common.resources import find_executable, system_file
from apcs_common.rosnames import WATCHER_PREFIX
from apcs_viewer import settings as live

# the plan of a run lives in check.py, which every launch runs first
from .check import ENGINES, containers_of, headerless_every
from .system import System, load_system

GRACE_S = 5.0
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
DRAIN_S = 1.0        # the recorder's time to write what is still in flight
EXIT_NODE_FAILED = 1
EXIT_CONFIGURATION = 2
WATCH = 'end-watch'   # a part without the dynamics: ends when it has (ros/watch.py)
READY = 'watching /clock'     # the watcher's line once it watches
VIEWER = 'viewer'             # the live viewer (--live): started first, stopped last
DRAINED = ('recorder', VIEWER)  # stopped after the others, and after a drain


class _RunOver(Exception):
    """The run has ended (the dynamics exited, or a node died and the system says stop)."""


class Process:
    """One child process and the thread that forwards its output."""

    def __init__(self, label: str, command: list[str], env: dict[str, str], fatal: threading.Event,
                 ready_line: str | None = None, runner: bool = False):
        self.label = label
        self.fatal_reason: str | None = None
        self.ready = threading.Event()   # set at the line ``ready_line``
        self.ready_line = ready_line
        self.last_error = ''           # the text of its last [ERROR] line
        # a node of apcs' runner starts with SIGINT and SIGTERM blocked (the mask is inherited):
        # one that arrives while it imports waits until the runner takes it as a stop request
        # (apcs_common.ros.runner.StopSignals), instead of a KeyboardInterrupt traceback
        blocked = (signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS) if runner
                   else None)
        try:
            self.popen = subprocess.Popen(command, env=env, stdout=subprocess.PIPE,
                                          stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                          text=True, bufsize=1, start_new_session=True)
        finally:
            if blocked is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        self._fatal = fatal
        self._thread = threading.Thread(target=self._forward, daemon=True)
        self._thread.start()

    def _forward(self) -> None:
        for line in self.popen.stdout:
            line = line.rstrip('\n')
            if line == self.ready_line:
                self.ready.set()
            if is_xmlparser_error(line):
                self.fatal_reason = ('Fast DDS could not parse its XML profile and would fall '
                                     'back to its defaults (multicast on every interface)')
                self._fatal.set()
            if '[ERROR]' in line:
                self.last_error = line.partition(']: ')[2] or line
            print(f'[{self.label}] {line}', flush=True)

    def signal(self, number: int) -> None:
        if self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, number)
            except ProcessLookupError:
                pass

    def join_output(self) -> None:
        self._thread.join(timeout=2.0)


def domain_for(system: System, domain_id: int | None):
    """(ROS_DOMAIN_ID, the lease that holds it or None). A whole system leases its id on this
    host (``apcs_common.lease``: the given one, checked, or a free one). A part of a system
    (``--only``) given an id joins the domain of its other parts: it holds the id's lease if
    it is the first part to start on this host, else its other part holds it
    (``lease.join``); one given none leases a free id (its other parts must be given the id
    it prints).

    Raises:
        ConfigurationError: the id is held by another run, or none is free.
    """
    from apcs_common.lease import join, lease
    wanted = domain_id if domain_id is not None else system.domain_id
    if system.elsewhere and wanted is not None:
        return wanted, join(wanted)
    held = lease(wanted)
    return held.domain_id, held


def run_nodes(system: System) -> list[str]:
    """The full name of every node of the run, those run elsewhere (``--only``) included:
    the dynamics refuses to leave t = 0 while any other is in its domain
    (``apcs_common.ros.foreign``)."""
    namespace = system.namespace.rstrip('/')
    return [f'{namespace}/{name}'
            for name in (*(spec.name for spec in system.nodes), *system.elsewhere)] + [
        f'{namespace}/{watch_name(name)}' for name in system.elsewhere]  # parts' watchers


def watch_name(first: str) -> str:
    """The node name of the watcher of a part of a system (``ros/watch.py``) whose first node
    is ``first``: one per part, as parts share no node."""
    return f'{WATCHER_PREFIX}{first}'


def build_commands(system: System, compose: bool, extra: dict[str, dict]) -> list[tuple[str, list[str]]]:
    """(label, command) of every process to start."""
    containers = containers_of(system, compose)
    in_container = {name for members in containers.values() for name in members}
    commands = []
    for spec in system.nodes:
        if spec.name not in in_container:
            commands.append((spec.name, [find_executable(spec.executable, spec.package), *spec.args,
                                         *spec.ros_args(system.namespace, extra.get(spec.name))]))
    for label, members in containers.items():
        nodes = []
        for name in members:
            spec = system.node(name)
            if not spec.component:
                raise ApcsError(f'{system.path}: node {name!r} has no component class and '
                                'cannot be composed')
            nodes.append({'name': name, 'component': spec.component,
                          'args': spec.ros_args(system.namespace, extra.get(name))})
        # DDS only while an outside reader is matched, when nothing runs outside this
        # container (another process, or another launch with --only: its nodes must get what
        # was published before they matched, from the writers' TRANSIENT_LOCAL history); a
        # recorder inside it reads the bus, serialised
        alone = (not system.elsewhere
                 and set(members) == {spec.name for spec in system.nodes})
        commands.append((label, [sys.executable, '-m', 'apcs_bringup.ros.container',
                                 json.dumps(nodes), 'matched' if alone else 'always']))
    return commands


def runner_labels(system: System, compose: bool) -> set[str]:
    """The processes that run apcs_common.ros.runner: every container, and every node whose
    executable is an apcs node's console script (one with a pure core, and the recorder)."""
    from .engine import core_path
    containers = containers_of(system, compose)
    composed = {name for members in containers.values() for name in members}
    return set(containers) | {
        spec.name for spec in system.nodes if spec.name not in composed and (
            Path(spec.executable).name in ('apcs-record', 'apcs-view')
            or (not spec.core and core_path(spec) is not None))}


def run_system(system: System, duration: float | None = None, compose: bool = False,
               domain_id: int | None = None, realtime: bool = False,
               extra: dict[str, dict] | None = None) -> int:
    env = dict(os.environ)
    domain, held = domain_for(system, domain_id)
    try:
        return _run_processes(system, duration, compose, domain, realtime, extra, env)
    finally:
        if held is not None:
            held.release()


def _run_processes(system: System, duration: float | None, compose: bool, domain: int,
                   realtime: bool, extra: dict[str, dict] | None, env: dict) -> int:
    env['ROS_DOMAIN_ID'] = str(domain)
    ensure_dds_environment(env)
    env['PYTHONUNBUFFERED'] = '1'
    env.setdefault('RCUTILS_COLORIZED_OUTPUT', '0')
    extra = {name: dict(values) for name, values in (extra or {}).items()}
    dynamics = extra.setdefault('dynamics', {})
    if duration is not None:
        dynamics['end_time'] = float(duration)
    if realtime:
        dynamics['mode'] = 'realtime'
    dynamics['run_nodes'] = run_nodes(system)      # any other in the domain: refused
    commands = build_commands(system, compose, extra)
    if 'dynamics' in system.elsewhere:
        # a part of a system: it ends when the dynamics, run by another launch, has ended
        first = next(spec.name for spec in system.nodes if spec.name != 'recorder')
        commands.insert(0, (WATCH, [sys.executable, '-m', 'apcs_bringup.ros.watch',
                                    system.namespace, watch_name(first)]))
    print(f'[apcs-launch] {system.name}: {len(commands)} processes, ROS_DOMAIN_ID '
          f'{env["ROS_DOMAIN_ID"]}, DDS profile {env["FASTRTPS_DEFAULT_PROFILES_FILE"]}',
          flush=True)
    fatal = threading.Event()
    stop = threading.Event()
    runners = runner_labels(system, compose)
    ready_lines = {WATCH: READY}
    if any(spec.name == VIEWER for spec in system.nodes):
        from apcs_viewer.live import ready_line
        ready_lines[VIEWER] = ready_line(system.node(VIEWER).parameters.get('wait', 'first'))

    def on_signal(number, _frame):
        print(f'[apcs-launch] {signal.Signals(number).name}: stopping every node', flush=True)
        stop.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    processes: list[Process] = []
    status = 0
    try:
        for label, command in commands:
            try:
                processes.append(Process(label, command, env, fatal, ready_lines.get(label),
                                         runner=label in runners or label == WATCH))
            except OSError as exc:      # e.g. a script without its #! line (ENOEXEC)
                print(f'[apcs-launch] error: {label}: cannot start {command[0]}: '
                      f'{exc.strerror or exc}', flush=True)
                status = EXIT_NODE_FAILED
                raise _RunOver from None
            if label == WATCH and not _ready(processes[-1], stop):
                if stop.is_set():
                    raise _RunOver
                print(f'[apcs-launch] error: {WATCH} exited with status '
                      f'{processes[-1].popen.returncode} before it watched', flush=True)
                status = EXIT_NODE_FAILED
                raise _RunOver
            if label == VIEWER and not _ready(processes[-1], stop):
                if stop.is_set():
                    raise _RunOver
                viewer = processes[-1]
                viewer.join_output()
                code = viewer.popen.returncode
                print(f'apcs-launch: error: {VIEWER}: '
                      f'{viewer.last_error or f"exited with status {code}"} (before the run '
                      'started)', file=sys.stderr, flush=True)
                status = EXIT_CONFIGURATION if code == EXIT_CONFIGURATION else EXIT_NODE_FAILED
                raise _RunOver
        dynamics_label = next((label for label, _ in commands
                               if label in ('dynamics', WATCH)), None)
        if dynamics_label is None:      # composed: the container that holds the dynamics
            dynamics_label = next((label for label, members in containers_of(system, compose)
                                   .items() if 'dynamics' in members), None)
        dead: list[Process] = []
        while True:
            if stop.is_set():
                status = EXIT_NODE_FAILED if dead else 0
                break
            if fatal.is_set():
                culprit = next(p for p in processes if p.fatal_reason)
                print(f'[apcs-launch] error: {culprit.label}: {culprit.fatal_reason}', flush=True)
                status = EXIT_NODE_FAILED
                break
            for process in processes:
                if process.popen.poll() is None or process in dead:
                    continue
                code = process.popen.returncode
                if process.label == dynamics_label and code == EXIT_CONFIGURATION:
                    # refused before t = 0 was left (foreign participants in its domain)
                    process.join_output()
                    print(f'apcs-launch: error: {process.label}: '
                          f'{process.last_error or "exited with status 2"}', file=sys.stderr,
                          flush=True)
                    status = EXIT_CONFIGURATION
                    raise _RunOver
                if process.label == dynamics_label:
                    finished = code == 0
                    if process.label == WATCH:
                        print('[apcs-launch] ' + ('the dynamics (run elsewhere) has ended: '
                                                  'stopping this part' if finished else
                                                  f'{WATCH} exited with status {code}'),
                              flush=True)
                    else:
                        print(f'[apcs-launch] {process.label} '
                              + ('finished' if finished else f'exited with status {code}'),
                              flush=True)
                    status = 0 if finished and not dead else EXIT_NODE_FAILED
                    raise _RunOver
                print(f'[apcs-launch] error: {process.label} exited with status {code}',
                      flush=True)
                dead.append(process)
                if system.on_node_exit == 'stop':
                    status = EXIT_NODE_FAILED
                    raise _RunOver
            time.sleep(0.05)
    except _RunOver:
        pass
    finally:
        shutdown(processes)
        for number, handler in previous.items():
            signal.signal(number, handler)
    return status


def _ready(process: Process, stop: threading.Event) -> bool:
    """Whether the watcher of a part (``ros/watch.py``) watches, or the live viewer lets the
    run start, before the other nodes start (False: it exited, or Ctrl-C)."""
    while not process.ready.wait(0.05):
        if process.popen.poll() is not None or stop.is_set():
            return process.ready.is_set()
    return True


def run_engine(system: System, duration: float | None, realtime: bool,
               extra: dict[str, dict], record: Path | None, storage: str) -> int:
    """The system's cores in this process (``engine.py``): status 0 when the dynamics
    finished, 1 when its rule stopped the run."""
    from .engine import run_inprocess
    extra = {name: dict(values) for name, values in extra.items()}
    dynamics = extra.setdefault('dynamics', {})
    if duration is not None:
        dynamics['end_time'] = float(duration)
    if realtime:
        dynamics['mode'] = 'realtime'
    if record is not None:
        headerless_every(system, extra)
    print(f'[apcs-launch] {system.name}: {len(system.nodes)} nodes in process (no DDS)',
          flush=True)

    def on_sigterm(number, _frame):
        raise KeyboardInterrupt
    previous = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        result = run_inprocess(system, extra, record, storage)
    except KeyboardInterrupt:              # Ctrl-C or SIGTERM: the engine closed the bag
        print('[apcs-launch] interrupted: the run stopped' + (
            f'; {record} closed' if record is not None else ''), flush=True)
        return 0
    finally:
        signal.signal(signal.SIGTERM, previous)
    if result.bag is not None:
        counts = ', '.join(f'{t} {n}' for t, n in sorted(result.counts.items()))
        print(f'[apcs-launch] closed {result.bag}: {counts}', flush=True)
    finished = result.exit_code == 0
    print('[apcs-launch] dynamics ' + ('finished' if finished else
                                        f'stopped with status {result.exit_code}') +
          f': {result.simulated_s:g} s simulated in {result.wall_s:.3f} s wall '
          f'({result.speed:.1f} x real time)', flush=True)
    return 0 if finished else EXIT_NODE_FAILED


def shutdown(processes: list[Process]) -> None:
    """Stop every process: the recorder and the viewer last, after a drain, so that what the
    others sent is written and forwarded; each gets SIGINT, then SIGTERM and SIGKILL if it
    does not stop in time."""
    recorders = [p for p in processes if p.label in DRAINED]
    others = [p for p in processes if p.label not in DRAINED]
    _stop(others)
    if recorders and any(p.popen.poll() is None for p in recorders):
        time.sleep(DRAIN_S)
    _stop(recorders)
    for process in processes:
        process.join_output()


def _stop(processes: list[Process]) -> None:
    for number in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        alive = [p for p in processes if p.popen.poll() is None]
        if not alive:
            break
        for process in alive:
            process.signal(number)
        deadline = time.monotonic() + GRACE_S
        while time.monotonic() < deadline and any(p.popen.poll() is None for p in alive):
            time.sleep(0.05)


@entry_point('apcs-launch')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-launch', description=__doc__.split('\n')[0])
    parser.add_argument('system', help='system description: a YAML file, or the name of an '
                        'installed one (ets6, apparatus1_chirp, apparatus2_step)')
    parser.add_argument('--duration', metavar='SECONDS', help='simulated seconds to run')
    parser.add_argument('--engine', choices=ENGINES, default=None,
                        help='transport: one process per node over DDS (processes, the '
                        'default), composed in one process on the in-process bus (composed), '
                        'or the pure cores in one loop without middleware (inprocess)')
    parser.add_argument('--compose', action='store_true',
                        help='all nodes in one process on one executor (= --engine composed)')
    parser.add_argument('--domain-id', type=int, help='ROS_DOMAIN_ID (default: one per run)')
    parser.add_argument('--realtime', action='store_true', help='pace to the wall clock')
    parser.add_argument('--record', metavar='DIR', help='record every topic to this bag folder')
    parser.add_argument('--storage', default='mcap', choices=('mcap', 'sqlite3'),
                        help='bag storage (with --record)')
    parser.add_argument('--live', nargs='?', const=str(live.DEFAULT_PORT), metavar='PORT',
                        help='watch the run live in Foxglove: a WebSocket server on PORT '
                        f'(default {live.DEFAULT_PORT}) of --live-host; the run starts once a '
                        'client has subscribed (--live-wait; docs/LIVE.md)')
    parser.add_argument('--live-host', metavar='ADDRESS',
                        help='the address the live view listens on (default 127.0.0.1, this '
                        'host only)')
    parser.add_argument('--live-wait', default=live.WAITS[0], choices=live.WAITS,
                        help='with --live, start the run once a client has subscribed to a '
                        'channel (first, the default), once every channel has a subscriber '
                        '(all), or at once (none)')
    parser.add_argument('--only', metavar='NODE,...',
                        help='start only these nodes (the rest run elsewhere, e.g. another host)')
    parser.add_argument('--set', action='append', default=[], metavar='NODE.PARAM=VALUE',
                        help='override a node parameter (repeatable)')
    parser.add_argument('--check', action='store_true',
                        help='validate the system and these options, print one line and exit '
                        '(0: ok, 2: the first error); starts nothing (docs/SYSTEM_FILE.md)')
    args = parser.parse_args(argv)
    try:
        from .check import check
        plan = check(load_system(system_file(args.system)),
                     engine=args.engine or ('composed' if args.compose else 'processes'),
                     compose=args.compose, duration=args.duration, domain_id=args.domain_id,
                     realtime=args.realtime, record=args.record, storage=args.storage,
                     only=args.only, sets=args.set, live=args.live,
                     live_host=args.live_host, live_wait=args.live_wait)
        if args.check:
            print(f'apcs-launch: ok: {plan.summary()}', flush=True)
            return 0
        if plan.engine == 'inprocess':
            return run_engine(plan.system, plan.duration, plan.realtime, plan.extra,
                              plan.record, plan.storage)
        return run_system(plan.system, plan.duration, plan.engine == 'composed',
                          plan.domain_id, plan.realtime, plan.extra)
    except ApcsError as exc:
        print(f'apcs-launch: error: {exc}', file=sys.stderr)
        return EXIT_CONFIGURATION


if __name__ == '__main__':
    sys.exit(main())
