"""The one validation of a run, before anything starts (``apcs-launch SYSTEM --check``, and
the first thing every launch does).

:func:`check` takes a loaded system (``system.load_system`` has checked the file's structure)
and the launch's options, and either returns the :class:`Plan` every launch path runs (the
system as it will run: ``--only`` applied, the recorder added; the parameter overrides: ``--set``
values, the derived input periods, end_time and mode) or raises :class:`ConfigurationError`
naming the first thing that is wrong. It covers (docs/SYSTEM_FILE.md lists it for users):

- the run's limits: ``--duration`` finite, positive, at most ``lockstep.MAX_TIME_S``;
  ``--domain-id`` 0..232; the transport options together; ``--record`` a new folder that
  can be made; ``--live PORT`` a TCP port 1-65535 that ``--live-host`` (an IP address,
  127.0.0.1 by default) can listen on now, over the processes engine;
- ``--only`` (node names of the system) and ``--set NODE.PARAM=VALUE``;
- ROS name rules (``apcs_common.rosnames``): the namespace, node and container names, the
  remap rules in a node's ``args``, every topic a core takes or publishes, parameter names
  (rcl's rule of ``-p``); no ``-p`` or ``--params-file`` in the ``args`` of a node with a
  pure core (they would bypass the check of its parameters);
- every params file has a section for its node (a file whose top key names another node
  would be ignored by rcl);
- what starts each node is there (its executable, or its component's module);
- every node with a pure core: the core is built from the parameters it would get, so its own
  rules apply (names, types, ranges), and a parameter it does not declare is refused with the
  closest declared name; a node without a pure core (a user's own ROS node) is named in the
  summary as not checked;
- topics: one publisher each, one type (``engine.check_topics``);
- the timing grid: every period a node publishes at is a multiple of the dynamics' step, a
  periodic node ticks on a multiple of each input's period, and every input period of the
  dynamics equals its publisher's (``derive_input_periods``).

It starts nothing: no process, no rclpy, no DDS participant, no domain-id lease (the lease is
taken by the launch itself, at the moment the run starts). The functions that make the plan
(``derive_input_periods``, ``with_recorder``, ``only_nodes``, ...) live here too;
``launch`` imports them.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from apcs_common.errors import ConfigurationError
from apcs_common.lease import DOMAIN_IDS
from apcs_common.lockstep import MAX_TIME_S, NS_PER_S, seconds_to_ns
from apcs_common.params import resolve, ros_parameters
from apcs_common.resources import find_executable
from apcs_common.rosargs import split
from apcs_common.rosnames import (namespace_problem, node_name_problem, parameter_name_problem,
                                   topic_problem)

from .system import NodeSpec, System

ENGINES = ('processes', 'composed', 'inprocess')


@dataclasses.dataclass(frozen=True)
class Plan:
    """What a launch runs, once checked."""

    system: System                     # as it will run (--only, the recorder)
    extra: dict[str, dict[str, Any]]   # node -> parameter overrides
    engine: str
    duration: float | None
    domain_id: int | None
    realtime: bool
    record: Path | None
    storage: str
    checked: tuple[str, ...]           # nodes whose parameters were checked (their core built)
    unchecked: tuple[str, ...]         # nodes without a pure core: their own node checks them
    live: str | None = None            # the live view's URL (--live), or None

    def summary(self) -> str:
        system = self.system
        names = [spec.name for spec in system.nodes]
        text = (f'{system.name} ({system.path}): {len(names)} nodes ({", ".join(names)}), '
                f'engine {self.engine}')
        if self.duration is not None:
            text += f', duration {self.duration:g} s'
        if self.record is not None:
            text += f', recording to {self.record}'
        if self.live is not None:
            text += f', live view on {self.live}'
        if system.elsewhere:
            text += f', elsewhere: {", ".join(system.elsewhere)}'
        text += f'; parameters checked: {", ".join(self.checked) or "none"}'
        if self.unchecked:
            text += f'; no pure core (not checked here): {", ".join(self.unchecked)}'
        return text


# -- the plan of a launch: the system as it runs, and the overrides it gets ------------------
def dynamics_parameters(system: System, extra: dict[str, dict] | None = None) -> dict:
    """The dynamics' parameters as its node gets them (``apcs_common.params.resolve``: params
    files, then the system file's ``parameters``, then ``--set``, ``extra``)."""
    spec = next((spec for spec in system.nodes if spec.name == 'dynamics'), None)
    if spec is None:
        return {}
    return resolve(spec.name, system.namespace, spec.params_files, spec.parameters,
                   (extra or {}).get('dynamics'))


