"""The project's documents stand alone and say what the code does.

- Every ``*.md`` document a tracked file cites exists in the repository, and no tracked file
  sends a reader to a folder outside it.
- Every ``file:name`` in docs/MODEL.md's table of equations exists (parsed with :mod:`ast`,
  nothing imported), and every equation the page restates has a row.
- docs/INTERFACES.md's topic table is the contract of ``apcs_bags.topics`` (names and types),
  and its rates, publishers and subscribers are those of the nodes of the default system
  (their pure cores built from ``ros2_ws/config/systems/ets6.yaml``, no ROS).
"""

from __future__ import annotations

import ast
import os
import re
import subprocess
from functools import cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
MODEL = REPO / 'docs' / 'MODEL.md'
INTERFACES = REPO / 'docs' / 'INTERFACES.md'
DEFAULT_SYSTEM = REPO / 'ros2_ws' / 'config' / 'systems' / 'ets6.yaml'

# ``*.md`` names that are not documents of this repository but files the tools write into
# their output folder, each with where it is written (a test below checks the name is there).
OUTPUT_NAMES = {
    'report.md': 'src/apcs_reproduce/apcs_reproduce/cli.py',       # apcs-reproduce
    'analysis.md': 'src/apcs_bags/apcs_bags/analyze.py',           # apcs-analyze --out
    'pointing.md': 'src/apcs_bags/apcs_bags/pointing.py',          # apcs-pointing --out
}
# Places outside the repository that no tracked file may mention. Written in pieces so that
# this file does not mention them itself.
FORBIDDEN = ('..' + '/shared', '/' + 'work' + '/')

CITATION = re.compile(r'(?<![\w./-])((?:\.\.?/)*(?:[\w-]+/)*[\w.-]*\w\.md)(?![\w/])')
URL_BEFORE = re.compile(r'\w+://\S*$')


@cache
def tracked() -> tuple[str, ...]:
    try:
        listing = subprocess.run(['git', 'ls-files', '-z'], cwd=REPO, capture_output=True,
                                 check=True, timeout=60).stdout
    except (OSError, subprocess.CalledProcessError) as exc:
        pytest.fail(f'git ls-files in {REPO} failed ({exc}): the documents are checked '
                    'against the tracked files')
    return tuple(sorted(name for name in listing.decode().split('\0') if name))


def tracked_text() -> list[tuple[str, str]]:
    """(path, text) of every tracked regular text file."""
    files = []
    for name in tracked():
        path = REPO / name
        if path.is_symlink() or not path.is_file():
            continue           # a link's target is tracked itself; a deleted file is not there
        data = path.read_bytes()
        if b'\0' in data:
            continue           # binary
        files.append((name, data.decode('utf-8', errors='replace')))
    return files


def citations(text: str) -> list[str]:
    """The ``*.md`` names in a text, leaving out those inside a URL."""
    found = []
    for match in CITATION.finditer(text):
        line_start = text.rfind('\n', 0, match.start()) + 1
        if URL_BEFORE.search(text[line_start:match.start()]):
            continue
        found.append(match.group(1))
    return found


def resolves(citation: str, citing: str, files: frozenset[str]) -> bool:
    """A citation names a tracked file: from the repository root, from the citing file's
    folder, or (a bare name) in docs/."""
    folder = os.path.dirname(citing)
    candidates = [citation, os.path.join(folder, citation)]
    if '/' not in citation:
        candidates.append(os.path.join('docs', citation))
    return any(os.path.normpath(c) in files for c in candidates)


def md(name: str) -> str:
    """``name`` + '.md', so that the examples below are not citations of this file."""
    return name + '.md'


def test_the_citation_pattern_finds_document_names_and_leaves_urls_out():
    text = (f'see {md("docs/MODEL")} section 1, [{md("FE")}]({md("docs/FE")}), '
            f'{md("../../docs/LOCKSTEP")} and {md("README")}; '
            f'https://example.org/guide/{md("INDEX")} is a web page')
    assert citations(text) == [md('docs/MODEL'), md('FE'), md('docs/FE'),
                               md('../../docs/LOCKSTEP'), md('README')]


