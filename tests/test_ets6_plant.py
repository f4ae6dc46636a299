"""The shipped ETS-VI plant (ros2_ws/config/plants/ets6.yaml) against its derivation.

tools/derive_ets6_plant.py writes the file; its solar paddles and main reflector come from the
apcs_structures frame FE models (structures.paddle, structures.reflector). These tests derive
it again and compare the numbers, so the file cannot drift from its derivation, and check the
physics of the new data independently of the script: Eq. 16/17 on the FE models solved again
about other points and in the body frame, the Bessel bound of the modal momenta, the
whole-spacecraft mass properties summed from the FE mass matrices, the beam sensitivity by
another fit, and the effect of the modal truncation on the paper's pulse.

Tolerances: the file holds 7 significant digits; the wing's FE eigenproblem is
ill-conditioned (stiff cross-members on a soft spine: its lowest frequency moves by ~2e-7 when
the same model is merely turned), so frequencies are compared to 1e-5 relative and P, H, K_V
to 1e-5 of each matrix's largest entry.
"""

import dataclasses
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from apcs_dynamics import modal
from apcs_dynamics.params import load_plant
from apcs_structures import frame

REPO = Path(__file__).resolve().parents[1]
ETS6 = REPO / 'ros2_ws' / 'config' / 'plants' / 'ets6.yaml'
SCRIPT = REPO / 'tools' / 'derive_ets6_plant.py'
RTOL_FREQUENCY = 1e-5
RTOL_MATRIX = 1e-5


def _load_script():
    spec = importlib.util.spec_from_file_location('derive_ets6_plant', SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope='module')
def script():
    return _load_script()


@pytest.fixture(scope='module')
def derived(script):
    return script.derive()


@pytest.fixture(scope='module')
def shipped():
    return load_plant(ETS6)


def _appendage(plant, name):
    return next(a for a in plant.appendages if a.name == name)


def _assert_matrix(actual, expected, what):
    expected = np.asarray(expected, dtype=float)
    scale = max(float(np.abs(expected).max()), 1e-300)
    np.testing.assert_allclose(actual, expected, rtol=0.0, atol=RTOL_MATRIX * scale,
                               err_msg=what)


def _sign_aligned(reference, candidate):
    """``candidate`` (rows stacked P over H, columns modes) with each column's sign chosen to
    match ``reference`` (a re-solved eigenvector has an arbitrary sign)."""
    signs = np.where(np.einsum('ik,ik->k', reference, candidate) >= 0.0, 1.0, -1.0)
    return candidate * signs


# ---------------------------------------------------------------------------------------------
# The file equals its derivation
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize('name', ['paddle_north', 'paddle_south', 'main_reflector'])
def test_the_shipped_fe_appendages_equal_what_the_fe_model_gives_now(shipped, derived, name):
    app = _appendage(shipped, name)
    fe = derived['refl'] if name == 'main_reflector' else derived['paddle']
    np.testing.assert_allclose(app.mass, fe.mass, rtol=1e-6)
    np.testing.assert_allclose(app.omega, fe.omega, rtol=RTOL_FREQUENCY)
    np.testing.assert_allclose(app.zeta, fe.modes.damping, rtol=1e-12)
    _assert_matrix(app.momenta.P, fe.P, f'{name} P')
    _assert_matrix(app.momenta.H, fe.H, f'{name} H')
    if name == 'main_reflector':
        _assert_matrix(app.beam_sensitivity, fe.K_V, 'main_reflector K_V')
        np.testing.assert_allclose(app.origin_B, fe.origin, atol=1e-12)
    else:
        placed = {n: (o, c) for n, o, c in derived['paddles']}
        np.testing.assert_allclose(app.origin_B, placed[name][0], atol=1e-12)
        np.testing.assert_allclose(app.dcm_BA, placed[name][1], atol=1e-12)
        assert not np.any(app.beam_sensitivity)


def test_the_shipped_body_mass_properties_equal_the_derivation(shipped, derived):
    body = shipped.body
    np.testing.assert_allclose(body.mass, 2000.0, rtol=1e-12)
    np.testing.assert_allclose(body.center_of_mass, derived['com'], rtol=0.0, atol=1e-6)
    _assert_matrix(body.inertia, derived['J'], 'body inertia')


def test_the_boom_keeps_table_3s_nominal_critical_mode(shipped):
    sub = shipped.subreflector
    # Phi'_AS about each drive axis and Phi_AS along its displacement direction
    for k, axis in enumerate(sub.axes):
        np.testing.assert_allclose(axis.axis @ sub.tip_rotation[:, k], -0.157, rtol=1e-6)
        np.testing.assert_allclose(axis.displacement_direction @ sub.tip_translation[:, k],
                                   0.060, rtol=1e-6)
    np.testing.assert_allclose(sub.zeta, [0.01, 0.01], rtol=1e-12)


