"""The pure core of every package imports no ROS: rclpy and messages live only under ``ros/``.

Every ``.py`` file of the Python packages under ``src/<package>/`` that is not inside a ``ros/``
folder is parsed with :mod:`ast` (nothing is imported or run), and each ``import``,
``from ... import`` and ``importlib.import_module('...')`` / ``__import__('...')`` call with a
literal name is checked against the forbidden top-level modules.
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import NamedTuple

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / 'src'

FORBIDDEN_MODULES = frozenset({
    'rclpy',
    'std_msgs',
    'geometry_msgs',
    'sensor_msgs',
    'rosgraph_msgs',
    'diagnostic_msgs',
    'builtin_interfaces',
    'rcl_interfaces',
})
FORBIDDEN_PREFIXES = ('rosidl',)
ROS_FOLDER = 'ros'


class RosImport(NamedTuple):
    """One forbidden import found in a source file."""

    path: str
    line: int
    module: str

    def __str__(self) -> str:
        return f'{self.path}:{self.line}: imports {self.module}'


def is_forbidden(module: str) -> bool:
    """Whether importing the dotted ``module`` brings in ROS (rclpy, rosidl*, a message pkg,
    or an apcs package's ``ros`` subpackage, absolute or relative: ``apcs_common.ros.qos``,
    ``.ros.node``)."""
    if module.startswith('.'):
        return module.lstrip('.').split('.')[0] == ROS_FOLDER
    parts = module.split('.')
    top = parts[0]
    return (top in FORBIDDEN_MODULES or top.startswith(FORBIDDEN_PREFIXES)
            or (top.startswith('apcs_') and ROS_FOLDER in parts[1:]))


def _imported_modules(tree: ast.AST):
    """Yield (line, dotted module name) for each absolute import in ``tree``."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0 and node.module:
                yield node.lineno, node.module
            elif node.level > 0:
                dots = '.' * node.level
                if node.module:
                    yield node.lineno, dots + node.module
                else:                       # from . import ros
                    for alias in node.names:
                        yield node.lineno, dots + alias.name
        elif isinstance(node, ast.Call) and node.args:
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, 'id', None)
            first = node.args[0]
            if (name in ('import_module', '__import__') and isinstance(first, ast.Constant)
                    and isinstance(first.value, str)):
                yield node.lineno, first.value


def find_ros_imports(source: str, path: str) -> list[RosImport]:
    """The forbidden imports in ``source``; ``path`` only names it in the results.

    A file that does not parse is reported too (line of the syntax error, module
    ``'<syntax error>'``): it cannot be checked, so it must not pass.
    """
    try:
        tree = ast.parse(source, filename=path)
    except SyntaxError as exc:
        return [RosImport(path, exc.lineno or 0, '<syntax error>')]
    return sorted(RosImport(path, line, module)
                  for line, module in _imported_modules(tree) if is_forbidden(module))


def package_dirs(src: Path = SRC) -> list[Path]:
    """The Python package folders ``src/<package>/<python package>/`` (with ``__init__.py``)."""
    return sorted(init.parent for init in src.glob('*/*/__init__.py'))


def core_modules(src: Path = SRC) -> list[Path]:
    """Every ``.py`` file of the package folders that is not inside a ``ros/`` folder."""
    modules = []
    for package in package_dirs(src):
        for path in sorted(package.rglob('*.py')):
            if ROS_FOLDER not in path.relative_to(package).parts[:-1]:
                modules.append(path)
    return modules


def test_no_core_module_imports_rclpy_or_a_message_package():
    found = []
    for path in core_modules():
        found += find_ros_imports(path.read_text(encoding='utf-8'),
                                  str(path.relative_to(REPO)))
    assert not found, ('core modules (outside ros/) must not import ROS:\n'
                       + '\n'.join(str(f) for f in found))


