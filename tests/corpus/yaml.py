"""Generic YAML faults, generated: every mutation of :data:`MUTATIONS` applied to one file of
each kind the project reads (a plant, a scenario, a ROS parameter file, a system file, a
campaign file), each case through the cheapest entry point that reads that file:

- plant: ``apcs-linear PLANT --list``;
- scenario and params: ``apcs-launch SYSTEM --check``, SYSTEM a copy of the ets6 system whose
  scenario node (scenario) or acs node (params) names the damaged file;
- system: ``apcs-launch SYSTEM --check`` on the damaged copy itself;
- campaign: ``apcs-campaign CAMPAIGN --check``.

A mutation takes the valid file's text and the case's folder and writes the damaged file (or
a directory, a missing path...), so that each case tests exactly one fault; it names what the
error line must contain (the file's name is in every error of ``apcs_common.yamlfile``).
The rules these cases hold the readers to: docs/SYSTEM_FILE.md, "YAML files".
"""
from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from badinput import case


ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'ros2_ws' / 'config'
BAD = 'bad.yaml'


# -- the valid files and how a damaged one is used ----------------------------------------------
def _absolute_system_text() -> str:
    """The ets6 system file's text with its relative paths made absolute."""
    text = (CONFIG / 'systems' / 'ets6.yaml').read_text()
    return text.replace('../scenarios/', f'{CONFIG / "scenarios"}/')


def _system_with(line_of: str, replace: str) -> Callable[[Path, Path], list[str]]:
    """run(folder, bad): a copy of the ets6 system whose ``line_of`` line names ``bad``."""
    def run(folder: Path, bad: Path) -> list[str]:
        text = _absolute_system_text()
        lines = text.splitlines(keepends=True)
        index = next(i for i, line in enumerate(lines) if line.strip().startswith(line_of))
        indent = lines[index][:len(lines[index]) - len(lines[index].lstrip())]
        lines[index] = f'{indent}{replace}: {bad}\n'
        system = folder / 'system.yaml'
        system.write_text(''.join(lines))
        return ['apcs-launch', str(system), '--check']
    return run


@dataclass(frozen=True)
class Kind:
    name: str
    base: Path                                         # the valid file damaged
    run: Callable[[Path, Path], list[str]]             # (folder, bad file) -> [entry, *argv]
    number_line: str                                   # a line 'key: <number>' to damage
    top_key: str                                       # a top-level key (to give twice)


def _linear(folder: Path, bad: Path) -> list[str]:
    return ['apcs-linear', str(bad), '--list']


def _system(folder: Path, bad: Path) -> list[str]:
    return ['apcs-launch', str(bad), '--check']


def _campaign(folder: Path, bad: Path) -> list[str]:
    return ['apcs-campaign', str(bad), '--check']


KINDS = (
    Kind('plant', CONFIG / 'plants' / 'apparatus1.yaml', _linear, '    value: 10.0', 'body'),
    Kind('scenario', CONFIG / 'scenarios' / 'ets6_disturbance.yaml',
         _system_with('scenario_file:', 'scenario_file'), 'period: 0.01', 'period'),
    Kind('params', ROOT / 'src' / 'apcs_acs' / 'config' / 'acs.yaml',
         _system_with('params_file: package://apcs_acs/', 'params_file'),
         '    max_hold: 5.0', '/**'),
    Kind('system', CONFIG / 'systems' / 'ets6.yaml', _system, 'on_node_exit: stop',
         'namespace'),
    Kind('campaign', CONFIG / 'campaigns' / 'ets6_quick.yaml', _campaign, 'duration: 20.0',
         'duration'),
)


def _base_text(kind: Kind) -> str:
    if kind.name == 'system':
        return _absolute_system_text()
    text = kind.base.read_text()
    if kind.name == 'campaign':
        text = text.replace('system: ../systems/ets6.yaml',
                            f'system: {CONFIG / "systems" / "ets6.yaml"}')
    return text


# -- mutations of a text ------------------------------------------------------------------------
def _number_line(kind: Kind, text: str, value: str) -> str:
    """The text with the number of ``kind.number_line`` replaced by ``value`` (verbatim)."""
    key, _, number = kind.number_line.partition(': ')
    pattern = re.compile(rf'^{re.escape(key)}: {re.escape(number)}(?=\s|$)', re.M)
    assert pattern.search(text), (kind.name, kind.number_line)
    return pattern.sub(lambda m: f'{key}: {value}', text, count=1)


