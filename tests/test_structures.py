"""Representative ETS-VI structures (apcs_structures.structures) and the FE data checks.

References: the masses and frequencies the builders are meant to have (tools/
derive_ets6_plant.py), plate and rod mass properties, the paraboloid's surface area by
quadrature, and the paper's Fig. 5 statement (one-point model + stiff beam AB -> two-point
model). The checks are fed data broken in one way each.
"""

import math

import numpy as np
import pytest
import scipy.integrate

from apcs_dynamics.modal import lumped_mass_matrix, rigid_body_modes, rigid_mass_properties
from apcs_structures import structures
from apcs_structures.checks import check_fe_modes
from apcs_structures.errors import FEDataError, FEModelError
from apcs_structures.frame import Section, modal_set, solve_modes


@pytest.fixture(scope='module')
def paddle():
    return structures.paddle()


@pytest.fixture(scope='module')
def two_point():
    built = structures.reflector()
    return built, modal_set(built.model, 7, origin=np.zeros(3))


# ---------------------------------------------------------------------------------------------
# Solar paddle
# ---------------------------------------------------------------------------------------------


def test_the_paddle_is_tuned_to_the_ets6_wing_frequencies(paddle):
    np.testing.assert_allclose(paddle.parameters['frequencies_hz'], [0.12, 0.40, 0.70],
                               rtol=1e-5)
    # out-of-plane bending is the lowest mode, then torsion, then in-plane bending
    assert paddle.parameters['mode_index'] == [0, 1, 2]
    modes = solve_modes(paddle.model, 6)
    assert modes.frequencies_hz[0] == pytest.approx(0.12, rel=1e-5)
    # the tuned equivalent spine stays near the lumped model's equivalent beam (within 2x)
    for key, lumped in (('EI_out', 1.23e4), ('EI_in', 4.23e5), ('GJ', 1.67e3)):
        assert 0.5 < paddle.parameters[key] / lumped < 2.0, key


def test_the_paddle_has_the_wing_mass_centre_and_plate_inertia(paddle):
    p = paddle.parameters
    props = rigid_mass_properties(*_full_mass(paddle.model), np.zeros(3))
    panel_mass = p['areal_mass'] * p['width'] * p['panels'] * p['panel_length']
    np.testing.assert_allclose(props.mass, 89.52, rtol=1e-12)
    assert panel_mass == pytest.approx(83.52)
    # yoke: four tubes and a crossbar, analytic rods; the rest of its 6 kg at its hinges
    tube = Section.pipe(0.040, 0.0012)
    mu = structures.CFRP.rho * tube.area
    hw, rw, yl = p['yoke_width'] / 2.0, p['root_width'] / 2.0, p['yoke_length']
    rods = [((0.0, -rw), (yl, -hw)), ((0.0, rw), (yl, hw)),
            ((0.0, -rw), (yl, hw)), ((0.0, rw), (yl, -hw)), ((yl, -hw), (yl, hw))]
    rod_mass = [mu * math.dist(a, b) for a, b in rods]
    hinge = (p['yoke_mass'] - sum(rod_mass)) / 2.0
    first_x = sum(m * 0.5 * (a[0] + b[0]) for m, (a, b) in zip(rod_mass, rods)) \
        + 2 * hinge * yl + panel_mass * (yl + 0.5 * p['panels'] * p['panel_length'])
    np.testing.assert_allclose(props.first_moment, [first_x, 0.0, 0.0], rtol=1e-12,
                               atol=1e-12)
    # about the span axis x: the plate m w^2 / 12, the rods m (y1^2 + y1 y2 + y2^2) / 3, the
    # hinges; plus the tubes' and the spine's own torsional rotary inertia rho I_p L
    i_xx = panel_mass * p['width'] ** 2 / 12.0 + 2 * hinge * hw ** 2 \
        + sum(m * (a[1] ** 2 + a[1] * b[1] + b[1] ** 2) / 3.0 for m, (a, b) in zip(rod_mass, rods))
    along_x = sum(structures.CFRP.rho * tube.polar * math.dist(a, b)
                  * ((b[0] - a[0]) / math.dist(a, b)) ** 2 for a, b in rods)
    spine = p['spine']
    along_x += structures.CFRP.rho * (spine['Iy'] + spine['Iz']) * 12.0
    np.testing.assert_allclose(props.inertia[0, 0], i_xx + along_x, rtol=1e-9)


def _full_mass(model):
    from apcs_structures.frame import assemble
    _, M = assemble(model)
    return M, model.nodes


def test_an_untuned_paddle_keeps_the_spine_it_was_given():
    spine = Section(area=4e-4, Iy=1e-7, Iz=3e-6, J=3e-8, name='spine')
    built = structures.paddle(None, spine=spine)
    spines = {el.section for el in built.model.elements if el.section.name == 'spine'}
    assert spines == {spine}
    assert all(0.05 < f < 2.0 for f in built.parameters['frequencies_hz'])