def test_the_checker_reports_every_kind_of_ros_import_with_its_line():
    source = '\n'.join([
        'import numpy as np',
        'import rclpy',
        'from sensor_msgs.msg import JointState',
        'import geometry_msgs.msg as gm',
        'from rosidl_runtime_py import message_to_ordereddict',
        'def f():',
        '    from builtin_interfaces.msg import Time',
        '    return importlib.import_module("std_msgs.msg")',
        'from rclpy.node import Node',
        'x = __import__("rcl_interfaces")',
    ])
    found = find_ros_imports(source, 'example.py')
    assert [(f.line, f.module) for f in found] == [
        (2, 'rclpy'),
        (3, 'sensor_msgs.msg'),
        (4, 'geometry_msgs.msg'),
        (5, 'rosidl_runtime_py'),
        (7, 'builtin_interfaces.msg'),
        (8, 'std_msgs.msg'),
        (9, 'rclpy.node'),
        (10, 'rcl_interfaces'),
    ]
    assert str(found[0]) == 'example.py:2: imports rclpy'


def test_the_checker_accepts_core_imports_and_similar_names():
    source = '\n'.join([
        'import numpy as np',
        'import scipy.linalg',
        'from . import ros_free_helpers',
        'from .errors import ParameterError',
        'from apcs_dynamics.params import PlantParams',
        'import rclpy_lookalike_is_not_a_thing_but_rclpy_is',
        'import my_std_msgs',
        'text = "import rclpy"',
    ])
    # 'rclpy_lookalike...' starts with rclpy but is another top-level module
    assert find_ros_imports(source, 'clean.py') == []


def test_the_checker_reports_imports_of_an_apcs_ros_subpackage():
    source = '\n'.join([
        'from apcs_common.ros.qos import LOCKSTEP_QOS',
        'from .ros import node',
        'from . import ros',
        'import apcs_dynamics.ros.node',
        'from ..ros.convert import x',
        'from .rosy import fine',
        'from apcs_common.rostering import fine_too',
        'from . import errors',
    ])
    found = find_ros_imports(source, 'core.py')
    assert [(f.line, f.module) for f in found] == [
        (1, 'apcs_common.ros.qos'), (2, '.ros'), (3, '.ros'), (4, 'apcs_dynamics.ros.node'),
        (5, '..ros.convert')]


def test_a_file_that_does_not_parse_is_reported():
    found = find_ros_imports('def broken(:\n', 'broken.py')
    assert [(f.path, f.module) for f in found] == [('broken.py', '<syntax error>')]


def test_at_least_one_core_module_of_each_package_was_scanned():
    modules = core_modules()
    assert modules, f'no core module found under {SRC}'
    scanned_packages = {path.relative_to(SRC).parts[0] for path in modules}
    # every package found, and by name those that must be there (a package whose folder
    # layout stopped matching src/<package>/<package>/__init__.py would drop out silently)
    assert scanned_packages == {path.relative_to(SRC).parts[0] for path in package_dirs()}
    assert scanned_packages >= {'apcs_dynamics', 'apcs_acs', 'apcs_adcs', 'apcs_sensors',
                                'apcs_common', 'apcs_bringup', 'apcs_bags', 'apcs_structures',
                                'apcs_reproduce'}


def test_modules_inside_a_ros_folder_are_skipped_and_all_others_scanned(tmp_path):
    files = [
        'pkg_a/pkg_a/__init__.py',
        'pkg_a/pkg_a/core.py',
        'pkg_a/pkg_a/ros/__init__.py',
        'pkg_a/pkg_a/ros/node.py',
        'pkg_a/pkg_a/sub/ros/convert.py',
        'pkg_a/pkg_a/sub/rosy.py',
        'pkg_a/setup.py',
        'pkg_b/pkg_b/__init__.py',
    ]
    for name in files:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text('import rclpy\n')
    scanned = [path.relative_to(tmp_path).as_posix() for path in core_modules(tmp_path)]
    assert scanned == [
        'pkg_a/pkg_a/__init__.py',
        'pkg_a/pkg_a/core.py',
        'pkg_a/pkg_a/sub/rosy.py',
        'pkg_b/pkg_b/__init__.py',
    ]
