"""NASA 42 Flex files (docs/FLEX42.md): read, write, and the mapping onto ModalSet (Eq. 16-17)."""

import numpy as np
import pytest

from apcs_dynamics.modal import (ModalMomenta, coupling_coefficients, modal_momenta,
                                 rigid_mass_properties, skew)
from apcs_structures.errors import FEDataError
from apcs_structures.flex42 import (Flex42Model, Nodes42, flex42_text, flex42_to_modal_set,
                                    modal_set_to_flex42, modal_set_to_nodes42, read_flex42,
                                    read_nodes42, write_flex42, write_nodes42)
from apcs_structures.modalset import ModalSet
from plants import random_fe_model

# A flex file written by hand from the format in docs/FLEX42.md: two modes with modal masses
# 2 and 0.5 (not mass-normalised), three analysis nodes, one joint, comments with and without
# '!', a blank line, and the "[EOF]" trailer 42 never reads. Line numbers matter below.
HAND_WRITTEN = [
    '<<<<<<<<<<<<<<  Flexible Body Inputs for 42  >>>>>>>>>>>>>>>>>>>',   # 1
    'hand written two-mode panel            ! Description',               # 2
    '2                                      ! Number of Flex Modes',      # 3
    '*** Initial Modal States x, u ***',                                   # 4
    '0.001   0.0    ! Mode 0  x, u',                                       # 5
    '-2.5E-4 0.01   ! Mode 1  x, u',                                       # 6
    '*** Joint Node Mode Shapes ***',                                      # 7
    '*** Non-zero Translation Mode Shape (PSI) Elements ***',              # 8
    '1                ! Number of non-zero elements',                     # 9
    '  1  0  2  0.125    ! [Mode] [Joint] [Axis] Value',                   # 10
    '*** Non-zero Rotation Mode Shape (THETA) Elements ***',               # 11
    '0                ! Number of non-zero elements',                     # 12
    '*** Analysis Node Mode Shapes ***',                                   # 13
    '*** Non-zero Translation Mode Shape (PSI) Elements ***',              # 14
    '4                ! Number of non-zero elements',                     # 15
    '  0  0  2  0.2      [Mode] [Node] [Axis] Value',                      # 16
    '  0  2  2  0.4      ! [Mode] [Node] [Axis] Value',                    # 17
    '  1  1  0  -0.3     ! [Mode] [Node] [Axis] Value',                    # 18
    '  1  2  1  .05      ! [Mode] [Node] [Axis] Value',                    # 19
    '*** Non-zero Rotation Mode Shape (THETA) Elements ***',               # 20
    '2                ! Number of non-zero elements',                     # 21
    '  0  2  0  1.5e-2   ! [Mode] [Node] [Axis] Value',                    # 22
    '',                                                                    # 23
    '  1  0  2  -7E-3    ! [Mode] [Node] [Axis] Value',                    # 24
    '*** Non-zero Mass Matrix Elements ***',                               # 25
    '2                ! Number of non-zero elements',                     # 26
    '0 0  2.0         ! [Row] [Col] Value',                                # 27
    '1 1  0.5         ! [Row] [Col] Value',                                # 28
    '*** Non-zero Stiffness Matrix Elements ***',                          # 29
    '2                ! Number of non-zero elements',                     # 30
    '0 0  50.0        ! [Row] [Col] Value',                                # 31
    '1 1  200.0       ! [Row] [Col] Value',                                # 32
    '*** Non-zero Damping Matrix Elements ***',                            # 33
    '2                ! Number of non-zero elements',                     # 34
    '0 0  0.4         ! [Row] [Col] Value',                                # 35
    '1 1  0.2         ! [Row] [Col] Value',                                # 36
    '*** Linear Momentum Modal Integral, Pf, 3 x Nf ***',                  # 37
    '0.5  -1.0  2.0   ! Mode 0, [x y z]',                                  # 38
    '0.0   0.25 -0.5  ! Mode 1, [x y z]',                                  # 39
    '*** Angular Momentum Modal Integral, Hf, 3 x Nf ***',                 # 40
    '3.0   1.0  -4.0  ! Mode 0, [x y z]',                                  # 41
    '-1.5  0.0   2.0  ! Mode 1, [x y z]',                                  # 42
    '*** Linear Modal Integral, L, 3 x 3 x Nf ***',                        # 43
    '1                ! Number of non-zero elements',                     # 44
    '0 1 1  0.75      ! [i] [j] [Mode] Value',                             # 45
    '*** Angular Modal Integral, N, 3 x 3 x Nf x Nf ***',                  # 46
    '1                ! Number of non-zero elements',                     # 47
    '2 2 0 1  -0.125  ! [i] [j] [Mode] [Mode] Value',                      # 48
    '[EOF]',                                                               # 49
]

