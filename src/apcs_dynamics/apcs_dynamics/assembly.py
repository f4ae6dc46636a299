"""Assembly of the coupled rigid-flexible equations of motion (docs/MODEL.md sections 1-2).

Generalised velocities nu = [omega (free rotation axes), v (free translation axes),
xi_dot of each appendage, eta_dot of the boom, theta_AS_dot of each drive axis]; generalised
coordinates q are the same without the translation entries (no orbit, no position state).

    M nu' + D nu + E^T K q = B u,      q' = E nu

M is Eq. 13 generalised to k appendages, bordered by the boom and drive rows of Eqs. 21-23
in three dimensions; it is symmetric and must be positive definite. The beam pointing output
is Eq. 24 plus the K_V / K_E modal terms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .errors import ParameterError
from .modal import coupling_coefficients, skew
from .params import MAX_FREQUENCY, PlantParams, SubreflectorParams

AXES = ('x', 'y', 'z')


@dataclass(frozen=True)
class BoomCoefficients:
    """Coefficients of Eqs. 21-23 in three dimensions, body frame.

    Omega_ASB (3, n) [kg^0.5 m] and Omega_ASB_T (3, n) [kg^0.5]: body rotation / translation
    to boom modes (boom and subreflector held at zero drive angle, Eq. 16). Omega_R (3, a)
    [kg m^2] and Omega_RT (3, a) [kg m]: rigid coupling of the drive axes with the body.
    Omega_AS (n, a) [kg^0.5 m]: relative modal angular momentum about the drive axes
    (= I_AS Phi'_AS when balanced). C (n, n): boom generalised mass with the subreflector.
    I_AS (a, a) [kg m^2]: inertia about the drive axes. K_E (2, n): beam per boom mode.
    """

    Omega_ASB: np.ndarray
    Omega_ASB_T: np.ndarray
    Omega_R: np.ndarray
    Omega_RT: np.ndarray
    Omega_AS: np.ndarray
    C: np.ndarray
    I_AS: np.ndarray
    K_E: np.ndarray


def boom_coefficients(sub: SubreflectorParams) -> BoomCoefficients:
    """Derive the Eq. 21-24 coefficients from the boom modes and the subreflector.

    The subreflector is a rigid body of mass m, first moment s and inertia I_o about its drive
    centre. With nu = [omega, v, eta_dot, theta_AS_dot] its drive centre moves with
    L nu = v + omega x p + Phi_AS eta_dot and it turns with W nu = omega + Phi'_AS eta_dot +
    A theta_AS_dot, so its kinetic energy is 1/2 nu^T M_sub nu with
    M_sub = m L^T L + W^T I_o W - L^T (s x) W + W^T (s x) L. The rigid blocks of M_sub are
    already in the whole-spacecraft mass properties; the others are the coefficients.
    """
    n = sub.mode_count
    a = len(sub.axes)
    dcm = sub.boom_dcm_BA
    p = sub.boom_origin_B + dcm @ sub.tip_position
    phi_t = dcm @ sub.tip_translation
    phi_r = dcm @ sub.tip_rotation
    axes_B = dcm @ np.column_stack([axis.axis for axis in sub.axes])
    s_cross = skew(sub.mass * (dcm @ sub.center_of_mass))
    inertia = dcm @ sub.inertia @ dcm.T
    size = 6 + n + a
    L = np.zeros((3, size))
    L[:, 0:3] = -skew(p)
    L[:, 3:6] = np.eye(3)
    L[:, 6:6 + n] = phi_t
    W = np.zeros((3, size))
    W[:, 0:3] = np.eye(3)
    W[:, 6:6 + n] = phi_r
    W[:, 6 + n:] = axes_B
    m_sub = (sub.mass * L.T @ L + W.T @ inertia @ W - L.T @ s_cross @ W + W.T @ s_cross @ L)
    rot, tra, eta, drv = slice(0, 3), slice(3, 6), slice(6, 6 + n), slice(6 + n, size)
    omega_at, omega_ar = coupling_coefficients(sub.boom_momenta, dcm, sub.boom_origin_B)
    if sub.beam_sensitivity is not None:
        k_e = sub.beam_sensitivity
    else:  # Eq. 24: K_B (gamma Phi_AS + Phi'_AS) per drive axis
        per_axis = np.array([sub.gamma * axis.displacement_direction @ sub.tip_translation
                             + axis.axis @ sub.tip_rotation for axis in sub.axes])
        k_e = sub.drive_ratio @ per_axis
    return BoomCoefficients(
        Omega_ASB=m_sub[rot, eta] + omega_ar, Omega_ASB_T=m_sub[tra, eta] + omega_at,
        Omega_R=m_sub[rot, drv], Omega_RT=m_sub[tra, drv], Omega_AS=m_sub[eta, drv],
        C=np.eye(n) + m_sub[eta, eta], I_AS=m_sub[drv, drv], K_E=k_e)


@dataclass(frozen=True)
class Assembly:
    """The assembled second-order model and the names of its parts.

    Attributes:
        M, D: (nv, nv) mass and damping matrices over the generalised velocities.
        K: (nq, nq) stiffness over the generalised coordinates.
        E: (nq, nv) selection q' = E nu.
        B: (nv, nu) generalised forces per input.
        velocity_names: one name per entry of nu (e.g. 'omega.z', 'xi.beam.0').
        coordinate_names: one name per entry of q.
        inputs: input name -> (slice into u, component names).
        rigid: number of leading nu entries that are body rates (rotation then translation).
        rotation_axes / translation_axes: free body axes (0, 1, 2 = x, y, z).
        beam_q: (2, nq) beam angles per generalised coordinate (Eq. 24 + K_V, K_E).
        boom: the boom coefficients, or None.
    """

    M: np.ndarray
    D: np.ndarray
    K: np.ndarray
    E: np.ndarray
    B: np.ndarray
    velocity_names: tuple[str, ...]
    coordinate_names: tuple[str, ...]
    inputs: dict[str, tuple[slice, tuple[str, ...]]]
    rotation_axes: tuple[int, ...]
    translation_axes: tuple[int, ...]
    beam_q: np.ndarray
    modal_blocks: dict[str, slice]   # name -> slice into q (and, shifted, into nu)
    drive_axes: tuple[str, ...]
    drive_q: slice
    boom: BoomCoefficients | None
    has_wheels: bool
    wheel_momentum: np.ndarray

    @property
    def rigid(self) -> int:
        return len(self.rotation_axes) + len(self.translation_axes)

    @property
    def nv(self) -> int:
        return self.M.shape[0]

    @property
    def nq(self) -> int:
        return self.K.shape[0]

    @property
    def nu(self) -> int:
        return self.B.shape[1]

    def velocity_index(self, q_index: int) -> int:
        """Index in nu of the rate of coordinate q[q_index]."""
        return int(np.flatnonzero(self.E[q_index])[0])


def assemble(params: PlantParams) -> Assembly:
    """Assemble M, D, K, B and the beam output of a plant (docs/MODEL.md Eq. 13, 21-24).

    Raises:
        ParameterError: if the mass matrix is not positive definite.
    """
    body = params.body
    rot = body.rotation_axes
    tra = body.translation_axes
    sub = params.subreflector
    boom = boom_coefficients(sub) if sub is not None else None
    blocks = [(a.name, a.mode_count) for a in params.appendages]
    if sub is not None:
        blocks.append((sub.name, sub.mode_count))
    n_axes = len(sub.axes) if sub is not None else 0

    # full (unreduced) layout: [omega(3), v(3), modes..., drive...]
    n_modes = sum(count for _, count in blocks)
    size = 6 + n_modes + n_axes
    M = np.zeros((size, size))
    D = np.zeros((size, size))
    K = np.zeros((size, size))
    first_moment = body.mass * body.center_of_mass
    M[0:3, 0:3] = body.inertia
    M[0:3, 3:6] = skew(first_moment)
    M[3:6, 0:3] = skew(first_moment).T
    M[3:6, 3:6] = body.mass * np.eye(3)
    start = 6
    modal_full: dict[str, slice] = {}
    for app in params.appendages:
        block = slice(start, start + app.mode_count)
        omega_at, omega_ar = coupling_coefficients(app.momenta, app.dcm_BA, app.origin_B)
        M[0:3, block] = omega_ar
        M[3:6, block] = omega_at
        M[block, block] = np.eye(app.mode_count)
        D[block, block] = np.diag(2.0 * app.zeta * app.omega)
        K[block, block] = np.diag(app.omega ** 2)
        modal_full[app.name] = block
        start = block.stop
    if sub is not None:
        eta = slice(start, start + sub.mode_count)
        drv = slice(eta.stop, eta.stop + n_axes)
        M[0:3, eta] = boom.Omega_ASB
        M[3:6, eta] = boom.Omega_ASB_T
        M[0:3, drv] = boom.Omega_R
        M[3:6, drv] = boom.Omega_RT
        M[eta, eta] = boom.C
        M[eta, drv] = boom.Omega_AS
        M[drv, drv] = boom.I_AS
        stiffness = sub.omega ** 2
        K[eta, eta] = np.diag(stiffness)
        # Eq. 23: 2 zeta sqrt(C K) per mode
        D[eta, eta] = np.diag(2.0 * sub.zeta * np.sqrt(np.diag(boom.C) * stiffness))
        K[drv, drv] = np.diag(sub.bearing_stiffness)
        D[drv, drv] = np.diag(sub.bearing_damping)
        modal_full[sub.name] = eta
    M = np.triu(M) + np.triu(M, 1).T  # the upper triangle was filled; mirror it

    # generalised forces on the full layout
    input_specs = [('T_ctrl', AXES), ('T_dist', AXES), ('F_dist', AXES)]
    if sub is not None:
        input_specs.append(('T_AS', sub.axis_names))
    inputs: dict[str, tuple[slice, tuple[str, ...]]] = {}
    column = 0
    for name, components in input_specs:
        inputs[name] = (slice(column, column + len(components)), tuple(components))
        column += len(components)
    B = np.zeros((size, column))
    B[0:3, inputs['T_ctrl'][0]] = np.eye(3)
    B[0:3, inputs['T_dist'][0]] = np.eye(3)
    B[3:6, inputs['F_dist'][0]] = np.eye(3)
    if sub is not None:
        B[drv, inputs['T_AS'][0]] = np.eye(n_axes)

    # beam output over the full coordinates (translation entries get zero)
    beam = np.zeros((2, size))
    beam[:, 0:3] = params.body_sensitivity
    for app in params.appendages:
        beam[:, modal_full[app.name]] = app.beam_sensitivity
    if sub is not None:
        beam[:, modal_full[sub.name]] = boom.K_E
        beam[:, drv] = sub.drive_ratio

    # reduce to the free body DOFs
    full_names = ([f'omega.{AXES[i]}' for i in range(3)] + [f'v.{AXES[i]}' for i in range(3)])
    for name, count in blocks:
        full_names += [f'xi.{name}.{i}' for i in range(count)]
    if sub is not None:
        full_names += [f'theta_AS.{axis}' for axis in sub.axis_names]
    keep_v = [*rot, *(3 + i for i in tra), *range(6, size)]
    keep_q = [*rot, *range(6, size)]
    M_r = M[np.ix_(keep_v, keep_v)]
    D_r = D[np.ix_(keep_v, keep_v)]
    K_r = K[np.ix_(keep_q, keep_q)]
    B_r = B[keep_v]
    E = np.zeros((len(keep_q), len(keep_v)))
    for row, index in enumerate(keep_q):
        E[row, keep_v.index(index)] = 1.0
    velocity_names = tuple(full_names[i] for i in keep_v)
    coordinate_names = tuple(_coordinate_name(full_names[i]) for i in keep_q)
    _check_finite(params, M=(M_r, velocity_names), D=(D_r, velocity_names),
                  K=(K_r, coordinate_names), B=(B_r, velocity_names),
                  beam=(beam[:, keep_q], ('beam.x', 'beam.y')))
    _check_mass_matrix(M_r, velocity_names, params)
    _check_finite(params, **{
        'M^-1 K (the linear model)': (np.linalg.solve(M_r, E.T @ K_r), velocity_names),
        'M^-1 D (the linear model)': (np.linalg.solve(M_r, D_r), velocity_names)})
    _check_rates(params, M_r, E.T @ K_r @ E, D_r, velocity_names)
    offset = 6 - len(rot)
    modal_q = {name: slice(s.start - offset, s.stop - offset) for name, s in modal_full.items()}
    drive_q = slice(size - n_axes - offset, size - offset)
    return Assembly(M=M_r, D=D_r, K=K_r, E=E, B=B_r, velocity_names=velocity_names,
                    coordinate_names=coordinate_names, inputs=inputs, rotation_axes=rot,
                    translation_axes=tra, beam_q=beam[:, keep_q], modal_blocks=modal_q,
                    drive_axes=sub.axis_names if sub is not None else (), drive_q=drive_q,
                    boom=boom, has_wheels=params.body.has_wheels,
                    wheel_momentum=params.body.wheel_momentum)


def _coordinate_name(velocity_name: str) -> str:
    return velocity_name.replace('omega.', 'theta.', 1)


_MATRICES = {'M': 'mass matrix M', 'D': 'damping matrix D', 'K': 'stiffness matrix K',
             'B': 'input matrix B', 'beam': 'beam output matrix'}


def _check_finite(params: PlantParams, **matrices: tuple[np.ndarray, tuple[str, ...]]) -> None:
    """Refuse an assembled matrix with a NaN or infinite entry (finite inputs whose products
    overflow: a frequency or a stiffness far too large), naming the matrix and the row's
    coordinate, before any solver sees it (a LinAlgError tells nothing)."""
    for key, (matrix, names) in matrices.items():
        bad = ~np.isfinite(matrix)
        if bad.any():
            row, column = (int(i[0]) for i in np.nonzero(bad))
            name = names[row] if row < len(names) else str(row)
            raise ParameterError(
                f'{params.path}: the {_MATRICES.get(key, key)} is not finite '
                f'({matrix[row, column]} in the row of {name}): a frequency, stiffness, mass '
                'or coupling of that part is far too large; expected values that give finite '
                'matrices')


def _check_rates(params: PlantParams, M: np.ndarray, K_v: np.ndarray, D: np.ndarray,
                 names: tuple[str, ...]) -> None:
    """Refuse a model whose fastest natural frequency (K x = w^2 M x) or damping rate
    (D x = s M x) is MAX_FREQUENCY or more: the solvers (poles, zeros, the ZOH) lose every
    digit of the slow modes against it (a bearing stiffness of 1e100 gave a gain of NaN)."""
    for what, matrix, root, unit in (('natural frequency', K_v, True, 'rad/s'),
                                     ('damping rate', D, False, '1/s')):
        values, vectors = scipy.linalg.eigh((matrix + matrix.T) / 2, M)
        fastest = float(np.sqrt(max(values[-1], 0.0)) if root else values[-1])
        if fastest >= MAX_FREQUENCY:
            name = names[int(np.argmax(np.abs(vectors[:, -1])))]
            raise ParameterError(
                f'{params.path}: the assembled model has a {what} of {fastest:.3g} {unit} '
                f'(mostly {name}); expected < {MAX_FREQUENCY:g} {unit} (check that part\'s '
                'stiffness, damping, frequencies and mass)')


def _check_mass_matrix(M: np.ndarray, names: tuple[str, ...], params: PlantParams) -> None:
    if M.size == 0:
        raise ParameterError(f'{params.path}: the plant has no degree of freedom (body dofs '
                             'empty and no appendage or subreflector)')
    eigenvalues, vectors = np.linalg.eigh(M)
    if eigenvalues[0] <= 1e-12 * max(eigenvalues[-1], 1e-300):
        worst = names[int(np.argmax(np.abs(vectors[:, 0])))]
        raise ParameterError(
            f'{params.path}: mass matrix is not positive definite (smallest eigenvalue '
            f'{eigenvalues[0]:.3e}, mostly {worst}): the modal couplings exceed the rigid '
            'mass properties; check body.inertia / body.mass against the appendages\' P and H '
            '(sum of Omega Omega^T must stay below J)')
