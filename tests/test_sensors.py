"""The sensor models (pure core, no ROS), each behaviour against an independent reference:
analytic truths (ramps, constants), NumPy's own generator, SciPy's rotations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from apcs_common.errors import ConfigurationError
from apcs_sensors.attitude import euler_321
from apcs_sensors.errors import MeasurementError, ParameterError
from apcs_sensors.history import TruthHistory
from apcs_sensors.kinds import DEG, KINDS, kind_named
from apcs_sensors.model import Fault, SensorModel
from apcs_sensors.params import SensorParams, flat_values, params_from_values

MS = 1_000_000  # ns


def ideal(**kwargs) -> SensorParams:
    """A 2-axis sensor with a 10 ms period and no error unless given."""
    kwargs.setdefault('name', 'test')
    kwargs.setdefault('size', 2)
    kwargs.setdefault('period', 0.01)
    return SensorParams(**kwargs)


def run(params: SensorParams, truth, duration_ms: int, truth_ms: int = 1):
    """Feed truth(t [s]) every ``truth_ms`` from 0 to duration; return (ticks [ns], values)."""
    model = SensorModel(params)
    out = []
    for t_ns in range(0, duration_ms * MS + 1, truth_ms * MS):
        out += model.receive(t_ns, truth(t_ns / 1e9))
    return np.array([m.t_ns for m in out]), np.array([m.value for m in out]), out


def constant(*values):
    return lambda t: np.array(values, dtype=float)


# --- lock-step ticks -------------------------------------------------------------------------

def test_one_output_per_tick_stamped_with_the_tick_and_none_between_ticks():
    ticks, values, _ = run(ideal(), constant(1.0, 2.0), duration_ms=100)
    np.testing.assert_array_equal(ticks, np.arange(0, 101, 10) * MS)
    np.testing.assert_array_equal(values, np.tile([1.0, 2.0], (11, 1)))


def test_a_tick_is_answered_only_once_its_truth_has_arrived():
    model = SensorModel(ideal())
    assert [m.t_ns for m in model.receive(0, [0.0, 0.0])] == [0]
    for t_ms in range(1, 10):
        assert model.receive(t_ms * MS, [0.0, 0.0]) == []
    assert [m.t_ns for m in model.receive(10 * MS, [0.0, 0.0])] == [10 * MS]


def test_stamps_older_than_the_last_tick_and_repeated_ticks_are_ignored():
    model = SensorModel(ideal())
    model.receive(0, [0.0, 0.0])
    model.receive(10 * MS, [1.0, 1.0])
    assert model.receive(5 * MS, [9.0, 9.0]) == []
    assert model.receive(10 * MS, [9.0, 9.0]) == []
    (m,) = model.receive(20 * MS, [2.0, 2.0])
    np.testing.assert_array_equal(m.value, [2.0, 2.0])


def test_a_tick_measured_twice_or_off_the_grid_is_refused():
    model = SensorModel(ideal())
    model.receive(0, [0.0, 0.0])
    with pytest.raises(MeasurementError, match='not after the last output'):
        model.measure(0)
    with pytest.raises(MeasurementError, match='not a tick'):
        model.measure(15 * MS)


def test_truth_of_the_wrong_size_is_refused_with_the_sensor_and_stamp():
    model = SensorModel(ideal(name='rf'))
    with pytest.raises(MeasurementError, match=r'rf: truth stamped 0.010000 s has shape \(3,\)'):
        model.receive(10 * MS, [0.0, 0.0, 0.0])


# --- latency ----------------------------------------------------------------------------------

@pytest.mark.parametrize('latency_ms', [0.0, 1.0, 3.5, 10.0, 27.25])
def test_latency_on_a_truth_ramp_gives_the_ramp_delayed(latency_ms):
    a, b = np.array([0.1, -0.2]), np.array([2.0, -0.5])
    params = ideal(latency=latency_ms / 1e3)
    ticks, values, _ = run(params, lambda t: a + b * t, duration_ms=200)
    delayed = np.maximum(ticks / 1e9 - latency_ms / 1e3, 0.0)  # before t = 0: the first sample
    np.testing.assert_allclose(values, a + b * delayed[:, None], rtol=0, atol=1e-14)


def test_latency_interpolates_between_truth_samples_coarser_than_the_period():
    # truth every 10 ms = the period, latency 4 ms: 60 % of the way from t - 10 ms to t
    params = ideal(latency=0.004)
    ticks, values, _ = run(params, lambda t: np.array([t * t, 1.0]), 50, truth_ms=10)
    t = ticks / 1e9
    expected = np.where(t >= 0.01, 0.4 * (t - 0.01) ** 2 + 0.6 * t ** 2, 0.0)
    np.testing.assert_allclose(values[:, 0], expected, rtol=0, atol=1e-15)


def test_the_truth_history_stays_bounded_by_what_the_latency_needs():
    params = ideal(latency=0.025)
    model = SensorModel(params)
    lengths = []
    for t_ms in range(0, 2001):
        model.receive(t_ms * MS, [t_ms, 0.0])
        lengths.append(model.history_length)
    # 25 ms of 1 ms samples behind the next target plus one period: at most about 37
    assert max(lengths) <= 25 + 10 + 2


def test_the_history_holds_the_first_sample_interpolates_and_refuses_to_extrapolate():
    history = TruthHistory(1)
    history.add(10, [1.0])
    history.add(30, [3.0])
    assert not history.add(30, [99.0])
    np.testing.assert_array_equal(history.at(0), [1.0])
    np.testing.assert_array_equal(history.at(25), [2.5])
    with pytest.raises(MeasurementError, match='does not extrapolate'):
        history.at(31)


# --- error chain --------------------------------------------------------------------------------

def test_the_scale_factor_multiplies_the_truth_by_one_plus_the_error():
    _, values, _ = run(ideal(scale_factor=[0.01, -0.2]), constant(2.0, -3.0), 30)
    np.testing.assert_allclose(values, np.tile([2.02, -2.4], (4, 1)), rtol=1e-15)


def test_the_bias_adds_per_axis_after_the_scale_factor():
    _, values, _ = run(ideal(scale_factor=0.1, bias=[0.5, -1.0]), constant(2.0, 3.0), 30)
    np.testing.assert_allclose(values, np.tile([2.7, 2.3], (4, 1)), rtol=1e-15)


def test_outputs_saturate_at_plus_minus_the_range_per_axis():
    params = ideal(range=[1.0, 0.5])
    _, values, _ = run(params, lambda t: np.array([100 * t - 1.5, 0.2]), 30)
    np.testing.assert_array_equal(values[:, 0], [-1.0, -0.5, 0.5, 1.0])
    np.testing.assert_array_equal(values[:, 1], [0.2] * 4)


def test_quantisation_rounds_to_the_nearest_multiple_of_the_step_per_axis():
    truth = np.linspace(-1.0, 1.0, 2001)
    model = SensorModel(ideal(size=1, period=1e-3, quantization=0.03))
    values = np.array([model.receive(i * MS, [x])[0].value[0] for i, x in enumerate(truth)])
    steps = values / 0.03
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    assert np.max(np.abs(values - truth)) <= 0.015 + 1e-12
    np.testing.assert_allclose(values[[0, 1000, 2000]], [-0.99, 0.0, 0.99], atol=1e-15)


def test_an_axis_with_zero_quantisation_step_is_not_quantised():
    _, values, _ = run(ideal(quantization=[0.1, 0.0]), constant(0.26, 0.26), 0)
    np.testing.assert_allclose(values, [[0.3, 0.26]], rtol=1e-15)


def test_saturation_comes_before_quantisation_so_the_output_can_exceed_the_range_by_half_a_step():
    _, values, _ = run(ideal(range=0.26, quantization=0.1), constant(5.0, -5.0), 0)
    np.testing.assert_allclose(values, [[0.3, -0.3]], rtol=1e-15)


def test_noise_has_the_configured_mean_and_standard_deviation_per_axis():
    sigma = np.array([1e-3, 3e-2, 0.0])
    n = 20_000
    model = SensorModel(SensorParams(name='noise', size=3, period=0.001, noise=sigma, seed=7))
    truth = np.array([0.5, -1.0, 2.0])
    values = np.array([model.receive(i * MS, truth)[0].value for i in range(n)])
    error = values - truth
    # mean within 4 standard errors; std within 4 standard errors of the std (sigma/sqrt(2n))
    assert np.all(np.abs(error[:, :2].mean(axis=0)) < 4 * sigma[:2] / math.sqrt(n))
    np.testing.assert_allclose(error[:, :2].std(axis=0), sigma[:2], rtol=4 / math.sqrt(2 * n))
    assert abs(np.corrcoef(error[:, 0], error[:, 1])[0, 1]) < 4 / math.sqrt(n)
    np.testing.assert_array_equal(error[:, 2], 0.0)


def test_the_nth_output_uses_the_nth_draw_of_default_rng_of_the_seed():
    sigma = np.array([2.0, 0.5])
    _, values, _ = run(ideal(noise=sigma, seed=123), constant(0.0, 0.0), 990)
    draws = np.random.default_rng(123).standard_normal((len(values), 2))
    np.testing.assert_array_equal(values, sigma * draws)


def test_the_same_seed_gives_the_same_output_and_another_seed_another():
    params = ideal(noise=0.1, quantization=1e-3, seed=42)
    ramp = lambda t: np.array([t, -t])  # noqa: E731
    _, first, _ = run(params, ramp, 500)
    _, again, _ = run(params, ramp, 500)
    _, other, _ = run(ideal(noise=0.1, quantization=1e-3, seed=43), ramp, 500)
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first, other)


def test_the_noise_sequence_does_not_depend_on_the_truth_rate_or_on_faults():
    params = ideal(noise=0.1, seed=5)
    _, base, _ = run(params, constant(0.0, 0.0), 300)
    _, coarse, _ = run(params, constant(0.0, 0.0), 300, truth_ms=10)
    _, faulty, _ = run(ideal(noise=0.1, seed=5, dropout=(0.05, 0.1)), constant(0.0, 0.0), 300)
    np.testing.assert_array_equal(base, coarse)
    np.testing.assert_array_equal(faulty[11:], base[11:])


# --- faults -----------------------------------------------------------------------------------

def test_a_stuck_sensor_repeats_its_last_output_before_the_fault_time():
    params = ideal(stuck_at=0.055)
    ticks, values, out = run(params, lambda t: np.array([t, 2 * t]), 100)
    t = ticks / 1e9
    healthy = t < 0.055
    np.testing.assert_allclose(values[healthy], np.c_[t, 2 * t][healthy], atol=1e-15)
    np.testing.assert_allclose(values[~healthy], np.tile([0.05, 0.1], (5, 1)), atol=1e-15)
    assert [Fault.STUCK in m.faults for m in out] == list(~healthy)


def test_a_sensor_stuck_from_the_start_repeats_its_first_output():
    _, values, _ = run(ideal(stuck_at=0.0), lambda t: np.array([1 + t, 1 - t]), 50)
    np.testing.assert_array_equal(values, np.tile([1.0, 1.0], (6, 1)))


def test_a_dropout_publishes_nan_on_every_tick_between_its_start_and_end():
    params = ideal(dropout=(0.02, 0.05))
    ticks, values, out = run(params, lambda t: np.array([t, 1.0]), 80)
    inside = (ticks >= 20 * MS) & (ticks < 50 * MS)
    assert len(ticks) == 9
    assert np.isnan(values[inside]).all()
    np.testing.assert_allclose(values[~inside, 0], ticks[~inside] / 1e9, atol=1e-15)
    assert [Fault.DROPOUT in m.faults for m in out] == list(inside)


def test_a_dropout_over_a_stuck_sensor_ends_on_the_stuck_value():
    params = ideal(stuck_at=0.01, dropout=(0.02, 0.04))
    _, values, _ = run(params, lambda t: np.array([t, t]), 60)
    assert np.isnan(values[2:4]).all()
    np.testing.assert_allclose(values[[1, 4, 5, 6]], np.zeros((4, 2)), atol=1e-15)


def test_a_bias_step_adds_to_the_bias_from_its_time_on():
    params = ideal(bias=[0.1, 0.0], bias_step_time=0.03, bias_step=[0.5, -0.25])
    ticks, values, _ = run(params, constant(1.0, 1.0), 60)
    after = ticks >= 30 * MS
    np.testing.assert_allclose(values[~after], np.tile([1.1, 1.0], (3, 1)), rtol=1e-15)
    np.testing.assert_allclose(values[after], np.tile([1.6, 0.75], (4, 1)), rtol=1e-15)


def test_changed_marks_exactly_the_ticks_where_the_active_faults_change():
    params = ideal(dropout=(0.02, 0.04), bias_step_time=0.03, bias_step=1.0)
    _, _, out = run(params, constant(0.0, 0.0), 60)
    assert [m.t_ns // MS for m in out if m.changed] == [20, 30, 40]
    assert out[3].faults == {Fault.DROPOUT, Fault.BIAS_STEP}
    assert out[4].faults == {Fault.BIAS_STEP}


# --- earth sensor angles ------------------------------------------------------------------------

def test_earth_sensor_angles_are_the_3_2_1_euler_angles_of_scipy():
    rng = np.random.default_rng(0)
    quats = Rotation.random(200, random_state=1).as_quat()  # x, y, z, w
    quats = np.vstack([quats, 1e-3 * rng.standard_normal((50, 4)) + [0, 0, 0, 1]])
    for q in quats:
        yaw, pitch, roll = Rotation.from_quat(q).as_euler('ZYX')
        np.testing.assert_allclose(euler_321(q), [roll, pitch, yaw], atol=1e-12)
        np.testing.assert_allclose(euler_321(-3.0 * q), [roll, pitch, yaw], atol=1e-12)


def test_earth_sensor_angles_of_a_small_rotation_are_the_rotation_vector():
    theta = np.array([1e-4, -2e-4, 3e-4])
    q = Rotation.from_rotvec(theta).as_quat()
    np.testing.assert_allclose(euler_321(q), theta, rtol=1e-3)


def test_a_zero_quaternion_gives_nan_angles():
    assert np.isnan(euler_321([0.0, 0.0, 0.0, 0.0])).all()


# --- the ETS-VI defaults ------------------------------------------------------------------------

def test_the_ets6_defaults_have_the_stated_periods_and_noise_levels():
    period = {name: kind.defaults.period for name, kind in KINDS.items()}
    assert period == {'earth': 0.1, 'gyro': 0.01, 'rf': 0.01, 'apm': 0.01}
    assert 0.01 * DEG <= KINDS['earth'].defaults.noise[0] <= 0.03 * DEG
    assert KINDS['gyro'].defaults.noise == (1e-5,) * 3
    assert KINDS['rf'].defaults.noise == pytest.approx((1e-4 * DEG,) * 2)
    assert KINDS['apm'].defaults.quantization == pytest.approx((1.2e-5,) * 2, rel=0.01)
    assert [kind.size for kind in KINDS.values()] == [3, 3, 2, 2]


def test_the_default_rf_sensor_saturates_at_0_1_deg():
    model = SensorModel(KINDS['rf'].defaults)
    (m,) = model.receive(0, [1.0 * DEG, -0.05 * DEG])
    # inside the range: within 5 sigma of the noise (1e-4 deg)
    np.testing.assert_allclose(m.value, [0.1 * DEG, -0.05 * DEG], rtol=0, atol=5e-4 * DEG)
    assert m.value[0] <= 0.1 * DEG * (1 + 1e-12)


def test_an_unknown_sensor_kind_is_refused_with_the_known_ones():
    with pytest.raises(ParameterError, match=r"unknown sensor 'sun'.*'earth', 'gyro'"):
        kind_named('sun')


# --- configuration ------------------------------------------------------------------------------

@pytest.mark.parametrize('field, value, expected', [
    ('period', -0.01, r'test.period = -0.01: expected a finite time > 0 \[s\]'),
    ('period', 0.0, r'test.period = 0.0: expected a finite time > 0'),
    ('period', math.nan, r'test.period = nan: expected a finite time > 0'),
    ('period', 1e-12, r'test.period = 1e-12: expected at least 1 ns'),
    ('latency', -1e-3, r'test.latency = -0.001: expected a finite time >= 0'),
    ('latency', math.inf, r'test.latency = inf: expected a finite time >= 0'),
    ('noise', [1e-3, -1e-3], r'test.noise = \[0.001, -0.001\]: expected 2 values finite >= 0'),
    ('noise', [1e-3, math.nan], r'test.noise = \[0.001, nan\]: expected 2 values finite >= 0'),
    ('noise', [1e-3, 1e-3, 1e-3], r'test.noise = \[0.001, 0.001, 0.001\]: expected 2 values'),
    ('noise', 'big', r"test.noise = 'big': expected 2 values"),
    ('bias', [0.0, math.inf], r'test.bias = \[0.0, inf\]: expected 2 values finite'),
    ('scale_factor', -1.0, r'test.scale_factor = \[-1.0, -1.0\]: expected 2 values finite > -1'),
    ('quantization', -1e-6,
     r'test.quantization = \[-1e-06, -1e-06\]: expected 2 values finite >= 0'),
    ('range', 0.0, r'test.range = \[0.0, 0.0\]: expected 2 values > 0 \(inf = no limit\)'),
    ('range', math.nan, r'test.range = \[nan, nan\]: expected 2 values > 0'),
    ('seed', -1, r'test.seed = -1: expected an integer >= 0'),
    ('seed', 1.5, r'test.seed = 1.5: expected an integer >= 0'),
    ('stuck_at', -0.5, r'test.stuck_at = -0.5: expected a finite time >= 0 \[s\] or None'),
    ('dropout', (0.3, 0.2),
     r'test.dropout = \[0.3, 0.2\]: expected None \(never\) or \(start, end\)'),
    ('dropout', (0.3,), r'test.dropout = \(0.3,\): expected None'),
    ('bias_step_time', math.nan, r'test.bias_step_time = nan: expected a finite time >= 0'),
])
def test_a_bad_configuration_is_refused_naming_the_parameter_value_and_expectation(
        field, value, expected):
    with pytest.raises(ParameterError, match=expected) as caught:
        ideal(**{field: value})
    assert isinstance(caught.value, ValueError) and isinstance(caught.value, ConfigurationError)


def test_flat_values_use_minus_one_and_the_empty_list_for_never():
    params = params_from_values(ideal(), {'stuck_at': -1, 'dropout': [], 'bias_step_time': -1.0,
                                          'noise': [0, 1], 'period': 1, 'seed': 3})
    assert (params.stuck_at, params.dropout, params.bias_step_time) == (None, None, None)
    assert params.noise == (0.0, 1.0) and params.period == 1.0 and params.seed == 3
    flat = params_from_values(ideal(), {'stuck_at': 2, 'dropout': [1, math.inf]})
    assert flat.stuck_at == 2.0 and flat.dropout == (1.0, math.inf)


def test_flat_values_refuse_unknown_names_and_negative_times_other_than_minus_one():
    with pytest.raises(ParameterError, match=r"test: unknown parameters \['nosie'\]"):
        params_from_values(ideal(), {'nosie': 0.0})
    with pytest.raises(ParameterError, match=r'test.stuck_at = -2: expected .* or -1 for never'):
        params_from_values(ideal(), {'stuck_at': -2})


@pytest.mark.parametrize('name', list(KINDS))
def test_each_kinds_defaults_survive_the_round_trip_through_flat_values(name):
    defaults = KINDS[name].defaults
    assert params_from_values(defaults, flat_values(defaults)) == defaults


def array_reference(params: SensorParams, samples):
    """The module docstring's steps 1-7 on NumPy arrays, per tick, one draw of ``size``
    normals per tick: an independent implementation of the model, for bit-for-bit checks."""
    rng = np.random.default_rng(params.seed)
    gain, bias = 1.0 + np.array(params.scale_factor), np.array(params.bias)
    sigma, high, q = np.array(params.noise), np.array(params.range), np.array(params.quantization)
    times = [t for t, _ in samples]
    values = [np.array(v, dtype=float) for _, v in samples]
    out, last, stuck = [], None, None
    for t in times:
        if t % params.period_ns:
            continue
        s = t - params.latency_ns
        i = int(np.searchsorted(times, s))
        if i < len(times) and times[i] == s:
            truth = values[i]
        elif i == 0:
            truth = values[0]
        else:
            w = (s - times[i - 1]) / (times[i] - times[i - 1])
            truth = values[i - 1] + w * (values[i] - values[i - 1])
        y = gain * truth + bias
        if params.bias_step_time_ns is not None and t >= params.bias_step_time_ns:
            y = y + np.array(params.bias_step)
        y = y + sigma * rng.standard_normal(params.size)
        y = np.minimum(np.maximum(y, -high), high)
        y = np.where(q > 0, q * np.rint(y / np.where(q > 0, q, 1.0)), y)
        if params.stuck_at_ns is not None and t >= params.stuck_at_ns:
            stuck = (y if last is None else last) if stuck is None else stuck
            y = stuck.copy()
        last = y
        if params.dropout_ns is not None and params.dropout_ns[0] <= t < params.dropout_ns[1]:
            y = np.full(params.size, np.nan)
        out.append((t, y))
    return out


@pytest.mark.parametrize('seed', range(12))
def test_the_float_model_equals_an_array_implementation_bit_for_bit(seed):
    rng = np.random.default_rng(100 + seed)
    size = int(rng.integers(1, 4))
    period = [0.01, 0.02, 0.1][seed % 3]
    params = SensorParams(
        name='random', size=size, period=period, latency=[0.0, 0.003, 0.1][seed % 3],
        noise=tuple(rng.uniform(0, 0.01, size)), bias=tuple(rng.uniform(-0.01, 0.01, size)),
        scale_factor=tuple(rng.uniform(-0.1, 0.1, size)),
        quantization=tuple(rng.choice([0.0, 1e-3, 3e-4], size)),
        range=tuple(rng.choice([0.05, 0.5, math.inf], size)), seed=seed,
        stuck_at=0.6 if seed % 4 == 1 else None,
        dropout=(0.3, 0.45) if seed % 4 == 2 else None,
        bias_step_time=0.25 if seed % 4 == 3 else None,
        bias_step=tuple(rng.uniform(-0.02, 0.02, size)))
    samples = [(k * MS, tuple(rng.normal(0, 0.05, size))) for k in range(0, 1001)]
    samples[500] = (samples[500][0], (-0.0,) * size)            # signed zeros stay signed
    model = SensorModel(params)
    got = [m for t, v in samples for m in model.receive(t, v)]
    expected = array_reference(params, samples)
    assert [m.t_ns for m in got] == [t for t, _ in expected]
    for m, (_, y) in zip(got, expected):
        assert np.array(m.value).tobytes() == y.tobytes(), (m.t_ns, m.value, y)