# The older layout (42 with flex node locations in the flex file, as its F06To42Flex.m wrote).
LEGACY_NODES = [
    '*** Analysis Node Locations ***',
    '3                ! Number of Analysis Nodes',
    '101   1.0  0.0  0.0    ! Node ID, location, m',
    '102   2.0  0.5  0.0    ! Node ID, location, m',
    '103   3.0  0.0  -0.5   ! Node ID, location, m',
]


def write_lines(tmp_path, lines, name='Flex_Test.txt'):
    path = tmp_path / name
    path.write_text('\n'.join(lines) + '\n')
    return path


def random_model(seed, modes=3, nodes=4, joints=2, legacy=False):
    """A Flex42Model with every section filled with random numbers (some exact zeros)."""
    rng = np.random.default_rng(seed)

    def sparse(shape):
        values = rng.standard_normal(shape) * 10.0 ** rng.uniform(-8, 3, shape)
        return np.where(rng.uniform(size=shape) < 0.3, 0.0, values)
    factor = rng.standard_normal((modes, modes))
    mass = factor @ factor.T + modes * np.eye(modes)
    factor = rng.standard_normal((modes, modes))
    stiffness = factor @ factor.T + modes * np.eye(modes)
    return Flex42Model(
        description=f'random model {seed}', initial_eta=rng.standard_normal(modes),
        initial_xi=rng.standard_normal(modes), joint_psi=sparse((joints, 3, modes)),
        joint_theta=sparse((joints, 3, modes)), node_psi=sparse((nodes, 3, modes)),
        node_theta=sparse((nodes, 3, modes)), mass_matrix=mass, stiffness_matrix=stiffness,
        damping_matrix=0.01 * mass + 0.001 * stiffness, Pf=sparse((3, modes)),
        Hf=sparse((3, modes)), L=sparse((3, 3, modes)), N=sparse((3, 3, modes, modes)),
        node_ids=rng.integers(1, 10 ** 6, nodes) if legacy else None,
        node_positions_B=rng.standard_normal((nodes, 3)) if legacy else None)


def random_modal_set(seed, nodes=6, modes=4, lumped=True):
    """Interface-fixed modes of a random FE structure (node 0 clamped), with P and H from
    modal_momenta about a non-zero origin."""
    coordinates, mass_matrix, shapes, omega = random_fe_model(seed, nodes, modes, lumped)
    rng = np.random.default_rng(seed + 1000)
    origin = coordinates[0]
    momenta = modal_momenta(mass_matrix, shapes, coordinates, origin)
    rigid = rigid_mass_properties(mass_matrix, coordinates, origin)
    return ModalSet(name=f'random {seed}', frequencies=omega,
                    damping=rng.uniform(0.001, 0.05, modes), P=momenta.P, H=momenta.H,
                    origin=origin, mass=rigid.mass,
                    center_of_mass=origin + rigid.first_moment / rigid.mass,
                    inertia=rigid.inertia, nodes=coordinates, mass_matrix=mass_matrix,
                    shapes=shapes)


def inertia_about_cm(modal_set):
    offset = skew(modal_set.center_of_mass - modal_set.origin)
    return modal_set.inertia + modal_set.mass * offset @ offset


