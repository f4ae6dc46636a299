"""NASTRAN SOL 103 modal data in: a BDF deck and its OP2 results, read with pyNastran, as a
ModalSet (frequencies, P and H about a named origin, rigid mass properties, node shapes).

What is read (docs/FE.md, section NASTRAN):

- from the BDF: grid positions (through their CP frames) and output frames (CD), the
  masses (CONM2, CMASS1/2, element masses), PARAM WTMASS and COUPMASS;
- from the OP2: the eigenvalues and eigenvectors of the OUGV1 table (float32, each grid's
  components in its CD frame);
- the mass matrix, in this order: a binary OUTPUT4 file with MGG (``mass=``; the G-set
  matrix, grids in ascending ID order, six components each in their CD frames), else the
  deck's masses lumped at the grids. The lumped matrix is exact for a deck the solver also
  lumped: rods, bars and beams (half the member's mass at each end, no rotary inertia, as
  NASTRAN's default lumped mass and MYSTRAN's only one), shells and solids (equal shares at
  their grids), CONM2 (mass, offset and inertia: a rigid 6 x 6 block), CMASS1/2 (scalar
  masses on a component). What cannot be lumped here is refused by name (CONM1, bar offsets,
  shell offsets, PARAM COUPMASS > 0, scalar points, unknown element types): give ``mass=``.

Every vector and the mass matrix are turned from the CD frames into the basic frame; the
modes are re-normalised against the mass matrix used (Phi^T M Phi = I), and how far the
file's modes were from unit modal mass is reported (a deck with ``EIGRL ... NORM=MAX`` comes
out right). P and H are then R^T M Phi with R the rigid-body modes about the origin
(apcs_dynamics.modal.modal_momenta), as for every other source.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from apcs_dynamics import modal

from .checks import MIN_OMEGA
from .errors import FEDataError
from .modalset import ModalSet

#: element types whose mass the import lumps in equal shares at their grids
LUMPED_ELEMENTS = frozenset({
    'CROD', 'CONROD', 'CTUBE', 'CBAR', 'CBEAM', 'CQUAD4', 'CQUADR', 'CTRIA3', 'CTRIAR',
    'CQUAD8', 'CTRIA6', 'CSHEAR', 'CHEXA', 'CPENTA', 'CTETRA', 'CPYRAM'})
#: element types that carry no mass
MASSLESS_ELEMENTS = frozenset({
    'CELAS1', 'CELAS2', 'CELAS3', 'CELAS4', 'CDAMP1', 'CDAMP2', 'CDAMP3', 'CDAMP4',
    'CBUSH', 'CBUSH1D', 'CGAP', 'PLOTEL', 'CVISC'})

#: the file's modes may be M-orthogonal to this (max |off-diagonal| of Phi^T M Phi over the
#: geometric mean of the two modal masses); float32 vectors reach ~1e-7
ORTHOGONALITY_TOLERANCE = 1e-3


@dataclass(frozen=True)
class NastranImport:
    """The import's result: the ModalSet and what a user should see of the way there."""

    modal_set: ModalSet
    grid_ids: np.ndarray
    #: (n,) modal masses of the file's vectors against the mass matrix used, before
    #: re-normalisation (1 for mass-normalised modes)
    file_modal_masses: np.ndarray
    #: max |off-diagonal of Phi^T M Phi| of the file's vectors, normalised
    orthogonality: float
    mass_source: str
    #: (6,) rigid mass of the free (non-interface) DOFs about the origin: x, y, z [kg], and
    #: the inertia about x, y, z [kg m^2]: what all modes together carry
    free_mass: np.ndarray
    #: (n_file,) frequencies [Hz] of every mode in the file, and which were kept
    file_frequencies_hz: np.ndarray
    kept: np.ndarray
    #: (n_file, 6) effective masses of every mode in the file (P^2 and H^2 about the origin)
    file_effective_mass: np.ndarray
    notes: list[str] = field(default_factory=list)

    def report(self) -> str:
        """A table a user reads: modes kept, effective mass per direction, what is left out."""
        ms = self.modal_set
        lines = [f'apcs-fe import-nastran: {ms.name!r}: {self.kept.size} of '
                 f'{self.file_frequencies_hz.size} modes kept, '
                 f'{self.file_frequencies_hz[self.kept].min():.4g}..'
                 f'{self.file_frequencies_hz[self.kept].max():.4g} Hz',
                 f'  mass matrix: {self.mass_source}',
                 f'  mass {ms.mass:.6g} kg, centre of mass {_vec(ms.center_of_mass)} m, '
                 f'origin O_A {_vec(ms.origin)} m (basic frame)']
        masses = self.file_modal_masses
        lines.append(f'  the file\'s modes: modal masses {masses.min():.6g}..{masses.max():.6g}'
                     f' (1 when mass-normalised; re-normalised here), max |off-diagonal| '
                     f'{self.orthogonality:.2e}')
        header = '    mode      Hz      Tx kg      Ty kg      Tz kg  Rx kg m2  Ry kg m2  Rz kg m2'
        lines += ['  effective masses of the kept modes (P^2, H^2 about O_A):', header]
        for k in self.kept:
            row = self.file_effective_mass[k]
            lines.append(f'    {k + 1:4d} {self.file_frequencies_hz[k]:9.4g} '
                         + ' '.join(f'{v:10.4g}' for v in row))
        captured = self.file_effective_mass[self.kept].sum(axis=0)
        in_file = self.file_effective_mass.sum(axis=0)
        names = ('Tx', 'Ty', 'Tz', 'Rx', 'Ry', 'Rz')

        def percent(part, whole):
            return f'{100.0 * part / whole:6.2f} %' if whole > 1e-12 * max(
                self.free_mass.max(), 1e-300) else '     - '
        lines.append('  captured of the free (non-interface) mass, kept modes / all modes '
                     'in the file:')
        for i, name in enumerate(names):
            lines.append(f'    {name}: {captured[i]:10.4g} of {self.free_mass[i]:10.4g}  '
                         f'{percent(captured[i], self.free_mass[i])}  (file: '
                         f'{percent(in_file[i], self.free_mass[i])})')
        lines += [f'  note: {note}' for note in self.notes]
        return '\n'.join(lines) + '\n'


