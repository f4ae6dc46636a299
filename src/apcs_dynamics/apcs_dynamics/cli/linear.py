"""apcs-linear: poles, zeros and frequency response of one channel of a plant.

    apcs-linear PLANT.yaml --input T_ctrl.z --output theta.z --json [--bode bode.png]

prints a JSON object with ``poles`` and ``zeros`` (complex numbers as [re, im], rad/s), the
high-frequency ``gain``, the undamped natural frequencies of the structure, and the channel
names. ``--list`` prints the input and output channel names.
"""

from __future__ import annotations

import argparse
import json
import sys

from apcs_common.cliargs import PLOT_EXTENSIONS, entry_point, existing_file, output_file, \
    positive_float


def _pairs(values) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in values]


@entry_point('apcs-linear')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-linear', description=__doc__.split('\n')[0])
    parser.add_argument('plant', type=existing_file(), help='plant file (YAML)')
    parser.add_argument('--input', help='input channel, e.g. T_ctrl.z or T_AS.apm_az')
    parser.add_argument('--output', help='output channel, e.g. theta.z or beam.x')
    parser.add_argument('--json', action='store_true', help='print JSON (default: text)')
    parser.add_argument('--minimal', action='store_true',
                        help='cancel coinciding pole-zero pairs (uncontrollable/unobservable)')
    parser.add_argument('--bode', metavar='PNG', type=output_file(*PLOT_EXTENSIONS),
                        help='write a Bode plot to this file (.png, .pdf, .svg, ...)')
    parser.add_argument('--omega', nargs=2, type=positive_float, metavar=('MIN', 'MAX'),
                        default=None, help='Bode frequency range [rad/s], 0 < MIN < MAX')
    parser.add_argument('--list', action='store_true', help='list channel names and exit')
    args = parser.parse_args(argv)
    if args.omega is not None:
        if args.bode is None:
            parser.error('argument --omega: is the range of --bode, which is not given')
        if not args.omega[0] < args.omega[1]:
            parser.error(f'argument --omega: {args.omega[0]:g} {args.omega[1]:g}: expected '
                         'MIN < MAX')
    if not args.list and (not args.input or not args.output):
        parser.error('--input and --output are required (see --list)')
    import numpy as np

    from ..analysis import natural_frequencies, plot_bode, pole_zero
    from ..errors import ApcsError
    from ..plant import Plant
    try:
        plant = Plant.from_file(args.plant)
        system = plant.linear
        if args.list:
            print('inputs: ' + ' '.join(system.inputs.names))
            print('outputs: ' + ' '.join(system.outputs.names))
            return 0
        siso = system.siso(args.input, args.output)
        result = pole_zero(siso, minimal=args.minimal)
        frequencies = natural_frequencies(plant.assembly)
        if args.bode:
            if args.omega:
                omega = np.logspace(np.log10(args.omega[0]), np.log10(args.omega[1]), 800)
            else:
                nonzero = np.abs(np.concatenate([result.poles, result.zeros]))
                nonzero = nonzero[nonzero > 1e-9]
                low, high = (nonzero.min(), nonzero.max()) if nonzero.size else (0.1, 10.0)
                omega = np.logspace(np.log10(low / 10), np.log10(high * 10), 800)
            plot_bode(siso, omega, args.bode,
                      title=f'{plant.params.name}: {args.output} / {args.input}')
    except ApcsError as exc:
        print(f'apcs-linear: error: {exc}', file=sys.stderr)
        return 2
    report = {
        'plant': plant.params.name, 'input': args.input, 'output': args.output,
        'poles': _pairs(result.poles), 'zeros': _pairs(result.zeros), 'gain': result.gain,
        'natural_frequencies': [float(w) for w in frequencies], 'units': 'rad/s',
        'minimal': args.minimal,
    }
    if args.bode:
        report['bode'] = str(args.bode)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(f'{plant.params.name}: {args.output} / {args.input}')
        print('poles [rad/s]: ' + ', '.join(f'{p:.6g}' for p in result.poles))
        print('zeros [rad/s]: ' + ', '.join(f'{z:.6g}' for z in result.zeros))
        print(f'gain: {result.gain:.6g}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