def derive_input_periods(system: System, extra: dict[str, dict]) -> dict[str, dict]:
    """One statement of each period: the dynamics' ``input_periods`` from the period at which
    each input's publisher in the system publishes it (its pure core, built from its own
    parameters), added to ``extra``. A period the system states (params file, ``parameters``
    or ``--set``) that disagrees with its publisher is refused; an input whose publisher has
    no pure core (a user's own node) or runs elsewhere keeps the stated or default period.

    Raises:
        ConfigurationError: a disagreement, naming the topic, both periods and the publisher.
    """
    from apcs_dynamics.core import DEFAULT_INPUTS

    from .engine import absolute, build_core, core_path
    if not any(spec.name == 'dynamics' for spec in system.nodes):
        return extra
    values = dynamics_parameters(system, extra)
    topics = values.get('input_topics', list(DEFAULT_INPUTS))
    stated = values.get('input_periods') or None        # empty: each topic's default
    if (isinstance(topics, str) or not isinstance(topics, (list, tuple))
            or (stated is not None and (not isinstance(stated, (list, tuple))
                                        or len(stated) != len(topics)))):
        return extra          # malformed: the dynamics refuses it, naming it
    publishers: dict[str, tuple[str, int]] = {}
    for spec in system.nodes:
        if spec.name == 'dynamics' or core_path(spec) is None:
            continue
        try:
            core = build_core(system, spec, extra.get(spec.name), check_unknown=False)
        except ConfigurationError:
            # its core cannot be built here (a node run elsewhere, or a parameter its own
            # node will refuse, naming it): its period is not known, the stated one stands
            continue
        for topic, period in core.output_periods.items():
            publishers[absolute(topic, system.namespace)] = (spec.name, period)
    periods = []
    for i, topic in enumerate(topics):
        known = publishers.get(absolute(str(topic), system.namespace))
        given = stated[i] if stated is not None else None
        if known is None:
            periods.append(given if given is not None
                           else DEFAULT_INPUTS.get(topic, (0.01, 0))[0])
            continue
        node, period = known
        if given is not None:
            try:
                agrees = seconds_to_ns(float(given)) == period
            except (TypeError, ValueError):
                return extra      # not a time: the dynamics refuses it, naming it
            if not agrees:
                raise ConfigurationError(
                    f"{system.path}: the dynamics' input_periods gives {topic} a period of "
                    f'{given} s, but {node} publishes it every {period * 1e-9:g} s (its own '
                    'parameters); leave input_periods out (apcs-launch derives it) or make '
                    'the two agree')
        periods.append(period * 1e-9)
    extra = {name: dict(values) for name, values in extra.items()}
    extra.setdefault('dynamics', {})['input_periods'] = [float(p) for p in periods]
    return extra


def headerless_every(system: System, extra: dict[str, dict] | None = None) -> int:
    """truth.modes_period / clock_period: a recording pairs truth/modes (no header) with the
    /clock published with it, which needs a whole multiple.

    Raises:
        ConfigurationError: naming the two periods.
    """
    dynamics = dynamics_parameters(system, extra)
    try:
        ratio = float(dynamics.get('truth.modes_period', 0.01)) / float(
            dynamics.get('clock_period', 0.01))
    except (TypeError, ValueError, ZeroDivisionError) as exc:
        raise ConfigurationError(f'dynamics truth.modes_period / clock_period: {exc}') from None
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigurationError(f'truth.modes_period / clock_period = {ratio:g}: the recorder '
                                 'pairs truth/modes with /clock and needs a whole multiple')
    return int(round(ratio))