def _vec(values) -> str:
    return '[' + ', '.join(f'{v:.6g}' for v in np.asarray(values, dtype=float)) + ']'


# ---------------------------------------------------------------------------------------
# reading with pyNastran

def _logger():
    from cpylog import SimpleLogger
    return SimpleLogger(level='error')


def read_deck(path: Path):
    """The pyNastran BDF of ``path``, cross-referenced."""
    from pyNastran.bdf.bdf import BDF
    path = Path(path)
    if not path.is_file():
        raise FEDataError(f'{path}: no such file (expected a NASTRAN bulk data deck)')
    bulk = _has_bulk_header(path)
    if bulk and _cut_short(path):
        raise FEDataError(f'{path}: no ENDDATA after BEGIN BULK: the deck is cut short '
                          '(truncated file?)')
    model = BDF(log=_logger())
    try:
        model.read_bdf(str(path), xref=True, punch=not bulk)
    except Exception as exc:   # pyNastran raises many kinds: one message names file and cause
        raise FEDataError(f'{path}: pyNastran cannot read the deck: {type(exc).__name__}: '
                          f'{_first_line(exc)}') from None
    if not model.nodes:
        raise FEDataError(f'{path}: the deck has no GRID cards')
    return model


def _has_bulk_header(path: Path) -> bool:
    with open(path, errors='replace') as handle:
        return any(line.upper().startswith('BEGIN') for line in handle)


def _cut_short(path: Path) -> bool:
    """Whether the last card of the deck is not ENDDATA (comments and blank lines after it),
    in a deck without INCLUDE cards: an included file may hold the ENDDATA (a main deck that
    ends in INCLUDE 'bulk.bdf'), and pyNastran reads the included files."""
    with open(path, errors='replace') as handle:
        cards = [line.strip().upper() for line in handle
                 if line.strip() and not line.lstrip().startswith('$')]
    if any(card.startswith('INCLUDE') for card in cards):
        return False
    return not cards or not cards[-1].startswith('ENDDATA')


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0][:300] if text else repr(exc)


