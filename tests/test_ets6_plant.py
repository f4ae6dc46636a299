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
from apcs_dynamics.plant import load_plant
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
    G = script.beam_deviation_matrix()         # checked against the optics below
    K_V = np.zeros((2, len(fe.retained)))
    for col, k in enumerate(fe.retained):
        A, b = [], []
        for node, rj, wj in zip(nodes, r - c, w):
            block = np.hstack([np.eye(3), -modal.skew(rj)])
            A.append(np.sqrt(wj) * block)
            b.append(np.sqrt(wj) * fe.computed.shapes[6 * node:6 * node + 3, k])
        sol = np.linalg.lstsq(np.vstack(A), np.concatenate(b), rcond=None)[0]
        t, theta = sol[:3], sol[3:]
        db = np.cross(theta, [0.0, 0.0, 1.0])[0:2] + G @ (t + np.cross(theta, focus - c))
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
    """Modal truncation of the wings (4 of 12 modes, to ~4 Hz, kept below 1 Hz), per torque
    axis: the reflector and boom beam deviations of the pulse within 10 % of those with every
    computed paddle mode, but the reflector's share under a z torque, which the 4.2 Hz
    second in-plane mode (near the reflector's 4.7 Hz mode) raises by a quarter; the file's
    source says so, with the figures."""
    paddle = derived['paddle']
    full = dataclasses.replace(paddle, retained=tuple(range(paddle.computed.mode_count)))
    c = script.check(derived)
    kept = c['pulse']
    every = script.check(dict(derived, paddle=full))['pulse']
    for axis in 'xyz':
        for part in ('reflector', 'boom'):
            ratio = every[axis][part].max() / kept[axis][part].max()
            if (axis, part) == ('z', 'reflector'):
                assert 1.15 < ratio < 1.4, ratio
            else:
                assert abs(ratio - 1.0) < 0.10, (axis, part, ratio)
    truncation = script.paddle_truncation(derived, c)
    raising = truncation['raising_paddle_mode']
    assert raising not in paddle.retained
    np.testing.assert_allclose(paddle.computed.frequencies[raising] / (2 * np.pi), 4.2, atol=0.05)
    text = ' '.join(ETS6.read_text(encoding='utf-8').split())
    figures = ', '.join(f'{np.degrees(every[a]["reflector"].max()):.1e}' for a in 'xyz')
    assert (f'With all {paddle.computed.mode_count} computed paddle modes instead of the '
            f'{len(paddle.retained)} retained: {figures} deg') in text


# ---------------------------------------------------------------------------------------------
# K_V of the offset reflector: rigid motions of the dish against independent optics
# ---------------------------------------------------------------------------------------------

#: the main reflector's edge illumination assumed by the derivation (amplitude, parabolic on a
#: pedestal over the aperture); Lo's k = 0.36 is that of a ~-10 dB taper
EDGE_TAPER_DB = -10.0


def _rigid_field(nodes, theta, point, translation=(0.0, 0.0, 0.0)):
    """(6N, 1) node displacements and rotations of a small rigid motion: translation plus a
    rotation ``theta`` [rad] about ``point``."""
    theta = np.asarray(theta, dtype=float)
    field = np.zeros((6 * len(nodes), 1))
    for i, r in enumerate(np.asarray(nodes)):
        field[6 * i:6 * i + 3, 0] = np.asarray(translation) + np.cross(theta, r - point)
        field[6 * i + 3:6 * i + 6, 0] = theta
    return field


def _kv_of_field(script, fe, focus, field):
    fake = dataclasses.replace(fe.computed, shapes=field)
    return script.reflector_beam_sensitivity(fe.structure, fake, focus)[:, 0]


def _aperture(parameters, samples=241):
    """Aperture points (X, Y) from the parent axis [m] and their amplitude weights."""
    R, x0 = parameters['diameter'] / 2.0, parameters['offset']
    g = np.linspace(-R, R, samples)
    X, Y = np.meshgrid(g, g)
    inside = X ** 2 + Y ** 2 <= R * R
    pedestal = 10.0 ** (EDGE_TAPER_DB / 20.0)
    weight = pedestal + (1.0 - pedestal) * (1.0 - (X[inside] ** 2 + Y[inside] ** 2) / R ** 2)
    return X[inside] + x0, Y[inside], weight


def _beam_by_path_length(parameters, focus, translation, theta, about):
    """Beam angles (x, y) [rad] of the offset paraboloid moved rigidly (``translation``, and
    ``theta`` about the point ``about``) with its feed held at ``focus``, from the path lengths
    alone: the far-field path to direction s through the surface point r' is |r' - f| - s . r';
    to first order it changes by (u - z) . delta_r - delta_s . r (u the unit vector from the
    feed to the surface point), and the beam peak delta_s is the amplitude-weighted
    least-squares slope of (u - z) . delta_r over the aperture."""
    F = parameters['focal_length']
    vertex = np.asarray(parameters['vertex'])
    X, Y, weight = _aperture(parameters)
    r = vertex + np.column_stack([X, Y, (X ** 2 + Y ** 2) / (4.0 * F)])
    moved = np.asarray(translation) + np.cross(theta, r - about)
    u = (r - focus) / np.linalg.norm(r - focus, axis=1)[:, None]
    path = np.einsum('ij,ij->i', u - [0.0, 0.0, 1.0], moved)
    basis = np.column_stack([np.ones_like(X), X, Y]) * np.sqrt(weight)[:, None]
    slope = np.linalg.lstsq(basis, path * np.sqrt(weight), rcond=None)[0][1:]
    return np.array([-slope[1], slope[0]])          # beam = z x delta_s


