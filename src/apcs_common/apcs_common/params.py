"""Node parameters without ROS: the one reader of ROS 2 parameter files, and the parameter
source a node's core declares its parameters through.

A core (``apcs_common.core``) asks for each of its parameters by name, with its default, a
description, a unit and the rule of the values it accepts (``source.get(..., rule=...)``,
:class:`Rule`: type, finite, range, list length, choices; checked by every source, shown in
``--help`` and docs/NODES.md). Under rclpy the source declares a ROS parameter
(``apcs_common.ros.core_node.NodeParameters``); without ROS (the in-process engine, tests,
campaigns) it is a :class:`Parameters` over values resolved as a ROS 2 node resolves them:
parameter files first (in order), then the system file's ``parameters``, then ``--set``
(:func:`resolve`). The same declarations serve both, so a node computes the same thing from the
same configuration on every transport.
"""

from __future__ import annotations

import array
import difflib
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from .errors import ApcsError, ParameterError
from .yamlfile import Loader, loads, read_mapping

ROS_KEYS = frozenset({'use_sim_time', 'start_type_description_service'})
"""Parameters every ROS 2 node has (rclpy 7, Jazzy, declares them); no apcs core reads them,
and a node accepts them on every transport (``Parameters``, ``ros.core_node``)."""


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _is_list(value: Any) -> bool:
    return isinstance(value, (list, tuple, array.array))


def _bound(value: float) -> str:
    return str(value) if isinstance(value, int) else f'{value:g}'


@dataclass(frozen=True)
class Rule:
    """What a parameter accepts, stated where it is declared (``source.get(..., rule=)``).

    Build one with :func:`number`, :func:`integer`, :func:`numbers`, :func:`string`,
    :func:`strings`, :func:`choice` or, for a parameter whose rule a validated record of the
    core checks (``AcsParams``, ``SensorParams``, ...), :func:`checked_by` (its text only).

    Attributes:
        kind: 'number' (a float; an integer is accepted), 'integer', 'numbers' (a list of
            numbers), 'string', 'strings' (a list of strings), '' (checked elsewhere).
        above, minimum, below, maximum: bounds of a number (or of each number of a list):
            > above, >= minimum, < below, <= maximum.
        finite: refuse NaN and infinities.
        length: the length of a list (None: any).
        choices: the values a string (or each string of a list) may take.
        nonempty: refuse an empty string (or empty strings in a list).
        unique: refuse a list that names a value twice.
        also: values accepted besides the range (e.g. -1: never), each with its meaning.
        text: the rule's words when it is checked elsewhere (kind ''), else a note added to
            them (``< 0: never``).
    """

    kind: str
    above: float | None = None
    minimum: float | None = None
    below: float | None = None
    maximum: float | None = None
    finite: bool = True
    length: int | None = None
    choices: tuple[str, ...] = ()
    nonempty: bool = False
    unique: bool = False
    also: tuple[tuple[float, str], ...] = ()
    text: str = ''

    def _range(self) -> str:
        parts = [f'{op} {_bound(v)}' for op, v in (('>', self.above), ('>=', self.minimum),
                                                    ('<', self.below), ('<=', self.maximum))
                 if v is not None]
        return ' and '.join(parts)

    def _one(self) -> str:
        """The words of one value (of a number, a string, an item of a list)."""
        if self.kind in ('string', 'strings'):
            if self.choices:
                return 'one of ' + ', '.join(repr(c) for c in self.choices)
            return 'a non-empty string' if self.nonempty else 'a string'
        kind = 'an integer' if self.kind == 'integer' else (
            'a finite number' if self.finite else 'a number')
        bounds = self._range()
        return f'{kind} {bounds}' if bounds else kind

    @property
    def expected(self) -> str:
        """The rule in words, as --help and errors give it (``a finite number > 0``)."""
        if not self.kind:
            return self.text
        if self.kind in ('numbers', 'strings'):
            size = f'{self.length} ' if self.length is not None else ''
            if self.kind == 'numbers':
                words = f'a list of {size}finite numbers'
                each = self._range()
            else:
                words = f'a list of {size}strings'
                each = self._one() if self.choices else ''
                words += ', none empty' if self.nonempty and not self.choices else ''
            words += f', each {each}' if each else ''
            return words + (', none twice' if self.unique else '')
        words = self._one()
        for value, meaning in self.also:
            words += f', or {_bound(value)} ({meaning})'
        return f'{words} ({self.text})' if self.text else words

    def _number_ok(self, value: float) -> bool:
        if self.finite and not math.isfinite(value):
            return False
        if math.isnan(value):
            return False
        return ((self.above is None or value > self.above)
                and (self.minimum is None or value >= self.minimum)
                and (self.below is None or value < self.below)
                and (self.maximum is None or value <= self.maximum))

    def _string_ok(self, value: Any) -> bool:
        return isinstance(value, str) and (not self.nonempty or value != '') and (
            not self.choices or value in self.choices)

    def check(self, name: str, value: Any, unit: str = '') -> Any:
        """``value`` if it follows the rule (a number as a float, a list as a list), else
        ParameterError ``<name> = <value>: expected <the rule> [<unit>]``."""
        if not self.kind:
            return value
        if self.kind == 'number':
            if _is_number(value) and (any(value == v for v, _ in self.also)
                                      or self._number_ok(float(value))):
                return float(value)
        elif self.kind == 'integer':
            if isinstance(value, int) and not isinstance(value, bool) and self._number_ok(
                    value):
                return value
        elif self.kind == 'string':
            if self._string_ok(value):
                return value
        elif _is_list(value) and (self.length is None or len(value) == self.length) and (
                not self.unique or len(set(value)) == len(value)):
            items = list(value)
            if self.kind == 'numbers' and all(_is_number(v) and self._number_ok(float(v))
                                              for v in items):
                return [float(v) for v in items]
            if self.kind == 'strings' and all(self._string_ok(v) for v in items):
                return items
        unit = f' [{unit}]' if unit and self.kind not in ('string', 'strings') else ''
        raise ParameterError(f'{name} = {value!r}: expected {self.expected}{unit}')