def assert_models_equal(a, b):
    for name in ('initial_eta', 'initial_xi', 'joint_psi', 'joint_theta', 'node_psi',
                 'node_theta', 'mass_matrix', 'stiffness_matrix', 'damping_matrix', 'Pf', 'Hf',
                 'L', 'N'):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.description == b.description
    if a.node_ids is None:
        assert b.node_ids is None
    else:
        np.testing.assert_array_equal(a.node_ids, b.node_ids)
        np.testing.assert_array_equal(a.node_positions_B, b.node_positions_B)


# --- file round trips ------------------------------------------------------------------------

@pytest.mark.parametrize('legacy', [False, True])
def test_a_written_file_reads_back_to_the_same_model_and_rewrites_byte_for_byte(tmp_path,
                                                                                 legacy):
    model = random_model(1, legacy=legacy)
    first = tmp_path / 'first.txt'
    write_flex42(model, first)
    again = read_flex42(first, joint_count=2)
    assert_models_equal(model, again)
    second = tmp_path / 'second.txt'
    write_flex42(again, second)
    assert first.read_bytes() == second.read_bytes()


def test_the_hand_written_file_rewrites_to_a_file_that_reads_to_the_same_numbers(tmp_path):
    model = read_flex42(write_lines(tmp_path, HAND_WRITTEN))
    rewritten = tmp_path / 'rewritten.txt'
    write_flex42(model, rewritten)
    assert_models_equal(model, read_flex42(rewritten))
    assert flex42_text(read_flex42(rewritten)) == rewritten.read_text()


def test_every_data_line_written_carries_a_comment_as_42s_fscanf_needs():
    text = flex42_text(random_model(2))
    data = [line for line in text.splitlines()
            if line[:1] not in ('*', '<', '[') and line.strip()]
    assert data and all('!' in line for line in data)


def test_a_node_file_round_trips_and_reads_42s_quoted_comments(tmp_path):
    path = tmp_path / 'Nodes.txt'
    path.write_text('<<< Body Node Inputs for 42 >>>\nPanel nodes   ! Description\n'
                    '2        ! Number of Nodes\n*** Node Location, Comment ***\n'
                    '-1.0  0.0  2.5   "Wheel bracket"\n 1.0 -1.0  1.5   "Gyro"\n')
    nodes = read_nodes42(path)
    np.testing.assert_array_equal(nodes.positions_B, [[-1.0, 0.0, 2.5], [1.0, -1.0, 1.5]])
    assert nodes.comments == ('Wheel bracket', 'Gyro')
    write_nodes42(nodes, tmp_path / 'again.txt')
    again = read_nodes42(tmp_path / 'again.txt')
    np.testing.assert_array_equal(again.positions_B, nodes.positions_B)
    assert again.comments == nodes.comments and again.description == 'Panel nodes'
    write_nodes42(again, tmp_path / 'third.txt')
    assert (tmp_path / 'third.txt').read_bytes() == (tmp_path / 'again.txt').read_bytes()


# --- the hand-written 42 file ----------------------------------------------------------------

def test_a_hand_written_42_file_parses_to_the_numbers_it_holds(tmp_path):
    model = read_flex42(write_lines(tmp_path, HAND_WRITTEN))
    assert model.mode_count == 2 and model.description == 'hand written two-mode panel'
    np.testing.assert_array_equal(model.initial_eta, [0.001, -2.5e-4])
    np.testing.assert_array_equal(model.initial_xi, [0.0, 0.01])
    assert model.joint_psi.shape == (1, 3, 2) and model.joint_psi[0, 2, 1] == 0.125
    assert np.count_nonzero(model.joint_psi) == 1 and not np.any(model.joint_theta)
    assert model.node_psi.shape == (3, 3, 2)
    expected_psi = np.zeros((3, 3, 2))
    expected_psi[0, 2, 0], expected_psi[2, 2, 0] = 0.2, 0.4
    expected_psi[1, 0, 1], expected_psi[2, 1, 1] = -0.3, 0.05
    np.testing.assert_array_equal(model.node_psi, expected_psi)
    expected_theta = np.zeros((3, 3, 2))
    expected_theta[2, 0, 0], expected_theta[0, 2, 1] = 0.015, -0.007
    np.testing.assert_array_equal(model.node_theta, expected_theta)
    np.testing.assert_array_equal(model.mass_matrix, np.diag([2.0, 0.5]))
    np.testing.assert_array_equal(model.stiffness_matrix, np.diag([50.0, 200.0]))
    np.testing.assert_array_equal(model.damping_matrix, np.diag([0.4, 0.2]))
    np.testing.assert_array_equal(model.Pf, [[0.5, 0.0], [-1.0, 0.25], [2.0, -0.5]])
    np.testing.assert_array_equal(model.Hf, [[3.0, -1.5], [1.0, 0.0], [-4.0, 2.0]])
    assert model.L[0, 1, 1] == 0.75 and np.count_nonzero(model.L) == 1
    assert model.N[2, 2, 0, 1] == -0.125 and np.count_nonzero(model.N) == 1
    assert model.node_ids is None