def test_the_fe_boom_is_not_table_3(derived):
    """The reason the boom stays Table 3: the bare FE tube is far from it."""
    fe = derived['fe_boom']
    assert np.all(fe['Phi'] > 3 * 0.060)
    assert np.all(fe['Phi_slope'] > 1.5 * 0.157)


# ---------------------------------------------------------------------------------------------
# Physics of the new data, independent of the script's arithmetic
# ---------------------------------------------------------------------------------------------


def _resolved(fe, count, **kwargs):
    """The FE modes solved again (``frame.modal_set``), retained ones selected."""
    modes = frame.modal_set(fe.structure.model, count, **kwargs)
    return modes.select(list(fe.retained))


@pytest.mark.parametrize('origin', [(0.0, 0.0, 0.0), (3.8, 0.0, -0.95), (-2.0, 5.0, 7.0)])
def test_the_reflector_omega_ar_does_not_depend_on_where_o_a_is_taken(shipped, derived, origin):
    """Eq. 17: H about another point, taken straight from the FE shapes, moves by -(r x) P and
    Omega_AR = H + (O x) P stays (C = E for the reflector)."""
    app = _appendage(shipped, 'main_reflector')
    fe = derived['refl']
    origin = np.asarray(origin)
    again = _resolved(fe, fe.computed.mode_count, origin=origin)
    np.testing.assert_allclose(again.frequencies, app.omega, rtol=RTOL_FREQUENCY)
    _, omega_ar = modal.coupling_coefficients(app.momenta, app.dcm_BA, app.origin_B)
    _assert_matrix(again.P, app.momenta.P, 'P about another origin')
    _assert_matrix(again.H + modal.skew(origin) @ again.P, omega_ar, 'Omega_AR')
    # H itself does move with the origin (the test is not comparing equal things)
    assert np.abs(again.H - app.momenta.H).max() > 0.1 * np.abs(app.momenta.H).max()


@pytest.mark.parametrize('name', ['paddle_north', 'paddle_south'])
def test_the_paddle_couplings_equal_those_of_the_wing_solved_in_place(shipped, derived, name):
    """Eq. 16: the wing's FE model turned by C and moved to R, solved about the body origin,
    gives Omega_AT = C P and Omega_AR = C H + (R x) C P of the shipped modes."""
    app = _appendage(shipped, name)
    fe = derived['paddle']
    turned = frame.transformed(fe.structure.model, app.dcm_BA, app.origin_B)
    again = frame.modal_set(turned, fe.computed.mode_count, origin=np.zeros(3))
    again = again.select(list(fe.retained))
    np.testing.assert_allclose(again.frequencies, app.omega, rtol=RTOL_FREQUENCY)
    omega_at, omega_ar = modal.coupling_coefficients(app.momenta, app.dcm_BA, app.origin_B)
    expected = np.vstack([omega_at, omega_ar])
    _assert_matrix(_sign_aligned(expected, np.vstack([again.P, again.H])), expected,
                   f'{name} Omega_AT, Omega_AR')


@pytest.mark.parametrize('name', ['paddle_north', 'main_reflector'])
def test_effective_masses_stay_below_the_appendage_masses(shipped, derived, name):
    app = _appendage(shipped, name)
    fe = derived['refl'] if name == 'main_reflector' else derived['paddle']
    P, H = app.momenta.P, app.momenta.H
    assert np.all((P ** 2).sum(axis=0) < app.mass)
    assert np.linalg.eigvalsh(P @ P.T)[-1] < app.mass
    # Bessel: for mass-normalised modes Q Q^T <= R^T M R (Q = [P; H] = R^T M Phi), i.e. the
    # modes never carry more of any rigid motion's mass or inertia than the structure has
    m = fe.computed
    rigid = modal.rigid_body_modes(m.nodes, m.origin)
    M_rigid = rigid.T @ m.mass_matrix @ rigid
    np.testing.assert_allclose(M_rigid[0, 0], app.mass, rtol=1e-6)
    Q = np.vstack([P, H])
    assert np.linalg.eigvalsh(M_rigid - Q @ Q.T)[0] > 0.0


