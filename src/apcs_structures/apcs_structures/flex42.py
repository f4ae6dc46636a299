"""NASA 42's Flex file (and Node file) format: read, write, and convert to/from ModalSet.

42 (github.com/ericstoneking/42) describes the flexible modes superimposed on one body in a
"Flex" text file named in the spacecraft file (SC_*.txt, per body: "Flex File Name"), and the
body's analysis nodes in a "Node" file ("Node File Name"). docs/FLEX42.md gives the format as
read in 42's ``Source/42init.c`` (``InitFlexModes``, ``InitNodes``) and how the coupling
matrices enter 42's equations of motion (``Source/42dynamics.c``).

Mapping onto apcs (docs/MODEL.md section 1, Eq. 16), for the 42 body frame B taken as our body
frame: 42's Pf is Omega_AT and 42's Hf is Omega_AR, both about B's origin (42's reference
point with ``REFPT_JOINT``), once the modal coordinates are mass-normalised. Hence

    P = C^T Pf V,    H_O = C^T (Hf - (R x) Pf) V      (Eq. 16 solved for P, H; Eq. 17)

with V the mass-normalising transform of 42's modal mass matrix Mf (V^T Mf V = I), R the
position of the named origin O in B and C = C_A^B (identity on import: the ModalSet is
expressed in B axes).

Public API: ``Flex42Model``, ``read_flex42``, ``write_flex42``, ``Nodes42``, ``read_nodes42``,
``write_nodes42``, ``flex42_to_modal_set``, ``modal_set_to_flex42``, ``modal_set_to_nodes42``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import scipy.linalg

from apcs_dynamics.modal import (ModalMomenta, coupling_coefficients, modal_momenta,
                                 rigid_mass_properties, shift_origin, skew)

from .errors import FEDataError
from .modalset import ModalSet
from .textfile import read_text

_INT = re.compile(r'[+-]?\d+\Z')
_FLOAT = re.compile(r'[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\Z')   # what C's %lf takes, finite


class NormalModes(NamedTuple):
    """Mass-normalised modes of a Flex42Model: frequencies [rad/s] and damping ratios [1],
    (n,), and the transform V (n, n) with eta = V q, V^T Mf V = I."""

    frequencies: np.ndarray
    damping: np.ndarray
    transform: np.ndarray


def _frozen(value, shape, what, dtype=float) -> np.ndarray:
    array = np.array(value, dtype=dtype)
    if array.shape != shape:
        raise FEDataError(f'Flex42Model: {what} has shape {array.shape}, expected {shape}')
    if dtype is float and not np.all(np.isfinite(array)):
        raise FEDataError(f'Flex42Model: {what} has non-finite values')
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class Flex42Model:
    """The contents of one 42 Flex file. n = number of flex modes; q is 42's modal
    coordinate, whose unit follows the file's normalisation (q = kg^0.5 m when Mf = I).

    Attributes:
        description: line 2 of the file (text before its ``!`` comment).
        initial_eta: (n,) initial modal displacements "x" [q] (42's B.eta).
        initial_xi: (n,) initial modal rates "u" [q/s] (42's B.xi).
        joint_psi, joint_theta: (Nj, 3, n) translation [m/q] and rotation [rad/q] mode
            shapes at the SC's joints, index [joint][axis][mode], B frame (42's G.PSIi/PSIo,
            G.THETAi/THETAo; joint index is the SC-wide joint number).
        node_psi, node_theta: (Nn, 3, n) the same at the body's analysis nodes, node index
            into the body's Node file (42's Node.PSI, Node.THETA).
        mass_matrix: (n, n) modal mass Mf [kg m^2/q^2] (the identity when q is
            mass-normalised).
        stiffness_matrix: (n, n) Kf [Mf/s^2].  damping_matrix: (n, n) Cf [Mf/s].
        Pf: (3, n) linear momentum modal integral sum m_i psi_i [kg m/q], B frame.
        Hf: (3, n) angular momentum modal integral about B's origin [kg m^2/q], B frame.
        L: (3, 3, n) linear modal integral; N: (3, 3, n, n) angular modal integral (42's
            second-order flex terms; carried, not used by apcs).
        node_ids, node_positions_B: (Nn,) and (Nn, 3) [m] from the "Analysis Node
            Locations" section of the older format (42 before the Node file), else None.
        source: where the model came from (not written to the file).
    """

    description: str
    initial_eta: np.ndarray
    initial_xi: np.ndarray
    joint_psi: np.ndarray
    joint_theta: np.ndarray
    node_psi: np.ndarray
    node_theta: np.ndarray
    mass_matrix: np.ndarray
    stiffness_matrix: np.ndarray
    damping_matrix: np.ndarray
    Pf: np.ndarray
    Hf: np.ndarray
    L: np.ndarray
    N: np.ndarray
    node_ids: np.ndarray | None = None
    node_positions_B: np.ndarray | None = None
    source: str = ''

    def __post_init__(self) -> None:
        object.__setattr__(self, 'description', str(self.description).strip())
        if '!' in self.description or '\n' in self.description or '\r' in self.description:
            raise FEDataError(f'Flex42Model: description {self.description!r} must be one '
                              "line without '!' (42 reads it as one line; '!' starts comments)")
        n = int(np.shape(self.initial_eta)[0]) if np.ndim(self.initial_eta) == 1 else -1
        if n < 1:
            raise FEDataError(f'Flex42Model: initial_eta has shape {np.shape(self.initial_eta)}'
                              ', expected (n,) with n >= 1 modes')
        joints = np.shape(self.joint_psi)[0] if np.ndim(self.joint_psi) == 3 else -1
        nodes = np.shape(self.node_psi)[0] if np.ndim(self.node_psi) == 3 else -1
        if joints < 0 or nodes < 0:
            raise FEDataError('Flex42Model: joint_psi and node_psi must be (count, 3, n)')
        shapes = {'initial_eta': (n,), 'initial_xi': (n,),
                  'joint_psi': (joints, 3, n), 'joint_theta': (joints, 3, n),
                  'node_psi': (nodes, 3, n), 'node_theta': (nodes, 3, n),
                  'mass_matrix': (n, n), 'stiffness_matrix': (n, n), 'damping_matrix': (n, n),
                  'Pf': (3, n), 'Hf': (3, n), 'L': (3, 3, n), 'N': (3, 3, n, n)}
        for name, shape in shapes.items():
            object.__setattr__(self, name, _frozen(getattr(self, name), shape, name))
        if (self.node_ids is None) != (self.node_positions_B is None):
            raise FEDataError('Flex42Model: node_ids and node_positions_B go together')
        if self.node_ids is not None:
            count = np.shape(self.node_ids)[0] if np.ndim(self.node_ids) == 1 else -1
            object.__setattr__(self, 'node_ids',
                               _frozen(self.node_ids, (count,), 'node_ids', dtype=np.int64))
            object.__setattr__(self, 'node_positions_B', _frozen(
                self.node_positions_B, (count, 3), 'node_positions_B'))
            if nodes > count:
                raise FEDataError(f'Flex42Model: mode shapes at {nodes} nodes but only '
                                  f'{count} node locations')

    @property
    def mode_count(self) -> int:
        return int(self.initial_eta.shape[0])

    def normal_modes(self, tolerance: float = 1e-9) -> NormalModes:
        """Mass-normalised modes from Mf, Kf, Cf: solve Kf v = w^2 Mf v with V^T Mf V = I.

        Diagonal Mf and Kf keep 42's mode order and sign (V = diag(Mf_kk^-1/2)); otherwise
        the modes come in ascending frequency. Damping must be proportional (V^T Cf V
        diagonal within ``tolerance``) and every mode must have w > 0.
        """
        where = self.source or 'flex model'
        mass, stiff, damp = self.mass_matrix, self.stiffness_matrix, self.damping_matrix
        n = self.mode_count
        diagonal = (np.count_nonzero(mass - np.diag(np.diag(mass))) == 0
                    and np.count_nonzero(stiff - np.diag(np.diag(stiff))) == 0)
        if diagonal:
            if np.any(np.diag(mass) <= 0.0):
                raise FEDataError(f'{where}: modal mass Mf has a diagonal entry <= 0')
            transform = np.diag(1.0 / np.sqrt(np.diag(mass)))
            omega2 = np.diag(stiff) / np.diag(mass)
        else:
            try:
                omega2, transform = scipy.linalg.eigh(stiff, mass)
            except np.linalg.LinAlgError as error:
                raise FEDataError(f'{where}: modal mass Mf is not positive definite '
                                  f'({error})') from None
        modal_damping = transform.T @ damp @ transform
        off = modal_damping - np.diag(np.diag(modal_damping))
        scale = max(np.max(np.abs(modal_damping), initial=0.0), 1e-300)
        if np.max(np.abs(off), initial=0.0) > tolerance * scale:
            raise FEDataError(f'{where}: damping Cf is not proportional (V^T Cf V has '
                              f'off-diagonal terms up to {np.max(np.abs(off)):.3e}); apcs '
                              'needs one damping ratio per mode')
        if np.any(omega2 <= 0.0):
            bad = [int(k) for k in np.flatnonzero(omega2 <= 0.0)]
            raise FEDataError(f'{where}: modes {bad} have zero or negative stiffness '
                              '(rigid-body or unstable modes); apcs needs interface-fixed '
                              'modes with w > 0')
        frequencies = np.sqrt(omega2)
        damping = np.diag(modal_damping) / (2.0 * frequencies)
        return NormalModes(frequencies.reshape(n), damping.reshape(n), transform)


@dataclass(frozen=True, eq=False)
class Nodes42:
    """A 42 Node file: node positions in the body frame B, from B's origin [m], (N, 3), and
    one non-empty comment per node (42 requires the quoted comment)."""

    description: str
    positions_B: np.ndarray
    comments: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        count = np.shape(self.positions_B)[0] if np.ndim(self.positions_B) == 2 else -1
        object.__setattr__(self, 'positions_B',
                           _frozen(self.positions_B, (count, 3), 'positions_B'))
        comments = tuple(self.comments) or tuple(f'Node {i}' for i in range(count))
        if len(comments) != count:
            raise FEDataError(f'Nodes42: {len(comments)} comments for {count} nodes')
        for comment in comments:
            if not comment or '"' in comment or '\n' in comment:
                raise FEDataError(f'Nodes42: node comment {comment!r} must be non-empty, '
                                  'one line, without \'"\'')
        if '!' in self.description or '\n' in self.description:
            raise FEDataError(f'Nodes42: description {self.description!r} must be one line '
                              "without '!'")
        object.__setattr__(self, 'comments', comments)


# ---------------------------------------------------------------------------------------------
# reading

class _Reader:
    """The file as 42's fscanf sees it: one record per non-blank line, numbers first, any
    text after them a comment."""

    def __init__(self, text: str, path: str) -> None:
        self.path = path
        self.lines = [(number, line) for number, line in enumerate(text.splitlines(), 1)
                      if line.strip()]
        self.position = 0
        self.last_count: tuple[int, str, int] | None = None

    def _next(self, expected: str) -> tuple[int, str]:
        if self.position >= len(self.lines):
            last = self.lines[-1][0] if self.lines else 0
            raise FEDataError(f'{self.path}:{last + 1}: file ends here; expected {expected} '
                              '(truncated file?)')
        item = self.lines[self.position]
        self.position += 1
        return item

    def error(self, line: int, message: str) -> FEDataError:
        return FEDataError(f'{self.path}:{line}: {message}')

    def text(self, expected: str) -> tuple[int, str]:
        return self._next(expected)

    def header(self, expected: str) -> int:
        line, content = self._next(f'the section header "{expected}"')
        first = content.split()[0]
        if _FLOAT.match(first) or _INT.match(first):
            hint = ''
            if self.last_count is not None:
                at, what, value = self.last_count
                hint = (f'; the {what} on line {at} ({value}) may not match the number of '
                        'entries that follow it')
            raise self.error(line, f'expected the section header "{expected}", found the '
                             f'data line {content.strip()!r}{hint}')
        return line

    def values(self, what: str, names: tuple[str, ...], kinds: str) -> tuple[int, list]:
        line, content = self._next(what)
        tokens = content.split()
        cut = next((i for i, t in enumerate(tokens) if t.startswith('!')), len(tokens))
        if cut < len(kinds):
            raise self.error(line, f'{what}: expected {len(kinds)} values '
                             f'({", ".join(names)}), found {cut}: {content.strip()!r}')
        if cut > len(kinds) and (_FLOAT.match(tokens[len(kinds)])
                                 or _INT.match(tokens[len(kinds)])):
            raise self.error(line, f'{what}: expected {len(kinds)} values '
                             f'({", ".join(names)}), found more: {content.strip()!r}')
        parsed = []
        for token, name, kind in zip(tokens, names, kinds):
            if kind == 'i':
                if not _INT.match(token):
                    raise self.error(line, f"{what}, field '{name}': {token!r} is not an "
                                     'integer')
                parsed.append(int(token))
            else:
                if not _FLOAT.match(token):
                    raise self.error(line, f"{what}, field '{name}': {token!r} is not a "
                                     'finite decimal number')
                parsed.append(float(token))
        return line, parsed

    def count(self, what: str) -> tuple[int, int]:
        line, (value,) = self.values(what, ('count',), 'i')
        if value < 0:
            raise self.error(line, f'{what}: {value} is negative')
        self.last_count = (line, what, value)
        return line, value


def _sparse(reader: _Reader, section: str, names: tuple[str, ...], kinds: str,
            bounds: tuple[int | None, ...]) -> dict:
    """A "number of non-zero elements" count and its entries: {indices: (value, line)}."""
    _, count = reader.count(f'{section}: number of non-zero elements')
    entries: dict = {}
    for k in range(count):
        line, parsed = reader.values(f'{section} entry {k + 1} of {count}', names, kinds)
        index = tuple(parsed[:-1])
        for value, name, bound in zip(index, names, bounds):
            if value < 0 or (bound is not None and value >= bound):
                limit = f'0 .. {bound - 1}' if bound is not None else '>= 0'
                raise reader.error(line, f"{section} entry {k + 1}, field '{name}': {value} "
                                   f'out of range (expected {limit})')
        if index in entries:
            raise reader.error(line, f'{section}: entry {list(index)} repeats line '
                               f'{entries[index][1]}')
        entries[index] = (parsed[-1], line)
    return entries


def _shape_block(reader: _Reader, title: str, place: str, n: int, count: int):
    """A mode-shape block: its title, then the PSI and THETA sparse sections of ``count``
    places ('joint' or 'node') for ``n`` modes."""
    names = ('mode', place, 'axis', 'value')
    reader.header(title)
    reader.header('Non-zero Translation Mode Shape (PSI) Elements')
    psi = _sparse(reader, f'{place} PSI', names, 'iiif', (n, count, 3))
    reader.header('Non-zero Rotation Mode Shape (THETA) Elements')
    theta = _sparse(reader, f'{place} THETA', names, 'iiif', (n, count, 3))
    return psi, theta


def _shape_array(entries: dict, count: int, n: int) -> np.ndarray:
    array = np.zeros((count, 3, n))
    for (mode, place, axis), (value, _) in entries.items():
        array[place, axis, mode] = value
    return array


def _matrix(reader: _Reader, entries: dict, n: int, symbol: str, label: str) -> np.ndarray:
    matrix = np.zeros((n, n))
    for (i, j), (value, _) in entries.items():
        matrix[i, j] = value
    for (i, j), (value, line) in entries.items():
        mirror = entries.get((j, i))
        if i != j and (mirror is None or mirror[0] != value):
            found = 'missing' if mirror is None else f'{mirror[0]!r} on line {mirror[1]}'
            raise reader.error(line, f'{label} {symbol}[{i}][{j}] = {float(value)!r} but '
                               f'{symbol}[{j}][{i}] is {found}; the matrix must be symmetric')
    return matrix


def _check_matrices(reader: _Reader, lines: dict, entries: dict, mass, stiff, damp) -> None:
    n = mass.shape[0]
    for k in range(n):
        if (k, k) not in entries['Mf'] or mass[k, k] <= 0.0:
            line = entries['Mf'][(k, k)][1] if (k, k) in entries['Mf'] else lines['Mf']
            raise reader.error(line, f'mass matrix Mf[{k}][{k}] = {float(mass[k, k])!r}: the '
                               'modal mass of every mode must be > 0')
        if stiff[k, k] < 0.0:
            raise reader.error(entries['Kf'][(k, k)][1], f'stiffness matrix Kf[{k}][{k}] = '
                               f'{float(stiff[k, k])!r}: negative stiffness gives an imaginary '
                               'modal frequency; expected >= 0')
        if damp[k, k] < 0.0:
            raise reader.error(entries['Cf'][(k, k)][1], f'damping matrix Cf[{k}][{k}] = '
                               f'{float(damp[k, k])!r}: negative damping; expected >= 0')
        if stiff[k, k] > 0.0 and damp[k, k] > 0.0:
            zeta = damp[k, k] / (2.0 * np.sqrt(stiff[k, k] * mass[k, k]))
            if zeta >= 1.0:
                raise reader.error(entries['Cf'][(k, k)][1], f'damping matrix Cf[{k}][{k}] '
                                   f'= {float(damp[k, k])!r}: damping ratio {zeta:.4g} of mode '
                                   f'{k} out of range; expected 0 <= zeta < 1')
    if np.linalg.eigvalsh(mass)[0] <= 0.0:
        raise reader.error(lines['Mf'], 'mass matrix Mf is not positive definite (smallest '
                           f'eigenvalue {np.linalg.eigvalsh(mass)[0]:.3e})')
    smallest = scipy.linalg.eigh(stiff, mass, eigvals_only=True)[0]
    if smallest < -1e-12 * max(np.max(np.abs(stiff)), 1e-300):
        raise reader.error(lines['Kf'], 'stiffness matrix Kf has a negative generalised '
                           f'eigenvalue ({smallest:.3e}): an imaginary modal frequency')


def _check_not_cut(text: str, path: Path) -> None:
    """A file whose last line has neither its newline nor the comment 42's fscanf reads
    after the numbers was cut in that line (the numbers on it may be cut too)."""
    last = text.rstrip('\n').rpartition('\n')[2]
    if not text.endswith('\n') and '!' not in last and last.strip():
        number = text.count('\n') + 1
        raise FEDataError(f'{path}:{number}: the file ends inside this line (no newline, no '
                          f'comment after its values: {last.strip()[:60]!r}): truncated file?')


def read_flex42(path, node_count: int | None = None,
                joint_count: int | None = None) -> Flex42Model:
    """Read a 42 Flex file (either format: with or without "Analysis Node Locations").

    Args:
        path: the Flex file.
        node_count: number of nodes in the body's Node file, to check node indices and size
            ``node_psi``; default: the legacy section's count, else the highest index + 1.
        joint_count: number of joints of the SC (checks joint indices); default: unchecked.

    Raises:
        FEDataError: naming file, line and field, for truncated files, wrong counts,
            non-numeric entries, indices out of range, repeated entries, asymmetric or
            non-positive modal mass, negative stiffness, damping ratio outside [0, 1).
    """
    path = Path(path)
    text = read_text(path, '42 flex file')
    _check_not_cut(text, path)
    reader = _Reader(text, str(path))
    reader.header('<<< Flexible Body Inputs for 42 >>>')
    _, description = reader.text('the description line')
    _, (n,) = reader.values('number of flex modes', ('Nf',), 'i')
    if n < 1:
        raise reader.error(reader.lines[reader.position - 1][0],
                           f'number of flex modes is {n}; expected >= 1')
    reader.last_count = (reader.lines[reader.position - 1][0], 'number of flex modes', n)
    reader.header('Initial Modal States x, u')
    states = np.array([reader.values(f'initial modal state of mode {k}', ('x', 'u'), 'ff')[1]
                       for k in range(n)])
    node_ids = positions = None
    line, content = reader.lines[min(reader.position, len(reader.lines) - 1)]
    if 'node locations' in content.lower():
        reader.header('Analysis Node Locations')
        _, count = reader.count('number of analysis nodes')
        rows = [reader.values(f'analysis node {k} of {count}', ('ID', 'x', 'y', 'z'), 'ifff')[1]
                for k in range(count)]
        node_ids = np.array([row[0] for row in rows], dtype=np.int64)
        positions = np.array([row[1:] for row in rows]).reshape(count, 3)
        if node_count is not None and node_count != count:
            raise reader.error(line, f'{count} analysis node locations, but node_count = '
                               f'{node_count}')
        node_count = count
    joint_psi, joint_theta = _shape_block(reader, 'Joint Node Mode Shapes', 'joint', n,
                                          joint_count)
    node_psi, node_theta = _shape_block(reader, 'Analysis Node Mode Shapes', 'node', n,
                                        node_count)
    entries, lines, matrices = {}, {}, {}
    for symbol, label in (('Mf', 'mass matrix'), ('Kf', 'stiffness matrix'),
                          ('Cf', 'damping matrix')):
        lines[symbol] = reader.header(f'Non-zero {label.title()} Elements')
        entries[symbol] = _sparse(reader, f'{label} {symbol}', ('row', 'col', 'value'), 'iif',
                                  (n, n))
        matrices[symbol] = _matrix(reader, entries[symbol], n, symbol, label)
    _check_matrices(reader, lines, entries, matrices['Mf'], matrices['Kf'], matrices['Cf'])
    integrals = {}
    for symbol, title in (('Pf', 'Linear Momentum Modal Integral, Pf, 3 x Nf'),
                          ('Hf', 'Angular Momentum Modal Integral, Hf, 3 x Nf')):
        reader.header(title)
        integrals[symbol] = np.array(
            [reader.values(f'{symbol} of mode {k}', ('x', 'y', 'z'), 'fff')[1]
             for k in range(n)]).T
    reader.header('Linear Modal Integral, L, 3 x 3 x Nf')
    l_entries = _sparse(reader, 'linear modal integral L', ('i', 'j', 'mode', 'value'), 'iiif',
                        (3, 3, n))
    reader.header('Angular Modal Integral, N, 3 x 3 x Nf x Nf')
    n_entries = _sparse(reader, 'angular modal integral N', ('i', 'j', 'mode', 'mode',
                                                             'value'), 'iiiif', (3, 3, n, n))
    L, N = np.zeros((3, 3, n)), np.zeros((3, 3, n, n))
    for index, (value, _) in l_entries.items():
        L[index] = value
    for index, (value, _) in n_entries.items():
        N[index] = value
    used = [key[1] for key in list(node_psi) + list(node_theta)]
    nodes = node_count if node_count is not None else (max(used) + 1 if used else 0)
    used = [key[1] for key in list(joint_psi) + list(joint_theta)]
    joints = joint_count if joint_count is not None else (max(used) + 1 if used else 0)
    return Flex42Model(
        description=description.split('!')[0].strip(), initial_eta=states[:, 0],
        initial_xi=states[:, 1], joint_psi=_shape_array(joint_psi, joints, n),
        joint_theta=_shape_array(joint_theta, joints, n),
        node_psi=_shape_array(node_psi, nodes, n), node_theta=_shape_array(node_theta, nodes, n),
        mass_matrix=matrices['Mf'], stiffness_matrix=matrices['Kf'],
        damping_matrix=matrices['Cf'], Pf=integrals['Pf'], Hf=integrals['Hf'], L=L, N=N,
        node_ids=node_ids, node_positions_B=positions, source=str(path))


def read_nodes42(path) -> Nodes42:
    """Read a 42 Node file: header, description, node count, header, then one line per node
    ``x y z "comment"`` [m, B frame, from B's origin]."""
    path = Path(path)
    reader = _Reader(read_text(path, '42 node file'), str(path))
    reader.header('<<< Body Node Inputs for 42 >>>')
    _, description = reader.text('the description line')
    _, count = reader.count('number of nodes')
    reader.header('Node Location, Comment')
    positions, comments = [], []
    for k in range(count):
        line, parsed = reader.values(f'node {k} of {count}', ('x', 'y', 'z'), 'fff')
        content = reader.lines[reader.position - 1][1]
        match = re.search(r'"([^"]+)"', content)
        if match is None:
            raise reader.error(line, f'node {k}: expected a quoted, non-empty comment after '
                               'x y z (42 reads x y z "comment")')
        positions.append(parsed)
        comments.append(match.group(1))
    return Nodes42(description=description.split('!')[0].strip(),
                   positions_B=np.array(positions).reshape(count, 3), comments=tuple(comments))


# ---------------------------------------------------------------------------------------------
# writing

def _number(value) -> str:
    """Shortest text that reads back to the same double (and that C's %lf reads)."""
    return repr(float(value))


def _entry(fields_: list, comment: str) -> str:
    return f'{"  ".join(fields_):<36} ! {comment}'


def _shape_entries(array: np.ndarray, place: str) -> list[str]:
    count, _, n = array.shape
    return [_entry([str(m), str(i), str(a), _number(array[i, a, m])],
                   f'[Mode] [{place}] [Axis] Value')
            for m in range(n) for i in range(count) for a in range(3) if array[i, a, m] != 0.0]


def _counted(lines: list[str], entries: list[str]) -> None:
    lines.append(_entry([str(len(entries))], 'Number of non-zero elements'))
    lines.extend(entries)


def flex42_text(model: Flex42Model) -> str:
    """The Flex file text of ``model``, in 42's layout (every data line carries a ``!``
    comment, which 42's fscanf needs)."""
    n = model.mode_count
    lines = ['<<<<<<<<<<<<<<  Flexible Body Inputs for 42  >>>>>>>>>>>>>>>>>>>',
             f'{model.description:<36} ! Description',
             _entry([str(n)], 'Number of Flex Modes'),
             '****************** Initial Modal States x, u  ******************']
    lines += [_entry([_number(model.initial_eta[k]), _number(model.initial_xi[k])],
                     f'Mode {k}  x, u') for k in range(n)]
    if model.node_ids is not None:
        lines.append('****************** Analysis Node Locations *********************')
        lines.append(_entry([str(len(model.node_ids))], 'Number of Analysis Nodes'))
        lines += [_entry([str(int(i))] + [_number(x) for x in r], 'Node ID, location, m')
                  for i, r in zip(model.node_ids, model.node_positions_B)]
    psi = '*******  Non-zero Translation Mode Shape (PSI) Elements ********'
    theta = '*******  Non-zero Rotation Mode Shape (THETA) Elements ********'
    lines += ['****************** Joint Node Mode Shapes *********************', psi]
    _counted(lines, _shape_entries(model.joint_psi, 'Joint'))
    lines.append(theta)
    _counted(lines, _shape_entries(model.joint_theta, 'Joint'))
    lines += ['**************** Analysis Node Mode Shapes *********************', psi]
    _counted(lines, _shape_entries(model.node_psi, 'Node'))
    lines.append(theta)
    _counted(lines, _shape_entries(model.node_theta, 'Node'))
    for title, matrix in (
            ('****************  Non-zero Mass Matrix Elements ******************',
             model.mass_matrix),
            ('*************  Non-zero Stiffness Matrix Elements ****************',
             model.stiffness_matrix),
            ('*************  Non-zero Damping Matrix Elements ****************',
             model.damping_matrix)):
        lines.append(title)
        _counted(lines, [_entry([str(i), str(j), _number(matrix[i, j])], '[Row] [Col] Value')
                         for i in range(n) for j in range(n) if matrix[i, j] != 0.0])
    for title, integral in (
            ('*********  Linear Momentum Modal Integral, Pf, 3 x Nf  *********', model.Pf),
            ('********  Angular Momentum Modal Integral, Hf, 3 x Nf  *********', model.Hf)):
        lines.append(title)
        lines += [_entry([_number(v) for v in integral[:, k]], f'Mode {k}, [x y z]')
                  for k in range(n)]
    lines.append('**********  Linear Modal Integral, L, 3 x 3 x Nf  **************')
    _counted(lines, [_entry([str(i), str(j), str(k), _number(model.L[i, j, k])],
                            '[i] [j] [Mode] Value')
                     for i in range(3) for j in range(3) for k in range(n)
                     if model.L[i, j, k] != 0.0])
    lines.append('*********  Angular Modal Integral, N, 3 x 3 x Nf x Nf  *********')
    _counted(lines, [_entry([str(i), str(j), str(k), str(m), _number(model.N[i, j, k, m])],
                            '[i] [j] [Mode] [Mode] Value')
                     for i in range(3) for j in range(3) for k in range(n) for m in range(n)
                     if model.N[i, j, k, m] != 0.0])
    lines.append('[EOF]')
    return '\n'.join(lines) + '\n'


def write_flex42(model: Flex42Model, path) -> None:
    """Write ``model`` as a 42 Flex file; read_flex42 gives it back exactly (shortest
    round-trip decimals), and writing that again gives the same bytes."""
    Path(path).write_text(flex42_text(model))


def write_nodes42(nodes: Nodes42, path) -> None:
    """Write a 42 Node file."""
    lines = ['<<<<<<<<<<<<<<<<  Body Node Inputs for 42  >>>>>>>>>>>>>>>>>>>>>',
             f'{nodes.description:<31} ! Description',
             f'{len(nodes.comments):<31} ! Number of Nodes',
             '******************* Node Location, Comment *********************']
    lines += [f'{"  ".join(_number(x) for x in r):<40}  "{c}"'
              for r, c in zip(nodes.positions_B, nodes.comments)]
    Path(path).write_text('\n'.join(lines) + '\n')


# ---------------------------------------------------------------------------------------------
# conversion

def _node_shapes(model: Flex42Model, count: int) -> np.ndarray:
    """Node mode shapes (6 count, n), DOF order ux uy uz rx ry rz, in 42's coordinates q."""
    n = model.mode_count
    shapes = np.zeros((6 * count, n))
    for i in range(model.node_psi.shape[0]):
        shapes[6 * i:6 * i + 3] = model.node_psi[i]
        shapes[6 * i + 3:6 * i + 6] = model.node_theta[i]
    return shapes


def _node_positions(model: Flex42Model, nodes, where: str) -> np.ndarray | None:
    if nodes is None:
        return None if model.node_positions_B is None else np.array(model.node_positions_B)
    positions = np.array(nodes.positions_B if isinstance(nodes, Nodes42) else nodes, float)
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise FEDataError(f'{where}: node positions have shape {positions.shape}, expected '
                          '(N, 3)')
    if positions.shape[0] < model.node_psi.shape[0]:
        raise FEDataError(f'{where}: the flex file has mode shapes at '
                          f'{model.node_psi.shape[0]} nodes but {positions.shape[0]} node '
                          'positions were given')
    return positions


def _momenta_from_nodes(model, shapes, mass_matrix, positions, origin, where, tolerance):
    size = shapes.shape[0]
    mass_matrix = np.asarray(mass_matrix, dtype=float)
    if mass_matrix.shape != (size, size):
        raise FEDataError(f'{where}: node mass matrix has shape {mass_matrix.shape}, expected '
                          f'({size}, {size}) for {size // 6} nodes')
    generalised = shapes.T @ mass_matrix @ shapes
    error = np.max(np.abs(generalised - model.mass_matrix))
    scale = np.max(np.abs(model.mass_matrix))
    if error > tolerance * scale:
        raise FEDataError(
            f'{where}: the node mode shapes and the node mass matrix give the modal mass '
            f'matrix with an error of {error:.3e} (tolerance {tolerance:g} x {scale:.3e}) '
            'against the file\'s Mf; P and H computed from them would be wrong. 42 analysis '
            'nodes are often a few output nodes: P and H need every mass-carrying node of '
            'the FE model (and its mass matrix)')
    return modal_momenta(mass_matrix, shapes, positions, origin)


def flex42_to_modal_set(model: Flex42Model, origin, name: str, *, mass: float | None = None,
                        center_of_mass=None, inertia_cm=None, nodes=None,
                        node_mass_matrix=None, allow_zero_coupling: bool = False,
                        tolerance: float = 1e-6) -> ModalSet:
    """A ModalSet from a 42 flex model, in 42 body-frame (B) axes, H about ``origin``.

    P = Pf V and H = (Hf - (origin x) Pf) V (Eq. 17), V mass-normalising the modes (see
    ``Flex42Model.normal_modes``). When Pf and Hf are both zero (42's NASTRAN converter
    writes zeros; with ``REFPT_CM`` 42 zeroes them itself, as for free-free modes), P and H
    are computed from the node mode shapes instead, which needs the node positions
    (``nodes`` or the file's legacy "Analysis Node Locations") and the FE mass matrix of
    those nodes (``node_mass_matrix``; a 42 flex file holds no nodal masses). Without them
    this raises, unless ``allow_zero_coupling`` accepts P = H = 0 (free-free modes).

    Args:
        model: from read_flex42.
        origin: (3,) the point O_A about which H is taken, B frame, from B's origin [m].
        name: the ModalSet's name.
        mass, center_of_mass, inertia_cm: rigid mass properties of the flexible body [kg],
            (3,) [m] in B from B's origin, (3, 3) [kg m^2] about the centre of mass in B
            axes (a flex file holds none; from the SC file). Default: from the node mass
            matrix when given.
        nodes: Nodes42 or (N, 3) node positions [m] in B from B's origin.
        node_mass_matrix: (6N, 6N) FE mass matrix of those nodes, DOFs ux uy uz rx ry rz.
        allow_zero_coupling: accept Pf = Hf = 0 as P = H = 0.
        tolerance: relative tolerance of the modal-mass and P/H consistency checks.
    """
    where = model.source or f'flex model {name!r}'
    origin = np.asarray(origin, dtype=float)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise FEDataError(f'{where}: origin {origin.tolist()}, expected a finite 3-vector [m]')
    modes = model.normal_modes()
    transform = modes.transform
    positions = _node_positions(model, nodes, where)
    shapes = None
    if positions is not None:
        shapes = _node_shapes(model, positions.shape[0]) @ transform
    zero = not np.any(model.Pf) and not np.any(model.Hf)
    momenta = None
    if node_mass_matrix is not None:
        if positions is None:
            raise FEDataError(f'{where}: a node mass matrix was given but no node positions '
                              '(pass nodes=, from the 42 Node file)')
        momenta = _momenta_from_nodes(model, _node_shapes(model, positions.shape[0]),
                                      node_mass_matrix, positions, origin, where, tolerance)
        momenta = ModalMomenta(momenta.P @ transform, momenta.H @ transform)
    if not zero:
        about = shift_origin(ModalMomenta(model.Pf, model.Hf), origin)   # Eq. 17
        from_file = ModalMomenta(about.P @ transform, about.H @ transform)
        if momenta is not None:
            for label, a, b in (('P', momenta.P, from_file.P), ('H', momenta.H, from_file.H)):
                scale = max(np.max(np.abs(b)), 1e-300)
                if np.max(np.abs(a - b)) > tolerance * scale:
                    raise FEDataError(
                        f'{where}: {label} from the file\'s coupling matrices and {label} from '
                        'the node shapes and mass matrix differ by '
                        f'{np.max(np.abs(a - b)):.3e} (scale {scale:.3e})')
        momenta = from_file
    elif momenta is None:
        if not allow_zero_coupling:
            have = (f'mode shapes at {model.node_psi.shape[0]} nodes' if np.any(model.node_psi)
                    or np.any(model.node_theta) else 'no node mode shapes')
            raise FEDataError(
                f'{where}: the coupling matrices Pf and Hf are all zero and cannot be used as '
                'P and H (42\'s NASTRAN converter writes them as zeros; 42 itself zeroes them '
                'for REFPT_CM). Computing P and H needs the node mode shapes (file has '
                f'{have}), the node positions (Node file: nodes=, '
                f'{"given" if positions is not None else "missing"}) and the FE mass matrix '
                'of all mass-carrying nodes (node_mass_matrix=, not in a 42 flex file: '
                'missing). For free-free modes pass allow_zero_coupling=True')
        n = model.mode_count
        momenta = ModalMomenta(np.zeros((3, n)), np.zeros((3, n)))
    if mass is None:
        if node_mass_matrix is None:
            raise FEDataError(f'{where}: rigid mass properties are not in a 42 flex file; '
                              'pass mass=, center_of_mass=, inertia_cm= (from the SC file) '
                              'or node_mass_matrix=')
        rigid = rigid_mass_properties(np.asarray(node_mass_matrix, float), positions, origin)
        mass = rigid.mass
        center_of_mass = origin + rigid.first_moment / mass
        inertia = rigid.inertia
    else:
        if center_of_mass is None or inertia_cm is None:
            raise FEDataError(f'{where}: give mass, center_of_mass and inertia_cm together')
        center_of_mass = np.asarray(center_of_mass, dtype=float).reshape(3)
        offset = skew(center_of_mass - origin)
        inertia = np.asarray(inertia_cm, dtype=float) - mass * offset @ offset
    n = model.mode_count
    q0 = np.linalg.solve(transform, model.initial_eta)
    q0_rate = np.linalg.solve(transform, model.initial_xi)
    return ModalSet(
        name=name, frequencies=modes.frequencies, damping=modes.damping, P=momenta.P,
        H=momenta.H, origin=origin, mass=float(mass), center_of_mass=center_of_mass,
        inertia=inertia, nodes=positions, shapes=shapes,
        mass_matrix=None if node_mass_matrix is None else np.asarray(node_mass_matrix, float),
        source=f'42 flex file {where}',
        extra={'flex42_description': model.description, 'initial_xi': q0,
               'initial_xi_rate': q0_rate, 'flex42_mode_count': n})


def _pose(modal_set: ModalSet, dcm_BA, origin_B) -> tuple[np.ndarray, np.ndarray]:
    dcm = np.eye(3) if dcm_BA is None else np.asarray(dcm_BA, dtype=float)
    if dcm.shape != (3, 3) or not np.allclose(dcm @ dcm.T, np.eye(3), atol=1e-12):
        raise FEDataError(f'modal set {modal_set.name!r}: dcm_BA must be a 3x3 rotation')
    origin = modal_set.origin if origin_B is None else np.asarray(origin_B, float).reshape(3)
    return dcm, np.array(origin, dtype=float)


def modal_set_to_flex42(modal_set: ModalSet, *, dcm_BA=None, origin_B=None,
                        description: str | None = None, initial_xi=None,
                        initial_xi_rate=None, include_shapes: bool = True) -> Flex42Model:
    """A 42 flex model of ``modal_set``'s modes, superimposed on a 42 body whose frame B
    holds the appendage at origin_B with orientation dcm_BA.

    Mass-normalised modes (Mf = I, Kf = diag w^2, Cf = diag 2 zeta w); Pf = Omega_AT and
    Hf = Omega_AR of Eq. 16 (about B's origin, B frame); node shapes C phi_i. Use
    ``REFPT_JOINT`` in the SC file: with ``REFPT_CM`` 42 discards Pf and Hf.

    Args:
        modal_set: the modes (P, H about modal_set.origin, in the modal set's axes).
        dcm_BA: C_A^B, appendage axes to B axes; default identity.
        origin_B: R, B's origin to O_A, B frame [m]; default ``modal_set.origin``, i.e. the
            42 body frame is the frame of the modal set's own coordinates.
        description: line 2 of the file; default the modal set's name.
        initial_xi, initial_xi_rate: (n,) initial modal coordinates and rates.
        include_shapes: write the node mode shapes (when the modal set has them).
    """
    dcm, origin = _pose(modal_set, dcm_BA, origin_B)
    n = modal_set.mode_count
    omega_at, omega_ar = coupling_coefficients(ModalMomenta(modal_set.P, modal_set.H), dcm,
                                               origin)
    count = 0
    psi = theta = np.zeros((0, 3, n))
    if include_shapes and modal_set.shapes is not None:
        shapes = np.asarray(modal_set.shapes, dtype=float)
        count = shapes.shape[0] // 6
        blocks = shapes.reshape(count, 2, 3, n)
        psi = np.einsum('ij,njm->nim', dcm, blocks[:, 0])
        theta = np.einsum('ij,njm->nim', dcm, blocks[:, 1])
    zero = np.zeros(n)
    return Flex42Model(
        description=modal_set.name if description is None else description,
        initial_eta=zero if initial_xi is None else initial_xi,
        initial_xi=zero if initial_xi_rate is None else initial_xi_rate,
        joint_psi=np.zeros((0, 3, n)), joint_theta=np.zeros((0, 3, n)),
        node_psi=psi, node_theta=theta, mass_matrix=np.eye(n),
        stiffness_matrix=np.diag(modal_set.frequencies ** 2),
        damping_matrix=np.diag(2.0 * modal_set.damping * modal_set.frequencies),
        Pf=omega_at, Hf=omega_ar, L=np.zeros((3, 3, n)), N=np.zeros((3, 3, n, n)),
        source=f'apcs modal set {modal_set.name!r}')


def modal_set_to_nodes42(modal_set: ModalSet, *, dcm_BA=None, origin_B=None,
                         description: str = '', comments=()) -> Nodes42:
    """The 42 Node file of ``modal_set``'s FE nodes, r_B = R + C (r - O_A), matching the
    node indices of modal_set_to_flex42 with the same pose."""
    if modal_set.nodes is None:
        raise FEDataError(f'modal set {modal_set.name!r} has no nodes to write')
    dcm, origin = _pose(modal_set, dcm_BA, origin_B)
    positions = origin + (np.asarray(modal_set.nodes, float) - modal_set.origin) @ dcm.T
    return Nodes42(description=description or modal_set.name, positions_B=positions,
                   comments=tuple(comments))


__all__ = ['Flex42Model', 'NormalModes', 'Nodes42', 'read_flex42', 'write_flex42',
           'flex42_text', 'read_nodes42', 'write_nodes42', 'flex42_to_modal_set',
           'modal_set_to_flex42', 'modal_set_to_nodes42']