def test_the_hand_written_file_gives_mass_normalised_modes_and_coupling(tmp_path):
    model = read_flex42(write_lines(tmp_path, HAND_WRITTEN))
    # w_k = sqrt(Kf/Mf) = 5 and 20 rad/s; zeta_k = Cf / (2 w Mf) = 0.02 and 0.01
    modal = flex42_to_modal_set(model, np.zeros(3), 'panel', mass=10.0,
                                center_of_mass=np.zeros(3), inertia_cm=np.eye(3),
                                allow_zero_coupling=False)
    np.testing.assert_allclose(modal.frequencies, [5.0, 20.0], rtol=1e-15)
    np.testing.assert_allclose(modal.damping, [0.02, 0.01], rtol=1e-14)
    # mass-normalising divides mode k by sqrt(Mf_kk): sqrt(2) and sqrt(0.5)
    np.testing.assert_allclose(modal.P, model.Pf / np.sqrt([2.0, 0.5]), rtol=1e-15)
    np.testing.assert_allclose(modal.H, model.Hf / np.sqrt([2.0, 0.5]), rtol=1e-15)
    np.testing.assert_allclose(modal.extra['initial_xi'], [0.001 * np.sqrt(2.0),
                                                           -2.5e-4 * np.sqrt(0.5)], rtol=1e-15)


def test_the_older_layout_with_node_locations_reads_ids_and_positions(tmp_path):
    lines = HAND_WRITTEN[:6] + LEGACY_NODES + HAND_WRITTEN[6:]
    model = read_flex42(write_lines(tmp_path, lines))
    np.testing.assert_array_equal(model.node_ids, [101, 102, 103])
    np.testing.assert_array_equal(model.node_positions_B,
                                  [[1.0, 0.0, 0.0], [2.0, 0.5, 0.0], [3.0, 0.0, -0.5]])
    np.testing.assert_array_equal(model.Pf, [[0.5, 0.0], [-1.0, 0.25], [2.0, -0.5]])
    write_flex42(model, tmp_path / 'again.txt')
    assert_models_equal(model, read_flex42(tmp_path / 'again.txt'))


# --- ModalSet <-> flex42 ---------------------------------------------------------------------

