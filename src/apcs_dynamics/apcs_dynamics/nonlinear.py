"""The nonlinear model: quaternion attitude and gyroscopic coupling, integrated by RK4.

State x = [quat (x, y, z, w; body relative to the reference frame, Hamilton, scalar last),
q_flex (modal and drive coordinates), h_w (wheel momentum, body frame, if wheels), nu].

    quat' = 1/2 quat (x) [omega, 0]
    M nu' = B u - E^T K q - D nu - g,     h_w' = -T_ctrl
    g_rot = omega x H + v x P,   g_trans = omega x P,
    H = (M nu)_rot + h_w (angular momentum about the body origin: body, modal, drive and
    wheel momentum),  P = (M nu)_trans (linear momentum).

With the gyroscopic terms g linearised about rest (leaving (h0 x) omega of a stored wheel
momentum h0) and the quaternion kinematics linearised, this is the linear model of linear.py. Every nonlinear term is bilinear: a body rate (omega or v) times a linear function
of x. The derivative is therefore evaluated as

    f(x) = A x + B u + W (w (x) r),   w = nu_rigid, r = R x,

one matrix-vector product for [A; R] x, one outer product and one more product, which keeps the
Python overhead per RK4 stage small.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .assembly import AXES, Assembly
from .errors import ModelError
from .linear import Channels


def _cross_basis() -> np.ndarray:
    """e_j x e_k for j, k in 0..2, shape (3, 3, 3): [j, k, :]."""
    eye = np.eye(3)
    return np.array([[np.cross(eye[j], eye[k]) for k in range(3)] for j in range(3)])


def _quaternion_rate_basis() -> np.ndarray:
    """Q_j (4x4) with quat' = 1/2 sum_j omega_j Q_j quat, shape (3, 4, 4)."""
    basis = np.zeros((3, 4, 4))
    for j in range(3):
        for k in range(4):
            quat = np.zeros(4)
            quat[k] = 1.0
            omega = np.eye(3)[j]
            vector = quat[3] * omega + np.cross(quat[:3], omega)
            basis[j, :3, k] = vector
            basis[j, 3, k] = -quat[:3] @ omega
    return basis


def quaternion_to_dcm(quat: np.ndarray) -> np.ndarray:
    """C_NB (body to reference) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quat
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def quaternion_to_rotation_vector(quat: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of a unit quaternion (x, y, z, w), shortest rotation."""
    vector = np.asarray(quat[:3], dtype=float)
    w = float(quat[3])
    if w < 0:
        vector, w = -vector, -w
    norm = float(np.linalg.norm(vector))
    if norm < 1e-12:
        return 2.0 * vector
    return vector * (2.0 * np.arctan2(norm, w) / norm)


