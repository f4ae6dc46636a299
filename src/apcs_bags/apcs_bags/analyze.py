"""apcs-analyze: the figures of a recorded run, offline (no ROS needed).

    apcs-analyze BAG [--out DIR] [--json] [--start S] [--end S] [--plant FILE]
                     [--budget FILE] [--mean-window S] [--relative-window S]
                     [--drift-separation S]
                     [--excitation TOPIC:FIELD --response TOPIC:FIELD] [--namespace /apcs]

Prints, and with ``--out`` writes as analysis.md, analysis.json and PNG plots
(docs/POINTING.md):

- pointing by the indices of ECSS-E-ST-60-10C (APE, MPE, RPE, PDE; PRE needs several
  observation periods, so not for one run), per axis and as the norm, on the observation
  intervals: the run without each command step's transient, from the step to its settling
  time (5 %); for the beam error (truth/beam - adcs/command) and, with ``--plant``, for each
  contributor of Eq. 24: body attitude, APM drive, boom modes K_E eta, reflector modes K_V xi;
  with sensors/rf in the bag, the RF sensor's error too;
- each budget of the budget file (``--budget``, default the paper's: 0.015 deg total, 0.001 deg
  from the main reflectors, 0.002 deg ADCS control accuracy) against its index: a verdict
  table, met or NOT met;
- command steps: rise time (10-90 %), overshoot, settling time (5 %), steady-state offset;
- disturbances: the peak error after each pulse;
- frequency response of RESPONSE to EXCITATION (Welch H1, coherence), with the resonances and
  anti-resonances it finds (``--excitation``/``--response``, e.g.
  ``/apcs/disturbance/torque:vector.z`` and ``/apcs/truth/rate:vector.z``);
- power spectral densities of the pointing error and of every modal coordinate, on a log
  frequency axis, with the plant's coupled modal frequencies marked (``--plant``).

FIELD is an attribute path into the message, with an index for arrays: ``vector.x``,
``data[3]``, ``effort[0]``. Numbers are written to their meaning in the text and Markdown
(``apcs_common.fmt``); analysis.json keeps them whole.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np
import scipy.signal

from apcs_common import fmt
from apcs_common.cliargs import entry_point, existing_file, finite_float, output_folder, \
    positive_float, ros_namespace
from apcs_common.errors import ApcsError

from .bag import BagError, read_messages
from .budget import CONTRIBUTORS, PAPER, BudgetFile, load_budget
from .ecss import AXES, INDICES, Windows, indices, settled_intervals
from .frequency import estimate, extrema
from .pointing import Series, _held, _pulses, _steps

_FIELD = re.compile(r'^([A-Za-z_][A-Za-z0-9_]*)(\[(\d+)\])?$')
PRE_NOTE = ('not computed: PRE compares the means of observation periods of different runs, '
            'and one bag is one period; compare the MPE of repeated runs (docs/POINTING.md)')


def field_value(msg, path: str) -> float:
    value = msg
    for part in path.split('.'):
        match = _FIELD.match(part)
        if match is None:
            raise BagError(f'field {path!r}: {part!r} is not name or name[index]')
        value = getattr(value, match.group(1))
        if match.group(3) is not None:
            value = value[int(match.group(3))]
    return float(value)


def load(bag: Path, namespace: str, extra: dict[str, tuple[str, str]]) -> dict:
    """One pass over the bag: beam, command, disturbance, modes, the truths the contributors
    need (attitude, APM), sensors/rf, and the extra series."""
    ns = namespace.rstrip('/')
    beam, command, disturbance, modes, labels = [], [], [], [], None
    attitude, apm, rf, apm_names = [], [], [], None
    custom = {name: [] for name in extra}
    wanted = {f'{ns}/truth/beam', f'{ns}/adcs/command', f'{ns}/disturbance/torque',
              f'{ns}/truth/modes', f'{ns}/truth/attitude', f'{ns}/truth/apm',
              f'{ns}/sensors/rf', *(topic for topic, _ in extra.values())}
    try:
        for topic, stamp, msg in read_messages(bag, sorted(wanted)):
            t = stamp * 1e-9
            if topic == f'{ns}/truth/beam':
                beam.append((t, msg.vector.x, msg.vector.y))
            elif topic == f'{ns}/adcs/command':
                command.append((t, msg.vector.x, msg.vector.y))
            elif topic == f'{ns}/disturbance/torque':
                disturbance.append((t, msg.vector.x, msg.vector.y, msg.vector.z))
            elif topic == f'{ns}/truth/modes':
                labels = labels or [d.label for d in msg.layout.dim]
                modes.append((t, *msg.data))
            elif topic == f'{ns}/truth/attitude':
                q = msg.quaternion
                attitude.append((t, q.x, q.y, q.z, q.w))
            elif topic == f'{ns}/truth/apm':
                apm_names = apm_names or list(msg.name)
                if len(msg.position) == len(apm_names):
                    apm.append((t, *msg.position))
            elif topic == f'{ns}/sensors/rf':
                rf.append((t, msg.vector.x, msg.vector.y))
            for name, (extra_topic, path) in extra.items():
                if topic == extra_topic:
                    custom[name].append((t, field_value(msg, path)))
    except BagError:
        raise
    except (AttributeError, IndexError) as exc:
        raise BagError(f'{bag}: a field of --excitation/--response does not exist: {exc}') \
            from None
    if not beam:
        raise BagError(f'{bag}: no {ns}/truth/beam messages; expected a recorded apcs run')
    for name, rows in custom.items():
        if not rows:
            raise BagError(f'{bag}: no messages on {extra[name][0]} (for --{name})')

    def series(rows, width):
        array = np.array(rows, dtype=float).reshape(-1, width + 1)
        return Series(array[:, 0], array[:, 1:])
    return {'beam': series(beam, 2), 'command': series(command, 2),
            'disturbance': series(disturbance, 3),
            'modes': series(modes, len(labels)) if modes else None, 'mode_labels': labels or [],
            'attitude': series(attitude, 4) if attitude else None,
            'apm': series(apm, len(apm_names)) if apm else None, 'apm_names': apm_names or [],
            'rf': series(rf, 2) if rf else None,
            **{name: series(rows, 1) for name, rows in custom.items()}}


def window(data: dict, start: float | None, end: float | None, bag: Path) -> dict:
    if start is None and end is None:
        return data
    lo = -np.inf if start is None else start
    hi = np.inf if end is None else end
    out = dict(data)
    for name, value in data.items():
        if isinstance(value, Series) and name != 'command' and name != 'disturbance':
            keep = (value.time >= lo) & (value.time <= hi)
            out[name] = Series(value.time[keep], value.values[keep])
    if out['beam'].time.size == 0:
        raise BagError(f'{bag}: no samples between {start} s and {end} s (the run covers '
                       f'{data["beam"].time[0]:.3f}-{data["beam"].time[-1]:.3f} s)')
    return out


def stability(time: np.ndarray, error: np.ndarray, span: float,
              intervals: list[tuple[float, float]] | None = None) -> float:
    """Largest peak-to-peak change of |error| within any window of ``span`` seconds that lies
    inside one of ``intervals`` (default: the whole series)."""
    if time.size < 2:
        return 0.0
    dt = float(np.median(np.diff(time)))
    n = max(int(round(span / dt)), 1)
    best = 0.0
    for lo, hi in intervals or [(time[0], time[-1])]:
        inside = (time >= lo) & ((time < hi) | (hi >= time[-1]))
        part = error[inside]
        if part.size < 2:
            continue
        if n >= part.size:
            best = max(best, float(np.ptp(part)))
            continue
        view = np.lib.stride_tricks.sliding_window_view(part, n + 1)
        best = max(best, float(np.max(view.max(axis=1) - view.min(axis=1))))
    return best


def step_figures(time, beam_deg, size_deg, when, until):
    """Rise (10-90 %), overshoot, settling (5 %) and steady-state offset of the beam's response
    to a command step of ``size_deg`` at ``when``, up to the next event ``until``."""
    inside = (time >= when) & (time < until)
    if np.count_nonzero(inside) < 3 or size_deg == 0:
        return None
    t = time[inside] - when
    response = beam_deg[inside] - beam_deg[inside][0]
    fraction = response / size_deg
    rise_lo = np.flatnonzero(fraction >= 0.1)
    rise_hi = np.flatnonzero(fraction >= 0.9)
    outside = np.flatnonzero(np.abs(size_deg - response) > 0.05 * abs(size_deg))
    if not outside.size:
        settled = 0.0
    elif outside[-1] == t.size - 1:
        settled = None                    # still outside at the end of its window
    else:
        settled = float(t[outside[-1] + 1])
    tail = response[t >= t[-1] - min(1.0, 0.2 * t[-1])]
    return {'rise_time_s': float(t[rise_hi[0]] - t[rise_lo[0]])
            if rise_hi.size and rise_lo.size else None,
            'overshoot_percent': float(max(0.0, (fraction.max() - 1.0) * 100.0)),
            'settling_time_s': settled,
            'steady_state_offset_deg': float(size_deg - tail.mean())}


def _load_plant(plant_file):
    from apcs_dynamics.plant import Plant
    return Plant.from_file(plant_file)


def _at(series: Series, time: np.ndarray) -> np.ndarray:
    """Samples of ``series`` at ``time``: the last one at or before each time (the first one
    before the series starts)."""
    index = np.searchsorted(series.time, time, side='right') - 1
    return series.values[np.clip(index, 0, None)]


def _modal(data: dict, labels: list[str], plant_file) -> np.ndarray:
    column = {label: i for i, label in enumerate(data['mode_labels'])}
    missing = [label for label in labels if label not in column]
    if missing:
        raise BagError(f'truth/modes has no {missing}: the bag is not of {plant_file}')
    return data['modes'].values[:, [column[label] for label in labels]]


def reflector_shares(data: dict, plant) -> dict:
    """Peak beam deviation [deg] caused by each reflector's modes, K_V xi (Eq. 24's K_V term),
    from truth/modes and the plant file's beam sensitivities, over the whole (windowed) run."""
    if data.get('modes') is None:
        raise BagError('no truth/modes in the bag: the reflector share needs the modal '
                       'coordinates')
    asm = plant.assembly
    shares = {}
    for app in plant.params.appendages:
        if app.kind != 'reflector':
            continue
        xi = _modal(data, [f'xi.{app.name}.{i}' for i in range(app.mode_count)],
                    plant.params.path)
        deviation = np.degrees(xi @ asm.beam_q[:, asm.modal_blocks[app.name]].T)
        shares[app.name] = float(np.linalg.norm(deviation, axis=1).max())
    return shares