@pytest.mark.parametrize('lumped', [True, False])
def test_a_modal_set_exported_to_a_flex_file_and_imported_again_is_the_same(tmp_path, lumped):
    original = random_modal_set(3, lumped=lumped)
    write_flex42(modal_set_to_flex42(original), tmp_path / 'Flex.txt')
    write_nodes42(modal_set_to_nodes42(original), tmp_path / 'Nodes.txt')
    back = flex42_to_modal_set(read_flex42(tmp_path / 'Flex.txt'), original.origin, 'back',
                               mass=original.mass, center_of_mass=original.center_of_mass,
                               inertia_cm=inertia_about_cm(original),
                               nodes=read_nodes42(tmp_path / 'Nodes.txt'))
    np.testing.assert_allclose(back.frequencies, original.frequencies, rtol=1e-12)
    np.testing.assert_allclose(back.damping, original.damping, rtol=1e-12)
    scale_p, scale_h = np.max(np.abs(original.P)), np.max(np.abs(original.H))
    np.testing.assert_allclose(back.P, original.P, rtol=1e-12, atol=1e-12 * scale_p)
    np.testing.assert_allclose(back.H, original.H, rtol=1e-12, atol=1e-12 * scale_h)
    np.testing.assert_allclose(back.shapes, original.shapes, rtol=0, atol=0)
    np.testing.assert_allclose(back.nodes, original.nodes, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(back.inertia, original.inertia, rtol=1e-12, atol=1e-12)


def test_exported_pf_and_hf_are_the_body_frame_coupling_coefficients_of_eq_16():
    modal = random_modal_set(4)
    rng = np.random.default_rng(5)
    dcm, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    dcm *= np.sign(np.linalg.det(dcm))
    R = np.array([1.5, -0.5, 2.0])
    model = modal_set_to_flex42(modal, dcm_BA=dcm, origin_B=R)
    omega_at, omega_ar = coupling_coefficients(ModalMomenta(modal.P, modal.H), dcm, R)
    np.testing.assert_allclose(model.Pf, omega_at, rtol=1e-14)
    np.testing.assert_allclose(model.Hf, omega_ar, rtol=1e-14)
    # the node file and the node shapes are turned into B with the same pose
    nodes = modal_set_to_nodes42(modal, dcm_BA=dcm, origin_B=R)
    np.testing.assert_allclose(nodes.positions_B[2], R + dcm @ (modal.nodes[2] - modal.origin),
                               rtol=1e-14)
    np.testing.assert_allclose(model.node_psi[2], dcm @ modal.shapes[12:15], rtol=1e-13,
                               atol=1e-15)
    # and 42's P and H recomputed in B from those nodes are Pf and Hf
    B_modes = modal_momenta(_rotated_mass(modal, dcm), _rotated_shapes(modal, dcm),
                            nodes.positions_B, np.zeros(3))
    np.testing.assert_allclose(B_modes.P, model.Pf, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(B_modes.H, model.Hf, rtol=1e-10, atol=1e-12)


def _block_rotation(modal, dcm):
    count = modal.nodes.shape[0]
    return np.kron(np.eye(2 * count), dcm)


def _rotated_mass(modal, dcm):
    T = _block_rotation(modal, dcm)
    return T @ modal.mass_matrix @ T.T


def _rotated_shapes(modal, dcm):
    return _block_rotation(modal, dcm) @ modal.shapes


def test_omega_ar_from_one_flex_file_is_the_same_for_two_named_origins(tmp_path):
    """Eq. 17: H moves with the origin, Omega_AR = C H + (R x) C P does not."""
    model = read_flex42(write_lines(tmp_path, HAND_WRITTEN))
    rng = np.random.default_rng(6)
    dcm_SB, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    dcm_SB *= np.sign(np.linalg.det(dcm_SB))
    R_B = np.array([0.3, 1.1, -0.7])           # 42 body frame origin in our body frame
    results = []
    for origin in (np.array([0.0, 0.0, 0.0]), np.array([2.5, -1.0, 4.0])):
        modal = flex42_to_modal_set(model, origin, 'panel', mass=3.0,
                                    center_of_mass=np.ones(3), inertia_cm=np.eye(3))
        results.append(coupling_coefficients(ModalMomenta(modal.P, modal.H), dcm_SB,
                                             R_B + dcm_SB @ origin))
    assert not np.allclose(flex42_to_modal_set(model, [2.5, -1.0, 4.0], 'x', mass=3.0,
                                               center_of_mass=np.ones(3),
                                               inertia_cm=np.eye(3)).H,
                           model.Hf / np.sqrt([2.0, 0.5]))
    np.testing.assert_allclose(results[1][0], results[0][0], rtol=1e-14)
    np.testing.assert_allclose(results[1][1], results[0][1], rtol=1e-12, atol=1e-13)
    # and equals C Hf + (R x) C Pf in mass-normalised coordinates
    scale = 1.0 / np.sqrt([2.0, 0.5])
    np.testing.assert_allclose(results[0][1], (dcm_SB @ model.Hf + skew(R_B) @ dcm_SB
                                               @ model.Pf) * scale, rtol=1e-12, atol=1e-13)


# --- P and H from node data ------------------------------------------------------------------

def zero_coupling_file(tmp_path, modal, scales):
    """A 42-style file of ``modal``'s modes with Pf = Hf = 0 (as 42's NASTRAN converter writes
    them) and modes scaled by ``scales`` (so Mf = diag(scales^2), not the identity)."""
    exported = modal_set_to_flex42(modal)
    scales = np.asarray(scales, float)
    n = modal.mode_count
    model = Flex42Model(
        description='zero coupling', initial_eta=np.zeros(n), initial_xi=np.zeros(n),
        joint_psi=np.zeros((0, 3, n)), joint_theta=np.zeros((0, 3, n)),
        node_psi=exported.node_psi * scales, node_theta=exported.node_theta * scales,
        mass_matrix=np.diag(scales ** 2),
        stiffness_matrix=np.diag(scales ** 2 * modal.frequencies ** 2),
        damping_matrix=np.diag(2 * modal.damping * modal.frequencies * scales ** 2),
        Pf=np.zeros((3, n)), Hf=np.zeros((3, n)), L=np.zeros((3, 3, n)),
        N=np.zeros((3, 3, n, n)))
    path = tmp_path / 'Flex_zero.txt'
    write_flex42(model, path)
    return read_flex42(path)


@pytest.mark.parametrize('lumped', [True, False])
def test_p_and_h_from_node_shapes_match_modal_momenta_when_the_file_coupling_is_zero(tmp_path,
                                                                                     lumped):
    modal = random_modal_set(7, lumped=lumped)
    model = zero_coupling_file(tmp_path, modal, [3.0, 0.5, 1.7, 12.0])
    origin = np.array([0.4, -2.0, 1.3])
    imported = flex42_to_modal_set(model, origin, 'from nodes', nodes=modal.nodes,
                                   node_mass_matrix=modal.mass_matrix)
    direct = modal_momenta(modal.mass_matrix, modal.shapes, modal.nodes, origin)
    np.testing.assert_allclose(imported.P, direct.P, rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(direct.P)))
    np.testing.assert_allclose(imported.H, direct.H, rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(direct.H)))
    np.testing.assert_allclose(imported.frequencies, modal.frequencies, rtol=1e-12)
    rigid = rigid_mass_properties(modal.mass_matrix, modal.nodes, origin)
    np.testing.assert_allclose(imported.inertia, rigid.inertia, rtol=1e-12)
    assert imported.mass == pytest.approx(modal.mass, rel=1e-12)


