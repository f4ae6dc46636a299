"""Fig. 11: pointing deviation caused by the 3.5 m main reflector's vibration under a 1 N m,
0.4 s body torque, against the reflector's rigidity.

The deviation is the main reflector's own share of the beam pointing error, K_V xi (docs/MODEL.md
section 2, Fig. 10): xi the reflector's modal coordinates, K_V its beam sensitivity from the plant
file. Rigidity: every stiffness of the reflector (dish and its two-point support) is scaled by s.
The interface-fixed, mass-normalised mode shapes are then unchanged (K Phi = M Phi w^2 still holds
with w^2 scaled by s), so P, H and K_V stay and the frequencies scale by sqrt(s): the sweep is
exact, with no FE re-run.

The loop is the representative ETS-VI plant (``plants/ets6.yaml``) under the real ADCS
controller with the stand-in ACS PD closed on the body (``apcs_adcs.loop.AcsPd``), held by ZOH
at the ADCS period: the closed-loop simulation of ``apcs_adcs.simulation`` with the reflector's
modal coordinates kept. The torque pulse is applied about each body axis in turn.

Independent references checked by the claims:
- quasi-static limit: for a stiff reflector the modes follow the body's accelerations (the
  modal row of Eq. 13 without xi'' and xi'), xi_k = -(Omega_AR,k^T alpha + Omega_AT,k^T a) / w_k^2
  with alpha the angular and a the linear acceleration of the body origin, so the deviation
  falls as 1/s (slope -1 on the log-log plot); at high rigidity the simulated peak must
  approach the quasi-static peak computed from the same run's body accelerations;
- the distributed run: the default ETS-VI scenario through the real nodes and topics (sensors,
  real ACS and ADCS), recorded and analysed (``apcs-analyze --plant``), gives the nominal point.
"""

from __future__ import annotations

import copy
import math
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from apcs_common.resources import find_executable, share_directory

from .claim import Claim
from .distributed import CONFIG, launch

REFLECTOR = 'main_reflector'
TORQUE_NM = 1.0
DURATION_S = 0.4
BUDGET_DEG = 0.001               # docs/MODEL.md section 4: main reflectors' share < 0.001 deg
FAR_BELOW = 0.5                  # "far below": at most half the budget at nominal rigidity
PLANT = share_directory('apcs_dynamics') / 'config' / 'plants' / 'ets6.yaml'
SYSTEM = CONFIG / 'systems' / 'ets6.yaml'


def scaled_plant_data(data: dict, scale: float, name: str = REFLECTOR) -> dict:
    """A copy of a plant mapping whose appendage ``name`` has every stiffness times ``scale``
    (frequencies times sqrt(scale); shapes, P, H, K_V unchanged)."""
    out = copy.deepcopy(data)
    for app in out['appendages']:
        if app['name'] == name:
            app['frequencies']['value'] = [w * math.sqrt(scale)
                                           for w in app['frequencies']['value']]
            return out
    raise KeyError(f'plant has no appendage {name!r}')