def test_an_unreachable_paddle_target_is_refused():
    with pytest.raises(FEModelError, match='frequencies_hz'):
        structures.paddle((0.12, -0.4, 0.7))


# ---------------------------------------------------------------------------------------------
# Boom
# ---------------------------------------------------------------------------------------------


def test_the_boom_carries_the_subreflector_at_its_tip():
    built = structures.boom()
    ms = modal_set(built.model, 4)
    p = built.parameters
    np.testing.assert_allclose(ms.mass, p['tube_mass'] + p['tip_mass'], rtol=1e-12)
    np.testing.assert_allclose(ms.center_of_mass[0],
                               (p['tube_mass'] * p['length'] / 2 + p['tip_mass'] * p['length'])
                               / ms.mass, rtol=1e-12)
    # first bending pair: a CFRP tube boom well above the ADCS band and the paddle modes
    assert 3.0 < ms.frequencies[0] / (2 * math.pi) < 15.0
    assert ms.frequencies[1] / ms.frequencies[0] < 1.01


# ---------------------------------------------------------------------------------------------
# Main reflector
# ---------------------------------------------------------------------------------------------


def test_the_reflector_shell_area_and_mass_are_those_of_the_offset_paraboloid(two_point):
    built, ms = two_point
    p = built.parameters
    F, R, offset = p['focal_length'], p['diameter'] / 2, p['offset']
    area, _ = scipy.integrate.dblquad(
        lambda r, t: r * math.sqrt(1 + ((offset + r * math.cos(t)) ** 2
                                        + (r * math.sin(t)) ** 2) / (4 * F * F)),
        0.0, 2 * math.pi, 0.0, R)
    np.testing.assert_allclose(p['shell_area'], area, rtol=1e-4)
    np.testing.assert_allclose(p['shell_mass'], 1.6 * p['shell_area'], rtol=1e-12)
    # about 31 kg like the lumped plant-file reflector (30.9 kg)
    assert 29.0 < ms.mass < 33.0
    np.testing.assert_allclose(ms.mass, p['mass_frame'], rtol=1e-12)


def test_the_reflector_is_held_at_two_hinges_and_its_first_mode_is_a_few_hertz(two_point):
    built, ms = two_point
    assert len(built.model.fixed) == 2
    np.testing.assert_allclose(built.model.nodes[list(built.model.fixed)],
                               structures.REFLECTOR_HINGES, atol=1e-15)
    f = ms.frequencies / (2 * math.pi)
    assert 2.0 < f[0] < 4.0
    # modes well apart (no near-degenerate pair among those Fig. 5 follows)
    assert np.min(np.diff(f) / f[:-1]) > 0.03


def test_the_one_point_model_converges_to_the_two_point_model_as_ab_stiffens(two_point):
    """Fig. 5: H about the body origin (C = E) of the one-point model + beam AB tends to
    H_inf of the two-point model for every retained mode as E_R = G_R grow; modes matched by
    MAC (M of the two-point model; the node numbering is the same)."""
    _, ref = two_point
    n = ref.mode_count
    worst = []
    for ratio in (1.0, 1e2, 1e4, 1e6):
        one = modal_set(structures.reflector_one_point(ratio, ratio).model, n + 3,
                        origin=np.zeros(3))
        cross = one.shapes.T @ ref.mass_matrix @ ref.shapes
        match = np.argmax(cross ** 2, axis=0)
        mac = cross[match, np.arange(n)] ** 2
        H = one.H[:, match] * np.sign(cross[match, np.arange(n)])
        error = np.linalg.norm(H - ref.H, axis=0) / np.linalg.norm(ref.H, axis=0)
        worst.append(error.max())
        if ratio == 1e6:
            assert len(set(match)) == n and np.all(mac > 0.9999), mac
            # frequencies converge like H: ~1/E_R (measured 7e-5 at E_R = 1e6)
            np.testing.assert_allclose(one.frequencies[match], ref.frequencies, rtol=2e-4)
            assert error.max() < 2e-4, error
    # decreasing decade by decade, about as 1/E_R at the stiff end
    assert all(b < a for a, b in zip(worst, worst[1:])), worst
    assert 50.0 < worst[2] / worst[3] < 200.0, worst


def test_a_one_point_model_with_a_soft_ab_is_not_the_two_point_model(two_point):
    _, ref = two_point
    one = modal_set(structures.reflector_one_point(1e-2, 1e-2).model, 4, origin=np.zeros(3))
    # held at one arm, the other on a soft spring: 0.68 of the two-point first frequency
    assert one.frequencies[0] < 0.8 * ref.frequencies[0]


