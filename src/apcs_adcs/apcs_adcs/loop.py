"""The ADCS loop on a plant in discrete time: closed loop, loop transfer per axis, margins.

The plant is the dynamics core's linear model (``apcs_dynamics.plant.Plant.linear``), held by
exact zero-order hold at the controller period T (the lock-step rule: a torque stamped t acts
over [t, t + T)); the controller is :func:`apcs_adcs.controller.linear_model`. The RF sensor and
the APM angle sensor are ideal here (beam = ``beam.x``, ``beam.y``; angles = ``theta_AS``), and
the torque computed from the measurements stamped t acts from t (no computation delay).

The body is free (the plant as it is) unless an :class:`AcsPd` is given: a stand-in for the
attitude control system, a discrete PD on the true body attitude and rate at the same period
(``T_ctrl = -(kp theta + kd omega)``, per body axis ``kp = J wn^2``, ``kd = 2 zeta wn J``).

The loop of drive axis i is broken at its torque input, the other axis' loop closed:
L_i(z) = -(u_i / w_i), w_i the torque injected into the plant, u_i the controller's output, so
that the closed loop is stable when the Nyquist plot of L_i does not encircle -1 and the gain
margin is how much L_i may be multiplied by before it does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.linalg
import scipy.optimize

from .controller import linear_model
from .errors import DesignError
from .params import AXES, BEAM_AXES, AdcsParams

FREQUENCY_POINTS = 6000       # log grid of the loop transfer, 1e-3 rad/s to just below pi/T
LOWEST_FREQUENCY = 1e-3       # [rad/s]
RESONANCE_HALF_WIDTH = 3.0    # the boom resonance band: w_b (1 +- 3 zeta_b)
RIGID_POLE_TOLERANCE = 1e-7   # |z - 1| below this: an uncontrolled rigid-body mode of the body


@dataclass(frozen=True)
class AcsPd:
    """Stand-in ACS for the design studies: PD on the true body attitude and rate.

    Attributes:
        omega_n: closed-loop natural frequency per body axis [rad/s].
        zeta: damping ratio [1].
    """

    omega_n: float = 0.07
    zeta: float = 0.8

    def gains(self, inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(kp [N m/rad], kd [N m s/rad]) per body axis from the diagonal of J [kg m^2]."""
        J = np.diag(np.asarray(inertia, dtype=float))
        return J * self.omega_n ** 2, 2.0 * self.zeta * self.omega_n * J


class DiscretePlant(NamedTuple):
    """The plant held by ZOH at period T, restricted to what the loop needs."""

    Phi: np.ndarray          # (n, n)
    G_drive: np.ndarray      # (n, 2) torque inputs T_AS (apm_az, apm_el) [N m]
    G_dist: np.ndarray       # (n, 3) body disturbance torque T_dist [N m]
    C_meas: np.ndarray       # (4, n) beam x, y [rad]; theta_AS apm_az, apm_el [rad]
    C_body: np.ndarray       # (6, n) theta x, y, z [rad]; omega x, y, z [rad/s]
    period: float


def discrete_plant(plant, period: float, acs: AcsPd | None = None) -> DiscretePlant:
    """ZOH discretisation at ``period`` [s] of ``plant`` (an apcs_dynamics Plant), with the
    stand-in ACS loop closed if ``acs`` is given.

    Raises:
        DesignError: if the plant's drive axes are not apm_az, apm_el.
    """
    lin = plant.linear
    axes = tuple(plant.assembly.drive_axes)
    if sorted(axes) != sorted(AXES):
        raise DesignError(f'{plant.params.path}: drive axes {list(axes)}; the ADCS drives '
                          f'{list(AXES)}')
    Phi, Gamma = lin.discretize(period)
    drive = [lin.inputs.index(f'T_AS.{a}') for a in AXES]
    dist = [lin.inputs.index(f'T_dist.{a}') for a in 'xyz']
    ctrl = [lin.inputs.index(f'T_ctrl.{a}') for a in 'xyz']
    out = lin.outputs
    rows = [out.index(f'beam.{a}') for a in BEAM_AXES] + [out.index(f'theta_AS.{a}')
                                                           for a in AXES]
    body = [out.index(f'theta.{a}') for a in 'xyz'] + [out.index(f'omega.{a}') for a in 'xyz']
    C_body = lin.C[body]
    if acs is not None:
        kp, kd = acs.gains(plant.params.body.inertia)
        Phi = Phi - Gamma[:, ctrl] @ np.hstack([np.diag(kp), np.diag(kd)]) @ C_body
    return DiscretePlant(Phi, Gamma[:, drive], Gamma[:, dist], lin.C[rows], C_body, period)


