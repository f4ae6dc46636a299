"""The ROS 2 launch file (ros2_ws/launch/apcs_system.launch.py) against the system descriptions.

ros2 launch is not on PyPI, so the file runs here against stand-ins of the four launch names it
uses, which record what it asks for. Every Node it makes must name the package and executable
that `ros2 run` would find (a console script that package's distribution declares, installed
in lib/<package>/ by colcon), with the name, namespace and parameters apcs-launch gives the same
node. The files are the installed ones (apcs_bringup's share: the source tree here, the install
space when scripts/colcon-check runs this test there).
"""

import importlib.metadata
import importlib.util
import sys
import types
from pathlib import Path

import pytest

from apcs_bringup.check import derive_input_periods
from apcs_bringup.system import load_system
from apcs_common.resources import share_directory

SHARE = share_directory('apcs_bringup')
LAUNCH_FILE = SHARE / 'launch' / 'apcs_system.launch.py'
SYSTEMS = sorted((SHARE / 'config' / 'systems').glob('*.yaml'))


class _Recorded:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class _Configuration(_Recorded):
    def perform(self, context):
        return context[self.args[0]]


def _stand_ins() -> dict[str, types.ModuleType]:
    modules = {name: types.ModuleType(name) for name in
               ('launch', 'launch.actions', 'launch.substitutions', 'launch_ros',
                'launch_ros.actions')}
    modules['launch'].LaunchDescription = _Recorded
    modules['launch.actions'].DeclareLaunchArgument = _Recorded
    modules['launch.actions'].OpaqueFunction = _Recorded
    modules['launch.substitutions'].LaunchConfiguration = _Configuration
    modules['launch_ros.actions'].Node = _Recorded
    return modules


def _nodes(system: Path, monkeypatch) -> list[dict]:
    for name, module in _stand_ins().items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('apcs_system_launch', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    (declare, opaque), = description.args
    assert declare.args == ('system',)
    return [node.kwargs for node in opaque.kwargs['function']({'system': str(system)})]


def _console_scripts(package: str) -> set[str]:
    return {entry.name for entry in importlib.metadata.distribution(package).entry_points
            if entry.group == 'console_scripts'}


def test_the_installed_systems_are_there():
    assert {p.stem for p in SYSTEMS} >= {'ets6', 'apparatus1_chirp', 'apparatus2_step'}


@pytest.mark.parametrize('path', SYSTEMS, ids=[p.stem for p in SYSTEMS])
def test_every_node_names_its_package_and_executable(path, monkeypatch):
    system = load_system(path)
    nodes = _nodes(path, monkeypatch)
    assert [n['name'] for n in nodes] == [s.name for s in system.nodes]
    derived = derive_input_periods(system, {})
    for node, spec in zip(nodes, system.nodes):
        assert node['package'], f'{spec.name}: no package'
        assert node['package'] == spec.package
        assert node['executable'] in _console_scripts(node['package']), (
            f'{spec.name}: {node["executable"]!r} is not an executable of {node["package"]}')
        # the component class the composed engines use lives in the same package
        assert spec.component.partition('.')[0] == node['package']
        assert node['namespace'] == system.namespace
        *files, values = node['parameters']
        assert files == [str(p) for p in spec.params_files]
        assert values == {'use_sim_time': True, **spec.parameters,
                          **derived.get(spec.name, {})}


def test_an_installed_system_is_found_by_name(monkeypatch):
    by_path = _nodes(SHARE / 'config' / 'systems' / 'ets6.yaml', monkeypatch)
    assert _nodes(Path('ets6'), monkeypatch) == by_path


def test_a_node_given_by_path_has_no_package(tmp_path, monkeypatch):
    script = tmp_path / 'my_adcs.py'
    script.write_text('#!/bin/sh\n', encoding='utf-8')
    script.chmod(0o755)
    system = tmp_path / 'system.yaml'
    system.write_text('apcs_system: 1\nnodes:\n'
                      '  - {name: dynamics, package: apcs_dynamics, executable: apcs-dynamics,\n'
                      '     parameters: {plant_file: package://apcs_dynamics/config/plants/'
                      "ets6.yaml, input_topics: ['adcs/torque']}}\n"
                      '  - name: adcs\n    executable: ./my_adcs.py\n', encoding='utf-8')
    _, node = _nodes(system, monkeypatch)       # the launch file refuses a run without dynamics
    assert node['package'] is None
    assert node['executable'] == str(script)