def contributors(data: dict, command: np.ndarray, plant=None) -> dict[str, np.ndarray]:
    """The beam error and its parts [deg] (n, 2) at the beam's samples (docs/POINTING.md):

    beam - command = S_body theta + (K_B theta_AS - command) + K_E eta + sum K_V xi (Eq. 24),
    theta the rotation vector of truth/attitude, theta_AS from truth/apm, eta and xi from
    truth/modes; with a plant file only. ``sensor_noise`` (sensors/rf - truth/beam) is what
    the RF sensor adds to what the ADCS sees; it is not a part of the beam error."""
    beam = data['beam']
    parts = {'total': np.degrees(beam.values - command)}
    if data.get('rf') is not None and data['rf'].time.size:
        parts['sensor_noise'] = np.degrees(_at(data['rf'], beam.time) - beam.values)
    if plant is None:
        return parts
    from apcs_dynamics.nonlinear import quaternion_to_rotation_vector

    asm, params = plant.assembly, plant.params
    name = plant.params.path
    needed = {'attitude': 'truth/attitude', 'modes': 'truth/modes'}
    if asm.drive_axes:
        needed['apm'] = 'truth/apm'
    for key, topic in needed.items():
        if data.get(key) is None or data[key].time.size == 0:
            raise BagError(f'no {topic} in the bag: the contributors of {name} need it')
    quaternion = _at(data['attitude'], beam.time)
    theta = np.array([quaternion_to_rotation_vector(q) for q in quaternion])
    rot = list(asm.rotation_axes)
    parts['body'] = np.degrees(theta[:, rot] @ asm.beam_q[:, :len(rot)].T)
    drive = np.zeros_like(parts['total'])
    if asm.drive_axes:
        missing = [a for a in asm.drive_axes if a not in data['apm_names']]
        if missing:
            raise BagError(f'truth/apm has no joint {missing}: the bag is not of {name}')
        apm = _at(data['apm'], beam.time)[:, [data['apm_names'].index(a)
                                              for a in asm.drive_axes]]
        drive = np.degrees(apm @ asm.beam_q[:, asm.drive_q].T)
    parts['drive'] = drive - np.degrees(command)
    parts['boom'] = np.zeros_like(drive)
    parts['reflectors'] = np.zeros_like(drive)
    others = np.zeros_like(drive)
    for block, where in asm.modal_blocks.items():
        labels = [f'xi.{block}.{i}' for i in range(where.stop - where.start)]
        coordinates = _at(Series(data['modes'].time, _modal(data, labels, name)), beam.time)
        share = np.degrees(coordinates @ asm.beam_q[:, where].T)
        app = next((a for a in params.appendages if a.name == block), None)
        if app is None:
            parts['boom'] = parts['boom'] + share
        elif app.kind == 'reflector':
            parts['reflectors'] = parts['reflectors'] + share
        else:
            others = others + share
    if np.any(others):                    # appendages other than reflectors that move the beam
        parts['other_modes'] = others
    return parts