def number(*, above: float | None = None, minimum: float | None = None,
           below: float | None = None, maximum: float | None = None, finite: bool = True,
           also: Mapping[float, str] | None = None, note: str = '') -> Rule:
    """A number (an integer is accepted, given back as a float), finite unless ``finite`` is
    False, within the bounds; ``also``: values accepted besides, value -> meaning; ``note``:
    what a value means, added to the rule's words."""
    return Rule('number', above, minimum, below, maximum, finite,
                also=tuple((also or {}).items()), text=note)


def integer(*, minimum: int | None = None, maximum: int | None = None) -> Rule:
    return Rule('integer', minimum=minimum, maximum=maximum)


def numbers(*, length: int | None = None, above: float | None = None,
            minimum: float | None = None, below: float | None = None,
            maximum: float | None = None) -> Rule:
    """A list of finite numbers (integers accepted), each within the bounds."""
    return Rule('numbers', above, minimum, below, maximum, length=length)


def string(*, nonempty: bool = False) -> Rule:
    return Rule('string', nonempty=nonempty)


def choice(options: Iterable[str]) -> Rule:
    return Rule('string', choices=tuple(options))


def strings(*, choices: Iterable[str] = (), nonempty: bool = False,
            unique: bool = False) -> Rule:
    return Rule('strings', choices=tuple(choices), nonempty=nonempty, unique=unique)


def checked_by(text: str) -> Rule:
    """The rule of a parameter that a validated record of the core checks (its words only,
    for --help; the record's are the checks and the errors)."""
    return Rule('', text=text)