def test_the_body_inertia_is_the_bus_plus_every_appendage_from_its_fe_mass_matrix(shipped,
                                                                                   derived):
    """J - (FE paddles + FE reflector, assembled here in the body frame) - the lumped tower,
    boom and subreflector = a uniform bus box of the remaining mass."""
    plant = shipped
    parts = {p[0]: p for p in derived['parts']}
    mass, first, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    for app in plant.appendages:
        model = (derived['refl'] if app.kind == 'reflector' else derived['paddle']).structure.model
        if app.kind == 'paddle':
            model = frame.transformed(model, app.dcm_BA, app.origin_B)
        M = frame.assemble(model)[1]
        props = modal.rigid_mass_properties(M, np.asarray(model.nodes), np.zeros(3))
        np.testing.assert_allclose(props.mass, app.mass, rtol=1e-6)
        mass += props.mass
        first += props.first_moment
        inertia += props.inertia
    for name in ('tower_and_boom', 'subreflector'):
        _, m, c, i = parts[name]
        mass, first, inertia = mass + m, first + m * c, inertia + i
    bus = plant.body.mass - mass
    a, b, c = 3.0, 2.0, 2.8
    box = bus / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    _assert_matrix(plant.body.inertia, inertia + box, 'J = bus + appendages')
    np.testing.assert_allclose(plant.body.center_of_mass, first / plant.body.mass, rtol=0.0,
                               atol=1e-6)
    assert 1700.0 < bus < 1800.0


def test_the_beam_sensitivity_agrees_with_an_area_weighted_fit_of_the_dish(shipped, derived,
                                                                         script):
    """K_V again, by a different fit: translations of the nodes carrying shell mass only,
    weighted by that mass (the curved area), least squares for t + theta x (r - c)."""
    app = _appendage(shipped, 'main_reflector')
    fe = derived['refl']
    model = fe.structure.model
    shell = np.zeros(model.node_count)
    dish = set(fe.structure.groups['hub']) | set(fe.structure.groups['ribs']) \
        | set(fe.structure.groups['rim'])
    for p in model.point_masses:
        if p.node in dish:
            shell[p.node] += p.mass
    nodes = np.flatnonzero(shell)
    r = np.asarray(model.nodes)[nodes]
    w = shell[nodes]
    c = (w[:, None] * r).sum(axis=0) / w.sum()
    focus = derived['focus']
    bdf, F = script.BEAM_DEVIATION_FACTOR, script.REFL_FOCAL_LENGTH
    K_V = np.zeros((2, len(fe.retained)))
    for col, k in enumerate(fe.retained):
        A, b = [], []
        for node, rj, wj in zip(nodes, r - c, w):
            block = np.hstack([np.eye(3), -modal.skew(rj)])
            A.append(np.sqrt(wj) * block)
            b.append(np.sqrt(wj) * fe.computed.shapes[6 * node:6 * node + 3, k])
        sol = np.linalg.lstsq(np.vstack(A), np.concatenate(b), rcond=None)[0]
        t, theta = sol[:3], sol[3:]
        db = np.cross(theta, [0.0, 0.0, 1.0]) + bdf / F * (t + np.cross(theta, focus - c))
        K_V[:, col] = [-db[1], db[0]]
    scale = np.abs(app.beam_sensitivity).max()
    np.testing.assert_allclose(app.beam_sensitivity, K_V, rtol=0.0, atol=0.01 * scale)
    # each retained mode moves the beam (that is why it was retained)
    assert np.all(np.abs(app.beam_sensitivity).max(axis=0) > 0.1 * scale)


def test_the_retained_reflector_modes_give_the_pulse_share_of_all_computed_modes(script,
                                                                                derived):
    """The paper's 1 N m x 0.4 s pulse: the reflector's beam deviation (K_V xi) with the 4
    retained modes against all 16 computed (to ~90 Hz), within 2 %, and far below 0.001 deg."""
    refl = derived['refl']
    full = dataclasses.replace(refl, retained=tuple(range(refl.computed.mode_count)),
                               K_V=refl.K_V_computed)
    kept = script.check(derived)['pulse']
    every = script.check(dict(derived, refl=full))['pulse']
    for axis in 'xyz':
        np.testing.assert_allclose(kept[axis]['reflector'].max(),
                                   every[axis]['reflector'].max(), rtol=0.02, err_msg=axis)
        assert np.degrees(kept[axis]['reflector'].max()) < 0.001


def test_the_retained_paddle_modes_give_the_pulse_deviations_of_all_computed_modes(script,
                                                                                  derived):
    """Modal truncation of the wings (4 of 12 modes, to ~4 Hz kept below 1 Hz): the largest
    reflector and boom beam deviations of the pulse within 10 %."""
    paddle = derived['paddle']
    full = dataclasses.replace(paddle, retained=tuple(range(paddle.computed.mode_count)))
    kept = script.check(derived)['pulse']
    every = script.check(dict(derived, paddle=full))['pulse']
    for part in ('reflector', 'boom'):
        largest = max(kept[a][part].max() for a in 'xyz')
        reference = max(every[a][part].max() for a in 'xyz')
        np.testing.assert_allclose(largest, reference, rtol=0.10, err_msg=part)
