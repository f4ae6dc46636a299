"""docs/SYSTEM_FILE.md against the reader of system files (apcs_bringup.system): its key tables
list exactly the keys the reader accepts, its installed-systems table the systems installed, and
its example loads with the meaning the page gives it."""

import re
from pathlib import Path

import pytest

from apcs_bringup.system import CONTAINER_KEYS, NODE_KEYS, SYSTEM_KEYS, load_system
from apcs_common.errors import ConfigurationError
from apcs_common.resources import share_directory

REPO = Path(__file__).resolve().parents[1]
PAGE = (REPO / 'docs' / 'SYSTEM_FILE.md').read_text(encoding='utf-8')


def _section(title: str) -> str:
    start = PAGE.index(f'## {title}\n')
    end = PAGE.find('\n## ', start + 1)
    return PAGE[start:end if end > 0 else None]


def _first_column(section: str) -> list[str]:
    return re.findall(r'^\| `([a-z_0-9]+)` \|', section, flags=re.MULTILINE)


def test_the_key_tables_are_the_readers_keys():
    assert sorted(_first_column(_section('Top-level keys'))) == sorted(SYSTEM_KEYS)
    assert sorted(_first_column(_section('Node keys'))) == sorted(NODE_KEYS)
    assert 'containers' in SYSTEM_KEYS and set(CONTAINER_KEYS) == {'name', 'nodes'}


def test_the_installed_systems_table_is_what_is_installed():
    intro = PAGE[:PAGE.index('## An example')]
    installed = share_directory('apcs_bringup') / 'config' / 'systems'
    assert sorted(_first_column(intro)) == sorted(p.stem for p in installed.glob('*.yaml'))


def test_the_example_means_what_the_page_says(tmp_path):
    example, = re.findall(r'## An example\n\n```yaml\n(.*?)```', PAGE, flags=re.DOTALL)
    (tmp_path / 'systems').mkdir()
    (tmp_path / 'nodes').mkdir()
    node = tmp_path / 'nodes' / 'my_acs.py'
    node.write_text('#!/bin/sh\n', encoding='utf-8')
    node.chmod(0o755)
    path = tmp_path / 'systems' / 'example.yaml'
    path.write_text(example, encoding='utf-8')
    system = load_system(path)
    dynamics, adcs, mine = system.nodes
    assert (dynamics.package, dynamics.executable) == ('apcs_dynamics', 'apcs-dynamics')
    plant = Path(dynamics.parameters['plant_file'])
    assert plant == (share_directory('apcs_dynamics') / 'config/plants/ets6.yaml').resolve()
    assert adcs.params_files == ((share_directory('apcs_adcs') / 'config/adcs.yaml').resolve(),)
    assert (mine.package, mine.executable) == ('', str(node))   # relative to the system file
    assert system.containers == {'loop': ('dynamics', 'adcs')}
    args = adcs.ros_args(system.namespace)
    assert args[:7] == ['--ros-args', '-r', '__ns:=/apcs', '-r', '__node:=adcs', '-p',
                        'use_sim_time:=true']


@pytest.mark.parametrize('body, named', [
    ('nodes: [{name: a, executable: x, colour: red}]', 'colour'),
    ('nodes: [{name: a, executable: ./missing.py}]', 'missing.py'),
    ('nodes: [{name: a, package: apcs_acs, executable: ./x.py}]', 'package'),
    ('nodes: [{name: a, executable: x, params_file: package://apcs_acs/none.yaml}]', 'none.yaml'),
    ('nodes: [{name: a, executable: x}]\ncontainers: {loop: [a]}', 'containers'),
    ('domain_id: true\nnodes: [{name: a, executable: x}]', 'domain_id: got True'),
    ('nodes: [{name: a, executable: x, parameters: [1, 2]}]', 'parameters: got [1, 2]'),
    ('nodes: [{name: a, executable: x, parameters: {step: null}}]', 'step: null'),
    ('nodes: [{name: a, executable: x, params_file: 5}]', 'params_file: got 5'),
    ('nodes: [{name: a, executable: x, args: 5}]', 'args: got 5'),
    ('nodes: [{name: a, executable: x, component: apcs_acs}]', "component: got 'apcs_acs'"),
    ('nodes: [{name: a, executable: x}, {name: b, executable: x}]\n'
     'containers: [{name: c, nodes: [a]}, {name: d, nodes: [a, b]}]', 'two containers'),
])
def test_the_errors_the_page_lists_are_refused_naming_the_value(tmp_path, body, named):
    # more: tests/corpus/system.py (each through apcs-launch --check)
    (tmp_path / 'x.py').write_text('#!/bin/sh\n', encoding='utf-8')
    path = tmp_path / 'system.yaml'
    path.write_text('apcs_system: 1\n' + body + '\n', encoding='utf-8')
    with pytest.raises(ConfigurationError, match=re.escape(named)):
        load_system(path)