def test_bad_reflector_parameters_are_refused():
    with pytest.raises(FEModelError, match='E_R'):
        structures.reflector_one_point(0.0, 1.0)
    with pytest.raises(FEModelError, match=r"unknown parameter\(s\) \['ribz'\]"):
        structures.reflector(ribz=3)
    with pytest.raises(FEModelError, match='arm_station'):
        structures.reflector(arm_station=9)


# ---------------------------------------------------------------------------------------------
# Checks of FE data from any source
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope='module')
def boom_modes():
    modes = solve_modes(structures.boom(elements=6).model, 5)
    return modes.nodes, modes.M, modes.shapes, modes.omega


def test_good_fe_data_passes_the_checks(boom_modes, two_point):
    nodes, M, shapes, omega = boom_modes
    check_fe_modes(nodes, M, shapes, omega, fixed=(0,))
    _, ms = two_point
    check_fe_modes(ms.nodes, ms.mass_matrix, ms.shapes, ms.frequencies,
                   fixed=tuple(ms.extra['fixed']))


def _broken(kind, nodes, M, shapes, omega):
    M, shapes, omega = M.copy(), shapes.copy(), omega.copy()
    fixed = (0,)
    if kind == 'not normalised':
        shapes[:, 2] *= 1.1
    elif kind == 'wrong size':
        M = M[:-6, :-6]
    elif kind == 'shapes size':
        shapes = shapes[:-1]
    elif kind == 'omega size':
        omega = omega[:-1]
    elif kind == 'not symmetric':
        M[7, 8] += 1e-3 * np.abs(M).max()
    elif kind == 'not definite':
        M[10, 10] = -M[10, 10]
    elif kind == 'zero omega':
        omega[0] = 0.0
    elif kind == 'rigid mode':
        rigid = rigid_body_modes(nodes, nodes[0])[:, 4]      # a turn about the root
        shapes[:, 0] = rigid / math.sqrt(rigid @ M @ rigid)
    elif kind == 'non-finite':
        shapes[15, 1] = np.nan
    elif kind == 'wrong interface':
        fixed = (2,)
    return nodes, M, shapes, omega, fixed


BROKEN = {
    'not normalised': r'not mass-normalised: .* modal masses \[1\. +1\. +1\.21',
    'wrong size': r'mass matrix has shape \(36, 36\), expected \(42, 42\) for 7 nodes',
    'shapes size': r'mode shapes have shape \(41, 5\), expected \(42, n >= 1\)',
    'omega size': r'omega has shape \(4,\), expected \(5,\)',
    'not symmetric': r'mass matrix is not symmetric \(max \|M - M\^T\| = ',
    'not definite': r'mass matrix not positive definite on the free DOFs \(smallest '
                    r'eigenvalue -',
    'zero omega': r'rigid-body mode\(s\) left in a cantilevered set: omega=\[0\.\] rad/s '
                  r'\(modes \[0\]\)',
    'rigid mode': r'mode\(s\) \[0\] move clamped DOFs .* a rigid-body mode left in a '
                  r'cantilevered set',
    'non-finite': r'mode shapes has non-finite values \(first at index \[15, 1\]',
    'wrong interface': r'move clamped DOFs',
}


@pytest.mark.parametrize('kind', sorted(BROKEN))
def test_each_kind_of_bad_fe_data_is_caught_with_a_message_naming_it(kind, boom_modes):
    nodes, M, shapes, omega, fixed = _broken(kind, *boom_modes)
    with pytest.raises(FEDataError, match=BROKEN[kind]):
        check_fe_modes(nodes, M, shapes, omega, where='boom.frd', fixed=fixed)


def test_a_lumped_mass_matrix_without_rotary_inertia_passes_only_as_semi_definite():
    rng = np.random.default_rng(3)
    nodes = rng.uniform(-1, 1, (4, 3))
    M = lumped_mass_matrix(rng.uniform(1, 2, 4))       # rotation DOFs massless
    free = np.arange(6, 24)
    trans = np.array([d for d in free if d % 6 < 3])
    shapes = np.zeros((24, 2))
    shapes[trans, 0] = rng.standard_normal(trans.size)
    shapes[:, 0] /= math.sqrt(shapes[:, 0] @ M @ shapes[:, 0])
    shapes[trans, 1] = rng.standard_normal(trans.size)
    shapes[:, 1] -= (shapes[:, 0] @ M @ shapes[:, 1]) * shapes[:, 0]
    shapes[:, 1] /= math.sqrt(shapes[:, 1] @ M @ shapes[:, 1])
    check_fe_modes(nodes, M, shapes, [3.0, 5.0], fixed=(0,), definite=False)
    with pytest.raises(FEDataError, match='not positive definite on the free DOFs'):
        check_fe_modes(nodes, M, shapes, [3.0, 5.0], fixed=(0,))
