"""The ECSS-E-ST-60-10C pointing indices against analytic signals, the settled-interval rule on
a synthetic step, the budget file, and the report's number formatting (no ROS, no bag)."""

import math
from pathlib import Path

import numpy as np
import pytest

from apcs_bags.analyze import analyse
from apcs_bags.budget import PAPER, Budget, BudgetError, load_budget, parse_budget
from apcs_bags.ecss import Windows, indices, settled_intervals
from apcs_bags.pointing import Series
from apcs_common import fmt

REPO = Path(__file__).resolve().parents[1]
DT = 0.01                       # [s]
C, A, R, B = 1e-3, 2e-3, 1e-5, -5e-4    # offset [deg], amplitude [deg], ramp [deg/s], y [deg]
F = 0.5                         # [Hz]: a period of 2 s, 200 samples


def sine_offset_ramp(duration=60.0):
    """x = C + A sin(2 pi F t) + R t, y = B, sampled every DT from 0 to ``duration``."""
    time = np.arange(int(round(duration / DT)) + 1) * DT
    error = np.column_stack([C + A * np.sin(2 * np.pi * F * time) + R * time,
                             np.full(time.size, B)])
    return time, error


def test_the_indices_of_a_sine_plus_offset_plus_ramp_have_their_closed_forms():
    time, error = sine_offset_ramp()
    windows = Windows(mean_s=10.0, relative_s=2.0, drift_separation_s=20.0)
    found = indices(time, error, [(0.0, time[-1])], windows)
    n_mean, n_rel = 1000, 200
    # APE: the last crest before the end (t = 58.5 s) adds the ramp to the offset and amplitude
    ape_x = C + A + R * 58.5
    # MPE: whole periods average the sine out; the ramp's mean over a window is its value at
    # the window's middle sample, largest for the last window (ending on the last sample, 60 s)
    mpe_x = C + R * (60.0 - (n_mean - 1) * DT / 2)
    # RPE: a window ending on a crest: the amplitude plus the ramp from the middle to the end
    rpe_x = A + R * (n_rel - 1) * DT / 2
    # PDE: the means of two windows 20 s apart differ by the ramp over 20 s
    pde_x = R * 20.0
    expected = {'ape': (ape_x, abs(B), math.hypot(ape_x, B)),
                'mpe': (mpe_x, abs(B), math.hypot(mpe_x, B)),
                'rpe': (rpe_x, 0.0, rpe_x),
                'pde': (pde_x, 0.0, pde_x)}
    for index, (x, y, norm) in expected.items():
        got = [found[index][axis].value for axis in ('x', 'y', 'norm')]
        np.testing.assert_allclose(got, [x, y, norm], rtol=1e-9, atol=1e-15, err_msg=index)
    np.testing.assert_allclose(found['ape']['x'].at_s, 58.5, atol=DT / 2)
    np.testing.assert_allclose(found['mpe']['x'].at_s, 60.0 - (n_mean - 1) * DT,
                               atol=DT / 2)


def test_windows_stay_inside_one_observation_interval():
    time, error = sine_offset_ramp()
    # a spike of 0.1 deg at 30 s, in the excluded span: fifty times the largest value elsewhere
    error[np.argmin(np.abs(time - 30.0)), 0] = 0.1
    windows = Windows(mean_s=10.0, relative_s=2.0, drift_separation_s=20.0)
    # two intervals of 25 s: a 10 s window fits in each, a PDE pair 20 s apart in neither
    found = indices(time, error, [(0.0, 25.0), (35.0, 60.0)], windows)
    assert found['pde']['x'].value is None and found['pde']['norm'].at_s is None
    np.testing.assert_allclose(found['mpe']['x'].value, C + R * (60.0 - 999 * DT / 2),
                               rtol=1e-9)
    # nothing of the excluded 25-35 s: not the spike, not the RPE it would make; the APE is
    # the last crest's, as without the spike
    np.testing.assert_allclose(found['ape']['x'].value, C + A + R * 58.5, rtol=1e-9)
    assert not 25.0 <= found['ape']['x'].at_s < 35.0
    np.testing.assert_allclose(found['rpe']['x'].value, A + R * 199 * DT / 2, rtol=1e-9)
    everything = indices(time, error, [(0.0, 60.0)], windows)      # the spike, when kept
    assert everything['ape']['x'].value == 0.1 and everything['rpe']['x'].value > 0.09
    found = indices(time, error, [(0.0, 5.0)], windows)     # shorter than the mean window
    assert found['mpe']['norm'].value is None and found['ape']['norm'].value is not None


