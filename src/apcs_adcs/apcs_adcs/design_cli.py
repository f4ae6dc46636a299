"""``apcs-adcs-design``: margins, Table 3 gain changes and closed-loop figures of the ADCS
(the design is ``design.py``, the figures ``plots.py``; this module is the command line of
both, so that neither imports the other)."""

from __future__ import annotations

import argparse
import json
import sys

from apcs_common.cliargs import entry_point, existing_file, output_file, output_folder


@entry_point('apcs-adcs-design')
def main(argv: list[str] | None = None) -> int:
    # NumPy and SciPy load here, where a Ctrl-C is entry_point's one line
    from apcs_dynamics.errors import ApcsError as DynamicsError

    from .design import (DEFAULT_PARAMS, DEFAULT_PLANT, design_params, load_plant_data,
                         markdown, plant_from_data, report)
    from .errors import ApcsError
    from .params import load_params_file
    from .plots import plot_loops, plot_responses, plot_table3
    parser = argparse.ArgumentParser(
        prog='apcs-adcs-design',
        description='Margins, Table 3 gain changes and closed-loop figures of the ADCS.')
    parser.add_argument('--plant', type=existing_file(), default=DEFAULT_PLANT,
                        help='plant file (a path or package://<pkg>/<path>; default %(default)s)')
    parser.add_argument('--params', type=existing_file(), default=DEFAULT_PARAMS,
                        help='ADCS parameter file, ROS 2 params format (a path or '
                        'package://<pkg>/<path>; default %(default)s)')
    parser.add_argument('--design', action='store_true',
                        help='use the gains design_params() computes for the plant instead')
    parser.add_argument('--json', type=output_file('.json', make_folders=True),
                        help='also write the report as JSON here (a .json file)')
    parser.add_argument('--plot', type=output_folder,
                        help='write loop.png, table3.png and responses.png here')
    parser.add_argument('--no-table3', action='store_true')
    parser.add_argument('--no-performance', action='store_true')
    args = parser.parse_args(argv)
    try:
        if args.design:
            params = design_params(plant_from_data(load_plant_data(args.plant), args.plant))
        else:
            params = load_params_file(args.params)
        rep = report(args.plant, params, not args.no_table3, not args.no_performance)
    except (ApcsError, DynamicsError) as exc:
        print(f'apcs-adcs-design: error: {exc}', file=sys.stderr)
        return 2
    print(markdown(rep))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rep, indent=2, default=float), encoding='utf-8')
    if args.plot:
        args.plot.mkdir(parents=True, exist_ok=True)
        data = load_plant_data(args.plant)
        plant = plant_from_data(data, args.plant)
        plot_loops(plant, params, args.plot / 'loop.png')
        plot_table3(data, params, args.plot / 'table3.png')
        plot_responses(plant, params, args.plot / 'responses.png')
    return 0


if __name__ == '__main__':
    sys.exit(main())