def recorded_streams(system: System, extra: dict[str, dict] | None = None) -> dict[str, float]:
    """The lock-step streams a recording of the system must hold to its end: every topic the
    recorder records that a node's pure core publishes (its own parameters), absolute name ->
    period [s]. A node without a pure core, or whose core cannot be built here, adds none (its
    topics are recorded, not waited for)."""
    from apcs_bags.topics import CONTRACT_TOPICS

    from .engine import absolute, build_core, core_path
    recorded = {absolute(topic, system.namespace) for topic in CONTRACT_TOPICS}
    streams = {}
    for spec in system.nodes:
        if core_path(spec) is None:
            continue
        try:
            core = build_core(system, spec, (extra or {}).get(spec.name), check_unknown=False)
        except ConfigurationError:
            continue          # its own node refuses it, naming it
        for topic, period in core.output_periods.items():
            name = absolute(topic, system.namespace)
            if name in recorded:
                streams[name] = period * 1e-9
    return streams


def with_recorder(system: System, output: Path, storage: str,
                  extra: dict[str, dict] | None = None) -> System:
    """The system with a recorder node writing to ``output`` (``extra``: the ``--set``
    values, which the recorder's pairing of truth/modes with /clock takes into account); its
    progress covers every stream of ``recorded_streams`` (docs/LOCKSTEP.md section 6), and it
    gets the dynamics' plant file (the geometry of /tf, docs/BAGS.md)."""
    streams = recorded_streams(system, extra)
    plant = dynamics_parameters(system, extra).get('plant_file')   # for /tf's geometry
    recorder = NodeSpec('recorder', 'apcs-record', 'apcs_bags.ros.recorder_node:RecorderNode',
                        (), {'output': str(output), 'storage': storage,
                             'headerless_every': headerless_every(system, extra),
                             **({'plant_file': str(plant)} if plant else {}),
                             **({'expected_topics': list(streams),
                                 'expected_periods': list(streams.values())} if streams else {})},
                        package='apcs_bags')
    nodes = []
    for spec in system.nodes:
        if spec.name == 'dynamics':   # the run does not start before the recorder listens
            spec = dataclasses.replace(spec, parameters={
                **spec.parameters, 'wait_for_nodes': ['recorder'],
                'progress_topics': ['recorder/progress']})
        nodes.append(spec)
    return dataclasses.replace(system, nodes=(recorder, *nodes))


def run_parameters(system: System, extra: dict[str, dict] | None = None) -> dict[str, Any]:
    """Every parameter of every node as the node gets it (``apcs_common.params.resolve``:
    params files, the system file, ``--set``, what the launch derives), by the name a
    Foxglove client shows: ``/NAMESPACE/NODE.PARAMETER``."""
    namespace = system.namespace.rstrip('/')
    values = {}
    for spec in system.nodes:
        resolved = resolve(spec.name, system.namespace, spec.params_files, spec.parameters,
                           (extra or {}).get(spec.name))
        for name, value in sorted(resolved.items()):
            values[f'{namespace}/{spec.name}.{name}'] = value
    return values