def test_a_citation_resolves_from_the_root_beside_the_citing_file_or_in_docs():
    files = frozenset({md('docs/MODEL'), md('README'), md('src/pkg/NOTES')})
    assert resolves(md('docs/MODEL'), 'src/pkg/x.py', files)
    assert resolves(md('MODEL'), 'src/pkg/x.py', files)              # bare: docs/
    assert resolves(md('NOTES'), md('src/pkg/README'), files)        # beside the citing file
    assert resolves(md('../../README'), 'src/pkg/x.py', files)
    assert not resolves(md('NOTES'), 'src/other/x.py', files)
    assert not resolves(md('docs/NOTES'), 'src/pkg/x.py', files)


def test_every_cited_document_is_in_the_repository():
    files = frozenset(tracked())
    missing = []
    for name, text in tracked_text():
        for citation in citations(text):
            if os.path.basename(citation) in OUTPUT_NAMES:
                continue
            if not resolves(citation, name, files):
                missing.append(f'{name}: {citation}')
    assert not missing, 'documents cited but not in the repository:\n' + '\n'.join(missing)


def test_the_output_names_allowed_are_written_by_the_tools_named():
    for output, source in OUTPUT_NAMES.items():
        assert f"'{output}'" in (REPO / source).read_text(encoding='utf-8'), (output, source)


def test_no_tracked_file_mentions_a_folder_outside_the_repository():
    found = [f'{name}: {word}' for name, text in tracked_text() for word in FORBIDDEN
             if word in text]
    assert not found, 'mentions of places outside the repository:\n' + '\n'.join(found)


# -- docs/MODEL.md's table ---------------------------------------------------------------------

def table_rows(path: Path, heading: str) -> list[list[str]]:
    """The body rows of the first Markdown table after ``heading``, as stripped cells."""
    lines = path.read_text(encoding='utf-8').split('\n')
    try:
        start = lines.index(heading)
    except ValueError:
        pytest.fail(f'{path.name} has no heading {heading!r}')
    rows = []
    for line in lines[start + 1:]:
        if line.startswith('#'):
            break
        if line.startswith('|'):
            rows.append([cell.strip() for cell in line.strip().strip('|').split('|')])
        elif rows:
            break
    assert len(rows) > 2, f'{path.name}: no table under {heading!r}'
    assert set(''.join(rows[1])) <= set('- :'), f'{path.name}: {rows[1]} is no separator'
    return rows[2:]


def names_in(cell: str) -> list[str]:
    return re.findall(r'`([^`]+)`', cell)


@cache
def module_tree(path: str) -> ast.Module:
    return ast.parse((REPO / path).read_text(encoding='utf-8'), filename=path)


def defined(tree: ast.AST, dotted: str) -> bool:
    """A function or class ``a`` or a method ``A.b`` at the top of a module (or class)."""
    scope = tree
    for part in dotted.split('.'):
        found = [node for node in getattr(scope, 'body', ())
                 if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))
                 and node.name == part]
        if not found:
            return False
        scope = found[0]
    return True


def equation_numbers(text: str) -> set[int]:
    """Every equation number in 'Eq. 16', 'Eqs. 1-3', 'Eqs. 13, 16, 17' and '(21)'."""
    numbers: set[int] = set()
    for match in re.finditer(r'Eqs?\. ((?:\d+(?:-\d+)?)(?:, \d+(?:-\d+)?)*)', text):
        for item in match.group(1).split(', '):
            first, _, last = item.partition('-')
            numbers.update(range(int(first), int(last or first) + 1))
    numbers.update(int(n) for n in re.findall(r'^ .*\((\d{1,2})\)\s*$', text, re.MULTILINE))
    return numbers


def test_the_equation_number_reader_reads_lists_ranges_and_tags():
    text = 'Eqs. 1-3 and Eq. 16; Eqs. 13, 21-22\n    x = y       (24)\n'
    assert equation_numbers(text) == {1, 2, 3, 13, 16, 21, 22, 24}


def model_table() -> list[list[str]]:
    rows = table_rows(MODEL, '## Where each equation lives')
    assert all(len(row) == 4 for row in rows), [row for row in rows if len(row) != 4]
    return rows


def test_every_file_and_name_in_the_model_table_exists():
    problems = []
    for row in model_table():
        for cell in row[2:]:
            for name in names_in(cell):
                path, _, dotted = name.partition(':')
                if not (REPO / path).is_file():
                    problems.append(f'{name}: no file {path}')
                elif dotted and not defined(module_tree(path), dotted):
                    problems.append(f'{name}: {path} defines no {dotted}')
    assert not problems, '\n'.join(problems)


