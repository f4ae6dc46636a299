"""The apparatus-2 mirror controller (apcs_adcs.mirror): its design, its parameter file, its
law and its matrix form; the closed loop is tested through the distributed system in
test_reproduce_fig7_fig9.py."""

import math
import re

import numpy as np
import pytest
import yaml

from apcs_adcs.errors import ParameterError
from apcs_adcs.mirror import (DEFAULTS, DESIGN_DAMPING, DESIGN_FREQUENCY, MirrorPd,
                              MirrorPdParams, design_gains, load_params_file)
from launching import REPO

CONFIG = REPO / 'src/apcs_adcs/config/mirror_pd.yaml'


def test_the_design_places_the_rigid_drive_loop_at_its_frequency_and_damping():
    kp, kd = design_gains(inertia=5.0e-4, stiffness=0.0)
    roots = np.roots([5.0e-4, kd, kp])                  # I s^2 + kd s + kp
    np.testing.assert_allclose(np.abs(roots), DESIGN_FREQUENCY, rtol=1e-12)
    np.testing.assert_allclose(-roots.real / np.abs(roots), DESIGN_DAMPING, rtol=1e-12)
    kp_spring, _ = design_gains(inertia=5.0e-4, stiffness=0.003)
    assert kp_spring == pytest.approx(kp - 0.003)       # the bearing stiffness is counted


def test_the_parameter_file_equals_the_defaults_and_the_design_to_4_digits():
    params = load_params_file(CONFIG)
    assert params == MirrorPdParams() == MirrorPdParams.from_mapping(DEFAULTS)
    raw = yaml.safe_load(CONFIG.read_text())['/**']['ros__parameters']
    assert set(raw) == set(DEFAULTS)
    for name, value in zip(('kp', 'kd'), design_gains()):
        np.testing.assert_allclose(getattr(params, name), value, rtol=5e-4)


def test_each_tick_follows_the_documented_law():
    p = MirrorPdParams()
    c = MirrorPd(p)
    a = math.exp(-p.rate_filter_frequency * p.period)
    rng = np.random.default_rng(1)
    angles, commands = rng.normal(0, 1e-3, 50), rng.normal(0, 1e-3, 50)
    w, previous = 0.0, angles[0]
    for theta, command in zip(angles, commands):
        w = a * w + (1 - a) * (theta - previous) / p.period
        previous = theta
        expected = p.kp * (command / p.drive_ratio - theta) - p.kd * w
        assert c.step(theta, command) == pytest.approx(expected, rel=1e-12, abs=1e-18)


def test_the_linear_model_gives_the_same_torques_as_the_steps():
    p = MirrorPdParams(drive_ratio=0.5)
    c = MirrorPd(p)
    A, B, C, D = c.linear_model()
    rng = np.random.default_rng(2)
    xc = np.zeros(2)
    first = True
    for theta, command in rng.normal(0, 1e-3, (40, 2)):
        if first:      # the zero state is a start at rest: theta_{-1} = theta_0
            xc[0], first = theta, False
        v = np.array([theta, command])
        u = (C @ xc + D @ v)[0]
        xc = A @ xc + B @ v
        assert c.step(theta, command) == pytest.approx(u, rel=1e-9, abs=1e-15)


def test_a_missing_angle_holds_the_torque_and_a_bad_command_is_ignored():
    c = MirrorPd(MirrorPdParams())
    torque = c.step(0.0, 1e-3)
    assert c.step(float('nan'), 2e-3) == torque and c.held
    assert c.command == 2e-3                  # the finite command of that tick is kept
    c.step(0.0, float('nan'))
    assert c.command == 2e-3 and not c.held


def test_the_torque_is_clipped_at_the_limit():
    c = MirrorPd(MirrorPdParams(torque_limit=1e-6))
    assert c.step(0.0, 1.0) == 1e-6 and c.saturated


@pytest.mark.parametrize('field, value, words', [
    ('period', 0.0, 'period = 0.0 [s]: expected a period > 0'),
    ('kp', -1.0, 'kp = -1.0 [N m/rad]: expected a gain >= 0'),
    ('rate_filter_frequency', 400.0, 'pi/period'),
    ('drive_ratio', 0.0, 'non-zero'),
    ('joint', '', 'joint name'),
    ('torque_limit', float('nan'), 'a finite number'),
])
def test_a_bad_parameter_is_named_with_its_value(field, value, words):
    with pytest.raises(ParameterError, match=re.escape(words)):
        MirrorPdParams(**{field: value})


def test_an_unknown_parameter_is_refused():
    with pytest.raises(ParameterError, match='unknown parameter'):
        MirrorPdParams.from_mapping({'kpp': 1.0})
