"""Design analysis of the attitude loop on a linear plant: loop transfer, margins, modes.

Everything here is discrete time at the controller period T, as the loop runs:

- the plant: the linear model of ``apcs_dynamics`` (``Plant.assembly``) from the body control
  torque ``T_ctrl`` to the attitude ``theta`` and rate ``omega``, discretised by the exact
  zero-order hold at T (the dynamics holds a command over its period, docs/LOCKSTEP.md 4.3).
  By default the APM drive coordinates are held (the ADCS controls them; see
  :func:`attitude_model`); translation velocities, which no other state depends on, are left
  out;
- the controller: the state-space form of :mod:`apcs_acs.controller` per axis (integral,
  Tustin roll-off and notch), without saturation;
- the loop of axis i is broken at its torque input with the other two axes closed (the
  "loop-at-a-time" margins, exact for a gain change on that one axis), or open
  (``others='open'``): L_i(z) = -(torque fed back) / (torque injected), closed when
  1 + L_i = 0.

Margins: every gain crossover (|L| = 1) with its phase margin, every crossing of the negative
real axis (the upper gain margin is the smallest factor > 1 that brings a crossing to -1, the
lower one the largest factor < 1), and for every flexible mode of the plant the *mode gain
margin* -20 log10 max |L| over the mode's resonance band: how much the loop gain could grow
before that resonance peak reaches 0 dB (a gain-stabilised mode has a positive one).

Run ``apcs-acs-design`` (``main``) to print the tables of ``src/apcs_acs/README.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from typing import NamedTuple

import numpy as np
import scipy.linalg
import scipy.optimize
from apcs_common.cliargs import PLOT_EXTENSIONS, entry_point, existing_file, finite_float, \
    output_file

from . import filters
from .controller import coefficients
from .errors import ParameterError
from .params import AXES, AcsParams, load_params_file

MODE_BAND_ZETAS = 3.0      # a mode's resonance band: +-3 zeta w around it
MODE_BAND_MIN = 2e-3       # ... and at least +-0.2 % of its frequency
ZERO_FREQUENCY = 1e-6      # [rad/s] eigenvalues below this are rigid-body modes
UNDAMPED = 1e-12           # damping ratios up to this are undamped (no gain margin)


class Discrete(NamedTuple):
    """x+ = A x + B u, y = C x + D u at period ``dt`` [s]."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float