def with_viewer(system: System, port: int, host: str, wait: str,
                extra: dict[str, dict] | None = None) -> System:
    """The system with the live viewer (``apcs_viewer``, docs/LIVE.md) serving on
    ``host:port``: the dynamics waits for it at t = 0 and never leads its progress by more
    than its progress_window, as for the recorder (``with_recorder``)."""
    import json
    nodes = []
    for spec in system.nodes:
        if spec.name == 'dynamics':
            params = dict(spec.parameters)
            params['wait_for_nodes'] = [*params.get('wait_for_nodes', []), 'viewer']
            params['progress_topics'] = [*params.get('progress_topics', []), 'viewer/progress']
            spec = dataclasses.replace(spec, parameters=params)
        nodes.append(spec)
    system = dataclasses.replace(system, nodes=tuple(nodes))
    # as the nodes get them (the dynamics' wait for the viewer included; not the viewer's own)
    shown = run_parameters(system, extra)
    plant = dynamics_parameters(system, extra).get('plant_file')   # for /tf's geometry
    streams = recorded_streams(system, extra)                    # for /tf's ticks
    viewer = NodeSpec('viewer', 'apcs-view', 'apcs_viewer.ros.node:ViewerNode', (),
                      # the JSON text single-quoted: rcl reads -p values as YAML, and an
                      # unquoted {...} would be a mapping, not the string parameter
                      {'host': host, 'port': port, 'wait': wait, 'run_parameters':
                       "'" + json.dumps(shown, default=str).replace("'", "''") + "'",
                       **({'plant_file': str(plant)} if plant else {}),
                       **({'expected_topics': list(streams),
                           'expected_periods': list(streams.values())} if streams else {})},
                      package='apcs_viewer')
    return dataclasses.replace(system, nodes=(viewer, *system.nodes))


ADDED = ('recorder', 'viewer')      # the nodes a launch adds (--record, --live)


def only_nodes(system: System, names: list[str]) -> System:
    """The system reduced to the named nodes (the recorder and viewer, if added, stay)."""
    for name in names:
        system.node(name)
    keep = tuple(spec for spec in system.nodes if spec.name in names or spec.name in ADDED)
    containers = {label: tuple(n for n in members if n in names)
                  for label, members in system.containers.items()}
    kept = {spec.name for spec in keep}
    elsewhere = tuple(spec.name for spec in system.nodes if spec.name not in kept)
    return dataclasses.replace(system, nodes=keep,
                               containers={k: v for k, v in containers.items() if v},
                               elsewhere=system.elsewhere + elsewhere)


def containers_of(system: System, compose: bool) -> dict[str, tuple[str, ...]]:
    """Container label -> composed node names (all nodes in one with ``compose``)."""
    if compose:
        return {'container': tuple(spec.name for spec in system.nodes)}
    return dict(system.containers)


