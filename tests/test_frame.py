"""The frame FE model (apcs_structures.frame) against analytic beam results and invariances.

References: Euler-Bernoulli cantilever roots beta_n L = 1.87510, 4.69409, 7.85476 and modal
effective masses (2 sigma_n / beta_n L)^2; fixed-free rod (torsion, axial)
omega_n = (2n - 1) pi / (2L) c; a cantilever with a tip mass and rotary inertia from its
boundary-value problem solved here; rigid-body mass properties of a prism; Eq. 17.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.optimize

from apcs_dynamics.modal import (ModalMomenta, coupling_coefficients, rigid_body_modes,
                                 rigid_mass_properties, skew)
from apcs_structures import structures
from apcs_structures.errors import FEModelError
from apcs_structures.frame import (Element, FrameModel, Material, PointMass, Section, assemble,
                                   element_axes, modal_set, solve_modes, transformed)

STEEL = Material(E=210e9, G=81e9, rho=7850.0, name='steel')
BETA_L = np.array([1.8751040687119611, 4.6940911329741745, 7.8547574382376126])


def sigma(beta_l):
    return (np.sinh(beta_l) - np.sin(beta_l)) / (np.cosh(beta_l) + np.cos(beta_l))


def straight(count, length=2.0, section=None, material=STEEL, start=(0.0, 0.0, 0.0),
             direction=(1.0, 0.0, 0.0), orientation=(0.0, 1.0, 0.0), fixed=(0,),
             point_masses=()):
    section = Section.rect(0.05, 0.02) if section is None else section
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    nodes = np.asarray(start) + np.outer(np.linspace(0.0, length, count + 1), d)
    elements = tuple(Element(i, i + 1, section, material, orientation) for i in range(count))
    return FrameModel(nodes, elements, tuple(point_masses), tuple(fixed), 'beam')


def dominant(shapes, dof):
    """Indices of the modes whose largest translation is along ``dof`` (0, 1, 2)."""
    out = []
    for k in range(shapes.shape[1]):
        t = np.array([np.abs(shapes[d::6, k]).max() for d in range(6)])
        if np.argmax(t[:3]) == dof and t[:3].max() > 1e-3 * np.abs(shapes[:, k]).max():
            out.append(k)
    return out


# ---------------------------------------------------------------------------------------------
# Cantilever frequencies
# ---------------------------------------------------------------------------------------------


def test_cantilever_bending_frequencies_converge_to_euler_bernoulli_in_both_planes():
    section = Section.rect(0.05, 0.02)   # a 0.05 along local y (= global y), b 0.02 along z
    mu = STEEL.rho * section.area
    length = 2.0
    errors = []
    for count in (2, 4, 8, 16):
        modes = solve_modes(straight(count, length, section), 12)
        row = []
        for dof, inertia in ((1, section.Iz), (2, section.Iy)):
            found = modes.omega[dominant(modes.shapes, dof)[:3]]
            exact = BETA_L ** 2 / length ** 2 * math.sqrt(STEEL.E * inertia / mu)
            row.append(np.abs(found / exact - 1.0))
        errors.append(np.concatenate(row))
    errors = np.array(errors)
    # consistent mass: from above (the Rayleigh quotient) and fast (h^4)
    assert np.all(np.diff(errors, axis=0) < 0.0)
    assert np.all(errors[-1] < 1e-4), errors[-1]
    assert np.all(errors[-2] / errors[-1] > 10.0)


def test_rect_dims_are_along_local_y_then_local_z():
    section = Section.rect(0.06, 0.02)
    assert section.shape == 'rect' and section.dims == (0.06, 0.02)
    np.testing.assert_allclose([section.Iz, section.Iy], [0.02 * 0.06 ** 3 / 12,
                                                         0.06 * 0.02 ** 3 / 12], rtol=1e-15)
    # orientation along global z: local y = z, so the stiff direction (a) is now z
    modes = solve_modes(straight(16, section=section, orientation=(0.0, 0.0, 1.0)), 2)
    mu = STEEL.rho * section.area
    soft = BETA_L[0] ** 2 / 4.0 * math.sqrt(STEEL.E * section.Iy / mu)   # moves along local z
    stiff = BETA_L[0] ** 2 / 4.0 * math.sqrt(STEEL.E * section.Iz / mu)  # moves along local y
    np.testing.assert_allclose(modes.omega, [soft, stiff], rtol=1e-5)
    assert dominant(modes.shapes, 1) == [0] and dominant(modes.shapes, 2) == [1]


def test_section_torsion_constants_match_the_tables():
    # square: J = 0.1406 a^4 (Roark); 10:1 strip: 0.312 a b^3; circular tube: J = 2 I exactly
    assert Section.rect(0.1, 0.1).J == pytest.approx(0.1406e-4, rel=2e-3)
    assert Section.rect(0.1, 0.01).J == pytest.approx(0.312 * 0.1 * 0.01 ** 3, rel=2e-3)
    tube = Section.pipe(0.05, 0.002)
    assert tube.J == pytest.approx(2.0 * tube.Iy, rel=1e-15)
    assert tube.area == pytest.approx(math.pi * (0.05 ** 2 - 0.048 ** 2), rel=1e-14)


def test_torsion_and_axial_frequencies_converge_to_the_fixed_free_rod():
    section = Section.rect(0.05, 0.02)
    length = 2.0
    torsion_speed = math.sqrt(STEEL.G * section.J / (STEEL.rho * section.polar))
    axial_speed = math.sqrt(STEEL.E / STEEL.rho)
    previous = None
    for count in (10, 20, 40):
        modes = solve_modes(straight(count, length, section), 60)
        found = []
        for dof, speed in ((3, torsion_speed), (0, axial_speed)):
            share = np.array([np.abs(modes.shapes[dof::6, k]).max()
                              / np.abs(modes.shapes[:, k]).max() for k in range(60)])
            pick = np.flatnonzero(share > 0.999)[:2]
            exact = (2 * np.arange(1, 3) - 1) * math.pi / (2 * length) * speed
            found.append(np.abs(modes.omega[pick] / exact - 1.0))
        found = np.concatenate(found)
        if previous is not None:
            assert np.all(found < previous / 3.5)   # linear elements: h^2
        previous = found
    assert np.all(previous < 1e-3), previous


def tip_mass_frequency(EI, mu, L, M, J):
    """Lowest omega [rad/s] of a uniform cantilever with a tip mass M and rotary inertia J:
    w = A (cosh bx - cos bx) + B (sinh bx - sin bx) meets the clamp; at x = L the natural
    conditions of the Lagrangian with the tip's kinetic energy 1/2 M dw(L)^2 + 1/2 J dw_x(L)^2,
    EI w_xx(L) = J omega^2 w_x(L) and EI w_xxx(L) = -M omega^2 w(L), have a non-zero (A, B)."""
    def determinant(beta):
        w2 = beta ** 4 * EI / mu
        c, s, ch, sh = (math.cos(beta * L), math.sin(beta * L), math.cosh(beta * L),
                        math.sinh(beta * L))
        w = (ch - c, sh - s)
        dw = (beta * (sh + s), beta * (ch - c))
        ddw = (beta ** 2 * (ch + c), beta ** 2 * (sh + s))
        dddw = (beta ** 3 * (sh - s), beta ** 3 * (ch + c))
        rows = [[EI * ddw[i] - J * w2 * dw[i] for i in range(2)],
                [EI * dddw[i] + M * w2 * w[i] for i in range(2)]]
        return rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0]

    grid = np.linspace(0.01, 2.0, 4000) / L
    values = [determinant(b) for b in grid]
    first = next(i for i in range(len(grid) - 1) if values[i] * values[i + 1] < 0.0)
    beta = scipy.optimize.brentq(determinant, grid[first], grid[first + 1], xtol=1e-15)
    return beta ** 2 * math.sqrt(EI / mu)


def test_the_tip_mass_frequency_equation_has_the_known_limits():
    EI, mu, L = 2.0e4, 0.6, 2.0
    # no tip: beta_1 L = 1.87510; heavy tip: omega^2 = 3 EI / ((M + 33/140 mu L) L^3)
    np.testing.assert_allclose(tip_mass_frequency(EI, mu, L, 0.0, 0.0),
                               BETA_L[0] ** 2 / L ** 2 * math.sqrt(EI / mu), rtol=1e-10)
    heavy = 500.0
    np.testing.assert_allclose(tip_mass_frequency(EI, mu, L, heavy, 0.0),
                               math.sqrt(3 * EI / ((heavy + 33 / 140 * mu * L) * L ** 3)),
                               rtol=1e-6)
    # a tip inertia only lowers it
    assert tip_mass_frequency(EI, mu, L, 5.0, 0.5) < tip_mass_frequency(EI, mu, L, 5.0, 0.0)


def test_a_cantilever_with_a_tip_mass_and_inertia_matches_its_frequency_equation():
    built = structures.boom()      # CFRP tube along x, tip 7.36 kg with rotary inertia
    params = built.parameters
    section = Section.pipe(params['r_outer'], params['thickness'])
    EI = structures.CFRP.E * section.Iy
    mu = structures.CFRP.rho * section.area
    modes = solve_modes(built.model, 2)
    inertia = np.asarray(params['tip_inertia'])
    # bending along y turns the tip about z, along z about y; the larger inertia is lower
    exact = sorted(tip_mass_frequency(EI, mu, params['length'], params['tip_mass'], J)
                   for J in (inertia[2, 2], inertia[1, 1]))
    np.testing.assert_allclose(modes.omega, exact, rtol=1e-6)


# ---------------------------------------------------------------------------------------------
# Free-free beam: rigid-body modes and mass properties
# ---------------------------------------------------------------------------------------------


def skew_beam(rotary_inertia=False):
    start = np.array([0.3, -0.7, 1.1])
    direction = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    section = Section.rect(0.08, 0.03)
    model = straight(7, 1.7, section, STEEL, start, direction, (0.0, 0.0, 1.0), fixed=())
    return model, start, direction, section


def test_the_six_rigid_body_modes_carry_no_strain_energy():
    model, *_ = skew_beam()
    K, M = assemble(model)
    R = rigid_body_modes(model.nodes, np.array([0.4, 0.1, -0.2]))
    residual = np.abs(K @ R).max() / (np.abs(K).max() * np.abs(R).max())
    assert residual < 1e-12
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-6 * np.abs(K).max() * 1e-9)


@pytest.mark.parametrize('rotary_inertia', [False, True])
def test_the_mass_matrix_gives_the_rod_mass_first_moment_and_inertia(rotary_inertia):
    model, start, direction, section = skew_beam()
    K, M = assemble(model, rotary_inertia=rotary_inertia)
    length = 1.7
    mass = STEEL.rho * section.area * length
    centre = start + 0.5 * length * direction
    axes = element_axes(model.nodes[0], model.nodes[1], (0.0, 0.0, 1.0))
    x, y, z = axes
    rho_l = STEEL.rho * length
    inertia_c = rho_l * section.polar * np.outer(x, x) \
        + mass * length ** 2 / 12.0 * (np.outer(y, y) + np.outer(z, z))
    if rotary_inertia:   # the section's own inertia about y and z: the full prism
        inertia_c += rho_l * (section.Iy * np.outer(y, y) + section.Iz * np.outer(z, z))
    origin = np.array([-1.0, 0.5, 2.0])
    c = centre - origin
    expected = inertia_c + mass * (c @ c * np.eye(3) - np.outer(c, c))
    props = rigid_mass_properties(M, model.nodes, origin)
    np.testing.assert_allclose(props.mass, mass, rtol=1e-13)
    np.testing.assert_allclose(props.first_moment, mass * c, rtol=1e-12)
    np.testing.assert_allclose(props.inertia, expected, rtol=1e-12, atol=1e-12 * mass)


# ---------------------------------------------------------------------------------------------
# Effective masses
# ---------------------------------------------------------------------------------------------


def test_cantilever_effective_mass_fractions_match_the_analytic_ones():
    section = Section.rect(0.05, 0.02)   # not square: y and z modes do not pair up and mix
    model = straight(40, 2.0, section)
    mass = STEEL.rho * section.area * 2.0
    ms = modal_set(model, 12)
    fraction = ms.P[2] ** 2 / mass
    z_modes = [k for k in range(12) if fraction[k] > 1e-6][:3]
    np.testing.assert_allclose(fraction[z_modes], (2 * sigma(BETA_L) / BETA_L) ** 2,
                               rtol=2e-4)
    assert fraction[z_modes[0]] == pytest.approx(0.6131, abs=1e-4)


def test_all_modes_together_carry_the_total_mass_less_a_root_share_that_vanishes_with_h():
    # with every free mode, sum P P^T = m - R_c^T (M_cc - M_cf M_ff^-1 M_fc) R_c (R_c the rigid
    # translations at the clamped DOFs): the mass the clamp holds through the consistent
    # coupling of the first element; it scales with the element mass m_e, so -> m
    section = Section.rect(0.05, 0.02)
    mass = STEEL.rho * section.area * 2.0
    share = []
    for count in (5, 20):
        model = straight(count, 2.0, section)
        ms = modal_set(model, 6 * count)
        K, M = assemble(model)
        c, f = np.arange(6), np.arange(6, 6 * (count + 1))
        schur = M[np.ix_(c, c)] - M[np.ix_(c, f)] @ np.linalg.solve(M[np.ix_(f, f)],
                                                                    M[np.ix_(f, c)])
        held = np.diag(schur)[0:3]
        np.testing.assert_allclose(np.diag(ms.effective_mass()), mass - held, rtol=1e-9)
        share.append(held / (mass / count))
    np.testing.assert_allclose(share[1], share[0], rtol=1e-2)
    assert np.all(share[1] < 0.5)     # below half an element's mass: > 97.5 % at 20 elements


# ---------------------------------------------------------------------------------------------
# Invariances: moved model, Eq. 17
# ---------------------------------------------------------------------------------------------


def l_frame(rotation=np.eye(3), shift=np.zeros(3)):
    """An L-frame (unequal legs, rect section, tip mass with full inertia), turned and
    moved: nodes r -> C r + d, orientations and inertias turned."""
    section = Section.rect(0.04, 0.015)
    leg_a = [np.array([0.25 * i, 0.0, 0.0]) for i in range(5)]
    leg_b = [np.array([1.0, 0.0, 0.3 * i]) for i in range(1, 5)]
    nodes = np.array([rotation @ p + shift for p in leg_a + leg_b])
    orient = [(0.0, 0.0, 1.0)] * 4 + [(1.0, 0.0, 0.0)] * 4
    elements = tuple(Element(i, i + 1, section, STEEL, tuple(rotation @ np.array(o)))
                     for i, o in enumerate(orient))
    inertia = np.array([[0.02, 0.003, -0.001], [0.003, 0.05, 0.002], [-0.001, 0.002, 0.03]])
    tip = PointMass(8, 1.5, rotation @ inertia @ rotation.T)
    return FrameModel(nodes, elements, (tip,), (0,), 'l_frame')


def rotation_matrix():
    q, _ = np.linalg.qr(np.random.default_rng(7).standard_normal((3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_a_turned_and_moved_model_has_the_same_frequencies_and_turned_momenta():
    C, d = rotation_matrix(), np.array([2.0, -1.0, 0.5])
    origin = np.array([0.5, 0.2, -0.3])
    still = modal_set(l_frame(), 8, origin=origin)
    moved = modal_set(l_frame(C, d), 8, origin=C @ origin + d)
    # round-off: omega^2 spans 7 decades in this mesh
    np.testing.assert_allclose(moved.frequencies, still.frequencies, rtol=1e-8)
    # shapes come with arbitrary signs: match them on P and H
    sign = np.sign(np.einsum('ik,ik->k', C @ still.P, moved.P)
                   + np.einsum('ik,ik->k', C @ still.H, moved.H))
    np.testing.assert_allclose(moved.P * sign, C @ still.P, atol=1e-10 * np.abs(still.P).max())
    np.testing.assert_allclose(moved.H * sign, C @ still.H, atol=1e-10 * np.abs(still.H).max())
    np.testing.assert_allclose(moved.mass, still.mass, rtol=1e-13)
    np.testing.assert_allclose(moved.inertia, C @ still.inertia @ C.T,
                               atol=1e-12 * np.abs(still.inertia).max())
    np.testing.assert_allclose(moved.center_of_mass, C @ still.center_of_mass + d, atol=1e-12)


def test_transformed_turns_nodes_orientations_and_inertias_like_the_hand_built_model():
    C, d = rotation_matrix(), np.array([2.0, -1.0, 0.5])
    by_hand, turned = l_frame(C, d), transformed(l_frame(), C, d)
    np.testing.assert_allclose(turned.nodes, by_hand.nodes, atol=1e-15)
    for a, b in zip(turned.elements, by_hand.elements):
        np.testing.assert_allclose(a.orientation, b.orientation, atol=1e-15)
    np.testing.assert_allclose(turned.point_masses[0].inertia, by_hand.point_masses[0].inertia,
                               atol=1e-15)
    with pytest.raises(FEModelError, match='not a rotation matrix'):
        transformed(l_frame(), np.diag([1.0, 1.0, -1.0]))


def test_h_about_another_origin_follows_the_parallel_axis_theorem():
    a, b = np.array([0.0, 0.0, 0.0]), np.array([1.3, -0.4, 0.9])
    about_a = modal_set(l_frame(), 6, origin=a)
    about_b = modal_set(l_frame(), 6, origin=b)
    np.testing.assert_allclose(about_b.P, about_a.P, rtol=0, atol=1e-13)
    np.testing.assert_allclose(about_b.H, about_a.H - skew(b - a) @ about_a.P, rtol=0,
                               atol=1e-12 * np.abs(about_a.H).max())


def test_omega_ar_does_not_depend_on_the_appendage_origin_eq_17():
    C, R0 = rotation_matrix(), np.array([1.0, 2.0, -0.5])   # O_A = FE origin at R0
    reference = None
    for r in (np.zeros(3), np.array([1.0, 0.0, 0.6]), np.array([-3.0, 4.0, 2.0])):
        ms = modal_set(l_frame(), 6, origin=r)
        _, omega_ar = coupling_coefficients(ModalMomenta(ms.P, ms.H), C, R0 + C @ r)
        if reference is None:
            reference = omega_ar
        np.testing.assert_allclose(omega_ar, reference, rtol=0,
                                   atol=1e-12 * np.abs(reference).max())


# ---------------------------------------------------------------------------------------------
# Solver paths, output conventions
# ---------------------------------------------------------------------------------------------


def test_the_sparse_solver_gives_the_dense_modes():
    model = l_frame()
    dense = solve_modes(model, 6)
    sparse = solve_modes(model, 6, dense_limit=0)
    np.testing.assert_allclose(sparse.omega, dense.omega, rtol=1e-9)
    np.testing.assert_allclose(sparse.shapes, dense.shapes, atol=1e-7 * np.abs(dense.shapes).max())


def test_shapes_are_mass_normalised_and_zero_at_the_clamped_node():
    modes = solve_modes(l_frame(), 8)
    np.testing.assert_allclose(modes.shapes.T @ modes.M @ modes.shapes, np.eye(8), atol=1e-10)
    np.testing.assert_allclose(modes.shapes.T @ modes.K @ modes.shapes,
                               np.diag(modes.omega ** 2), atol=1e-8 * modes.omega[-1] ** 2)
    assert np.all(modes.shapes[0:6] == 0.0)
    assert list(modes.fixed_dofs) == list(range(6))


# ---------------------------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------------------------


def good():
    return straight(4, 1.0, Section.rect(0.05, 0.02))


def with_element(model, index=0, **changes):
    elements = list(model.elements)
    elements[index] = replace(elements[index], **changes)
    return replace(model, elements=tuple(elements))


BAD = {
    'node index': (lambda m: with_element(m, 1, j=9), r'node index 9 out of range 0\.\.4'),
    'zero length': (lambda m: replace(m, nodes=np.vstack([m.nodes[:2], m.nodes[1:2],
                                                          m.nodes[3:]])),
                    r'element 1 \(1, 2\): zero-length element'),
    'same node': (lambda m: with_element(m, 2, j=2), r'both ends are node 2'),
    'orientation parallel': (lambda m: with_element(m, 0, orientation=(2.0, 0.0, 0.0)),
                             r'orientation \(2\.0, 0\.0, 0\.0\) is parallel'),
    'E': (lambda m: with_element(m, material=replace(STEEL, E=0.0)), r'steel\' E = 0\.0'),
    'G': (lambda m: with_element(m, material=replace(STEEL, G=-1.0)), r'steel\' G = -1\.0'),
    'rho': (lambda m: with_element(m, material=replace(STEEL, rho=0.0)),
            r'steel\' rho = 0\.0'),
    'area': (lambda m: with_element(m, section=replace(m.elements[0].section, area=0.0)),
             r'area = 0\.0'),
    'Iy': (lambda m: with_element(m, section=replace(m.elements[0].section, Iy=-1e-8)),
           r'Iy = -1e-08'),
    'Iz': (lambda m: with_element(m, section=replace(m.elements[0].section, Iz=float('nan'))),
           r'Iz = nan'),
    'J': (lambda m: with_element(m, section=replace(m.elements[0].section, J=0.0)),
          r'J = 0\.0'),
    'point mass node': (lambda m: replace(m, point_masses=(PointMass(7, 1.0),)),
                        r'point mass 0: node index 7 out of range'),
    'point mass value': (lambda m: replace(m, point_masses=(PointMass(2, -1.0),)),
                         r'mass -1\.0 kg, expected finite and >= 0'),
    'point inertia': (lambda m: replace(m, point_masses=(PointMass(2, 1.0, -np.eye(3)),)),
                      r'inertia not positive semi-definite'),
    'clamped index': (lambda m: replace(m, fixed=(11,)), r'clamped node index 11 out of range'),
    'no clamp': (lambda m: replace(m, fixed=()), r'no clamped node \(fixed = \(\)\)'),
    'loose node': (lambda m: replace(m, nodes=np.vstack([m.nodes, [[5.0, 5.0, 5.0]]])),
                   r'node\(s\) \[5\] on no element'),
}


@pytest.mark.parametrize('case', sorted(BAD))
def test_a_malformed_model_is_refused_naming_the_value(case):
    mutate, message = BAD[case]
    with pytest.raises(FEModelError, match=message):
        solve_modes(mutate(good()), 2)


def test_a_part_not_held_by_a_clamped_node_is_a_rigid_body_mode_left_in_the_set():
    model = good()
    # a second beam, nodes 5-6, connected to nothing clamped
    nodes = np.vstack([model.nodes, [[0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]])
    floating = Element(5, 6, model.elements[0].section, STEEL, (0.0, 1.0, 0.0))
    bad = replace(model, nodes=nodes, elements=model.elements + (floating,))
    with pytest.raises(FEModelError, match=r'rigid-body mode\(s\) left in a cantilevered set: '
                                           r'omega=\[.*\] rad/s: node\(s\) \[5, 6\]') as info:
        solve_modes(bad, 3)
    # the omegas reported are the six zero-frequency modes, at round-off
    reported = [float(v) for v in str(info.value).split('[')[1].split(']')[0].split()]
    assert len(reported) == 6 and max(reported) < 1e-3


@pytest.mark.parametrize('count', [0, 25, 2.0])
def test_a_mode_count_beyond_the_free_dofs_is_refused(count):
    with pytest.raises(FEModelError, match=rf'count = {count!r} modes asked, expected 1\.\.24'):
        solve_modes(good(), count)


def test_a_bad_origin_or_damping_is_refused():
    with pytest.raises(FEModelError, match='origin'):
        modal_set(good(), 2, origin=[0.0, 1.0])
    with pytest.raises(FEModelError, match='damping'):
        modal_set(good(), 2, damping=[0.01, -0.01])