@dataclasses.dataclass(frozen=True)
class AttitudeModel:
    """Continuous linear model from T_ctrl (3) [N m] to y = [theta (3) rad, omega (3) rad/s].

    ``modes``: the flexible modes (natural frequency [rad/s], damping ratio, name).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    state_names: tuple[str, ...]
    modes: tuple[tuple[float, float, str], ...]

    def discretize(self, dt: float) -> Discrete:
        """Exact zero-order hold at ``dt`` [s]."""
        n, m = self.B.shape
        block = np.zeros((n + m, n + m))
        block[:n, :n] = self.A * dt
        block[:n, n:] = self.B * dt
        exp = scipy.linalg.expm(block)
        return Discrete(exp[:n, :n], exp[:n, n:], self.C, np.zeros((self.C.shape[0], m)), dt)


class ModeMargin(NamedTuple):
    name: str
    frequency: float        # natural frequency of the plant mode [rad/s]
    damping: float          # its damping ratio
    peak_frequency: float   # where |L| peaks in the band (aliased below pi/T) [rad/s]
    peak_gain_db: float     # 20 log10 max |L| in the band
    margin_db: float        # -peak_gain_db


class Crossing(NamedTuple):
    frequency: float        # [rad/s]
    value: complex          # L there


@dataclasses.dataclass(frozen=True)
class LoopMargins:
    """Margins of one axis' loop. Gains in dB, phases in degrees, frequencies in rad/s."""

    axis: str
    others: str
    crossovers: tuple[Crossing, ...]           # |L| = 1
    phase_crossings: tuple[Crossing, ...]      # L real negative
    modes: tuple[ModeMargin, ...]
    stable: bool                               # nominal closed loop (all axes) stable

    @property
    def crossover_frequency(self) -> float:
        return self.crossovers[0].frequency if self.crossovers else math.nan

    @property
    def phase_margin_deg(self) -> float:
        """Smallest phase margin over all gain crossovers."""
        return min((180.0 - abs(math.degrees(np.angle(c.value))) for c in self.crossovers),
                   default=math.inf)

    @property
    def gain_margin(self) -> tuple[float, float]:
        """(upper gain margin [dB] > 0, its frequency); (inf, nan) if none."""
        upper = [(-_db(c.value), c.frequency) for c in self.phase_crossings if abs(c.value) < 1]
        return min(upper, default=(math.inf, math.nan))

    @property
    def lower_gain_margin(self) -> tuple[float, float]:
        """(lower gain margin [dB] < 0, its frequency); (-inf, nan) if none."""
        lower = [(-_db(c.value), c.frequency) for c in self.phase_crossings if abs(c.value) > 1]
        return max(lower, default=(-math.inf, math.nan))

    @property
    def min_mode_margin(self) -> ModeMargin:
        return min(self.modes, key=lambda m: m.margin_db)

    def as_dict(self) -> dict:
        gm, gm_w = self.gain_margin
        lgm, lgm_w = self.lower_gain_margin
        return {
            'axis': self.axis, 'others': self.others, 'stable': self.stable,
            'crossover_rad_s': self.crossover_frequency, 'phase_margin_deg': self.phase_margin_deg,
            'gain_margin_db': gm, 'gain_margin_rad_s': gm_w,
            'lower_gain_margin_db': lgm, 'lower_gain_margin_rad_s': lgm_w,
            'crossovers': [{'rad_s': c.frequency, 'phase_deg': math.degrees(np.angle(c.value))}
                           for c in self.crossovers],
            'modes': [m._asdict() for m in self.modes],
        }


# -- plant ------------------------------------------------------------------------------------

def attitude_model(plant, lock_drive: bool = True) -> AttitudeModel:
    """The attitude part of a plant (``apcs_dynamics.plant.Plant``) as a continuous model.

    With ``lock_drive`` the APM drive angles are held at zero (a rigid constraint: the rows and
    columns of theta_AS are removed from M, D, K). The ADCS holds the drive in the real system;
    with the drive free and no ADCS its flexure suspension (undamped in ets6.yaml) is an almost
    cancelled pole-zero pair in the body axes, which the attitude loop cannot damp.
    """
    asm = plant.assembly
    drive = {i for i, name in enumerate(asm.coordinate_names) if name.startswith('theta_AS.')}
    keep_q = [i for i in range(asm.nq) if not (lock_drive and i in drive)]
    locked_v = {asm.velocity_index(i) for i in range(asm.nq) if i not in keep_q}
    keep_v = [j for j in range(asm.nv) if j not in locked_v]
    M = asm.M[np.ix_(keep_v, keep_v)]
    D = asm.D[np.ix_(keep_v, keep_v)]
    K = asm.K[np.ix_(keep_q, keep_q)]
    E = asm.E[np.ix_(keep_q, keep_v)]
    span = asm.inputs['T_ctrl'][0]
    Bu = asm.B[keep_v, span]
    nq, nv = len(keep_q), len(keep_v)
    solve = scipy.linalg.cho_solve(scipy.linalg.cho_factor(M), np.eye(nv))
    A = np.zeros((nq + nv, nq + nv))
    A[:nq, nq:] = E
    A[nq:, :nq] = -solve @ E.T @ K
    A[nq:, nq:] = -solve @ D
    B = np.vstack([np.zeros((nq, 3)), solve @ Bu])
    names = tuple(asm.coordinate_names[i] for i in keep_q) + tuple(
        name if name.startswith(('omega.', 'v.')) else f'{name}_dot'
        for name in (asm.velocity_names[j] for j in keep_v))
    C = np.zeros((6, nq + nv))
    for k, axis in enumerate(AXES):
        C[k, names.index(f'theta.{axis}')] = 1.0
        C[3 + k, nq + names[nq:].index(f'omega.{axis}')] = 1.0
    # states nothing depends on and nobody reads (translation velocities): left out
    keep = [j for j in range(nq + nv) if np.any(A[:, j]) or np.any(C[:, j])]
    A, B, C = A[np.ix_(keep, keep)], B[keep], C[:, keep]
    names = tuple(names[j] for j in keep)
    return AttitudeModel(A, B, C, names, _flexible_modes(A, names))


