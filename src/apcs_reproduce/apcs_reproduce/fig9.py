"""Fig. 9: apparatus 2's closed-loop response to a 0.05 deg step command, distributed run
against the analysis.

Apparatus 2 (Fig. 8, Table 2): a beam on a massive base with a dc-motor-driven mirror at its
tip; Eqs. 22-24 without the theta_S terms, the first boom mode only:

    I_AS thAS'' + Omega_AS xi'' + k_p thAS = T_AS
    C xi'' + 2 zeta sqrt(C K) xi' + K xi + Omega_AS thAS'' = 0,   K = w_ASB^2
    thB = K_B (thAS + (gamma Phi_AS + Phi'_AS) xi),   K_B = 1

Distributed run (``systems/apparatus2_step.yaml``): the dynamics node on
``plants/apparatus2.yaml``, the sensors node (the mirror's drive angle; the beam of Eq. 24 as
the autocollimator), the ``mirror_pd`` controller node (``src/apcs_adcs/MIRROR_PD.md``: PD on
the drive angle) and the scenario node's step of the beam command, lock-step at 100 Hz,
recorded; the response is the autocollimator's ``sensors/rf`` x.

Analysis (the independent reference): the equations above as a 4-state model built here from
the Table 2 numbers (as printed: Omega_AS = 1.56e-3, C = 1.846; zeta = 0.01 and k_p = 0 from
the plant file, the paper gives neither), held by an exact ZOH at the controller period, with
the same controller law (``apcs_adcs.mirror.MirrorPd``) and the lock-step timing (the torque
computed from the angle at tick k acts over [kT, (k+1)T)). Not through ``apcs_dynamics``.

Claims: (a) the distributed response equals the analysis; (b) its vibration (the boom's
ringing, fitted after the drive transient) is at the closed-loop boom pole's damped frequency,
next to the locked-mirror mode w_ASB / sqrt(C) = 2.296 rad/s, not the bare beam's 3.12 rad/s;
(c) its steady state equals the loop's analytic steady state (Kp / (Kp + k_p) of the command:
zero offset with k_p = 0); (d) the loop is stable.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import NamedTuple

import numpy as np

from apcs_common.resources import share_directory

from .claim import Claim
from .distributed import CONFIG, launch

SYSTEM = CONFIG / 'systems' / 'apparatus2_step.yaml'
PLANT = share_directory('apcs_dynamics') / 'config' / 'plants' / 'apparatus2.yaml'
CONTROLLER = share_directory('apcs_adcs') / 'config' / 'mirror_pd.yaml'
STEP_DEG, STEP_AT_S = 0.05, 1.0           # scenarios/apparatus2_step.yaml
SETTLE_S = 5.0                            # the drive pair (sigma 4.4 /s) is gone 5 s after
MATCH_TOLERANCE = 1e-3                    # of the step
FREQUENCY_TOLERANCE = 1e-3                # relative
OFFSET_TOLERANCE = 1e-3                   # of the step


class Apparatus2(NamedTuple):
    """Coefficients of Eqs. 22-24 for apparatus 2 (SI)."""

    I_AS: float = 5.0e-4          # kg m^2, Table 2
    Omega_AS: float = 1.56e-3     # kg^0.5 m, Table 2
    C: float = 1.846              # 1, Table 2
    w_ASB: float = 3.12           # rad/s, Table 2
    gamma: float = 0.08           # rad/m, Table 2
    Phi_AS: float = 1.686         # Table 2
    dPhi_AS: float = 3.116        # rad, Table 2 (Phi'_AS)
    zeta: float = 0.01            # plants/apparatus2.yaml (not in the paper)
    k_p: float = 0.0              # N m/rad, plants/apparatus2.yaml (no spring on the drive)
    K_B: float = 1.0              # plants/apparatus2.yaml (the autocollimator reads the mirror)

    @property
    def locked_frequency(self) -> float:
        """Boom mode with the mirror held on the tip, w_ASB / sqrt(C) [rad/s]."""
        return self.w_ASB / math.sqrt(self.C)

    @property
    def free_frequency(self) -> float:
        """Boom mode with the mirror free (T_AS = 0, k_p = 0): w_ASB / sqrt(C - Omega_AS^2 /
        I_AS) [rad/s]."""
        return self.w_ASB / math.sqrt(self.C - self.Omega_AS ** 2 / self.I_AS)

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, c_beam, c_drive): state [thAS, xi, thAS', xi'], input T_AS [N m]."""
        K = self.w_ASB ** 2
        M = np.array([[self.I_AS, self.Omega_AS], [self.Omega_AS, self.C]])
        stiffness = np.diag([self.k_p, K])
        damping = np.diag([0.0, 2 * self.zeta * math.sqrt(self.C * K)])
        Mi = np.linalg.inv(M)
        A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ stiffness, -Mi @ damping]])
        B = np.concatenate([np.zeros(2), Mi @ [1.0, 0.0]])
        c_beam = self.K_B * np.array([1.0, self.gamma * self.Phi_AS + self.dPhi_AS, 0, 0])
        return A, B, c_beam, np.array([1.0, 0.0, 0.0, 0.0])


