"""The attitude controller core (apcs_acs): parameters, filters, saturation, dropouts, design.

References are independent of the code under test: the analytic continuous filters, a plain
reimplementation of the control law, the dynamics core's ZOH plant stepped at 1 ms with the
controller at 0.1 s, and eigenvalues / time-domain runs of the loop against the margins that
``apcs_acs.design`` computes from the frequency response.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from apcs_acs import design, filters
from apcs_acs.controller import AttitudeController, ControllerState, coefficients, step
from apcs_acs.errors import ParameterError
from apcs_acs.params import DEFAULTS, AcsParams, default_params, load_params_file
from apcs_dynamics.plant import Plant

REPO = Path(__file__).resolve().parents[1]
ETS6 = REPO / 'ros2_ws/config/plants/ets6.yaml'
ACS_YAML = REPO / 'src/apcs_acs/config/acs.yaml'
T = 0.1

# the criterion the design must meet (src/apcs_acs/README.md "Design")
MIN_MODE_MARGIN_DB = 6.0
MIN_GAIN_MARGIN_DB = 6.0
MIN_PHASE_MARGIN_DEG = 30.0


@lru_cache(maxsize=None)
def ets6(paddle_angle_deg: float = 0.0) -> Plant:
    plant = Plant.from_file(ETS6)
    if paddle_angle_deg:
        plant = Plant(design.rotate_paddles(plant.params, math.radians(paddle_angle_deg)))
    return plant


@lru_cache(maxsize=None)
def loop_margins(paddle_angle_deg: float) -> tuple:
    model = design.attitude_model(ets6(paddle_angle_deg))
    return tuple(design.margins(model, default_params(), axis) for axis in range(3))


def params(**changes) -> AcsParams:
    return AcsParams.from_mapping(changes, source='test')


def pure_gain(k=1.0, **changes) -> AcsParams:
    """torque = -F(z) N(z) (k theta): no rate, no integral, no saturation in reach."""
    return params(kp=[k] * 3, kd=[0.0] * 3, ki=[0.0] * 3, torque_limit=[1e9] * 3, **changes)


# -- parameters -------------------------------------------------------------------------------

def test_the_shipped_parameter_file_holds_the_defaults():
    assert load_params_file(ACS_YAML).as_mapping() == default_params().as_mapping()
    assert set(default_params().as_mapping()) == set(DEFAULTS)


@pytest.mark.parametrize('name, value, expected', [
    ('period', 0.0, 'period = 0.0 s; expected a finite period > 0'),
    ('period', float('nan'), 'period = nan; expected a number [s]'),
    ('kp', [1.0, -2.0, 1.0], 'kp.y = -2.0 N m/rad; expected >= 0'),
    ('kd', [1.0, 2.0], 'kd = [1.0, 2.0] has 2 values; expected 3 (x, y, z) [N m s/rad]'),
    ('ki', [0.0, 0.0, float('inf')], 'ki.z = inf; expected a finite number [N m/(rad s)]'),
    ('torque_limit', [0.2, 0.0, 0.2], 'torque_limit.y = 0.0 N m; expected > 0'),
    ('rolloff_frequency', [0.25, 40.0, 0.25],
     'rolloff_frequency.y = 40.0 rad/s; expected > 0 and below the Nyquist frequency'),
    ('rolloff_damping', [0.7, 0.7, 0.0], 'rolloff_damping.z = 0.0 1; expected > 0'),
    ('notch_frequency', [-1.0, 0.0, 0.0], 'notch_frequency.x = -1.0 rad/s; expected 0'),
    ('notch_zeta_zero', [0.6, 0.0, 0.0], 'notch_zeta_zero.x = 0.6 is above notch_zeta_pole.x'),
    ('max_hold', -1.0, 'max_hold = -1.0 s; expected >= 0'),
    ('kp', 'fast', "kp = 'fast'; expected 3 numbers (x, y, z) [N m/rad]"),
    ('kp', [1.0, True, 1.0], 'kp.y = True; expected a number [N m/rad]'),
])
def test_a_bad_parameter_is_rejected_naming_the_value_and_the_expectation(name, value, expected):
    with pytest.raises(ParameterError) as error:
        params(**{name: value})
    assert expected in str(error.value)
    assert str(error.value).startswith('test: ')


def test_an_unknown_parameter_is_rejected_and_use_sim_time_is_ignored():
    with pytest.raises(ParameterError, match=r"unknown parameters \['kpp'\]"):
        params(kpp=1.0)
    assert params(use_sim_time=True).as_mapping() == default_params().as_mapping()


def test_a_parameter_file_without_an_acs_section_is_rejected(tmp_path):
    path = tmp_path / 'other.yaml'
    path.write_text('dynamics:\n  ros__parameters:\n    step: 0.001\n')
    with pytest.raises(ParameterError, match=r"no '/\*\*' or 'acs' section"):
        load_params_file(path)
    path.write_text('/apcs/acs:\n  ros__parameters:\n    max_hold: 1.0\n')
    assert load_params_file(path).max_hold == 1.0


def test_a_scalar_applies_to_every_axis():
    assert params(torque_limit=0.5).torque_limit == (0.5, 0.5, 0.5)


# -- filters ----------------------------------------------------------------------------------

def continuous_lowpass(omega, wf, zeta):
    s = 1j * omega
    return wf ** 2 / (s ** 2 + 2 * zeta * wf * s + wf ** 2)


def test_the_discrete_lowpass_matches_its_continuous_form_at_low_frequency():
    wf, zeta = np.array([0.25, 0.5, 2.0]), np.array([0.7, 0.5, 0.3])
    section = filters.lowpass(wf, zeta, T)
    for k in range(3):
        omega = np.geomspace(1e-3, 0.1 * math.pi / T, 400)   # up to a tenth of Nyquist
        discrete = filters.response(section, omega, T)[:, k]
        analytic = continuous_lowpass(omega, wf[k], zeta[k])
        np.testing.assert_allclose(discrete, analytic, rtol=0, atol=0.01)
        # prewarping: exact at the corner frequency (-j / (2 zeta)) and at zero
        corner = filters.response(section, np.array([wf[k]]), T)[0, k]
        np.testing.assert_allclose(corner, -1j / (2 * zeta[k]), rtol=1e-12)
        np.testing.assert_allclose(filters.response(section, np.array([0.0]), T)[0, k], 1.0,
                                   rtol=1e-12)


def test_the_controller_output_for_a_sine_has_the_continuous_filter_gain_and_phase():
    # time domain through the controller itself: torque = -F(z) theta for kp = 1
    p = pure_gain()
    for omega in (0.05, 0.2, 0.6):
        acs = AttitudeController(p)
        k = np.arange(6000)
        theta = np.sin(omega * k * T)
        torque = np.array([acs.step([x, x, x], [0.0] * 3)[0] for x in theta])
        tail = slice(3000, None)     # past the transient (filter time constant ~ 6 s)
        basis = np.column_stack([np.sin(omega * k * T), np.cos(omega * k * T)])[tail]
        a, b = np.linalg.lstsq(basis, -torque[tail], rcond=None)[0]
        measured = complex(a, b)     # |H| sin(wt + phi) = |H| (cos phi sin wt + sin phi cos wt)
        expected = continuous_lowpass(omega, 0.25, 0.7)
        np.testing.assert_allclose(abs(measured), abs(expected), rtol=2e-3)
        assert abs(np.angle(measured) - np.angle(expected)) < math.radians(0.5)


def test_the_notch_removes_its_centre_frequency_and_passes_the_rest():
    p = pure_gain(notch_frequency=[1.9, 0.0, 1.0], notch_zeta_zero=[0.0, 0.0, 0.05],
                  notch_zeta_pole=[0.5, 0.5, 0.5])
    section = coefficients(p).notch
    centre = filters.response(section, np.array([1.9, 1.0]), T)
    assert abs(centre[0, 0]) < 1e-12
    np.testing.assert_allclose(abs(centre[1, 2]), 0.05 / 0.5, rtol=1e-9)
    far = filters.response(section, np.array([1e-3, 25.0]), T)
    np.testing.assert_allclose(abs(far[:, 0]), 1.0, atol=0.03)
    np.testing.assert_allclose(far[:, 1], 1.0, rtol=1e-15)     # no notch on y


def test_the_controller_matches_a_plain_reimplementation_of_the_control_law():
    p = params(torque_limit=[1e9] * 3)
    rng = np.random.default_rng(3)
    theta = rng.normal(0, 1e-3, (400, 3))
    omega = rng.normal(0, 1e-5, (400, 3))
    acs = AttitudeController(p)
    got = np.array([acs.step(a, w) for a, w in zip(theta, omega)])
    # reference: direct-form-I recursion of the Tustin low-pass, written out separately
    wf, z = 0.25, 0.7
    c = wf / math.tan(wf * T / 2)
    a0, a1, a2 = c * c + 2 * z * wf * c + wf * wf, 2 * (wf * wf - c * c), \
        c * c - 2 * z * wf * c + wf * wf
    b = wf * wf * np.array([1.0, 2.0, 1.0]) / a0
    a = np.array([a1, a2]) / a0
    kp, kd, ki = (np.array(DEFAULTS[name]) for name in ('kp', 'kd', 'ki'))
    sigma = np.cumsum(theta, axis=0) * T
    v = kp * theta + kd * omega + ki * sigma
    w = np.zeros_like(v)
    for k in range(len(v)):
        w[k] = b[0] * v[k] + (b[1] * v[k - 1] - a[0] * w[k - 1] if k >= 1 else 0) + \
            (b[2] * v[k - 2] - a[1] * w[k - 2] if k >= 2 else 0)
    np.testing.assert_allclose(got, -w, rtol=1e-9, atol=1e-15)


# -- saturation and anti-windup ---------------------------------------------------------------

def test_a_large_error_gives_the_torque_limit_opposite_to_the_error():
    acs = AttitudeController(default_params())
    for _ in range(200):
        torque = acs.step([0.1, -0.1, 0.1], [0.0] * 3)
    np.testing.assert_array_equal(torque, [-0.2, 0.2, -0.2])
    assert acs.info.saturated.all()


def test_the_integral_does_not_wind_up_while_the_torque_is_saturated():
    p = default_params()
    acs = AttitudeController(p)
    integral_at_saturation = None
    for _ in range(3000):                          # 300 s of a 0.1 rad error
        acs.step([0.1] * 3, [0.0] * 3)
        if integral_at_saturation is None and acs.info.saturated.all():
            integral_at_saturation = acs.state.integral.copy()
    assert acs.info.saturated.all()
    # without anti-windup sigma would be 0.1 rad x 300 s = 30 rad s; it stopped integrating
    # when the output reached the limit (after the roll-off filter's rise, 1.4-4 s)
    np.testing.assert_array_equal(acs.state.integral, integral_at_saturation)
    assert np.all(acs.state.integral < 0.1 * 5.0)
    # the error removed: the command leaves the limit once the roll-off filter has settled
    # (~25 s) and goes to -ki sigma, instead of staying at the limit until a wound-up
    # integral (ki x 30 rad s = 4.8 N m) unwinds
    ticks_saturated = 0
    for _ in range(1500):
        torque = acs.step([0.0] * 3, [0.0] * 3)
        ticks_saturated += bool(acs.info.saturated.any())
    assert ticks_saturated < 300
    np.testing.assert_allclose(torque, -p.array('ki') * acs.state.integral, rtol=1e-6)


def test_the_integral_still_integrates_an_error_that_pulls_out_of_saturation():
    p = default_params()
    acs = AttitudeController(p, ControllerState(integral=np.full(3, 10.0)))  # ki 10 > limit
    for _ in range(1000):                          # let the roll-off filter settle
        acs.step([0.0] * 3, [0.0] * 3)
    assert acs.info.saturated.all()
    saturated = acs.state
    acs.step([-1e-4] * 3, [0.0] * 3)               # pulls back: integrated
    assert acs.info.saturated.all()
    np.testing.assert_allclose(acs.state.integral, 10.0 - 1e-4 * T, rtol=1e-15)
    acs.state = saturated
    acs.step([1e-4] * 3, [0.0] * 3)                # pushes further: not integrated
    np.testing.assert_array_equal(acs.state.integral, 10.0)


# -- missing measurements ---------------------------------------------------------------------

def test_nan_measurements_hold_the_last_torque_and_freeze_the_state():
    rng = np.random.default_rng(7)
    good = [(rng.normal(0, 1e-3, 3), rng.normal(0, 1e-5, 3)) for _ in range(60)]
    acs, reference = AttitudeController(default_params()), AttitudeController(default_params())
    for a, w in good[:30]:
        last = acs.step(a, w)
        reference.step(a, w)
    frozen = acs.state
    for _ in range(10):                            # 1 s dropout: all NaN
        np.testing.assert_array_equal(acs.step([math.nan] * 3, [math.nan] * 3), last)
        assert acs.info.missing.all() and not acs.info.coasting.any()
    np.testing.assert_array_equal(acs.state.integral, frozen.integral)
    np.testing.assert_array_equal(acs.state.filter, frozen.filter)
    # after the dropout the controller continues as if the NaN ticks had not happened
    for a, w in good[30:]:
        np.testing.assert_array_equal(acs.step(a, w), reference.step(a, w))


def test_a_nan_on_one_axis_holds_only_that_axis():
    acs = AttitudeController(default_params())
    first = acs.step([1e-3, 2e-3, 3e-3], [0.0] * 3)
    second = acs.step([1e-3, 2e-3, 3e-3], [0.0, math.nan, 0.0])
    assert second[1] == first[1]
    assert second[0] != first[0] and second[2] != first[2]
    np.testing.assert_array_equal(acs.info.missing, [False, True, False])


def test_after_max_hold_an_axis_with_missing_measurements_coasts_with_zero_torque():
    acs = AttitudeController(params(max_hold=0.5))
    for _ in range(50):
        held = acs.step([1e-2] * 3, [0.0] * 3)
    assert np.all(held != 0)
    outputs = [acs.step([math.nan] * 3, [0.0] * 3) for _ in range(7)]
    for torque in outputs[:5]:                     # 5 ticks = 0.5 s held
        np.testing.assert_array_equal(torque, held)
    np.testing.assert_array_equal(outputs[5], 0.0)
    np.testing.assert_array_equal(outputs[6], 0.0)
    assert acs.info.coasting.all()


def test_the_same_measurements_give_the_same_torques_bit_for_bit():
    rng = np.random.default_rng(11)
    inputs = [(rng.normal(0, 0.05, 3), rng.normal(0, 1e-3, 3)) for _ in range(300)]
    inputs[100] = ([math.nan] * 3, [0.0] * 3)
    a, b = AttitudeController(default_params()), AttitudeController(default_params())
    p = default_params()
    coeffs, state = coefficients(p), ControllerState()
    for theta, omega in inputs:
        torque, state, _ = step(p, coeffs, state, theta, omega)
        np.testing.assert_array_equal(a.step(theta, omega), torque)
        np.testing.assert_array_equal(b.step(theta, omega), torque)


# -- closed loop on the ETS-VI plant ----------------------------------------------------------

def closed_loop_pulse(axis: int, duration_s: float = 300.0):
    """1 N m for 0.4 s about ``axis`` on the ets6 ZOH model stepped at 1 ms, the controller at
    0.1 s fed the true attitude and rate; returns time [s], theta (n, 3), flex energy (n,),
    torque (n, 3), sampled at the controller ticks."""
    plant = ets6()
    lin, zoh = plant.linear, plant.zoh()
    theta_rows, omega_rows = lin.C[lin.outputs.slice('theta')], lin.C[lin.outputs.slice('omega')]
    flex = [i for i, n in enumerate(lin.state_names) if n.startswith('xi.') and '_dot' not in n]
    flex_rate = [lin.state_names.index(lin.state_names[i] + '_dot') for i in flex]
    stiffness = np.diag(plant.assembly.K)[flex]
    ctrl, dist = lin.inputs.slice('T_ctrl'), lin.inputs.slice('T_dist')
    acs = AttitudeController(default_params())
    x, u = zoh.initial_state(), np.zeros(len(lin.inputs.names))
    rows = []
    for k in range(int(round(duration_s / 1e-3))):
        if k % 100 == 0:          # controller tick: measurements at t, command from t
            u[ctrl] = acs.step(theta_rows @ x, omega_rows @ x)
            energy = 0.5 * np.sum(x[flex_rate] ** 2 + stiffness * x[flex] ** 2)
            rows.append((k * 1e-3, *(theta_rows @ x), energy, *u[ctrl]))
        u[dist.start + axis] = 1.0 if k < 400 else 0.0
        x = zoh.step(x, u, 1e-3)
    r = np.array(rows)
    return r[:, 0], r[:, 1:4], r[:, 4], r[:, 5:8]


@pytest.mark.parametrize('axis', [0, 1, 2], ids=['roll', 'pitch', 'yaw'])
def test_after_a_1_N_m_0_4_s_torque_the_attitude_returns_and_the_modes_decay(axis):
    t, theta, energy, torque = closed_loop_pulse(axis)
    error = np.abs(theta[:, axis])
    peak = error.max()
    # impulse 0.4 N m s on J = 3200..18000 kg m^2: a peak of 0.3 to 1.6 mrad (< 0.1 deg)
    assert peak < 2e-3
    # back within 10 % of the peak (and 0.2 mrad) after 250 s: the PID's slow integral pole
    # (time constant ~ 1 / (0.1 wn) = 220 s) sets the tail
    late = t >= 250.0
    assert error[late].max() < 0.1 * peak
    assert error[late].max() < 2e-4
    # the flexible modes' energy decays: each 50 s window below the one before it after the
    # pulse, and the last one below 1 % of the largest
    windows = [energy[(t >= a) & (t < a + 50)].max() for a in range(50, 300, 50)]
    assert all(later < earlier for earlier, later in zip(windows, windows[1:])), windows
    assert windows[-1] < 1e-2 * energy.max()
    # no saturation (0.2 N m) needed
    assert np.abs(torque).max() < 0.1


# -- margins ----------------------------------------------------------------------------------

@pytest.mark.parametrize('paddle_angle', [0.0, 45.0, 90.0])
def test_the_design_meets_its_margin_criterion_at_every_paddle_angle(paddle_angle):
    for result in loop_margins(paddle_angle):
        assert result.stable
        assert len(result.crossovers) == 1, result.crossovers      # one rigid crossover
        assert result.phase_margin_deg >= MIN_PHASE_MARGIN_DEG, result.as_dict()
        assert result.gain_margin[0] >= MIN_GAIN_MARGIN_DB, result.as_dict()
        assert result.lower_gain_margin[0] <= -MIN_GAIN_MARGIN_DB, result.as_dict()
        for mode in result.modes:
            assert mode.margin_db >= MIN_MODE_MARGIN_DB, mode
        # the roll-off keeps the loop below -6 dB beyond the first paddle mode
        assert all(abs(c.value) < 1 for c in result.phase_crossings
                   if c.frequency > 0.5)


def test_every_flexible_mode_of_the_body_axes_is_in_the_margin_table():
    results = loop_margins(0.0)
    names = [mode.name for mode in results[0].modes]
    # one entry per flexible coordinate of the plant: every appendage mode and the boom
    # modes (the drive held)
    params = ets6().params
    flexible = sum(len(a.omega) for a in params.appendages) + len(params.subreflector.omega)
    assert len(names) == flexible
    assert any('paddle' in n for n in names) and any('main_reflector' in n for n in names)
    assert any('subreflector_boom' in n for n in names)
    # the strongest coupling: the symmetric out-of-plane paddle mode in roll
    roll = min(results[0].modes, key=lambda m: m.margin_db)
    assert 'paddle' in roll.name and 1.5 < roll.frequency < 2.5


def test_the_loop_response_is_the_product_of_controller_and_plant_for_open_other_axes():
    # an independent evaluation: plant and controller frequency responses multiplied
    p = default_params()
    model = design.attitude_model(ets6())
    plant = model.discretize(T)
    ctrl = design.controller_model(p)
    omega = np.array([0.01, 0.08, 0.5, 1.9, 7.0])
    z = np.exp(1j * omega * T)
    for axis in range(3):
        loop = design.broken_loop(plant, ctrl, axis, others='open')
        got = design.response(loop, omega)
        n = plant.A.shape[0]
        G = np.array([plant.C @ np.linalg.solve(zk * np.eye(n) - plant.A, plant.B[:, axis])
                      for zk in z])                       # (len, 6): theta, omega
        section = coefficients(p).lowpass
        F = filters.response(section, omega, T)[:, axis]
        sigma = T / (1 - 1 / z)                           # sigma_k = sigma_{k-1} + T theta_k
        pid_theta = p.kp[axis] + p.ki[axis] * sigma
        expected = F * (pid_theta * G[:, axis] + p.kd[axis] * G[:, 3 + axis])
        np.testing.assert_allclose(got, expected, rtol=1e-8)


def scaled(p: AcsParams, axis: int, factor: float) -> AcsParams:
    values = p.as_mapping()
    for name in ('kp', 'kd', 'ki'):
        values[name][axis] *= factor
    values['torque_limit'] = [1e9] * 3
    return AcsParams.from_mapping(values, source='scaled')


def time_domain_growth(plant: Plant, p: AcsParams, axis: int, ticks: int) -> float:
    """Ratio of the largest |theta_axis| in the last fifth of a run to the largest in its
    second fifth, after a 1 N m, 0.4 s pulse; the ets6 ZOH model stepped at the controller
    period (exact for a held command), the real controller in the loop."""
    lin, zoh = plant.linear, plant.zoh()
    theta_rows, omega_rows = lin.C[lin.outputs.slice('theta')], lin.C[lin.outputs.slice('omega')]
    ctrl, dist = lin.inputs.slice('T_ctrl'), lin.inputs.slice('T_dist')
    acs = AttitudeController(p)
    x, u = zoh.initial_state(), np.zeros(len(lin.inputs.names))
    error = np.empty(ticks)
    for k in range(ticks):
        error[k] = abs(theta_rows[axis] @ x)
        u[ctrl] = acs.step(theta_rows @ x, omega_rows @ x)
        u[dist.start + axis] = 1.0 if k < 4 else 0.0
        x = zoh.step(x, u, p.period)
    fifth = ticks // 5
    return error[4 * fifth:].max() / error[fifth:2 * fifth].max()


@pytest.mark.parametrize('paddle_angle, axis', [(0.0, 0), (0.0, 1), (0.0, 2), (45.0, 0)])
def test_the_upper_gain_margin_is_where_the_loop_becomes_unstable(paddle_angle, axis):
    p = default_params()
    margin_db, _ = loop_margins(paddle_angle)[axis].gain_margin
    model = design.attitude_model(ets6(paddle_angle))
    plant, ctrl = model.discretize(T), design.controller_model(p)
    for delta_db, stable in ((-1.0, True), (1.0, False)):
        factor = 10 ** ((margin_db + delta_db) / 20)
        gains = [1.0] * 3
        gains[axis] = factor
        # eigenvalues of the closed loop
        radius = design.spectral_radius(design.closed_loop(plant, ctrl, gains))
        assert (radius < 1) == stable, (delta_db, radius)
        # and the time domain, with the full plant (drive free) and the real controller
        growth = time_domain_growth(ets6(paddle_angle), scaled(p, axis, factor), axis, 20000)
        assert (growth < 1) == stable, (delta_db, growth)


def test_the_lower_gain_margin_is_where_the_integral_makes_the_loop_unstable():
    p = default_params()
    margin_db, frequency = loop_margins(0.0)[0].lower_gain_margin
    assert margin_db < 0 and frequency < 0.05
    model = design.attitude_model(ets6())
    plant, ctrl = model.discretize(T), design.controller_model(p)
    for delta_db, stable in ((1.0, True), (-1.0, False)):
        gains = [10 ** ((margin_db + delta_db) / 20), 1.0, 1.0]
        radius = design.spectral_radius(design.closed_loop(plant, ctrl, gains))
        assert (radius < 1) == stable, (delta_db, radius)


def test_a_pd_without_integral_has_no_lower_gain_margin():
    p = params(ki=[0.0] * 3)
    result = design.margins(design.attitude_model(ets6()), p, 1)
    assert result.lower_gain_margin[0] == -math.inf
    assert result.stable


def test_with_the_drive_free_the_apm_suspension_is_the_only_added_mode():
    locked = design.attitude_model(ets6(), lock_drive=True)
    free = design.attitude_model(ets6(), lock_drive=False)
    added = [m for m in free.modes if 'theta_AS' in m[2]]
    assert added and len(free.modes) == len(locked.modes) + len(added)


def test_the_design_command_prints_the_margin_tables(capsys):
    assert design.main([str(ETS6), '--params', str(ACS_YAML), '--paddle-angles', '0']) == 0
    out = capsys.readouterr().out
    assert '| axis | crossover' in out and '| mode |' in out and 'stable' in out


def test_the_design_command_reports_a_bad_parameter_file_without_a_traceback(tmp_path, capsys):
    bad = tmp_path / 'acs.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    period: -1.0\n')
    assert design.main([str(ETS6), '--params', str(bad)]) == 2
    assert 'period = -1.0 s' in capsys.readouterr().err
