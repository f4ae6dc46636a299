"""Node parameters without ROS: the one reader of ROS 2 parameter files, and the parameter
source a node's core declares its parameters through.

A core (``apcs_common.core``) asks for each of its parameters by name, with its default, a
description and a unit (``source.get(...)``). Under rclpy the source declares a ROS parameter
(``apcs_common.ros.core_node.NodeParameters``); without ROS (the in-process engine, tests,
campaigns) it is a :class:`Parameters` over values resolved as a ROS 2 node resolves them:
parameter files first (in order), then the system file's ``parameters``, then ``--set``
(:func:`resolve`). The same declarations serve both, so a node computes the same thing from the
same configuration on every transport.
"""

from __future__ import annotations

import array
import difflib
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from .errors import ApcsError, ParameterError
from .yamlfile import read_mapping

ROS_KEYS = frozenset({'use_sim_time'})
"""Parameters every ROS 2 node has (rclpy declares them); no apcs core reads them."""


class Declared(NamedTuple):
    """One parameter as a core declared it."""

    name: str
    default: Any
    description: str
    unit: str
    kind: str = ''          # its ROS type when the default does not tell (an empty list)

    @property
    def type(self) -> str:
        """The parameter's type as ROS 2 names it (``double``, ``string[]``, ...): ``kind``
        if given, else the default's (:func:`type_of`)."""
        return self.kind or type_of(self.default)


def type_of(value: Any) -> str:
    """The ROS 2 parameter type of a value: ``bool``, ``integer``, ``double``, ``string`` or
    an array of one of them (``double[]``; a list of integers and floats is ``double[]``, an
    empty list ``array``)."""
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, str):
        return 'string'
    if isinstance(value, (list, tuple, array.array)):
        kinds = {type_of(v) for v in value}
        if not kinds:
            return 'array'
        if kinds == {'integer', 'double'}:
            return 'double[]'
        return f'{kinds.pop()}[]' if len(kinds) == 1 else 'array'
    return type(value).__name__