def test_settled_intervals_remove_each_transient_and_keep_the_rest():
    assert settled_intervals(0.0, 40.0, [(1.0, 3.75)]) == [(0.0, 1.0), (3.75, 40.0)]
    assert settled_intervals(0.0, 40.0, [(5.0, 10.0), (1.0, 2.0)]) == [
        (0.0, 1.0), (2.0, 5.0), (10.0, 40.0)]
    assert settled_intervals(0.0, 40.0, [(0.0, 40.0)]) == []
    assert settled_intervals(0.0, 40.0, [(30.0, 50.0)]) == [(0.0, 30.0)]


def step_run(size_deg=0.05, tau=0.5, step_at=2.0, duration=20.0):
    """A first-order beam response to a command step on x: the error decays as exp(-t/tau)."""
    time = np.arange(int(round(duration / DT)) + 1) * DT
    command = np.where(time >= step_at, math.radians(size_deg), 0.0)
    beam = np.where(time >= step_at,
                    math.radians(size_deg) * (1 - np.exp(-(time - step_at) / tau)), 0.0)
    zeros = np.zeros(time.size)
    return {'beam': Series(time, np.column_stack([beam, zeros])),
            'command': Series(time, np.column_stack([command, zeros])),
            'disturbance': Series(time, np.zeros((time.size, 3))),
            'modes': None, 'mode_labels': []}


def test_a_step_is_excluded_until_it_has_settled_to_5_percent():
    size, tau, step_at = 0.05, 0.5, 2.0
    figures = analyse(step_run(size, tau, step_at))
    settle = tau * math.log(20)             # the error of 1 - exp(-t/tau) is 5 % at tau ln 20
    (first, second), = [figures['observation']['intervals_s']]
    np.testing.assert_allclose(first, [0.0, step_at], atol=1e-12)
    np.testing.assert_allclose(second, [step_at + settle, 20.0], atol=DT)
    # on what is left, the error is at most the 5 % band, reached at the settling instant
    ape = figures['ecss']['total']['ape']['norm']
    np.testing.assert_allclose(ape['value_deg'], 0.05 * size, rtol=DT / tau)
    np.testing.assert_allclose(ape['at_s'], step_at + settle, atol=DT)
    # the 1 s stability is the decay over the first settled second, not the whole step
    expected = 0.05 * size * (1 - math.exp(-1.0 / tau))
    np.testing.assert_allclose(figures['pointing']['stability_1s_deg'], expected,
                               rtol=2 * DT / tau)
    assert figures['pointing']['peak_deg'] > 0.9 * size      # the whole run still has it


def test_the_verdict_compares_each_index_with_its_bound():
    figures = analyse(step_run())
    ape = figures['ecss']['total']['ape']['norm']['value_deg']
    rows = {v['budget']: v for v in figures['verdict']}
    assert rows['total']['met'] is (ape <= 0.015) and rows['total']['measured_deg'] == ape
    assert rows['adcs_control']['met'] is (ape <= 0.002)
    # the reflector share needs the plant file: not evaluated rather than guessed
    assert rows['main_reflector']['met'] is None
    assert rows['main_reflector']['not_evaluated'] == 'needs --plant'


def test_the_default_budget_file_holds_the_papers_budgets():
    assert load_budget(REPO / 'ros2_ws/config/budgets/ets6.yaml').windows == PAPER.windows
    read = load_budget(REPO / 'ros2_ws/config/budgets/ets6.yaml').budgets
    assert [(b.name, b.contributor, b.index, b.axis, b.bound_deg) for b in read] == [
        (b.name, b.contributor, b.index, b.axis, b.bound_deg) for b in PAPER.budgets]


