"""apcs-analyze: the figures of a recorded run, offline (no ROS needed).

    apcs-analyze BAG [--out DIR] [--json] [--start S] [--end S]
                     [--excitation TOPIC:FIELD --response TOPIC:FIELD] [--namespace /apcs]

Prints, and with ``--out`` writes as analysis.md, analysis.json and PNG plots:

- pointing: beam error against the command (truth/beam - adcs/command), peak, RMS, windowed
  stability (largest peak-to-peak change of the error within 1 s and 10 s windows), against
  the paper's budget (0.015 deg total; the reflector and ADCS shares, 0.001 and 0.002 deg,
  are listed; with ``--plant`` each reflector's own share, K_V xi from truth/modes, is
  computed against the 0.001 deg);
- command steps: rise time (10-90 %), overshoot, settling time (5 %), steady-state offset;
- disturbances: the peak error after each pulse;
- frequency response of RESPONSE to EXCITATION (Welch H1, coherence), with the resonances and
  anti-resonances it finds (``--excitation``/``--response``, e.g.
  ``/apcs/disturbance/torque:vector.z`` and ``/apcs/truth/rate:vector.z``);
- power spectral densities of the pointing error and of every modal coordinate.

FIELD is an attribute path into the message, with an index for arrays: ``vector.x``,
``data[3]``, ``effort[0]``.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np
import scipy.signal

from apcs_common.cliargs import entry_point, existing_file, finite_float, output_folder, \
    ros_namespace
from apcs_common.errors import ApcsError

from .bag import BagError, read_messages
from .frequency import estimate, extrema
from .pointing import BUDGET_DEG, Series, _held, _pulses, _steps

SHARES_DEG = {'total': 0.015, 'main_reflector': 0.001, 'adcs': 0.002}
_FIELD = re.compile(r'^([A-Za-z_][A-Za-z0-9_]*)(\[(\d+)\])?$')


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
    """One pass over the bag: beam, command, disturbance, modes, and the extra series."""
    ns = namespace.rstrip('/')
    beam, command, disturbance, modes, labels = [], [], [], [], None
    custom = {name: [] for name in extra}
    wanted = {f'{ns}/truth/beam', f'{ns}/adcs/command', f'{ns}/disturbance/torque',
              f'{ns}/truth/modes', *(topic for topic, _ in extra.values())}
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


def stability(time: np.ndarray, error: np.ndarray, span: float) -> float:
    """Largest peak-to-peak change of |error| within any window of ``span`` seconds."""
    if time.size < 2:
        return 0.0
    dt = float(np.median(np.diff(time)))
    n = max(int(round(span / dt)), 1)
    if n >= error.size:
        return float(np.ptp(error))
    view = np.lib.stride_tricks.sliding_window_view(error, n + 1)
    return float(np.max(view.max(axis=1) - view.min(axis=1)))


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


def reflector_shares(data: dict, plant_file: str | Path) -> dict:
    """Peak beam deviation [deg] caused by each reflector's modes, K_V xi (Eq. 24's K_V term),
    from truth/modes and the plant file's beam sensitivities."""
    from apcs_dynamics.plant import Plant

    plant = Plant.from_file(plant_file)
    asm = plant.assembly
    if data.get('modes') is None:
        raise BagError('no truth/modes in the bag: the reflector share needs the modal '
                       'coordinates')
    column = {label: i for i, label in enumerate(data['mode_labels'])}
    shares = {}
    for app in plant.params.appendages:
        if app.kind != 'reflector':
            continue
        labels = [f'xi.{app.name}.{i}' for i in range(app.mode_count)]
        missing = [label for label in labels if label not in column]
        if missing:
            raise BagError(f'truth/modes has no {missing}: the bag is not of {plant_file}')
        xi = data['modes'].values[:, [column[label] for label in labels]]
        block = asm.modal_blocks[app.name]
        deviation = np.degrees(xi @ asm.beam_q[:, block].T)
        shares[app.name] = float(np.linalg.norm(deviation, axis=1).max())
    return shares


