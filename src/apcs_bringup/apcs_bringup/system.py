"""System descriptions: which nodes make a run, with which parameters (no ROS).

    apcs_system: 1
    name: ets6
    description: ...
    namespace: /apcs
    domain_id: auto            # or 0..232
    nodes:
      - name: dynamics
        package: apcs_dynamics                     # optional: the component's top package
        executable: apcs-dynamics                  # the package's executable (or a path)
        args: []                                   # arguments before --ros-args
        component: apcs_dynamics.ros.node:DynamicsNode   # class, for composition
        core: apcs_dynamics.core:DynamicsCore      # pure core, for --engine inprocess
        params_file: package://apcs_dynamics/config/dynamics.yaml   # or relative to this file
        parameters: {plant_file: ../plants/ets6.yaml, end_time: 60.0}
    on_node_exit: stop         # or continue: a node that dies is reported, the run goes on
    containers:                # optional: nodes composed in one process on one executor
      - name: everything
        nodes: [dynamics, sensors, acs, adcs, scenario]

Parameters whose name ends in ``_file``, ``params_file`` and an ``executable`` that contains a
``/`` are paths: ``package://<pkg>/<path>`` (in the package's share directory, found through the
ament index or the source tree: ``apcs_common.resources``), absolute, or relative to the system
file. A bare ``executable`` is the name of one of ``package``'s executables, looked up in the
package's ``lib/<package>/`` (colcon), beside the interpreter (a venv), then on PATH.
docs/SYSTEM_FILE.md has every key.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from apcs_common.errors import ConfigurationError
from apcs_common.lease import DOMAIN_IDS
from apcs_common.resources import resolve_path
from apcs_common.rosnames import parameter_name_problem
from apcs_common.yamlfile import read_mapping


# every key a system file may hold (docs/SYSTEM_FILE.md describes each; a test keeps it in step)
SYSTEM_KEYS = ('apcs_system', 'name', 'description', 'namespace', 'domain_id', 'on_node_exit',
               'nodes', 'containers')
NODE_KEYS = ('name', 'package', 'executable', 'component', 'core', 'params_file', 'parameters',
             'args')
CONTAINER_KEYS = ('name', 'nodes')
_CLASS = re.compile(r'[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*\Z')


@dataclass(frozen=True)
class NodeSpec:
    name: str
    executable: str
    component: str
    params_files: tuple[Path, ...]
    parameters: dict[str, Any] = field(default_factory=dict)
    args: tuple[str, ...] = ()        # command-line arguments before --ros-args
    core: str = ''                    # 'module:Class' of the node's pure core (no rclpy)
    package: str = ''                 # the ROS package whose executable this is ('' for a path)

    def ros_args(self, namespace: str, extra: dict[str, Any] | None = None) -> list[str]:
        """The ``--ros-args`` of this node, as a process or a component."""
        args = ['--ros-args', '-r', f'__ns:={namespace}', '-r', f'__node:={self.name}',
                '-p', 'use_sim_time:=true']
        for path in self.params_files:
            args += ['--params-file', str(path)]
        for key, value in {**self.parameters, **(extra or {})}.items():
            args += ['-p', f'{key}:={_ros_value(value)}']
        return args


@dataclass(frozen=True)
class System:
    name: str
    description: str
    namespace: str
    domain_id: int | None           # None: choose one per run
    nodes: tuple[NodeSpec, ...]
    containers: dict[str, tuple[str, ...]]
    path: Path
    on_node_exit: str = 'stop'
    elsewhere: tuple[str, ...] = ()  # nodes of the system run by another launch (--only)

    def node(self, name: str) -> NodeSpec:
        for spec in self.nodes:
            if spec.name == name:
                return spec
        raise ConfigurationError(f'{self.path}: no node named {name!r}')


def load_system(path: str | Path) -> System:
    """A system file, its structure checked: every key known and of its type (the check of
    what the values mean for a run is ``check.check``).

    Raises:
        ConfigurationError: one line naming the file, the key and what was expected.
    """
    path = Path(path).resolve()
    data = read_mapping(path, 'system file')
    unknown = sorted(set(data) - set(SYSTEM_KEYS), key=str)
    if unknown:
        raise ConfigurationError(f'{path}: unexpected key(s) {unknown}; expected '
                                 f'{sorted(SYSTEM_KEYS)}')
    version = data.get('apcs_system')
    if type(version) is not int or version != 1:
        raise ConfigurationError(f'{path}: apcs_system: got {version!r}, expected 1')
    for key in ('name', 'description', 'namespace'):
        if key in data and not isinstance(data[key], str):
            raise ConfigurationError(f'{path}: {key}: got {data[key]!r}, expected a text')
    base = path.parent
    raw_nodes = data.get('nodes')
    if not isinstance(raw_nodes, list) or not raw_nodes:
        raise ConfigurationError(f'{path}: nodes: got {raw_nodes!r}, expected a list of at '
                                 'least one node (mappings with name and executable)')
    nodes = [_node(base, raw, f'{path}: nodes[{i}]') for i, raw in enumerate(raw_nodes)]
    names = [n.name for n in nodes]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise ConfigurationError(f'{path}: nodes: {", ".join(map(repr, twice))} named twice; '
                                 'expected unique node names')
    containers = _containers(path, data.get('containers'), names)
    domain = data.get('domain_id', 'auto')
    if domain != 'auto' and (type(domain) is not int or domain not in DOMAIN_IDS):
        raise ConfigurationError(f'{path}: domain_id: got {domain!r}, expected auto or an '
                                 'integer 0..232')
    namespace = data.get('namespace', '/apcs')
    if not namespace.startswith('/'):
        raise ConfigurationError(f'{path}: namespace {namespace!r} must start with /')
    on_node_exit = data.get('on_node_exit', 'stop')
    if on_node_exit not in ('stop', 'continue'):
        raise ConfigurationError(f"{path}: on_node_exit: got {on_node_exit!r}, expected 'stop' "
                                 "or 'continue'")
    return System(data.get('name', path.stem), data.get('description', ''), namespace,
                  None if domain == 'auto' else domain, tuple(nodes), containers, path,
                  on_node_exit)


def _node(base: Path, raw: Any, where: str) -> NodeSpec:
    """One entry of ``nodes``, each key's type checked."""
    if not isinstance(raw, dict):
        raise ConfigurationError(f'{where}: got {raw!r}, expected a mapping with name and '
                                 'executable')
    extra = sorted(set(raw) - set(NODE_KEYS), key=str)
    if extra:
        raise ConfigurationError(f'{where}: unexpected key(s) {extra}; expected '
                                 f'{sorted(NODE_KEYS)}')
    for key in ('name', 'executable'):
        if not isinstance(raw.get(key), str) or not raw[key]:
            raise ConfigurationError(f'{where}.{key}: got {raw.get(key)!r}, expected a '
                                     'non-empty text')
    for key in ('component', 'core'):
        value = raw.get(key)
        if value is not None and not (isinstance(value, str) and _CLASS.match(value)):
            raise ConfigurationError(f"{where}.{key}: got {value!r}, expected 'module:Class' "
                                     '(e.g. apcs_acs.ros.node:AcsNode)')
    files = raw.get('params_file') or []
    files = [files] if isinstance(files, str) else files
    if not isinstance(files, list) or not all(isinstance(f, str) and f for f in files):
        raise ConfigurationError(f'{where}.params_file: got {raw.get("params_file")!r}, '
                                 'expected a path or a list of paths')
    params_files = tuple(_resolve(base, f, f'{where}.params_file') for f in files)
    for file in params_files:
        if file.is_dir():
            raise ConfigurationError(f'{where}.params_file: {file} is a directory, expected '
                                     'a parameter file')
    parameters = raw.get('parameters')
    if parameters is None:
        parameters = {}
    if not isinstance(parameters, dict):
        raise ConfigurationError(f'{where}.parameters: got {parameters!r}, expected a mapping '
                                 'of parameter names to values')
    parameters = _parameters(base, parameters, f'{where}.parameters')
    args = raw.get('args')
    if args is None:
        args = []
    if not isinstance(args, list) or not all(isinstance(a, (str, int, float))
                                             and not isinstance(a, bool) for a in args):
        raise ConfigurationError(f'{where}.args: got {args!r}, expected a list of texts '
                                 '(the arguments before --ros-args)')
    executable, package = _executable(base, raw, where)
    return NodeSpec(raw['name'], executable, raw.get('component') or '', params_files,
                    parameters, tuple(str(a) for a in args), raw.get('core') or '', package)