def test_k_v_of_rigid_dish_motions_equals_the_offset_reflectors_path_lengths(derived, script):
    """The K_V fit applied to rigid motions of the whole dish (feed image fixed to the body)
    against the beam the offset paraboloid's path lengths give: rotations about the prime focus
    (the beam turns with the dish axis), about the aperture centre, the hinges and the vertex,
    and translations, including one along the parent axis, which steers an offset dish's beam
    in its offset plane (a focus moving across the central ray)."""
    fe = derived['refl']
    parameters = fe.structure.parameters
    focus = derived['focus']
    vertex = np.asarray(parameters['vertex'])
    F = parameters['focal_length']
    np.testing.assert_allclose(focus, vertex + [0.0, 0.0, F], atol=1e-9)   # F1 = dish focus
    x0 = parameters['offset']
    centre = vertex + [x0, 0.0, x0 ** 2 / (4.0 * F)]
    nodes = fe.structure.model.nodes
    small = 1e-3
    # rotation about the focus: the beam turns exactly with the dish axis, boresight fixed
    for k in range(3):
        theta = np.zeros(3)
        theta[k] = small
        kv = _kv_of_field(script, fe, focus, _rigid_field(nodes, theta, focus))
        np.testing.assert_allclose(kv, theta[:2], rtol=0.0, atol=1e-9 * small)
    cases = []
    for about in (centre, fe.origin, vertex, np.zeros(3)):
        for k in range(3):
            theta = np.zeros(3)
            theta[k] = small
            cases.append((np.zeros(3), theta, about))
    for k in range(3):
        translation = np.zeros(3)
        translation[k] = small
        cases.append((translation, np.zeros(3), np.zeros(3)))
    for translation, theta, about in cases:
        kv = _kv_of_field(script, fe, focus, _rigid_field(nodes, theta, about, translation))
        expected = _beam_by_path_length(parameters, focus, translation, theta, about)
        np.testing.assert_allclose(kv, expected, rtol=0.0, atol=0.005 * small,
                                   err_msg=f'translation {translation}, rotation {theta} '
                                   f'about {about}')
    # an axial translation of the offset dish does steer its beam (in the offset plane, y)
    kv = _kv_of_field(script, fe, focus, _rigid_field(nodes, np.zeros(3), np.zeros(3),
                                                      (0.0, 0.0, small)))
    assert kv[1] > 0.1 * small and abs(kv[0]) < 1e-9 * small
    assert script.FEED_EDGE_TAPER_DB == EDGE_TAPER_DB


def test_k_v_of_a_dish_turned_about_its_aperture_centre_follows_the_law_of_reflection(derived,
                                                                                      script):
    """A mirror turned by alpha about a point of its surface turns the ray it reflects there by
    2 alpha in the plane of incidence: the dish turned about the aperture centre's surface
    point about y (normal to the offset plane) turns the central ray, and so the beam, by
    2 alpha; about x by the reflection law's 1.77 alpha. Within 3 % (the beam is the
    illumination-weighted average over the aperture, the law holds for the central ray)."""
    fe = derived['refl']
    parameters = fe.structure.parameters
    focus = derived['focus']
    F, x0 = parameters['focal_length'], parameters['offset']
    vertex = np.asarray(parameters['vertex'])
    centre = vertex + [x0, 0.0, x0 ** 2 / (4.0 * F)]
    incident = (centre - focus) / np.linalg.norm(centre - focus)
    normal = np.array([-x0 / (2.0 * F), 0.0, 1.0])
    normal /= np.linalg.norm(normal)
    np.testing.assert_allclose(incident - 2.0 * (incident @ normal) * normal, [0.0, 0.0, 1.0],
                               atol=1e-12)                 # the central ray leaves along +z
    small = 1e-3
    for axis in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
        turned = small * np.cross(axis, normal)
        reflected = -2.0 * ((incident @ turned) * normal + (incident @ normal) * turned)
        expected = np.array([-reflected[1], reflected[0]])
        kv = _kv_of_field(script, fe, focus, _rigid_field(fe.structure.model.nodes,
                                                          small * axis, centre))
        np.testing.assert_allclose(kv, expected, rtol=0.0, atol=0.03 * np.abs(expected).max(),
                                   err_msg=f'turned about {axis}')
    np.testing.assert_allclose(_kv_of_field(script, fe, focus, _rigid_field(
        fe.structure.model.nodes, [0.0, small, 0.0], centre))[1], 2.0 * small, rtol=0.03)


@pytest.mark.parametrize('diameter', [3.5, 7.5])
def test_the_beam_deviation_of_an_axisymmetric_dish_is_los(script, diameter):
    """The offset-reflector deviation matrix, computed for an axisymmetric dish (offset 0),
    is BDF/F on the lateral axes with Lo's BDF (k = 0.36 for the -10 dB taper), and no axial
    term."""
    F = script.REFL_FOCAL_LENGTH
    G = script.beam_deviation_matrix(diameter, F, 0.0)
    bdf = script.lo_bdf(diameter, F)
    np.testing.assert_allclose(np.diag(G[:, :2]) * F, [bdf, bdf], rtol=0.01)
    assert np.abs(G[:, 2]).max() < 1e-9 and abs(G[0, 1]) < 1e-9 and abs(G[1, 0]) < 1e-9
