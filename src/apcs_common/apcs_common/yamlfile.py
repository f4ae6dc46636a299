"""The one YAML loader of the project, with limits, and the one reader of its YAML files
(plant, system, scenario, parameter and campaign files).

:func:`loads` parses a text as YAML with these rules (docs/SYSTEM_FILE.md, "YAML files"):

- at most :data:`MAX_ALIASES` alias dereferences (``*name``), which add at most
  :data:`MAX_NODES` nodes once expanded (a 1 KB "billion laughs" file expands to 10^9 nodes),
  and nesting at most :data:`MAX_DEPTH` deep (no RecursionError);
- a key given twice in one mapping is refused, with its line (PyYAML keeps the last);
- plain scalars are read as YAML 1.2's core schema reads them: ``true``/``false`` are the only
  booleans, ``1e-3`` is a number; a plain scalar that YAML 1.1 (PyYAML, rcl) and YAML 1.2 read
  differently is refused, with its line and what to write instead: ``yes``/``no``/``on``/``off``
  (booleans in 1.1, text in 1.2), base 60 (``1:30``, 90 in 1.1), ``1_000``, a leading zero
  (``010``, octal 8 in 1.1), ``0o17`` and ``0b101``; a dated text (``2026-12-23``) is text.

:func:`read_mapping` reads a file with :func:`loads` and refuses what is not a YAML mapping,
each as such: a missing file, a directory or another non-regular file, an empty file or one of
comments only, a binary file, text that is not UTF-8, a file larger than :data:`MAX_BYTES`, a
file whose last line has no newline (cut short), and YAML errors (one line, with the line and
column). Every error is one line of the caller's class naming the file. A
``package://<pkg>/<path>`` string names a file of an installed package
(``apcs_common.resources``).
"""

from __future__ import annotations

import re
import stat
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, ScalarNode, SequenceNode
from yaml.parser import Parser
from yaml.reader import Reader
from yaml.resolver import BaseResolver
from yaml.scanner import Scanner

from .errors import ConfigurationError
from .resources import locate

MAX_ALIASES = 1000          # alias dereferences in one document
MAX_NODES = 1_000_000       # nodes that a document's aliases add once expanded
MAX_DEPTH = 64              # nesting of sequences and mappings
MAX_BYTES = 16 * 2**20      # size of a file [bytes]


class YamlLimitError(yaml.YAMLError):
    """A YAML text that breaks one of this loader's rules (its message is one line)."""


# -- the resolver: YAML 1.2 core schema, the 1.1/1.2 ambiguities refused ----------------------
AMBIGUOUS = 'tag:apcs,2026:ambiguous'
_AMBIGUOUS = re.compile(r'''^(?:yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?
    |[-+]?[0-9][0-9]*_[0-9_]*(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9]*\.[0-9]*_[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?0[0-9]+
    |[-+]?0[oObB][0-9a-fA-F_]*
    |[-+]0x[0-9a-fA-F_]*|0x[0-9a-fA-F]*_[0-9a-fA-F_]*)$''', re.X)
_BOOL = re.compile(r'^(?:true|True|TRUE|false|False|FALSE)$')
_INT = re.compile(r'^(?:[-+]?(?:0|[1-9][0-9]*)|0x[0-9a-fA-F]+)$')
_FLOAT = re.compile(r'''^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$''', re.X)
_NULL = re.compile(r'^(?:~|null|Null|NULL|)$')


class _Resolver(BaseResolver):
    pass


_Resolver.add_implicit_resolver(AMBIGUOUS, _AMBIGUOUS, list('-+0123456789yYnNoO'))
_Resolver.add_implicit_resolver('tag:yaml.org,2002:bool', _BOOL, list('tTfF'))
_Resolver.add_implicit_resolver('tag:yaml.org,2002:int', _INT, list('-+0123456789'))
_Resolver.add_implicit_resolver('tag:yaml.org,2002:float', _FLOAT, list('-+0123456789.'))
_Resolver.add_implicit_resolver('tag:yaml.org,2002:null', _NULL, ['~', 'n', 'N', ''])
_Resolver.add_implicit_resolver('tag:yaml.org,2002:merge', re.compile(r'^(?:<<)$'), ['<'])


def _line(node) -> int:
    return node.start_mark.line + 1