def flatten(mapping: Mapping, prefix: str = '') -> dict[str, Any]:
    """Nested ``ros__parameters`` as ROS 2 names them: keys joined by dots."""
    flat: dict[str, Any] = {}
    for key, value in mapping.items():
        if isinstance(value, Mapping):
            flat.update(flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def section_applies(key: str, node_name: str, namespace: str | None = '/') -> bool:
    """Whether a parameter file's top-level key names this node: ``/**``, the node's name
    (``acs``, ``/acs``), its fully qualified name (``/apcs/acs``) or ``/**/acs``, as rcl
    matches them for the names apcs uses. ``namespace`` None: the node's namespace is not
    known (a file read on its own), a section of the node's name in any namespace applies."""
    if namespace is None:
        return key.rstrip('/').rpartition('/')[2] in ('**', node_name)
    namespace = '/' + namespace.strip('/') if namespace.strip('/') else ''
    full = f'{namespace}/{node_name}'
    return key in ('/**', node_name, f'/{node_name}', full, full.lstrip('/'),
                   f'/**/{node_name}', f'{namespace}/**' if namespace else '/**')


def ros_parameters(path: str | Path, node_name: str, namespace: str | None = None,
                   required: bool = False) -> dict[str, Any]:
    """The ``ros__parameters`` of the sections of a ROS 2 parameter file that apply to the
    node (:func:`section_applies`; ``namespace`` None: any), merged in file order (a later section wins), nested keys
    flattened with dots (``truth: {modes_period: 0.01}`` is ``truth.modes_period``).

    Args:
        required: refuse a file with no section for this node (a file given to one node).

    Raises:
        ParameterError: naming the file and the problem (missing, a directory, not YAML, a
            section without a ``ros__parameters`` mapping).
    """
    data = read_mapping(path, 'parameter file', ParameterError)
    merged: dict[str, Any] = {}
    found = False
    for key, section in data.items():
        if not isinstance(key, str) or not section_applies(key, node_name, namespace):
            continue
        if not isinstance(section, Mapping) or not isinstance(
                section.get('ros__parameters'), Mapping):
            raise ParameterError(f'{path}: {key}: expected a "ros__parameters" mapping')
        merged.update(flatten(section['ros__parameters']))
        found = True
    if required and not found:
        raise ParameterError(f"{path}: no '/**' or '{node_name}' section with 'ros__parameters'")
    return merged


def resolve(node_name: str, namespace: str, params_files: Iterable[str | Path] = (),
            parameters: Mapping[str, Any] | None = None,
            overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A node's parameter values as ROS 2 resolves them: parameter files in order, then
    ``parameters`` (the system file's), then ``overrides`` (``--set``: strings are read as
    YAML, as ``-p name:=value`` is)."""
    values: dict[str, Any] = {}
    for path in params_files:
        values.update(ros_parameters(path, node_name, namespace))
    values.update(parameters or {})
    for name, value in (overrides or {}).items():
        values[name] = command_line_value(value) if isinstance(value, str) else value
    return values


def command_line_value(text: str) -> Any:
    """A ``-p name:=value`` text as ROS 2 reads it: YAML, where a plain scalar that reads as
    an integer or a float is one (rcl takes ``1e-1`` as 0.1, PyYAML as a string)."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    if isinstance(value, str):
        return _number_or_text(value)
    if isinstance(value, list):
        return [_number_or_text(v) if isinstance(v, str) else v for v in value]
    return value


def _number_or_text(text: str) -> Any:
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def plain(value: Any) -> Any:
    """rclpy's parameter values in plain Python: arrays as lists."""
    if isinstance(value, array.array):
        return value.tolist()
    return value


class Parameters:
    """A parameter source over resolved values: ``get`` returns the value given for a name, or
    the default, and records the declaration.

    Args:
        values: name -> value (ROS 2 names: nested keys joined by dots).
        where: what the values are, for error messages (e.g. 'node acs').
    """

    def __init__(self, values: Mapping[str, Any] | None = None, where: str = 'parameters'):
        self.values = dict(values or {})
        self.where = where
        self.declared: dict[str, Declared] = {}

    def get(self, name: str, default: Any, description: str = '', unit: str = '',
            kind: str = '') -> Any:
        """The value given for ``name``, else ``default``; ``kind``: the ROS type when the
        default does not tell it (an empty list: ``double[]``, ``string[]``)."""
        self.declared[name] = Declared(name, default, description, unit, kind)
        return plain(self.values.get(name, default))

    def given(self, name: str) -> bool:
        return name in self.values

    def unknown(self) -> list[str]:
        """Names given but never declared (a typo, or a parameter of another node)."""
        return sorted(set(self.values) - set(self.declared) - ROS_KEYS)

    def check_unknown(self) -> None:
        """Refuse a value whose name the node does not declare, naming the closest one."""
        for name in self.unknown():
            close = difflib.get_close_matches(name, list(self.declared), n=1)
            hint = f'; did you mean {close[0]!r}?' if close else ''
            raise ParameterError(f'{self.where}: unknown parameter {name!r}{hint} (declared: '
                                 f'{", ".join(sorted(self.declared))})')


def collect(build: Callable[[Parameters], Any], values: Mapping[str, Any] | None = None
            ) -> tuple[list[Declared], str | None]:
    """The parameters that ``build(source)`` (a core's constructor) declares, in order,
    without running anything: a :class:`Parameters` over ``values`` (none: every default)
    records the declarations. A core declares all its parameters before it refuses any (the
    rule of every apcs core), so a configuration it refuses (the defaults of a node that needs
    a file) still gives the whole list; the refusal is returned as its message (None: the
    core was built). With ``values`` that the core refuses, what the defaults declare is added
    to what was declared before the refusal."""
    declared, refused = _declared(build, values)
    if refused is not None and values:
        for name, item in _declared(build, None)[0].items():
            declared.setdefault(name, item)
    return list(declared.values()), refused


def _declared(build, values) -> tuple[dict[str, Declared], str | None]:
    source = Parameters(values)
    try:
        build(source)
    except ApcsError as exc:
        return source.declared, str(exc)
    return source.declared, None
