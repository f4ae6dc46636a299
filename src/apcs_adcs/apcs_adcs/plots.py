"""Plots of the ADCS design (matplotlib is imported inside each function, never at import).

Written by ``apcs-adcs-design --plot DIR``: ``loop.png`` (Bode plot of both loops),
``table3.png`` (the loop around each boom resonance for the Table 3 cases, the analogue of the
paper's Fig. 12) and ``responses.png`` (command step and body torque pulse).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .design import (DISTURBANCE_NM, DISTURBANCE_S, GAIN_MARGIN_TARGET, POINTING_LIMIT_DEG,
                     SETTLING_TOLERANCE, STEP_DEG, TABLE3, BoomCase, boom_decoupled,
                     boom_variant, plant_from_data)
from .loop import (RESONANCE_HALF_WIDTH, AcsPd, LoopTransfer, boom_pole, discrete_plant,
                   frequency_grid)
from .params import AXES, AdcsParams
from .simulation import simulate


def plot_loops(plant, params: AdcsParams, path: str | Path, acs: AcsPd | None = None) -> None:
    """Bode plot of L for both drive axes, the boom bands shaded, to a PNG file."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    dp = discrete_plant(plant, params.period, acs)
    w = frequency_grid(params.period, 4000)
    figure, (mag, phase) = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5))
    for axis, name in enumerate(AXES):
        L = LoopTransfer(dp, params, axis)(w)
        mag.semilogx(w, 20 * np.log10(np.abs(L)), label=name)
        phase.semilogx(w, np.degrees(np.unwrap(np.angle(L))))
        _, w_b, zeta_b = boom_pole(plant, axis)
        for ax in (mag, phase):
            ax.axvspan(w_b * (1 - 3 * zeta_b), w_b * (1 + 3 * zeta_b), alpha=0.2)
    mag.axhline(0.0, color='k', lw=0.8)
    mag.axhline(-GAIN_MARGIN_TARGET, color='r', lw=0.8, ls='--')
    phase.axhline(-180.0, color='k', lw=0.8)
    mag.set_ylabel('|L| [dB]')
    phase.set_ylabel('arg L [deg]')
    phase.set_xlabel('frequency [rad/s]')
    mag.legend()
    mag.grid(True, which='both', alpha=0.3)
    phase.grid(True, which='both', alpha=0.3)
    mag.set_title('ADCS loop broken at the APM torque (ZOH 0.01 s), body free')
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def plot_table3(data: Mapping, params: AdcsParams, path: str | Path,
                cases: Sequence[BoomCase] = TABLE3[:3]) -> None:
    """|L| and the resonance |L - L_without_mode| around each axis' boom resonance for the
    Table 3 cases (the analogue of the paper's Fig. 12), to a PNG file."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, panels = plt.subplots(2, len(AXES), sharex='col', figsize=(10, 6.5))
    nominal = plant_from_data(boom_variant(data, cases[0]))
    for axis, name in enumerate(AXES):
        mode, w_b, zeta_b = boom_pole(nominal, axis)
        w = np.linspace(0.93 * w_b, 1.07 * w_b, 1201)
        for case in cases:
            varied = boom_variant(data, case)
            L = LoopTransfer(discrete_plant(plant_from_data(varied), params.period), params,
                             axis)(w)
            L0 = LoopTransfer(discrete_plant(plant_from_data(boom_decoupled(varied, mode)),
                                             params.period), params, axis)(w)
            panels[0, axis].plot(w, 20 * np.log10(np.abs(L)), label=case.name)
            panels[1, axis].plot(w, 20 * np.log10(np.abs(L - L0)), label=case.name)
        half = RESONANCE_HALF_WIDTH * zeta_b
        band = (w_b * (1 - half), w_b * (1 + half))
        for row in panels[:, axis]:
            row.axvspan(*band, alpha=0.15)
            row.grid(True, alpha=0.3)
        panels[0, axis].axhline(-GAIN_MARGIN_TARGET, color='r', ls='--', lw=0.8)
        panels[0, axis].set_title(f'{name}: boom mode {mode} at {w_b:.3f} rad/s')
        panels[1, axis].set_xlabel('frequency [rad/s]')
    panels[0, 0].set_ylabel('|L| [dB]')
    panels[1, 0].set_ylabel('|L - L without the mode| [dB]')
    panels[0, 0].legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def plot_responses(plant, params: AdcsParams, path: str | Path,
                   acs: AcsPd | None = AcsPd()) -> None:
    """The command step and the body torque pulse responses, to a PNG file."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    step = math.radians(STEP_DEG)
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5))
    r = simulate(plant, params, 10.0, command=(0.0, step), acs=acs)
    top.plot(r.time, np.degrees(r.beam[:, 1]), label='beam y (apm_az)')
    top.axhspan(STEP_DEG * (1 - SETTLING_TOLERANCE), STEP_DEG * (1 + SETTLING_TOLERANCE),
                alpha=0.2)
    top.set_ylabel('beam [deg]')
    top.set_title(f'{STEP_DEG} deg step of adcs/command')
    for k, name in enumerate('xyz'):
        torque = np.zeros(3)
        torque[k] = DISTURBANCE_NM
        r = simulate(plant, params, 60.0, disturbance=torque, acs=acs)
        bottom.plot(r.time, np.degrees(np.max(np.abs(r.error), axis=1)),
                    label=f'torque about {name}')
    bottom.axhline(POINTING_LIMIT_DEG, color='r', ls='--', lw=0.8)
    bottom.set_ylabel('max |beam error| [deg]')
    bottom.set_xlabel('time [s]')
    bottom.set_title(f'{DISTURBANCE_NM} N m x {DISTURBANCE_S} s body torque '
                     f'({"ACS PD" if acs else "free body"})')
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