def _flexible_modes(A: np.ndarray, names: tuple[str, ...]):
    values, vectors = np.linalg.eig(A)
    coords = [j for j, name in enumerate(names) if not name.endswith('_dot')
              and not name.startswith(('theta.', 'omega.', 'v.'))]
    modes = []
    for value, vector in zip(values, vectors.T):
        if value.imag <= 0 or abs(value) < ZERO_FREQUENCY:
            continue
        weights = np.abs(vector[coords])
        top = weights.max()
        label = ' + '.join(names[coords[k]].removeprefix('xi.')
                           for k in np.argsort(-weights)[:3] if weights[k] >= 0.3 * top)
        modes.append((float(abs(value)), float(-value.real / abs(value)), label))
    return tuple(sorted(modes))


def rotate_paddles(plant_params, angle_rad: float):
    """Plant parameters with every ``paddle`` appendage turned by ``angle_rad`` about its span
    (the appendage x axis): the solar array drive's daily rotation. The body inertia is kept
    (the paddles' inertia about the body x and z axes differ by < 1 %)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    turn = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    appendages = tuple(dataclasses.replace(a, dcm_BA=a.dcm_BA @ turn) if a.kind == 'paddle'
                       else a for a in plant_params.appendages)
    return dataclasses.replace(plant_params, appendages=appendages)


# -- controller -------------------------------------------------------------------------------

def controller_model(params: AcsParams) -> Discrete:
    """The three axes' controllers: input y = [theta (3), omega (3)], output w (3) before
    saturation (torque = -w); states per axis: integral (if ki > 0), low-pass, notch (if any)."""
    T = params.period
    coeffs = coefficients(params)
    blocks = []
    for i in range(3):
        kp, kd, ki = params.kp[i], params.kd[i], params.ki[i]
        # sigma+ = sigma + T theta; v = ki sigma + (kp + ki T) theta + kd omega
        if ki > 0:
            pid = (np.ones((1, 1)), np.array([[T, 0.0]]), np.array([[ki]]),
                   np.array([[kp + ki * T, kd]]))
        else:
            pid = (np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.array([[kp, kd]]))
        system = _series(pid, filters.state_space(coeffs.lowpass, i))
        if params.has_notch[i]:
            system = _series(system, filters.state_space(coeffs.notch, i))
        blocks.append(system)
    A = scipy.linalg.block_diag(*[b[0] for b in blocks])
    n = A.shape[0]
    B, C, D = np.zeros((n, 6)), np.zeros((3, n)), np.zeros((3, 6))
    row = 0
    for i, (a, b, c, d) in enumerate(blocks):
        k = a.shape[0]
        B[row:row + k, [i, 3 + i]] = b
        C[i, row:row + k] = c[0]
        D[i, [i, 3 + i]] = d[0]
        row += k
    return Discrete(A, B, C, D, T)


def _series(first, second):
    """Second system driven by the first one's output."""
    a1, b1, c1, d1 = first
    a2, b2, c2, d2 = second
    A = np.block([[a1, np.zeros((a1.shape[0], a2.shape[0]))], [b2 @ c1, a2]])
    B = np.vstack([b1, b2 @ d1])
    C = np.hstack([d2 @ c1, c2])
    return A, B, C, d2 @ d1


# -- loops ------------------------------------------------------------------------------------

