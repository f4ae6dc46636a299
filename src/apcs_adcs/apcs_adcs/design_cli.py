"""``apcs-adcs-design``: margins, Table 3 gain changes and closed-loop figures of the ADCS
(the design is ``design.py``, the figures ``plots.py``; this module is the command line of
both, so that neither imports the other)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from apcs_common.resources import locate

from .design import (DEFAULT_PARAMS, DEFAULT_PLANT, design_params, load_plant_data, markdown,
                     plant_from_data, report)
from .errors import ApcsError
from .params import load_params_file
from .plots import plot_loops, plot_responses, plot_table3


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='apcs-adcs-design',
        description='Margins, Table 3 gain changes and closed-loop figures of the ADCS.')
    parser.add_argument('--plant', default=DEFAULT_PLANT,
                        help='plant file (a path or package://<pkg>/<path>; default %(default)s)')
    parser.add_argument('--params', default=DEFAULT_PARAMS,
                        help='ADCS parameter file, ROS 2 params format (a path or '
                        'package://<pkg>/<path>; default %(default)s)')
    parser.add_argument('--design', action='store_true',
                        help='use the gains design_params() computes for the plant instead')
    parser.add_argument('--json', type=Path, help='also write the report as JSON here')
    parser.add_argument('--plot', type=Path,
                        help='write loop.png, table3.png and responses.png here')
    parser.add_argument('--no-table3', action='store_true')
    parser.add_argument('--no-performance', action='store_true')
    args = parser.parse_args(argv)
    from apcs_dynamics.errors import ApcsError as DynamicsError
    try:
        args.plant, args.params = locate(args.plant), locate(args.params)
        if args.design:
            params = design_params(plant_from_data(load_plant_data(args.plant), args.plant))
        else:
            params = load_params_file(args.params)
        rep = report(args.plant, params, not args.no_table3, not args.no_performance)
    except (ApcsError, DynamicsError) as exc:
        print(f'apcs-adcs-design: {exc}', file=sys.stderr)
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
