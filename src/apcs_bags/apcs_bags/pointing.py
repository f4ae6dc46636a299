"""Pointing figures of a recorded run (no ROS): beam error against the command and the budget.

    apcs-pointing BAG [--json] [--out DIR]

The pointing error is truth/beam minus adcs/command (the beam's deviation from where it was
commanded to point), in degrees. Figures: peak and RMS of |error| over the run and after each
disturbance pulse, against the paper's 0.015 deg total budget; for each step of adcs/command,
the settling time (error within 5 % of the step, or 1e-4 deg if larger, for good, until the
next step or disturbance).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np

from apcs_common import fmt
from apcs_common.cliargs import entry_point, output_folder, ros_namespace
from apcs_common.errors import ApcsError

from .bag import BagError, read_messages
from .budget import PAPER_DEG

BUDGET_DEG = PAPER_DEG['total']     # paper: total antenna pointing accuracy
ADCS_DEG = PAPER_DEG['adcs_control']  # paper: ADCS pointing control accuracy
SETTLE_FRACTION = 0.05
SETTLE_FLOOR_DEG = 1e-4


class Series(NamedTuple):
    time: np.ndarray      # [s]
    values: np.ndarray    # (n, k)


def load_series(bag: str | Path, namespace: str = '/apcs') -> dict[str, Series]:
    """truth/beam (x, y), adcs/command (x, y), disturbance/torque (x, y, z) as arrays."""
    wanted = {f'{namespace}/truth/beam': 'beam', f'{namespace}/adcs/command': 'command',
              f'{namespace}/disturbance/torque': 'disturbance'}
    rows: dict[str, list] = {name: [] for name in wanted.values()}
    for topic, _, msg in read_messages(bag, list(wanted)):
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        v = msg.vector
        rows[wanted[topic]].append((t, v.x, v.y, v.z))
    if not rows['beam']:
        raise BagError(f'{bag}: no {namespace}/truth/beam messages; expected a recorded run')
    series = {}
    for name, data in rows.items():
        array = np.array(data, dtype=float).reshape(-1, 4)
        order = np.argsort(array[:, 0], kind='stable')
        array = array[order]
        width = 3 if name == 'disturbance' else 2
        series[name] = Series(array[:, 0], array[:, 1:1 + width])
    return series


def _held(series: Series, time: np.ndarray) -> np.ndarray:
    """Zero-order-hold resampling of a command series at ``time`` (zero before it starts)."""
    if series.time.size == 0:
        return np.zeros((time.size, series.values.shape[1]))
    index = np.searchsorted(series.time, time, side='right') - 1
    out = series.values[np.clip(index, 0, None)].copy()
    out[index < 0] = 0.0
    return out


def _pulses(series: Series) -> list[tuple[float, float]]:
    """(start, end) of every interval where the disturbance is non-zero."""
    active = np.linalg.norm(series.values, axis=1) > 0 if series.time.size else np.zeros(0, bool)
    edges = np.flatnonzero(np.diff(active.astype(int)))
    starts = [series.time[i + 1] for i in edges if not active[i]]
    ends = [series.time[i + 1] for i in edges if active[i]]
    if active.size and active[0]:
        starts.insert(0, series.time[0])
    if len(ends) < len(starts):
        ends.append(series.time[-1])
    return list(zip(starts, ends))


def _steps(series: Series) -> list[tuple[float, np.ndarray]]:
    """(time, new value) of every change of the command."""
    if series.time.size == 0:
        return []
    changes = np.flatnonzero(np.any(np.diff(series.values, axis=0) != 0, axis=1))
    steps = [(series.time[i + 1], series.values[i + 1] - series.values[i]) for i in changes]
    if np.any(series.values[0] != 0):
        steps.insert(0, (series.time[0], series.values[0]))
    return steps


def pointing_figures(series: dict[str, Series]) -> dict:
    beam = series['beam']
    command = _held(series['command'], beam.time)
    error = np.degrees(beam.values - command)
    magnitude = np.linalg.norm(error, axis=1)
    figures = {
        'duration_s': float(beam.time[-1] - beam.time[0]),
        'samples': int(beam.time.size),
        'tick_s': float(np.median(np.diff(beam.time))) if beam.time.size > 1 else None,
        'budget_deg': BUDGET_DEG,
        'peak_error_deg': float(magnitude.max()),
        'rms_error_deg': float(np.sqrt(np.mean(magnitude ** 2))),
        'within_budget': bool(magnitude.max() <= BUDGET_DEG),
        'disturbances': [],
        'steps': [],
    }
    pulses = _pulses(series['disturbance'])
    steps = _steps(series['command'])
    for start, end in pulses:
        # from the pulse to the next step command (or the end): the disturbance's own effect
        later = [when for when, _ in steps if when > start] + [s for s, _ in pulses if s > start]
        after = (beam.time >= start) & (beam.time < (min(later) if later else np.inf))
        figures['disturbances'].append({
            'start_s': float(start), 'duration_s': float(end - start),
            'peak_error_deg': float(magnitude[after].max()) if after.any() else None,
            'within_budget': bool(magnitude[after].max() <= BUDGET_DEG) if after.any() else None})
    for when, size in steps:
        size_deg = float(np.degrees(np.linalg.norm(size)))
        tolerance = max(SETTLE_FRACTION * size_deg, SETTLE_FLOOR_DEG)
        # until the next event (another step or a disturbance pulse), which starts a new story
        later = [t for t in [w for w, _ in steps] + [start for start, _ in pulses] if t > when]
        after = (beam.time >= when) & (beam.time < (min(later) if later else np.inf))
        outside = np.flatnonzero(after & (magnitude > tolerance))
        last = np.flatnonzero(after)[-1] if after.any() else -1
        if not outside.size:
            settled_at = when
        elif outside[-1] < last:
            settled_at = beam.time[outside[-1] + 1]
        else:
            settled_at = None                     # still outside at the end of its window
        figures['steps'].append({
            'time_s': float(when), 'size_deg': size_deg, 'tolerance_deg': tolerance,
            'settling_time_s': None if settled_at is None else float(settled_at - when),
            'settled': settled_at is not None})
    return figures


def report(figures: dict) -> str:
    """The figures as text, numbers written by ``apcs_common.fmt`` (to the 0.01 s tick)."""
    tick = figures.get('tick_s')
    lines = [f'pointing error (truth/beam - adcs/command) over '
             f'{fmt.seconds(figures["duration_s"], tick)}:',
             f'  whole run, command step transients included: peak '
             f'{fmt.deg(figures["peak_error_deg"])}, RMS {fmt.deg(figures["rms_error_deg"])}']
    for d in figures['disturbances']:
        if d['peak_error_deg'] is None:
            lines.append(f'  disturbance at {fmt.seconds(d["start_s"], tick)}: no beam sample '
                         'after it')
            continue
        lines.append(f'  disturbance at {fmt.seconds(d["start_s"], tick)} for '
                     f'{fmt.seconds(d["duration_s"], tick)}: peak error after it '
                     f'{fmt.deg(d["peak_error_deg"])} ({fmt.deg(figures["budget_deg"])} total '
                     f'budget: {fmt.verdict(d["within_budget"])})')
    for s in figures['steps']:
        settle = ('not settled' if s['settling_time_s'] is None else
                  f'settled within {fmt.deg(s["tolerance_deg"], 2)} after '
                  f'{fmt.seconds(s["settling_time_s"], tick)}')
        lines.append(f'  command step of {fmt.deg(s["size_deg"])} at '
                     f'{fmt.seconds(s["time_s"], tick)}: {settle}')
    return '\n'.join(lines)


def plot(series: dict[str, Series], path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    beam = series['beam']
    command = _held(series['command'], beam.time)
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for i, axis in enumerate('xy'):
        top.plot(beam.time, np.degrees(beam.values[:, i]), label=f'beam.{axis}')
        top.plot(beam.time, np.degrees(command[:, i]), '--', label=f'command.{axis}')
    top.set_ylabel('angle [deg]')
    error = np.linalg.norm(np.degrees(beam.values - command), axis=1)
    bottom.semilogy(beam.time, np.maximum(error, 1e-9), label='|error|')
    bottom.axhline(BUDGET_DEG, color='r', ls=':', label=f'{fmt.deg(BUDGET_DEG)} total budget')
    bottom.axhline(ADCS_DEG, color='m', ls='--',
                   label=f'{fmt.deg(ADCS_DEG)} ADCS accuracy budget')
    bottom.set_ylabel('pointing error [deg]')
    bottom.set_xlabel('time [s]')
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


@entry_point('apcs-pointing')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-pointing', description=__doc__.split('\n')[0])
    parser.add_argument('bag', help='bag folder')
    parser.add_argument('--namespace', type=ros_namespace, default='/apcs')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    parser.add_argument('--out', type=output_folder,
                        help='folder for pointing.json, pointing.md and pointing.png')
    args = parser.parse_args(argv)
    try:
        series = load_series(args.bag, args.namespace.rstrip('/'))   # '/': the root
        figures = pointing_figures(series)
    except (ApcsError, OSError) as exc:
        print(f'apcs-pointing: error: {exc}', file=sys.stderr)
        return 2
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / 'pointing.json').write_text(json.dumps(figures, indent=2) + '\n')
        (out / 'pointing.md').write_text('```\n' + report(figures) + '\n```\n')
        plot(series, out / 'pointing.png')
    print(json.dumps(figures, indent=2) if args.json else report(figures))
    return 0


if __name__ == '__main__':
    sys.exit(main())