def closed_loop(plant: Discrete, ctrl: Discrete, gains=(1.0, 1.0, 1.0)) -> np.ndarray:
    """State matrix of the closed loop, axis i's controller output scaled by ``gains[i]``."""
    G = np.diag(np.asarray(gains, dtype=float))
    Phi, Gam, C = plant.A, plant.B, plant.C
    return np.block([[Phi - Gam @ G @ ctrl.D @ C, -Gam @ G @ ctrl.C],
                     [ctrl.B @ C, ctrl.A]])


def spectral_radius(matrix: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(matrix))))


def broken_loop(plant: Discrete, ctrl: Discrete, axis: int, others: str = 'closed',
                gains=(1.0, 1.0, 1.0)) -> Discrete:
    """L of ``axis`` (0, 1, 2): torque injected at its input -> its controller's torque,
    with the other axes ``'closed'`` (at ``gains``) or ``'open'``."""
    if others not in ('closed', 'open'):
        raise ParameterError(f"others = {others!r}; expected 'closed' or 'open'")
    g = np.asarray(gains, dtype=float).copy()
    g_axis = g[axis]
    g[axis] = 0.0
    if others == 'open':
        g[:] = 0.0
    A = closed_loop(plant, ctrl, g)
    n = plant.A.shape[0]
    B = np.zeros((A.shape[0], 1))
    B[:n, 0] = plant.B[:, axis]
    C = g_axis * np.hstack([ctrl.D[axis] @ plant.C, ctrl.C[axis]])[None, :]
    return Discrete(A, B, C, np.zeros((1, 1)), plant.dt)


def response(system: Discrete, omega: np.ndarray) -> np.ndarray:
    """SISO H(e^{j w dt}) at each omega [rad/s]."""
    H, Q = scipy.linalg.hessenberg(system.A, calc_q=True)
    b = Q.T @ system.B[:, 0]
    c = system.C[0] @ Q
    eye = np.eye(H.shape[0])
    z = np.exp(1j * np.atleast_1d(omega) * system.dt)
    return np.array([c @ np.linalg.solve(zk * eye - H, b) for zk in z]) + system.D[0, 0]


def margins(model: AttitudeModel, params: AcsParams, axis: int, others: str = 'closed',
            points: int = 4000) -> LoopMargins:
    """Crossovers, phase crossings and mode gain margins of one axis' loop."""
    plant = model.discretize(params.period)
    ctrl = controller_model(params)
    loop = broken_loop(plant, ctrl, axis, others)
    nyquist = math.pi / params.period
    bands = [_mode_band(w, z, params.period) for w, z, _ in model.modes]
    grid = np.unique(np.concatenate(
        [np.geomspace(1e-4, nyquist * (1 - 1e-9), points)]
        + [np.linspace(lo, hi, 201) for lo, hi in bands]))
    L = response(loop, grid)

    def f(w):
        return response(loop, w)[0]

    crossovers = [Crossing(w, f(w)) for w in _roots(lambda w: abs(f(w)) - 1.0, grid,
                                                    np.abs(L) - 1.0)]
    phase = [Crossing(w, f(w)) for w in _roots(lambda w: f(w).imag, grid, L.imag)]
    phase = tuple(c for c in phase if c.value.real < 0)
    modes = []
    for (w_n, zeta, name), (lo, hi) in zip(model.modes, bands):
        if zeta <= UNDAMPED:
            # an undamped resonance peaks at infinity: no gain margin, whatever its coupling
            modes.append(ModeMargin(name, w_n, zeta, (lo + hi) / 2, math.inf, -math.inf))
            continue
        # the band on the common grid, and +-4 zeta around the resonance itself (which the
        # grid cannot resolve for a very lightly damped mode)
        centre = _resonance(w_n, zeta, params.period)
        local = np.concatenate([grid[(grid >= lo) & (grid <= hi)],
                                centre * (1 + zeta * np.linspace(-4, 4, 161))])
        local = np.unique(local[(local > 0) & (local < nyquist)])
        values = np.abs(response(loop, local))
        k = int(np.argmax(values))
        left, right = local[max(k - 1, 0)], local[min(k + 1, len(local) - 1)]
        best = scipy.optimize.minimize_scalar(lambda w: -abs(f(w)), bounds=(left, right),
                                              method='bounded', options={'xatol': 1e-15})
        w_peak, peak = (best.x, -best.fun) if -best.fun > values[k] else (local[k], values[k])
        modes.append(ModeMargin(name, w_n, zeta, float(w_peak), 20 * math.log10(peak),
                                -20 * math.log10(peak)))
    stable = spectral_radius(closed_loop(plant, ctrl)) < 1.0
    return LoopMargins(AXES[axis], others, tuple(crossovers), phase, tuple(modes), stable)


