"""Fig. 7: apparatus 1's transfer function theta_E / T_E, analytic against measured.

Analytic: Eq. 20 (docs/MODEL.md section 3, the s^2 of the rigid double integrator mended) with the
Table 1 numbers, zeros +-j w_e = 4.540 rad/s, poles 0, 0 and +-j w_e / sqrt(1 - Omega_e^2/I_e)
= 7.047 rad/s.

Measured: the distributed system (``systems/apparatus1_chirp.yaml``: the dynamics node on
``plants/apparatus1.yaml`` and the scenario node's torque chirp, lock-step, recorded) plays the
laboratory: the table angle theta_E is read from ``truth/attitude`` (the paper's laser
measurement), the torque from ``disturbance/torque`` (the dc motor's rotor reaction), and the
transfer function is estimated from the bag (``apcs_bags.frequency``: Welch H1 with coherence,
the resonance and anti-resonance located by ``extrema``). ``quick`` uses a shorter chirp
(``scenarios/apparatus1_chirp_quick.yaml``: 0.2-2 Hz over 140 s) and shorter Welch segments.

Claims: the anti-resonance and the resonance located from the measured FRF against 4.54 and
7.047 rad/s (within 1 %), and the measured magnitude and phase against Eq. 20 over the band the
chirp sweeps where the coherence exceeds 0.9.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .claim import Claim
from .distributed import CONFIG, launch

I_E, W_E, OMEGA_E = 0.293, 4.54, 0.414          # Table 1: kg m^2, rad/s, kg^0.5 m
SYSTEM = CONFIG / 'systems' / 'apparatus1_chirp.yaml'
QUICK_SCENARIO = CONFIG / 'scenarios' / 'apparatus1_chirp_quick.yaml'
RATE_HZ = 100.0                                 # truth/attitude and disturbance/torque
FREQUENCY_TOLERANCE = 0.01                      # relative, for the located zero and pole
COHERENCE_MIN = 0.9
MEDIAN_DB_MAX, MAX_DB_MAX = 0.5, 3.0


class Setup(NamedTuple):
    duration: float          # simulated seconds
    chirp_hz: tuple[float, float]
    segment: int             # Welch segment [samples]
    scenario: Path | None    # None: the system file's own (the full chirp)


FULL = Setup(290.0, (0.1, 2.5), 16384, None)
QUICK = Setup(145.0, (0.2, 2.0), 4096, QUICK_SCENARIO)


def analytic(frequency_hz: np.ndarray) -> np.ndarray:
    """Eq. 20: theta_E / T_E [rad/(N m)] at j 2 pi f."""
    s = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
    with np.errstate(divide='ignore', invalid='ignore'):
        return (s * s + W_E ** 2) / (I_E * s * s * ((1 - OMEGA_E ** 2 / I_E) * s * s + W_E ** 2))


def analytic_zero_pole() -> tuple[float, float]:
    """(anti-resonance, resonance) [rad/s] of Eq. 20."""
    return W_E, W_E / math.sqrt(1 - OMEGA_E ** 2 / I_E)


def table_angle(quaternions: np.ndarray) -> np.ndarray:
    """Rotation angle about z [rad], continuous: 2 atan2(q_z, q_w), unwrapped (q and -q give
    angles 2 pi apart; the table drifts by several turns under the chirp)."""
    return np.unwrap(2.0 * np.arctan2(quaternions[:, 2], quaternions[:, 3]))


def read_run(bag: Path, namespace: str = '/apcs') -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time [s], torque T_E [N m], angle theta_E [rad]) of a recorded run, matched by stamp."""
    from apcs_bags.bag import read_messages
    torque, attitude = {}, {}
    topics = [f'{namespace}/disturbance/torque', f'{namespace}/truth/attitude']
    for topic, _, msg in read_messages(bag, topics):
        t = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if topic == topics[0]:
            torque.setdefault(t, msg.vector.z)
        else:
            q = msg.quaternion
            attitude.setdefault(t, (q.x, q.y, q.z, q.w))
    stamps = sorted(set(torque) & set(attitude))
    if len(stamps) < 1000:
        raise RuntimeError(f'{bag}: only {len(stamps)} samples with both torque and attitude')
    return (np.array(stamps) * 1e-9, np.array([torque[t] for t in stamps]),
            table_angle(np.array([attitude[t] for t in stamps])))


