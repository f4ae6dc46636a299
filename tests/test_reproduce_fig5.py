"""apcs_reproduce.fig5: Fig. 5 (one-point model + beam AB -> two-point model) and Eq. 17.

Independent references: a stiff AB is a penalty on the relative motion of B and A, and a
penalty k perturbs the modes (and H) by O(1/k): the error must fall as E_R^-1 once the modes
correspond; Eq. 17 is an identity, so Omega_AR about different origins agrees to round-off.
"""

import numpy as np
import pytest

from apcs_reproduce import fig5


@pytest.fixture(scope='module')
def claims(tmp_path_factory):
    return {c.id: c for c in fig5.run(tmp_path_factory.mktemp('fig5'), quick=True)}


def test_h_of_the_one_point_model_converges_to_h_inf_for_every_mode(claims):
    claim = claims['fig5.convergence']
    values = claim.values
    assert values['E_R'] == list(fig5.QUICK_RATIOS)
    final = np.array(values['error'][-1])
    assert final.shape == (fig5.MODES,)
    assert np.all(final < 1e-3), final                 # at E_R = G_R = 1e6 (measured 4.4e-5)
    assert min(values['mac'][-1]) > 0.999
    assert sorted(values['match'][-1]) == list(range(fig5.MODES))
    np.testing.assert_allclose(values['frequencies_hz_one_point'][-1],
                               values['frequencies_hz_two_point'], rtol=2e-4)
    assert claim.agrees


def test_the_h_error_falls_as_one_over_e_r_once_the_modes_correspond(claims):
    values = claims['fig5.convergence'].values
    ratios, worst = np.array(values['E_R']), np.array(values['worst_error'])
    stiff = ratios >= 1e2
    assert np.all(np.diff(worst[stiff]) < 0.0), worst
    # every mode, not only the worst, decreases decade by decade in the stiff range
    errors = np.array(values['error'])[stiff]
    assert np.all(np.diff(errors, axis=0) < 0.0)
    assert values['slope_last_two_decades'] == pytest.approx(-1.0, abs=0.1)
    # a soft AB is another structure: there H is nowhere near H_inf
    assert worst[0] > 0.1


def test_omega_ar_is_the_same_about_every_appendage_origin(claims):
    claim = claims['eq17.origin']
    values = claim.values
    assert len(values['origins']) == 5
    assert values['same_frame_max_relative_difference'] < 1e-12      # measured 1.9e-15
    assert values['turned_frame_max_relative_difference'] < 1e-8     # measured 4.8e-11
    assert np.abs(np.array(values['Omega_AR'])).max() > 1.0          # not trivially zero
    assert claim.agrees
