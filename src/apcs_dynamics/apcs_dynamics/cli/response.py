"""apcs-plant-response: a plant's open-loop response to a body torque pulse.

    apcs-plant-response PLANT.yaml --out DIR [--torque 1 0 0] [--pulse 0.4] [--duration 60]

Simulates the linear model (exact ZOH) and the nonlinear model (RK4) from rest, prints a
short summary, and writes DIR/summary.json and DIR/response.png.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from ..errors import ApcsError
from ..plant import Plant
from ..simulate import Response, summarise, torque_pulse_response


def plot(linear: Response, nonlinear: Response | None, path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 10))
    for i, axis in enumerate('xyz'):
        axes[0].plot(linear.time, np.degrees(linear.theta[:, i]), label=f'theta.{axis} linear')
        axes[1].plot(linear.time, np.degrees(linear.omega[:, i]), label=f'omega.{axis}')
    if nonlinear is not None:
        for i, axis in enumerate('xyz'):
            axes[0].plot(nonlinear.time, np.degrees(nonlinear.theta[:, i]), '--',
                         label=f'theta.{axis} nonlinear')
    axes[0].set_ylabel('attitude [deg]')
    axes[1].set_ylabel('rate [deg/s]')
    for name, values in linear.modes.items():
        for k in range(values.shape[1]):
            axes[2].plot(linear.time, values[:, k], lw=0.8, label=f'{name}.{k}')
    axes[2].set_ylabel('modal coord. [kg^0.5 m]')
    for i, axis in enumerate('xy'):
        axes[3].plot(linear.time, np.degrees(linear.beam[:, i]), label=f'beam.{axis}')
    axes[3].set_ylabel('beam error [deg]')
    axes[3].set_xlabel('time [s]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=3, loc='upper left')
    axes[0].set_title(title)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-plant-response', description=__doc__.split('\n')[0])
    parser.add_argument('plant', help='plant file (YAML)')
    parser.add_argument('--out', default='out/response', help='output folder')
    parser.add_argument('--torque', nargs=3, type=float, default=[1.0, 0.0, 0.0],
                        metavar=('TX', 'TY', 'TZ'), help='body torque [N m] (default 1 0 0)')
    parser.add_argument('--pulse', type=float, default=0.4, help='pulse length [s]')
    parser.add_argument('--duration', type=float, default=60.0, help='simulated time [s]')
    parser.add_argument('--dt', type=float, default=1e-3, help='integration step [s]')
    parser.add_argument('--linear-only', action='store_true', help='skip the nonlinear model')
    args = parser.parse_args(argv)
    out = Path(args.out)
    try:
        plant = Plant.from_file(args.plant)
        start = time.perf_counter()
        linear = torque_pulse_response(plant, np.array(args.torque), args.pulse, args.duration,
                                       args.dt)
        nonlinear = None
        if not args.linear_only and plant.assembly.rotation_axes == (0, 1, 2):
            nonlinear = torque_pulse_response(plant, np.array(args.torque), args.pulse,
                                              args.duration, args.dt, nonlinear=True)
        elapsed = time.perf_counter() - start
    except ApcsError as exc:
        print(f'apcs-plant-response: error: {exc}', file=sys.stderr)
        return 2
    summary = {'plant': plant.params.name, 'torque_N_m': args.torque, 'pulse_s': args.pulse,
               'dt_s': args.dt, 'linear': summarise(linear), 'wall_time_s': elapsed}
    if nonlinear is not None:
        summary['nonlinear'] = summarise(nonlinear)
        summary['max_linear_minus_nonlinear_attitude_deg'] = float(np.degrees(
            np.max(np.abs(linear.theta - nonlinear.theta))))
    out.mkdir(parents=True, exist_ok=True)
    (out / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    plot(linear, nonlinear, out / 'response.png',
         f'{plant.params.name}: {args.torque} N m for {args.pulse} s')
    lin = summary['linear']
    print(f'{plant.params.name}: body torque {args.torque} N m for {args.pulse} s, '
          f'{args.duration:g} s simulated at dt {args.dt:g} s ({elapsed:.1f} s wall)')
    print('  peak rate [deg/s]: ' + ', '.join(
        f'{k} {np.degrees(v):.4g}' for k, v in lin['peak_rate_rad_s'].items()))
    print('  attitude at end [deg]: ' + ', '.join(
        f'{k} {v:.4g}' for k, v in lin['final_attitude_deg'].items()))
    print('  peak beam error [deg]: ' + ', '.join(
        f'{k} {v:.4g}' for k, v in lin['peak_beam_error_deg'].items()))
    for name, value in lin['peak_modal_coordinate'].items():
        print(f'  peak |xi| {name}: {value:.4g} kg^0.5 m')
    if nonlinear is not None:
        print(f'  linear vs nonlinear attitude: max difference '
              f'{summary["max_linear_minus_nonlinear_attitude_deg"]:.3g} deg')
    print(f'  wrote {out / "summary.json"} and {out / "response.png"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
