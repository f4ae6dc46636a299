"""apcs-reproduce: the report machinery, and Fig. 12 / Table 3 against independent references."""

from __future__ import annotations

import json
import math
import sys
import types

import pytest

from apcs_reproduce import cli, fig12
from apcs_reproduce.claim import Claim
from launching import domain_id


@pytest.fixture(scope='module')
def table3_claims(tmp_path_factory):
    return {c.id: c for c in fig12.run(tmp_path_factory.mktemp('fig12'))}


def test_worst_case_resonance_grows_as_the_square_of_the_slope_over_the_damping(table3_claims):
    # independent reference: the resonance of a lightly damped mode that the drive excites and
    # senses through Omega_AS = I_AS Phi'_AS has a size proportional to Phi'_AS^2 / zeta
    expected = 20 * math.log10((0.204 / 0.157) ** 2 * 0.01 / 0.007)
    worst = table3_claims['table3.worst'].values['worst']
    for axis, row in worst.items():
        assert row['resonance_change_db'] == pytest.approx(expected, abs=0.3), axis


def test_worst_case_disagreement_with_the_paper_carries_its_reason(table3_claims):
    claim = table3_claims['table3.worst']
    assert claim.agrees is False
    assert "Phi'_AS^2 / zeta_ASB" in claim.reason


def test_test_data_with_the_nominal_sign_change_the_resonance_as_slope_squared_over_damping(
        table3_claims):
    # the same independent reference as the worst case, for Phi'_AS -0.160 (the nominal
    # sign; the printed +0.160 may have lost its minus in the OCR)
    expected = 20 * math.log10((0.160 / 0.157) ** 2 * 0.01 / 0.013)
    claim = table3_claims['table3.test_data']
    for axis, row in claim.values['test_nominal_sign'].items():
        assert row['resonance_change_db'] == pytest.approx(expected, abs=0.3), axis


def test_test_data_as_printed_lower_the_resonance_and_by_the_papers_1_1_dB_on_apm_az(
        table3_claims):
    # as printed (+0.160) the scaling does not hold (the drive coupling is reversed against
    # the mode's tip translation and body coupling); the resonance still falls on every axis,
    # and on apm_az, whose boom mode barely couples to the rest of the spacecraft, by the
    # paper's 1.1 dB, with the paddles flexible or rigid
    claim = table3_claims['table3.test_data']
    for axis, row in claim.values['test'].items():
        assert row['resonance_change_db'] < 0.0, axis
    for case in ('test', 'test_rigid_paddles'):
        assert claim.values[case]['apm_az']['resonance_change_db'] == pytest.approx(
            -1.1, abs=0.5), case


def test_a_test_data_disagreement_with_the_paper_carries_its_reason(table3_claims):
    claim = table3_claims['table3.test_data']
    off = [a for a, row in claim.values['test'].items()
           if abs(row['resonance_change_db'] + 1.1) > 0.5]
    assert claim.agrees == (not off)
    if off:
        assert "Phi'_AS^2 / zeta_ASB" in claim.reason and 'paddles rigid' in claim.reason


def test_every_case_keeps_the_required_margin_at_the_boom_resonance(table3_claims):
    margins = table3_claims['table3.margin'].values['margin_db']
    for case in ('nominal', 'worst', 'test'):
        for axis, margin in margins[case].items():
            assert margin >= 6.0, (case, axis)
    # the worst case costs margin, the test data give some back
    for axis in margins['nominal']:
        assert margins['worst'][axis] < margins['nominal'][axis] < margins['test'][axis]


def _fake_figures(monkeypatch, behaviour):
    for name, run in behaviour.items():
        module = types.ModuleType(f'apcs_reproduce.{name}')
        module.run = run
        monkeypatch.setitem(sys.modules, f'apcs_reproduce.{name}', module)


def _claim(ident, agrees):
    return Claim(id=ident, figure='Fig. X', paper='p | q', ours='o', agrees=agrees,
                 tolerance='t', reason='' if agrees else 'because', values={'x': 1.5},
                 plots=['x.png'])


