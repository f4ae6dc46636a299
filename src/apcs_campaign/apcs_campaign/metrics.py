"""The metrics a campaign keeps per run (docs/CAMPAIGN.md has the definitions).

From the run itself (the in-process engine's messages, no bag): the pointing error is
truth/beam minus adcs/command, in degrees, as ``apcs-pointing`` computes it
(``apcs_bags.pointing``); the main reflector's share is K_V xi of its modal coordinates
(truth/modes). From the linear model of the sampled plant (``apcs_adcs.design``, Table 3's
quantities): the ADCS loop gain at the boom resonance, over the nominal plant's resonance band,
against the nominal plant's, and the margin there.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from apcs_bags.pointing import Series, _held, pointing_figures

TIME_DOMAIN = {
    'peak_deg': 'largest pointing error over the run [deg]',
    'rms_deg': 'RMS pointing error over the run [deg]',
    'peak_after_disturbance_deg': 'largest pointing error after a disturbance pulse (each '
                                  'from its start until the next event), the worst pulse '
                                  '[deg]',
    'stability_1s_deg': 'largest deviation of the pointing error from its mean over any 1 s '
                        'window after the first step settled [deg]',
    'stability_10s_deg': 'the same over 10 s windows [deg]',
    'step_rise_s': 'first command step: 10 %-90 % rise time [s]',
    'step_overshoot_pct': 'first command step: overshoot beyond the step [%]',
    'step_settling_s': 'first command step: time to stay within 5 % of it [s]',
    'reflector_share_deg': "largest beam deviation from the main reflector's modes, K_V xi [deg]",
}
LINEAR = {
    'adcs_gain_change_db': 'largest change over the drive axes of the ADCS loop gain at the '
                           'boom resonance against the nominal plant [dB]',
    'boom_margin_db': 'smallest margin over the drive axes at the boom resonance [dB]',
}
METRICS = {**TIME_DOMAIN, **LINEAR}
LOWER_IS_WORSE = frozenset({'boom_margin_db'})     # a margin: its bad tail is the low one


def time_domain(series: Mapping[str, Series], modes: Series | None,
                reflector: np.ndarray | None, wanted) -> dict[str, float | None]:
    """The time-domain metrics of ``wanted`` from a run's series (``Series`` of
    truth/beam, adcs/command, disturbance/torque; modes: the main reflector's modal
    coordinates; reflector: its K_V (2, n))."""
    figures = pointing_figures(series)
    beam = series['beam']
    command = _held(series['command'], beam.time)
    error = np.degrees(beam.values - command)
    out: dict[str, float | None] = {}
    steps = figures['steps']
    first_step = steps[0] if steps else None
    for name in wanted:
        if name == 'peak_deg':
            out[name] = figures['peak_error_deg']
        elif name == 'rms_deg':
            out[name] = figures['rms_error_deg']
        elif name == 'peak_after_disturbance_deg':
            peaks = [p['peak_error_deg'] for p in figures['disturbances']
                     if p['peak_error_deg'] is not None]
            out[name] = max(peaks) if peaks else None
        elif name in ('stability_1s_deg', 'stability_10s_deg'):
            start = beam.time[0]
            if first_step is not None:
                if first_step['settling_time_s'] is None:
                    out[name] = None
                    continue
                start = first_step['time_s'] + first_step['settling_time_s']
            out[name] = _stability(beam.time, error, start, 1.0 if '1s' in name else 10.0)
        elif name.startswith('step_'):
            out[name] = _step(first_step, beam.time, error, command, name)
        elif name == 'reflector_share_deg':
            if modes is None or reflector is None or not len(modes.time):
                out[name] = None
            else:
                share = np.degrees(modes.values @ reflector.T)
                out[name] = float(np.linalg.norm(share, axis=1).max())
    return out


def _stability(time: np.ndarray, error: np.ndarray, start: float, window: float) -> float | None:
    keep = time >= start
    t, e = time[keep], error[keep]
    if not t.size or t[-1] - t[0] < window:
        return None
    worst = 0.0
    step = max(1, int(np.searchsorted(t, t[0] + 0.1 * window)))      # windows every window/10
    for first in range(0, t.size, step):
        last = int(np.searchsorted(t, t[first] + window, side='right'))
        if t[last - 1] - t[first] < window * (1 - 1e-9):
            break
        chunk = e[first:last]
        worst = max(worst, float(np.linalg.norm(chunk - chunk.mean(axis=0), axis=1).max()))
    return worst


def _step(step: dict | None, time, error, command, name) -> float | None:
    if step is None:
        return None
    if name == 'step_settling_s':
        return step['settling_time_s']
    when = step['time_s']
    size = step['size_deg']
    if size <= 0:
        return None
    i0 = int(np.searchsorted(time, when))
    target = np.degrees(command[i0])
    before = np.degrees(command[i0 - 1]) if i0 > 0 else np.zeros_like(target)
    direction = (target - before) / size
    beam = np.degrees(command) + error                      # the beam in degrees
    progress = (beam[i0:] - before) @ direction / size      # 0 before, 1 at the step
    t = time[i0:]
    if name == 'step_overshoot_pct':
        return float(max(0.0, progress.max() - 1.0) * 100.0)
    try:
        t10 = t[np.flatnonzero(progress >= 0.1)[0]]
        t90 = t[np.flatnonzero(progress >= 0.9)[0]]
    except IndexError:
        return None
    return float(t90 - t10)


# -- the linear model ---------------------------------------------------------------------------
class LinearReference:
    """The nominal plant's boom resonance bands and loop gains, computed once per campaign."""

    def __init__(self, nominal_plant: Mapping, adcs_values: Mapping):
        from apcs_adcs.design import plant_from_data
        from apcs_adcs.loop import RESONANCE_HALF_WIDTH, boom_pole
        from apcs_adcs.params import AdcsParams
        plant = plant_from_data(nominal_plant)
        self.params = AdcsParams.from_mapping(dict(adcs_values), where='adcs parameters')
        self.bands = []
        for axis in range(2):
            _, w_b, zeta_b = boom_pole(plant, axis)
            self.bands.append(np.linspace(w_b * (1 - RESONANCE_HALF_WIDTH * zeta_b),
                                          w_b * (1 + RESONANCE_HALF_WIDTH * zeta_b), 801))
        self.peaks = self.loop_peaks(nominal_plant, self.params)

    def loop_peaks(self, plant_data: Mapping, params) -> list[float]:
        from apcs_adcs.design import plant_from_data
        from apcs_adcs.loop import LoopTransfer, discrete_plant
        plant = plant_from_data(plant_data)
        dp = discrete_plant(plant, params.period, None)
        return [20 * math.log10(float(np.max(np.abs(LoopTransfer(dp, params, axis)(w)))))
                for axis, w in enumerate(self.bands)]

    def metrics(self, plant_data: Mapping, adcs_values: Mapping | None, wanted) -> dict:
        from apcs_adcs.params import AdcsParams
        params = self.params if adcs_values is None else AdcsParams.from_mapping(
            dict(adcs_values), where='adcs parameters')
        peaks = self.loop_peaks(plant_data, params)
        out = {}
        if 'adcs_gain_change_db' in wanted:
            out['adcs_gain_change_db'] = max(p - p0 for p, p0 in zip(peaks, self.peaks))
        if 'boom_margin_db' in wanted:
            out['boom_margin_db'] = min(-p for p in peaks)
        return out