def read_modes(path: Path):
    """(grid ids (N,), eigenvalues (n,) [rad^2/s^2], vectors (n, N, 6) in the CD frames) of
    the one eigenvector table of an OP2 file."""
    from pyNastran.op2.op2 import OP2
    path = Path(path)
    if not path.is_file():
        raise FEDataError(f'{path}: no such file (expected the OP2 of a SOL 103 run)')
    results = OP2(log=_logger())
    try:
        results.read_op2(str(path), build_dataframe=False)
    except Exception as exc:   # truncated or damaged files raise many kinds
        raise FEDataError(f'{path}: pyNastran cannot read the OP2 (truncated or damaged?): '
                          f'{type(exc).__name__}: {_first_line(exc)}') from None
    tables = results.eigenvectors
    if not tables:
        raise FEDataError(f'{path}: no eigenvectors in the OP2 (expected an OUGV1 table of a '
                          'SOL 103 run: DISP(PLOT) = ALL in the case control, PARAM,POST,-1)')
    if len(tables) > 1:
        raise FEDataError(f'{path}: eigenvectors of {len(tables)} subcases '
                          f'{sorted(tables)}; expected one')
    table = next(iter(tables.values()))
    ids = np.asarray(table.node_gridtype[:, 0], dtype=int)
    kinds = np.asarray(table.node_gridtype[:, 1], dtype=int)
    if np.any(kinds != 1):
        raise FEDataError(f'{path}: the eigenvectors hold scalar or extra points (ids '
                          f'{ids[kinds != 1][:5].tolist()}); only GRID points are imported')
    eigenvalues = np.asarray(table.eigns, dtype=float)
    vectors = np.asarray(table.data, dtype=float)
    if vectors.ndim != 3 or vectors.shape[2] != 6 or vectors.shape[0] != eigenvalues.size:
        raise FEDataError(f'{path}: eigenvector table of shape {vectors.shape} with '
                          f'{eigenvalues.size} eigenvalues, expected (modes, grids, 6)')
    if not (np.all(np.isfinite(vectors)) and np.all(np.isfinite(eigenvalues))):
        raise FEDataError(f'{path}: non-finite eigenvalues or eigenvectors')
    return ids, eigenvalues, vectors


# ---------------------------------------------------------------------------------------
# frames

def _frame_axes(coord, point: np.ndarray) -> np.ndarray:
    """(3, 3): rows are the unit axes of frame ``coord`` at ``point`` (basic), in basic."""
    beta = np.asarray(coord.beta(), dtype=float)           # rows: the frame's i, j, k
    kind = coord.Type
    if kind == 'R':
        return beta
    local = beta @ (point - np.asarray(coord.origin, dtype=float))
    x, y, z = local
    phi = math.atan2(y, x)
    e_r = np.array([math.cos(phi), math.sin(phi), 0.0])
    e_phi = np.array([-math.sin(phi), math.cos(phi), 0.0])
    if kind == 'C':
        axes = np.array([e_r, e_phi, [0.0, 0.0, 1.0]])
    elif kind == 'S':
        theta = math.atan2(math.hypot(x, y), z)
        axes = np.array([
            [math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)],
            [math.cos(theta) * math.cos(phi), math.cos(theta) * math.sin(phi), -math.sin(theta)],
            e_phi])
    else:
        raise FEDataError(f'coordinate system {coord.cid}: type {kind!r}, expected R, C or S')
    return axes @ beta


def grid_geometry(model, where: str):
    """(ids (N,) ascending, positions (N, 3) basic, CD axes (N, 3, 3): rows in basic)."""
    ids = np.array(sorted(model.nodes), dtype=int)
    positions = np.zeros((ids.size, 3))
    axes = np.zeros((ids.size, 3, 3))
    for i, nid in enumerate(ids):
        grid = model.nodes[int(nid)]
        positions[i] = grid.get_position()
        if not np.all(np.isfinite(positions[i])):
            raise FEDataError(f'{where}: GRID {nid} at {positions[i].tolist()}: expected finite '
                              'coordinates')
        cd = int(grid.cd)
        if cd == 0:
            axes[i] = np.eye(3)
        elif cd == -1:
            raise FEDataError(f'{where}: GRID {nid} has CD = -1 (a fluid point); expected a '
                              'structural grid')
        else:
            axes[i] = _frame_axes(model.coords[cd], positions[i])
    if model.spoints or model.epoints:
        raise FEDataError(f'{where}: the deck has SPOINT/EPOINT cards: scalar points are not '
                          'imported (only GRID DOFs); remove them or give the modes of grids')
    return ids, positions, axes