def pulse_responses(data: dict, axes=(0, 1, 2), duration: float = 6.0, start: float = 0.5,
                    substeps: int = 10) -> dict[int, dict]:
    """The closed loop (real ADCS at its period T, stand-in ACS PD) under TORQUE_NM x
    DURATION_S about each body axis of ``axes`` in turn from ``start``; the plant is built and
    discretised once, integrated (exact ZOH) and sampled at T / ``substeps`` so that stiff
    reflectors' modes are resolved. Returns, per axis: time [s], K_V xi [rad] (n, 2), body
    angular acceleration [rad/s^2] (n, 3) and the quasi-static K_V xi [rad] (n, 2) from the
    angular and linear accelerations."""
    from apcs_adcs.controller import AdcsController
    from apcs_adcs.design import default_params, plant_from_data
    from apcs_adcs.loop import AcsPd, discrete_plant
    from apcs_adcs.params import load_params_file
    from apcs_dynamics.modal import coupling_coefficients

    plant = plant_from_data(data)
    params = load_params_file(default_params())
    T = params.period
    h = T / substeps
    dp = discrete_plant(plant, h, AcsPd())          # the stand-in ACS closed, held over h
    lin = plant.linear
    C_xi = lin.C[lin.outputs.groups[f'xi.{REFLECTOR}'][0]]
    C_omega = dp.C_body[3:]
    C_v = lin.C[[lin.outputs.index(f'v.{a}') for a in 'xyz']]
    app = next(a for a in plant.params.appendages if a.name == REFLECTOR)
    omega_at, omega_ar = coupling_coefficients(app.momenta, app.dcm_BA, app.origin_B)  # Eq. 16
    ticks = int(round(duration / T))
    on = (int(round(start / h)), int(round((start + DURATION_S) / h)))
    samples = ticks * substeps + 1
    results = {}
    for axis in axes:
        controller = AdcsController(params)
        kick = dp.G_dist[:, axis] * TORQUE_NM
        x = np.zeros(dp.Phi.shape[0])
        xi = np.zeros((samples, C_xi.shape[0]))
        omega = np.zeros((samples, 3))
        v = np.zeros((samples, 3))
        n = 0
        for _ in range(ticks):
            y = dp.C_meas @ x
            drive_torque = dp.G_drive @ controller.step(y[:2], y[2:], np.zeros(2))
            for _ in range(substeps):
                xi[n], omega[n], v[n] = C_xi @ x, C_omega @ x, C_v @ x
                x = dp.Phi @ x + drive_torque
                if on[0] <= n < on[1]:
                    x = x + kick
                n += 1
        xi[n], omega[n], v[n] = C_xi @ x, C_omega @ x, C_v @ x
        alpha = np.gradient(omega, h, axis=0)
        accel = np.gradient(v, h, axis=0)
        quasi_xi = -(alpha @ omega_ar + accel @ omega_at) / app.omega ** 2
        results[axis] = {'time': np.arange(samples) * h,
                         'deviation': xi @ app.beam_sensitivity.T, 'alpha': alpha,
                         'quasi_static': quasi_xi @ app.beam_sensitivity.T}
    return results


def peak_deg(vectors: np.ndarray) -> float:
    return float(np.degrees(np.linalg.norm(vectors, axis=1).max()))


def sweep(scales, axes=(0, 1, 2), plant: Path = PLANT) -> dict:
    from apcs_adcs.design import load_plant_data
    data = load_plant_data(plant)
    peaks = np.zeros((len(scales), len(axes)))
    quasi = np.zeros_like(peaks)
    for i, s in enumerate(scales):
        responses = pulse_responses(scaled_plant_data(data, s), axes)
        for j, axis in enumerate(axes):
            r = responses[axis]
            peaks[i, j] = peak_deg(r['deviation'])
            quasi[i, j] = peak_deg(r['quasi_static'])
    nominal = next(a for a in data['appendages'] if a['name'] == REFLECTOR)
    return {'scales': list(map(float, scales)), 'axes': ['xyz'[a] for a in axes],
            'peak_deg': peaks.tolist(), 'quasi_static_deg': quasi.tolist(),
            'nominal_frequencies_rad_s': nominal['frequencies']['value']}


def distributed_share(duration: float = 14.0, domain_id: int | None = None) -> float:
    """The main reflector's share of the pointing error [deg] in the default ETS-VI scenario
    run through the real nodes (apcs-launch, recorded; stopped with every node on a timeout),
    from ``apcs-analyze --plant``. Without ``domain_id`` apcs-launch picks its own
    ROS_DOMAIN_ID."""
    import json
    with tempfile.TemporaryDirectory(prefix='apcs-fig11-') as tmp:
        bag = Path(tmp) / 'bag'
        launch(SYSTEM, duration, bag, domain_id, timeout=600.0)
        analysis = Path(tmp) / 'analysis'
        run = subprocess.run([find_executable('apcs-analyze', 'apcs_bags'), str(bag), '--out', str(analysis),
                              '--plant', str(PLANT)], capture_output=True, text=True,
                             timeout=600, stdin=subprocess.DEVNULL)
        if run.returncode != 0:
            raise RuntimeError(f'apcs-analyze failed ({run.returncode}): '
                               f'{(run.stdout + run.stderr)[-2000:]}')
        figures = json.loads((analysis / 'analysis.json').read_text())
    return float(figures['reflectors'][REFLECTOR]['peak_deviation_deg'])


