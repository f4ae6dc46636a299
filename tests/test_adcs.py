"""The antenna drive controller's pure core and its design on the representative ETS-VI plant.

References are independent of the code under test where they can be: analytic filter and
mapping values, the controller's matrix form against its step-by-step form, the gain margin
of the frequency-domain analysis confirmed by time responses of the real controller (the loop
gain scaled by the margin -1 dB decays, by +1 dB grows), Eq. 22-24 coefficients of the Table 3
variants against docs/MODEL.md's formulas, and the requirements of the issue (6 dB at the boom
resonance, 0.05 deg step settling, 0.015 deg after a 1 N m x 0.4 s body torque).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from apcs_adcs import design, design_cli
from apcs_adcs.controller import (AdcsController, initial_state, linear_model,
                                  rolloff_coefficients, state_vector)
from apcs_adcs.errors import MeasurementError, ParameterError
from apcs_adcs.loop import (AcsPd, boom_pole, closed_loop, discrete_plant, margins,
                            spectral_radius)
from apcs_adcs.params import DEFAULTS, AdcsParams, load_params_file
from apcs_adcs.simulation import oscillation_growth, simulate, step_metrics

REPO = Path(__file__).resolve().parents[1]
ETS6 = REPO / 'ros2_ws' / 'config' / 'plants' / 'ets6.yaml'
PARAMS_FILE = REPO / 'src' / 'apcs_adcs' / 'config' / 'adcs.yaml'
DEG = math.pi / 180.0


@pytest.fixture(scope='module')
def data():
    return design.load_plant_data(ETS6)


@pytest.fixture(scope='module')
def plant(data):
    return design.plant_from_data(data, ETS6)


@pytest.fixture(scope='module')
def params():
    return load_params_file(PARAMS_FILE)


@pytest.fixture(scope='module')
def free_plant(plant, params):
    return discrete_plant(plant, params.period, None)


@pytest.fixture(scope='module')
def nominal_margins(plant, params, free_plant):
    return [margins(plant, params, axis, None, free_plant) for axis in range(2)]


# --- parameters -----------------------------------------------------------------------------

def test_the_shipped_params_file_holds_the_default_parameters():
    assert load_params_file(PARAMS_FILE) == AdcsParams()
    section = yaml.safe_load(PARAMS_FILE.read_text())['/**']['ros__parameters']
    assert section == DEFAULTS


def test_the_default_gains_are_the_documented_design_for_ets6_to_four_digits(plant):
    designed = design.design_params(plant).to_mapping()
    for name, value in AdcsParams().to_mapping().items():
        np.testing.assert_allclose(value, designed[name], rtol=5e-4, atol=0, err_msg=name)
    np.testing.assert_allclose(AdcsParams().K_B, plant.params.subreflector.drive_ratio,
                               rtol=1e-6)


@pytest.mark.parametrize('change, words', [
    ({'period': -0.01}, ['period', '-0.01', 'period > 0']),
    ({'kp': [0.1]}, ['kp', '[0.1]', '2 finite numbers']),
    ({'kd': [0.1, math.nan]}, ['kd', 'nan', 'finite']),
    ({'ki': [-1.0, 0.0]}, ['ki', '-1.0', 'gains >= 0']),
    ({'drive_ratio': [1.0, 2.0, 2.0, 4.0]}, ['drive_ratio', 'invertible']),
    ({'rolloff_frequency': [400.0, 7.0]}, ['rolloff_frequency', '400.0', 'pi/period']),
    ({'setpoint_weight': [1.5, 0.5]}, ['setpoint_weight', '1.5', '[0, 1]']),
    ({'torque_limit': [0.0, 0.1]}, ['torque_limit', 'limits > 0']),
    ({'kp_typo': 1.0}, ['unknown parameter', 'kp_typo']),
])
def test_a_bad_parameter_is_rejected_naming_the_value_and_the_expectation(change, words):
    with pytest.raises(ParameterError) as error:
        AdcsParams.from_mapping({**DEFAULTS, **change}, where='test')
    for word in words:
        assert word in str(error.value)
    assert isinstance(error.value, ValueError)


def test_a_params_file_without_ros_parameters_is_rejected_naming_the_file(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text('/**:\n  kp: [1.0, 1.0]\n')
    with pytest.raises(ParameterError, match='bad.yaml.*ros__parameters'):
        load_params_file(path)


# --- controller -----------------------------------------------------------------------------

def test_the_beam_error_reaches_the_drive_axes_through_the_inverse_drive_ratio():
    params = AdcsParams(kp=(2.0, 3.0), ki=(0.0, 0.0), kd=(0.0, 0.0), rolloff_frequency=(0, 0),
                        setpoint_weight=(1.0, 1.0), torque_limit=(10.0, 10.0))
    k_b = params.K_B[0, 1]
    torque = AdcsController(params).step([1e-3, 0.0], [0.0, 0.0], [0.0, 0.0])
    # beam x is moved by apm_el only (K_B = [[0, k], [k, 0]]): u_el = -kp_el 1e-3 / k
    np.testing.assert_allclose(torque, [0.0, -3.0 * 1e-3 / k_b], rtol=1e-15, atol=0)
    torque = AdcsController(params).step([2e-3, 1e-3], [0.0, 0.0], [2e-3, 0.0])
    np.testing.assert_allclose(torque, [-2.0 * 1e-3 / k_b, 0.0], rtol=1e-15, atol=0)


def test_the_rolloff_has_unit_static_gain_and_the_analog_gain_at_its_prewarped_corner():
    params = AdcsParams(rolloff_frequency=(7.0, 50.0), rolloff_damping=(0.6, 0.3))
    f = rolloff_coefficients(params)
    for i, (w, zeta) in enumerate(((7.0, 0.6), (50.0, 0.3))):
        def gain(omega):
            z = np.exp(1j * omega * params.period)
            return (f.b0[i] * z * z + f.b1[i] * z + f.b2[i]) / (z * z + f.a1[i] * z + f.a2[i])
        assert abs(gain(0.0)) == pytest.approx(1.0, rel=1e-12)
        # w^2 / (s^2 + 2 zeta w s + w^2) at s = j w: 1 / (2 zeta), phase -90 deg
        assert abs(gain(w)) == pytest.approx(1.0 / (2.0 * zeta), rel=1e-9)
        assert np.angle(gain(w), deg=True) == pytest.approx(-90.0, abs=1e-7)


def test_the_controller_step_equals_its_linear_model_while_no_clip_acts():
    params = AdcsParams()
    model = linear_model(params)
    rng = np.random.default_rng(4)
    controller = AdcsController(params)
    controller.step([0.0, 0.0], [0.0, 0.0], [0.0, 0.0])   # theta_prev = the first angle, 0
    x = state_vector(controller.state)
    for _ in range(300):
        y = rng.uniform(-1e-4, 1e-4, 6)
        torque = controller.step(y[0:2], y[2:4], y[4:6])
        expected = model.C @ x + model.D @ y
        x = model.A @ x + model.B @ y
        assert not controller.status.saturated.any()
        np.testing.assert_allclose(torque, expected, rtol=1e-9, atol=1e-18)
    np.testing.assert_allclose(state_vector(controller.state), x, rtol=1e-9, atol=1e-18)


def test_the_same_inputs_give_bit_for_bit_the_same_torques_from_the_same_state():
    rng = np.random.default_rng(7)
    inputs = rng.uniform(-1e-3, 1e-3, (200, 6))
    inputs[50:53, 0] = np.nan
    runs = []
    for _ in range(2):
        controller = AdcsController(AdcsParams())
        runs.append(np.array([controller.step(y[0:2], y[2:4], y[4:6]) for y in inputs]))
    np.testing.assert_array_equal(runs[0], runs[1])
    controller.reset(initial_state())
    again = np.array([controller.step(y[0:2], y[2:4], y[4:6]) for y in inputs])
    np.testing.assert_array_equal(again, runs[0])


def test_nan_measurements_hold_the_last_torque_and_freeze_the_state():
    controller = AdcsController(AdcsParams())
    for k in range(5):
        last = controller.step([1e-4 * k, 2e-4], [1e-5 * k, 0.0], [0.0, 0.0])
    state = controller.state
    for bad in ([math.nan, 0.0], [0.0, math.inf]):
        held = controller.step(bad, [0.0, 0.0], [0.0, 0.0])
        np.testing.assert_array_equal(held, last)
        assert controller.status.held and not controller.status.coasting
    held = controller.step([0.0, 0.0], [math.nan, 0.0], [0.0, 0.0])
    np.testing.assert_array_equal(held, last)
    for name in ('theta_prev', 'rate', 'integral', 'rolloff'):
        np.testing.assert_array_equal(getattr(controller.state, name), getattr(state, name))
    assert controller.state.gap == 4 and controller.state.missing == 3


def test_after_a_dropout_the_rate_is_the_angle_difference_over_the_whole_gap():
    params = AdcsParams()
    controller = AdcsController(params)
    controller.step([0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    for _ in range(4):
        controller.step([math.nan, 0.0], [0.0, 0.0], [0.0, 0.0])
    controller.step([0.0, 0.0], [5e-4, -1e-4], [0.0, 0.0])
    a = math.exp(-params.rate_filter_frequency[0] * params.period)
    expected = (1 - a) * np.array([5e-4, -1e-4]) / (5 * params.period)
    np.testing.assert_allclose(controller.state.rate, expected, rtol=1e-14)


def test_after_max_hold_of_missing_measurements_the_torque_is_zero_until_they_return():
    params = AdcsParams(max_hold=0.05)
    controller = AdcsController(params)
    torque = controller.step([1e-3, 1e-3], [0.0, 0.0], [0.0, 0.0])
    assert np.all(torque != 0)
    outputs = [controller.step([math.nan] * 2, [0.0, 0.0], [0.0, 0.0]) for _ in range(7)]
    for k, out in enumerate(outputs, start=1):
        np.testing.assert_array_equal(out, torque if k <= 5 else np.zeros(2))
    assert controller.status.coasting
    assert np.all(controller.step([1e-3, 1e-3], [0.0, 0.0], [0.0, 0.0]) != 0)
    assert not controller.status.held


def test_a_non_finite_command_keeps_the_previous_command():
    a, b = AdcsController(AdcsParams()), AdcsController(AdcsParams())
    for k in range(10):
        command = [1e-3, -1e-3] if k < 3 else [math.nan, 0.0]
        out_a = a.step([0.0, 0.0], [0.0, 0.0], command)
        out_b = b.step([0.0, 0.0], [0.0, 0.0], [1e-3, -1e-3])
        np.testing.assert_array_equal(out_a, out_b)
    assert a.status.command_ignored and not a.status.held


def test_the_torque_saturates_at_its_limit_and_the_integrator_does_not_wind_up():
    params = AdcsParams(torque_limit=(1e-3, 2e-3))
    controller = AdcsController(params)
    for _ in range(1000):    # 10 s of a 1 deg beam error: the demand is ~100 times the limit
        torque = controller.step([DEG, -DEG], [0.0, 0.0], [0.0, 0.0])
    # beam y = -1 deg -> apm_az pushes +, beam x = +1 deg -> apm_el pushes -
    np.testing.assert_allclose(torque, [1e-3, -2e-3], rtol=1e-12)
    assert controller.status.saturated.all() and controller.status.integrator_frozen.all()
    # without anti-windup the integral would hold ki T sum(e) = 0.34 N m
    assert np.all(np.abs(controller.state.integral) <= np.array([1e-3, 2e-3]))
    assert np.all(np.abs(controller.state.integral) < 1e-4)
    # error gone: the torque leaves the limit on the first tick (no wound-up integral to undo)
    torque = controller.step([0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    assert np.all(np.abs(torque) < np.array([1e-3, 2e-3]))


def test_a_measurement_of_the_wrong_shape_is_an_error():
    with pytest.raises(MeasurementError, match='apm_angles.*2 components'):
        AdcsController(AdcsParams()).step([0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0])


# --- design on ets6.yaml --------------------------------------------------------------------

def test_the_gain_margin_at_the_boom_resonance_is_at_least_6_db_with_nominal_parameters(
        nominal_margins):
    for m in nominal_margins:
        assert m.boom.margin >= design.GAIN_MARGIN_TARGET, m
        assert m.gain_margin.margin >= design.GAIN_MARGIN_TARGET, m
        assert m.crossover.margin >= 40.0, m
        assert m.lower_gain_margin is None or m.lower_gain_margin.margin >= 10.0, m
    az = nominal_margins[0]
    # the roll-off puts the phase crossover on the apm_az boom resonance: the gain margin is
    # the margin at the resonance
    assert az.boom.band[0] <= az.gain_margin.frequency <= az.boom.band[1]
    assert az.gain_margin.margin == pytest.approx(az.boom.margin, abs=0.1)


@pytest.mark.parametrize('axis', [0, 1])
def test_the_loop_gain_scaled_by_the_margin_minus_1_db_decays_and_plus_1_db_grows(
        plant, params, free_plant, nominal_margins, axis):
    m = nominal_margins[axis]
    unclipped = replace(params, torque_limit=(1e3, 1e3))
    command = np.zeros(2)
    command[1 - axis] = 1e-5       # beam y excites apm_az, beam x apm_el
    growth, radius = {}, {}
    for offset in (-1.0, 1.0):
        gain = np.ones(2)
        gain[axis] = 10 ** ((m.gain_margin.margin + offset) / 20)
        r = simulate(plant, unclipped, 60.0, command=command, acs=None, gain=gain,
                     dp=free_plant)
        growth[offset] = oscillation_growth(r, axis, 20.0)
        radius[offset] = spectral_radius(closed_loop(free_plant, params, gain))
    assert growth[-1.0] < 0.7 and radius[-1.0] < 1.0
    assert growth[1.0] > 5.0 and radius[1.0] > 1.0
    # the loop goes unstable at the phase crossover, for apm_az at its boom resonance
    gain = np.ones(2)
    gain[axis] = 10 ** ((m.gain_margin.margin + 1.0) / 20)
    eigenvalues = np.linalg.eigvals(closed_loop(free_plant, params, gain).A)
    unstable = eigenvalues[(np.abs(eigenvalues) > 1.0) & (np.abs(eigenvalues - 1.0) > 1e-7)]
    assert unstable.size == 2      # one complex pair
    frequency = np.abs(np.angle(unstable)) / params.period
    assert np.all(np.abs(frequency - m.gain_margin.frequency) < 0.1 * m.gain_margin.frequency)
    if axis == 0:
        assert np.all((frequency > m.boom.band[0] * 0.99) & (frequency < m.boom.band[1] * 1.01))


def test_the_closed_loop_is_stable_with_the_nominal_gain_body_free_and_with_the_acs(
        plant, params, free_plant):
    assert spectral_radius(closed_loop(free_plant, params)) < 1.0
    acs = discrete_plant(plant, params.period, AcsPd())
    assert spectral_radius(closed_loop(acs, params)) < 1.0


@pytest.mark.parametrize('beam_axis', [0, 1])
def test_a_0_05_deg_command_step_settles_within_5_percent_in_4_s(plant, params, beam_axis):
    step = 0.05 * DEG
    command = np.zeros(2)
    command[beam_axis] = step
    r = simulate(plant, params, 15.0, command=command, acs=AcsPd())
    metrics = step_metrics(r.time, r.beam[:, beam_axis], step, tolerance=0.05)
    assert metrics.settling_time <= design.SETTLING_TARGET, metrics
    assert metrics.overshoot < 0.10 and metrics.final_error < 0.01, metrics
    other = 1 - beam_axis
    assert np.max(np.abs(r.beam[:, other])) < 0.01 * step     # the axes do not cross-couple
    assert not r.saturated.any()


@pytest.mark.parametrize('body_axis', [0, 1, 2])
@pytest.mark.parametrize('acs', [AcsPd(), None], ids=['acs_pd', 'free_body'])
def test_a_1_n_m_0_4_s_body_torque_keeps_the_beam_error_within_0_015_deg(
        plant, params, body_axis, acs):
    torque = np.zeros(3)
    torque[body_axis] = 1.0
    r = simulate(plant, params, 60.0, disturbance=torque, disturbance_duration=0.4, acs=acs)
    assert np.max(np.abs(r.error)) < 0.015 * DEG
    without = simulate(plant, params, 60.0, disturbance=torque, acs=acs, gain=(0.0, 0.0))
    if body_axis < 2:     # about x and y the body turns the beam; the ADCS takes most out
        assert np.max(np.abs(r.error)) < 0.5 * np.max(np.abs(without.error))


def test_a_table3_variant_has_the_eq_22_to_24_coefficients_of_its_boom_parameters(data):
    case = design.TABLE3[1]
    plant = design.plant_from_data(design.boom_variant(data, case))
    boom = plant.assembly.boom
    sub = plant.params.subreflector
    i_as = np.diag(boom.I_AS)
    # docs/MODEL.md: Omega_AS = I_AS Phi'_AS (balanced subreflector); K_E = K_B (gamma Phi_AS +
    # Phi'_AS) per drive axis; damping zeta
    np.testing.assert_allclose(np.diag(boom.Omega_AS), i_as * case.slope, rtol=1e-12)
    per_axis = sub.gamma * case.displacement + case.slope
    np.testing.assert_allclose(boom.K_E, sub.drive_ratio * per_axis, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(sub.zeta, [case.zeta, case.zeta])
    assert boom_pole(plant, 0)[2] == pytest.approx(case.zeta, rel=0.1)


def test_the_table3_cases_change_the_loop_at_the_boom_resonance_within_the_margin(
        data, params, nominal_margins):
    before = ETS6.read_bytes()
    rows = {(r.case, r.axis): r for r in design.table3(data, params, cases=design.TABLE3[:3])}
    assert ETS6.read_bytes() == before            # varied in memory, never in the file
    for axis, m in zip(('apm_az', 'apm_el'), nominal_margins):
        nominal = rows['nominal', axis]
        assert nominal.margin_db == pytest.approx(m.boom.margin, abs=0.01)
        worst, test = rows['worst case', axis], rows['test data', axis]
        # less damping and a larger slope: a larger resonance; more damping: a smaller one
        assert worst.resonance_change_db > 3.0 and worst.change_db > 0
        assert test.resonance_change_db < 0
        assert worst.margin_db >= design.GAIN_MARGIN_TARGET


def test_the_design_command_prints_the_margins_of_both_axes(capsys):
    assert design_cli.main(['--no-table3', '--no-performance']) == 0
    out = capsys.readouterr().out
    assert out.count('| free body | apm_') == 2 and out.count('| ACS PD | apm_') == 2


def test_the_design_command_reports_a_bad_plant_file_without_a_traceback(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('apcs_plant: 1\n')
    assert design_cli.main(['--plant', str(bad), '--no-table3', '--no-performance']) == 2
    assert 'bad.yaml' in capsys.readouterr().err