class ClosedLoop(NamedTuple):
    """x' = A x + B_cmd cmd + B_dist d over x = [plant, controller]; beam = C_beam x."""

    A: np.ndarray
    B_cmd: np.ndarray
    B_dist: np.ndarray
    C_beam: np.ndarray
    C_torque: np.ndarray
    D_torque_cmd: np.ndarray
    plant_states: int


def closed_loop(dp: DiscretePlant, params: AdcsParams, gain=(1.0, 1.0)) -> ClosedLoop:
    """The linear closed loop; ``gain`` scales each axis' torque (the loop gain)."""
    ctrl = linear_model(params)
    K = np.diag(np.asarray(gain, dtype=float))
    Dy, Dc = ctrl.D[:, :4], ctrl.D[:, 4:]
    By, Bc = ctrl.B[:, :4], ctrl.B[:, 4:]
    n = dp.Phi.shape[0]
    A = np.block([[dp.Phi + dp.G_drive @ K @ Dy @ dp.C_meas, dp.G_drive @ K @ ctrl.C],
                  [By @ dp.C_meas, ctrl.A]])
    B_cmd = np.vstack([dp.G_drive @ K @ Dc, Bc])
    B_dist = np.vstack([dp.G_dist, np.zeros((ctrl.A.shape[0], 3))])
    C_beam = np.hstack([dp.C_meas[:2], np.zeros((2, ctrl.A.shape[0]))])
    C_torque = K @ np.hstack([Dy @ dp.C_meas, ctrl.C])
    return ClosedLoop(A, B_cmd, B_dist, C_beam, C_torque, K @ Dc, n)


def spectral_radius(loop: ClosedLoop) -> float:
    """Largest |eigenvalue| of the closed loop, leaving out the body's uncontrolled rigid-body
    modes (eigenvalues at z = 1 when the body is free). Below 1: asymptotically stable."""
    eigenvalues = np.linalg.eigvals(loop.A)
    moving = eigenvalues[np.abs(eigenvalues - 1.0) > RIGID_POLE_TOLERANCE]
    return float(np.max(np.abs(moving)))


class LoopTransfer:
    """L_i(e^{j w T}) of drive axis i (loop broken at its torque input, other axis closed)."""

    def __init__(self, dp: DiscretePlant, params: AdcsParams, axis: int):
        ctrl = linear_model(params)
        closed = np.eye(2)
        closed[axis, axis] = 0.0
        Dy = ctrl.D[:, :4]
        A = np.block([[dp.Phi + dp.G_drive @ closed @ Dy @ dp.C_meas,
                       dp.G_drive @ closed @ ctrl.C],
                      [ctrl.B[:, :4] @ dp.C_meas, ctrl.A]])
        B = np.concatenate([dp.G_drive[:, axis], np.zeros(ctrl.A.shape[0])])
        C = np.concatenate([Dy[axis] @ dp.C_meas, ctrl.C[axis]])
        self.period = dp.period
        self.axis = axis
        self._H, Q = scipy.linalg.hessenberg(A, calc_q=True)
        self._B = Q.T @ B
        self._C = C @ Q
        self._eye = np.eye(A.shape[0])

    def __call__(self, omega) -> np.ndarray:
        """L at the frequencies ``omega`` [rad/s] (array in, complex array out)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        z = np.exp(1j * omega * self.period)
        return np.array([-(self._C @ np.linalg.solve(zk * self._eye - self._H, self._B))
                         for zk in z])

    def at(self, omega: float) -> complex:
        return complex(self(omega)[0])


class Crossing(NamedTuple):
    frequency: float     # [rad/s]
    margin: float        # phase margin [deg] or gain margin [dB]


class BoomResonance(NamedTuple):
    """The loop at the boom resonance of one drive axis."""

    mode: int                 # boom mode index (the one most coupled to this drive axis)
    frequency: float          # damped frequency of the plant's boom pole [rad/s]
    zeta: float               # its damping ratio
    band: tuple[float, float]  # w_b (1 +- 3 zeta) [rad/s]
    peak_frequency: float     # where |L| is largest in the band [rad/s]
    margin: float             # -20 log10 max |L| over the band [dB], whatever the phase
    phase: float              # arg L at the peak [deg]


class Margins(NamedTuple):
    """Stability margins of one axis' loop."""

    axis: str
    crossovers: tuple[Crossing, ...]        # |L| = 1: frequency, phase margin [deg]
    phase_crossovers: tuple[Crossing, ...]  # arg L = 180 deg: frequency, gain margin [dB]
    boom: BoomResonance

    @property
    def crossover(self) -> Crossing:
        """The gain crossover with the smallest phase margin."""
        return min(self.crossovers, key=lambda c: c.margin)

    @property
    def gain_margin(self) -> Crossing:
        """The phase crossover with the smallest gain margin upwards (|L| < 1 there)."""
        upward = [c for c in self.phase_crossovers if c.margin > 0]
        if not upward:
            return Crossing(math.inf, math.inf)
        return min(upward, key=lambda c: c.margin)

    @property
    def lower_gain_margin(self) -> Crossing | None:
        """The phase crossover below the gain crossover where |L| > 1 (how much the gain may
        fall) with the smallest such margin, or None (margin given as a positive dB)."""
        downward = [Crossing(c.frequency, -c.margin) for c in self.phase_crossovers
                    if c.margin < 0]
        return min(downward, key=lambda c: c.margin) if downward else None


