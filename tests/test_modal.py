"""Modal coefficients from FE data (docs/MODEL.md section 1, Eqs. 16-17) on random FE models."""

import numpy as np
import pytest

from apcs_dynamics.errors import ModalDataError
from apcs_dynamics.modal import (ModalMomenta, check_modal_data, coupling_coefficients,
                                 lumped_mass_matrix, modal_momenta, rigid_body_modes,
                                 rigid_mass_properties, shift_origin, skew)
from plants import random_fe_model


@pytest.mark.parametrize('lumped', [True, False])
def test_omega_ar_does_not_depend_on_the_appendage_origin(lumped):
    nodes, mass, shapes, _ = random_fe_model(1, lumped=lumped)
    rng = np.random.default_rng(2)
    dcm, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    dcm *= np.sign(np.linalg.det(dcm))
    R = rng.uniform(-2, 2, 3)
    reference = coupling_coefficients(modal_momenta(mass, shapes, nodes), dcm, R)
    for _ in range(5):
        r = rng.uniform(-5, 5, 3)       # new origin O'_A = O_A + r, appendage frame
        moved = modal_momenta(mass, shapes, nodes, origin=r)
        omega_at, omega_ar = coupling_coefficients(moved, dcm, R + dcm @ r)
        np.testing.assert_allclose(omega_at, reference[0], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(omega_ar, reference[1], rtol=1e-10, atol=1e-10)


def test_parallel_axis_theorem_of_modal_angular_momentum_matches_a_direct_computation():
    nodes, mass, shapes, _ = random_fe_model(3)
    r = np.array([0.7, -1.2, 2.5])
    direct = modal_momenta(mass, shapes, nodes, origin=r)
    shifted = shift_origin(modal_momenta(mass, shapes, nodes), r)
    np.testing.assert_allclose(shifted.H, direct.H, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(shifted.P, direct.P, rtol=1e-12, atol=1e-12)


def test_lumped_modal_momenta_are_the_paper_sums():
    nodes, mass, shapes, _ = random_fe_model(4)
    result = modal_momenta(mass, shapes, nodes)
    P = np.zeros_like(result.P)
    H = np.zeros_like(result.H)
    for i, r in enumerate(nodes):
        m_i = mass[6 * i, 6 * i]
        inertia = mass[6 * i + 3:6 * i + 6, 6 * i + 3:6 * i + 6]
        phi = shapes[6 * i:6 * i + 3]
        sigma = shapes[6 * i + 3:6 * i + 6]
        P += m_i * phi
        H += np.cross(r, (m_i * phi).T).T + inertia @ sigma
    np.testing.assert_allclose(result.P, P, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(result.H, H, rtol=1e-12, atol=1e-12)


def test_effective_modal_masses_never_exceed_the_appendage_mass():
    # sum over all cantilever modes of P P^T is the mass minus the interface's share
    nodes, mass, shapes, _ = random_fe_model(5, modes=36)
    result = modal_momenta(mass, shapes, nodes)
    total = rigid_mass_properties(mass, nodes).mass
    interface = mass[0, 0]
    np.testing.assert_allclose(np.trace(result.P @ result.P.T) / 3, total - interface,
                               rtol=1e-9)


def test_rigid_mass_properties_of_point_masses():
    nodes = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    mass = lumped_mass_matrix(np.array([2.0, 3.0]))
    props = rigid_mass_properties(mass, nodes)
    assert props.mass == pytest.approx(5.0)
    np.testing.assert_allclose(props.first_moment, [2.0, 6.0, 0.0])
    expected = sum(m * (r @ r * np.eye(3) - np.outer(r, r)) for m, r in zip([2, 3], nodes))
    np.testing.assert_allclose(props.inertia, expected)


def test_rigid_body_modes_move_points_rigidly():
    nodes = np.array([[1.0, 2.0, 3.0]])
    omega = np.array([0.1, -0.2, 0.3])
    motion = rigid_body_modes(nodes, origin=np.array([1.0, 0.0, 0.0])) @ np.r_[0, 0, 0, omega]
    np.testing.assert_allclose(motion[:3], np.cross(omega, [0.0, 2.0, 3.0]))
    np.testing.assert_allclose(motion[3:], omega)


def test_modes_that_are_not_mass_normalised_are_reported():
    nodes, mass, shapes, _ = random_fe_model(6)
    with pytest.raises(ModalDataError, match='not mass-normalised'):
        check_modal_data(mass, 2.0 * shapes, nodes)
    check_modal_data(mass, shapes, nodes)


def test_wrong_sizes_and_indefinite_mass_matrices_are_reported():
    nodes, mass, shapes, _ = random_fe_model(7)
    with pytest.raises(ModalDataError, match='expected'):
        check_modal_data(mass, shapes[:-1], nodes)
    with pytest.raises(ModalDataError, match='mass matrix has shape'):
        check_modal_data(mass[:-6, :-6], shapes, nodes)
    bad = mass.copy()
    bad[0, 0] = -10.0
    with pytest.raises(ModalDataError, match='positive semi-definite'):
        check_modal_data(bad, shapes, nodes)


def test_skew_is_the_cross_product():
    a, b = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.4, -1.0])
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b))


def test_coupling_is_rotated_into_the_body_frame():
    momenta = ModalMomenta(P=np.array([[1.0], [0.0], [0.0]]), H=np.array([[0.0], [0.0], [2.0]]))
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    omega_at, omega_ar = coupling_coefficients(momenta, quarter, np.array([0.0, 0.0, 3.0]))
    np.testing.assert_allclose(omega_at[:, 0], [0.0, 1.0, 0.0])
    np.testing.assert_allclose(omega_ar[:, 0], [0.0, 0.0, 2.0] + np.cross([0, 0, 3.0], [0, 1.0, 0]))
