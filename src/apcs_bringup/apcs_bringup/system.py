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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from apcs_common.errors import ConfigurationError
from apcs_common.resources import resolve_path
from apcs_common.yamlfile import read_mapping


# every key a system file may hold (docs/SYSTEM_FILE.md describes each; a test keeps it in step)
SYSTEM_KEYS = ('apcs_system', 'name', 'description', 'namespace', 'domain_id', 'on_node_exit',
               'nodes', 'containers')
NODE_KEYS = ('name', 'package', 'executable', 'component', 'core', 'params_file', 'parameters',
             'args')
CONTAINER_KEYS = ('name', 'nodes')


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
    path = Path(path).resolve()
    data = read_mapping(path, 'system file')
    unknown = sorted(set(data) - set(SYSTEM_KEYS))
    if unknown:
        raise ConfigurationError(f'{path}: unexpected key(s) {unknown}; expected '
                                 f'{sorted(SYSTEM_KEYS)}')
    if data.get('apcs_system') != 1:
        raise ConfigurationError(f'{path}: apcs_system: got {data.get("apcs_system")!r}, '
                                 'expected 1')
    base = path.parent
    nodes = []
    for i, raw in enumerate(data.get('nodes') or []):
        where = f'{path}: nodes[{i}]'
        if not isinstance(raw, dict) or not raw.get('name') or not raw.get('executable'):
            raise ConfigurationError(f'{where}: expected a mapping with name and executable')
        extra = sorted(set(raw) - set(NODE_KEYS))
        if extra:
            raise ConfigurationError(f'{where}: unexpected key(s) {extra}; expected '
                                     f'{sorted(NODE_KEYS)}')
        files = raw.get('params_file') or []
        files = [files] if isinstance(files, str) else list(files)
        params_files = tuple(_resolve(base, f, f'{where}.params_file') for f in files)
        parameters = dict(raw.get('parameters') or {})
        for key, value in parameters.items():
            if key.endswith('_file') and isinstance(value, str) and value:
                parameters[key] = str(_resolve(base, value, f'{where}.parameters.{key}'))
        executable, package = _executable(base, raw, where)
        nodes.append(NodeSpec(raw['name'], executable, raw.get('component', ''),
                              params_files, parameters,
                              tuple(str(a) for a in raw.get('args') or ()),
                              str(raw.get('core') or ''), package))
    names = [n.name for n in nodes]
    if len(set(names)) != len(names) or not nodes:
        raise ConfigurationError(f'{path}: nodes: expected at least one node, names unique '
                                 f'(got {names})')
    containers = {}
    for i, raw in enumerate(data.get('containers') or []):
        if not isinstance(raw, dict) or set(raw) - set(CONTAINER_KEYS):
            raise ConfigurationError(f'{path}: containers[{i}]: expected a mapping with keys '
                                     f'{list(CONTAINER_KEYS)}, got {raw!r}')
        members = tuple(raw.get('nodes') or [])
        for member in members:
            if member not in names:
                raise ConfigurationError(f'{path}: container {raw.get("name")!r} names '
                                         f'unknown node {member!r}; nodes are {names}')
        containers[str(raw.get('name'))] = members
    domain = data.get('domain_id', 'auto')
    if domain != 'auto' and (not isinstance(domain, int) or not 0 <= domain <= 232):
        raise ConfigurationError(f'{path}: domain_id: got {domain!r}, expected auto or 0..232')
    namespace = str(data.get('namespace', '/apcs'))
    if not namespace.startswith('/'):
        raise ConfigurationError(f'{path}: namespace {namespace!r} must start with /')
    on_node_exit = data.get('on_node_exit', 'stop')
    if on_node_exit not in ('stop', 'continue'):
        raise ConfigurationError(f"{path}: on_node_exit: got {on_node_exit!r}, expected 'stop' "
                                 "or 'continue'")
    return System(str(data.get('name', path.stem)), str(data.get('description', '')), namespace,
                  None if domain == 'auto' else domain, tuple(nodes), containers, path,
                  on_node_exit)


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