def test_zero_coupling_without_node_masses_is_an_error_that_says_what_is_missing(tmp_path):
    modal = random_modal_set(8)
    model = zero_coupling_file(tmp_path, modal, np.ones(4))
    with pytest.raises(FEDataError, match=r'Pf and Hf are all zero.*node_mass_matrix'):
        flex42_to_modal_set(model, modal.origin, 'x', mass=1.0, center_of_mass=np.zeros(3),
                            inertia_cm=np.eye(3), nodes=modal.nodes)
    free_free = flex42_to_modal_set(model, modal.origin, 'x', mass=1.0,
                                    center_of_mass=np.zeros(3), inertia_cm=np.eye(3),
                                    allow_zero_coupling=True)
    assert not np.any(free_free.P) and not np.any(free_free.H)


def test_node_data_missing_mass_carrying_nodes_is_refused(tmp_path):
    modal = random_modal_set(9)
    model = zero_coupling_file(tmp_path, modal, np.ones(4))
    partial = modal.mass_matrix.copy()
    partial[30:36, :] = partial[:, 30:36] = 0.0       # drop the last node's mass
    with pytest.raises(FEDataError, match='modal mass matrix with an error'):
        flex42_to_modal_set(model, modal.origin, 'x', nodes=modal.nodes,
                            node_mass_matrix=partial)


