"""Checks of FE modal data from any source (the frame solver, CalculiX, NASA 42, NASTRAN).

``check_fe_modes`` raises FEDataError, naming the value and what was expected, for the ways
imported interface-fixed modal data goes wrong before it reaches P and H (docs/MODEL.md section 1):

- sizes: nodes (N, 3), mass matrix (6N, 6N), shapes (6N, n), omega (n,);
- non-finite values anywhere;
- a mass matrix that is not symmetric, or not positive definite on the free DOFs (not
  clamped); with ``definite=False`` positive semi-definite is enough (lumped masses without
  rotary inertia leave rotation DOFs massless);
- rigid-body modes left in a cantilevered set: a zero or near-zero omega, or a shape that moves
  a clamped DOF (a rigid motion that leaves one clamped node still is no motion at all);
- shapes that are not mass-normalised (Phi^T M Phi = I), with the modal masses found
  (apcs_dynamics.modal.check_modal_data).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from apcs_dynamics import modal

from .errors import FEDataError, ModalDataError

#: omega [rad/s] at or below which a mode counts as a rigid-body (zero-frequency) mode:
#: 1.6e-4 Hz, far below any spacecraft appendage mode (large paddles: ~0.05 Hz) and above the
#: round-off frequency of a solver's rigid-body modes (typically 1e-6..1e-4 rad/s)
MIN_OMEGA = 1e-3


def _dofs_of(nodes: tuple[int, ...] | None, count: int, where: str) -> np.ndarray:
    if not nodes:
        return np.zeros(0, dtype=int)
    bad = [n for n in nodes if not (isinstance(n, (int, np.integer)) and 0 <= n < count)]
    if bad:
        raise FEDataError(f'{where}: clamped node index(es) {bad} out of range 0..{count - 1}')
    return np.array([6 * int(n) + d for n in sorted(set(nodes)) for d in range(6)], dtype=int)


def check_fe_modes(nodes: np.ndarray, mass_matrix: np.ndarray, shapes: np.ndarray,
                   omega: np.ndarray | None = None, where: str = 'FE data',
                   fixed: tuple[int, ...] | None = None, tolerance: float = 1e-6,
                   definite: bool = True, min_omega: float = MIN_OMEGA) -> None:
    """Raise FEDataError unless the data make a valid interface-fixed, mass-normalised set.

    Args:
        nodes: (N, 3) node coordinates [m].
        mass_matrix: (6N, 6N) mass matrix, DOF order ux uy uz rx ry rz per node.
        shapes: (6N, n) mode shapes.
        omega: (n,) natural frequencies [rad/s], or None (no frequency check).
        where: where the data came from, for the messages (a file name, a model name).
        fixed: the clamped (interface) node indices, or None when unknown (no clamped-DOF
            check; the mass matrix must then be definite on every DOF).
        tolerance: max |Phi^T M Phi - I| accepted.
        definite: require M positive definite on the free DOFs (True) or only positive
            semi-definite (False, lumped masses without rotary inertia).
        min_omega: frequencies at or below this [rad/s] are rigid-body modes.
    """
    nodes = np.asarray(nodes, dtype=float)
    mass_matrix = np.asarray(mass_matrix, dtype=float)
    shapes = np.asarray(shapes, dtype=float)
    if nodes.ndim != 2 or nodes.shape[1] != 3:
        raise FEDataError(f'{where}: nodes have shape {nodes.shape}, expected (N, 3)')
    count = nodes.shape[0]
    size = 6 * count
    if mass_matrix.shape != (size, size):
        raise FEDataError(f'{where}: mass matrix has shape {mass_matrix.shape}, expected '
                          f'({size}, {size}) for {count} nodes')
    if shapes.ndim != 2 or shapes.shape[0] != size or shapes.shape[1] < 1:
        raise FEDataError(f'{where}: mode shapes have shape {shapes.shape}, expected '
                          f'({size}, n >= 1) for {count} nodes')
    n = shapes.shape[1]
    if omega is not None:
        omega = np.asarray(omega, dtype=float)
        if omega.shape != (n,):
            raise FEDataError(f'{where}: omega has shape {omega.shape}, expected ({n},) for '
                              f'{n} mode shapes')
    for label, value in (('nodes', nodes), ('mass matrix', mass_matrix),
                         ('mode shapes', shapes), ('omega', omega)):
        if value is not None and not np.all(np.isfinite(value)):
            first = np.argwhere(~np.isfinite(value))[0].tolist()
            raise FEDataError(f'{where}: {label} has non-finite values (first at index '
                              f'{first}: {value[tuple(first)]!r})')
    scale = max(float(np.abs(mass_matrix).max(initial=0.0)), 1e-300)
    asym = float(np.abs(mass_matrix - mass_matrix.T).max(initial=0.0))
    if asym > 1e-9 * scale:
        raise FEDataError(f'{where}: mass matrix is not symmetric (max |M - M^T| = '
                          f'{asym:.3e}, max |M| = {scale:.3e})')
    clamped = _dofs_of(fixed, count, where)
    free = np.setdiff1d(np.arange(size), clamped)
    block = mass_matrix[np.ix_(free, free)]
    try:
        scipy.linalg.cholesky(block, lower=True)
        definite_ok = True
    except np.linalg.LinAlgError:
        definite_ok = False
    if not definite_ok:
        smallest = float(scipy.linalg.eigvalsh(block, subset_by_index=[0, 0])[0])
        if definite or smallest < -1e-9 * scale:
            kind = 'positive definite' if definite else 'positive semi-definite'
            raise FEDataError(f'{where}: mass matrix not {kind} on the free DOFs (smallest '
                              f'eigenvalue {smallest:.3e}, max |M| {scale:.3e})')
    if omega is not None:
        rigid = omega <= min_omega
        if np.any(rigid):
            raise FEDataError(
                f'{where}: rigid-body mode(s) left in a cantilevered set: omega='
                f'{np.array2string(omega[rigid], precision=4)} rad/s (modes '
                f'{np.flatnonzero(rigid).tolist()}); expected interface-fixed modes, all '
                f'omega > {min_omega:g} rad/s')
    if clamped.size:
        motion = np.abs(shapes[clamped]).max(axis=0)
        peak = np.maximum(np.abs(shapes).max(axis=0), 1e-300)
        moving = motion > 1e-9 * peak
        if np.any(moving):
            k = int(np.flatnonzero(moving)[0])
            dof = int(clamped[np.argmax(np.abs(shapes[clamped, k]))])
            raise FEDataError(
                f'{where}: mode(s) {np.flatnonzero(moving).tolist()} move clamped DOFs (mode '
                f'{k}: {shapes[dof, k]:.3e} at node {dof // 6} DOF {dof % 6}, '
                f'{motion[k] / peak[k]:.2e} of its largest entry): a rigid-body mode left in '
                'a cantilevered set, or the wrong interface nodes; expected zeros at the '
                f'clamped nodes {sorted(set(fixed))}')
    try:
        modal.check_modal_data(mass_matrix, shapes, nodes, where=where, tolerance=tolerance)
    except FEDataError:
        raise
    except ModalDataError as err:
        raise FEDataError(str(err)) from err