def _transients(figures: dict, events: list[float], end: float) -> list[tuple[float, float]]:
    """Each command step's transient: from the step to its settling time, or to the next
    event (or the end) when it does not settle before it."""
    out = []
    for step in figures['steps']:
        when = step['time_s']
        until = min([e for e in events if e > when], default=end)
        settled = step.get('settling_time_s')
        out.append((when, until if settled is None else min(when + settled, until)))
    return out


def _ecss(time, parts, intervals, windows) -> dict:
    out = {}
    for name, error in parts.items():
        found = indices(time, error, intervals, windows)
        out[name] = {index: {axis: {'value_deg': found[index][axis].value,
                                    'at_s': found[index][axis].at_s}
                             for axis in AXES} for index in INDICES}
    return out


def _verdicts(budgets: BudgetFile, ecss: dict, plant_given: bool) -> list[dict]:
    rows = []
    for b in budgets.budgets:
        entry = ecss.get(b.contributor, {}).get(b.index, {}).get(b.axis)
        value = None if entry is None else entry['value_deg']
        reason = ''
        if entry is None:
            reason = ('needs --plant' if not plant_given and b.contributor != 'sensor_noise'
                      else 'not in the bag')
        elif value is None:
            reason = ('no observation interval: every sample is in a step\'s transient'
                      if b.index == 'ape' else
                      'no observation interval as long as the index\'s windows')
        rows.append({'budget': b.name, 'contributor': b.contributor, 'index': b.index,
                     'axis': b.axis, 'bound_deg': b.bound_deg, 'measured_deg': value,
                     'at_s': None if entry is None else entry['at_s'], 'met': b.met(value),
                     'not_evaluated': reason or None, 'source': b.source})
    return rows