def test_every_row_names_an_implementation_and_a_test():
    for row in model_table():
        code = [n for n in names_in(row[2]) if n.startswith('src/') and '.py:' in n]
        tests = [n for n in names_in(row[3]) if n.startswith('tests/test_')]
        assert code and tests, row


def test_every_equation_the_model_page_restates_has_a_row():
    text = MODEL.read_text(encoding='utf-8')
    body = text[:text.index('## Where each equation lives')]
    in_table = set().union(*(equation_numbers(row[0]) for row in model_table()))
    assert equation_numbers(body) - in_table == set()


# -- docs/INTERFACES.md's table ----------------------------------------------------------------

NO_NODE = '—'
EVERY_NODE = 'every node'


def topic_table() -> dict[str, dict[str, str]]:
    rows = table_rows(INTERFACES, '## Topics')
    table = {}
    for row in rows:
        assert len(row) == 6, row
        topic = names_in(row[0])
        assert len(topic) == 1, row
        table[topic[0]] = dict(zip(('type', 'rate', 'publisher', 'subscribers'), row[1:5]))
    assert len(table) == len(rows), 'a topic is listed twice'
    return table


def nodes(cell: str) -> set[str]:
    if cell == NO_NODE:
        return set()
    return {name.strip().strip('`') for name in cell.split(',')}


@cache
def default_system_cores() -> dict:
    from apcs_bringup.engine import build_core
    from apcs_bringup.system import load_system
    system = load_system(DEFAULT_SYSTEM)
    return {spec.name: build_core(system, spec) for spec in system.nodes}


def test_the_topic_table_is_the_contract_of_apcs_bags_topics():
    from apcs_bags.topics import CONTRACT_TOPICS
    table = topic_table()
    assert set(table) == set(CONTRACT_TOPICS)
    for topic, row in table.items():
        assert row['type'] == f'`{CONTRACT_TOPICS[topic]}`', topic


def test_every_topic_of_the_default_system_is_in_the_table():
    table = topic_table()
    for name, core in default_system_cores().items():
        assert set(core.inputs) | set(core.outputs) <= set(table), name


def test_publishers_subscribers_types_and_rates_are_those_of_the_default_system():
    cores = default_system_cores()
    for topic, row in topic_table().items():
        if topic == '/diagnostics':        # the transport publishes every core's statuses
            assert (row['publisher'], row['subscribers'], row['rate']) == \
                (EVERY_NODE, NO_NODE, 'on events')
            assert not any(topic in core.inputs or topic in core.outputs
                           for core in cores.values())
            continue
        publishers = {name for name, core in cores.items() if topic in core.outputs}
        subscribers = {name for name, core in cores.items() if topic in core.inputs}
        assert nodes(row['publisher']) == publishers, topic
        assert nodes(row['subscribers']) == subscribers, topic
        for name in publishers | subscribers:
            declared = {**cores[name].inputs, **cores[name].outputs}[topic]
            assert row['type'] == f'`{declared}`', (topic, name)
        (publisher,) = publishers
        period_ns = cores[publisher].output_periods[topic]
        assert row['rate'] == f'{1e9 / period_ns:g} Hz', topic


def test_the_topics_outside_the_contract_are_topics_the_code_uses():
    from apcs_bags.topics import CONTRACT_TOPICS
    rows = table_rows(INTERFACES, '### A topic outside the contract')
    sources = [path.read_text(encoding='utf-8') for path in (REPO / 'src').rglob('*.py')]
    for row in rows:
        (topic,) = names_in(row[0])
        assert topic not in CONTRACT_TOPICS
        assert sum(f"'{topic}'" in text for text in sources) >= 2, \
            f'{topic}: expected a publisher and a subscriber in src/'


def test_the_topics_the_recorder_writes_itself_are_those_of_apcs_bags_topics():
    from apcs_bags.topics import TF_TOPICS
    rows = table_rows(INTERFACES, '### Written into every bag by the recorder')
    table = {names_in(row[0])[0]: names_in(row[1])[0] for row in rows}
    assert table == TF_TOPICS