def _resonance(omega_n: float, zeta: float, period: float) -> float:
    """Frequency [rad/s] of the mode's discrete pole, aliased into (0, pi/T)."""
    pole = np.exp(complex(-zeta * omega_n, omega_n * math.sqrt(max(1 - zeta ** 2, 0.0))) * period)
    return abs(np.angle(pole)) / period


def _mode_band(omega_n: float, zeta: float, period: float) -> tuple[float, float]:
    """Frequencies [rad/s] around the mode's resonance in the discrete loop."""
    centre = _resonance(omega_n, zeta, period)
    half = max(MODE_BAND_ZETAS * zeta * omega_n, MODE_BAND_MIN * centre)
    return max(centre - half, 1e-5), min(centre + half, math.pi / period * (1 - 1e-9))


def _roots(func, grid, values) -> list[float]:
    roots = []
    for k in np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0):
        roots.append(float(scipy.optimize.brentq(func, grid[k], grid[k + 1], xtol=1e-12)))
    return roots


def _db(value) -> float:
    return 20.0 * math.log10(abs(value))


def pid_gains(inertia: np.ndarray, omega_n: float, zeta: float, integral_ratio: float):
    """(kp, kd, ki) per axis for a rigid body of axis inertias ``inertia`` [kg m^2]:
    kp = J wn^2, kd = 2 zeta J wn, ki = kp wn * integral_ratio (ratio 0: PD)."""
    J = np.asarray(inertia, dtype=float)
    kp = J * omega_n ** 2
    return kp, 2 * zeta * J * omega_n, kp * omega_n * integral_ratio


# -- report -----------------------------------------------------------------------------------

def analyse(plant, params: AcsParams, lock_drive: bool = True, others: str = 'closed'):
    model = attitude_model(plant, lock_drive)
    return [margins(model, params, axis, others) for axis in range(3)]


def markdown_table(results: list[LoopMargins], title: str = '') -> str:
    lines = [f'**{title}**', ''] if title else []
    lines += ['| axis | crossover [rad/s] (Hz) | phase margin [deg] | gain margin [dB] at rad/s '
              '| lower gain margin [dB] at rad/s | smallest mode margin [dB]: mode (rad/s) |',
              '| --- | --- | --- | --- | --- | --- |']
    for r in results:
        gm, gm_w = r.gain_margin
        lgm, lgm_w = r.lower_gain_margin
        worst = r.min_mode_margin
        lines.append(f'| {r.axis} | {r.crossover_frequency:.4f} '
                     f'({r.crossover_frequency / (2 * math.pi):.4f}) '
                     f'| {r.phase_margin_deg:.1f} | {gm:.1f} at {gm_w:.3f} '
                     f'| {lgm:.1f} at {lgm_w:.4f} | {worst.margin_db:.1f}: {worst.name} '
                     f'({worst.frequency:.3f}) |')
    return '\n'.join(lines)


def mode_table(results: list[LoopMargins]) -> str:
    modes = results[0].modes
    lines = ['| mode | w [rad/s] (Hz) | zeta | ' + ' | '.join(
        f'margin {r.axis} [dB]' for r in results) + ' |',
        '| --- | --- | --- | ' + ' | '.join('---' for _ in results) + ' |']
    for k, mode in enumerate(modes):
        cells = ' | '.join(f'{r.modes[k].margin_db:.1f}' for r in results)
        lines.append(f'| {mode.name} | {mode.frequency:.3f} ({mode.frequency / 2 / math.pi:.3f})'
                     f' | {mode.damping:.4f} | {cells} |')
    return '\n'.join(lines)


