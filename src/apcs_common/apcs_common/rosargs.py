"""A node's command line as rcl reads it, without ROS: ``--help``, the ``--ros-args`` that
name the node and give its parameters, and the one rewrite apcs makes before rcl sees them.

rcl takes the arguments between ``--ros-args`` and ``--`` (or the end) as ROS arguments
(``-r``/``--remap RULE``, ``-p``/``--param NAME:=VALUE``, ``--params-file FILE``, log options);
the others are the program's. A ``-h`` or ``--help`` among the program's asks for the node's
help (``apcs_common.nodehelp``).

rcl refuses a list that mixes integers and floats (``-p input_periods:=[0.1, 1, 0.01]`` or the
same list in a parameter file: "Sequence should be of same type"), before the node exists; a
ROS user expects the integer to be taken as the double it stands for, as a single integer is
(every apcs parameter is declared with dynamic typing and its core converts). :func:`normalised`
therefore writes the integers of such a list as floats: in a ``-p`` value, and in a parameter
file (a copy written beside the process, only when the file has such a list).
"""

from __future__ import annotations

import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from .params import command_line_value, ros_parameters
from .yamlfile import loads

ROS_ARGS, END = '--ros-args', '--'
HELP = ('-h', '--help')
# ROS arguments followed by a value (rcl's rcl_parse_arguments)
WITH_VALUE = frozenset({'-r', '--remap', '-p', '--param', '--params-file', '-e', '--enclave',
                        '--log-level', '--log-config-file', '--log-file-name'})
PARAM_FLAGS = ('-p', '--param')


def split(argv: Sequence[str]) -> tuple[list[str], list[tuple[str, str | None]]]:
    """(the program's arguments, the ROS arguments as (flag, value or None))."""
    program, ros = [], []
    inside = False
    args = list(argv)
    i = 0
    while i < len(args):
        token = args[i]
        i += 1
        if token == ROS_ARGS:
            inside = True
        elif inside and token == END:
            inside = False
        elif inside:
            value = None
            if token in WITH_VALUE and i < len(args):
                value = args[i]
                i += 1
            ros.append((token, value))
        else:
            program.append(token)
    return program, ros


def wants_help(argv: Sequence[str]) -> bool:
    """Whether ``-h`` or ``--help`` is among the program's arguments (not the ROS ones)."""
    return any(token in HELP for token in split(argv)[0])


class Configuration(NamedTuple):
    """What a node's ROS arguments say about it: its name, namespace and parameter values."""

    name: str
    namespace: str
    values: dict[str, Any]


def configuration(argv: Sequence[str], name: str, namespace: str = '/') -> Configuration:
    """The node name and namespace (``-r __node:=``, ``-r __ns:=``) and the parameter values
    (``--params-file`` sections for the node, then ``-p``, in order, as rcl applies them: a
    later one wins, a ``-p`` over every file) of a node named ``name`` in ``namespace`` by
    default.

    Raises:
        ParameterError: a parameter file that cannot be read, naming it.
    """
    _, ros = split(argv)
    default_name = name
    for flag, value in ros:
        if flag in ('-r', '--remap') and value and ':=' in value:
            key, _, target = value.partition(':=')
            node, colon, key = key.rpartition(':')
            if colon and node != default_name:
                continue                      # '-r other_node:__ns:=...'
            if key == '__node':
                name = target
            elif key == '__ns':
                namespace = target
    files, overrides = [], {}
    for flag, value in ros:
        if flag == '--params-file' and value:
            files.append(value)
        elif flag in PARAM_FLAGS and value and ':=' in value:
            key, _, text = value.partition(':=')
            node, sep, key = key.rpartition(':')
            if sep and node.strip('/').rpartition('/')[2] not in (name, default_name):
                continue                      # '-p other_node:name:=value'
            overrides[key] = command_line_value(text)
    values: dict[str, Any] = {}
    for path in files:
        values.update(ros_parameters(path, name, namespace))
    values.update(overrides)
    return Configuration(name, namespace, values)


# -- integers in a list of floats ------------------------------------------------------------
class _Dumper(yaml.SafeDumper):
    """Writes every string quoted, so that rcl reads back a string as a string."""


_Dumper.add_representer(str, lambda dumper, text: dumper.represent_scalar(
    'tag:yaml.org,2002:str', text, style="'"))


def _mixed(value: Any) -> bool:
    """A list of numbers with both integers and floats (what rcl refuses)."""
    if not isinstance(value, list) or any(isinstance(v, bool) for v in value):
        return False
    return (any(isinstance(v, int) for v in value)
            and any(isinstance(v, float) for v in value)
            and all(isinstance(v, (int, float)) for v in value))


def _floats(value: Any) -> Any:
    """``value`` with every mixed list (also nested in mappings) as floats."""
    if isinstance(value, Mapping):
        return {key: _floats(item) for key, item in value.items()}
    if _mixed(value):
        return [float(v) for v in value]
    return value


def _has_mixed(value: Any) -> bool:
    if isinstance(value, Mapping):
        return any(_has_mixed(item) for item in value.values())
    return _mixed(value)


def _param_value(text: str) -> str:
    """A ``-p`` value with the integers of a mixed list written as floats; any other value
    unchanged."""
    try:
        value = loads(text)           # YAML 1.2 scalars: 1e-1 is a float, as rcl reads it
    except yaml.YAMLError:
        return text
    if not _mixed(value):
        return text
    return '[' + ', '.join(repr(float(v)) for v in value) + ']'


def _params_file(path: str, folder: Path) -> str:
    """The path rcl should read for ``path``: itself, or a copy with the mixed lists as
    floats. A file that cannot be read is left to rcl (which names it)."""
    try:
        data = loads(Path(path).read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return path
    if not _has_mixed(data):
        return path
    folder.mkdir(parents=True, exist_ok=True)
    handle, copy = tempfile.mkstemp(prefix=Path(path).stem + '.', suffix='.yaml', dir=folder)
    with open(handle, 'w', encoding='utf-8') as out:
        out.write(f'# {path}, with the integers of lists of floats written as floats\n')
        yaml.dump(_floats(data), out, Dumper=_Dumper, sort_keys=False)
    return copy


def normalised(argv: Sequence[str], folder: str | Path | None = None) -> list[str]:
    """``argv`` with the integers of each list of floats given in a ``-p`` value or a
    ``--params-file`` written as floats, so that rcl takes the list (it refuses a list of
    integers and floats). The copies of parameter files go to ``folder``, which the caller
    keeps until rcl has read them (the node exists) and removes (None: a file is never
    copied). Everything else is unchanged."""
    out = list(argv)
    inside = False
    base = Path(folder) if folder is not None else None
    i = 0
    while i < len(out):
        token = out[i]
        if token == ROS_ARGS:
            inside = True
        elif inside and token == END:
            inside = False
        elif inside and token in WITH_VALUE and i + 1 < len(out):
            value = out[i + 1]
            if token in PARAM_FLAGS and ':=' in value:
                key, _, text = value.partition(':=')
                out[i + 1] = f'{key}:={_param_value(text)}'
            elif token == '--params-file' and base is not None:
                out[i + 1] = _params_file(value, base)
            i += 1
        i += 1
    return out

