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

from apcs_common.cliargs import entry_point, existing_file, finite_float, output_folder, \
    positive_float

MAX_STEPS = 10_000_000      # --duration / --dt: beyond, a run of hours (or memory) is refused


def plot(linear, nonlinear, path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    import numpy as np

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


@entry_point('apcs-plant-response')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-plant-response', description=__doc__.split('\n')[0])
    parser.add_argument('plant', type=existing_file(), help='plant file (YAML)')
    parser.add_argument('--out', type=output_folder, default='out/response',
                        help='output folder')
    parser.add_argument('--torque', nargs=3, type=finite_float, default=[1.0, 0.0, 0.0],
                        metavar=('TX', 'TY', 'TZ'), help='body torque [N m] (default 1 0 0)')
    parser.add_argument('--pulse', type=positive_float, default=0.4,
                        help='pulse length [s], at least --dt')
    parser.add_argument('--duration', type=positive_float, default=60.0,
                        help=f'simulated time [s], at most {MAX_STEPS:,} steps of --dt')
    parser.add_argument('--dt', type=positive_float, default=1e-3, help='integration step [s]')
    parser.add_argument('--linear-only', action='store_true', help='skip the nonlinear model')
    args = parser.parse_args(argv)
    if args.pulse < args.dt:
        parser.error(f'argument --pulse: {args.pulse:g} s is shorter than --dt {args.dt:g} s: '
                     'the torque would never be applied')
    if args.duration < args.dt:
        parser.error(f'argument --duration: {args.duration:g} s is shorter than --dt '
                     f'{args.dt:g} s')
    if args.duration / args.dt > MAX_STEPS:
        parser.error(f'argument --duration: {args.duration:g} s at --dt {args.dt:g} s is '
                     f'{args.duration / args.dt:.3g} steps; expected at most {MAX_STEPS:,}')
    import numpy as np

    from ..errors import ApcsError
    from ..plant import Plant
    from ..simulate import summarise, torque_pulse_response
    out = args.out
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
