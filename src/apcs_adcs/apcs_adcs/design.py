"""The ADCS design on a plant: gains, margins at the boom resonance, Table 3, closed-loop figures.

Recompute and print everything (``src/apcs_adcs/README.md`` quotes its output)::

    .venv/bin/apcs-adcs-design                       # ets6.yaml and config/adcs.yaml
    .venv/bin/apcs-adcs-design --json out.json --plot out/adcs

Gains (per drive axis, :func:`design_params`): with I the subreflector inertia about the drive
axis and k the bearing stiffness, the rigid loop I s^2 theta = u - k theta with
u = -(kp + ki/s) e - kd s theta has the characteristic polynomial
I s^3 + kd s^2 + (kp + k) s + ki; its roots are placed at a pair (omega_n, zeta) and a real
pole p:

    kd = I (2 zeta omega_n + p),   kp = I (omega_n^2 + 2 zeta omega_n p) - k,   ki = I omega_n^2 p

and the set-point weight b = ki / (kp p) puts the zero of the command path, ki / (b kp), on p,
so that a command step sees the (omega_n, zeta) pair alone. The roll-off (omega_f, zeta_f)
then places the loop's phase crossover on the boom resonance of apm_az, where its gain margin
is the margin at the boom resonance (gain-stabilised mode, paper Fig. 12).

Table 3 (:data:`TABLE3`): the paper's critical boom parameters are applied to the parsed plant
mapping in memory (:func:`boom_variant`), never to the file. The plots are in ``plots.py``, the
command line in ``design_cli.py``.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from apcs_common.resources import locate

from .errors import DesignError
from .loop import (RESONANCE_HALF_WIDTH, AcsPd, LoopTransfer, Margins, boom_pole,
                   discrete_plant, margins)
from .params import AXES, BEAM_AXES, AdcsParams, load_params_file
from .simulation import simulate, step_metrics

# the defaults, found wherever the packages are installed (apcs_common.resources)
DEFAULT_PLANT = 'package://apcs_dynamics/config/plants/ets6.yaml'
DEFAULT_PARAMS = 'package://apcs_adcs/config/adcs.yaml'


def default_plant() -> Path:
    """The representative ETS-VI plant file (apcs_dynamics' share)."""
    return locate(DEFAULT_PLANT)


def default_params() -> Path:
    """The adcs node's parameter file (this package's share)."""
    return locate(DEFAULT_PARAMS)

STEP_DEG = 0.05               # command step of the requirement [deg]
SETTLING_TOLERANCE = 0.05     # settled: within 5 % of the step
SETTLING_TARGET = 4.0         # [s] stated requirement on the 5 % settling time
DISTURBANCE_NM = 1.0          # body torque pulse of the requirement [N m] ...
DISTURBANCE_S = 0.4           # ... lasting [s]
POINTING_LIMIT_DEG = 0.015    # beam error bound after the disturbance [deg] (docs/MODEL.md 4)
GAIN_MARGIN_TARGET = 6.0      # [dB] at the boom resonance, nominal parameters


class DesignTargets(NamedTuple):
    """The design choices behind the default gains (README "Design")."""

    omega_n: float = 1.0              # closed-loop pair [rad/s]
    zeta: float = 0.7                 # its damping ratio
    integral_pole: float = 0.3        # real closed-loop pole p [rad/s]
    rolloff_frequency: float = 7.0    # [rad/s]
    rolloff_damping: float = 0.6
    rate_filter_frequency: float = 60.0   # [rad/s]
    torque_limit: float = 0.05        # [N m]
    max_hold: float = 1.0             # [s]


def load_plant_data(path: str | Path) -> dict:
    """The parsed plant mapping of a plant file (to vary in memory)."""
    from apcs_dynamics.quantities import load_yaml
    return load_yaml(path)


def plant_from_data(data: Mapping, path: str | Path = '<memory>'):
    """A validated apcs_dynamics Plant from a plant mapping."""
    from apcs_dynamics.params import parse_plant
    from apcs_dynamics.plant import Plant
    return Plant(parse_plant(dict(data), path))


def design_params(plant, targets: DesignTargets = DesignTargets(),
                  period: float = 0.01) -> AdcsParams:
    """Gains by pole placement on the rigid drive (module docstring), K_B from the plant."""
    sub = plant.params.subreflector
    if sub is None or tuple(plant.assembly.drive_axes) != AXES:
        raise DesignError(f'{plant.params.path}: expected drive axes {list(AXES)}')
    inertia = np.diag(plant.assembly.boom.I_AS)
    stiffness = sub.bearing_stiffness
    wn, zeta, p = targets.omega_n, targets.zeta, targets.integral_pole
    kd = inertia * (2 * zeta * wn + p)
    kp = inertia * (wn ** 2 + 2 * zeta * wn * p) - stiffness
    ki = inertia * wn ** 2 * p
    b = np.clip(ki / (kp * p), 0.0, 1.0)
    pair = (lambda value: (float(value), float(value)))
    return AdcsParams(period=period, drive_ratio=tuple(float(v) for v in sub.drive_ratio.ravel()),
                      kp=tuple(kp), ki=tuple(ki), kd=tuple(kd), setpoint_weight=tuple(b),
                      rate_filter_frequency=pair(targets.rate_filter_frequency),
                      rolloff_frequency=pair(targets.rolloff_frequency),
                      rolloff_damping=pair(targets.rolloff_damping),
                      torque_limit=pair(targets.torque_limit), max_hold=targets.max_hold)


# -- Table 3 ------------------------------------------------------------------------------------

class BoomCase(NamedTuple):
    """Critical boom parameters (paper Table 3)."""

    name: str
    zeta: float          # zeta_ASB [1]
    slope: float         # Phi'_AS [rad kg^-0.5 m^-1], about the drive axis
    displacement: float  # Phi_AS [kg^-0.5 = m per unit modal coordinate], along the
    #                      drive axis' displacement direction


TABLE3 = (
    BoomCase('nominal', 0.01, -0.157, 0.060),
    BoomCase('worst case', 0.007, -0.204, 0.078),
    BoomCase('test data', 0.013, 0.160, 0.060),
    # the OCR'd table may have lost a minus sign: the same with Phi'_AS of nominal sign
    BoomCase('test data, Phi\'_AS -0.160', 0.013, -0.160, 0.060),
)
PAPER_CHANGE_DB = {'worst case': 3.6, 'test data': -1.1}
# the worst case one parameter at a time (which parameter the change comes from)
TABLE3_ONE_AT_A_TIME = (
    TABLE3[0],
    BoomCase('worst zeta_ASB only', 0.007, -0.157, 0.060),
    BoomCase('worst Phi\'_AS only', 0.01, -0.204, 0.060),
    BoomCase('worst Phi_AS only', 0.01, -0.157, 0.078),
)


def axis_modes(sub: Mapping) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """(boom mode, drive axis, displacement direction) per drive axis of a subreflector
    mapping: the mode whose tip rotation about the axis is largest."""
    rotation = np.array(sub['boom']['tip_rotation']['value'], dtype=float)
    out = []
    for axis in sub['axes']:
        a = np.array(axis['axis']['value'], dtype=float)
        d = np.array(axis['displacement_direction']['value'], dtype=float)
        out.append((int(np.argmax(np.abs(a @ rotation))), a, d))
    return out


def boom_variant(data: Mapping, case: BoomCase) -> dict:
    """A deep copy of a plant mapping with the boom's critical parameters of ``case``: every
    boom mode gets damping ``zeta``; the mode of each drive axis gets its tip rotation about
    the axis set to ``slope`` and its tip translation along the axis' displacement direction
    set to ``displacement`` (the other components, P, H and frequencies unchanged: the paper
    varies these three parameters alone)."""
    out = copy.deepcopy(dict(data))
    sub = out['subreflector']
    boom = sub['boom']
    rotation = np.array(boom['tip_rotation']['value'], dtype=float)
    translation = np.array(boom['tip_translation']['value'], dtype=float)
    for mode, a, d in axis_modes(sub):
        rotation[:, mode] += (case.slope - a @ rotation[:, mode]) * a
        translation[:, mode] += (case.displacement - d @ translation[:, mode]) * d
    boom['tip_rotation']['value'] = rotation.tolist()
    boom['tip_translation']['value'] = translation.tolist()
    count = len(boom['damping']['value'])
    boom['damping']['value'] = [case.zeta] * count
    return out


def boom_decoupled(data: Mapping, mode: int) -> dict:
    """A deep copy of a plant mapping in which boom mode ``mode`` does not couple to anything
    (its P, H, tip translation and rotation zero): the loop without that resonance."""
    out = copy.deepcopy(dict(data))
    boom = out['subreflector']['boom']
    for key in ('P', 'H', 'tip_translation', 'tip_rotation'):
        value = np.array(boom[key]['value'], dtype=float)
        value[:, mode] = 0.0
        boom[key]['value'] = value.tolist()
    return out


class ResonanceGain(NamedTuple):
    """The loop of one drive axis at its boom resonance for one Table 3 case."""

    case: str
    axis: str
    frequency: float        # where |L| peaks in the resonance band [rad/s]
    peak_db: float          # 20 log10 max |L| over the band
    change_db: float        # peak_db minus the nominal case's
    margin_db: float        # -peak_db: margin at the boom resonance [dB]
    resonance_db: float     # 20 log10 max |L - L_without_mode| over the band (the resonance)
    resonance_change_db: float   # resonance_db minus the nominal case's
    jump_db: float          # 20 log10 max |L / L_without_mode|: the peak above the background
    jump_change_db: float   # jump_db minus the nominal case's


def table3(data: Mapping, params: AdcsParams, acs: AcsPd | None = None,
           cases: Sequence[BoomCase] = TABLE3) -> list[ResonanceGain]:
    """The loop gain at the boom resonance of each drive axis for each case, all over the
    first case's resonance band w_b (1 +- 3 zeta_b) (as ``loop.margins``), so that only the
    loop changes; changes are relative to the first case."""
    rows: list[ResonanceGain] = []
    first = plant_from_data(boom_variant(data, cases[0]))
    for axis in range(len(AXES)):
        reference = None
        mode, w_b, zeta_b = boom_pole(first, axis)
        w = np.linspace(w_b * (1 - RESONANCE_HALF_WIDTH * zeta_b),
                        w_b * (1 + RESONANCE_HALF_WIDTH * zeta_b), 801)
        for case in cases:
            varied = boom_variant(data, case)
            plant = plant_from_data(varied)
            L = LoopTransfer(discrete_plant(plant, params.period, acs), params, axis)(w)
            L0 = LoopTransfer(discrete_plant(plant_from_data(boom_decoupled(varied, mode)),
                                             params.period, acs), params, axis)(w)
            k = int(np.argmax(np.abs(L)))
            peak = 20 * math.log10(abs(L[k]))
            resonance = 20 * math.log10(float(np.max(np.abs(L - L0))))
            jump = 20 * math.log10(float(np.max(np.abs(L / L0))))
            if reference is None:
                reference = (peak, resonance, jump)
            rows.append(ResonanceGain(case.name, AXES[axis], float(w[k]), peak,
                                      peak - reference[0], -peak, resonance,
                                      resonance - reference[1], jump, jump - reference[2]))
    return rows


# -- closed-loop figures ------------------------------------------------------------------------

class Performance(NamedTuple):
    """Closed-loop figures (time responses of the real controller on the linear plant)."""

    acs: str
    step: dict            # beam axis -> StepMetrics of a STEP_DEG command step on that axis
    step_peak_torque: dict   # beam axis -> largest |torque| [N m]
    disturbance: dict     # body axis -> largest |beam error| [deg] after the torque pulse
    disturbance_without_adcs: dict   # the same with the ADCS torque off [deg]
    disturbance_duration: float      # simulated time [s]


def performance(plant, params: AdcsParams, acs: AcsPd | None = AcsPd(),
                duration: float = 120.0, step_duration: float = 20.0) -> Performance:
    """The STEP_DEG command step on each beam axis and the DISTURBANCE_NM x DISTURBANCE_S
    body torque about each body axis."""
    dp = discrete_plant(plant, params.period, acs)
    step = math.radians(STEP_DEG)
    steps, torques = {}, {}
    for k, name in enumerate(BEAM_AXES):
        command = np.zeros(2)
        command[k] = step
        r = simulate(plant, params, step_duration, command=command, acs=acs, dp=dp)
        steps[name] = step_metrics(r.time, r.beam[:, k], step, SETTLING_TOLERANCE)
        torques[name] = float(np.max(np.abs(r.torque)))
    with_adcs, without = {}, {}
    for k, name in enumerate('xyz'):
        torque = np.zeros(3)
        torque[k] = DISTURBANCE_NM
        for store, gain in ((with_adcs, (1.0, 1.0)), (without, (0.0, 0.0))):
            r = simulate(plant, params, duration, disturbance=torque,
                         disturbance_duration=DISTURBANCE_S, acs=acs, gain=gain, dp=dp)
            store[name] = math.degrees(float(np.max(np.abs(r.error))))
    return Performance('PD' if acs else 'free body', steps, torques, with_adcs, without,
                       duration)


def sensitivity_at_modes(plant, params: AdcsParams, highest: float = 10.0,
                         acs: AcsPd | None = None) -> list[dict[str, float]]:
    """|L| and |S| = 1 / |1 + L| of each drive axis at the damped frequencies of the plant's
    poles (drive free, body free) in (0, ``highest``] rad/s: |S| < 1 where the ADCS takes a
    structural mode's beam motion out, > 1 where it amplifies it (above the crossover)."""
    from apcs_dynamics.analysis import poles
    dp = discrete_plant(plant, params.period, acs)
    loops = [LoopTransfer(dp, params, axis) for axis in range(len(AXES))]
    rows = []
    for w in sorted({round(float(p.imag), 9) for p in poles(plant.linear) if p.imag > 1e-6}):
        if w <= highest:
            row = {'frequency_rad_s': float(w)}
            for axis, L in zip(AXES, loops):
                value = L.at(float(w))
                row[f'{axis}_L'] = abs(value)
                row[f'{axis}_S'] = 1.0 / abs(1.0 + value)
            rows.append(row)
    return rows


# -- the report ---------------------------------------------------------------------------------

def report(plant_path: str | Path | None = None, params: AdcsParams | None = None,
           with_table3: bool = True, with_performance: bool = True) -> dict[str, Any]:
    """Everything the README quotes, as plain data."""
    plant_path = default_plant() if plant_path is None else locate(plant_path)
    data = load_plant_data(plant_path)
    plant = plant_from_data(data, plant_path)
    params = load_params_file(default_params()) if params is None else params
    out: dict[str, Any] = {'plant': str(plant_path), 'params': params.to_mapping(),
                           'margins': {}}
    for label, acs in (('free body', None), ('ACS PD', AcsPd())):
        out['margins'][label] = [_margins_dict(margins(plant, params, axis, acs))
                                 for axis in range(len(AXES))]
    out['sensitivity'] = sensitivity_at_modes(plant, params)
    if with_table3:
        out['table3'] = [row._asdict() for row in table3(data, params)]
        out['table3_one_at_a_time'] = [row._asdict() for row in
                                       table3(data, params, cases=TABLE3_ONE_AT_A_TIME)]
    if with_performance:
        out['performance'] = {}
        for label, acs in (('ACS PD', AcsPd()), ('free body', None)):
            perf = performance(plant, params, acs, duration=120.0 if acs else 60.0)
            item = perf._asdict()
            item['step'] = {k: v._asdict() for k, v in perf.step.items()}
            out['performance'][label] = item
    return out


def _margins_dict(m: Margins) -> dict[str, Any]:
    lower = m.lower_gain_margin
    return {
        'axis': m.axis,
        'crossover_rad_s': m.crossover.frequency, 'phase_margin_deg': m.crossover.margin,
        'gain_margin_db': m.gain_margin.margin, 'gain_margin_rad_s': m.gain_margin.frequency,
        'lower_gain_margin_db': None if lower is None else lower.margin,
        'lower_gain_margin_rad_s': None if lower is None else lower.frequency,
        'boom_mode': m.boom.mode, 'boom_rad_s': m.boom.frequency, 'boom_zeta': m.boom.zeta,
        'boom_margin_db': m.boom.margin, 'boom_peak_rad_s': m.boom.peak_frequency,
        'boom_phase_deg': m.boom.phase,
    }


def markdown(rep: Mapping[str, Any]) -> str:
    """The report as Markdown tables."""
    lines = [f'plant: `{rep["plant"]}`', '']
    lines += ['| loop | axis | crossover rad/s (Hz) | phase margin deg | gain margin dB at rad/s '
              '| lower gain margin dB at rad/s | boom mode rad/s (zeta) | margin at boom '
              'resonance dB (peak rad/s, phase deg) |',
              '| --- | --- | --- | --- | --- | --- | --- | --- |']
    for label, rows in rep['margins'].items():
        for m in rows:
            lower = ('-' if m['lower_gain_margin_db'] is None else
                     f'{m["lower_gain_margin_db"]:.1f} at {m["lower_gain_margin_rad_s"]:.3f}')
            lines.append(
                f'| {label} | {m["axis"]} | {m["crossover_rad_s"]:.3f} '
                f'({m["crossover_rad_s"] / (2 * math.pi):.3f}) | {m["phase_margin_deg"]:.1f} | '
                f'{m["gain_margin_db"]:.2f} at {m["gain_margin_rad_s"]:.3f} | {lower} | '
                f'{m["boom_rad_s"]:.3f} ({m["boom_zeta"]:.4f}) | {m["boom_margin_db"]:.2f} '
                f'({m["boom_peak_rad_s"]:.3f}, {m["boom_phase_deg"]:.1f}) |')
    if 'sensitivity' in rep:
        lines += ['', '| plant mode rad/s (Hz) | apm_az abs(L) | apm_az abs(S) | apm_el abs(L) '
                  '| apm_el abs(S) |', '| --- | --- | --- | --- | --- |']
        for r in rep['sensitivity']:
            w = r['frequency_rad_s']
            lines.append(f'| {w:.3f} ({w / (2 * math.pi):.3f}) | {r["apm_az_L"]:.3g} | '
                         f'{r["apm_az_S"]:.2f} | {r["apm_el_L"]:.3g} | {r["apm_el_S"]:.2f} |')
    for key in ('table3', 'table3_one_at_a_time'):
        if key not in rep:
            continue
        lines += ['', '| Table 3 case | axis | peak rad/s | max abs(L) dB | change dB | margin dB '
                  '| resonance dB | resonance change dB | jump dB | jump change dB '
                  '| paper change dB |', '| --- ' * 11 + '|']
        for r in rep[key]:
            paper = PAPER_CHANGE_DB.get(r['case'])
            lines.append(
                f'| {r["case"]} | {r["axis"]} | {r["frequency"]:.3f} | {r["peak_db"]:.2f} | '
                f'{r["change_db"]:+.2f} | {r["margin_db"]:.2f} | {r["resonance_db"]:.2f} | '
                f'{r["resonance_change_db"]:+.2f} | {r["jump_db"]:.2f} | '
                f'{r["jump_change_db"]:+.2f} | {"" if paper is None else f"{paper:+.1f}"} |')
    if 'performance' in rep:
        lines += ['', f'| body | {STEP_DEG} deg step on beam | overshoot % | settling to '
                  f'{SETTLING_TOLERANCE:.0%} s | peak torque N m | {DISTURBANCE_NM} N m x '
                  f'{DISTURBANCE_S} s about body | max beam error deg | without ADCS deg |',
                  '| --- | --- | --- | --- | --- | --- | --- | --- |']
        for label, perf in rep['performance'].items():
            for beam, body in zip(('x', 'y', ''), 'xyz'):
                s = perf['step'].get(beam)
                step_cells = ('| | |' if s is None else
                              f'{s["overshoot"] * 100:.1f} | {s["settling_time"]:.2f} | '
                              f'{perf["step_peak_torque"][beam]:.2e} |')
                lines.append(f'| {label} | {beam} | {step_cells} {body} | '
                             f'{perf["disturbance"][body]:.5f} | '
                             f'{perf["disturbance_without_adcs"][body]:.5f} |')
    return '\n'.join(lines)


__all__ = ['BoomCase', 'DesignTargets', 'Performance', 'ResonanceGain', 'TABLE3',
           'boom_decoupled', 'boom_variant', 'design_params', 'markdown',
           'performance', 'report', 'sensitivity_at_modes', 'table3']

