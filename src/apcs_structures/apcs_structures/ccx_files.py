"""Readers of CalculiX (ccx 2.20) files: the .dat and .frd of a ``*FREQUENCY`` step, and the
MASS elements of a deck. ``calculix`` re-exports them; see its docstring and docs/FE.md.

Every reader raises SolverError naming the file, the line and what was expected for a
missing, truncated or garbled block; none returns a partial result.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .errors import SolverError
from .textfile import read_text

# ---------------------------------------------------------------------------------------
# records

class MassTotals(NamedTuple):
    """ccx EMAS totals of one element set (about the global origin)."""

    mass: float                 # [kg]
    center_of_mass: np.ndarray  # (3,) [m]
    second_moment: np.ndarray   # (3, 3) [kg m^2], sum m r r^T (not the inertia tensor)


class DatResults(NamedTuple):
    """What a ccx ``*FREQUENCY`` step printed into the .dat file.

    ``participation`` columns: X, Y, Z translation, X, Y, Z rotation about the global
    origin; rows: modes. ``effective_mass`` has the same layout (None if not printed);
    ``total_effective_mass`` (6,) is what ccx prints under TOTAL EFFECTIVE MASS: r^T M r of
    the rigid-body vectors over the free degrees of freedom (None if not printed).
    """

    eigenvalues: np.ndarray      # (n,) [rad^2/s^2]
    frequencies: np.ndarray      # (n,) [rad/s]
    participation: np.ndarray    # (n, 6) [kg^0.5, kg^0.5 m]
    effective_mass: np.ndarray | None
    total_effective_mass: np.ndarray | None
    mass_totals: dict            # set name -> MassTotals


class FrdResults(NamedTuple):
    """Nodes and modal displacements from a ccx .frd file (ASCII)."""

    node_ids: np.ndarray         # (N,) ccx node numbers
    coordinates: np.ndarray      # (N, 3) [m]
    modes: np.ndarray            # (n,) mode numbers
    frequencies_hz: np.ndarray   # (n,) [Hz], as written in the result headers
    generalized_mass: np.ndarray  # (n,) 1PGM (nan where absent)
    displacements: np.ndarray    # (n, N, 3) translations; nan for nodes without results


# ---------------------------------------------------------------------------------------
# .dat

def _number(text: str, where: str, what: str) -> float:
    token = text.strip()
    try:
        value = float(token)
    except ValueError:
        # Fortran drops the E of three-digit exponents: 0.1234567-100
        match = re.fullmatch(r'([-+]?\d*\.\d*)([-+]\d{3})', token)
        if not match:
            raise SolverError(f'{where}: {what}: {token!r} is not a number') from None
        value = float(f'{match.group(1)}E{match.group(2)}')
    if not math.isfinite(value):
        raise SolverError(f'{where}: {what}: {token!r} is not a finite number')
    return value


_DAT_EIGEN = 'E I G E N V A L U E   O U T P U T'
_DAT_PARTICIPATION = 'P A R T I C I P A T I O N   F A C T O R S'
_DAT_EFFECTIVE = 'E F F E C T I V E   M O D A L   M A S S'
_DAT_TOTAL = 'T O T A L   E F F E C T I V E   M A S S'
_EMAS = re.compile(r'^\s*(total mass|total mass moment of inertia|center of gravity)'
                   r'(\s+about the center ?of ?gravity)?\s*(\(xx,yy,zz,xy,xz,yz\))?'
                   r'\s+for set\s+(\S+)')


def _table(lines: list[str], start: int, width: int, path: Path, title: str,
           total_row: bool = False):
    """Rows of ``mode + width numbers`` after the title at ``start``; returns (rows,
    modes, total or None, index after the table)."""
    k = start + 1
    rows, modes, total = [], [], None
    while k < len(lines):
        parts = lines[k].split()
        if not parts:
            if rows:
                break
            k += 1
            continue
        if parts[0].isdigit():
            where = f'{path}:{k + 1}'
            if len(parts) != width + 1:
                raise SolverError(f'{where}: {title}: {len(parts)} fields, expected mode '
                                  f'number and {width} values')
            modes.append(int(parts[0]))
            rows.append([_number(p, where, title) for p in parts[1:]])
        elif total_row and parts[0] == 'TOTAL' and rows:
            where = f'{path}:{k + 1}'
            if len(parts) != width + 1:
                raise SolverError(f'{where}: {title} TOTAL: {len(parts)} fields, expected '
                                  f'TOTAL and {width} values')
            total = np.array([_number(p, where, title) for p in parts[1:]])
            k += 1
            break
        elif rows:
            break
        k += 1
    if not rows:
        raise SolverError(f'{path}:{start + 1}: {title}: no rows follow (file ends at line '
                          f'{len(lines)})')
    if modes != list(range(1, len(modes) + 1)):
        raise SolverError(f'{path}:{start + 1}: {title}: mode numbers {modes}, expected '
                          f'1..{len(modes)}')
    return np.array(rows), modes, total, k


def _next_values(lines: list[str], k: int, count: int, path: Path, what: str):
    j = k + 1
    while j < len(lines) and not lines[j].strip():
        j += 1
    if j >= len(lines):
        raise SolverError(f'{path}:{k + 1}: {what}: file ends before its values')
    parts = lines[j].split()
    if len(parts) != count:
        raise SolverError(f'{path}:{j + 1}: {what}: {len(parts)} values, expected {count}')
    return np.array([_number(p, f'{path}:{j + 1}', what) for p in parts])


def read_dat(path: Path) -> DatResults:
    """Read eigenvalues, participation factors, effective modal masses and EMAS totals from
    the .dat file of one ccx ``*FREQUENCY`` step.

    Raises SolverError naming the file and line for a missing, truncated or garbled block.
    """
    path = Path(path)
    lines = read_text(path, 'ccx .dat file', SolverError, utf8=False).splitlines()
    starts = {title: [k for k, line in enumerate(lines) if line.strip() == title]
              for title in (_DAT_EIGEN, _DAT_PARTICIPATION, _DAT_EFFECTIVE, _DAT_TOTAL)}
    if not starts[_DAT_EIGEN]:
        raise SolverError(f'{path}: no "{_DAT_EIGEN}" block: not the .dat of a ccx '
                          '*FREQUENCY step (or ccx stopped before the eigenvalues)')
    for title, found in starts.items():
        if len(found) > 1:
            raise SolverError(f'{path}: "{title}" appears {len(found)} times (lines '
                              f'{[k + 1 for k in found]}); expected one *FREQUENCY step')
    eig, modes, _, _ = _table(lines, starts[_DAT_EIGEN][0], 4, path, 'eigenvalue output')
    eigenvalues = eig[:, 0]
    count = len(modes)
    for k in range(count):
        lam, omega, cycles = eigenvalues[k], eig[k, 1], eig[k, 2]
        if lam >= 0.0 and not (np.isclose(omega, np.sqrt(lam), rtol=1e-5, atol=1e-9) and
                               np.isclose(cycles, omega / (2 * np.pi), rtol=1e-5, atol=1e-9)):
            raise SolverError(
                f'{path}: eigenvalue output, mode {k + 1}: eigenvalue {lam:.7e}, '
                f'{omega:.7e} rad/time, {cycles:.7e} cycles/time do not agree '
                '(expected sqrt(eigenvalue) and its / 2 pi): garbled file')
    frequencies = np.sqrt(np.clip(eigenvalues, 0.0, None))

    if not starts[_DAT_PARTICIPATION]:
        raise SolverError(f'{path}: no "{_DAT_PARTICIPATION}" block after the eigenvalues '
                          '(ccx prints it for every *FREQUENCY step): truncated file?')
    participation, pmodes, _, _ = _table(lines, starts[_DAT_PARTICIPATION][0], 6, path,
                                         'participation factors')
    if len(pmodes) != count:
        raise SolverError(f'{path}:{starts[_DAT_PARTICIPATION][0] + 1}: participation '
                          f'factors for {len(pmodes)} modes, expected {count} (the '
                          'eigenvalue output): truncated file?')
    effective = total = None
    if starts[_DAT_EFFECTIVE]:
        effective, emodes, _, _ = _table(lines, starts[_DAT_EFFECTIVE][0], 6, path,
                                         'effective modal mass', total_row=True)
        if len(emodes) != count:
            raise SolverError(f'{path}:{starts[_DAT_EFFECTIVE][0] + 1}: effective modal mass '
                              f'for {len(emodes)} modes, expected {count}: truncated file?')
    if starts[_DAT_TOTAL]:
        k = starts[_DAT_TOTAL][0]
        j = k + 1
        while j < len(lines) and (not lines[j].strip() or lines[j].split()[0] == 'MODE'):
            j += 1
        total = _next_values(lines, j - 1, 6, path, 'total effective mass')

    mass_totals: dict[str, MassTotals] = {}
    partial: dict[str, dict] = {}
    for k, line in enumerate(lines):
        match = _EMAS.match(line)
        if not match:
            continue
        kind, about_cg, _, set_name = match.groups()
        if about_cg:
            continue
        entry = partial.setdefault(set_name, {})
        key = {'total mass': 'mass', 'total mass moment of inertia': 'second',
               'center of gravity': 'cg'}[kind]
        if key in entry:
            continue   # ccx repeats the totals for each eigenvalue
        size = {'mass': 1, 'second': 6, 'cg': 3}[key]
        entry[key] = _next_values(lines, k, size, path, f'EMAS {kind} for set {set_name}')
    for set_name, entry in partial.items():
        missing = {'mass', 'second', 'cg'} - set(entry)
        if missing:
            raise SolverError(f'{path}: EMAS totals for set {set_name} lack '
                              f'{sorted(missing)}: truncated file?')
        xx, yy, zz, xy, xz, yz = entry['second']
        mass_totals[set_name] = MassTotals(
            mass=float(entry['mass'][0]), center_of_mass=entry['cg'],
            second_moment=np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
    return DatResults(eigenvalues=eigenvalues, frequencies=frequencies,
                      participation=participation, effective_mass=effective,
                      total_effective_mass=total, mass_totals=mass_totals)


# ---------------------------------------------------------------------------------------
# .frd

def _fixed_values(line: str, start: int, count: int, where: str, what: str) -> list[float]:
    values = []
    for c in range(count):
        field = line[start + 12 * c:start + 12 * (c + 1)]
        if not field.strip():
            raise SolverError(f'{where}: {what}: {count} values of 12 characters expected, '
                              f'line has {c}')
        values.append(_number(field, where, what))
    return values


def read_frd(path: Path) -> FrdResults:
    """Read node coordinates and the DISP (translation) blocks of each mode from an ASCII
    ccx .frd file.

    Raises SolverError naming the file and line for a truncated or garbled file (no 9999
    end record, a block cut short, a node without coordinates, a field that is no number).
    """
    path = Path(path)
    lines = read_text(path, 'ccx .frd file', SolverError, utf8=False).splitlines()
    node_ids: list[int] = []
    coords: list[list[float]] = []
    modes: list[int] = []
    freqs: list[float] = []
    gms: list[float] = []
    disps: list[dict] = []
    params: dict[str, float] = {}
    ended = False
    k = 0

    def block_end_error(start: int, what: str) -> SolverError:
        return SolverError(f'{path}:{start + 1}: {what} block has no -3 end record (file ends '
                           f'at line {len(lines)}): truncated file')

    while k < len(lines):
        line = lines[k]
        head = line[:6]
        if line.strip() == '9999':
            ended = True
            break
        if head == '    2C':
            parts = line.split()
            fmt = int(parts[-1]) if len(parts) >= 3 and parts[-1].isdigit() else -1
            if fmt not in (0, 1):
                raise SolverError(f'{path}:{k + 1}: node block format {parts[-1:]} , '
                                  'expected 0 (short) or 1 (long) ASCII')
            start = 3 + (10 if fmt == 1 else 5)   # ' -1', node number I10 or I5
            first = k
            k += 1
            while k < len(lines) and lines[k][:3] != ' -3':
                where = f'{path}:{k + 1}'
                if lines[k][:3] != ' -1':
                    raise SolverError(f'{where}: node block: record {lines[k][:3]!r}, '
                                      "expected ' -1' (node) or ' -3' (end)")
                try:
                    node_ids.append(int(lines[k][3:start]))
                except ValueError as exc:
                    raise SolverError(f'{where}: node block: node number '
                                      f'{lines[k][3:start]!r} is not an integer') from exc
                coords.append(_fixed_values(lines[k], start, 3, where, 'node coordinates'))
                k += 1
            if k >= len(lines):
                raise block_end_error(first, 'node')
        elif head == '    3C':
            first = k
            while k < len(lines) and lines[k][:3] != ' -3':
                k += 1
            if k >= len(lines):
                raise block_end_error(first, 'element')
        elif line.startswith('    1P'):
            parts = line[6:].split()
            # the parameters read: MODE (mode number) and GM (generalised mass, which the
            # import checks); ccx also writes STEP, GK, HID, SUBC, AX, ..., not needed here
            if parts and parts[0] in ('MODE', 'GM'):
                if len(parts) < 2:
                    raise SolverError(f'{path}:{k + 1}: parameter record 1P{parts[0]} has no '
                                      'value')
                params[parts[0]] = _number(parts[1], f'{path}:{k + 1}',
                                           f'parameter record 1P{parts[0]}')
        elif head == '  100C':
            first = k
            where = f'{path}:{k + 1}'
            frequency = _number(line[12:24], where, 'result header value (frequency)')
            fmt = line.split()[-1] if line.split() else ''
            if fmt not in ('0', '1'):
                raise SolverError(f'{where}: result block format {fmt!r}, expected 0 or 1 '
                                  '(ASCII)')
            k += 1
            if k >= len(lines) or not lines[k].startswith(' -4'):
                raise SolverError(f'{where}: result header not followed by a -4 record')
            name = lines[k].split()[1]
            components = int(lines[k].split()[2])
            start = 3 + (10 if fmt == '1' else 5)
            k += 1
            while k < len(lines) and lines[k][:3] == ' -5':
                k += 1
            values: dict[int, list[float]] = {}
            while k < len(lines) and lines[k][:3] != ' -3':
                rwhere = f'{path}:{k + 1}'
                if lines[k][:3] == ' -1':
                    try:
                        node = int(lines[k][3:start])
                    except ValueError as exc:
                        raise SolverError(f'{rwhere}: {name}: node number '
                                          f'{lines[k][3:start]!r} is not an integer') from exc
                    if name == 'DISP':
                        values[node] = _fixed_values(lines[k], start, 3, rwhere, name)
                elif lines[k][:3] != ' -2':
                    raise SolverError(f'{rwhere}: {name}: record {lines[k][:3]!r}, expected '
                                      "' -1', ' -2' or ' -3'")
                k += 1
            if k >= len(lines):
                raise block_end_error(first, f'{name} result')
            if name == 'DISP':
                if components < 3:
                    raise SolverError(f'{where}: DISP with {components} components, '
                                      'expected 3 or more')
                modes.append(int(params.get('MODE', len(modes) + 1)))
                freqs.append(frequency)
                gms.append(params.get('GM', float('nan')))
                disps.append(values)
            params = {}
        k += 1
    if not ended:
        raise SolverError(f'{path}: no 9999 end record (file ends at line {len(lines)}): '
                          'truncated file')
    if not node_ids:
        raise SolverError(f'{path}: no node block (2C): not a ccx .frd result file')
    if not disps:
        raise SolverError(f'{path}: no DISP blocks: the step needs *NODE FILE with U')
    index = {node: n for n, node in enumerate(node_ids)}
    displacements = np.full((len(disps), len(node_ids), 3), np.nan)
    for m, values in enumerate(disps):
        for node, vector in values.items():
            if node not in index:
                raise SolverError(f'{path}: DISP of mode {modes[m]} for node {node}, which '
                                  'has no coordinates')
            displacements[m, index[node]] = vector
    return FrdResults(node_ids=np.array(node_ids), coordinates=np.array(coords),
                      modes=np.array(modes), frequencies_hz=np.array(freqs),
                      generalized_mass=np.array(gms), displacements=displacements)


# ---------------------------------------------------------------------------------------
# point masses from a deck

def _keyword(line: str) -> tuple[str, dict]:
    parts = [p.strip() for p in line.split(',')]
    name = parts[0].upper().replace(' ', '')
    options = {}
    for part in parts[1:]:
        if part:
            key, _, value = part.partition('=')
            options[key.strip().upper().replace(' ', '')] = value.strip()
    return name, options


def read_point_masses(deck: Path) -> list[tuple[int, np.ndarray, float]]:
    """The MASS elements of a ccx deck: (node number, position (3,) [m], mass [kg]).

    Reads *NODE, *ELEMENT TYPE=MASS, *ELSET and *MASS; raises SolverError for a deck it
    cannot follow (*INCLUDE), a MASS element without *MASS or on a node without coordinates.
    """
    deck = Path(deck)
    lines = read_text(deck, 'ccx deck', SolverError, utf8=False).splitlines()
    nodes: dict[int, np.ndarray] = {}
    mass_elements: dict[int, int] = {}
    sets: dict[str, list[int]] = {}
    masses: dict[str, float] = {}
    mode, options = None, {}
    for k, raw in enumerate(lines):
        line = raw.strip()
        where = f'{deck}:{k + 1}'
        if not line or line.startswith('**'):
            continue
        if line.startswith('*'):
            mode, options = _keyword(line)
            if mode == '*INCLUDE':
                raise SolverError(f'{where}: *INCLUDE: the point-mass reader does not follow '
                                  'included files; pass mass= to import_calculix')
            if mode == '*ELEMENT' and options.get('TYPE', '').upper() != 'MASS':
                mode = '*ELEMENT-OTHER'
            continue
        fields = [f.strip() for f in line.split(',') if f.strip()]
        if mode == '*NODE':
            try:
                nodes[int(fields[0])] = np.array([_number(x, where, '*NODE coordinate')
                                                  for x in fields[1:4]] +
                                                 [0.0] * (4 - len(fields)))
            except (ValueError, IndexError) as exc:
                raise SolverError(f'{where}: *NODE line {line!r}, expected id, x, y, z') \
                    from exc
        elif mode == '*ELEMENT':
            try:
                element, node = int(fields[0]), int(fields[1])
            except (ValueError, IndexError) as exc:
                raise SolverError(f'{where}: MASS element line {line!r}, expected id, node') \
                    from exc
            mass_elements[element] = node
            if 'ELSET' in options:
                sets.setdefault(options['ELSET'].upper(), []).append(element)
        elif mode == '*ELSET':
            name = options.get('ELSET', '').upper()
            if 'GENERATE' in options:
                a, b, *c = (int(x) for x in fields)
                sets.setdefault(name, []).extend(range(a, b + 1, c[0] if c else 1))
            else:
                for f in fields:
                    if f.isdigit():
                        sets.setdefault(name, []).append(int(f))
                    else:
                        sets.setdefault(name, []).extend(sets.get(f.upper(), []))
        elif mode == '*MASS':
            name = options.get('ELSET', '').upper()
            masses[name] = _number(fields[0], where, '*MASS value')
            mode = None
    result = []
    assigned = set()
    for name, value in masses.items():
        for element in sets.get(name, []):
            if element in mass_elements:
                node = mass_elements[element]
                if node not in nodes:
                    raise SolverError(f'{deck}: MASS element {element} on node {node}, which '
                                      'has no *NODE coordinates')
                result.append((node, nodes[node], value))
                assigned.add(element)
    missing = sorted(set(mass_elements) - assigned)
    if missing:
        raise SolverError(f'{deck}: MASS elements {missing[:10]} have no *MASS value')
    return result