def from_plant_file(path: Path = PLANT) -> Apparatus2:
    """The coefficients as ``plants/apparatus2.yaml`` implies them, read from its YAML (not
    through apcs_dynamics): Omega_AS = I_AS Phi'_AS, C = 1 + m Phi_AS^2 + I_AS Phi'_AS^2."""
    from apcs_common.yamlfile import read_mapping
    data = read_mapping(path, 'plant file')
    sub = data['subreflector']
    boom = sub['boom']
    I_AS = sub['inertia']['value'][2][2]
    phi = boom['tip_translation']['value'][1][0]
    dphi = boom['tip_rotation']['value'][2][0]
    m = sub['mass']['value']
    return Apparatus2(I_AS=I_AS, Omega_AS=I_AS * dphi, C=1 + m * phi ** 2 + I_AS * dphi ** 2,
                      w_ASB=boom['frequencies']['value'][0], gamma=sub['gamma']['value'],
                      Phi_AS=phi, dPhi_AS=dphi, zeta=boom['damping']['value'][0],
                      k_p=sub['bearing_stiffness']['value'][0],
                      K_B=sub['drive_ratio']['value'][0][0])


def zoh(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order hold over T [s]."""
    import scipy.linalg
    n = A.shape[0]
    E = scipy.linalg.expm(np.block([[A, B[:, None]], [np.zeros((1, n + 1))]]) * T)
    return E[:n, :n], E[:n, n]


def closed_loop(model: Apparatus2, params) -> dict:
    """The sampled loop at the controller period: plant ZOH and the controller's linear
    model; state [plant (4), controller (2)], input the beam command. Poles (z and s = ln z /
    T), the analytic steady state of beam per command (DC gain), Kp / (Kp + k_p)."""
    from apcs_adcs.mirror import MirrorPd
    A, B, c_beam, c_drive = model.state_space()
    T = params.period
    Phi, Gamma = zoh(A, B, T)
    Ac, Bc, Cc, Dc = MirrorPd(params).linear_model()
    # u_k = Cc xc + Dc [theta_k, c_k];  xc' = Ac xc + Bc [theta_k, c_k];  theta_k = c_drive x
    top = np.hstack([Phi + np.outer(Gamma, Dc[0, 0] * c_drive), np.outer(Gamma, Cc[0])])
    bottom = np.hstack([np.outer(Bc[:, 0], c_drive), Ac])
    closed = np.vstack([top, bottom])
    command = np.concatenate([Gamma * Dc[0, 1], Bc[:, 1]])
    out = np.concatenate([c_beam, np.zeros(2)])
    z = np.linalg.eigvals(closed)
    s = np.log(z[np.abs(z) > 1e-9].astype(complex)) / T     # the filter state's z is ~0
    dc = float(out @ np.linalg.solve(np.eye(closed.shape[0]) - closed, command))
    boom = s[np.argmin(np.abs(np.abs(s.imag) - model.locked_frequency))]
    return {'z': z, 's': s, 'dc_gain': dc, 'boom_pole': complex(boom.real, abs(boom.imag)),
            'analytic_steady_state': params.kp / (params.kp + model.k_p)}


def simulate(model: Apparatus2, params, duration: float, step_rad: float,
             step_at: float = STEP_AT_S) -> dict:
    """The offline closed loop, tick by tick, with the real controller (clips included): time
    [s], beam and drive angle [rad], torque [N m] at each tick t = k T, k = 0 ... duration / T."""
    from apcs_adcs.mirror import MirrorPd
    A, B, c_beam, c_drive = model.state_space()
    T = params.period
    Phi, Gamma = zoh(A, B, T)
    controller = MirrorPd(params)
    ticks = int(round(duration / T)) + 1
    start = int(round(step_at / T))
    x = np.zeros(4)
    beam, drive, torque = np.zeros(ticks), np.zeros(ticks), np.zeros(ticks)
    for k in range(ticks):
        beam[k], drive[k] = c_beam @ x, c_drive @ x
        torque[k] = controller.step(drive[k], step_rad if k >= start else 0.0)
        x = Phi @ x + Gamma * torque[k]
    return {'time': np.arange(ticks) * T, 'beam': beam, 'drive': drive, 'torque': torque}


def fit_ringing(time: np.ndarray, y: np.ndarray) -> dict:
    """y ~ y_ss + exp(-sigma tau) (a cos w tau + b sin w tau), tau = t - t[0]: least squares
    (variable projection: y_ss, a, b linear, sigma and w by scipy's least_squares, w started
    from the FFT peak). Returns y_ss, sigma [1/s], w [rad/s], amplitude and the rms residual."""
    import scipy.optimize
    tau = time - time[0]

    def basis(p):
        sigma, w = p
        decay = np.exp(-sigma * tau)
        return np.column_stack([np.ones_like(tau), decay * np.cos(w * tau),
                                decay * np.sin(w * tau)])

    def residual(p):
        G = basis(p)
        return G @ np.linalg.lstsq(G, y, rcond=None)[0] - y

    detrended = y - np.polyval(np.polyfit(tau, y, 1), tau)
    n = 16 * tau.size
    spectrum = np.abs(np.fft.rfft(detrended * np.hanning(tau.size), n))
    w0 = 2 * np.pi * np.fft.rfftfreq(n, tau[1] - tau[0])[1 + np.argmax(spectrum[1:])]
    fit = scipy.optimize.least_squares(residual, [0.0, w0], x_scale=[0.01, 0.01],
                                       xtol=1e-15, ftol=1e-15, gtol=1e-15)
    coefficients = np.linalg.lstsq(basis(fit.x), y, rcond=None)[0]
    return {'steady_state': float(coefficients[0]), 'sigma': float(fit.x[0]),
            'frequency': float(fit.x[1]), 'amplitude': float(np.hypot(*coefficients[1:])),
            'rms_residual': float(np.sqrt(np.mean(residual(fit.x) ** 2))),
            'fft_frequency': float(w0)}


def read_run(bag: Path, namespace: str = '/apcs') -> dict:
    """time [s], autocollimator beam (sensors/rf x), true beam, drive angle (sensors/apm),
    torque (adcs/torque) and command (adcs/command x) of a recorded run, matched by stamp."""
    from apcs_bags.bag import read_messages
    names = {'sensors/rf': 'beam', 'truth/beam': 'beam_truth', 'sensors/apm': 'drive',
             'adcs/torque': 'torque', 'adcs/command': 'command'}
    series: dict[str, dict[int, float]] = {name: {} for name in names.values()}
    for topic, _, msg in read_messages(bag, [f'{namespace}/{t}' for t in names]):
        name = names[topic[len(namespace) + 1:]]
        t = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if name in ('drive', 'torque'):
            value = (msg.position if name == 'drive' else msg.effort)[0]
        else:
            value = msg.vector.x
        series[name].setdefault(t, value)
    stamps = sorted(set.intersection(*(set(s) for s in series.values())))
    if len(stamps) < 100:
        raise RuntimeError(f'{bag}: only {len(stamps)} ticks with every topic')
    run = {name: np.array([s[t] for t in stamps]) for name, s in series.items()}
    run['time'] = np.array(stamps) * 1e-9
    return run


def plot(run: dict, offline: dict, fit: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    t, beam = run['time'], np.degrees(run['beam'])
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True,
                                         gridspec_kw={'height_ratios': [3, 2]})
    top.plot(offline['time'], np.degrees(offline['beam']), 'k-', lw=1.2,
             label='analysis (Eqs. 22-24, Table 2)')
    top.plot(t[::20], beam[::20], 'o', ms=3, mfc='none', label='distributed run (autocollimator)')
    top.plot(t, np.degrees(run['command']), '--', color='gray', lw=1, label='command')
    top.set_ylabel('beam angle [deg]')
    top.set_title('Fig. 9: apparatus 2 step response (0.05 deg command, mirror PD)')
    top.legend(fontsize=8, loc='lower right')
    after = t >= STEP_AT_S
    scale = 1e4
    bottom.plot(offline['time'][offline['time'] >= STEP_AT_S],
                scale * (np.degrees(offline['beam']) - STEP_DEG)[offline['time'] >= STEP_AT_S],
                'k-', lw=1.2)
    bottom.plot(t[after][::5], scale * (beam[after][::5] - STEP_DEG), 'o', ms=2, mfc='none')
    start = STEP_AT_S + SETTLE_S
    tau = t[t >= start] - start
    envelope = scale * np.degrees(fit['amplitude'] * np.exp(-fit['sigma'] * tau))
    offset = scale * (math.degrees(fit['steady_state']) - STEP_DEG)
    for sign in (1, -1):
        bottom.plot(t[t >= start], offset + sign * envelope, ':', color='C3', lw=1)
    bottom.set_ylim(-4 * np.max(envelope), 4 * np.max(envelope))
    bottom.set_ylabel('beam - 0.05 deg [1e-4 deg]')
    bottom.set_xlabel('time [s]')
    bottom.text(0.99, 0.95, f'boom ringing {fit["frequency"]:.4f} rad/s (fit, dotted envelope)',
                transform=bottom.transAxes, ha='right', va='top', fontsize=8)
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def measure(quick: bool = False, domain_id: int | None = None) -> dict:
    """The distributed step run, recorded and read back."""
    duration = 30.0 if quick else 60.0
    with tempfile.TemporaryDirectory(prefix='apcs-fig9-') as tmp:
        bag = Path(tmp) / 'bag'
        launch(SYSTEM, duration, bag, domain_id)
        run = read_run(bag)
    run['duration'] = duration
    return run


def run(out: Path, quick: bool = False, domain_id: int | None = None) -> list[Claim]:
    from apcs_adcs.mirror import load_params_file
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    params = load_params_file(CONTROLLER)
    table2, plant_file = Apparatus2(), from_plant_file()
    step = math.radians(STEP_DEG)
    measured = measure(quick, domain_id)
    duration = measured['duration']
    offline = simulate(table2, params, duration, step)
    offline_plant = simulate(plant_file, params, duration, step)
    n = min(offline['time'].size, measured['time'].size)
    if not np.allclose(measured['time'][:n], offline['time'][:n], atol=1e-9):
        raise RuntimeError('the recorded ticks are not those of the analysis (0, T, 2T ...)')

    def worst(a, b):
        return float(np.max(np.abs(a[:n] - b[:n])) / step)

    match = {'max_beam_difference_table2': worst(measured['beam'], offline['beam']),
             'max_beam_difference_plant_file': worst(measured['beam'], offline_plant['beam']),
             'max_drive_difference_table2': worst(measured['drive'], offline['drive']),
             'max_truth_vs_autocollimator': worst(measured['beam'], measured['beam_truth'])}
    tail = measured['time'] >= STEP_AT_S + SETTLE_S
    fit = fit_ringing(measured['time'][tail], measured['beam'][tail])
    loop = closed_loop(table2, params)
    boom = loop['boom_pole']
    boom_plant_file = closed_loop(plant_file, params)['boom_pole']
    pole_damped = boom.imag
    nyquist = math.pi / params.period      # a negative real z has Im(ln z / T) = pi / T
    drive_pair = [complex(v) for v in loop['s']
                  if 0.1 < v.imag < 0.9 * nyquist and abs(v.imag - boom.imag) > 0.1]
    plot(measured, offline, fit, out / 'fig9.png')
    values = {**match, 'fit': fit, 'closed_loop_poles_s': [[v.real, v.imag] for v in loop['s']],
              'closed_loop_poles_abs_z': [float(abs(v)) for v in loop['z']],
              'boom_pole_s': [boom.real, boom.imag], 'dc_gain': loop['dc_gain'],
              'boom_pole_plant_file_s': [boom_plant_file.real, boom_plant_file.imag],
              'analytic_steady_state': loop['analytic_steady_state'],
              'locked_mirror_frequency': table2.locked_frequency,
              'free_mirror_frequency': table2.free_frequency, 'bare_boom_frequency': table2.w_ASB,
              'controller': params.to_mapping(), 'step_rad': step, 'duration_s': duration,
              'quick': quick, 'peak_beam_deg': float(np.degrees(measured['beam'].max())),
              'peak_time_s': float(measured['time'][np.argmax(measured['beam'])]),
              'final_beam_deg': float(np.degrees(measured['beam'][-1])),
              'drive_pair_s': [[v.real, v.imag] for v in drive_pair]}
    ratio = fit['steady_state'] / step
    stable = max(abs(v) for v in loop['z']) < 1 and fit['sigma'] > 0
    frequency_error = fit['frequency'] / pole_damped - 1
    sigma_error = fit['sigma'] / -boom.real - 1
    ok_match = match['max_beam_difference_table2'] <= MATCH_TOLERANCE
    return [
        Claim(id='fig9.match', figure='Fig. 9',
              paper='the experimental graph nearly agrees with the analytical one (differences '
                    'from the initial condition, the dc motor and higher boom modes)',
              ours=(f'max |distributed - analysis| = {match["max_beam_difference_table2"]:.1e} of '
                    f'the step over {duration:g} s (Table 2 as printed); '
                    f'{match["max_beam_difference_plant_file"]:.1e} with the plant file\'s own '
                    'coefficients (Omega_AS = I_AS Phi\'_AS = 1.558e-3, C from its mass)'),
              agrees=ok_match,
              tolerance=f'max |difference| <= {MATCH_TOLERANCE:g} of the 0.05 deg step',
              reason='' if ok_match else 'the distributed response departs from the analysis',
              values=values, plots=['fig9.png']),
        Claim(id='fig9.vibration', figure='Fig. 9',
              paper='the experimental result has the same vibration frequency as the analysis',
              ours=(f'ringing at {fit["frequency"]:.5f} rad/s (fit after t = '
                    f'{STEP_AT_S + SETTLE_S:g} s, amplitude {fit["amplitude"] / step:.2e} of the '
                    f'step); closed-loop boom pole {pole_damped:.5f} rad/s '
                    f'({frequency_error:+.1e}; '
                    f'{fit["frequency"] / boom_plant_file.imag - 1:+.0e} from the plant file\'s),'
                    f' decay {fit["sigma"]:.4f} /s vs {-boom.real:.4f}; mirror locked '
                    f'w_ASB/sqrt(C) = {table2.locked_frequency:.4f}, free '
                    f'{table2.free_frequency:.4f}, bare boom {table2.w_ASB:g} rad/s; drive pair '
                    + ', '.join(f'{-v.real:.2f} +- j{v.imag:.2f}' for v in drive_pair)),
              agrees=abs(frequency_error) <= FREQUENCY_TOLERANCE,
              tolerance=f'fitted frequency within {FREQUENCY_TOLERANCE:g} (relative) of the '
                        'closed-loop boom pole\'s damped frequency',
              reason='' if abs(frequency_error) <= FREQUENCY_TOLERANCE
              else 'the ringing is not at the closed-loop boom pole',
              values=values, plots=['fig9.png']),
        Claim(id='fig9.offset', figure='Fig. 9',
              paper='the experimental result has the same offset against a step command of '
                    '0.05 deg as the analysis',
              ours=(f'steady state {math.degrees(fit["steady_state"]):.6f} deg = {ratio:.6f} of '
                    f'the command (offset '
                    f'{math.degrees(fit["steady_state"]) - STEP_DEG:+.1e} deg);'
                    f' analytic Kp / (Kp + k_p) = {loop["analytic_steady_state"]:g} (k_p = '
                    f'{table2.k_p:g}: no offset), DC gain of the sampled loop '
                    f'{loop["dc_gain"]:.6f}'),
              agrees=abs(ratio - loop['analytic_steady_state']) <= OFFSET_TOLERANCE,
              tolerance=f'fitted steady state within {OFFSET_TOLERANCE:g} of the step of the '
                        'analytic one',
              reason='' if abs(ratio - loop['analytic_steady_state']) <= OFFSET_TOLERANCE
              else 'the steady state differs from the analytic one',
              values=values, plots=['fig9.png']),
        Claim(id='fig9.stable', figure='Fig. 9',
              paper='the experimental result is stable',
              ours=(f'largest closed-loop |z| = {max(abs(v) for v in loop["z"]):.6f} (T = '
                    f'{params.period:g} s); the measured ringing decays at {fit["sigma"]:.4f} /s '
                    f'({sigma_error:+.1e} from the boom pole\'s {-boom.real:.4f} /s)'),
              agrees=stable and abs(sigma_error) <= 0.05,
              tolerance='every closed-loop pole inside the unit circle and the measured decay '
                        'within 5 % of the boom pole\'s',
              reason=('' if stable and abs(sigma_error) <= 0.05 else
                      'unstable' if not stable else
                      'the measured decay departs from the closed-loop boom pole\'s'),
              values=values, plots=['fig9.png']),
    ]
