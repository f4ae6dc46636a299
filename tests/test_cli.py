"""The command-line entry points, run as a user runs them."""

import json
import subprocess

import numpy as np
import pytest

from launching import BIN
from plants import REPO_PLANTS



def run(command, *args, timeout=300):
    executable = BIN / command
    assert executable.exists(), f'{executable} is not installed (pip install -e src/apcs_dynamics)'
    return subprocess.run([str(executable), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def test_apcs_linear_prints_the_apparatus1_poles_and_zeros_as_json(tmp_path):
    bode = tmp_path / 'bode.png'
    result = run('apcs-linear', REPO_PLANTS / 'apparatus1.yaml', '--input', 'T_ctrl.z',
                 '--output', 'theta.z', '--json', '--bode', bode)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    zeros = np.array([complex(*z) for z in report['zeros']])
    poles = np.array([complex(*p) for p in report['poles']])
    np.testing.assert_allclose(np.sort(np.abs(zeros)), [4.54, 4.54], rtol=1e-6)
    np.testing.assert_allclose(np.sort(np.abs(poles))[2:], [7.0471859, 7.0471859], rtol=1e-6)
    assert bode.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_apcs_linear_names_an_unknown_channel_and_lists_the_known_ones():
    result = run('apcs-linear', REPO_PLANTS / 'apparatus1.yaml', '--input', 'T_ctrl.w',
                 '--output', 'theta.z', '--json')
    assert result.returncode == 2
    assert "unknown channel 'T_ctrl.w'" in result.stderr
    assert 'T_ctrl.z' in result.stderr


def test_apcs_linear_reports_a_bad_plant_file_without_a_traceback(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text((REPO_PLANTS / 'apparatus1.yaml').read_text().replace('[[0.293',
                                                                          '[[.nan', 1))
    result = run('apcs-linear', bad, '--input', 'T_ctrl.z', '--output', 'theta.z')
    assert result.returncode == 2
    assert str(bad) in result.stderr and 'body.inertia' in result.stderr
    assert 'Traceback' not in result.stderr


@pytest.mark.parametrize('plant', ['ets6.yaml'])
def test_apcs_plant_response_writes_a_summary_and_a_plot(tmp_path, plant):
    result = run('apcs-plant-response', REPO_PLANTS / plant, '--out', tmp_path,
                 '--duration', '5')
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / 'summary.json').read_text())
    # 1 N m about x for 0.4 s: the body rate is about the impulse over the roll inertia
    assert summary['linear']['peak_rate_rad_s']['x'] > 0
    assert summary['max_linear_minus_nonlinear_attitude_deg'] < 1e-3
    assert (tmp_path / 'response.png').read_bytes()[:4] == b'\x89PNG'
    assert 'peak beam error' in result.stdout