def compare(torque: np.ndarray, angle: np.ndarray, setup: Setup) -> dict:
    """The estimated FRF against Eq. 20: located extrema, errors over the coherent band."""
    from apcs_bags.frequency import estimate, extrema
    response = estimate(torque, angle, RATE_HZ, segment=setup.segment)
    peaks, dips = extrema(response, (0.3, 2.0))
    f = response.frequency
    f0, f1 = setup.chirp_hz
    inner = (f0 + 0.1 * (f1 - f0), f1 - 0.1 * (f1 - f0))
    band = (response.coherence > COHERENCE_MIN) & (f >= inner[0]) & (f <= inner[1])
    reference = analytic(f[band])
    measured = response.response[band]
    error_db = 20 * np.log10(np.abs(measured) / np.abs(reference))
    error_deg = np.degrees(np.angle(measured / reference))
    worst = int(np.argmax(np.abs(error_db)))
    return {
        'measured_frf': [[float(fk), float(g.real), float(g.imag), float(c)] for fk, g, c in
                         zip(f[band], measured, response.coherence[band])],
        'frequency_hz': f, 'response': response.response, 'coherence': response.coherence,
        'resonances_rad_s': [2 * math.pi * p for p in peaks],
        'antiresonances_rad_s': [2 * math.pi * d for d in dips],
        'band_hz': [float(f[band].min()), float(f[band].max())] if band.any() else [],
        'band_points': int(band.sum()),
        'median_abs_db': float(np.median(np.abs(error_db))),
        'max_abs_db': float(np.abs(error_db[worst])),
        'max_abs_db_at_hz': float(f[band][worst]),
        'median_abs_phase_deg': float(np.median(np.abs(error_deg))),
        'segment': setup.segment, 'segment_s': setup.segment / RATE_HZ,
        'resolution_hz': RATE_HZ / setup.segment,
    }