def analyse(data: dict, excitation: str | None = None, response: str | None = None,
            plant_file: str | None = None) -> dict:
    beam = data['beam']
    command = _held(data['command'], beam.time)
    error = np.degrees(beam.values - command)
    magnitude = np.linalg.norm(error, axis=1)
    figures = {
        'duration_s': float(beam.time[-1] - beam.time[0]), 'samples': int(beam.time.size),
        'budget_deg': SHARES_DEG,
        'pointing': {'peak_deg': float(magnitude.max()),
                     'rms_deg': float(np.sqrt(np.mean(magnitude ** 2))),
                     'stability_1s_deg': stability(beam.time, magnitude, 1.0),
                     'stability_10s_deg': stability(beam.time, magnitude, 10.0),
                     'within_total_budget': bool(magnitude.max() <= BUDGET_DEG)},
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
                                        'within_total_budget': None if peak is None
                                        else bool(peak <= BUDGET_DEG)})
    if plant_file:
        shares = reflector_shares(data, plant_file)
        figures['reflectors'] = {name: {'peak_deviation_deg': value,
                                        'within_0_001_deg': bool(value < SHARES_DEG['main_reflector'])}
                                 for name, value in shares.items()}
    rate = 1.0 / float(np.median(np.diff(beam.time))) if beam.time.size > 1 else 1.0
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
    segment = min(4096, magnitude.size)
    f, psd = scipy.signal.welch(magnitude - magnitude.mean(), rate, nperseg=segment)
    data['psd'] = (f, psd)
    figures['pointing_psd_peak_hz'] = float(f[np.argmax(psd[1:]) + 1]) if f.size > 1 else None
    if data.get('modes') is not None and data['modes'].time.size > 8:
        m = data['modes'].values
        f_m, psd_m = scipy.signal.welch(m - m.mean(axis=0), rate, nperseg=min(4096, m.shape[0]),
                                        axis=0)
        data['mode_psd'] = (f_m, psd_m)
        figures['modes'] = {label: {'rms': float(np.std(m[:, i])),
                                    'psd_peak_hz': float(f_m[np.argmax(psd_m[1:, i]) + 1])}
                            for i, label in enumerate(data['mode_labels'])}
    return figures


def markdown(figures: dict, bag: str) -> str:
    p = figures['pointing']
    lines = [f'# Analysis of {bag}', '',
             f'{figures["duration_s"]:.1f} s, {figures["samples"]} beam samples.', '',
             '## Pointing (truth/beam - adcs/command)', '',
             '| figure | value [deg] | budget [deg] |', '| --- | --- | --- |',
             f'| peak (step transients included) | {p["peak_deg"]:.5f} | 0.015 total |',
             f'| RMS | {p["rms_deg"]:.5f} | |',
             f'| stability, 1 s window | {p["stability_1s_deg"]:.5f} | |',
             f'| stability, 10 s window | {p["stability_10s_deg"]:.5f} | |', '',
             'Paper budget: 0.015 deg total, < 0.001 deg from the main reflectors, < 0.002 deg '
             'ADCS pointing control accuracy.', '']
    for d in figures['disturbances']:
        lines.append(f'- disturbance at {d["start_s"]:.2f} s for {d["duration_s"]:.2f} s: peak '
                     f'error after it {d["peak_error_deg"]} deg (within 0.015: '
                     f'{d["within_total_budget"]})')
    for s in figures['steps']:
        lines.append(f'- step of {s["size_deg"]:.4f} deg on {s["axis"]} at {s["time_s"]:.2f} s: '
                     f'rise {s.get("rise_time_s")} s, overshoot {s.get("overshoot_percent")} %, '
                     f'settling (5 %) {s.get("settling_time_s")} s, offset '
                     f'{s.get("steady_state_offset_deg")} deg')
    for name, r in figures.get('reflectors', {}).items():
        lines.append(f'- beam deviation from the {name} modes (K_V xi): peak '
                     f'{r["peak_deviation_deg"]:.2e} deg (budget 0.001: {r["within_0_001_deg"]})')
    if 'frequency_response' in figures:
        fr = figures['frequency_response']
        lines += ['', f'## Frequency response {fr["response"]} / {fr["excitation"]}', '',
                  'resonances [rad/s]: ' + ', '.join(f'{w:.4f}' for w in fr['resonances_rad_s']),
                  'anti-resonances [rad/s]: ' + ', '.join(f'{w:.4f}'
                                                          for w in fr['anti_resonances_rad_s'])]
    return '\n'.join(lines) + '\n'


def plots(data: dict, out: Path) -> list[str]:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    written = []
    f, psd = data['psd']
    figure, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy(f[1:], np.maximum(psd[1:], 1e-30))
    ax.set_xlabel('frequency [Hz]')
    ax.set_ylabel('PSD of |pointing error| [deg^2/Hz]')
    ax.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(out / 'pointing_psd.png', dpi=110)
    plt.close(figure)
    written.append('pointing_psd.png')
    if 'mode_psd' in data:
        f_m, psd_m = data['mode_psd']
        figure, ax = plt.subplots(figsize=(7, 4))
        for i, label in enumerate(data['mode_labels']):
            ax.semilogy(f_m[1:], np.maximum(psd_m[1:, i], 1e-30), lw=0.8, label=label)
        ax.set_xlabel('frequency [Hz]')
        ax.set_ylabel('PSD [kg m^2/Hz]')
        ax.legend(fontsize=6, ncol=2)
        ax.grid(True, alpha=0.3)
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
                        help='plant file of the run: adds each reflector\'s share '
                        'of the pointing error (K_V xi) against the 0.001 deg budget')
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
        data = window(load(bag, args.namespace, extra), args.start, args.end, bag)
        figures = analyse(data, args.excitation, args.response, args.plant)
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


if __name__ == '__main__':
    sys.exit(main())