def _to_basic(axes: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Rows of (6N, ...) values given in the grids' CD frames, turned to basic: per grid and
    per translation / rotation triple, u_basic = A^T u_cd (A's rows are the CD axes)."""
    count = axes.shape[0]
    blocks = values.reshape(count, 2, 3, -1)
    return np.einsum('gij,gaik->gajk', axes, blocks).reshape(values.shape)


def _matrix_to_basic(axes: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """A (6N, 6N) matrix on the CD-frame DOFs as a matrix on the basic ones: T^T M T with
    u_cd = T u_basic, T block diagonal (applied per block, not as a 6N x 6N product)."""
    return _to_basic(axes, _to_basic(axes, matrix).T).T


# ---------------------------------------------------------------------------------------
# the lumped mass matrix

def _param(model, name: str, default):
    card = model.params.get(name)
    if card is None:
        return default
    value = card.values[0]
    return default if value is None else value


def lumped_mass_matrix(model, ids: np.ndarray, positions: np.ndarray, axes: np.ndarray,
                       where: str) -> tuple[np.ndarray, str]:
    """The deck's masses lumped at the grids, (6N, 6N) in the basic frame, and a line that
    says what it holds. Raises FEDataError for what cannot be lumped exactly."""
    coupmass = _param(model, 'COUPMASS', -1)
    if isinstance(coupmass, (int, float)) and coupmass > 0:
        raise FEDataError(f'{where}: PARAM COUPMASS {coupmass}: the solver used coupled '
                          '(consistent) mass, which the lumped matrix is not; give the MGG '
                          'matrix (OUTPUT4 MGG,,,,//-1/21 after SOL 103, then --mass FILE)')
    wtmass = float(_param(model, 'WTMASS', 1.0))
    if not (math.isfinite(wtmass) and wtmass > 0.0):
        raise FEDataError(f'{where}: PARAM WTMASS {wtmass!r}, expected > 0')
    index = {int(nid): i for i, nid in enumerate(ids)}
    size = 6 * ids.size
    basic = np.zeros((size, size))      # translational and CONM2 blocks, basic frame
    scalar_cd = np.zeros((size, size))  # CMASS terms, in the grids' CD frames
    counts: dict[str, int] = {}

    def at(nid, what) -> int:
        if int(nid) not in index:
            raise FEDataError(f'{where}: {what} refers to grid {nid}, which the deck does not '
                              'define as a GRID (scalar points are not imported)')
        return index[int(nid)]

    for eid, element in sorted(model.elements.items()):
        kind = element.type
        if kind in MASSLESS_ELEMENTS:
            continue
        if kind not in LUMPED_ELEMENTS:
            raise FEDataError(f'{where}: element {kind} {eid}: its mass is not lumped by this '
                              'import; give the MGG matrix (--mass FILE, OUTPUT4 MGG)')
        if kind in ('CBAR', 'CBEAM') and (np.any(np.asarray(element.wa, dtype=float))
                                          or np.any(np.asarray(element.wb, dtype=float))):
            raise FEDataError(f'{where}: {kind} {eid} has offsets WA {element.wa}, WB '
                              f'{element.wb}: an offset bar\'s mass is not lumped at its grids;'
                              ' give the MGG matrix (--mass FILE)')
        zoffset = getattr(element, 'zoffset', 0.0)
        if isinstance(zoffset, (int, float)) and zoffset not in (0.0,) and not math.isnan(
                zoffset):
            raise FEDataError(f'{where}: {kind} {eid} has ZOFFS {zoffset}: an offset shell\'s '
                              'mass is not lumped at its grids; give the MGG matrix (--mass)')
        mass = float(element.Mass()) * wtmass
        grids = [n for n in element.node_ids if n is not None]
        share = mass / len(grids)
        for nid in grids:
            i = at(nid, f'element {kind} {eid}')
            basic[6 * i:6 * i + 3, 6 * i:6 * i + 3] += share * np.eye(3)
        counts[kind] = counts.get(kind, 0) + 1

    for eid, mass_element in sorted(model.masses.items()):
        kind = mass_element.type
        if kind == 'CONM2':
            basic += _conm2_block(model, mass_element, index, positions, size, wtmass, where)
        elif kind in ('CMASS1', 'CMASS2'):
            value = float(mass_element.Mass()) * wtmass
            terms = []
            for grid, component in ((mass_element.G1(), mass_element.c1),
                                    (mass_element.G2(), mass_element.c2)):
                if grid in (None, 0):
                    continue
                if component in (None, 0) or not 1 <= int(component) <= 6:
                    raise FEDataError(f'{where}: {kind} {eid}: component {component!r} of grid '
                                      f'{grid}, expected 1..6')
                terms.append(6 * at(grid, f'{kind} {eid}') + int(component) - 1)
            if len(terms) == 1:
                scalar_cd[terms[0], terms[0]] += value
            elif len(terms) == 2:
                a, b = terms
                scalar_cd[a, a] += value
                scalar_cd[b, b] += value
                scalar_cd[a, b] -= value
                scalar_cd[b, a] -= value
        else:
            raise FEDataError(f'{where}: mass element {kind} {eid} is not lumped by this '
                              'import (CONM2, CMASS1 and CMASS2 are); give the MGG matrix '
                              '(--mass FILE)')
        counts[kind] = counts.get(kind, 0) + 1
    if np.any(scalar_cd):
        basic += _matrix_to_basic(axes, scalar_cd)
    if not counts:
        raise FEDataError(f'{where}: the deck has no mass (no elements with mass, CONM2 or '
                          'CMASS cards)')
    held = ', '.join(f'{n} {k}' for k, n in sorted(counts.items()))
    scale = f', PARAM WTMASS {wtmass:g}' if wtmass != 1.0 else ''
    return basic, (f'lumped from the deck ({held}{scale}): exact when the solver lumped mass '
                   'too (NASTRAN\'s default, MYSTRAN always)')


def _conm2_block(model, conm2, index, positions, size, wtmass, where) -> np.ndarray:
    eid = conm2.eid
    nid = int(conm2.Nid())
    if nid not in index:
        raise FEDataError(f'{where}: CONM2 {eid} refers to grid {nid}, which is not a GRID')
    i = index[nid]
    mass = float(conm2.mass) * wtmass
    offset = np.asarray(conm2.X, dtype=float)
    values = np.asarray(conm2.I, dtype=float) * wtmass
    inertia = np.array([[values[0], -values[1], -values[3]],
                        [-values[1], values[2], -values[4]],
                        [-values[3], -values[4], values[5]]])
    cid = int(conm2.Cid())
    if cid == -1:                      # X is the centre of mass in basic
        r = offset - positions[i]
    else:
        axes = np.eye(3) if cid == 0 else model.coords[cid]
        if cid != 0:
            if axes.Type != 'R':
                raise FEDataError(f'{where}: CONM2 {eid} in coordinate system {cid} of type '
                                  f'{axes.Type}: only rectangular CID frames are read')
            axes = np.asarray(axes.beta(), dtype=float)
        r = axes.T @ offset
        inertia = axes.T @ inertia @ axes
    s = modal.skew(r)
    block = np.zeros((6, 6))
    block[0:3, 0:3] = mass * np.eye(3)
    block[0:3, 3:6] = -mass * s
    block[3:6, 0:3] = mass * s
    block[3:6, 3:6] = inertia - mass * s @ s
    full = np.zeros((size, size))
    full[6 * i:6 * i + 6, 6 * i:6 * i + 6] = block
    return full


# ---------------------------------------------------------------------------------------
# the import

def _interface_indices(interface, ids: np.ndarray, where: str) -> list[int]:
    interface = [int(g) for g in interface]
    if not interface:
        raise FEDataError(f'{where}: no interface grid given (expected the grid IDs where the '
                          'appendage is clamped to the body)')
    missing = [g for g in interface if g not in set(ids.tolist())]
    if missing:
        raise FEDataError(f'{where}: interface grid(s) {missing} do not exist in the deck '
                          f'(its grids: {_id_range(ids)})')
    position = {int(g): i for i, g in enumerate(ids)}
    return [position[g] for g in interface]


def _id_range(ids) -> str:
    ids = sorted(int(i) for i in ids)
    return f'{len(ids)} grids, {ids[0]}..{ids[-1]}' if len(ids) > 6 else str(ids)


def select_modes(frequencies_hz: np.ndarray, effective: np.ndarray, free_mass: np.ndarray,
                 count: int | None = None, max_frequency: float | None = None,
                 mass_fraction: float | None = None, where: str = 'modes',
                 notes: list[str] | None = None) -> np.ndarray:
    """Indices of the modes kept: the lowest ``count``, those at or below ``max_frequency``
    [Hz], and/or the fewest lowest modes whose effective mass reaches ``mass_fraction`` of
    the free mass in every translation in which the file's modes carry mass (1 % or more;
    the others are named in ``notes``). All given limits apply; with none given, every mode
    is kept."""
    order = np.argsort(frequencies_hz, kind='stable')
    kept = order
    if max_frequency is not None:
        if not (math.isfinite(max_frequency) and max_frequency > 0.0):
            raise FEDataError(f'--max-frequency {max_frequency!r} Hz, expected > 0')
        kept = kept[frequencies_hz[kept] <= max_frequency]
        if kept.size == 0:
            raise FEDataError(f'{where}: no mode at or below --max-frequency {max_frequency:g}'
                              f' Hz (the lowest is {frequencies_hz[order[0]]:.6g} Hz)')
    if count is not None:
        if int(count) != count or count < 1:
            raise FEDataError(f'--modes {count!r}, expected a whole number >= 1')
        if count > frequencies_hz.size:
            raise FEDataError(f'{where}: --modes {count} but the file has '
                              f'{frequencies_hz.size} modes')
        kept = kept[:int(count)]
    if mass_fraction is not None:
        if not (0.0 < mass_fraction <= 1.0):
            raise FEDataError(f'--mass-fraction {mass_fraction!r}, expected in (0, 1]')
        # the translations in which the file's modes carry mass at all (>= 1 % of the free
        # mass): a plate's bending modes carry none in its plane, which only modes far above
        # them would
        carried = effective[:, 0:3].sum(axis=0)
        axes = np.flatnonzero((free_mass[0:3] > 0.0) & (carried >= 0.01 * free_mass[0:3]))
        if axes.size == 0:
            raise FEDataError(f'{where}: the modes carry no translational mass; '
                              '--mass-fraction cannot choose among them')
        if notes is not None:
            left = [f'{"xyz"[a]} ({100 * carried[a] / free_mass[a]:.2f} %)'
                    for a in range(3) if a not in axes and free_mass[a] > 0.0]
            if left:
                notes.append(f'--mass-fraction counts {", ".join("xyz"[a] for a in axes)}; '
                             f'the file\'s modes carry almost none of the mass in '
                             f'{", ".join(left)}')
        cumulative = np.cumsum(effective[kept][:, axes], axis=0) / free_mass[axes]
        reached = np.all(cumulative >= mass_fraction * (1.0 - 1e-9), axis=1)
        if not np.any(reached):
            best = cumulative[-1] if cumulative.size else np.zeros(axes.size)
            shares = ', '.join(f'{"xyz"[a]} {100 * b:.2f} %' for a, b in zip(axes, best))
            raise FEDataError(f'{where}: the {kept.size} modes available capture only '
                              f'{shares} of the free mass, below --mass-fraction '
                              f'{mass_fraction:g}: solve for more modes (EIGRL ND) or lower it')
        kept = kept[:int(np.argmax(reached)) + 1]
    return np.sort(kept)


def import_nastran(deck: Path, op2: Path, interface, origin, name: str, damping=0.005,
                   mass: Path | None = None, count: int | None = None,
                   max_frequency: float | None = None,
                   mass_fraction: float | None = None) -> NastranImport:
    """A ModalSet of the interface-fixed modes of a SOL 103 run.

    Args:
        deck: the BDF (bulk data, with or without executive and case control).
        op2: the OP2 with the OUGV1 eigenvectors of every grid.
        interface: grid IDs where the appendage is clamped; the modes must not move them.
        origin: O_A (3,) [m] in the basic frame: H and the inertia are taken about it.
        name: the ModalSet's name.
        damping: modal damping ratio [1], one for every mode or one per kept mode.
        mass: a binary OUTPUT4 file with MGG; None lumps the deck's masses.
        count, max_frequency, mass_fraction: mode selection (``select_modes``).
    """
    from .checks import check_fe_modes

    deck, op2 = Path(deck), Path(op2)
    where = f'{deck} + {op2}'
    origin = np.asarray(origin, dtype=float)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise FEDataError(f'origin {origin.tolist()!r}, expected 3 finite numbers [m]')
    model = read_deck(deck)
    ids, positions, axes = grid_geometry(model, str(deck))
    op2_ids, eigenvalues, vectors = read_modes(op2)
    if set(op2_ids.tolist()) != set(ids.tolist()):
        only_op2 = sorted(set(op2_ids.tolist()) - set(ids.tolist()))
        only_bdf = sorted(set(ids.tolist()) - set(op2_ids.tolist()))
        raise FEDataError(
            f'{where}: the OP2\'s grids do not match the deck\'s ({op2_ids.size} against '
            f'{ids.size}; only in the OP2: {only_op2[:8]}, only in the deck: {only_bdf[:8]}):'
            ' files of different models, or DISP not requested for all grids (DISP(PLOT) = '
            'ALL)')
    interface_idx = _interface_indices(interface, ids, where)
    order = np.argsort(op2_ids)
    vectors = vectors[:, order, :]                    # grids ascending, as ids
    shapes = _to_basic(axes, vectors.reshape(vectors.shape[0], -1).T)     # (6N, n)

    notes: list[str] = []
    if mass is not None:
        from .op4 import read_output4
        matrices = read_output4(Path(mass))
        if 'MGG' not in matrices:
            raise FEDataError(f'{mass}: no MGG matrix in the OUTPUT4 file (it holds '
                              f'{sorted(matrices)})')
        mgg = matrices['MGG']
        if mgg.shape != (6 * ids.size, 6 * ids.size):
            raise FEDataError(f'{mass}: MGG is {mgg.shape[0]} x {mgg.shape[1]}, expected '
                              f'{6 * ids.size} x {6 * ids.size} (six DOFs of each of the '
                              f'deck\'s {ids.size} grids): not the G-set of this deck')
        mass_matrix = _matrix_to_basic(axes, mgg)
        mass_source = f'MGG of the OUTPUT4 file {mass}'
    else:
        mass_matrix, mass_source = lumped_mass_matrix(model, ids, positions, axes, str(deck))

    where_m = f'{where}, mass matrix {mass_source.split(":")[0]}'
    scale = max(float(np.abs(mass_matrix).max(initial=0.0)), 1e-300)
    smallest = float(np.linalg.eigvalsh(0.5 * (mass_matrix + mass_matrix.T))[0])
    if smallest < -1e-9 * scale:
        raise FEDataError(f'{where_m}: mass matrix not positive semi-definite (smallest '
                          f'eigenvalue {smallest:.4g}, largest entry {scale:.4g}): a negative '
                          'mass, or a matrix of another model')

    rigid = eigenvalues <= MIN_OMEGA ** 2
    if np.any(rigid):
        raise FEDataError(f'{where}: rigid-body mode(s) {(np.flatnonzero(rigid) + 1).tolist()} '
                          f'(eigenvalues {np.array2string(eigenvalues[rigid], precision=3)} '
                          'rad^2/s^2): the model is not clamped at its interface; expected '
                          f'SPC 123456 on the interface grids {list(interface)} and '
                          'interface-fixed modes only')
    generalised = shapes.T @ mass_matrix @ shapes
    modal_masses = np.diag(generalised).copy()
    if np.any(modal_masses <= 0.0):
        bad = np.flatnonzero(modal_masses <= 0.0)
        raise FEDataError(f'{where_m}: modes {(bad + 1).tolist()} have modal mass '
                          f'{modal_masses[bad].tolist()} against the mass matrix: it is not '
                          'the mass the modes were solved with')
    norm = np.sqrt(modal_masses)
    off = generalised / np.outer(norm, norm) - np.eye(norm.size)
    orthogonality = float(np.abs(off).max(initial=0.0))
    if orthogonality > ORTHOGONALITY_TOLERANCE:
        i, j = np.unravel_index(np.argmax(np.abs(off)), off.shape)
        raise FEDataError(
            f'{where_m}: the modes are not orthogonal in this mass matrix (modes {i + 1} and '
            f'{j + 1}: {off[i, j]:.3e}, tolerance {ORTHOGONALITY_TOLERANCE:g}): the solver '
            'used another mass; give its MGG (--mass FILE) or lump as it did')
    shapes = shapes / norm
    if np.abs(modal_masses - 1.0).max() > 1e-4:
        notes.append(f'the file\'s modes were not mass-normalised (modal masses '
                     f'{modal_masses.min():.6g}..{modal_masses.max():.6g}; EIGRL NORM=MAX?): '
                     're-normalised to unit modal mass')

    omega = np.sqrt(eigenvalues)
    clamped_dofs = np.array([6 * i + d for i in interface_idx for d in range(6)])
    peak = np.maximum(np.abs(shapes).max(axis=0), 1e-300)
    moving = np.abs(shapes[clamped_dofs]).max(axis=0) > 1e-6 * peak
    if np.any(moving):
        k = int(np.flatnonzero(moving)[0])
        raise FEDataError(
            f'{where}: mode(s) {(np.flatnonzero(moving) + 1).tolist()} move the interface '
            f'grid(s) {list(interface)} (mode {k + 1}: '
            f'{np.abs(shapes[clamped_dofs, k]).max() / peak[k]:.2e} of its largest entry): '
            'the model is not clamped there (SPC 123456), or the wrong interface grids')

    free = np.setdiff1d(np.arange(6 * ids.size), clamped_dofs)
    rigid_modes = modal.rigid_body_modes(positions, origin)
    free_block = rigid_modes[free].T @ mass_matrix[np.ix_(free, free)] @ rigid_modes[free]
    free_mass = np.diag(free_block).copy()
    momenta = modal.modal_momenta(mass_matrix, shapes, positions, origin)
    effective = np.concatenate([momenta.P ** 2, momenta.H ** 2]).T          # (n, 6)
    frequencies_hz = omega / (2.0 * math.pi)
    kept = select_modes(frequencies_hz, effective, free_mass, count, max_frequency,
                        mass_fraction, where, notes)

    check_fe_modes(positions, mass_matrix, shapes[:, kept], omega[kept], where=where_m,
                   fixed=tuple(interface_idx), tolerance=10 * ORTHOGONALITY_TOLERANCE,
                   definite=False)
    zeta = np.asarray(damping, dtype=float)
    if zeta.ndim == 0:
        zeta = np.full(kept.size, float(zeta))
    if zeta.shape != (kept.size,):
        raise FEDataError(f'--damping {damping!r}: expected one ratio, or one per kept mode '
                          f'({kept.size})')
    rigid_props = modal.rigid_mass_properties(mass_matrix, positions, origin)
    if not rigid_props.mass > 0.0:
        raise FEDataError(f'{where_m}: total mass {rigid_props.mass!r} kg, expected > 0')
    modal_set = ModalSet(
        name=name, frequencies=omega[kept], damping=zeta, P=momenta.P[:, kept],
        H=momenta.H[:, kept], origin=origin, mass=rigid_props.mass,
        center_of_mass=origin + rigid_props.first_moment / rigid_props.mass,
        inertia=rigid_props.inertia, nodes=positions, mass_matrix=mass_matrix,
        shapes=shapes[:, kept], source=f'NASTRAN deck {deck}, OP2 {op2}',
        extra={'grid_ids': ids, 'interface': [int(g) for g in interface]})
    return NastranImport(modal_set=modal_set, grid_ids=ids, file_modal_masses=modal_masses,
                         orthogonality=orthogonality, mass_source=mass_source,
                         free_mass=free_mass, file_frequencies_hz=frequencies_hz, kept=kept,
                         file_effective_mass=effective, notes=notes)


def grid_shapes(result: NastranImport, grid: int) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
    """(position (3,) [m] about O_A, translation (3, n) [kg^-0.5], rotation (3, n)
    [rad kg^-0.5 m^-1]) of one grid in the kept, mass-normalised modes (basic axes)."""
    ids = result.grid_ids.tolist()
    if int(grid) not in ids:
        raise FEDataError(f'--tip grid {grid} does not exist in the deck '
                          f'({_id_range(ids)})')
    i = ids.index(int(grid))
    ms = result.modal_set
    return (ms.nodes[i] - ms.origin, ms.shapes[6 * i:6 * i + 3].copy(),
            ms.shapes[6 * i + 3:6 * i + 6].copy())