# -- the check ------------------------------------------------------------------------------
def check(system: System, *, engine: str = 'processes', compose: bool = False,
          duration: float | str | None = None, domain_id: int | None = None,
          realtime: bool = False, record: str | Path | None = None, storage: str = 'mcap',
          only: str | None = None, sets: list[str] | tuple[str, ...] = (),
          overrides: Mapping[str, Mapping[str, Any]] | None = None,
          live: int | str | None = None, live_host: str | None = None,
          live_wait: str = 'first') -> Plan:
    """The checked plan of a launch (see the module's docstring). ``sets``: ``--set``
    texts; ``overrides``: node -> {parameter: value} given as values (a campaign's), before
    ``sets``.

    Raises:
        ConfigurationError: one line, naming the value and what was expected.
    """
    from .engine import build_core, check_topics, core_path

    if compose and engine != 'composed':
        raise ConfigurationError(f'--compose and --engine {engine}: choose one transport')
    if engine not in ENGINES:
        raise ConfigurationError(f'--engine {engine!r}: expected one of {", ".join(ENGINES)}')
    duration = _duration(duration)
    if domain_id is not None and domain_id not in DOMAIN_IDS:
        raise ConfigurationError(f'--domain-id {domain_id}: expected an integer '
                                 f'{DOMAIN_IDS[0]}..{DOMAIN_IDS[-1]}')
    names = [spec.name for spec in system.nodes]
    extra = {}
    for node, values in (overrides or {}).items():
        if node not in names:
            raise ConfigurationError(f'no node {node!r} in {system.path} (nodes: '
                                     f'{", ".join(names)})')
        extra[node] = dict(values)
    for node, values in _overrides(system, sets).items():
        extra.setdefault(node, {}).update(values)
    kept = _only(system, only)
    if kept is not None and engine == 'inprocess':
        raise ConfigurationError('--only and --engine inprocess: the in-process engine runs '
                                 'every node of the system; use processes or --compose')
    record_path = _record_folder(record) if record is not None else None
    if record_path is not None and engine != 'inprocess' and 'recorder' in names:
        raise ConfigurationError(f"{system.path}: a node is named 'recorder', the name of the "
                                 'node --record adds; rename it')
    if live is None and (live_host is not None or live_wait != 'first'):
        raise ConfigurationError('--live-host and --live-wait go with --live [PORT]')
    if live is not None:
        from apcs_viewer.live import check_address
        from apcs_viewer.settings import DEFAULT_HOST, WAITS, port_number
        if engine != 'processes':
            raise ConfigurationError(f'--live and --engine {engine}: the live view forwards '
                                     'the run from DDS; use the processes engine (the default)')
        if 'viewer' in names:
            raise ConfigurationError(f"{system.path}: a node is named 'viewer', the name of "
                                     'the node --live adds; rename it')
        if live_wait not in WAITS:
            raise ConfigurationError(f'--live-wait {live_wait!r}: expected one of '
                                     f'{", ".join(WAITS)}')
        live_host = DEFAULT_HOST if live_host is None else live_host
        port = port_number(live)
        check_address(live_host, port)
    _check_names(system)
    _check_params_files(system)
    _check_programs(system, engine, kept)
    if 'dynamics' not in names:
        raise ConfigurationError(f'{system.path}: no node named dynamics; a run needs one '
                                 f'(its end_time ends the run; nodes: {", ".join(names)})')

    extra = derive_input_periods(system, extra)
    dynamics = extra.setdefault('dynamics', {})
    if duration is not None:
        dynamics['end_time'] = float(duration)
    if realtime:
        dynamics['mode'] = 'realtime'
    checked, unchecked, cores = [], [], {}
    for spec in system.nodes:
        if core_path(spec) is None and engine != 'inprocess':   # inprocess: refused, named
            unchecked.append(spec.name)
            continue
        cores[spec.name] = build_core(system, spec, extra.get(spec.name), check_unknown=True)
        checked.append(spec.name)
        _check_topic_names(system, spec, cores[spec.name], extra.get(spec.name))
    check_topics(system, cores)
    if 'dynamics' in cores:
        _check_grid(system, cores)

    run = system
    if record_path is not None and engine != 'inprocess':
        run = with_recorder(run, record_path, storage, extra)
    elif record_path is not None:
        headerless_every(system, extra)
    url = None
    if live is not None:
        run = with_viewer(run, port, live_host, live_wait, extra)
        url = f'ws://{f"[{live_host}]" if ":" in live_host else live_host}:{port}'
    if kept is not None:
        run = only_nodes(run, kept)
    return Plan(run, extra, engine, duration, domain_id, realtime, record_path, storage,
                tuple(checked), tuple(unchecked), url)


