"""The linear model as a state space, and its exact zero-order-hold integration.

State x = [q, nu] (assembly.py), inputs u = [T_ctrl, T_dist, F_dist, T_AS]:

    x' = A x + B u,    y = C x + D u,
    A = [[0, E], [-M^-1 E^T K, -M^-1 (D - G)]],   B = [[0], [M^-1 B_u]]

with G = (h0 x) on the body rotation rows: the gyroscopic term of a stored wheel momentum h0,
linearised about rest (the other gyroscopic terms are of second order).

The ZOH step holds u over the step: x+ = Phi x + Gamma u with [Phi Gamma] the top rows of
expm([[A, B], [0, 0]] dt), exact for any step size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .assembly import AXES, Assembly
from .errors import ModelError
from .modal import skew


@dataclass(frozen=True)
class Channels:
    """Named vector signals: name -> (slice, component names)."""

    groups: dict[str, tuple[slice, tuple[str, ...]]]

    @property
    def size(self) -> int:
        return max((s.stop for s, _ in self.groups.values()), default=0)

    @property
    def names(self) -> tuple[str, ...]:
        """Scalar channel names, in order ('T_ctrl.x', ...)."""
        return tuple(f'{group}.{component}' for group, (_, components) in self.groups.items()
                     for component in components)

    def index(self, channel: str) -> int:
        """Index of a scalar channel 'group.component'."""
        group, _, component = channel.partition('.')
        if group in self.groups:
            span, components = self.groups[group]
            if component in components:
                return span.start + components.index(component)
        raise ModelError(f'unknown channel {channel!r}; expected one of {list(self.names)}')

    def slice(self, group: str) -> slice:
        if group not in self.groups:
            raise ModelError(f'unknown signal {group!r}; expected one of {list(self.groups)}')
        return self.groups[group][0]


@dataclass(frozen=True)
class StateSpace:
    """x' = A x + B u, y = C x + D u with named inputs, outputs and states."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    inputs: Channels
    outputs: Channels
    state_names: tuple[str, ...]

    def siso(self, input_channel: str, output_channel: str) -> StateSpace:
        """The single-input single-output subsystem of two scalar channels."""
        i = self.inputs.index(input_channel)
        o = self.outputs.index(output_channel)
        in_group, _, in_component = input_channel.partition('.')
        out_group, _, out_component = output_channel.partition('.')
        one_in = Channels({in_group: (slice(0, 1), (in_component,))})
        one_out = Channels({out_group: (slice(0, 1), (out_component,))})
        return StateSpace(self.A, self.B[:, i:i + 1], self.C[o:o + 1], self.D[o:o + 1, i:i + 1],
                          one_in, one_out, self.state_names)

    def discretize(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact ZOH discretisation (Phi, Gamma) for step dt [s]."""
        if not (np.isfinite(dt) and dt > 0):
            raise ModelError(f'step {dt!r} s is not a positive finite number')
        n, m = self.B.shape
        block = np.zeros((n + m, n + m))
        block[:n, :n] = self.A * dt
        block[:n, n:] = self.B * dt
        exp = scipy.linalg.expm(block)
        return exp[:n, :n].copy(), exp[:n, n:].copy()


def state_space(asm: Assembly) -> StateSpace:
    """The linear state space of an assembled plant."""
    nq, nv = asm.nq, asm.nv
    solve = scipy.linalg.cho_solve(scipy.linalg.cho_factor(asm.M), np.eye(nv))
    A = np.zeros((nq + nv, nq + nv))
    A[:nq, nq:] = asm.E
    A[nq:, :nq] = -solve @ asm.E.T @ asm.K
    A[nq:, nq:] = -solve @ asm.D
    # the gyroscopic term linearised about rest with stored wheel momentum h0:
    # -(omega x h0) = (h0 x) omega on the rotation rows (zero without wheels or momentum)
    rot = list(asm.rotation_axes)
    if asm.has_wheels and rot and np.any(asm.wheel_momentum):
        n_rot = len(rot)
        A[nq:, nq:nq + n_rot] += solve[:, :n_rot] @ skew(asm.wheel_momentum)[np.ix_(rot, rot)]
    B = np.zeros((nq + nv, asm.nu))
    B[nq:] = solve @ asm.B
    C, outputs = output_matrix(asm)
    D = np.zeros((C.shape[0], asm.nu))
    rates = tuple(name if name.startswith(('omega.', 'v.')) else f'{name}_dot'
                  for name in asm.velocity_names)
    return StateSpace(A, B, C, D, Channels(asm.inputs), outputs, asm.coordinate_names + rates)


def output_matrix(asm: Assembly) -> tuple[np.ndarray, Channels]:
    """C over x = [q, nu] for the named outputs (docs/MODEL.md Eq. 24 for 'beam')."""
    nq, nv = asm.nq, asm.nv
    rows: list[np.ndarray] = []
    groups: dict[str, tuple[slice, tuple[str, ...]]] = {}

    def add(name: str, components: tuple[str, ...], matrix: np.ndarray) -> None:
        start = sum(r.shape[0] for r in rows)
        rows.append(matrix)
        groups[name] = (slice(start, start + matrix.shape[0]), components)

    theta = np.zeros((3, nq + nv))
    omega = np.zeros((3, nq + nv))
    for k, axis in enumerate(asm.rotation_axes):
        theta[axis, k] = 1.0
        omega[axis, nq + k] = 1.0
    add('theta', AXES, theta)
    add('omega', AXES, omega)
    v = np.zeros((3, nq + nv))
    for k, axis in enumerate(asm.translation_axes):
        v[axis, nq + len(asm.rotation_axes) + k] = 1.0
    add('v', AXES, v)
    if asm.drive_axes:
        angle = np.zeros((len(asm.drive_axes), nq + nv))
        rate = np.zeros_like(angle)
        for k in range(len(asm.drive_axes)):
            q_index = asm.drive_q.start + k
            angle[k, q_index] = 1.0
            rate[k, nq + asm.velocity_index(q_index)] = 1.0
        add('theta_AS', asm.drive_axes, angle)
        add('theta_AS_rate', asm.drive_axes, rate)
    beam = np.zeros((2, nq + nv))
    beam[:, :nq] = asm.beam_q
    add('beam', ('x', 'y'), beam)
    for name, block in asm.modal_blocks.items():
        modal = np.zeros((block.stop - block.start, nq + nv))
        modal[:, block] = np.eye(block.stop - block.start)
        add(f'xi.{name}', tuple(str(i) for i in range(block.stop - block.start)), modal)
    return np.vstack(rows), Channels(groups)


class ZohIntegrator:
    """Exact ZOH integration of a linear state space, one step at a time.

    ``step(x, u, dt)`` returns the state after dt with u held; the discretisation is cached per
    step size, so a fixed step costs two small matrix-vector products.
    """

    def __init__(self, system: StateSpace, cache_size: int = 8):
        self.system = system
        self._cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self._cache_size = cache_size
        self._dt = None
        self._phi = self._gamma = None

    def _select(self, dt: float) -> None:
        pair = self._cache.get(dt)
        if pair is None:
            pair = self.system.discretize(dt)
            if len(self._cache) >= self._cache_size:
                self._cache.pop(next(iter(self._cache)))
            self._cache[dt] = pair
        self._dt = dt
        self._phi, self._gamma = pair

    def step(self, x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """State after ``dt`` [s] from ``x`` with input ``u`` held (exact for the linear model)."""
        if dt != self._dt:
            self._select(dt)
        return self._phi @ x + self._gamma @ u

    def initial_state(self) -> np.ndarray:
        return np.zeros(self.system.A.shape[0])

    def outputs(self, x: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        y = self.system.C @ x
        return y if u is None else y + self.system.D @ u