def plot(result: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    f = result['frequency_hz']
    lo, hi = result['band_hz']
    shown = (f >= lo) & (f <= hi)
    line = np.linspace(lo, hi, 2000)
    w_line, w = 2 * np.pi * line, 2 * np.pi * f[shown]
    model, measured = analytic(line), result['response'][shown]
    figure, (mag, phase) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    mag.semilogx(w_line, 20 * np.log10(np.abs(model)), 'k-', lw=1.2, label='analysis (Eq. 20)')
    mag.semilogx(w, 20 * np.log10(np.abs(measured)), 'o', ms=3, mfc='none',
                 label='distributed run (chirp, Welch H1)')
    phase.semilogx(w_line, _phase_deg(model), 'k-', lw=1.2)
    phase.semilogx(w, _phase_deg(measured), 'o', ms=3, mfc='none')
    zero, pole = analytic_zero_pole()
    for ax in (mag, phase):
        for x in (zero, pole):
            ax.axvline(x, color='gray', ls=':', lw=0.8)
        ax.grid(True, which='both', alpha=0.3)
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    phase.set_xticks([w for w in (2, 3, 4, 5, 6, 7, 8, 10, 12, 15)
                      if w_line[0] <= w <= w_line[-1]])
    mag.set_ylabel('|theta_E / T_E| [dB rad/(N m)]')
    mag.set_title(f'Fig. 7: apparatus 1 transfer function (zero {zero:.2f}, pole '
                  f'{pole:.3f} rad/s)')
    mag.legend(fontsize=8)
    phase.set_ylabel('phase [deg]')
    phase.set_yticks([-270, -180, -90, 0, 90])
    phase.set_xlabel('frequency [rad/s]')
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def _phase_deg(g: np.ndarray) -> np.ndarray:
    """Phase in (-270, 90] deg: Eq. 20 is -180 deg below the zero and above the pole, 0
    between, and the points near -180 stay together."""
    return np.mod(np.degrees(np.angle(g)) + 270.0, 360.0) - 270.0


def measure(quick: bool = False, domain_id: int | None = None) -> tuple[dict, Setup]:
    """One distributed chirp run, recorded, estimated and compared with Eq. 20."""
    setup = QUICK if quick else FULL
    settings = {} if setup.scenario is None else {'scenario.scenario_file': str(setup.scenario)}
    with tempfile.TemporaryDirectory(prefix='apcs-fig7-') as tmp:
        bag = Path(tmp) / 'bag'
        launch(SYSTEM, setup.duration, bag, domain_id, settings)
        _, torque, angle = read_run(bag)
    return compare(torque, angle, setup), setup


def run(out: Path, quick: bool = False, domain_id: int | None = None) -> list[Claim]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result, setup = measure(quick, domain_id)
    plot(result, out / 'fig7.png')
    zero, pole = analytic_zero_pole()
    how = (f'distributed chirp {setup.chirp_hz[0]:g}-{setup.chirp_hz[1]:g} Hz over '
           f'{setup.duration - 5:g} s, Welch H1, {setup.segment / RATE_HZ:.0f} s segments '
           f'({RATE_HZ / setup.segment:.4f} Hz)')
    values = {k: v for k, v in result.items()
              if k not in ('frequency_hz', 'response', 'coherence')}
    values.update({'analytic_zero_rad_s': zero, 'analytic_pole_rad_s': pole,
                   'quick': quick, 'duration_s': setup.duration})
    claims = []
    for key, name, reference, found in (
            ('antiresonance', 'anti-resonance (zeros)', zero, result['antiresonances_rad_s']),
            ('resonance', 'resonance (poles)', pole, result['resonances_rad_s'])):
        ok = len(found) == 1 and abs(found[0] / reference - 1) <= FREQUENCY_TOLERANCE
        ours = (f'{found[0]:.3f} rad/s ({100 * (found[0] / reference - 1):+.2f} % from Eq. 20\'s '
                f'{reference:.3f}); {how}' if len(found) == 1
                else f'{len(found)} {name} found in 0.3-2 Hz: {found}')
        claims.append(Claim(
            id=f'fig7.{key}', figure='Fig. 7, Eq. 20, Table 1',
            paper=f'the measured transfer function agrees with the analytic one: {name} at '
                  f'{reference:.3f} rad/s (Eq. 20 with Table 1)',
            ours=ours, agrees=ok,
            tolerance=f'exactly one located in 0.3-2 Hz, within {FREQUENCY_TOLERANCE:.0%} of '
                      'Eq. 20',
            reason='' if ok else 'not located within the tolerance',
            values=values, plots=['fig7.png']))
    ok = result['median_abs_db'] <= MEDIAN_DB_MAX and result['max_abs_db'] <= MAX_DB_MAX
    claims.append(Claim(
        id='fig7.magnitude', figure='Fig. 7',
        paper='the experimental graph agrees well with the analytical one, with only a slight '
              'discrepancy (the paper: measurement error of the table inertia)',
        ours=(f'|measured / Eq. 20| over {result["band_hz"][0]:.2f}-{result["band_hz"][1]:.2f} '
              f'Hz where coherence > {COHERENCE_MIN:g} ({result["band_points"]} points): median '
              f'{result["median_abs_db"]:.3f} dB, max {result["max_abs_db"]:.2f} dB at '
              f'{2 * math.pi * result["max_abs_db_at_hz"]:.2f} rad/s; phase median '
              f'{result["median_abs_phase_deg"]:.1f} deg'),
        agrees=ok,
        tolerance=f'median |error| <= {MEDIAN_DB_MAX:g} dB and max <= {MAX_DB_MAX:g} dB over the '
                  'inner 80 % of the chirp band where coherence > 0.9 (the max sits where the '
                  'window smooths the sharp resonance or anti-resonance)',
        reason='' if ok else 'the measured magnitude departs from Eq. 20 beyond the tolerance',
        values=values, plots=['fig7.png']))
    return claims