def plot_loops(plant, params: AcsParams, path, lock_drive: bool = True) -> None:
    """Bode magnitude and phase of each axis' loop (one figure) to a PNG file."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    model = attitude_model(plant, lock_drive)
    disc, ctrl = model.discretize(params.period), controller_model(params)
    omega = np.geomspace(1e-3, math.pi / params.period * 0.999, 4000)
    figure, (mag, phase) = plt.subplots(2, 1, sharex=True, figsize=(8, 7))
    for axis in range(3):
        L = response(broken_loop(disc, ctrl, axis), omega)
        mag.semilogx(omega, 20 * np.log10(np.abs(L)), label=f'L_{AXES[axis]}')
        phase.semilogx(omega, np.degrees(np.unwrap(np.angle(L))) % 360 - 360)
    for w, _, _ in model.modes:
        mag.axvline(w, color='0.85', lw=0.6, zorder=0)
    mag.axhline(0, color='k', lw=0.8)
    mag.axhline(-6, color='r', lw=0.6, ls='--', label='-6 dB')
    phase.axhline(-180, color='k', lw=0.8)
    mag.set_ylabel('|L| [dB]')
    phase.set_ylabel('phase [deg]')
    phase.set_xlabel('frequency [rad/s]')
    mag.set_ylim(-120, 80)
    mag.legend()
    for ax in (mag, phase):
        ax.grid(True, which='both', alpha=0.3)
    mag.set_title(f'ACS loops (others closed), T = {params.period:g} s')
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


@entry_point('apcs-acs-design')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='apcs-acs-design',
        description='Margins of the ACS loops on a linear plant (src/apcs_acs/README.md).')
    parser.add_argument('plant', type=existing_file(),
                        help='plant file, e.g. ros2_ws/config/plants/ets6.yaml or '
                        'package://apcs_dynamics/config/plants/ets6.yaml')
    parser.add_argument('--params', type=existing_file(),
                        default='package://apcs_acs/config/acs.yaml',
                        help='ROS 2 parameter file of the acs node, a path or '
                        'package://<pkg>/<path> (default: %(default)s)')
    parser.add_argument('--paddle-angles', type=finite_float, nargs='+', default=[0.0, 90.0],
                        metavar='DEG', help='solar array drive angles to analyse [deg]')
    parser.add_argument('--drive', choices=('locked', 'free'), default='locked',
                        help='APM drive held by the ADCS (default) or free (no ADCS)')
    parser.add_argument('--others', choices=('closed', 'open'), default='closed',
                        help='the other two axes closed (default) or open')
    parser.add_argument('--json', action='store_true', help='print JSON instead of tables')
    parser.add_argument('--plot', metavar='PNG', type=output_file(*PLOT_EXTENSIONS),
                        help='write a Bode plot of the loops (.png, .pdf, .svg, ...)')
    args = parser.parse_args(argv)
    from apcs_common.errors import ApcsError
    from apcs_dynamics.plant import Plant

    try:
        plant = Plant.from_file(args.plant)          # both readers take package:// paths
        params = load_params_file(args.params)
        cases = {}
        for angle in args.paddle_angles:
            turned = Plant(rotate_paddles(plant.params, math.radians(angle)))
            cases[angle] = analyse(turned, params, args.drive == 'locked', args.others)
    except ApcsError as exc:
        print(f'apcs-acs-design: error: {exc}', file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({f'{angle:g}': [r.as_dict() for r in results]
                          for angle, results in cases.items()}, indent=1))
    else:
        for angle, results in cases.items():
            title = (f'paddle angle {angle:g} deg, drive {args.drive}, other axes '
                     f'{args.others}; all three loops closed: '
                     f'{"stable" if results[0].stable else "UNSTABLE"}')
            print(markdown_table(results, title))
            print()
            print(mode_table(results))
            print()
    if args.plot:
        plot_loops(plant, params, args.plot, args.drive == 'locked')
    return 0


if __name__ == '__main__':
    sys.exit(main())