def analyse(data: dict, excitation: str | None = None, response: str | None = None,
            plant_file=None, budgets: BudgetFile = PAPER) -> dict:
    """The figures of a run (see the module's docstring). ``plant_file``: a
    :class:`apcs_dynamics.plant.Plant` or a plant file's path, or None."""
    plant = plant_file
    if plant is not None and not hasattr(plant, 'assembly'):
        plant = _load_plant(plant)
    beam = data['beam']
    command = _held(data['command'], beam.time)
    error = np.degrees(beam.values - command)
    magnitude = np.linalg.norm(error, axis=1)
    tick = float(np.median(np.diff(beam.time))) if beam.time.size > 1 else None
    # the whole-run figures are held against the budget file's `total` and each reflector's
    # share against its `main_reflector` (None: the file has no budget of that name)
    total, reflector = budgets.named('total'), budgets.named('main_reflector')
    figures = {
        'duration_s': float(beam.time[-1] - beam.time[0]), 'samples': int(beam.time.size),
        'tick_s': tick, 'budget_deg': {b.name: b.bound_deg for b in budgets.budgets},
        'pointing': {'peak_deg': float(magnitude.max()),
                     'rms_deg': float(np.sqrt(np.mean(magnitude ** 2))),
                     'within_total_budget': total.met(float(magnitude.max())) if total
                     else None},
        'steps': [], 'disturbances': []}
    pulses, steps = _pulses(data['disturbance']), _steps(data['command'])
    events = sorted([w for w, _ in steps] + [s for s, _ in pulses])
    for when, size in steps:
        until = min([e for e in events if e > when], default=np.inf)
        axis = int(np.argmax(np.abs(size)))
        record = step_figures(beam.time, np.degrees(beam.values[:, axis]),
                              float(np.degrees(size[axis])), when, until)
        figures['steps'].append({'time_s': float(when), 'axis': 'xy'[axis],
                                 'size_deg': float(np.degrees(size[axis])), **(record or {})})
    for start, end in pulses:
        until = min([e for e in events if e > start], default=np.inf)
        after = (beam.time >= start) & (beam.time < until)
        peak = float(magnitude[after].max()) if after.any() else None
        figures['disturbances'].append({'start_s': float(start), 'duration_s': float(end - start),
                                        'peak_error_deg': peak,
                                        'within_total_budget': total.met(peak) if total
                                        else None})
    # the observation: the run without each command step's transient (docs/POINTING.md)
    t0, t1 = float(beam.time[0]), float(beam.time[-1])
    transients = _transients(figures, events, t1)
    intervals = settled_intervals(t0, t1, transients)
    figures['observation'] = {
        'intervals_s': [list(i) for i in intervals],
        'excluded_transients_s': [list(i) for i in transients],
        'rule': 'each command step, from the step to its settling time (5 %), or to the next '
                'event if it has not settled by then'}
    p = figures['pointing']
    p['stability_1s_deg'] = stability(beam.time, magnitude, 1.0, intervals)
    p['stability_10s_deg'] = stability(beam.time, magnitude, 10.0, intervals)
    parts = contributors(data, command, plant)
    figures['windows_s'] = budgets.windows._asdict()
    figures['ecss'] = _ecss(beam.time, parts, intervals, budgets.windows)
    figures['ecss_pre'] = PRE_NOTE
    if plant is not None:
        known = [k for k in ('body', 'drive', 'boom', 'reflectors', 'other_modes') if k in parts]
        closure = sum(parts[k] for k in known) - parts['total']
        figures['contributors_closure_deg'] = float(np.abs(closure).max())
    figures['budget_file'] = budgets.path
    figures['verdict'] = _verdicts(budgets, figures['ecss'], plant is not None)
    if plant is not None:
        shares = reflector_shares(data, plant)
        figures['reflectors'] = {name: {'peak_deviation_deg': value,
                                        'within_budget': reflector.met(value) if reflector
                                        else None}
                                 for name, value in shares.items()}
        from apcs_dynamics.analysis import natural_frequencies
        omega = natural_frequencies(plant.assembly)
        figures['modal_frequencies_hz'] = [float(w / (2 * np.pi)) for w in omega if w > 1e-6]
    rate = 1.0 / tick if tick else 1.0
    if excitation and response:
        u, y = data['excitation'], data['response']
        n = min(u.time.size, y.time.size)
        frf = estimate(u.values[:n, 0], y.values[:n, 0], rate, segment=min(16384, n))
        peaks, dips = extrema(frf, (frf.frequency[1], frf.frequency[-1] / 2))
        figures['frequency_response'] = {
            'excitation': excitation, 'response': response,
            'resonances_hz': peaks, 'resonances_rad_s': [2 * np.pi * p for p in peaks],
            'anti_resonances_hz': dips, 'anti_resonances_rad_s': [2 * np.pi * d for d in dips]}
        data['frf'] = frf
    # the spectrum of the error per axis, on the longest observation interval (a step inside
    # it would fill the spectrum with its own 1/f^2)
    lo, hi = max(intervals, key=lambda i: i[1] - i[0]) if intervals else (t0, t1)
    inside = (beam.time >= lo) & (beam.time <= hi)
    part = error[inside] if np.count_nonzero(inside) > 8 else error
    f, psd = scipy.signal.welch(part - part.mean(axis=0), rate,
                                nperseg=min(4096, part.shape[0]), axis=0)
    data['psd'] = (f, psd, (lo, hi))
    figures['pointing_psd_interval_s'] = [float(lo), float(hi)]
    total = psd.sum(axis=1)
    figures['pointing_psd_peak_hz'] = float(f[np.argmax(total[1:]) + 1]) if f.size > 1 else None
    if data.get('modes') is not None and data['modes'].time.size > 8:
        m = data['modes'].values
        f_m, psd_m = scipy.signal.welch(m - m.mean(axis=0), rate, nperseg=min(4096, m.shape[0]),
                                        axis=0)
        data['mode_psd'] = (f_m, psd_m)
        figures['modes'] = {label: {'rms': float(np.std(m[:, i])),
                                    'psd_peak_hz': float(f_m[np.argmax(psd_m[1:, i]) + 1])}
                            for i, label in enumerate(data['mode_labels'])}
    data['modal_frequencies_hz'] = figures.get('modal_frequencies_hz', [])
    return figures