def test_file_coupling_that_disagrees_with_the_node_masses_is_refused(tmp_path):
    modal = random_modal_set(10)
    exported = modal_set_to_flex42(modal)
    path = tmp_path / 'Flex.txt'
    write_flex42(exported, path)
    model = read_flex42(path)
    flex42_to_modal_set(model, modal.origin, 'ok', nodes=modal.nodes,
                        node_mass_matrix=modal.mass_matrix)
    wrong = Flex42Model(**{**{name: getattr(model, name) for name in (
        'description', 'initial_eta', 'initial_xi', 'joint_psi', 'joint_theta', 'node_psi',
        'node_theta', 'mass_matrix', 'stiffness_matrix', 'damping_matrix', 'Pf', 'L', 'N')},
        'Hf': model.Hf * 1.01})
    with pytest.raises(FEDataError, match='H from the file'):
        flex42_to_modal_set(wrong, modal.origin, 'bad', nodes=modal.nodes,
                            node_mass_matrix=modal.mass_matrix)


def test_coupled_mass_and_stiffness_are_diagonalised_into_mass_normalised_modes():
    model = random_model(11, modes=3)
    modes = model.normal_modes()
    V = modes.transform
    np.testing.assert_allclose(V.T @ model.mass_matrix @ V, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(V.T @ model.stiffness_matrix @ V, np.diag(modes.frequencies ** 2),
                               atol=1e-10)
    np.testing.assert_allclose(V.T @ model.damping_matrix @ V,
                               np.diag(2 * modes.damping * modes.frequencies), atol=1e-12)


def test_non_proportional_damping_is_refused():
    model = random_model(12, modes=3)
    damping = np.array(model.damping_matrix)
    damping[0, 1] = damping[1, 0] = damping[0, 1] + 0.5
    fields_ = {name: getattr(model, name) for name in (
        'description', 'initial_eta', 'initial_xi', 'joint_psi', 'joint_theta', 'node_psi',
        'node_theta', 'mass_matrix', 'stiffness_matrix', 'Pf', 'Hf', 'L', 'N')}
    with pytest.raises(FEDataError, match='not proportional'):
        Flex42Model(damping_matrix=damping, **fields_).normal_modes()


# --- bad files -------------------------------------------------------------------------------

def replaced(line_number, text):
    lines = list(HAND_WRITTEN)
    lines[line_number - 1] = text
    return lines


BAD_FILES = {
    'truncated in the stiffness matrix': (HAND_WRITTEN[:31], 32, 'truncated'),
    'truncated before the N entries': (HAND_WRITTEN[:47], 48, 'angular modal integral N'),
    'count larger than the entries': (replaced(15, '5   ! Number of non-zero elements'), 20,
                                      'node PSI entry 5 of 5'),
    'count smaller than the entries': (replaced(15, '3   ! Number of non-zero elements'), 19,
                                       'line 15 \\(3\\) may not match'),
    'non-numeric value': (replaced(31, '0 0  fifty   ! [Row] [Col] Value'), 31,
                          "stiffness matrix Kf entry 1 of 2, field 'value'"),
    'non-integer index': (replaced(18, '  1  1.0  0  -0.3  ! x'), 18, "field 'node'"),
    'Fortran exponent': (replaced(41, '3.0D0 1.0 -4.0 ! Mode 0'), 41, "Hf of mode 0, field 'x'"),
    'too few values for Pf': (replaced(38, '0.5  -1.0   ! Mode 0, [x y z]'), 38,
                              'Pf of mode 0: expected 3 values'),
    'too many values for Pf': (replaced(38, '0.5 -1.0 2.0 7.0  ! Mode 0'), 38,
                               'Pf of mode 0: expected 3 values .* found more'),
    'mode index out of range': (replaced(18, '  2  1  0  -0.3  ! x'), 18,
                                "field 'mode': 2 out of range"),
    'axis out of range': (replaced(10, '  1  0  3  0.125  ! x'), 10, "field 'axis': 3 out"),
    'repeated entry': (replaced(19, '  1  1  0  0.05  ! x'), 19, 'repeats line 18'),
    'negative stiffness (imaginary frequency)': (replaced(32, '1 1  -200.0  ! x'), 32,
                                                 r'Kf\[1\]\[1\] = -200.0: negative stiffness'),
    'negative damping': (replaced(36, '1 1  -0.2  ! x'), 36, r'Cf\[1\]\[1\].*negative damping'),
    'damping ratio of one or more': (replaced(35, '0 0  40.0  ! x'), 35,
                                     'damping ratio 2 of mode 0 out of range'),
    'zero modal mass': (replaced(28, '1 1  0.0  ! x'), 28, r'Mf\[1\]\[1\] = 0.0'),
    'asymmetric mass matrix': (replaced(27, '0 1  2.0  ! x'), 27, r'Mf\[1\]\[0\] is missing'),
    'negative count': (replaced(21, '-2   ! Number of non-zero elements'), 21, 'is negative'),
    'no modes': (replaced(3, '0   ! Number of Flex Modes'), 3, 'number of flex modes is 0'),
    'missing title line': (HAND_WRITTEN[1:], 3, "number of flex modes, field 'Nf'"),
    'missing section header': (HAND_WRITTEN[:28] + HAND_WRITTEN[29:], 29,
                               'expected the section header "Non-zero Stiffness Matrix'),
}


@pytest.mark.parametrize('lines, line_number, message', BAD_FILES.values(), ids=BAD_FILES.keys())
def test_each_kind_of_bad_file_reports_file_line_and_field(tmp_path, lines, line_number,
                                                           message):
    path = write_lines(tmp_path, lines, 'Flex_Bad.txt')
    with pytest.raises(FEDataError, match=message) as caught:
        read_flex42(path)
    assert f'{path}:{line_number}:' in str(caught.value)


def test_a_node_index_beyond_the_node_file_is_reported(tmp_path):
    path = write_lines(tmp_path, HAND_WRITTEN)
    with pytest.raises(FEDataError, match=r"Flex_Test.txt:17: node PSI entry 2.*'node': 2 out "
                       r'of range \(expected 0 .. 1\)'):
        read_flex42(path, node_count=2)


def test_a_node_line_without_its_quoted_comment_is_reported(tmp_path):
    path = tmp_path / 'Nodes.txt'
    path.write_text('<<< Nodes >>>\nd ! Description\n1 ! Number of Nodes\n*** loc ***\n'
                    '1.0 2.0 3.0\n')
    with pytest.raises(FEDataError, match=r'Nodes.txt:5: node 0: expected a quoted'):
        read_nodes42(path)


def test_a_missing_file_is_an_fe_data_error(tmp_path):
    with pytest.raises(FEDataError, match=r'no such file \(expected a 42 flex file\)'):
        read_flex42(tmp_path / 'nope.txt')


def test_models_built_in_code_are_checked_and_read_only():
    model = random_model(13)
    with pytest.raises(ValueError):
        model.Pf[0, 0] = 1.0
    with pytest.raises(FEDataError, match=r'Pf has shape \(2, 3\)'):
        Flex42Model(**{**{n: getattr(model, n) for n in (
            'description', 'initial_eta', 'initial_xi', 'joint_psi', 'joint_theta', 'node_psi',
            'node_theta', 'mass_matrix', 'stiffness_matrix', 'damping_matrix', 'Hf', 'L',
            'N')}, 'Pf': np.zeros((2, 3))})
    with pytest.raises(FEDataError, match="without '!'"):
        Flex42Model(**{**{n: getattr(model, n) for n in (
            'initial_eta', 'initial_xi', 'joint_psi', 'joint_theta', 'node_psi', 'node_theta',
            'mass_matrix', 'stiffness_matrix', 'damping_matrix', 'Pf', 'Hf', 'L', 'N')},
            'description': 'a ! b'})
    assert isinstance(Nodes42('n', np.zeros((2, 3))).comments, tuple)
