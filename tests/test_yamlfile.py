"""The project's YAML loader (apcs_common.yamlfile): its limits, duplicate keys, the YAML
1.1/1.2 number rules, the file checks, and the project's own files read as PyYAML's
safe_load reads them (a second reader as reference). Every rule is checked on both parsers
(libyaml's and PyYAML's pure-Python one)."""
from __future__ import annotations

import math
import os
import re
import time
from pathlib import Path

import pytest
import yaml
from apcs_common import yamlfile
from apcs_common.errors import ConfigurationError, ParameterError
from apcs_common.numbers import describe_not_number, is_number, not_a_number, number
from apcs_common.yamlfile import YamlLimitError, loads, read_document, read_mapping

ROOT = Path(__file__).resolve().parents[1]
LOADERS = [yamlfile.PythonLoader] + ([yamlfile.Loader]
                                     if yamlfile.Loader is not yamlfile.PythonLoader else [])


@pytest.fixture(params=LOADERS, ids=lambda loader: loader.__name__)
def load(request):
    return lambda text: loads(text, request.param)


def project_yaml_files() -> list[Path]:
    found = set((ROOT / 'ros2_ws' / 'config').rglob('*.yaml'))
    found |= set((ROOT / 'src').glob('*/config/*.yaml'))
    return sorted(found)


def bomb(levels: int) -> str:
    """A billion laughs: 9 ** levels leaves from about 60 bytes per level."""
    lines = ['a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]']
    for i in range(1, levels + 1):
        lines.append(f'a{i}: &a{i} [' + ', '.join([f'*a{i - 1}'] * 9) + ']')
    return '\n'.join(lines) + '\n'


