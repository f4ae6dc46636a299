"""Linear analysis: poles, transmission zeros, frequency response, natural frequencies."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg

from .assembly import Assembly
from .linear import StateSpace


class PoleZero(NamedTuple):
    """Poles and zeros [rad/s] of a SISO channel, and its high-frequency gain."""

    poles: np.ndarray
    zeros: np.ndarray
    gain: float


def poles(system: StateSpace) -> np.ndarray:
    """Eigenvalues of A [rad/s]."""
    return _sorted(np.linalg.eigvals(system.A))


def transmission_zeros(system: StateSpace) -> np.ndarray:
    """Finite transmission zeros of a square system [rad/s].

    The finite generalised eigenvalues of the Rosenbrock pencil
    ([[A, B], [C, D]], [[I, 0], [0, 0]]), which avoids forming a polynomial.
    """
    A, B, C, D = system.A, system.B, system.C, system.D
    n, m = B.shape
    if C.shape[0] != m:
        raise ValueError(f'zeros need a square system, got {C.shape[0]} outputs and {m} inputs')
    pencil_a = np.block([[A, B], [C, D]])
    pencil_b = np.zeros_like(pencil_a)
    pencil_b[:n, :n] = np.eye(n)
    alpha, beta = scipy.linalg.eig(pencil_a, pencil_b, right=False, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-12 * np.abs(alpha)
    zeros = alpha[finite] / beta[finite]
    # infinite zeros come out of the QZ step as huge finite numbers; no physical zero of
    # these structures lies 1e4 times beyond the fastest pole
    radius = max(1.0, float(np.max(np.abs(np.linalg.eigvals(A)), initial=0.0)))
    return _sorted(zeros[np.abs(zeros) < 1e4 * radius])


def pole_zero(system: StateSpace, minimal: bool = False, tolerance: float = 1e-6) -> PoleZero:
    """Poles and zeros of a SISO system; with ``minimal``, cancel coinciding pole-zero pairs
    (uncontrollable or unobservable modes) within a relative ``tolerance``."""
    p = list(poles(system))
    z = list(transmission_zeros(system))
    if minimal:
        for zero in list(z):
            distances = [abs(zero - pole) for pole in p]
            if distances:
                k = int(np.argmin(distances))
                if distances[k] <= tolerance * max(1.0, abs(zero)):
                    p.pop(k)
                    z.remove(zero)
    gain = _high_frequency_gain(system, len(p) - len(z))
    return PoleZero(_sorted(np.array(p, dtype=complex)), _sorted(np.array(z, dtype=complex)), gain)


def frequency_response(system: StateSpace, omega: np.ndarray) -> np.ndarray:
    """G(j omega) = C (j omega I - A)^-1 B + D for every omega [rad/s]: (len, ny, nu)."""
    A, B, C, D = system.A, system.B, system.C, system.D
    identity = np.eye(A.shape[0])
    out = np.empty((len(omega), C.shape[0], B.shape[1]), dtype=complex)
    for k, w in enumerate(omega):
        out[k] = C @ np.linalg.solve(1j * w * identity - A, B) + D
    return out


def natural_frequencies(asm: Assembly, locked: tuple[str, ...] = ()) -> np.ndarray:
    """Undamped natural frequencies [rad/s] of the structure with its free body DOFs (body
    translation included when free), ascending, rigid-body modes included as zeros.

    Args:
        locked: generalised coordinate names held at zero (e.g. 'theta_AS.mirror' to lock the
            subreflector drive); their rows and columns are removed (a rigid constraint).
    """
    unknown = sorted(set(locked) - set(asm.coordinate_names))
    if unknown:
        raise ValueError(f'cannot lock {unknown}: not coordinates of the plant '
                         f'{list(asm.coordinate_names)}')
    locked_v = {asm.velocity_index(asm.coordinate_names.index(name)) for name in locked}
    keep = [i for i in range(asm.nv) if i not in locked_v]
    stiffness = asm.E.T @ asm.K @ asm.E       # over the velocities: zero for translation
    eigenvalues = scipy.linalg.eigh(stiffness[np.ix_(keep, keep)], asm.M[np.ix_(keep, keep)],
                                    eigvals_only=True)
    return np.sqrt(np.clip(eigenvalues, 0.0, None))


def _high_frequency_gain(system: StateSpace, relative_degree: int) -> float:
    if relative_degree <= 0:
        return float(np.real(system.D[0, 0]))
    markov = system.C @ np.linalg.matrix_power(system.A, relative_degree - 1) @ system.B
    return float(np.real(markov[0, 0]))


def _sorted(values: np.ndarray) -> np.ndarray:
    values = np.asarray(values, dtype=complex)
    order = np.lexsort((values.imag, np.abs(values)))
    return values[order]


def plot_bode(system: StateSpace, omega: np.ndarray, path, title: str = '') -> None:
    """Write a Bode plot (magnitude dB, phase deg) of a SISO system to a PNG file."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    response = frequency_response(system, omega)[:, 0, 0]
    figure, (mag, phase) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    mag.semilogx(omega, 20 * np.log10(np.maximum(np.abs(response), 1e-300)))
    mag.set_ylabel('magnitude [dB]')
    mag.grid(True, which='both', alpha=0.3)
    phase.semilogx(omega, np.degrees(np.unwrap(np.angle(response))))
    phase.set_ylabel('phase [deg]')
    phase.set_xlabel('frequency [rad/s]')
    phase.grid(True, which='both', alpha=0.3)
    if title:
        mag.set_title(title)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
