"""apcs_common.resources: a package's share directory, executables and package:// paths, in the
three layouts (source tree, ament index of an install space, sys.prefix), against a fake install
space built here with the ament index's own marker files."""

import os
import sys
from pathlib import Path

import numpy as np
import pytest

from apcs_common import resources
from apcs_common.errors import ConfigurationError
from apcs_common.yamlfile import read_mapping
from apcs_dynamics.plant import Plant

REPO = Path(__file__).resolve().parents[1]


def _install_space(root: Path, package: str, executable: str = '') -> Path:
    """A colcon-like prefix holding ``package``: its ament index marker, share and lib."""
    prefix = root / 'install' / package
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / package
    marker.parent.mkdir(parents=True)
    marker.write_text('')
    (prefix / 'share' / package / 'config').mkdir(parents=True)
    (prefix / 'share' / package / 'package.xml').write_text('<package/>')
    (prefix / 'share' / package / 'config' / 'x.yaml').write_text('a: 1\n')
    if executable:
        (prefix / 'lib' / package).mkdir(parents=True)
        script = prefix / 'lib' / package / executable
        script.write_text('#!/bin/sh\n')
        script.chmod(0o755)
    return prefix


def test_the_share_is_that_of_the_code_that_runs():
    import apcs_acs
    beside = Path(apcs_acs.__file__).resolve().parents[1]
    if (beside / 'package.xml').is_file():          # a source checkout: src/apcs_acs/
        expected = beside
        assert expected == REPO / 'src' / 'apcs_acs'
    else:                                           # an install space: the ament index's
        from ament_index_python.packages import get_package_share_directory
        expected = Path(get_package_share_directory('apcs_acs'))
    assert resources.share_directory('apcs_acs') == expected
    assert resources.package_file('package://apcs_acs/config/acs.yaml') == \
        (expected / 'config/acs.yaml').resolve()


def test_an_install_space_is_found_through_the_ament_index(tmp_path, monkeypatch):
    prefix = _install_space(tmp_path, 'apcs_fake', 'apcs-fake-node')
    monkeypatch.setenv('AMENT_PREFIX_PATH', f'{prefix}{os.pathsep}{sys.prefix}')
    assert resources.share_directory('apcs_fake') == prefix / 'share' / 'apcs_fake'
    assert read_mapping('package://apcs_fake/config/x.yaml') == {'a': 1}
    # lib/<package>/ first (where ros2 run looks), not PATH
    assert resources.find_executable('apcs-fake-node', 'apcs_fake') == \
        str(prefix / 'lib' / 'apcs_fake' / 'apcs-fake-node')


def test_an_executable_is_looked_up_beside_the_interpreter_then_on_path(tmp_path, monkeypatch):
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    venv = tmp_path / 'venv' / 'bin'          # a venv: its console scripts beside its python
    venv.mkdir(parents=True)
    (venv / 'apcs-fake').write_text('#!/bin/sh\n')
    monkeypatch.setattr(sys, 'executable', str(venv / 'python'))
    assert resources.find_executable('apcs-fake', 'apcs_fake') == str(venv / 'apcs-fake')
    (tmp_path / 'my-tool').write_text('#!/bin/sh\n')
    (tmp_path / 'my-tool').chmod(0o755)
    monkeypatch.setenv('PATH', str(tmp_path))
    assert resources.find_executable('my-tool') == str(tmp_path / 'my-tool')
    with pytest.raises(ConfigurationError, match="'no-such-tool' of package 'apcs_x' not found"):
        resources.find_executable('no-such-tool', 'apcs_x')


@pytest.mark.parametrize('uri, message', [
    ('package://apcs_acs/config/none.yaml', 'none.yaml does not exist'),
    ('package://no_such_package/x.yaml', "package 'no_such_package' not found"),
    ('package://apcs_acs', 'both non-empty'),
    ('apcs_acs/config/acs.yaml', 'expected package://'),
])
def test_bad_package_paths_are_refused_naming_them(uri, message):
    with pytest.raises(ConfigurationError, match=message):
        resources.package_file(uri)


def test_an_installed_system_is_named_without_a_path(tmp_path):
    assert resources.system_file('ets6') == \
        resources.share_directory('apcs_bringup') / 'config' / 'systems' / 'ets6.yaml'
    with pytest.raises(ConfigurationError, match='installed: apparatus1_chirp, apparatus2_step'):
        resources.system_file('no_such_system')
    assert resources.system_file(str(tmp_path / 'mine.yaml')) == tmp_path / 'mine.yaml'


def test_every_file_reader_takes_package_paths():
    uri = 'package://apcs_dynamics/config/plants/apparatus1.yaml'
    by_uri = Plant.from_file(uri)
    by_path = Plant.from_file(resources.package_file(uri))
    assert by_uri.params.path == resources.package_file(uri)
    assert by_path.params.path.read_bytes() == \
        (REPO / 'ros2_ws/config/plants/apparatus1.yaml').read_bytes()
    assert np.array_equal(by_uri.linear.A, by_path.linear.A)
    with pytest.raises(ConfigurationError, match='no such parameter file'):
        read_mapping('package://apcs_acs/config/none.yaml', 'parameter file')