# -- the project's files ---------------------------------------------------------------------
@pytest.mark.parametrize('path', project_yaml_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_project_file_reads_as_pyyaml_safe_load_reads_it(path, load):
    text = path.read_text(encoding='utf-8')
    assert load(text) == yaml.safe_load(text)
    assert read_document(path) == yaml.safe_load(text)


def test_the_project_has_yaml_files_to_compare():
    names = {p.name for p in project_yaml_files()}
    assert {'ets6.yaml', 'ets6_disturbance.yaml', 'acs.yaml', 'ets6_quick.yaml'} <= names


# -- aliases and nesting -----------------------------------------------------------------------
def test_a_one_kilobyte_alias_bomb_is_refused_naming_aliases(load):
    text = bomb(9)                               # 9**10 = 3.5e9 nodes once expanded
    assert len(text) < 1024
    with pytest.raises(YamlLimitError, match='aliases expand to more than'):
        load(text)


def test_aliases_that_expand_to_few_nodes_are_kept(load):
    data = load('base: &b {x: 1, y: [1, 2]}\ncopy: *b\nmerged: {<<: *b, x: 2}\n')
    assert data == {'base': {'x': 1, 'y': [1, 2]}, 'copy': {'x': 1, 'y': [1, 2]},
                    'merged': {'x': 2, 'y': [1, 2]}}


def test_a_bomb_just_under_the_node_bound_loads_and_one_level_more_is_refused(load):
    assert len(load(bomb(4))) == 5               # 9**5 = 59049 leaves
    expanded = 9 ** 7 + sum(9 ** k for k in range(7))  # nodes under the last alias at 6
    assert expanded > yamlfile.MAX_NODES
    with pytest.raises(YamlLimitError, match=str(yamlfile.MAX_NODES)):
        load(bomb(6))


def test_the_node_bound_counts_the_nodes_aliases_add_not_the_nodes_written(load, monkeypatch):
    monkeypatch.setattr(yamlfile, 'MAX_NODES', 1000)
    rows = ', '.join(['[' + ', '.join(['1.0'] * 50) + ']'] * 50)   # 2551 nodes, written
    assert len(load(f'm: [{rows}]\nn: &n [1, 2]\no: *n\n')['m']) == 50
    with pytest.raises(YamlLimitError, match='more than 1000 nodes'):
        load(f'm: &m [{rows}]\no: *m\n')             # the alias adds 2551


def test_more_aliases_than_the_bound_are_refused(load):
    text = 'a: &x 1\nb: [' + ', '.join(['*x'] * (yamlfile.MAX_ALIASES + 1)) + ']\n'
    with pytest.raises(YamlLimitError, match=f'more than {yamlfile.MAX_ALIASES} aliases'):
        load(text)
    ok = 'a: &x 1\nb: [' + ', '.join(['*x'] * yamlfile.MAX_ALIASES) + ']\n'
    assert len(load(ok)['b']) == yamlfile.MAX_ALIASES


def test_a_recursive_alias_is_refused(load):
    with pytest.raises(YamlLimitError, match='recursive'):
        load('a: &r [1, *r]\n')


@pytest.mark.parametrize('opening, closing', [('[', ']'), ('{a: ', '}')])
def test_deep_nesting_is_refused_with_the_depth_not_a_recursion_error(load, opening, closing):
    depth = yamlfile.MAX_DEPTH
    value = opening * (depth - 1) + '1' + closing * (depth - 1)
    assert load(value) is not None               # depth - 1 collections and a scalar
    too_deep = opening * 5000 + '1' + closing * 5000
    with pytest.raises(yaml.YAMLError, match='nesting|depth'):
        load(too_deep)


def test_deep_block_nesting_is_refused(load):
    text = ''.join(f'{"  " * i}k{i}:\n' for i in range(200)) + '  ' * 200 + 'v\n'
    with pytest.raises(YamlLimitError, match=f'nesting depth above {yamlfile.MAX_DEPTH}'):
        load(text)


# -- duplicate keys ----------------------------------------------------------------------------
def test_a_duplicate_key_is_refused_with_its_line_and_the_first(load):
    with pytest.raises(YamlLimitError, match=r"line 3: duplicate key 'mass' \(first given at "
                                             r'line 1\)'):
        load('mass: 1\nname: x\nmass: 2\n')


def test_a_duplicate_key_in_a_nested_flow_mapping_is_refused(load):
    with pytest.raises(YamlLimitError, match="duplicate key 'a'"):
        load('top:\n  inner: {a: 1, b: 2, a: 3}\n')


def test_a_merged_key_overridden_by_an_explicit_one_is_not_a_duplicate(load):
    assert load('base: &b {a: 1}\nx: {<<: *b, a: 2}\n')['x'] == {'a': 2}


# -- scalars: YAML 1.2 core schema, the 1.1/1.2 ambiguities refused ----------------------------
@pytest.mark.parametrize('text, value', [
    ('1', 1), ('-1', -1), ('+7', 7), ('0', 0), ('0x1F', 31), ('1.5', 1.5), ('-2.5e-3', -2.5e-3),
    ('1e-3', 1e-3), ('1E3', 1000.0), ('.5', 0.5), ('5.', 5.0), ('.inf', math.inf),
    ('-.inf', -math.inf), ('true', True), ('False', False), ('null', None), ('~', None),
    ('', None), ('2026-12-23', '2026-12-23'), ('y', 'y'), ('n', 'n'), ('"1:30"', '1:30'),
    ("'yes'", 'yes'), ('1.0.0', '1.0.0'), ('N m', 'N m'),
])
def test_plain_scalars_are_read_as_yaml_1_2_core_schema_reads_them(load, text, value):
    assert load(f'x: {text}\n') == {'x': value}


def test_nan_is_read_as_nan(load):
    assert math.isnan(load('x: .nan\n')['x'])


@pytest.mark.parametrize('text', ['1:30', '-1:30', '190:20:30', '1:30.5', '1_000', '1_0.5',
                                  '010', '-07', '0o17', '0O17', '0b101', '-0x1', 'yes', 'No',
                                  'ON', 'off', 'Off'])
def test_a_scalar_yaml_1_1_and_1_2_read_differently_is_refused_with_its_line(load, text):
    with pytest.raises(YamlLimitError, match=rf"line 2: '{text}' is read differently by "
                                             'YAML 1.1 and YAML 1.2'):
        load(f'name: x\nvalue: {text}\n')


def test_pyyaml_alone_reads_those_scalars_as_numbers_and_booleans():
    """The reason for the refusals: what PyYAML (YAML 1.1) would have given."""
    assert yaml.safe_load('a: 1:30\nb: 1_000\nc: 010\nd: yes\n') == {
        'a': 90, 'b': 1000, 'c': 8, 'd': True}


# -- numbers that must be numbers ------------------------------------------------------------
@pytest.mark.parametrize('value', [1, 1.5, -0.0, 10**30])
def test_ints_and_floats_are_numbers(value):
    assert is_number(value) and number(value, 'k') == float(value)


@pytest.mark.parametrize('value, kind', [('2000', 'text'), (True, 'a boolean'),
                                         (None, 'empty'), ([1.0], 'a list'),
                                         ({'a': 1}, 'a mapping')])
def test_text_booleans_and_containers_are_not_numbers(value, kind):
    assert not is_number(value)
    with pytest.raises(ParameterError, match=rf'f: mass: .* is {kind}.*expected a number '
                                             r'\[kg\]'):
        number(value, 'mass', 'f', unit='kg')


def test_number_refuses_non_finite_and_out_of_range_values():
    with pytest.raises(ParameterError, match='got nan; expected a finite number'):
        number(math.nan, 'k')
    with pytest.raises(ParameterError, match='expected > 0'):
        number(0.0, 'k', positive=True)
    with pytest.raises(ParameterError, match='expected >= 1'):
        number(0.5, 'k', minimum=1.0)
    assert number(math.inf, 'k', finite=False) == math.inf


def test_not_a_number_finds_the_first_non_number_of_nested_lists():
    assert not_a_number([[1, 2.0], [3, 4]]) is None
    assert not_a_number([]) is None
    assert describe_not_number(not_a_number([[1, 2], [3, '4']])) == "'4' is text"
    assert describe_not_number(not_a_number([1, None])) == 'None is empty (null)'
    assert describe_not_number(not_a_number([True, 1])) == 'True is a boolean'


# -- files -------------------------------------------------------------------------------------
def test_a_valid_file_is_read(tmp_path):
    path = tmp_path / 'f.yaml'
    path.write_text('a: 1\n')
    assert read_mapping(path) == {'a': 1}


@pytest.mark.parametrize('content, message', [
    (b'', 'is empty'), (b'\n \n', 'is empty'), (b'# a\n  # b\n', 'only comments'),
    (b'a: 1\nb: 2', 'ends in the middle of a line'), (b'a: \x00\n', 'binary file'),
    (b'\xff\xfe', 'not UTF-8'), ('a: caf\xe9\n'.encode('latin-1'), 'not UTF-8'),
    (b'- 1\n', 'got a list'), (b'text\n', 'got text'), (b'a: [1\n', 'not valid YAML: line'),
])
def test_bad_files_are_refused_as_such_naming_the_file(tmp_path, content, message):
    path = tmp_path / 'f.yaml'
    path.write_bytes(content)
    with pytest.raises(ParameterError) as caught:
        read_mapping(path, 'plant file', ParameterError)
    text = str(caught.value)
    assert message in text and str(path) in text and '\n' not in text


def test_a_directory_a_missing_file_and_a_fifo_are_refused(tmp_path):
    with pytest.raises(ConfigurationError, match='is a directory'):
        read_mapping(tmp_path)
    with pytest.raises(ConfigurationError, match='no such file'):
        read_mapping(tmp_path / 'none.yaml')
    fifo = tmp_path / 'fifo.yaml'
    os.mkfifo(fifo)
    started = time.monotonic()
    with pytest.raises(ConfigurationError, match='not a regular file'):
        read_mapping(fifo)                          # never opened: no writer, no hang
    assert time.monotonic() - started < 5


def test_a_file_larger_than_the_bound_is_refused_without_reading_it(tmp_path):
    path = tmp_path / 'big.yaml'
    with open(path, 'wb') as out:
        out.truncate(yamlfile.MAX_BYTES + 1)
    with pytest.raises(ConfigurationError, match=f'expected at most {yamlfile.MAX_BYTES} bytes'):
        read_mapping(path)


def test_a_yaml_error_is_one_line_with_line_and_column(tmp_path):
    path = tmp_path / 'f.yaml'
    path.write_text('a: 1\nb: [1, 2\nc: 3\n')
    with pytest.raises(ConfigurationError) as caught:
        read_mapping(path)
    assert '\n' not in str(caught.value) and 'line ' in str(caught.value)


def test_no_module_of_the_project_reads_yaml_but_through_the_loader():
    """One home: every YAML text the project reads goes through apcs_common.yamlfile (its
    limits and rules); PyYAML's own loaders are for nothing but dumping."""
    pattern = re.compile(r'yaml\.(?:safe_load|load|load_all|safe_load_all|full_load|unsafe_load)'
                         r'\(|yaml\.(?:C?SafeLoader|C?FullLoader|C?Loader|C?UnsafeLoader)\b')
    offenders = [f'{path.relative_to(ROOT)}:{number}'
                 for path in sorted((ROOT / 'src').rglob('*.py'))
                 if path.name != 'yamlfile.py'
                 for number, line in enumerate(path.read_text(encoding='utf-8').splitlines(), 1)
                 if pattern.search(line)]
    assert offenders == []