def _duration(duration: float | str | None) -> float | None:
    """``--duration`` (a number, or its text as given) as seconds."""
    if duration is None:
        return None
    try:
        value = float(duration)
    except (TypeError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise ConfigurationError(f'--duration {duration}: expected a finite positive number '
                                 'of seconds')
    if value > MAX_TIME_S:
        raise ConfigurationError(f'--duration {duration}: expected at most {MAX_TIME_S} s '
                                 '(the last time a ROS stamp holds)')
    return value


def _overrides(system: System, sets) -> dict[str, dict[str, str]]:
    names = [spec.name for spec in system.nodes]
    extra: dict[str, dict[str, str]] = {}
    for item in sets:
        key, equals, value = item.partition('=')
        node, dot, param = key.partition('.')
        if not (node and dot and param and equals):
            raise ConfigurationError(f'--set {item!r}: expected NODE.PARAM=VALUE')
        if node not in names:
            raise ConfigurationError(f'--set {item!r}: no node {node!r} in {system.path} '
                                     f'(nodes: {", ".join(names)})')
        problem = parameter_name_problem(param)
        if problem is not None:
            raise ConfigurationError(f'--set {item!r}: parameter name {param!r} {problem} '
                                     '(ROS parameter name rules)')
        extra.setdefault(node, {})[param] = value
    return extra


def _only(system: System, only: str | None) -> list[str] | None:
    if only is None:
        return None
    names = [spec.name for spec in system.nodes]
    kept = [name.strip() for name in only.split(',') if name.strip()]
    if not kept:
        raise ConfigurationError(f'--only {only!r}: expected NODE,... (nodes: '
                                 f'{", ".join(names)})')
    for name in kept:
        if name not in names:
            raise ConfigurationError(f'--only {only!r}: no node {name!r} in {system.path} '
                                     f'(nodes: {", ".join(names)})')
    twice = sorted({name for name in kept if kept.count(name) > 1})
    if twice:
        raise ConfigurationError(f'--only {only!r}: {", ".join(twice)} named twice; expected '
                                 'each node once')
    return kept


def _record_folder(record: str | Path) -> Path:
    """``--record``: a folder that does not exist yet (a bag is never overwritten), made with
    its missing parents where the nearest existing folder takes one
    (``apcs_common.cliargs.output_folder``)."""
    from argparse import ArgumentTypeError

    from apcs_common.cliargs import output_folder
    if not str(record):
        raise ConfigurationError("--record '': expected a new folder")
    path = Path(str(record)).expanduser()
    if path.exists() or path.is_symlink():
        raise ConfigurationError(f'--record {record}: exists already; a bag is never '
                                 'overwritten (give a new folder)')
    try:
        return output_folder(str(record)).absolute()
    except ArgumentTypeError as error:
        raise ConfigurationError(f'--record {error}') from None


def _check_names(system: System) -> None:
    from .engine import core_path
    problem = namespace_problem(system.namespace)
    if problem is not None:
        raise ConfigurationError(f'{system.path}: namespace {system.namespace!r} {problem} '
                                 '(ROS namespace rules)')
    for spec in system.nodes:
        problem = node_name_problem(spec.name)
        if problem is not None:
            raise ConfigurationError(f'{system.path}: node name {spec.name!r} {problem} '
                                     '(ROS node name rules)')
        checked = core_path(spec) is not None           # its parameters are checked here
        for flag, rule in split(spec.args)[1]:          # what follows a --ros-args in args
            if flag in ('-p', '--param', '--params-file') and checked:
                raise ConfigurationError(
                    f'{system.path}: node {spec.name!r}: args: {flag} {rule or ""}: give '
                    "parameters in the node's parameters or params_file, where they are checked")
            if flag not in ('-r', '--remap'):
                continue
            if rule is None:
                raise ConfigurationError(f'{system.path}: node {spec.name!r}: args: {flag} '
                                         'without a rule; expected -r FROM:=TO')
            source, sep, target = rule.partition(':=')
            if not sep:
                raise ConfigurationError(f'{system.path}: node {spec.name!r}: remap {rule!r}: '
                                         'expected FROM:=TO')
            source = source.rpartition(':')[2] if not source.startswith('__') else source
            if source in ('__ns', '__node', '__name'):
                raise ConfigurationError(f'{system.path}: node {spec.name!r}: remap {rule!r}: '
                                         "the system file's namespace and the node's name "
                                         'are the launcher\'s to set')
            for name in (source, target):
                problem = topic_problem(name, system.namespace, spec.name)
                if problem is not None:
                    raise ConfigurationError(f'{system.path}: node {spec.name!r}: remap '
                                             f'{rule!r}: topic {name!r} {problem} (ROS topic '
                                             'name rules)')


def _check_programs(system: System, engine: str, kept: list[str] | None) -> None:
    """What starts each node this launch starts (``kept``: those of ``--only``) exists: its
    executable (a process of its own), or its component's module (composed); found, not
    imported or run."""
    if engine == 'inprocess':
        return
    composed = {name for members in containers_of(system, engine == 'composed').values()
                for name in members}
    for label in containers_of(system, engine == 'composed'):
        problem = node_name_problem(label)
        if problem is not None:
            raise ConfigurationError(f'{system.path}: container name {label!r} {problem} '
                                     '(ROS node name rules)')
    for spec in system.nodes:
        if kept is not None and spec.name not in kept:
            continue                              # started elsewhere, maybe on another host
        if spec.name not in composed:
            try:
                find_executable(spec.executable, spec.package)
            except ConfigurationError as error:
                raise ConfigurationError(f'{system.path}: node {spec.name!r}: {error}') from None
            continue
        if not spec.component:
            raise ConfigurationError(f'{system.path}: node {spec.name!r} has no component '
                                     'class and cannot be composed')
        module = spec.component.partition(':')[0]
        try:
            found = importlib.util.find_spec(module)
        except (ImportError, ValueError):
            found = None
        if found is None:
            raise ConfigurationError(f'{system.path}: node {spec.name!r}: component '
                                     f'{spec.component!r}: no module {module!r}')


def _check_topic_names(system: System, spec: NodeSpec, core, overrides) -> None:
    """The topics a node's core takes and publishes (from its parameters: ``tick_topic``,
    ``input_topics``...) are ROS topic names; the parameter that gives a bad one is named."""
    for topic in (*core.inputs, *core.outputs):
        problem = topic_problem(topic, system.namespace, spec.name)
        if problem is None:
            continue
        values = resolve(spec.name, system.namespace, spec.params_files, spec.parameters,
                         overrides)
        given = [name for name, value in values.items() if value == topic
                 or (isinstance(value, (list, tuple)) and topic in value)]
        source = f'parameter {given[0]}: ' if given else ''
        raise ConfigurationError(f'{system.path}: node {spec.name!r}: {source}topic {topic!r} '
                                 f'{problem} (ROS topic name rules)')


def _check_params_files(system: System) -> None:
    for spec in system.nodes:
        for path in spec.params_files:
            ros_parameters(path, spec.name, system.namespace, required=True)


def _check_grid(system: System, cores: dict) -> None:
    """Every period a node publishes at is a multiple of the dynamics' step, and a periodic
    node's period (``TickCore``) a multiple of the period of every input it ticks on (a tick
    between two of its inputs' stamps never completes: the run would stall)."""
    from .engine import absolute
    step = cores['dynamics'].sim.step_ns
    published = {}
    for name, core in cores.items():
        for topic, period in core.output_periods.items():
            if period % step:
                raise ConfigurationError(
                    f'{system.path}: node {name!r} publishes {topic} every {period / NS_PER_S:g}'
                    f' s, not a multiple of the dynamics step {step / NS_PER_S:g} s (the '
                    'lock-step grid)')
            published[absolute(topic, system.namespace)] = (name, period)
    for name, core in cores.items():
        # (period, the inputs it needs) of a periodic node, or of each sensor of a sensors node
        # (a sample is taken on its truth message: apcs_sensors.core.Channel)
        ticks = [(getattr(core, 'period_ns', None), tuple(core.inputs))]
        ticks += [(channel.model.params.period_ns, (channel.codec.truth_topic,))
                  for channel in getattr(core, 'channels', ())]
        for period, topics in ticks:
            if isinstance(period, int):
                _check_ticks(system, name, period, topics, published)


def _check_ticks(system: System, name: str, period: int, topics, published) -> None:
    """A node that ticks every ``period`` [ns] on ``topics``: each a multiple of its
    publisher's period."""
    from .engine import absolute
    for topic in topics:
        source = published.get(absolute(topic, system.namespace))
        if source is not None and source[0] != name and period % source[1]:
            raise ConfigurationError(
                f'{system.path}: node {name!r} ticks every {period / NS_PER_S:g} s on {topic}, '
                f'which {source[0]!r} publishes every {source[1] / NS_PER_S:g} s: expected a '
                'multiple of it (its ticks between two messages never come)')
