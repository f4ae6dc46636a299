"""Assembly of the coupled equations against independent constructions."""

import numpy as np

from apcs_dynamics.assembly import assemble, boom_coefficients
from apcs_dynamics.modal import skew
from apcs_dynamics.params import parse_plant
from plants import spacecraft


def particle_cloud(rng, count=12):
    """Point masses rigidly fixed around the drive centre, positions in the boom frame."""
    return rng.uniform(0.2, 1.0, count), rng.uniform(-0.3, 0.3, (count, 3))


def test_boom_coefficients_equal_the_kinetic_energy_of_a_particle_model_of_the_subreflector():
    # independent truth: the subreflector as particles; each moves with
    # v + omega x (p + rho) + Phi_t eta' + (Phi_r eta' + A theta') x rho  (all body frame)
    rng = np.random.default_rng(21)
    masses, rho_boom = particle_cloud(rng)
    data = spacecraft(seed=4)
    sub = data['subreflector']
    mass = masses.sum()
    com = (masses[:, None] * rho_boom).sum(0) / mass
    inertia = sum(m * (r @ r * np.eye(3) - np.outer(r, r)) for m, r in zip(masses, rho_boom))
    sub['mass']['value'] = float(mass)
    sub['center_of_mass']['value'] = com.tolist()
    sub['inertia']['value'] = inertia.tolist()
    params = parse_plant(data).subreflector
    coefficients = boom_coefficients(params)

    dcm = params.boom_dcm_BA
    p = params.boom_origin_B + dcm @ params.tip_position
    phi_t, phi_r = dcm @ params.tip_translation, dcm @ params.tip_rotation
    axes = dcm @ np.column_stack([a.axis for a in params.axes])
    n, a = params.mode_count, len(params.axes)
    M = np.zeros((6 + n + a, 6 + n + a))
    for m, rho in zip(masses, rho_boom):
        r = dcm @ rho
        jac = np.zeros((3, 6 + n + a))
        jac[:, 0:3] = -skew(p + r)             # omega x (p + r)
        jac[:, 3:6] = np.eye(3)
        jac[:, 6:6 + n] = phi_t - skew(r) @ phi_r
        jac[:, 6 + n:] = -skew(r) @ axes
        M += m * jac.T @ jac
    omega_at = dcm @ params.boom_momenta.P
    omega_ar = dcm @ params.boom_momenta.H + skew(params.boom_origin_B) @ omega_at
    eta, drv = slice(6, 6 + n), slice(6 + n, 6 + n + a)
    np.testing.assert_allclose(coefficients.Omega_ASB, M[0:3, eta] + omega_ar, rtol=1e-10)
    np.testing.assert_allclose(coefficients.Omega_ASB_T, M[3:6, eta] + omega_at, rtol=1e-10)
    np.testing.assert_allclose(coefficients.Omega_R, M[0:3, drv], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(coefficients.Omega_RT, M[3:6, drv], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(coefficients.Omega_AS, M[eta, drv], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(coefficients.C, np.eye(n) + M[eta, eta], rtol=1e-10)
    np.testing.assert_allclose(coefficients.I_AS, M[drv, drv], rtol=1e-10)


def test_mass_matrix_is_symmetric_and_has_the_paper_blocks():
    params = parse_plant(spacecraft(seed=5, translation=True))
    asm = assemble(params)
    np.testing.assert_array_equal(asm.M, asm.M.T)
    app = params.appendages[0]
    block = asm.modal_blocks[app.name]
    nu_block = slice(block.start + 3, block.stop + 3)   # nu has 3 translation rates more
    omega_at = app.dcm_BA @ app.momenta.P
    omega_ar = app.dcm_BA @ app.momenta.H + skew(app.origin_B) @ omega_at
    np.testing.assert_allclose(asm.M[0:3, nu_block], omega_ar)      # Eq. 13, first row
    np.testing.assert_allclose(asm.M[3:6, nu_block], omega_at)      # Eq. 13, second row
    np.testing.assert_allclose(asm.M[nu_block, nu_block], np.eye(app.mode_count))
    np.testing.assert_allclose(asm.M[0:3, 0:3], params.body.inertia)
    np.testing.assert_allclose(asm.M[3:6, 3:6], params.body.mass * np.eye(3))
    # J v' carries m (c x) (Eq. 13: m_k (rho_k x))
    np.testing.assert_allclose(asm.M[0:3, 3:6],
                               skew(params.body.mass * params.body.center_of_mass))


def test_beam_output_is_eq24_for_a_single_axis():
    params = parse_plant(spacecraft(seed=6))
    asm = assemble(params)
    sub = params.subreflector
    axis = sub.axes[0]
    per_mode = sub.gamma * axis.displacement_direction @ sub.tip_translation \
        + axis.axis @ sub.tip_rotation
    eta = asm.modal_blocks[sub.name]
    # beam.x = K_B[0,0] theta_AS_az + K_B[0,0] (gamma Phi_AS + Phi'_AS) eta + theta_S,x (K_B diagonal)
    np.testing.assert_allclose(asm.beam_q[0, eta], sub.drive_ratio[0, 0] * per_mode)
    np.testing.assert_allclose(asm.beam_q[0, asm.drive_q], sub.drive_ratio[0])
    np.testing.assert_allclose(asm.beam_q[:, 0:3], [[1, 0, 0], [0, 1, 0]])


def test_fixing_body_axes_removes_their_rows_and_columns():
    data = spacecraft(seed=7)
    data['body']['dofs'] = ['rz']
    asm = assemble(parse_plant(data))
    assert asm.velocity_names[0] == 'omega.z'
    assert 'omega.x' not in asm.velocity_names
    full = assemble(parse_plant(spacecraft(seed=7)))
    np.testing.assert_allclose(asm.M, full.M[2:, 2:])