class Declared(NamedTuple):
    """One parameter as a core declared it."""

    name: str
    default: Any
    description: str
    unit: str
    kind: str = ''          # its ROS type when the default does not tell (an empty list)
    rule: Rule | None = None

    @property
    def type(self) -> str:
        """The parameter's type as ROS 2 names it (``double``, ``string[]``, ...): ``kind``
        if given, else the default's (:func:`type_of`)."""
        return self.kind or type_of(self.default)

    @property
    def expected(self) -> str:
        """What the parameter accepts, in words ('' when the core states no rule)."""
        return self.rule.expected if self.rule is not None else ''

    def check(self, value: Any) -> Any:
        """The value as the core gets it (numbers as floats), or ParameterError naming the
        parameter, the value and the rule."""
        value = plain(value)
        return value if self.rule is None else self.rule.check(self.name, value, self.unit)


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
    an integer or a float is one (rcl takes ``1e-1`` as 0.1, PyYAML as a string); a quoted
    one stays a string (``['1', '1']`` is a list of strings, as rcl reads it)."""
    try:
        value = loads(text)
        node = yaml.compose(text, Loader=Loader)
    except yaml.YAMLError:
        return text
    if isinstance(node, yaml.SequenceNode) and isinstance(value, list):
        return [_plain_scalar(item, v) for item, v in zip(node.value, value)]
    return _plain_scalar(node, value)


def _plain_scalar(node, value: Any) -> Any:
    if isinstance(value, str) and isinstance(node, yaml.ScalarNode) and node.style is None:
        return _number_or_text(value)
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

    def __init__(self, values: Mapping[str, Any] | None = None, where: str = 'parameters',
                 defer: bool = False):
        self.values = dict(values or {})
        self.where = where
        self.declared: dict[str, Declared] = {}
        self.defer = defer
        self.refused: str | None = None

    def get(self, name: str, default: Any, description: str = '', unit: str = '',
            kind: str = '', rule: Rule | None = None) -> Any:
        """The value given for ``name``, else ``default``, checked by ``rule``; ``kind``: the
        ROS type when the default does not tell it (an empty list: ``double[]``,
        ``string[]``).

        Raises:
            ParameterError: the value breaks the rule (with ``defer``: the first refusal is
                kept in ``refused`` and the default returned, so that every declaration is
                recorded).
        """
        declared = self.declared[name] = Declared(name, default, description, unit, kind,
                                                  rule)
        try:
            return declared.check(self.values.get(name, default))
        except ParameterError as exc:
            if not self.defer:
                raise
            self.refused = self.refused or str(exc)
            return plain(default)

    def given(self, name: str) -> bool:
        return name in self.values

    def unknown(self) -> list[str]:
        """Names given but never declared (a typo, or a parameter of another node)."""
        return sorted(set(self.values) - set(self.declared) - ROS_KEYS)

    def check_unknown(self) -> None:
        """Refuse a value whose name the node does not declare, naming the closest one."""
        check_unknown(self.where, self.unknown(), self.declared)


def check_unknown(where: str, unknown: Iterable[str], declared: Iterable[str]) -> None:
    """Refuse the first of ``unknown`` (names given that the node does not declare), naming
    the closest of ``declared``: the one rule for every transport."""
    declared = sorted(declared)
    for name in sorted(unknown):
        close = difflib.get_close_matches(name, declared, n=1) or [
            other for other in declared if other.startswith(name) or name.startswith(other)][:1]
        hint = f'; did you mean {close[0]!r}?' if close else ''
        raise ParameterError(f'{where}: unknown parameter {name!r}{hint} (declared: '
                             f'{", ".join(declared)})')


def collect(build: Callable[[Parameters], Any], values: Mapping[str, Any] | None = None
            ) -> tuple[list[Declared], str | None]:
    """The parameters that ``build(source)`` (a core's constructor) declares, in order,
    without running anything: a :class:`Parameters` over ``values`` (none: every default)
    records the declarations. A core declares all its parameters before it refuses any (the
    rule of every apcs core), so a configuration it refuses (the defaults of a node that needs
    a file) still gives the whole list; the refusal is returned as its message (None: the
    core was built). A value that breaks its declaration's rule is noted and the default
    taken in its place (``Parameters(defer=True)``), so the declarations after it are listed
    too. With ``values`` that the core refuses, what the defaults declare is added
    to what was declared before the refusal."""
    declared, refused = _declared(build, values)
    if refused is not None and values:
        for name, item in _declared(build, None)[0].items():
            declared.setdefault(name, item)
    return list(declared.values()), refused


def _declared(build, values) -> tuple[dict[str, Declared], str | None]:
    source = Parameters(values, defer=True)
    try:
        build(source)
    except ApcsError as exc:
        return source.declared, source.refused or str(exc)
    return source.declared, source.refused