def frequency_grid(period: float, points: int = FREQUENCY_POINTS) -> np.ndarray:
    return np.logspace(math.log10(LOWEST_FREQUENCY), math.log10(0.999 * math.pi / period),
                       points)


def boom_pole(plant, axis: int) -> tuple[int, float, float]:
    """(mode index, damped frequency [rad/s], damping ratio) of the plant's boom pole that is
    most coupled to drive axis ``axis`` (largest |Omega_AS| of the axis), drive free."""
    asm = plant.assembly
    if asm.boom is None:
        raise DesignError(f'{plant.params.path}: the plant has no subreflector boom')
    mode = int(np.argmax(np.abs(asm.boom.Omega_AS[:, axis])))
    block = asm.modal_blocks[plant.params.subreflector.name]
    q_index = block.start + mode
    values, vectors = np.linalg.eig(plant.linear.A)
    nq = asm.nq
    upper = values.imag > 0
    weight = np.abs(vectors[q_index]) / np.maximum(np.linalg.norm(vectors[:nq], axis=0),
                                                   1e-300)
    weight[~upper] = -1.0
    pole = values[int(np.argmax(weight))]
    return mode, float(pole.imag), float(-pole.real / abs(pole))


def margins(plant, params: AdcsParams, axis: int, acs: AcsPd | None = None,
            dp: DiscretePlant | None = None) -> Margins:
    """Crossovers, phase and gain margins and the boom resonance of drive axis ``axis``."""
    dp = discrete_plant(plant, params.period, acs) if dp is None else dp
    L = LoopTransfer(dp, params, axis)
    mode, w_b, zeta_b = boom_pole(plant, axis)
    band = (w_b * (1 - RESONANCE_HALF_WIDTH * zeta_b), w_b * (1 + RESONANCE_HALF_WIDTH * zeta_b))
    w = np.union1d(frequency_grid(params.period), np.linspace(*band, 401))
    values = L(w)
    crossovers = []
    magnitude = np.abs(values) - 1.0
    for k in np.flatnonzero(np.sign(magnitude[:-1]) * np.sign(magnitude[1:]) < 0):
        wc = scipy.optimize.brentq(lambda x: abs(L.at(x)) - 1.0, w[k], w[k + 1], xtol=1e-12)
        crossovers.append(Crossing(wc, _phase_margin(L.at(wc))))
    phase_crossovers = []
    imag = values.imag
    for k in np.flatnonzero(np.sign(imag[:-1]) * np.sign(imag[1:]) < 0):
        if values.real[k] >= 0 and values.real[k + 1] >= 0:
            continue
        w180 = scipy.optimize.brentq(lambda x: L.at(x).imag, w[k], w[k + 1], xtol=1e-12)
        value = L.at(w180)
        if value.real < 0:
            phase_crossovers.append(Crossing(w180, -20.0 * math.log10(abs(value))))
    if not crossovers:
        raise DesignError(f'axis {AXES[axis]}: |L| never crosses 1 between '
                          f'{w[0]:.3g} and {w[-1]:.3g} rad/s')
    in_band = (w >= band[0]) & (w <= band[1])
    peak = int(np.argmax(np.where(in_band, np.abs(values), -1.0)))
    boom = BoomResonance(mode, w_b, zeta_b, band, float(w[peak]),
                         -20.0 * math.log10(abs(values[peak])),
                         math.degrees(np.angle(values[peak])))
    return Margins(AXES[axis], tuple(crossovers), tuple(phase_crossovers), boom)


def band_peak(L: LoopTransfer, band: tuple[float, float], points: int = 801
              ) -> tuple[float, complex]:
    """(frequency [rad/s], L) where |L| is largest over ``band``."""
    w = np.linspace(*band, points)
    values = L(w)
    k = int(np.argmax(np.abs(values)))
    return float(w[k]), complex(values[k])


def _phase_margin(value: complex) -> float:
    margin = (math.degrees(np.angle(value)) + 180.0) % 360.0
    return margin - 360.0 if margin > 180.0 else margin