def _in_text_field(text: str, value: str) -> str:
    """The text with the value of its first ``description:`` (a text field) replaced."""
    pattern = re.compile(r'^(\s*)description:.*(\n\1  \S.*)*', re.M)
    if pattern.search(text):
        return pattern.sub(lambda m: f'{m.group(1)}description: {value}', text, count=1)
    return text + f'description: {value}\n'    # a params file has none: a new top-level key


BOMB = ('[&a [lol, lol, lol, lol, lol, lol, lol, lol, lol], '
        + ', '.join(f'&{b} [' + ', '.join([f'*{a}'] * 9) + ']'
                    for a, b in zip('abcdefgh', 'bcdefghi')) + ']')
DEEP = '[' * 200 + ']' * 200


@dataclass(frozen=True)
class Mutation:
    id: str
    write: Callable[[Kind, str, Path], Path]      # (kind, valid text, bad path) -> path given
    names: Callable[[Kind], tuple[str, ...]]


def _text(change: Callable[[Kind, str], str]) -> Callable[[Kind, str, Path], Path]:
    def write(kind: Kind, text: str, bad: Path) -> Path:
        bad.write_text(change(kind, text))
        return bad
    return write


def _bytes(change: Callable[[Kind, str], bytes]) -> Callable[[Kind, str, Path], Path]:
    def write(kind: Kind, text: str, bad: Path) -> Path:
        bad.write_bytes(change(kind, text))
        return bad
    return write


def _names(*names: str) -> Callable[[Kind], tuple[str, ...]]:
    return lambda kind: (BAD, *names)


def _number(value: str, *names: str) -> Mutation:
    return Mutation(f'number-{_slug(value)}', _text(lambda k, t: _number_line(k, t, value)),
                    lambda kind: (BAD, *names))


def _slug(value: str) -> str:
    return re.sub(r'[^A-Za-z0-9]+', '-', value).strip('-') or 'blank'


def _truncated(fraction: float) -> Mutation:
    def change(kind: Kind, text: str) -> bytes:
        data = text.encode()
        cut = int(len(data) * fraction)
        while data[cut - 1:cut] == b'\n':       # cut inside a line (a copy cut short)
            cut += 1
        return data[:cut]
    return Mutation(f'truncated-{round(fraction * 100)}', _bytes(change), _names())


def _directory(kind: Kind, text: str, bad: Path) -> Path:
    bad.mkdir()
    return bad


def _missing(kind: Kind, text: str, bad: Path) -> Path:
    return bad


def _fifo(kind: Kind, text: str, bad: Path) -> Path:
    os.mkfifo(bad)
    return bad


def _huge(kind: Kind, text: str, bad: Path) -> Path:
    with open(bad, 'wb') as out:         # sparse: 17 MiB of nothing, refused by its size
        out.write(text.encode())
        out.truncate(17 * 2**20)
    return bad


def _duplicate_top(kind: Kind, text: str) -> str:
    pattern = re.compile(rf'^{re.escape(kind.top_key)}:.*\n(?:[ \t-].*\n)*', re.M)
    match = pattern.search(text)
    assert match, (kind.name, kind.top_key)
    return text[:match.end()] + match.group(0) + text[match.end():]


def _duplicate_nested(kind: Kind, text: str) -> str:
    key, _, _ = kind.number_line.partition(': ')
    pattern = re.compile(rf'^{re.escape(key)}: .*\n', re.M)
    match = pattern.search(text)
    return text[:match.end()] + match.group(0) + text[match.end():]