_INDEX_NAMES = {'ape': 'APE', 'mpe': 'MPE', 'rpe': 'RPE', 'pde': 'PDE'}


def _events_before(figures: dict, at: float | None) -> str:
    """'after the disturbance at 10.00 s' for the last event before ``at``."""
    if at is None:
        return ''
    tick = figures.get('tick_s')
    events = ([(s['time_s'], 'command step') for s in figures['steps']]
              + [(d['start_s'], 'disturbance') for d in figures['disturbances']])
    before = [e for e in events if e[0] <= at]
    if not before:
        return ''
    when, what = max(before)
    return f', after the {what} at {fmt.seconds(when, tick)}'


def _bound(figures: dict, name: str) -> str:
    bound = figures['budget_deg'].get(name)
    return f'budget {name} {fmt.deg(bound)}' if bound is not None else f'no budget {name}'


def markdown(figures: dict, bag: str) -> str:
    tick = figures.get('tick_s')
    p = figures['pointing']
    observation = figures['observation']
    lines = [f'# Analysis of {bag}', '',
             f'{fmt.seconds(figures["duration_s"], tick)}, {figures["samples"]} beam samples '
             f'(tick {fmt.seconds(tick)}).', '',
             '## Pointing (truth/beam - adcs/command)', '',
             '| figure | value | budget |', '| --- | --- | --- |',
             f'| peak, whole run (step transients included) | {fmt.deg(p["peak_deg"])} | '
             f'{_bound(figures, "total")} |',
             f'| RMS, whole run | {fmt.deg(p["rms_deg"])} | |',
             f'| stability, 1 s window, settled intervals | {fmt.deg(p["stability_1s_deg"])} | |',
             f'| stability, 10 s window, settled intervals | {fmt.deg(p["stability_10s_deg"])} '
             '| |', '',
             'Observation intervals (the ECSS indices and the stability figures are evaluated '
             'on these only): ' + (', '.join(f'{fmt.seconds(a, tick)} - {fmt.seconds(b, tick)}'
                                             for a, b in observation['intervals_s']) or 'none')
             + '. ' + ('Excluded (' + observation['rule'] + '): ' + ', '.join(
                 f'{fmt.seconds(a, tick)} - {fmt.seconds(b, tick)}'
                 for a, b in observation['excluded_transients_s']) + '.'
                 if observation['excluded_transients_s'] else 'No command step to exclude.'),
             '']
    for d in figures['disturbances']:
        peak = d['peak_error_deg']
        lines.append(f'- disturbance at {fmt.seconds(d["start_s"], tick)} for '
                     f'{fmt.seconds(d["duration_s"], tick)}: peak error after it {fmt.deg(peak)} '
                     f'({_bound(figures, "total")}: {fmt.verdict(d["within_total_budget"])})')
    for s in figures['steps']:
        lines.append(f'- step of {fmt.deg(s["size_deg"])} on {s["axis"]} at '
                     f'{fmt.seconds(s["time_s"], tick)}: rise '
                     f'{fmt.seconds(s.get("rise_time_s"), tick)}, overshoot '
                     f'{fmt.percent(s.get("overshoot_percent"))}, settling (5 %) '
                     f'{fmt.seconds(s.get("settling_time_s"), tick)}'
                     + ('' if s.get('settling_time_s') is not None or 'rise_time_s' not in s
                        else ' (not settled before the next event)')
                     + f', offset {fmt.deg(s.get("steady_state_offset_deg"))}')
    for name, r in figures.get('reflectors', {}).items():
        lines.append(f'- beam deviation from the {name} modes (K_V xi), whole run: peak '
                     f'{fmt.deg(r["peak_deviation_deg"])} ({_bound(figures, "main_reflector")}: '
                     f'{fmt.verdict(r["within_budget"])})')
    if figures.get('pointing_psd_peak_hz') is not None:
        a, b = figures['pointing_psd_interval_s']
        lines.append(f'- pointing error spectrum ({fmt.seconds(a, tick)} - '
                     f'{fmt.seconds(b, tick)}): peak at '
                     f'{fmt.number(figures["pointing_psd_peak_hz"], "Hz", 3)}')
    w = figures['windows_s']
    lines += ['', '## ECSS-E-ST-60-10C pointing indices', '',
              f'Windows: MPE and each PDE window {fmt.seconds(w["mean_s"], tick)}, RPE window '
              f'{fmt.seconds(w["relative_s"], tick)}, PDE windows '
              f'{fmt.seconds(w["drift_separation_s"], tick)}'
              ' apart (start to start). Each index is the largest magnitude over the '
              'observation intervals; "at" is the worst instant (APE) or window start.', '',
              '| contributor | axis | APE | MPE | RPE | PDE |',
              '| --- | --- | --- | --- | --- | --- |']
    for name, table in figures['ecss'].items():
        for axis in AXES:
            cells = []
            for index in INDICES:
                entry = table[index][axis]
                cells.append(fmt.deg(entry['value_deg']) + (
                    '' if entry['at_s'] is None else f' at {fmt.seconds(entry["at_s"], tick)}'))
            lines.append(f'| {name} | {axis} | ' + ' | '.join(cells) + ' |')
    lines += ['', 'Contributors: ' + '; '.join(f'{name}: {CONTRIBUTORS.get(name, name)}'
                                               for name in figures['ecss']) + '.']
    if 'contributors_closure_deg' in figures:
        lines.append(f'The parts add up to the total within '
                     f'{fmt.deg(figures["contributors_closure_deg"])}.')
    lines += [f'PRE: {figures["ecss_pre"]}.']
    if 'frequency_response' in figures:
        fr = figures['frequency_response']
        lines += ['', f'## Frequency response {fr["response"]} / {fr["excitation"]}', '',
                  'resonances: ' + ', '.join(fmt.number(w, 'rad/s')
                                             for w in fr['resonances_rad_s']),
                  'anti-resonances: ' + ', '.join(fmt.number(w, 'rad/s')
                                                  for w in fr['anti_resonances_rad_s'])]
    lines += ['', f'## Verdict (budgets of {figures["budget_file"]})', '',
              '| budget | index | bound | measured | verdict |', '| --- | --- | --- | --- | --- |']
    failed = []
    for v in figures['verdict']:
        measured = fmt.deg(v['measured_deg'])
        if v['at_s'] is not None:
            measured += f' at {fmt.seconds(v["at_s"], tick)}'
        verdict = fmt.verdict(v['met'])
        if v['not_evaluated']:
            verdict = f'not evaluated ({v["not_evaluated"]})'
        lines.append(f'| {v["budget"]} | {_INDEX_NAMES[v["index"]]} of {v["contributor"]} '
                     f'({v["axis"]}) | {fmt.deg(v["bound_deg"])} | {measured} | {verdict} |')
        if v['met'] is False:
            failed.append(f'{v["budget"]} ({_INDEX_NAMES[v["index"]]} of {v["contributor"]} '
                          f'{fmt.deg(v["measured_deg"])} at {fmt.seconds(v["at_s"], tick)}'
                          f'{_events_before(figures, v["at_s"])}, above its '
                          f'{fmt.deg(v["bound_deg"])})')
    lines.append('')
    if failed:
        lines.append('**Budget NOT met: ' + '; '.join(failed) + '.**')
    elif all(v['met'] is None for v in figures['verdict']):
        lines.append('No budget could be evaluated (see above).')
    elif any(v['met'] is None for v in figures['verdict']):
        lines.append('Every budget evaluated is met; some could not be evaluated (see above).')
    else:
        lines.append('Every budget is met.')
    return '\n'.join(lines) + '\n'


