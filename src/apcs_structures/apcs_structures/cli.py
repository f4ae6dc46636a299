"""apcs-fe: bring FE modal data into apcs plant files, and take apcs appendages to NASA 42.

    apcs-fe import-ccx JOB --origin X Y Z --name NAME [--kind reflector] [--damping 0.005]
                       [--body-origin X Y Z] [--dcm 9 numbers] [--out appendage.yaml]
    apcs-fe import-nastran DECK.bdf RESULTS.op2 --interface GRID[,GRID...] --origin X Y Z
                       --name NAME [--mass MGG.op4] [--modes N] [--max-frequency HZ]
                       [--mass-fraction F] [--damping 0.005] [--tip GRID]
                       [--shapes-out shapes.npz] [--out appendage.yaml]
    apcs-fe import-flex42 FLEX --origin X Y Z --name NAME [--mass M] [--nodes NODEFILE]
                       [--node-mass-matrix M.npy] [--out appendage.yaml]
    apcs-fe export-flex42 PLANT.yaml --appendage NAME --out Flex_NAME.txt

``import-*`` print (or write) a plant-file ``appendages`` entry (docs/PLANT_FILE.md) whose P
and H are computed by the import about the origin named with ``--origin`` (FE coordinates);
``--body-origin`` and ``--dcm`` place that origin and the FE axes in the body frame (R and
C_A^S of Eq. 16; default: C = identity, and R = C times ``--origin``, i.e. the FE origin at
the body origin). Every value's ``source`` names the file it came from. ``export-flex42`` writes a 42 Flex file of one appendage of a plant
file (Pf = Omega_AT, Hf = Omega_AR about the body origin; use REFPT_JOINT in 42).

Bad input exits with status 2 and one line that names the file, the value and what was
expected.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from apcs_common.cliargs import entry_point, existing_file, finite_float, float_in, \
    non_empty, output_file, positive_float, positive_int

# NumPy, PyYAML and the readers load in main, where a Ctrl-C is entry_point's one line

KINDS = ('reflector', 'paddle', 'generic')
DAMPING = float_in(0.0, 1.0, high_open=True)        # a modal damping ratio [1]


def _vector(values, what: str, size: int):
    import numpy as np

    from .errors import ParameterError
    array = np.asarray(values, dtype=float)
    if array.size != size or not np.all(np.isfinite(array)):
        raise ParameterError(f'{what}: got {values}, expected {size} finite numbers')
    return array


def _dcm(values):
    import numpy as np

    from .errors import ParameterError
    if values is None:
        return np.eye(3)
    dcm = _vector(values, '--dcm', 9).reshape(3, 3)
    error = np.abs(dcm.T @ dcm - np.eye(3)).max()
    if error > 1e-6 or np.linalg.det(dcm) < 0:
        raise ParameterError(f'--dcm {values}: not a rotation matrix (|C^T C - I| = {error:.2e},'
                             f' det {np.linalg.det(dcm):.3f}); expected a proper orthonormal '
                             '3 x 3 matrix, row by row')
    return dcm


def _body_origin(args, origin, dcm):
    """R of Eq. 16: --body-origin, else O_A seen from an FE origin at the body origin."""
    if args.body_origin is None:
        return dcm @ origin
    return _vector(args.body_origin, '--body-origin', 3)


def _load_matrix(path: Path):
    import numpy as np

    from .errors import ParameterError
    try:
        matrix = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise ParameterError(f'--node-mass-matrix {path}: cannot read a .npy array ({exc})') \
            from None
    if not isinstance(matrix, np.ndarray) or matrix.ndim != 2 or \
            matrix.shape[0] != matrix.shape[1] or matrix.dtype.kind not in 'fiu':
        raise ParameterError(f'--node-mass-matrix {path}: expected a square matrix of numbers, '
                             f'got {getattr(matrix, "dtype", type(matrix))} of shape '
                             f'{getattr(matrix, "shape", "?")}')
    if not np.all(np.isfinite(matrix)):
        raise ParameterError(f'--node-mass-matrix {path}: holds NaN or inf values')
    return matrix


def appendage_yaml(modal_set, kind: str, origin_B, dcm_BA, source: str) -> str:
    import yaml
    entry = modal_set.appendage_mapping(modal_set.name, kind, origin_B, dcm_BA, source)
    text = yaml.safe_dump({'appendages': [entry]}, sort_keys=False, width=99)
    return (f'# apcs-fe: {modal_set.mode_count} interface-fixed modes of {modal_set.name!r}, '
            f'P and H about O_A = {modal_set.origin.tolist()} (FE coordinates)\n# from '
            f'{source}\n{text}')


def _emit(text: str, out: Path | None) -> None:
    if out is None:
        sys.stdout.write(text)
    else:
        out.write_text(text)
        print(f'apcs-fe: wrote {out}', file=sys.stderr)


def import_ccx(args) -> int:
    from .calculix import import_calculix
    origin = _vector(args.origin, '--origin', 3)
    dcm = _dcm(args.dcm)
    modal = import_calculix(args.job, origin, args.name, damping=args.damping)
    body_origin = _body_origin(args, origin, dcm)
    _emit(appendage_yaml(modal, args.kind, body_origin, dcm,
                         f'CalculiX job {args.job} (apcs-fe import-ccx)'), args.out)
    return 0


def _grid_list(text: str) -> list[int]:
    from .errors import ParameterError
    try:
        grids = [int(part) for part in text.split(',') if part.strip()]
    except ValueError:
        raise ParameterError(f'--interface {text!r}: expected grid IDs separated by commas '
                             '(e.g. 1,2,3)') from None
    if not grids or any(g <= 0 for g in grids):
        raise ParameterError(f'--interface {text!r}: expected one or more positive grid IDs')
    return grids


def _boom_yaml(result, tip: int, origin_B, dcm_BA, source: str) -> str:
    import numpy as np
    import yaml

    from .nastran import grid_shapes
    ms = result.modal_set
    position, translation, rotation = grid_shapes(result, tip)
    entry = ms.appendage_mapping(ms.name, 'generic', origin_B, dcm_BA, source)
    boom = {key: entry[key] for key in ('origin', 'dcm_BA', 'frequencies', 'damping', 'P', 'H')}

    def q(value, unit, what):
        return {'value': np.asarray(value, dtype=float).tolist(), 'unit': unit,
                'source': f'{what}; {source}'}
    boom['tip_position'] = q(position, 'm', f'drive centre: grid {tip} from the boom root')
    boom['tip_translation'] = q(translation, 'kg^-0.5', f'Phi_AS: grid {tip} translation')
    boom['tip_rotation'] = q(rotation, 'kg^-0.5 m^-1', f"Phi'_AS: grid {tip} rotation")
    text = yaml.safe_dump({'subreflector': {'boom': boom}}, sort_keys=False, width=99)
    return (f'# apcs-fe: {ms.mode_count} interface-fixed modes of the boom {ms.name!r}, P and H '
            f'about its root {ms.origin.tolist()} (FE coordinates), drive centre grid {tip}\n'
            f'# the subreflector section\'s other keys (name, axes, mass, ...) are yours to add'
            f'\n# from {source}\n{text}')


def import_nastran(args) -> int:
    import numpy as np

    from .nastran import import_nastran as run_import
    origin = _vector(args.origin, '--origin', 3)
    dcm = _dcm(args.dcm)
    damping = 0.005 if args.damping is None else args.damping
    result = run_import(args.deck, args.op2, _grid_list(args.interface), origin, args.name,
                        damping=damping, mass=args.mass, count=args.modes,
                        max_frequency=args.max_frequency, mass_fraction=args.mass_fraction)
    sys.stderr.write(result.report())
    default = ' (the default: NASTRAN modes carry none)' if args.damping is None else ''
    sys.stderr.write(f'  damping {damping:g} for every mode{default}\n')
    body_origin = _body_origin(args, origin, dcm)
    from apcs_dynamics.modal import ModalMomenta, coupling_coefficients
    ms = result.modal_set
    omega_at, omega_ar = coupling_coefficients(ModalMomenta(ms.P, ms.H), dcm, body_origin)
    sys.stderr.write(f'  body frame (R = {body_origin.tolist()} m): |Omega_AT| per mode '
                     f'{np.array2string(np.linalg.norm(omega_at, axis=0), precision=4)} '
                     f'kg^0.5, |Omega_AR| {np.array2string(np.linalg.norm(omega_ar, axis=0), precision=4)}'
                     ' kg^0.5 m (Eq. 16, about the body origin)\n')
    source = f'NASTRAN {args.deck}, {args.op2} (apcs-fe import-nastran)'
    if args.shapes_out is not None:
        np.savez(args.shapes_out, grid_ids=result.grid_ids, nodes=ms.nodes - ms.origin,
                 shapes=ms.shapes, frequencies=ms.frequencies,
                 mass_matrix=ms.mass_matrix)
        print(f'apcs-fe: wrote {args.shapes_out}: grid_ids (N,), nodes (N, 3) about O_A [m], '
              f'shapes (6N, {ms.mode_count}) mass-normalised (ux uy uz rx ry rz per grid, '
              'basic axes), frequencies [rad/s], mass_matrix (6N, 6N)', file=sys.stderr)
    if args.tip is not None:
        text = _boom_yaml(result, args.tip, body_origin, dcm, source)
    else:
        text = appendage_yaml(result.modal_set, args.kind, body_origin, dcm, source)
    _emit(text, args.out)
    return 0


def import_flex42(args) -> int:
    import numpy as np

    from .flex42 import flex42_to_modal_set, read_flex42, read_nodes42
    origin = _vector(args.origin, '--origin', 3)
    nodes = read_nodes42(args.nodes) if args.nodes else None
    model = read_flex42(args.flex, node_count=None if nodes is None else
                        nodes.positions_B.shape[0])
    mass_matrix = _load_matrix(args.node_mass_matrix) if args.node_mass_matrix else None
    dcm = _dcm(args.dcm)
    # a plant-file appendage entry holds the mass alone (the whole spacecraft's inertia is in
    # the body section): the centre of mass defaults to O_A and the inertia to zero
    com = inertia = None
    if args.mass is not None:
        com = origin if args.center_of_mass is None else _vector(args.center_of_mass,
                                                                 '--center-of-mass', 3)
        inertia = np.zeros((3, 3))
    modal = flex42_to_modal_set(model, origin, args.name, mass=args.mass, center_of_mass=com,
                                inertia_cm=inertia,
                                nodes=nodes, node_mass_matrix=mass_matrix,
                                allow_zero_coupling=args.allow_zero_coupling)
    if args.damping is not None:
        from dataclasses import replace
        modal = replace(modal, damping=np.full(modal.mode_count, args.damping))
    body_origin = _body_origin(args, origin, dcm)
    _emit(appendage_yaml(modal, args.kind, body_origin, dcm,
                         f'NASA 42 Flex file {args.flex} (apcs-fe import-flex42)'), args.out)
    return 0


def export_flex42(args) -> int:
    import numpy as np
    from apcs_dynamics.plant import load_plant

    from .errors import ParameterError
    from .flex42 import modal_set_to_flex42, write_flex42
    from .modalset import ModalSet
    plant = load_plant(args.plant)
    app = next((a for a in plant.appendages if a.name == args.appendage), None)
    if app is None:
        names = [a.name for a in plant.appendages]
        raise ParameterError(f'{args.plant}: no appendage {args.appendage!r}; it has {names}')
    origin = np.zeros(3)
    modal = ModalSet(name=app.name, frequencies=app.omega, damping=app.zeta, P=app.momenta.P,
                     H=app.momenta.H, origin=origin, mass=app.mass, center_of_mass=origin,
                     inertia=np.zeros((3, 3)), source=str(args.plant))
    model = modal_set_to_flex42(modal, dcm_BA=app.dcm_BA, origin_B=app.origin_B,
                                description=f'{plant.name} {app.name} (apcs-fe export-flex42)')
    write_flex42(model, args.out)
    print(f'apcs-fe: wrote {args.out}: {app.mode_count} modes of {app.name!r}, Pf = Omega_AT, '
          'Hf = Omega_AR about the body origin (use REFPT_JOINT in the 42 SC file)',
          file=sys.stderr)
    return 0


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog='apcs-fe', description=__doc__.split('\n\n')[0],
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = top.add_subparsers(dest='command', required=True)

    def placement(p):
        p.add_argument('--origin', nargs=3, type=finite_float, required=True,
                       metavar=('X', 'Y', 'Z'),
                       help='O_A, about which H is taken, in FE coordinates [m]')
        p.add_argument('--name', required=True, type=non_empty, help='appendage name')
        p.add_argument('--kind', choices=KINDS, default='generic')
        p.add_argument('--body-origin', nargs=3, type=finite_float, metavar=('X', 'Y', 'Z'),
                       help='R: O_A in the body frame [m] (default: --dcm times --origin, '
                            'the FE origin at the body origin)')
        p.add_argument('--dcm', nargs=9, type=finite_float,
                       help='C_A^S, FE axes to body axes, row by row (default: identity)')
        p.add_argument('--out', type=output_file('.yaml', '.yml'),
                       help='write here instead of standard output (a .yaml file)')

    ccx = sub.add_parser('import-ccx', help='a CalculiX *FREQUENCY job (.dat, .frd, .inp)')
    ccx.add_argument('job', type=Path)
    placement(ccx)
    ccx.add_argument('--damping', type=DAMPING, default=0.005,
                     help='modal damping ratio [1], in [0, 1)')
    ccx.set_defaults(run=import_ccx)

    nastran = sub.add_parser('import-nastran', help='a NASTRAN SOL 103 deck and its OP2')
    nastran.add_argument('deck', type=existing_file(),
                         help='the BDF (bulk data) of the SOL 103 run')
    nastran.add_argument('op2', type=existing_file(),
                         help='its OP2, with the eigenvectors of every grid')
    nastran.add_argument('--interface', required=True, metavar='GRID[,GRID...]',
                         help='grid IDs where the appendage is clamped to the body')
    placement(nastran)
    nastran.add_argument('--mass', type=existing_file(), metavar='MGG.op4',
                         help='binary OUTPUT4 file with MGG (default: the deck\'s masses '
                              'lumped at its grids)')
    nastran.add_argument('--modes', type=positive_int, metavar='N',
                         help='keep the lowest N modes')
    nastran.add_argument('--max-frequency', type=positive_float, metavar='HZ',
                         help='keep the modes at or below HZ')
    nastran.add_argument('--mass-fraction', type=float_in(0.0, 1.0, low_open=True),
                         metavar='F',
                         help='keep the fewest lowest modes that carry F (0..1) of the free '
                              'mass in every translation')
    nastran.add_argument('--damping', type=DAMPING, help='modal damping ratio [1], in [0, 1) '
                         '(default 0.005)')
    nastran.add_argument('--tip', type=positive_int, metavar='GRID',
                         help='write a subreflector boom section, GRID the drive centre')
    nastran.add_argument('--shapes-out', type=output_file('.npz'), metavar='FILE.npz',
                         help='also write the node shapes (for K_V or K_E)')
    nastran.set_defaults(run=import_nastran)

    flex = sub.add_parser('import-flex42', help='a NASA 42 Flex file')
    flex.add_argument('flex', type=existing_file())
    placement(flex)
    flex.add_argument('--mass', type=positive_float, help='appendage mass [kg] (42 keeps it in the SC '
                      'file, not the Flex file)')
    flex.add_argument('--center-of-mass', nargs=3, type=finite_float, metavar=('X', 'Y', 'Z'))
    flex.add_argument('--nodes', type=existing_file(),
                      help="42 Node file (the Flex file's node positions)")
    flex.add_argument('--node-mass-matrix', type=existing_file('.npy'),
                      help='(6N, 6N) FE mass matrix of the nodes, .npy: needed when the Flex '
                           "file's Pf and Hf are zero (42's NASTRAN converter writes zeros)")
    flex.add_argument('--allow-zero-coupling', action='store_true',
                      help='accept Pf = Hf = 0 as P = H = 0 (free-free modes)')
    flex.add_argument('--damping', type=DAMPING,
                      help="override the file's modal damping [1], in [0, 1)")
    flex.set_defaults(run=import_flex42)

    export = sub.add_parser('export-flex42', help='one appendage of a plant file to 42')
    export.add_argument('plant', type=existing_file())
    export.add_argument('--appendage', required=True, type=non_empty)
    export.add_argument('--out', type=output_file(), required=True)
    export.set_defaults(run=export_flex42)
    return top


@entry_point('apcs-fe')
def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    from .errors import FEDataError, ParameterError
    try:
        return args.run(args)
    except (FEDataError, ParameterError, OSError) as exc:
        print(f'apcs-fe: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