def _parameters(base: Path, parameters: dict, where: str) -> dict[str, Any]:
    """A node's ``parameters``: nested mappings flattened with dots (as in a ROS parameter
    file), paths (``*_file``) resolved, every value a ROS parameter value."""
    flat: dict[str, Any] = {}

    def walk(mapping: dict, prefix: str) -> None:
        for key, value in mapping.items():
            if not isinstance(key, str) or not key:
                raise ConfigurationError(f'{where}: key {key!r}: expected a parameter name '
                                         '(a text)')
            name = f'{prefix}{key}'
            if isinstance(value, dict):
                walk(value, f'{name}.')
                continue
            if value is None:
                raise ConfigurationError(f'{where}.{name}: null; expected a value (or leave '
                                         'the parameter out for its default)')
            if isinstance(value, list) and not all(
                    isinstance(v, (str, int, float, bool)) for v in value):
                raise ConfigurationError(f'{where}.{name}: got {value!r}, expected a list of '
                                         'numbers, texts or booleans')
            if name.endswith('_file'):
                if not isinstance(value, str):
                    raise ConfigurationError(f'{where}.{name}: got {value!r}, expected a path')
                if value:
                    value = str(_resolve(base, value, f'{where}.{name}'))
            flat[name] = value
    walk(parameters, '')
    for name in flat:
        problem = parameter_name_problem(name)
        if problem is not None:
            raise ConfigurationError(f'{where}: parameter name {name!r} {problem} (ROS '
                                     'parameter name rules)')
    return flat


