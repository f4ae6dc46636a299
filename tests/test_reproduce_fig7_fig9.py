"""apcs_reproduce fig7 and fig9 (quick): the distributed runs' numbers in the Claims against
references built here, independently of the modules: Fig. 7 from Eqs. 18-19 solved as a 2 x 2
system per frequency and as a generalised eigenproblem; Fig. 9 from an own state space of
Eqs. 22-24 (Table 2) with the documented mirror PD law, both written below."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
import yaml

from apcs_reproduce import fig7, fig9
from launching import REPO, domain_id

I_E, W_E, OMEGA_E = 0.293, 4.54, 0.414                   # Table 1
TABLE2 = {'I_AS': 5.0e-4, 'gamma': 0.08, 'dphi': 3.116, 'phi': 1.686, 'w': 3.12,
          'Omega': 1.56e-3, 'C': 1.846}                   # Table 2
ZETA = 0.01                                              # plants/apparatus2.yaml
STEP = math.radians(0.05)
CONTROLLER = REPO / 'src/apcs_adcs/config/mirror_pd.yaml'


@pytest.fixture(scope='module')
def fig7_claims(tmp_path_factory):
    return {c.id: c for c in fig7.run(tmp_path_factory.mktemp('fig7'), quick=True,
                                      domain_id=domain_id())}


@pytest.fixture(scope='module')
def fig9_claims(tmp_path_factory):
    return {c.id: c for c in fig9.run(tmp_path_factory.mktemp('fig9'), quick=True,
                                      domain_id=domain_id())}


# -- Fig. 7 -------------------------------------------------------------------------------------
def eqs_18_19(frequency_hz: np.ndarray) -> np.ndarray:
    """theta_E / T_E from I_e th'' + Omega_e xi'' = T, xi'' + w_e^2 xi + Omega_e th'' = 0."""
    out = []
    for f in frequency_hz:
        s2 = (2j * np.pi * f) ** 2
        M = np.array([[I_E * s2, OMEGA_E * s2], [OMEGA_E * s2, s2 + W_E ** 2]])
        out.append(np.linalg.solve(M, [1.0, 0.0])[0])
    return np.array(out)


def coupled_frequency() -> float:
    """The flexible pole of Eqs. 18-19: generalised eigenvalue of (K, M)."""
    lam = scipy.linalg.eigh(np.diag([0.0, W_E ** 2]), [[I_E, OMEGA_E], [OMEGA_E, 1.0]],
                            eigvals_only=True)
    return float(np.sqrt(lam.max()))


def test_fig7_quick_locates_the_zero_and_the_pole_of_eqs_18_19(fig7_claims):
    values = fig7_claims['fig7.resonance'].values
    assert len(values['antiresonances_rad_s']) == 1 and len(values['resonances_rad_s']) == 1
    np.testing.assert_allclose(values['antiresonances_rad_s'][0], W_E, rtol=0.01)
    np.testing.assert_allclose(values['resonances_rad_s'][0], coupled_frequency(), rtol=0.01)
    np.testing.assert_allclose(coupled_frequency(), 7.047, rtol=1e-4)       # docs/MODEL.md
    assert fig7_claims['fig7.antiresonance'].agrees and fig7_claims['fig7.resonance'].agrees


def test_fig7_quick_measured_response_follows_eqs_18_19_where_coherent(fig7_claims):
    claim = fig7_claims['fig7.magnitude']
    frf = np.array(claim.values['measured_frf'])
    f, measured, coherence = frf[:, 0], frf[:, 1] + 1j * frf[:, 2], frf[:, 3]
    assert coherence.min() > 0.9
    assert f.min() < W_E / (2 * np.pi) and f.max() > coupled_frequency() / (2 * np.pi)
    reference = eqs_18_19(f)
    error_db = 20 * np.log10(np.abs(measured / reference))
    away = (np.abs(2 * np.pi * f / W_E - 1) > 0.1) & (
        np.abs(2 * np.pi * f / coupled_frequency() - 1) > 0.1)
    assert np.median(np.abs(error_db)) < 0.5
    assert np.abs(error_db[away]).max() < 1.0
    assert np.median(np.abs(np.degrees(np.angle(measured / reference)))) < 10.0
    # the claim's figures are those of its data
    np.testing.assert_allclose(claim.values['median_abs_db'], np.median(np.abs(error_db)),
                               rtol=1e-9)
    assert claim.agrees


# -- Fig. 9 -------------------------------------------------------------------------------------
def own_loop() -> dict:
    """Eqs. 22-24 (state [xi, thAS, xi', thAS']) held by ZOH at T, with the PD law of
    src/apcs_adcs/MIRROR_PD.md: w_k = a w_{k-1} + (1 - a)(th_k - th_{k-1}) / T,
    u_k = kp (c_k - th_k) - kd w_k."""
    gains = yaml.safe_load(CONTROLLER.read_text())['/**']['ros__parameters']
    T, kp, kd = gains['period'], gains['kp'], gains['kd']
    a = math.exp(-gains['rate_filter_frequency'] * T)
    t2 = TABLE2
    M = np.array([[t2['C'], t2['Omega']], [t2['Omega'], t2['I_AS']]])
    K = np.diag([t2['w'] ** 2, 0.0])
    D = np.diag([2 * ZETA * math.sqrt(t2['C']) * t2['w'], 0.0])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ K, -Mi @ D]])
    B = np.concatenate([np.zeros(2), Mi[:, 1]])
    E = scipy.linalg.expm(np.block([[A, B[:, None]], [np.zeros((1, 5))]]) * T)
    Phi, Gamma = E[:4, :4], E[:4, 4]
    beam = np.array([t2['gamma'] * t2['phi'] + t2['dphi'], 1.0, 0.0, 0.0])
    drive = np.array([0.0, 1.0, 0.0, 0.0])
    # closed loop, state [x, th_{k-1}, w_{k-1}]
    g = (1 - a) / T
    u_x, u_prev, u_w = -(kp + kd * g) * drive, kd * g, -kd * a
    closed = np.zeros((6, 6))
    closed[:4, :4] = Phi + np.outer(Gamma, u_x)
    closed[:4, 4], closed[:4, 5] = Gamma * u_prev, Gamma * u_w
    closed[4, :4] = drive
    closed[5, :4], closed[5, 4], closed[5, 5] = g * drive, -g, a
    z = np.linalg.eigvals(closed)
    s = np.log(z[np.abs(z) > 1e-9].astype(complex)) / T     # (the filter state gives z = 0)
    # the step response, tick by tick
    x, previous, w, ticks = np.zeros(4), 0.0, 0.0, int(round(30.0 / T)) + 1
    y = np.zeros(ticks)
    for k in range(ticks):
        y[k], th = beam @ x, drive @ x
        w = a * w + (1 - a) * (th - previous) / T
        previous = th
        u = kp * ((STEP if k >= int(round(1.0 / T)) else 0.0) - th) - kd * w
        x = Phi @ x + Gamma * u
    locked = t2['w'] / math.sqrt(t2['C'])
    boom = s[np.argmin(np.abs(np.abs(s.imag) - locked))]
    return {'poles': s, 'boom': complex(boom.real, abs(boom.imag)), 'beam': y, 'T': T,
            'locked': locked, 'free': t2['w'] / math.sqrt(t2['C'] - t2['Omega'] ** 2 / t2['I_AS']),
            'abs_z': np.abs(z)}


@pytest.fixture(scope='module')
def reference():
    return own_loop()


def test_fig9_quick_distributed_response_equals_the_own_linear_loop(fig9_claims, reference):
    values = fig9_claims['fig9.match'].values
    assert values['max_beam_difference_table2'] < 1e-3
    assert values['max_beam_difference_plant_file'] < 1e-9      # lock-step: the exact loop
    assert values['max_truth_vs_autocollimator'] == 0.0         # ideal autocollimator
    y = reference['beam']
    np.testing.assert_allclose(values['peak_beam_deg'], np.degrees(y.max()), rtol=1e-4)
    assert values['peak_time_s'] == pytest.approx(np.argmax(y) * reference['T'], abs=1e-9)
    np.testing.assert_allclose(values['final_beam_deg'], np.degrees(y[-1]), atol=1e-3 * 0.05)
    assert fig9_claims['fig9.match'].agrees


def test_fig9_quick_rings_at_the_closed_loop_boom_pole_next_to_the_locked_mirror_mode(
        fig9_claims, reference):
    fit = fig9_claims['fig9.vibration'].values['fit']
    np.testing.assert_allclose(fit['frequency'], reference['boom'].imag, rtol=1e-4)
    np.testing.assert_allclose(fit['sigma'], -reference['boom'].real, rtol=1e-2)
    np.testing.assert_allclose(reference['locked'], 2.296, atol=5e-4)          # docs/MODEL.md
    # the drive holds the mirror: the ringing is nearer the locked than the free-mirror mode,
    # and nowhere near the bare boom's 3.12 rad/s
    assert abs(fit['frequency'] - reference['locked']) < abs(fit['frequency'] - reference['free'])
    assert abs(fit['frequency'] / 3.12 - 1) > 0.2
    assert fig9_claims['fig9.vibration'].agrees


def test_fig9_quick_has_the_analytic_offset_and_is_stable(fig9_claims, reference):
    values = fig9_claims['fig9.offset'].values
    # k_p = 0 and a PD: the loop is type 1, steady state = command (Kp / (Kp + k_p) = 1)
    np.testing.assert_allclose(values['fit']['steady_state'], STEP, rtol=1e-6)
    np.testing.assert_allclose(values['dc_gain'], 1.0, rtol=1e-9)
    assert reference['abs_z'].max() < 1.0
    np.testing.assert_allclose(max(values['closed_loop_poles_abs_z']), reference['abs_z'].max(),
                               rtol=1e-9)
    assert fig9_claims['fig9.offset'].agrees and fig9_claims['fig9.stable'].agrees