@pytest.mark.parametrize('data, names', [
    ({'apcs_budget': 1, 'budgets': {'t': {'contributor': 'total', 'index': 'ape',
                                          'bound_deg': -0.01}}}, ('budgets.t.bound_deg', '-0.01')),
    ({'apcs_budget': 1, 'budgets': {'t': {'contributor': 'total', 'index': 'ape',
                                          'bound_deg': '0.01'}}}, ('bound_deg', "'0.01'", 'text')),
    ({'apcs_budget': 1, 'budgets': {'t': {'contributor': 'total', 'index': 'ape',
                                          'bound_deg': 0.01, 'bund': 1}}}, ('budgets.t.bund',)),
    ({'apcs_budget': 1, 'windows': {'mean_s': 0}, 'budgets': {'t': {
        'contributor': 'total', 'index': 'ape', 'bound_deg': 0.01}}}, ('windows.mean_s', '0')),
    ({'apcs_budget': 1, 'budgets': {'t': {'contributor': 'sun', 'index': 'ape',
                                          'bound_deg': 0.01}}}, ('contributor', "'sun'")),
    ({'apcs_budget': 2, 'budgets': {}}, ('apcs_budget', '2')),
])
def test_a_bad_budget_is_one_line_naming_the_key_and_the_value(data, names):
    with pytest.raises(BudgetError) as error:
        parse_budget(data, 'b.yaml')
    message = str(error.value)
    assert '\n' not in message and message.startswith('b.yaml: ')
    for name in names:
        assert name in message


def test_a_budget_is_met_up_to_its_bound_and_unknown_without_a_value():
    budget = Budget('b', 'total', 'ape', 0.002)
    assert budget.met(0.002) is True and budget.met(0.0020001) is False
    assert budget.met(None) is None


def test_numbers_are_written_to_their_meaning():
    # the figures of issue 14, as the reports printed them before
    assert fmt.seconds(1.8400000000000003, 0.01) == '1.84 s'
    assert fmt.seconds(2.7500000000000004, 0.01) == '2.75 s'
    assert fmt.percent(2.899644782538968) == '2.90 %' and fmt.percent(12.34) == '12.3 %'
    assert fmt.deg(-9.838561215776837e-05) == '-9.84e-05 deg'
    assert fmt.deg(0.004507559998619509) == '0.00451 deg'
    assert fmt.verdict(True) == 'met' and fmt.verdict(False) == 'NOT met'
    assert fmt.deg(None) == fmt.seconds(float('nan')) == fmt.verdict(None) == 'n/a'
    assert fmt.seconds(3.0, 0.001) == '3.000 s' and fmt.seconds(7.0, 1.0) == '7 s'


def test_a_written_number_reads_back_within_its_significant_digits():
    rng = np.random.default_rng(14)
    values = np.concatenate([10.0 ** rng.uniform(-9, 8, 300), -10.0 ** rng.uniform(-9, 8, 50)])
    for value in values:
        for digits in (3, 4):
            text = fmt.number(value, digits=digits)
            scientific = 'e' in text
            kept = min(digits, 3) if scientific else digits
            relative = 0.5 * 10.0 ** (1 - kept)        # half a unit in the last digit kept
            assert abs(float(text) - value) <= relative * abs(value), (value, text)
            assert scientific == (abs(value) < 1e-3 or abs(value) >= 1e4)


def test_a_budget_whose_windows_do_not_fit_the_run_is_not_evaluated_rather_than_met():
    from apcs_bags.budget import BudgetFile
    budgets = BudgetFile(Windows(mean_s=10.0, relative_s=1.0, drift_separation_s=20.0),
                         (Budget('drift', 'total', 'pde', 1.0),
                          Budget('rel', 'total', 'rpe', 1.0)))
    figures = analyse(step_run(duration=20.0), budgets=budgets)   # 18 s settled < 10 s + 20 s
    drift, rel = figures['verdict']
    assert drift['met'] is None and drift['measured_deg'] is None
    assert 'windows' in drift['not_evaluated']
    assert rel['met'] is True and rel['measured_deg'] > 0