def test_a_failing_figure_is_reported_and_the_others_still_run(tmp_path, monkeypatch):
    def broken(out, quick=False):
        raise RuntimeError('no solver')
    _fake_figures(monkeypatch, {
        'fig5': lambda out, quick=False: [_claim('a.one', True), _claim('a.two', False)],
        'fig7': broken,
        'fig9': lambda out, quick=False: [_claim('c.one', True)],
    })
    status = cli.main(['--out', str(tmp_path), '--only', 'fig5,fig7,fig9'])
    assert status == 1
    report = json.loads((tmp_path / 'report.json').read_text())
    assert [c['id'] for c in report['figures']['fig5']['claims']] == ['a.one', 'a.two']
    assert report['figures']['fig7']['error'] == 'RuntimeError: no solver'
    assert [c['id'] for c in report['figures']['fig9']['claims']] == ['c.one']
    text = (tmp_path / 'report.md').read_text()
    assert '**2 of 3 claims agree with the paper; 1 figure(s) could not be computed.**' in text
    rows = [line for line in text.splitlines() if line.startswith('| a.') or
            line.startswith('| c.')]
    assert len(rows) == 3
    assert 'p \\| q' in rows[0]          # a '|' in a statement does not break the table
    assert '**no**' in rows[1] and 'because' in rows[1]


def test_an_unknown_figure_is_refused_by_name(tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(['--out', str(tmp_path), '--only', 'fig5,fig99'])
    assert "fig99" in capsys.readouterr().err


# -- Fig. 11 --------------------------------------------------------------------------------

def test_rigidity_scaling_scales_reflector_frequencies_by_its_square_root_alone():
    from apcs_adcs.design import load_plant_data
    from apcs_reproduce import fig11
    data = load_plant_data(fig11.PLANT)
    varied = fig11.scaled_plant_data(data, 4.0)
    for before, after in zip(data['appendages'], varied['appendages']):
        ratio = 2.0 if before['name'] == fig11.REFLECTOR else 1.0
        assert after['frequencies']['value'] == pytest.approx(
            [ratio * w for w in before['frequencies']['value']], rel=1e-12)
        assert after['P'] == before['P'] and after['H'] == before['H']


@pytest.fixture(scope='module')
def fig11_claims(tmp_path_factory):
    from apcs_reproduce import fig11
    return {c.id: c for c in fig11.run(tmp_path_factory.mktemp('fig11'), quick=True,
                                       domain_id=domain_id())}


def test_reflector_deviation_at_nominal_rigidity_is_far_below_the_budget(fig11_claims):
    values = fig11_claims['fig11.nominal'].values
    assert max(values['nominal_peak_deg']) < 0.5e-3
    assert values['distributed_share_deg'] < 0.5e-3


def test_stiff_reflector_deviation_falls_as_one_over_rigidity(fig11_claims):
    # quasi-static reference: xi_k = -Omega_AR,k^T alpha / w_k^2 with w_k^2 proportional to s
    values = fig11_claims['fig11.rigidity'].values
    assert values['stiff_slopes'] == pytest.approx([-1.0] * 3, abs=0.1)
    # a suddenly applied load at most doubles the static deflection of an undamped mode
    assert all(0.5 <= r <= 2.05 for r in values['quasi_static_ratio'])


def test_distributed_run_reflector_deviation_matches_the_offline_loop(fig11_claims):
    values = fig11_claims['fig11.distributed'].values
    assert values['distributed_deg'] == pytest.approx(values['offline_deg'], rel=0.2)


def test_the_table3_campaign_row_keeps_the_margin_and_orders_its_percentiles(tmp_path):
    from apcs_reproduce import table3_campaign
    claim, = table3_campaign.run(tmp_path, samples=40)
    change = claim.values['change_db']
    assert change['min'] <= change['P50'] <= change['P95'] <= change['P99.73'] <= change['max']
    assert claim.values['runs'] == 40 and claim.agrees
    assert claim.values['margin_db']['min'] >= 6.0
    assert (tmp_path / 'table3_campaign' / 'results.parquet').exists()