def _containers(path: Path, raw: Any, names: list[str]) -> dict[str, tuple[str, ...]]:
    """``containers``: a list of {name, nodes}; a node in one container at most."""
    if raw is None:
        return {}
    if not isinstance(raw, list):
        raise ConfigurationError(f'{path}: containers: got {raw!r}, expected a list of '
                                 'mappings with keys name and nodes')
    containers: dict[str, tuple[str, ...]] = {}
    placed: dict[str, str] = {}
    for i, item in enumerate(raw):
        where = f'{path}: containers[{i}]'
        if not isinstance(item, dict) or set(item) - set(CONTAINER_KEYS):
            raise ConfigurationError(f'{where}: expected a mapping with keys '
                                     f'{list(CONTAINER_KEYS)}, got {item!r}')
        label, members = item.get('name'), item.get('nodes')
        if not isinstance(label, str) or not label:
            raise ConfigurationError(f'{where}.name: got {label!r}, expected a non-empty text')
        if label in containers:
            raise ConfigurationError(f'{where}.name: container {label!r} named twice')
        if not isinstance(members, list) or not members:
            raise ConfigurationError(f'{where}.nodes: got {members!r}, expected a list of at '
                                     'least one node name')
        for member in members:
            if member not in names:
                raise ConfigurationError(f'{path}: container {label!r} names unknown node '
                                         f'{member!r}; nodes are {names}')
            if member in placed:
                raise ConfigurationError(f'{path}: node {member!r} is in two containers '
                                         f'({placed[member]!r} and {label!r})')
            placed[member] = label
        containers[label] = tuple(members)
    return containers


def _resolve(base: Path, value: str, where: str) -> Path:
    try:
        return resolve_path(value, base)
    except ConfigurationError as error:
        raise ConfigurationError(f'{where}: {error}') from None


def _executable(base: Path, raw: dict, where: str) -> tuple[str, str]:
    """(executable, package) of a node entry: a path (with a ``/``) resolved like the other
    paths, with no package; a bare name with its ``package`` (default: the top package of the
    node's component or core class)."""
    executable = str(raw['executable'])
    package = raw.get('package')
    if '/' in executable:
        if package:
            raise ConfigurationError(f'{where}: package {package!r} given with an executable '
                                     f'path {executable!r}; give one or the other')
        found = _resolve(base, executable, f'{where}.executable')     # checked to exist
        if found.is_dir():
            raise ConfigurationError(f'{where}.executable: {executable!r} is a directory, '
                                     'expected a program')
        if not os.access(found, os.X_OK):
            raise ConfigurationError(f'{where}.executable: {executable!r} is not executable '
                                     '(chmod +x, or name the interpreter and give the script '
                                     'in args)')
        if executable.startswith('package://'):
            return str(found), ''
        # absolute with its links kept: a venv's bin/python is a link whose target has no venv
        return os.path.abspath(base / Path(executable).expanduser()), ''
    if package is None:
        owner = str(raw.get('component') or raw.get('core') or '')
        package = owner.partition(':')[0].partition('.')[0]
    if not isinstance(package, str) or (package and not package.isidentifier()):
        raise ConfigurationError(f'{where}.package: got {package!r}, expected a ROS package name')
    return executable, package


def _ros_value(value: Any) -> str:
    """A value as ROS 2 command-line YAML (``-p name:=value``)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(_ros_value(v) if not isinstance(v, str) else f"'{v}'"
                               for v in value) + ']'
    return str(value)