def plot(result: dict, path: Path, distributed: float | None) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    s = np.asarray(result['scales'])
    peaks = np.asarray(result['peak_deg'])
    quasi = np.asarray(result['quasi_static_deg'])
    figure, ax = plt.subplots(figsize=(7, 4.5))
    for j, name in enumerate(result['axes']):
        line, = ax.loglog(s, peaks[:, j], 'o-', label=f'1 N m x 0.4 s about body {name}')
        ax.loglog(s, quasi[:, j], ':', color=line.get_color(), lw=1)
    if distributed is not None:
        ax.loglog([1.0], [distributed], 'k*', ms=12,
                  label='distributed run (real nodes), about x')
    ax.axhline(BUDGET_DEG, color='r', ls='--', lw=1, label='budget 0.001 deg')
    ax.axvline(1.0, color='gray', lw=0.8)
    ax.set_xlabel('reflector rigidity / nominal (first mode '
                  f'{result["nominal_frequencies_rad_s"][0] / (2 * math.pi):.1f} Hz at 1)')
    ax.set_ylabel('pointing deviation by the main reflector [deg]')
    ax.set_title('Fig. 11: main reflector (3.5 m) vibration and pointing (dotted: quasi-static)')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def run(out: Path, quick: bool = False, domain_id: int | None = None) -> list[Claim]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scales = np.logspace(-2, 2, 5 if quick else 17)
    if not np.any(np.isclose(scales, 1.0)):
        scales = np.sort(np.append(scales, 1.0))
    result = sweep(scales)
    distributed = distributed_share(14.0, domain_id)
    plot(result, out / 'fig11.png', distributed)
    s = np.asarray(result['scales'])
    peaks = np.asarray(result['peak_deg'])
    quasi = np.asarray(result['quasi_static_deg'])
    nominal = int(np.argmin(np.abs(np.log(s))))
    worst_nominal = float(peaks[nominal].max())
    # slope of log(peak) against log(s) over the stiff decade(s): -1 for a quasi-static response
    stiff = s >= 10.0
    slopes = [float(np.polyfit(np.log10(s[stiff]), np.log10(peaks[stiff, j]), 1)[0])
              for j in range(peaks.shape[1])]
    stiffest = -1
    quasi_ratio = (peaks[stiffest] / quasi[stiffest]).tolist()
    offline_x = float(peaks[nominal, 0])
    values = {**result, 'nominal_peak_deg': peaks[nominal].tolist(),
              'stiff_slopes': slopes, 'quasi_static_ratio_at_stiffest': quasi_ratio,
              'distributed_share_deg': distributed, 'offline_share_x_deg': offline_x}
    claims = [
        Claim(id='fig11.nominal', figure='Fig. 11',
              paper='pointing deviation due to the 3.5 m main reflector vibration is far less '
                    'than 0.001 deg under a disturbance torque of 1 N m for 0.4 s',
              ours=(f'{worst_nominal:.2e} deg at nominal rigidity (largest over torque axes '
                    + ', '.join(f'{a} {p:.1e}' for a, p in zip(result['axes'],
                                                               peaks[nominal]))
                    + f'); distributed run (real nodes, torque about x) {distributed:.2e} deg'),
              agrees=worst_nominal <= FAR_BELOW * BUDGET_DEG
              and distributed <= FAR_BELOW * BUDGET_DEG,
              tolerance=f'"far below": at most {FAR_BELOW:g} x 0.001 deg, offline and '
                        'distributed', values=values, plots=['fig11.png']),
        Claim(id='fig11.rigidity', figure='Fig. 11',
              paper='the deviation falls as the reflector rigidity grows (Fig. 11 curve)',
              ours=('log-log slope over the stiff end ' + ', '.join(f'{v:.2f}' for v in slopes)
                    + '; simulated / quasi-static peak at the stiffest point '
                    + ', '.join(f'{v:.2f}' for v in quasi_ratio)),
              agrees=all(abs(v + 1.0) < 0.1 for v in slopes)
              and all(0.5 <= v <= 2.05 for v in quasi_ratio),
              tolerance='slope -1 +- 0.1 (quasi-static: xi = -(Omega_AR^T alpha + Omega_AT^T a) '
                        '/ w^2 falls as 1/s) and, at the stiffest point, a peak between 0.5 and 2.05 times the '
                        'quasi-static peak (2: the overshoot of a suddenly applied load on an '
                        'undamped mode; the modes peak at different times)',
              values={'stiff_slopes': slopes, 'quasi_static_ratio': quasi_ratio},
              plots=['fig11.png']),
        Claim(id='fig11.distributed', figure='Fig. 11',
              paper='(the same deviation, through the distributed system)',
              ours=f'distributed {distributed:.3e} deg, offline linear {offline_x:.3e} deg '
                   f'(ratio {distributed / offline_x:.3f}), torque about x',
              agrees=abs(distributed / offline_x - 1.0) < 0.2,
              tolerance='within 20 %: the distributed run has the real ACS instead of the '
                        'stand-in PD, sensor noise and the 0.05 deg step before the pulse',
              values={'distributed_deg': distributed, 'offline_deg': offline_x},
              plots=['fig11.png']),
    ]
    return claims