class _Constructor(SafeConstructor):

    def construct_ambiguous(self, node):
        value = node.value
        if value.lower() in ('yes', 'no', 'on', 'off'):
            advice = 'write true or false for a boolean, or quote it for text'
        else:
            advice = ('write the number in decimal without "_" or ":" (or 0x... for hex), or '
                      'quote it for text')
        raise YamlLimitError(f'line {_line(node)}: {value!r} is read differently by YAML 1.1 '
                             f'and YAML 1.2; {advice}')

    def construct_mapping(self, node, deep=False):
        if isinstance(node, MappingNode):
            seen: dict[Any, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == 'tag:yaml.org,2002:merge':
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:       # an unhashable key: the base class names it
                    continue
                if first is not None:
                    raise YamlLimitError(f'line {_line(key_node)}: duplicate key {key!r} '
                                         f'(first given at line {first}); expected each key '
                                         'once in a mapping')
                seen[key] = _line(key_node)
        return super().construct_mapping(node, deep=deep)


_Constructor.add_constructor(AMBIGUOUS, _Constructor.construct_ambiguous)
# YAML 1.2 core schema: a plain dated text is text (the resolver gives it no timestamp tag)


class _Composer(Composer):
    """Counts alias dereferences and nesting depth while composing, then the expanded size."""

    def __init__(self):
        super().__init__()
        self._depth = 0
        self._aliases = 0

    def compose_document(self):
        self._aliases = 0
        node = super().compose_document()
        if self._aliases:
            _check_expanded(node)
        return node

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                event = self.peek_event()
                raise YamlLimitError(f'line {event.start_mark.line + 1}: more than '
                                     f'{MAX_ALIASES} aliases (*name) in one document; '
                                     'expected at most that many (an alias bomb?)')
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                event = self.peek_event()
                raise YamlLimitError(f'line {event.start_mark.line + 1}: nesting depth above '
                                     f'{MAX_DEPTH}; expected at most {MAX_DEPTH} levels')
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _check_expanded(root) -> None:
    """Refuse a document whose aliases, once expanded, add more than MAX_NODES nodes to the
    ones written (an alias bomb: a few aliases, each of the one before, multiply). A large
    file without aliases (an FE mass matrix) is bounded by MAX_BYTES alone."""
    if root is None:
        return
    sizes: dict[int, int] = {}
    open_: set[int] = set()             # nodes whose children are being sized
    stack = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        if id(node) in sizes:
            continue
        if isinstance(node, ScalarNode):
            sizes[id(node)] = 1
            continue
        children = (node.value if isinstance(node, SequenceNode)
                    else [item for pair in node.value for item in pair])
        if not children_done:
            if id(node) in open_:
                raise YamlLimitError(f'line {node.start_mark.line + 1}: an alias refers to '
                                     'a node that contains it (a recursive structure); '
                                     'expected none')
            open_.add(id(node))
            stack.append((node, True))
            stack.extend((child, False) for child in children if id(child) not in sizes)
            continue
        open_.discard(id(node))
        total = 1 + sum(sizes.get(id(child), 0) for child in children)
        # the expanded size of the whole is at least total + the nodes not yet sized: the
        # aliases add at least total - len(sizes) nodes
        if total - len(sizes) > MAX_NODES:
            raise YamlLimitError(f'line {node.start_mark.line + 1}: its aliases expand to '
                                 f'more than {MAX_NODES} nodes; expected fewer (an alias '
                                 'bomb?)')
        sizes[id(node)] = total


class PythonLoader(Reader, Scanner, Parser, _Composer, _Constructor, _Resolver):
    """The project's YAML loader over PyYAML's pure-Python parser."""

    def __init__(self, stream):
        Reader.__init__(self, stream)
        Scanner.__init__(self)
        Parser.__init__(self)
        _Composer.__init__(self)
        _Constructor.__init__(self)
        _Resolver.__init__(self)


try:
    from yaml._yaml import CParser
except ImportError:             # PyYAML built without libyaml: the same rules, slower
    Loader = PythonLoader
else:
    class Loader(_Composer, _Constructor, _Resolver, CParser):
        """The project's YAML loader: libyaml's events (about 10 times faster than PyYAML's
        parser), composed and constructed with the rules above."""

        def __init__(self, stream):
            CParser.__init__(self, stream)
            _Composer.__init__(self)
            _Constructor.__init__(self)
            _Resolver.__init__(self)


def loads(text: str, loader: type = None) -> Any:
    """The one document of a YAML text (None if it holds none), with the rules above;
    ``loader``: :class:`Loader` (libyaml's parser when PyYAML has it) or :class:`PythonLoader`.

    Raises:
        yaml.YAMLError: not YAML, or a rule broken (:class:`YamlLimitError`); :func:`describe`
            gives it as one line.
    """
    loader = (loader or Loader)(text)
    try:
        return loader.get_single_data()
    except RecursionError:      # the depth limit keeps PyYAML's recursion well below this
        raise YamlLimitError(f'nesting deeper than {MAX_DEPTH} levels') from None
    finally:
        loader.dispose()


def describe(exc: yaml.YAMLError) -> str:
    """A YAML error as one line: where it is, and what is wrong."""
    if isinstance(exc, YamlLimitError):
        return str(exc)
    mark = getattr(exc, 'problem_mark', None) or getattr(exc, 'context_mark', None)
    problem = getattr(exc, 'problem', None) or str(exc)
    context = getattr(exc, 'context', None)
    where = f'line {mark.line + 1}, column {mark.column + 1}: ' if mark is not None else ''
    text = f'{where}{problem}' + (f' ({context})' if context else '')
    return ' '.join(text.split())


def read_mapping(path: str | Path, what: str = 'file',
                 error: type[Exception] = ConfigurationError,
                 written_by_program: bool = False) -> dict[str, Any]:
    """The top-level mapping of a YAML file; ``what`` names the file's kind in messages.

    ``written_by_program``: a file a program writes (a bag's metadata.yaml: rosbag2 writes it
    with yaml-cpp, which ends it without a newline), whose completeness its reader checks
    otherwise; the final-newline rule of hand-written files does not apply."""
    return _read(path, what, error, mapping=True, final_newline=not written_by_program)


def read_document(path: str | Path, what: str = 'file',
                  error: type[Exception] = ConfigurationError) -> Any:
    """The document of a YAML file, whatever it is (a mapping, a list...), with every check
    of :func:`read_mapping` but the last."""
    return _read(path, what, error, mapping=False)


def _read(path, what, error, mapping: bool, final_newline: bool = True) -> Any:
    try:
        path = locate(path)
    except ConfigurationError as exc:
        raise error(f'{path}: no such {what}: {exc}') from None
    text = read_text(path, what, error)
    if not text.strip() or all(not line.strip() or line.lstrip().startswith('#')
                               for line in text.splitlines()):
        kind = 'empty' if not text.strip() else 'only comments'
        raise error(f'{path}: the {what} is {kind}; expected a YAML mapping')
    if final_newline and not text.endswith(('\n', '\r')):
        raise error(f'{path}: the {what} ends in the middle of a line (no final newline): '
                    'cut short? Expected a complete file, every line ending with a newline')
    try:
        data = loads(text)
    except yaml.YAMLError as exc:
        raise error(f'{path}: not valid YAML: {describe(exc)}') from None
    if mapping and not isinstance(data, dict):
        raise error(f'{path}: expected a mapping at the top level, got '
                    f'{_kind(data)}')
    return data


def read_text(path: Path, what: str = 'file',
              error: type[Exception] = ConfigurationError) -> str:
    """The text of a file, with the errors of :func:`read_mapping` (missing, not a regular
    file, too large, binary, not UTF-8)."""
    try:
        info = path.stat()
    except FileNotFoundError:
        raise error(f'{path}: no such {what}') from None
    except OSError as exc:
        raise error(f'{path}: cannot read the {what}: {exc.strerror or exc}') from None
    if stat.S_ISDIR(info.st_mode):
        raise error(f'{path}: is a directory, expected a {what}')
    if not stat.S_ISREG(info.st_mode):
        raise error(f'{path}: is not a regular file (a device, pipe or socket), expected a '
                    f'{what}')
    if info.st_size > MAX_BYTES:
        raise error(f'{path}: the {what} is {info.st_size} bytes; expected at most '
                    f'{MAX_BYTES} bytes')
    try:
        with open(path, 'rb') as stream:
            data = stream.read(MAX_BYTES + 1)
    except OSError as exc:
        raise error(f'{path}: cannot read the {what}: {exc.strerror or exc}') from None
    try:
        text = data.decode('utf-8')
    except UnicodeDecodeError as exc:
        raise error(f'{path}: not UTF-8 text ({exc.reason} at byte {exc.start}; a binary '
                    f'file?), expected a YAML {what}') from None
    if '\x00' in text:
        raise error(f'{path}: is a binary file (it holds NUL bytes), expected a YAML {what}')
    return text


def _kind(value: Any) -> str:
    names = {list: 'a list', str: 'text', int: 'a number', float: 'a number',
             bool: 'a boolean', type(None): 'nothing (null)'}
    return names.get(type(value), type(value).__name__)