class NonlinearModel:
    """Nonlinear rigid-flexible model with an explicit fixed-step RK4 ``step(x, u, dt)``."""

    def __init__(self, asm: Assembly):
        if asm.rotation_axes != (0, 1, 2):
            raise ModelError(f'the nonlinear model needs all three body rotations free; the '
                             f'plant frees {[AXES[i] for i in asm.rotation_axes]} (body.dofs)')
        if asm.translation_axes not in ((), (0, 1, 2)):
            raise ModelError('the nonlinear model needs all three body translations free or '
                             f'none; the plant frees {[AXES[i] for i in asm.translation_axes]}')
        self.assembly = asm
        nq, nv = asm.nq, asm.nv
        n_flex = nq - 3
        n_wheel = 3 if asm.has_wheels else 0
        self.quat = slice(0, 4)
        self.flex = slice(4, 4 + n_flex)
        self.wheel = slice(self.flex.stop, self.flex.stop + n_wheel)
        self.nu = slice(self.wheel.stop, self.wheel.stop + nv)
        size = self.nu.stop
        self.size = size
        self.inputs = Channels(asm.inputs)
        m_inv = scipy.linalg.cho_solve(scipy.linalg.cho_factor(asm.M), np.eye(nv))
        self._m_inv = m_inv

        A = np.zeros((size, size))
        A[self.flex, self.nu] = asm.E[3:]
        A[self.nu, self.flex] = -m_inv @ asm.E.T @ asm.K[:, 3:]
        A[self.nu, self.nu] = -m_inv @ asm.D
        B = np.zeros((size, asm.nu))
        B[self.nu] = m_inv @ asm.B
        if n_wheel:
            B[self.wheel, asm.inputs['T_ctrl'][0]] = -np.eye(3)

        # r = R x: H (3), then P (3) if translation, then the quaternion (4)
        n_trans = len(asm.translation_axes)
        rows = [np.zeros((3, size))]
        rows[0][:, self.nu] = asm.M[0:3]
        if n_wheel:
            rows[0][:, self.wheel] = np.eye(3)
        if n_trans:
            momentum = np.zeros((3, size))
            momentum[:, self.nu] = asm.M[3:6]
            rows.append(momentum)
        quat_rows = np.zeros((4, size))
        quat_rows[:, self.quat] = np.eye(4)
        rows.append(quat_rows)
        R = np.vstack(rows)
        n_r = R.shape[0]
        n_w = 3 + n_trans
        h, p, qt = slice(0, 3), slice(3, 3 + n_trans), slice(3 + n_trans, n_r)
        cross = _cross_basis()
        tensor = np.zeros((size, n_w, n_r))
        nu_rows = np.arange(self.nu.start, self.nu.stop)
        for j in range(3):
            for k in range(3):
                # omega_j H_k (e_j x e_k) on the rotation rows
                tensor[nu_rows, j, h.start + k] -= m_inv[:, 0:3] @ cross[j, k]
                if n_trans:
                    # v_j P_k (e_j x e_k) on the rotation rows, omega_j P_k on the translation rows
                    tensor[nu_rows, 3 + j, p.start + k] -= m_inv[:, 0:3] @ cross[j, k]
                    tensor[nu_rows, j, p.start + k] -= m_inv[:, 3:6] @ cross[j, k]
        tensor[self.quat, 0:3, qt] = 0.5 * _quaternion_rate_basis().transpose(1, 0, 2)
        self._W = tensor.reshape(size, n_w * n_r)
        self._w = slice(self.nu.start, self.nu.start + n_w)
        self._A = A
        self._B = B
        self._R = R
        # RK4 work space: f(x) = G v with v = [x, w (x) R x, 1] and G = [A, W, B u]
        self._G = np.hstack([A, self._W, np.zeros((size, 1))])
        self._v = np.zeros(size + n_w * n_r + 1)
        self._v[-1] = 1.0
        self._v_x = self._v[:size]
        self._v_outer = self._v[size:size + n_w * n_r].reshape(n_w, n_r)
        self._v_w_column = self._v[self._w][:, None]
        self._k = np.zeros((4, size))
        self._tmp = np.zeros(size)
        self._r = np.zeros(n_r)
        self._r_row = self._r[None, :]
        self._rk4_dt = None
        self._rk4_weights = None

    # -- integration -----------------------------------------------------------------------
    def initial_state(self, quat: np.ndarray | None = None) -> np.ndarray:
        """Rest state: identity attitude (or ``quat``), wheels at their initial momentum."""
        x = np.zeros(self.size)
        x[self.quat] = (0.0, 0.0, 0.0, 1.0) if quat is None else quat
        if self.assembly.has_wheels:
            x[self.wheel] = self.assembly.wheel_momentum
        return x

    def derivative(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """x' for state x and input u."""
        return self._derivative(x, self._B @ u)

    def _derivative(self, x: np.ndarray, bu: np.ndarray) -> np.ndarray:
        return self._A @ x + bu + self._W @ np.outer(x[self._w], self._R @ x).ravel()

    def step(self, x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """One classical RK4 step of dt [s] with u held.

        The quaternion is not renormalised: the dynamics do not depend on its norm (no
        gravity or environment model reads the attitude), RK4 keeps the norm to O((w dt)^5)
        per step, and every output normalises (rotation_vector, quaternion_to_dcm).
        """
        G, v, vx, outer, k, tmp, r, R = (self._G, self._v, self._v_x, self._v_outer, self._k,
                                         self._tmp, self._r, self._R)
        w_column, r_row = self._v_w_column, self._r_row
        matmul, multiply, add = np.matmul, np.multiply, np.add
        if dt != self._rk4_dt:
            if not (np.isfinite(dt) and dt > 0):
                raise ModelError(f'step {dt!r} s is not a positive finite number')
            self._rk4_dt = dt
            self._rk4_weights = (dt / 6.0) * np.array([1.0, 2.0, 2.0, 1.0])
        matmul(self._B, u, out=G[:, -1])
        half = 0.5 * dt
        vx[:] = x
        # stage 1: k1 = f(x)
        matmul(R, vx, out=r)
        multiply(w_column, r_row, out=outer)
        matmul(G, v, out=k[0])
        # stage 2: k2 = f(x + dt/2 k1)
        multiply(k[0], half, out=tmp)
        add(x, tmp, out=vx)
        matmul(R, vx, out=r)
        multiply(w_column, r_row, out=outer)
        matmul(G, v, out=k[1])
        # stage 3: k3 = f(x + dt/2 k2)
        multiply(k[1], half, out=tmp)
        add(x, tmp, out=vx)
        matmul(R, vx, out=r)
        multiply(w_column, r_row, out=outer)
        matmul(G, v, out=k[2])
        # stage 4: k4 = f(x + dt k3)
        multiply(k[2], dt, out=tmp)
        add(x, tmp, out=vx)
        matmul(R, vx, out=r)
        multiply(w_column, r_row, out=outer)
        matmul(G, v, out=k[3])
        return x + self._rk4_weights @ k

    # -- quantities of a state ----------------------------------------------------------------
    def attitude(self, x: np.ndarray) -> np.ndarray:
        """Unit attitude quaternion (x, y, z, w) of a state."""
        quat = x[self.quat]
        return quat / np.sqrt(quat @ quat)

    def rotation_vector(self, x: np.ndarray) -> np.ndarray:
        return quaternion_to_rotation_vector(self.attitude(x))

    def beam(self, x: np.ndarray) -> np.ndarray:
        """Beam pointing angles x, y [rad] (Eq. 24 with the attitude as a rotation vector)."""
        beam_q = self.assembly.beam_q
        return beam_q[:, 0:3] @ self.rotation_vector(x) + beam_q[:, 3:] @ x[self.flex]

    def angular_momentum_body(self, x: np.ndarray) -> np.ndarray:
        """Total angular momentum about the body origin, body frame [N m s]."""
        return self._R[0:3] @ x

    def angular_momentum_reference(self, x: np.ndarray) -> np.ndarray:
        """Total angular momentum in the reference frame [N m s] (constant when free and
        the body origin does not translate)."""
        return quaternion_to_dcm(self.attitude(x)) @ self.angular_momentum_body(x)

    def linear_momentum_reference(self, x: np.ndarray) -> np.ndarray:
        """Total linear momentum in the reference frame [N s] (needs translation)."""
        if not self.assembly.translation_axes:
            raise ModelError('the plant has no translation DOFs; linear momentum is not modelled')
        return quaternion_to_dcm(self.attitude(x)) @ (self.assembly.M[3:6] @ x[self.nu])

    def energy(self, x: np.ndarray) -> float:
        """Kinetic plus strain energy [J] of body, appendages, boom and drive (wheels
        excluded: their energy depends on their inertia, which the model does not need)."""
        nu = x[self.nu]
        q_flex = x[self.flex]
        K = self.assembly.K[3:, 3:]
        return 0.5 * float(nu @ self.assembly.M @ nu) + 0.5 * float(q_flex @ K @ q_flex)

    def from_linear_state(self, x_lin: np.ndarray) -> np.ndarray:
        """Nonlinear state from a linear state [theta, q_flex, nu] (attitude from the rotation
        vector theta; wheels at their initial momentum)."""
        asm = self.assembly
        x = self.initial_state()
        theta = x_lin[0:3]
        angle = float(np.linalg.norm(theta))
        axis = theta / angle if angle > 0 else np.zeros(3)
        x[self.quat] = (*(np.sin(angle / 2) * axis), np.cos(angle / 2))
        x[self.flex] = x_lin[3:asm.nq]
        x[self.nu] = x_lin[asm.nq:]
        return x
