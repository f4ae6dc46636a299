"""The two laboratory apparatus of the paper, against their published numbers."""

import numpy as np
import pytest

from apcs_dynamics.analysis import frequency_response, natural_frequencies, pole_zero
from apcs_dynamics.plant import Plant
from plants import REPO_PLANTS

I_E, W_E, OMEGA_E = 0.293, 4.54, 0.414            # Table 1
I_AS, PHI_PRIME_AS, C_BOOM, W_ASB = 5.0e-4, 3.116, 1.846, 3.12   # Table 2


@pytest.fixture(scope='module')
def apparatus1():
    return Plant.from_file(REPO_PLANTS / 'apparatus1.yaml')


@pytest.fixture(scope='module')
def apparatus2():
    return Plant.from_file(REPO_PLANTS / 'apparatus2.yaml')


def imaginary_parts(values):
    assert np.allclose(np.real(values), 0.0, atol=1e-9), values
    return np.sort(np.imag(values))


def test_apparatus1_zeros_are_at_the_beam_frequency(apparatus1):
    result = pole_zero(apparatus1.linear.siso('T_ctrl.z', 'theta.z'))
    np.testing.assert_allclose(imaginary_parts(result.zeros), [-W_E, W_E], rtol=1e-6)
    np.testing.assert_allclose(imaginary_parts(result.zeros), [-4.540, 4.540], rtol=1e-6)


def test_apparatus1_poles_are_the_double_integrator_and_the_coupled_mode(apparatus1):
    result = pole_zero(apparatus1.linear.siso('T_ctrl.z', 'theta.z'))
    coupled = W_E / np.sqrt(1.0 - OMEGA_E ** 2 / I_E)    # Eq. 20
    flexible = result.poles[np.abs(result.poles) > 1e-6]
    rigid = result.poles[np.abs(result.poles) <= 1e-6]
    assert len(rigid) == 2
    np.testing.assert_allclose(imaginary_parts(flexible), [-coupled, coupled], rtol=1e-6)
    # the published 7.047 rad/s, to its three decimals
    np.testing.assert_allclose(np.abs(flexible), 7.047, atol=5e-4)


def test_apparatus1_frequency_response_matches_eq20(apparatus1):
    omega = np.array([0.5, 2.0, 4.0, 5.5, 6.5, 9.0, 30.0])
    s = 1j * omega
    analytic = (s ** 2 + W_E ** 2) / (I_E * s ** 2 * ((1 - OMEGA_E ** 2 / I_E) * s ** 2
                                                       + W_E ** 2))
    model = frequency_response(apparatus1.linear.siso('T_ctrl.z', 'theta.z'), omega)[:, 0, 0]
    np.testing.assert_allclose(model, analytic, rtol=1e-9)


def test_apparatus2_omega_as_is_the_mirror_inertia_times_the_modal_slope(apparatus2):
    boom = apparatus2.assembly.boom
    np.testing.assert_allclose(boom.Omega_AS[0, 0], I_AS * PHI_PRIME_AS, rtol=1e-12)
    # Table 2 prints 1.56e-3: agreement to its three significant figures
    assert f'{boom.Omega_AS[0, 0]:.2e}' == '1.56e-03'
    assert f'{boom.C[0, 0]:.3f}' == '1.846'
    np.testing.assert_allclose(boom.I_AS[0, 0], I_AS, rtol=1e-12)


def test_apparatus2_boom_mode_with_the_mirror_locked_is_at_2_296(apparatus2):
    locked = natural_frequencies(apparatus2.assembly, locked=('theta_AS.mirror',))
    np.testing.assert_allclose(locked, [W_ASB / np.sqrt(C_BOOM)], rtol=1e-5)
    assert f'{locked[0]:.3f}' == '2.296'


def test_apparatus2_drive_torque_to_angle_has_zeros_at_the_locked_mode(apparatus2):
    # a collocated torque-angle pair: the anti-resonance is the mode with the drive held
    system = apparatus2.linear.siso('T_AS.mirror', 'theta_AS.mirror')
    zeros = pole_zero(system).zeros
    locked = natural_frequencies(apparatus2.assembly, locked=('theta_AS.mirror',))[0]
    np.testing.assert_allclose(np.abs(zeros), [locked, locked], rtol=1e-6)
    free = natural_frequencies(apparatus2.assembly)
    expected_free = W_ASB / np.sqrt(C_BOOM - (I_AS * PHI_PRIME_AS) ** 2 / I_AS)
    np.testing.assert_allclose(free[-1], expected_free, rtol=1e-4)


def test_a_siso_subsystem_keeps_its_channel_names(apparatus1):
    siso = apparatus1.linear.siso('T_ctrl.z', 'theta.z')
    assert siso.inputs.names == ('T_ctrl.z',) and siso.outputs.names == ('theta.z',)
    assert siso.inputs.index('T_ctrl.z') == 0
