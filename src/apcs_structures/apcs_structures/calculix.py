"""CalculiX (ccx 2.20): decks from frame models, runs, output files, import as a ModalSet.

Two uses (docs/FE.md, section CalculiX):

- validation: ``write_deck`` writes a ``FrameModel`` as a ccx deck (B32R beams, which ccx
  expands into C3D20R bricks), ``run_ccx`` runs it, and the tests compare ccx's modes with
  ``frame.solve_modes``;
- import: ``import_calculix`` turns the .dat (and .frd) of a ccx ``*FREQUENCY`` step that a
  user already has into a ``ModalSet``: frequencies, P from the translation participation
  factors, H from the rotation participation factors moved from the global origin to the
  origin the user names (Eq. 17: H' = H - (r x) P, r = O' - O).

What ccx 2.20 does, found out by running it (tests/test_calculix.py checks each):

- eigenvectors are normalised to unit modal mass (it prints ``U^T*M*U=1.000000`` and writes
  ``1PGM 1.0`` per mode into the .frd); participation factors are phi^T M r, r the rigid-body
  displacement of every (expanded) node, rotations about the global origin;
- ``*EL PRINT ... EMAS, TOTALS=ONLY`` prints, in a frequency step, the set's total mass, its
  centre of gravity and its second moments of mass sum m r r^T (xx, yy, zz, xy, xz, yz)
  about the origin; MASS elements are left out of it;
- ``*ROTARY INERTIA`` is not a ccx 2.20 keyword: the card is skipped with a warning, so
  point masses with rotary inertia are refused (``ignore_rotary_inertia`` to drop it);
- ``*BOUNDARY n, 1, 6`` on a beam node clamps it (translations and rotations); ``n, 1, 3``
  leaves a pin with rigid-body modes at zero frequency;
- PIPE sections exist for B32R only; B31R (C3D8R) locks/hourglasses and is useless.

The readers (``read_dat``, ``read_frd``, ``read_point_masses``) live in ``ccx_files``.

Node and element numbering in the deck: frame node i is ccx node i + 1; nodes inserted along
elements (``subdivisions``) follow, numbered from len(nodes) + 1.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import NamedTuple

import numpy as np

from apcs_dynamics.modal import ModalMomenta, shift_origin

from .ccx_files import (DatResults, FrdResults, MassTotals, read_dat, read_frd,
                        read_point_masses)
from .errors import FEDataError, FEModelError, SolverError
from .frame import FrameModel, Section, validate
from .modalset import ModalSet

INSTALL_HINT = ("scripts/install-ccx installs Debian's calculix-ccx 2.20 "
                "(apt-get install calculix-ccx)")

BEAM_SET = 'BEAMS'

#: beam elements write_deck can use. B32R (C3D20R bricks) is the one to use: PIPE exists for
#: it only, and its participation factors are right. B31 (C3D8I bricks) has good frequencies
#: but ccx 2.20 sums its incompatible-mode DOFs into the participation factors (total
#: effective mass ~7x the model mass), which import_calculix refuses. B31R (C3D8R)
#: hourglasses: not offered.
ELEMENT_TYPES = ('B32R', 'B31')

__all__ = ['CcxRun', 'DatResults', 'ELEMENT_TYPES', 'FrdResults', 'INSTALL_HINT',
           'MassProperties', 'MassTotals', 'find_ccx', 'import_calculix',
           'mass_properties_from_dat', 'read_dat', 'read_frd', 'read_point_masses', 'run_ccx',
           'write_deck']


# ---------------------------------------------------------------------------------------
# records

class MassProperties(NamedTuple):
    """Rigid mass properties: mass [kg], centre of mass (3,) [m], inertia (3, 3) [kg m^2]
    about the origin they are given for."""

    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray


class CcxRun(NamedTuple):
    """Files of one ccx run."""

    dat: Path
    frd: Path | None
    log: Path
    output: str


# ---------------------------------------------------------------------------------------
# deck

def _poisson(material, poisson: float | None, where: str) -> float:
    nu = material.E / (2.0 * material.G) - 1.0 if poisson is None else float(poisson)
    if not -1.0 < nu < 0.5:
        raise FEModelError(
            f'{where}: material {material.name!r}: Poisson ratio {nu:.4g} '
            f'(from G = E/(2(1+nu)) with E = {material.E:.4g} Pa, G = {material.G:.4g} Pa) '
            'is outside (-1, 0.5); ccx takes an isotropic E and nu, so this E and G have no '
            'isotropic material; pass poisson= to choose one (ccx then has G = E/(2(1+nu)))')
    return nu


def _section_card(section: Section, where: str) -> tuple[str, str]:
    """ccx section type and data line. RECT: thickness along local y (ccx 1-direction),
    then along local z, derived from Iz and Iy and checked against dims."""
    area = section.area
    if section.shape == 'rect':
        t_y = float(np.sqrt(12.0 * section.Iz / area))
        t_z = float(np.sqrt(12.0 * section.Iy / area))
        if not np.isclose(t_y * t_z, area, rtol=1e-6) or (
                section.dims and not (np.allclose(sorted(section.dims), sorted((t_y, t_z)),
                                                  rtol=1e-6))):
            raise FEModelError(
                f'{where}: section {section.name!r}: area {area:.6g} m^2, Iy {section.Iy:.6g}'
                f', Iz {section.Iz:.6g} m^4 are not those of a solid rectangle with dims '
                f'{section.dims}; ccx builds the section from its thicknesses')
        return 'RECT', f'{t_y:.9e}, {t_z:.9e}'
    if section.shape == 'pipe':
        if len(section.dims) != 2:
            raise FEModelError(f'{where}: section {section.name!r}: pipe dims {section.dims}, '
                               'expected (r_outer, t)')
        r_o, t = (float(x) for x in section.dims)
        r_i = r_o - t
        a_ref = np.pi * (r_o ** 2 - r_i ** 2)
        i_ref = np.pi / 4.0 * (r_o ** 4 - r_i ** 4)
        if not (0.0 < t <= r_o and np.isclose(area, a_ref, rtol=1e-6)
                and np.isclose(section.Iy, i_ref, rtol=1e-6)
                and np.isclose(section.Iz, i_ref, rtol=1e-6)):
            raise FEModelError(
                f'{where}: section {section.name!r}: area {area:.6g} m^2, Iy {section.Iy:.6g}'
                f', Iz {section.Iz:.6g} m^4 are not those of a pipe r_outer {r_o:g} m, '
                f't {t:g} m (area {a_ref:.6g}, I {i_ref:.6g}); ccx builds the section from '
                'its dims')
        return 'PIPE', f'{r_o:.9e}, {t:.9e}'
    raise FEModelError(
        f'{where}: section {section.name!r} has shape {section.shape!r}; a ccx deck needs '
        "'rect' or 'pipe' (ccx expands beams into bricks of that cross-section; a general "
        'section with only A, I, J cannot be expanded)')


def _local_y(p_i: np.ndarray, p_j: np.ndarray, orientation, where: str) -> np.ndarray:
    axis = p_j - p_i
    length = np.linalg.norm(axis)
    if length <= 0.0:
        raise FEModelError(f'{where}: zero-length element')
    x = axis / length
    v = np.asarray(orientation, dtype=float)
    y = v - (v @ x) * x
    norm = np.linalg.norm(y)
    if norm < 1e-9 * max(np.linalg.norm(v), 1e-300):
        raise FEModelError(f'{where}: orientation {tuple(v)} is parallel to the element axis')
    return y / norm


def _lines(values, per_line: int = 8) -> list[str]:
    values = list(values)
    return [', '.join(str(v) for v in values[k:k + per_line])
            for k in range(0, len(values), per_line)]


def write_deck(model: FrameModel, count: int, path: Path, *, subdivisions: int = 4,
               poisson: float | None = None, ignore_rotary_inertia: bool = False,
               element_type: str = 'B32R') -> Path:
    """Write ``model`` as a CalculiX deck for its ``count`` lowest modes.

    Each frame element becomes ``subdivisions`` B32R elements (3 nodes, quadratic; ccx
    expands them into C3D20R bricks of the RECT or PIPE cross-section). The ccx 1-direction
    of the section is the element's local y (``orientation`` made normal to the axis); the
    RECT thicknesses are those along local y and z. Materials get E and nu = E/(2G) - 1
    (ccx's bricks are isotropic); ``poisson`` overrides nu, and then ccx's shear modulus is
    E/(2(1+poisson)), not the material's G. Point masses become MASS elements; ccx 2.20 has
    no rotary inertia for them, so a point mass with inertia raises unless
    ``ignore_rotary_inertia`` (it is then dropped). ``fixed`` nodes are clamped
    (``*BOUNDARY n, 1, 6``). The step asks for the eigenvalues and participation factors
    (.dat, always printed by ccx), EMAS totals of the beams (.dat) and nodal displacements U
    at the beam nodes (.frd, OUTPUT=2D). ``element_type`` 'B31' is for frequencies only
    (see ELEMENT_TYPES).

    Returns the deck path (ending in .inp).
    """
    path = Path(path)
    if path.suffix != '.inp':
        path = path.with_suffix('.inp')
    where = f'frame model {model.name!r} -> {path}'
    validate(model)
    if count < 1:
        raise FEModelError(f'{where}: mode count {count}, expected >= 1')
    if subdivisions < 1:
        raise FEModelError(f'{where}: subdivisions {subdivisions}, expected >= 1')
    if element_type not in ELEMENT_TYPES:
        raise FEModelError(f'{where}: element_type {element_type!r}, expected one of '
                           f'{ELEMENT_TYPES}')
    quadratic = element_type == 'B32R'
    per = 2 if quadratic else 1   # node steps per ccx element
    nodes = np.asarray(model.nodes, dtype=float)
    if nodes.ndim != 2 or nodes.shape[1] != 3:
        raise FEModelError(f'{where}: nodes have shape {nodes.shape}, expected (N, 3)')
    node_count = nodes.shape[0]
    if not model.fixed:
        raise FEModelError(f'{where}: no fixed nodes; an interface-fixed model is clamped at '
                           'its interface (FrameModel.fixed)')

    out = [f'** apcs_structures.calculix: frame model {model.name!r}, {node_count} nodes, '
           f'{len(model.elements)} elements',
           f'** frame node i is ccx node i+1; {element_type} x {subdivisions} per frame element',
           '*HEADING', f'apcs frame model {model.name}', '*NODE, NSET=NFRAME']
    out += [f'{i + 1}, {x:.12e}, {y:.12e}, {z:.12e}' for i, (x, y, z) in enumerate(nodes)]

    extra_nodes: list[str] = []
    element_cards: list[str] = []
    section_cards: list[str] = []
    materials: dict[int, tuple] = {}   # id(material) -> (ccx name, material, nu)
    next_node = node_count + 1
    next_element = 1
    beam_ids: list[int] = []
    for k, element in enumerate(model.elements):
        ewhere = f'{where}: element {k} ({element.i}-{element.j})'
        for n in (element.i, element.j):
            if not 0 <= n < node_count:
                raise FEModelError(f'{ewhere}: node {n} outside 0..{node_count - 1}')
        p_i, p_j = nodes[element.i], nodes[element.j]
        local_y = _local_y(p_i, p_j, element.orientation, ewhere)
        kind, data = _section_card(element.section, ewhere)
        key = id(element.material)
        if key not in materials:
            nu = _poisson(element.material, poisson, ewhere)
            materials[key] = (f'M{len(materials) + 1}', element.material, nu)
        material_name = materials[key][0]
        if kind == 'PIPE' and not quadratic:
            raise FEModelError(f'{ewhere}: ccx 2.20 has PIPE sections for B32R only')
        chain = [element.i + 1]
        for s in range(1, per * subdivisions):
            p = p_i + (p_j - p_i) * s / (per * subdivisions)
            extra_nodes.append(f'{next_node}, {p[0]:.12e}, {p[1]:.12e}, {p[2]:.12e}')
            chain.append(next_node)
            next_node += 1
        chain.append(element.j + 1)
        set_name = f'E{k + 1}'
        element_cards.append(f'*ELEMENT, TYPE={element_type}, ELSET={set_name}')
        for s in range(subdivisions):
            beam_ids.append(next_element)
            element_cards.append(f'{next_element}, ' + ', '.join(
                str(n) for n in chain[per * s:per * s + per + 1]))
            next_element += 1
        section_cards += [f'*BEAM SECTION, ELSET={set_name}, MATERIAL={material_name}, '
                          f'SECTION={kind}', data,
                          ', '.join(f'{v:.12e}' for v in local_y)]
    if extra_nodes:
        out += ['*NODE, NSET=NINNER'] + extra_nodes
    out += element_cards
    out += [f'*ELSET, ELSET={BEAM_SET}'] + _lines(beam_ids)

    for index, point in enumerate(model.point_masses):
        pwhere = f'{where}: point mass {index} at node {point.node}'
        if not 0 <= point.node < node_count:
            raise FEModelError(f'{pwhere}: node outside 0..{node_count - 1}')
        if not (np.isfinite(point.mass) and point.mass > 0.0):
            raise FEModelError(f'{pwhere}: mass {point.mass!r} kg, expected > 0 (ccx MASS)')
        if np.any(np.asarray(point.inertia) != 0.0) and not ignore_rotary_inertia:
            raise FEModelError(
                f'{pwhere}: rotary inertia {np.asarray(point.inertia).tolist()} kg m^2: '
                'ccx 2.20 has no rotary inertia for MASS elements (*ROTARY INERTIA is skipped '
                'with a warning); pass ignore_rotary_inertia=True to drop it')
        out += [f'*ELEMENT, TYPE=MASS, ELSET=PM{index + 1}',
                f'{next_element}, {point.node + 1}',
                f'*MASS, ELSET=PM{index + 1}', f'{point.mass:.12e}']
        next_element += 1

    for name, material, nu in materials.values():
        out += [f'*MATERIAL, NAME={name}', '*ELASTIC', f'{material.E:.12e}, {nu:.12e}',
                '*DENSITY', f'{material.rho:.12e}']
    out += section_cards
    out += ['*BOUNDARY']
    for n in model.fixed:
        if not 0 <= n < node_count:
            raise FEModelError(f'{where}: fixed node {n} outside 0..{node_count - 1}')
        out.append(f'{n + 1}, 1, 6')
    out += ['*STEP', '*FREQUENCY', f'{int(count)}',
            '*NODE FILE, OUTPUT=2D', 'U',
            f'*EL PRINT, ELSET={BEAM_SET}, TOTALS=ONLY', 'EMAS',
            '*END STEP']
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text('\n'.join(out) + '\n')
    return path


# ---------------------------------------------------------------------------------------
# run

_FATAL = re.compile(r'\*ERROR|cannot be inter\s*preted', re.IGNORECASE)


def find_ccx(ccx: str | None = None) -> str:
    """The ccx executable: ``ccx``, else $APCS_CCX, else ``ccx`` on PATH."""
    name = ccx or os.environ.get('APCS_CCX') or 'ccx'
    found = shutil.which(name)
    if found is None:
        raise SolverError(f'CalculiX executable {name!r} not found on PATH; {INSTALL_HINT}')
    return found


def run_ccx(deck: Path, timeout: float = 300.0, ccx: str | None = None) -> CcxRun:
    """Run ccx on ``deck`` (a .inp) in its directory; its output goes to <job>.log.

    Raises SolverError naming the deck and ccx's error lines when ccx exits non-zero,
    prints an *ERROR, skips a card it cannot interpret (an unknown keyword changes the model
    silently), times out, or writes no .dat results.
    """
    deck = Path(deck)
    if deck.suffix != '.inp':
        deck = deck.with_suffix('.inp')
    if not deck.is_file():
        raise SolverError(f'{deck}: no such CalculiX deck')
    exe = find_ccx(ccx)
    job = deck.with_suffix('')
    for suffix in ('.dat', '.frd', '.sta', '.cvg', '.12d', '.log'):
        job.with_suffix(suffix).unlink(missing_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS='1', CCX_NPROC_EQUATION_SOLVER='1',
               CCX_NPROC_STIFFNESS='1', CCX_NPROC_RESULTS='1')
    try:
        proc = subprocess.run([exe, job.name], cwd=deck.parent, capture_output=True,
                              text=True, timeout=timeout, env=env, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as exc:
        raise SolverError(f'{deck}: ccx did not finish within {timeout:g} s') from exc
    output = proc.stdout + proc.stderr
    log = job.with_suffix('.log')
    log.write_text(output)
    lines = output.splitlines()
    bad = [k for k, line in enumerate(lines) if _FATAL.search(line)]
    dat = job.with_suffix('.dat')
    if proc.returncode != 0 or bad or not dat.is_file() or dat.stat().st_size == 0:
        context = []
        for k in bad[:6]:
            context += [line.strip() for line in lines[k:k + 4] if line.strip()]
        why = ('; '.join(context) if context else
               'no error lines; last output: ' + ' | '.join(l.strip() for l in lines[-5:]))
        state = (f'exit status {proc.returncode}' if proc.returncode else
                 'exit status 0 but ' + ('errors or skipped cards' if bad else
                                         'no results in the .dat'))
        raise SolverError(f'{deck}: ccx failed ({state}): {why} (full output in {log})')
    frd = job.with_suffix('.frd')
    return CcxRun(dat=dat, frd=frd if frd.is_file() else None, log=log, output=output)


# ---------------------------------------------------------------------------------------
# import

def _check_normalisation(job: Path, frd: FrdResults | None, where: str,
                         tolerance: float) -> list[str]:
    """Evidence that the modes are mass-normalised: ccx's log lines U^T*M*U and the .frd
    generalised masses (1PGM). Raises FEDataError when either says otherwise."""
    checked = []
    log = job.with_suffix('.log')
    if log.is_file():
        values = [float(v) for v in re.findall(r'U\^T\*M\*U=\s*(\S+)', log.read_text())]
        if values:
            bad = [(m + 1, v) for m, v in enumerate(values) if abs(v - 1.0) > tolerance]
            if bad:
                raise FEDataError(f'{where}: {log} reports U^T M U {bad[:5]} (mode, value); '
                                  'expected 1: modes not mass-normalised')
            checked.append(f'{log.name}: U^T M U = 1 for {len(values)} modes')
    if frd is not None:
        given = np.isfinite(frd.generalized_mass)     # a mode without 1PGM: nothing to check
        bad = np.flatnonzero(given & (np.abs(frd.generalized_mass - 1.0) > tolerance))
        if bad.size:
            raise FEDataError(
                f'{where}: .frd generalised masses {frd.generalized_mass[bad][:5]} for modes '
                f'{frd.modes[bad][:5]}; expected 1: modes not mass-normalised')
        if given.any():
            missing = '' if given.all() else f' ({int((~given).sum())} modes without 1PGM)'
            checked.append(f'.frd: generalised mass 1 for {int(given.sum())} modes{missing}')
    return checked


def mass_properties_from_dat(dat: DatResults, point_masses, origin, where: str,
                             mass_set: str | None = None) -> MassProperties:
    """Mass, centre of mass and inertia about ``origin`` from the EMAS totals of one set plus
    point masses [(node, position, mass)]."""
    if not dat.mass_totals:
        raise FEDataError(f'{where}: no EMAS totals in the .dat (*EL PRINT, ELSET=..., '
                          'TOTALS=ONLY with EMAS); pass mass=MassProperties(...)')
    if mass_set is None:
        if len(dat.mass_totals) != 1:
            raise FEDataError(f'{where}: EMAS totals for sets {sorted(dat.mass_totals)}; '
                              'name one with mass_set=')
        mass_set = next(iter(dat.mass_totals))
    if mass_set not in dat.mass_totals:
        raise FEDataError(f'{where}: no EMAS totals for set {mass_set!r} (there are '
                          f'{sorted(dat.mass_totals)})')
    totals = dat.mass_totals[mass_set]
    mass = totals.mass
    first = totals.mass * totals.center_of_mass
    second = totals.second_moment.copy()
    for _, position, value in point_masses:
        mass += value
        first = first + value * position
        second = second + value * np.outer(position, position)
    origin = np.asarray(origin, dtype=float)
    # second moment about the origin: sum m (r - O)(r - O)^T
    second_o = (second - np.outer(first, origin) - np.outer(origin, first)
                + mass * np.outer(origin, origin))
    inertia = np.trace(second_o) * np.eye(3) - second_o
    return MassProperties(mass=float(mass), center_of_mass=first / mass, inertia=inertia)


def import_calculix(job: Path, origin, name: str, damping=0.0,
                    mass: MassProperties | None = None, *, mass_set: str | None = None,
                    rigid_threshold: float = 1e-2, normalisation_tolerance: float = 1e-4,
                    drop_rigid_modes: bool = False) -> ModalSet:
    """A ModalSet from the results of a ccx ``*FREQUENCY`` step (docs/MODEL.md section 1).

    Args:
        job: the job (``.inp``, ``.dat`` or no suffix); reads <job>.dat, and <job>.frd
            and <job>.log when present (mode shapes; normalisation evidence).
        origin: O_A (3,) [m] in the FE coordinates, about which H and the inertia are taken.
        name: the ModalSet name.
        damping: zeta [1], one value or (n,).
        mass: rigid properties about ``origin``; None takes them from the .dat EMAS totals
            plus the MASS elements of <job>.inp.
        mass_set: which EMAS set to take when the .dat has several.
        rigid_threshold: a mode below this [rad/s] is a rigid-body mode: an unclamped model.
        drop_rigid_modes: drop such modes (reported in ``extra['dropped_rigid_modes']``)
            instead of raising.

    P is the translation participation factors, H the rotation participation factors
    (about the global origin) moved to ``origin`` by Eq. 17: H = H_0 - (origin x) P.
    """
    job = Path(job)
    job = job.with_suffix('') if job.suffix in ('.inp', '.dat', '.frd') else job
    dat_path = job.with_suffix('.dat')
    where = f'CalculiX job {job}'
    dat = read_dat(dat_path)
    frd = read_frd(job.with_suffix('.frd')) if job.with_suffix('.frd').is_file() else None
    count = dat.frequencies.size
    if frd is not None:
        if frd.modes.size != count or not np.allclose(
                frd.frequencies_hz, dat.frequencies / (2 * np.pi), rtol=1e-5, atol=1e-6):
            raise FEDataError(
                f'{where}: the .frd has {frd.modes.size} modes at '
                f'{np.array2string(frd.frequencies_hz, precision=5)} Hz, the .dat {count} at '
                f'{np.array2string(dat.frequencies / (2 * np.pi), precision=5)} Hz: files '
                'of different runs')
    checked = _check_normalisation(job, frd, where, normalisation_tolerance)

    P = dat.participation[:, 0:3].T.copy()
    H0 = dat.participation[:, 3:6].T.copy()
    if dat.total_effective_mass is not None:
        # Bessel: for M-orthonormal modes sum_k P_k^2 <= r^T M r in each direction
        carried = np.concatenate([np.sum(P ** 2, axis=1), np.sum(H0 ** 2, axis=1)])
        limit = dat.total_effective_mass
        over = carried > limit * (1.0 + 1e-4) + 1e-12 * max(limit.max(), 1e-300)
        if np.any(over):
            raise FEDataError(
                f'{where}: modal participation {np.array2string(carried, precision=5)} exceeds '
                f'the total effective mass {np.array2string(limit, precision=5)}: modes are '
                'not mass-normalised')
        checked.append('sum of P^2, H^2 within the total effective mass')

    rigid = np.flatnonzero(dat.frequencies < rigid_threshold)
    dropped = []
    if rigid.size:
        text = (f'{where}: modes {(rigid + 1).tolist()} have near-zero eigenvalues '
                f'{np.array2string(dat.eigenvalues[rigid], precision=3)} rad^2/s^2 (below '
                f'{rigid_threshold:g} rad/s): rigid-body modes, the model is not clamped at '
                'its interface (*BOUNDARY n, 1, 6 on the interface nodes)')
        if not drop_rigid_modes:
            raise FEDataError(text + '; or pass drop_rigid_modes=True')
        dropped = (rigid + 1).tolist()
    keep = np.setdiff1d(np.arange(count), rigid)
    if keep.size == 0:
        raise FEDataError(f'{where}: no flexible modes left')

    origin = np.asarray(origin, dtype=float)
    if origin.shape != (3,):
        raise FEDataError(f'{where}: origin has shape {origin.shape}, expected (3,)')
    H = shift_origin(ModalMomenta(P, H0), origin).H      # Eq. 17 from the global origin
    if mass is None:
        deck = job.with_suffix('.inp')
        points = read_point_masses(deck) if deck.is_file() else []
        if not deck.is_file():
            checked.append(f'no {deck.name}: point masses (MASS elements) not counted')
        mass = mass_properties_from_dat(dat, points, origin, where, mass_set)
    if dat.total_effective_mass is not None:
        # r^T M r over the free DOFs cannot exceed the structure's mass
        rigid_mass = dat.total_effective_mass[0:3]
        if np.any(rigid_mass > float(mass.mass) * (1.0 + 1e-3)):
            raise FEDataError(
                f'{where}: ccx total effective mass {np.array2string(rigid_mass, precision=5)}'
                f' kg exceeds the mass {float(mass.mass):.6g} kg: its participation factors '
                'count DOFs that are no rigid motion (ccx 2.20 does so for B31/C3D8I '
                'incompatible modes; use B32R or C3D20R elements)')
        checked.append('total effective mass within the mass')
    try:
        damping = np.broadcast_to(np.asarray(damping, dtype=float), (count,))[keep].copy()
    except ValueError:
        raise FEDataError(f'{where}: damping {damping!r}, expected one ratio or one per mode '
                          f'of the .dat ({count})') from None
    extra = {'eigenvalues': dat.eigenvalues[keep],
             'participation_global_origin': dat.participation[keep],
             'dropped_rigid_modes': dropped, 'checks': checked}
    if dat.effective_mass is not None:
        extra['effective_mass'] = dat.effective_mass[keep]
    if frd is not None:
        extra.update(node_ids=frd.node_ids, node_coordinates=frd.coordinates,
                     translations=frd.displacements[keep])
    return ModalSet(name=name, frequencies=dat.frequencies[keep], damping=damping,
                    P=P[:, keep], H=H[:, keep], origin=origin, mass=float(mass.mass),
                    center_of_mass=np.asarray(mass.center_of_mass, dtype=float),
                    inertia=np.asarray(mass.inertia, dtype=float),
                    source=f'CalculiX {dat_path}', extra=extra)