MUTATIONS = (
    Mutation('alias-bomb-in-a-text-field', _text(lambda k, t: _in_text_field(t, BOMB)),
             _names('aliases')),
    Mutation('alias-recursive', _text(lambda k, t: _in_text_field(t, '&r [a, *r]')),
             _names('recursive')),
    Mutation('too-many-aliases', _text(lambda k, t: _in_text_field(
        t, '[&x a, ' + ', '.join(['*x'] * 1001) + ']')), _names('aliases')),
    Mutation('deep-nesting', _text(lambda k, t: _in_text_field(t, DEEP)),
             _names('nesting depth')),
    Mutation('duplicate-top-level-key', _text(_duplicate_top),
             lambda kind: (BAD, 'duplicate key', repr(kind.top_key))),
    Mutation('duplicate-nested-key', _text(_duplicate_nested),
             lambda kind: (BAD, 'duplicate key',
                           repr(kind.number_line.partition(': ')[0].strip()))),
    _number('1:30', "'1:30'", 'YAML 1.1'),
    _number('2:00:00', "'2:00:00'", 'YAML 1.1'),
    _number('1_000', "'1_000'", 'YAML 1.1'),
    _number('010', "'010'", 'YAML 1.1'),
    _number('0o17', "'0o17'", 'YAML 1.1'),
    _number('0b101', "'0b101'", 'YAML 1.1'),
    _number('yes', "'yes'", 'YAML 1.1'),
    _number('off', "'off'", 'YAML 1.1'),
    Mutation('empty', _bytes(lambda k, t: b''), _names('empty')),
    Mutation('only-blank-lines', _bytes(lambda k, t: b'\n\n  \n'), _names('empty')),
    Mutation('only-a-comment', _bytes(lambda k, t: b'# nothing here\n'),
             _names('only comments')),
    Mutation('binary-bytes', _bytes(lambda k, t: bytes(range(256)) * 4), _names('UTF-8')),
    Mutation('nul-byte-in-a-comment', _bytes(lambda k, t: b'# \x00\n' + t.encode()),
             _names('binary')),
    Mutation('not-utf-8', _bytes(lambda k, t: '# caf\xe9\n'.encode('latin-1') + t.encode()),
             _names('UTF-8')),
    _truncated(0.25),
    _truncated(0.5),
    _truncated(0.75),
    _truncated(0.99),
    Mutation('top-level-list', _text(lambda k, t: '- ' + t.replace('\n', '\n  ')
                                     .rstrip(' ')), _names('mapping', 'list')),
    Mutation('top-level-text', _bytes(lambda k, t: b'just some text\n'),
             _names('mapping', 'text')),
    Mutation('top-level-number', _bytes(lambda k, t: b'42\n'),
             _names('mapping', 'number')),
    Mutation('only-a-document-marker', _bytes(lambda k, t: b'---\n'),
             _names('mapping', 'nothing')),
    Mutation('top-level-null', _bytes(lambda k, t: b'~\n'), _names('mapping', 'nothing')),
    Mutation('a-python-object-tag', _text(lambda k, t: _in_text_field(
        t, '!!python/object/apply:os.system ["echo owned"]')), _names('python/object')),
    Mutation('unclosed-flow-list', _text(lambda k, t: t + 'extra: [1, 2\n'),
             _names('not valid YAML', 'line')),
    Mutation('tab-indentation', _text(lambda k, t: t + 'extra:\n\tkey: 1\n'),
             _names('not valid YAML', 'line')),
    Mutation('unclosed-quote', _text(lambda k, t: t + 'extra: "open\n'),
             _names('not valid YAML', 'line')),
    Mutation('undefined-alias', _text(lambda k, t: _in_text_field(t, '*nowhere')),
             _names('not valid YAML', 'nowhere')),
    Mutation('a-second-document', _text(lambda k, t: t + '---\nname: two\n'),
             _names('not valid YAML', 'single document')),
    Mutation('a-directory', _directory, _names('directory')),
    Mutation('missing', _missing, _names()),     # 'no such file' or 'does not exist'
    Mutation('a-fifo', _fifo, _names('not a regular file')),
    Mutation('larger-than-16-MiB', _huge, _names('bytes')),
)


def _build(kind: Kind, mutation: Mutation) -> Callable[[Path], list[str]]:
    def build(folder: Path) -> list[str]:
        given = mutation.write(kind, _base_text(kind), folder / BAD)
        return kind.run(folder, given)[1:]
    return build


def _entry(kind: Kind) -> str:
    return kind.run.__name__ == '_linear' and 'apcs-linear' or (
        'apcs-campaign' if kind.name == 'campaign' else 'apcs-launch')


CASES = [case(f'yaml/{kind.name}-{mutation.id}', _entry(kind), _build(kind, mutation),
              *mutation.names(kind))
         for kind in KINDS for mutation in MUTATIONS]