def _mark_modes(ax, frequencies_hz, f_lo, f_hi) -> None:
    """Dotted vertical lines at the plant's modal frequencies within the plotted range."""
    shown = [f for f in frequencies_hz if f_lo <= f <= f_hi]
    for k, f in enumerate(shown):
        ax.axvline(f, color='0.5', ls=':', lw=0.8,
                   label='plant modes (coupled, --plant)' if k == 0 else None)


def plots(data: dict, out: Path) -> list[str]:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    written = []
    modes_hz = data.get('modal_frequencies_hz', [])
    f, psd, (lo, hi) = data['psd']
    figure, ax = plt.subplots(figsize=(7, 4))
    for j, axis in enumerate('xy'):
        ax.loglog(f[1:], np.maximum(psd[1:, j], 1e-30), lw=0.9, label=f'error.{axis}')
    _mark_modes(ax, modes_hz, f[1] if f.size > 1 else 0, f[-1])
    ax.set_xlabel('frequency [Hz]')
    ax.set_ylabel('PSD of the pointing error [deg^2/Hz]')
    ax.set_title(f'pointing error, {lo:.2f}-{hi:.2f} s (settled)', fontsize=9)
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(out / 'pointing_psd.png', dpi=110)
    plt.close(figure)
    written.append('pointing_psd.png')
    if 'mode_psd' in data:
        f_m, psd_m = data['mode_psd']
        figure, ax = plt.subplots(figsize=(7, 4))
        for i, label in enumerate(data['mode_labels']):
            ax.loglog(f_m[1:], np.maximum(psd_m[1:, i], 1e-30), lw=0.8, label=label)
        _mark_modes(ax, modes_hz, f_m[1] if f_m.size > 1 else 0, f_m[-1])
        ax.set_xlabel('frequency [Hz]')
        ax.set_ylabel('PSD [kg m^2/Hz]')
        ax.legend(fontsize=6, ncol=2)
        ax.grid(True, which='both', alpha=0.3)
        figure.tight_layout()
        figure.savefig(out / 'modes_psd.png', dpi=110)
        plt.close(figure)
        written.append('modes_psd.png')
    if 'frf' in data:
        frf = data['frf']
        figure, (mag, coh) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
        mag.loglog(2 * np.pi * frf.frequency[1:], np.abs(frf.response[1:]))
        mag.set_ylabel('|G|')
        coh.semilogx(2 * np.pi * frf.frequency[1:], frf.coherence[1:])
        coh.set_ylabel('coherence')
        coh.set_xlabel('frequency [rad/s]')
        for ax in (mag, coh):
            ax.grid(True, which='both', alpha=0.3)
        figure.tight_layout()
        figure.savefig(out / 'frequency_response.png', dpi=110)
        plt.close(figure)
        written.append('frequency_response.png')
    return written


