"""Modal coefficients from FE data (docs/MODEL.md section 1, paper Eqs. 1-3, 16, 17).

A flexible appendage is described by interface-fixed (cantilevered), mass-normalised modes.
From the FE mass matrix M, the node coordinates and the mode shapes Phi, the modal momentum
P and modal angular momentum H about an origin O are the translation and rotation rows of
R_O^T M Phi, R_O being the six rigid-body modes about O:

    P = sum_i m_i phi_i,        H = sum_i (r_i x m_i phi_i + I_i sigma_i)

for a lumped mass matrix. Node degrees of freedom are ordered ux uy uz rx ry rz.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .errors import ModalDataError


class ModalMomenta(NamedTuple):
    """Modal momentum P [kg^0.5] and modal angular momentum H [kg^0.5 m], each (3, n)."""

    P: np.ndarray
    H: np.ndarray


class RigidMassProperties(NamedTuple):
    """Mass [kg], first moment of mass [kg m] and inertia [kg m^2] about an origin."""

    mass: float
    first_moment: np.ndarray
    inertia: np.ndarray


def skew(vector: np.ndarray) -> np.ndarray:
    """Return the cross-product matrix (a x) of a 3-vector."""
    x, y, z = np.asarray(vector, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rigid_body_modes(nodes: np.ndarray, origin: np.ndarray | None = None) -> np.ndarray:
    """Rigid-body modes R (6N, 6) about ``origin``: columns are v_O (3) then omega (3).

    A rigid motion with origin velocity v and angular velocity w moves node i by
    v + w x (r_i - O) and turns it by w.
    """
    nodes = np.asarray(nodes, dtype=float)
    if nodes.ndim != 2 or nodes.shape[1] != 3:
        raise ModalDataError(f'nodes have shape {nodes.shape}, expected (N, 3)')
    origin = np.zeros(3) if origin is None else np.asarray(origin, dtype=float)
    count = nodes.shape[0]
    modes = np.zeros((6 * count, 6))
    for i, r in enumerate(nodes - origin):
        modes[6 * i:6 * i + 3, 0:3] = np.eye(3)
        modes[6 * i:6 * i + 3, 3:6] = -skew(r)
        modes[6 * i + 3:6 * i + 6, 3:6] = np.eye(3)
    return modes


def lumped_mass_matrix(nodal_mass: np.ndarray,
                       nodal_inertia: np.ndarray | None = None) -> np.ndarray:
    """Block-diagonal mass matrix (6N, 6N) of point masses [kg] with rotary inertias.

    Args:
        nodal_mass: (N,) masses [kg], >= 0.
        nodal_inertia: (N, 3, 3) or (N, 3) (diagonal) inertias about each node [kg m^2],
            or None for point masses.
    """
    nodal_mass = np.asarray(nodal_mass, dtype=float)
    count = nodal_mass.shape[0]
    if nodal_inertia is None:
        inertia = np.zeros((count, 3, 3))
    else:
        inertia = np.asarray(nodal_inertia, dtype=float)
        if inertia.shape == (count, 3):
            inertia = np.einsum('ni,ij->nij', inertia, np.eye(3))
        if inertia.shape != (count, 3, 3):
            raise ModalDataError(f'nodal inertia has shape {np.shape(nodal_inertia)}, '
                                 f'expected ({count}, 3, 3) or ({count}, 3)')
    matrix = np.zeros((6 * count, 6 * count))
    for i in range(count):
        matrix[6 * i:6 * i + 3, 6 * i:6 * i + 3] = nodal_mass[i] * np.eye(3)
        matrix[6 * i + 3:6 * i + 6, 6 * i + 3:6 * i + 6] = inertia[i]
    return matrix


def check_modal_data(mass_matrix: np.ndarray, modes: np.ndarray, nodes: np.ndarray,
                     where: str = 'FE data', tolerance: float = 1e-6) -> None:
    """Raise ModalDataError unless sizes agree, M is SPD-or-semidefinite symmetric, and
    Phi^T M Phi = I (mass-normalised) within ``tolerance``."""
    count = np.shape(nodes)[0]
    size = 6 * count
    if np.shape(mass_matrix) != (size, size):
        raise ModalDataError(f'{where}: mass matrix has shape {np.shape(mass_matrix)}, '
                             f'expected ({size}, {size}) for {count} nodes')
    if np.ndim(modes) != 2 or np.shape(modes)[0] != size:
        raise ModalDataError(f'{where}: mode shapes have shape {np.shape(modes)}, '
                             f'expected ({size}, n) for {count} nodes')
    asym = np.max(np.abs(mass_matrix - mass_matrix.T), initial=0.0)
    scale = max(np.max(np.abs(mass_matrix), initial=0.0), 1e-300)
    if asym > 1e-9 * scale:
        raise ModalDataError(f'{where}: mass matrix is not symmetric '
                             f'(max |M - M^T| = {asym:.3e})')
    smallest = np.linalg.eigvalsh(mass_matrix)[0]
    if smallest < -1e-9 * scale:
        raise ModalDataError(f'{where}: mass matrix is not positive semi-definite '
                             f'(smallest eigenvalue {smallest:.3e})')
    generalised = modes.T @ mass_matrix @ modes
    error = np.max(np.abs(generalised - np.eye(modes.shape[1])), initial=0.0)
    if error > tolerance:
        diag = np.diag(generalised)
        raise ModalDataError(
            f'{where}: mode shapes are not mass-normalised: max |Phi^T M Phi - I| = '
            f'{error:.3e} (tolerance {tolerance:g}); modal masses {np.array2string(diag, precision=4)}'
            '; expected unit modal masses and M-orthogonal modes')


def modal_momenta(mass_matrix: np.ndarray, modes: np.ndarray, nodes: np.ndarray,
                  origin: np.ndarray | None = None) -> ModalMomenta:
    """Modal momentum P and modal angular momentum H about ``origin`` (paper Eqs. 1-3).

    Args:
        mass_matrix: (6N, 6N) FE mass matrix [kg, kg m, kg m^2 blocks].
        modes: (6N, n) mass-normalised interface-fixed mode shapes.
        nodes: (N, 3) node coordinates [m].
        origin: the point O about which H is taken [m], default the FE origin.
    """
    projected = rigid_body_modes(nodes, origin).T @ mass_matrix @ modes
    return ModalMomenta(P=projected[0:3], H=projected[3:6])


def rigid_mass_properties(mass_matrix: np.ndarray, nodes: np.ndarray,
                          origin: np.ndarray | None = None) -> RigidMassProperties:
    """Mass, first moment of mass and inertia about ``origin`` from an FE mass matrix."""
    rigid = rigid_body_modes(nodes, origin)
    block = rigid.T @ mass_matrix @ rigid
    mass = float(np.trace(block[0:3, 0:3]) / 3.0)
    # the v-omega block is -m (c x) = m ((c x))^T; read c x back from it
    cross = -block[0:3, 3:6]
    first_moment = np.array([cross[2, 1], cross[0, 2], cross[1, 0]])
    return RigidMassProperties(mass, first_moment, block[3:6, 3:6])


def shift_origin(momenta: ModalMomenta, offset: np.ndarray) -> ModalMomenta:
    """Modal momenta about O' = O + offset (parallel-axis theorem, Eq. 17):
    P' = P, H' = H - (offset x) P."""
    return ModalMomenta(P=momenta.P, H=momenta.H - skew(offset) @ momenta.P)


def coupling_coefficients(momenta: ModalMomenta, dcm_BA: np.ndarray,
                          origin_B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Omega_AT = C P and Omega_AR = C H + (R x) C P (Eq. 16), in the body frame.

    Args:
        momenta: P, H about the appendage origin O_A, appendage frame.
        dcm_BA: C_A^S, appendage frame to body frame.
        origin_B: R, body origin to O_A, body frame [m].

    Returns:
        (Omega_AT (3, n) [kg^0.5], Omega_AR (3, n) [kg^0.5 m]).
    """
    omega_at = dcm_BA @ momenta.P
    omega_ar = dcm_BA @ momenta.H + skew(origin_B) @ omega_at
    return omega_at, omega_ar