def _topic_field(text: str, option: str) -> tuple[str, str]:
    topic, sep, path = text.partition(':')
    if not (topic and sep and path):
        raise BagError(f'--{option} {text!r}: expected TOPIC:FIELD, e.g. /apcs/truth/rate:vector.z')
    return topic, path


@entry_point('apcs-analyze')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-analyze', description=__doc__.split('\n')[0])
    parser.add_argument('bag')
    parser.add_argument('--out', type=output_folder,
                        help='folder for analysis.md, analysis.json and plots')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    parser.add_argument('--start', type=finite_float, help='analyse from this time [s]')
    parser.add_argument('--end', type=finite_float, help='analyse up to this time [s]')
    parser.add_argument('--excitation', help='TOPIC:FIELD of the excitation')
    parser.add_argument('--response', help='TOPIC:FIELD of the response')
    parser.add_argument('--namespace', type=ros_namespace, default='/apcs')
    parser.add_argument('--plant', type=existing_file(),
                        help='plant file of the run: splits the pointing error into its '
                        'contributors (body, APM drive, boom, reflectors K_V xi) and marks the '
                        'modal frequencies on the spectra')
    parser.add_argument('--budget', type=existing_file(),
                        help='budget file (docs/POINTING.md; e.g. '
                        'ros2_ws/config/budgets/ets6.yaml); default: the paper\'s budgets')
    parser.add_argument('--mean-window', type=positive_float,
                        help='MPE and PDE window [s] (overrides the budget file; default 10)')
    parser.add_argument('--relative-window', type=positive_float,
                        help='RPE window [s] (overrides the budget file; default 1)')
    parser.add_argument('--drift-separation', type=positive_float,
                        help='PDE: start-to-start time of its two windows [s] (overrides '
                        'the budget file; default 20)')
    args = parser.parse_args(argv)
    if args.start is not None and args.end is not None and not args.start < args.end:
        parser.error(f'argument --end: {args.end:g} s: expected later than --start '
                     f'{args.start:g} s')
    bag = Path(args.bag)
    try:
        if bool(args.excitation) != bool(args.response):
            raise BagError('--excitation and --response go together')
        extra = {}
        if args.excitation:
            extra = {'excitation': _topic_field(args.excitation, 'excitation'),
                     'response': _topic_field(args.response, 'response')}
        # every file but the bag is checked before the bag is read
        budgets = load_budget(args.budget) if args.budget else PAPER
        overrides = {key: value for key, value in (
            ('mean_s', args.mean_window), ('relative_s', args.relative_window),
            ('drift_separation_s', args.drift_separation)) if value is not None}
        if overrides:
            budgets = BudgetFile(budgets.windows._replace(**overrides), budgets.budgets,
                                 budgets.path)
        plant = _load_plant(args.plant) if args.plant else None
        data = window(load(bag, args.namespace, extra), args.start, args.end, bag)
        figures = analyse(data, args.excitation, args.response, plant, budgets)
        if args.out:
            out = Path(args.out)
            out.mkdir(parents=True, exist_ok=True)
            figures['plots'] = plots(data, out)
            (out / 'analysis.json').write_text(json.dumps(figures, indent=2) + '\n')
            (out / 'analysis.md').write_text(markdown(figures, str(bag)))
    except (ApcsError, OSError) as exc:
        print(f'apcs-analyze: error: {exc}', file=sys.stderr)
        return 2
    print(json.dumps(figures, indent=2) if args.json else markdown(figures, str(bag)))
    return 0


__all__ = ['Windows', 'analyse', 'contributors', 'load', 'markdown', 'plots',
           'reflector_shares', 'stability', 'step_figures', 'window']


if __name__ == '__main__':
    sys.exit(main())
