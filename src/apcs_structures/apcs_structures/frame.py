"""A small 3-D frame FE model: Euler-Bernoulli beam elements with consistent mass.

Data model (fixed: ``calculix`` writes the same model as a CalculiX deck):

- ``Material(E, G, rho)`` [Pa, Pa, kg/m^3];
- ``Section(area, Iy, Iz, J)`` [m^2, m^4, m^4, m^4]: Iy, Iz second moments about the
  element's local y and z axes, J the torsion constant; ``polar`` (Iy + Iz) is used for the
  rotary (torsional) mass; optional ``shape`` ('rect' with ``dims`` (a, b) or 'pipe' with
  ``dims`` (r_outer, t), or None for a general section) is what the CalculiX deck uses;
  ``Section.rect`` and ``Section.pipe`` build both consistently;
- ``Element(i, j, section, material, orientation)``: nodes i, j (0-based); ``orientation`` a
  vector in the local x-y plane, not parallel to the element (local y is its component normal
  to x; z = x cross y);
- ``PointMass(node, mass, inertia)``: a lumped mass [kg] with an inertia (3, 3) [kg m^2] about
  the node;
- ``FrameModel(nodes, elements, point_masses, fixed)``: ``fixed`` the node indices clamped
  (all six DOFs) - the interface points of an interface-fixed (cantilevered) model.

Node DOF order: ux uy uz rx ry rz. Units SI.

The element (``element_matrices``) is the two-node Euler-Bernoulli beam: linear axial and
torsion, cubic Hermite bending in the local x-y plane (v, rz; EIz) and x-z plane (w, ry; EIy),
no shear deformation, no warping, no offsets. Its mass matrix is the consistent one of the
same shape functions: translation rho A L, torsional rotary inertia rho (Iy + Iz) L; the
rotary inertia of bending (rho Iy, rho Iz) is left out by default (pure Euler-Bernoulli, as
the analytic references) and added with ``rotary_inertia=True`` (the prism's full rigid
inertia, closer to a solid-element solver such as CalculiX's expanded B32).

Public functions: ``element_matrices``, ``element_axes``, ``validate``, ``assemble``,
``floating_nodes``, ``transformed``, ``solve_modes`` (lowest interface-fixed modes) and
``modal_set`` (their P, H about an origin, as a ModalSet).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.csgraph
import scipy.sparse.linalg

from apcs_dynamics import modal

from .errors import FEModelError
from .modalset import ModalSet

DOF_NAMES = ('ux', 'uy', 'uz', 'rx', 'ry', 'rz')

#: above this many free DOFs ``solve_modes`` uses scipy.sparse + eigsh (shift-invert)
DENSE_LIMIT = 3000

#: backstop: an eigenvalue omega^2 below this fraction of the largest diagonal
#: stiffness-to-mass ratio (or <= 0) is taken for a zero-frequency mode of an ill-conditioned
#: model. Rigid-body modes proper are found exactly, by connectivity (``floating_nodes``);
#: this only catches what is numerically indistinguishable from zero, since penalty-stiff
#: members (Fig. 5's beam AB at E_R = 1e8) legitimately spread omega^2 over 16 decades.
MECHANISM_RATIO = 1e-16


@dataclass(frozen=True)
class Material:
    E: float
    G: float
    rho: float
    name: str = 'material'


@dataclass(frozen=True)
class Section:
    area: float
    Iy: float
    Iz: float
    J: float
    shape: str | None = None
    dims: tuple[float, ...] = ()
    name: str = 'section'

    @property
    def polar(self) -> float:
        return self.Iy + self.Iz

    @classmethod
    def rect(cls, a: float, b: float, name: str = 'rect') -> 'Section':
        """Solid rectangle, ``a`` [m] along the element's local y axis, ``b`` [m] along z.

        Local y is the component of ``Element.orientation`` normal to the element, i.e.
        CalculiX's 1-direction n1 (the direction given on *BEAM SECTION); z = x cross y is
        n2. So ``dims`` (a, b) are CalculiX's RECT thicknesses in the 1- and 2-direction.
        Iz = b a^3 / 12 (bending that moves the element along y), Iy = a b^3 / 12 (along z);
        J (St Venant) from Roark: J = p q^3 [1/3 - 0.21 (q/p)(1 - q^4/(12 p^4))], p >= q the
        sides (0.2 % of the exact series for a square, better for flatter ones).
        """
        if not (a > 0.0 and b > 0.0 and math.isfinite(a) and math.isfinite(b)):
            raise FEModelError(f'Section.rect({a!r}, {b!r}): sides must be finite and > 0 m')
        p, q = max(a, b), min(a, b)
        torsion = p * q ** 3 * (1.0 / 3.0 - 0.21 * (q / p) * (1.0 - q ** 4 / (12.0 * p ** 4)))
        return cls(area=a * b, Iy=a * b ** 3 / 12.0, Iz=b * a ** 3 / 12.0, J=torsion,
                   shape='rect', dims=(float(a), float(b)), name=name)

    @classmethod
    def pipe(cls, r_outer: float, t: float, name: str = 'pipe') -> 'Section':
        """Circular tube of outer radius ``r_outer`` [m] and wall thickness ``t`` [m]
        (CalculiX PIPE: outer radius, thickness): A = pi (ro^2 - ri^2),
        Iy = Iz = pi (ro^4 - ri^4) / 4, J = Iy + Iz (exact for a circular tube)."""
        if not (r_outer > 0.0 and 0.0 < t <= r_outer and math.isfinite(r_outer)):
            raise FEModelError(f'Section.pipe({r_outer!r}, {t!r}): expected r_outer > 0 m '
                               'and 0 < t <= r_outer')
        r_inner = r_outer - t
        inertia = math.pi * (r_outer ** 4 - r_inner ** 4) / 4.0
        return cls(area=math.pi * (r_outer ** 2 - r_inner ** 2), Iy=inertia, Iz=inertia,
                   J=2.0 * inertia, shape='pipe', dims=(float(r_outer), float(t)), name=name)


@dataclass(frozen=True)
class Element:
    i: int
    j: int
    section: Section
    material: Material
    orientation: tuple[float, float, float] = (0.0, 0.0, 1.0)


@dataclass(frozen=True)
class PointMass:
    node: int
    mass: float
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


@dataclass(frozen=True)
class FrameModel:
    nodes: np.ndarray
    elements: tuple[Element, ...]
    point_masses: tuple[PointMass, ...] = ()
    fixed: tuple[int, ...] = ()
    name: str = 'frame'

    @property
    def node_count(self) -> int:
        return int(np.shape(self.nodes)[0])


class FEModes(NamedTuple):
    """Interface-fixed modes of a FrameModel (``solve_modes``).

    Attributes:
        nodes: (N, 3) node coordinates [m].
        K: (6N, 6N) stiffness matrix [N/m, N, N m blocks], every DOF (clamped ones too).
        M: (6N, 6N) consistent mass matrix [kg, kg m, kg m^2 blocks], every DOF.
        shapes: (6N, n) mass-normalised mode shapes (Phi^T M Phi = I), zero at clamped DOFs;
            sign: the largest-magnitude entry of each shape is positive.
        omega: (n,) natural frequencies [rad/s], ascending.
        fixed_dofs: indices of the clamped DOFs.
    """

    nodes: np.ndarray
    K: np.ndarray
    M: np.ndarray
    shapes: np.ndarray
    omega: np.ndarray
    fixed_dofs: np.ndarray

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2.0 * math.pi)


# ---------------------------------------------------------------------------------------------
# Element
# ---------------------------------------------------------------------------------------------

# cubic Hermite bending in the local x-y plane, DOFs (v1, rz1, v2, rz2); the x-z plane uses the
# same matrices with ry = -dw/dx, i.e. conjugated by diag(1, -1, 1, -1)
_FLIP = np.diag([1.0, -1.0, 1.0, -1.0])
_BEND_XY = (1, 5, 7, 11)
_BEND_XZ = (2, 4, 8, 10)


def _bending_stiffness(length: float) -> np.ndarray:
    L = length
    matrix = np.array([[12.0, 6 * L, -12.0, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                       [-12.0, -6 * L, 12.0, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])
    return matrix / L ** 3


def _bending_mass(length: float) -> np.ndarray:
    L = length
    return np.array([[156.0, 22 * L, 54.0, -13 * L], [22 * L, 4 * L * L, 13 * L, -3 * L * L],
                     [54.0, 13 * L, 156.0, -22 * L],
                     [-13 * L, -3 * L * L, -22 * L, 4 * L * L]]) / 420.0


def _rotary_mass(length: float) -> np.ndarray:
    L = length
    matrix = np.array([[36.0, 3 * L, -36.0, 3 * L], [3 * L, 4 * L * L, -3 * L, -L * L],
                       [-36.0, -3 * L, 36.0, -3 * L], [3 * L, -L * L, -3 * L, 4 * L * L]])
    return matrix / (30.0 * L)


def element_matrices(length: float, section: Section, material: Material,
                     rotary_inertia: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Local stiffness and consistent mass (12, 12) of a uniform Euler-Bernoulli beam.

    DOF order u1 v1 w1 rx1 ry1 rz1 u2 v2 w2 rx2 ry2 rz2 in the element's local axes (x from i
    to j). Stiffness: EA/L axial, GJ/L torsion, EIz in the x-y plane, EIy in the x-z plane.
    Mass: rho A L translation (linear axial, cubic Hermite lateral), rho (Iy + Iz) L torsional
    rotary inertia (linear); with ``rotary_inertia`` also the bending rotary inertia rho Iz,
    rho Iy (Przemieniecki's consistent matrices).
    """
    L = float(length)
    E, G, rho = material.E, material.G, material.rho
    A, Iy, Iz, J = section.area, section.Iy, section.Iz, section.J
    k = np.zeros((12, 12))
    m = np.zeros((12, 12))
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]])
    bar_mass = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    for (a, b), stiff, mass in (((0, 6), E * A / L, rho * A * L),
                                ((3, 9), G * J / L, rho * section.polar * L)):
        k[np.ix_((a, b), (a, b))] = stiff * bar
        m[np.ix_((a, b), (a, b))] = mass * bar_mass
    kb, mb, rb = _bending_stiffness(L), _bending_mass(L), _rotary_mass(L)
    for dofs, inertia, flip in ((_BEND_XY, Iz, np.eye(4)), (_BEND_XZ, Iy, _FLIP)):
        idx = np.ix_(dofs, dofs)
        k[idx] = E * inertia * flip @ kb @ flip
        m[idx] = rho * A * L * flip @ mb @ flip
        if rotary_inertia:
            m[idx] += rho * inertia * flip @ rb @ flip
    return k, m


def element_axes(start: np.ndarray, end: np.ndarray,
                 orientation: np.ndarray) -> np.ndarray:
    """Rows: the element's local x, y, z axes in global components (a rotation matrix
    Lambda, u_local = Lambda u_global). x from ``start`` to ``end``; y the component of
    ``orientation`` normal to x; z = x cross y. No validation (see ``validate``)."""
    x = np.asarray(end, dtype=float) - np.asarray(start, dtype=float)
    x = x / np.linalg.norm(x)
    o = np.asarray(orientation, dtype=float)
    y = o - (o @ x) * x
    y = y / np.linalg.norm(y)
    return np.vstack([x, y, np.cross(x, y)])


# ---------------------------------------------------------------------------------------------
# Validation and assembly
# ---------------------------------------------------------------------------------------------


def _positive(value, what: str) -> None:
    if not (isinstance(value, (int, float, np.floating, np.integer))
            and math.isfinite(value) and value > 0.0):
        raise FEModelError(f'{what} = {value!r}, expected a finite value > 0')


def validate(model: FrameModel) -> None:
    """Raise FEModelError naming the first malformed item of ``model``: node array, element
    node indices, zero-length elements, orientation parallel to an element, non-positive
    E, G, rho, area, Iy, Iz, J, point masses (index, mass >= 0, inertia symmetric positive
    semi-definite), clamped node indices, and free nodes on no element."""
    where = f'frame model {model.name!r}'
    nodes = np.asarray(model.nodes, dtype=float)
    if nodes.ndim != 2 or nodes.shape[1] != 3 or nodes.shape[0] < 2:
        raise FEModelError(f'{where}: nodes have shape {np.shape(model.nodes)}, '
                           'expected (N, 3) with N >= 2')
    if not np.all(np.isfinite(nodes)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(nodes), axis=1))[0])
        raise FEModelError(f'{where}: node {bad} has non-finite coordinates {nodes[bad]}')
    count = nodes.shape[0]
    extent = max(float(np.ptp(nodes, axis=0).max()), 1e-300)
    if not model.elements:
        raise FEModelError(f'{where}: no elements')
    used = np.zeros(count, dtype=bool)
    for n, el in enumerate(model.elements):
        tag = f'{where}: element {n} ({el.i}, {el.j})'
        for end in (el.i, el.j):
            if not isinstance(end, (int, np.integer)) or not 0 <= end < count:
                raise FEModelError(f'{tag}: node index {end!r} out of range 0..{count - 1}')
        if el.i == el.j:
            raise FEModelError(f'{tag}: both ends are node {el.i} (zero-length element)')
        vector = nodes[el.j] - nodes[el.i]
        length = float(np.linalg.norm(vector))
        if length <= 1e-9 * extent:
            raise FEModelError(f'{tag}: zero-length element (length {length:.3e} m, nodes at '
                               f'{nodes[el.i]} and {nodes[el.j]})')
        o = np.asarray(el.orientation, dtype=float)
        if o.shape != (3,) or not np.all(np.isfinite(o)) or np.linalg.norm(o) == 0.0:
            raise FEModelError(f'{tag}: orientation {el.orientation!r}, expected a finite '
                               'non-zero 3-vector')
        sine = np.linalg.norm(np.cross(vector / length, o / np.linalg.norm(o)))
        if sine < 1e-6:
            raise FEModelError(f'{tag}: orientation {tuple(o.tolist())} is parallel to the '
                               f'element axis {tuple(np.round(vector / length, 6).tolist())}'
                               ' (it must give the local y axis: any vector not along the '
                               'element)')
        m = el.material
        for label in ('E', 'G', 'rho'):
            _positive(getattr(m, label), f'{tag}: material {m.name!r} {label}')
        s = el.section
        for label in ('area', 'Iy', 'Iz', 'J'):
            _positive(getattr(s, label), f'{tag}: section {s.name!r} {label}')
        used[[el.i, el.j]] = True
    for n, pm in enumerate(model.point_masses):
        tag = f'{where}: point mass {n}'
        if not isinstance(pm.node, (int, np.integer)) or not 0 <= pm.node < count:
            raise FEModelError(f'{tag}: node index {pm.node!r} out of range 0..{count - 1}')
        if not (math.isfinite(pm.mass) and pm.mass >= 0.0):
            raise FEModelError(f'{tag} at node {pm.node}: mass {pm.mass!r} kg, expected '
                               'finite and >= 0')
        inertia = np.asarray(pm.inertia, dtype=float)
        if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
            raise FEModelError(f'{tag} at node {pm.node}: inertia has shape '
                               f'{inertia.shape}, expected a finite (3, 3) matrix')
        scale = max(float(np.abs(inertia).max()), 1e-300)
        if np.abs(inertia - inertia.T).max() > 1e-12 * scale:
            raise FEModelError(f'{tag} at node {pm.node}: inertia is not symmetric')
        smallest = float(np.linalg.eigvalsh(inertia)[0])
        if smallest < -1e-12 * scale:
            raise FEModelError(f'{tag} at node {pm.node}: inertia not positive semi-definite '
                               f'(smallest eigenvalue {smallest:.3e} kg m^2)')
    for node in model.fixed:
        if not isinstance(node, (int, np.integer)) or not 0 <= node < count:
            raise FEModelError(f'{where}: clamped node index {node!r} out of range '
                               f'0..{count - 1}')
    loose = [int(i) for i in np.flatnonzero(~used) if i not in set(model.fixed)]
    if loose:
        raise FEModelError(f'{where}: node(s) {loose[:10]} on no element and not clamped '
                           '(their DOFs would have no stiffness)')


def assemble(model: FrameModel, rotary_inertia: bool = False,
             sparse: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness K and mass M (6N, 6N) of ``model``, no DOF removed.

    Each element's local matrices (``element_matrices``) are turned to global axes,
    K_e = T^T k T with T = blockdiag(Lambda x 4); point masses add m I3 to their node's
    translation block and their inertia to its rotation block. Returns dense arrays, or CSR
    matrices with ``sparse``.
    """
    validate(model)
    nodes = np.asarray(model.nodes, dtype=float)
    size = 6 * nodes.shape[0]
    rows, cols, k_vals, m_vals = [], [], [], []
    for el in model.elements:
        lam = element_axes(nodes[el.i], nodes[el.j], el.orientation)
        T = np.kron(np.eye(4), lam)
        k, m = element_matrices(np.linalg.norm(nodes[el.j] - nodes[el.i]), el.section,
                                el.material, rotary_inertia)
        dofs = np.concatenate([np.arange(6 * el.i, 6 * el.i + 6),
                               np.arange(6 * el.j, 6 * el.j + 6)])
        r, c = np.meshgrid(dofs, dofs, indexing='ij')
        rows.append(r.ravel())
        cols.append(c.ravel())
        k_vals.append((T.T @ k @ T).ravel())
        m_vals.append((T.T @ m @ T).ravel())
    for pm in model.point_masses:
        block = np.zeros((6, 6))
        block[0:3, 0:3] = pm.mass * np.eye(3)
        block[3:6, 3:6] = np.asarray(pm.inertia, dtype=float)
        dofs = np.arange(6 * pm.node, 6 * pm.node + 6)
        r, c = np.meshgrid(dofs, dofs, indexing='ij')
        rows.append(r.ravel())
        cols.append(c.ravel())
        k_vals.append(np.zeros(36))
        m_vals.append(block.ravel())
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    K = scipy.sparse.coo_matrix((np.concatenate(k_vals), (rows, cols)), (size, size)).tocsr()
    M = scipy.sparse.coo_matrix((np.concatenate(m_vals), (rows, cols)), (size, size)).tocsr()
    # exact symmetry (the element matrices are symmetric up to round-off of T^T k T)
    K = (K + K.T) * 0.5
    M = (M + M.T) * 0.5
    if sparse:
        return K.tocsr(), M.tocsr()
    return K.toarray(), M.toarray()


def transformed(model: FrameModel, dcm: np.ndarray, offset=(0.0, 0.0, 0.0),
                name: str | None = None) -> FrameModel:
    """The same structure turned by ``dcm`` and moved by ``offset`` [m]: nodes
    r -> dcm r + offset, element orientations -> dcm o, point-mass inertias -> dcm I dcm^T.
    With dcm = C_A^S and offset = R this takes a model in appendage coordinates to the body
    frame; with dcm = C^T and offset = -C^T R, back."""
    dcm = np.asarray(dcm, dtype=float)
    if dcm.shape != (3, 3) or not np.allclose(dcm @ dcm.T, np.eye(3), atol=1e-12) \
            or np.linalg.det(dcm) < 0.0:
        raise FEModelError(f'transformed: dcm {dcm.tolist()} is not a rotation matrix')
    offset = np.asarray(offset, dtype=float)
    elements = tuple(Element(el.i, el.j, el.section, el.material,
                             tuple(float(v) for v in dcm @ np.asarray(el.orientation, float)))
                     for el in model.elements)
    masses = tuple(PointMass(pm.node, pm.mass, dcm @ np.asarray(pm.inertia, float) @ dcm.T)
                   for pm in model.point_masses)
    return FrameModel(np.asarray(model.nodes, dtype=float) @ dcm.T + offset, elements, masses,
                      model.fixed, model.name if name is None else name)


def fixed_dofs(model: FrameModel) -> np.ndarray:
    """Indices of the clamped DOFs (all six of every node in ``model.fixed``), sorted."""
    nodes = sorted(set(int(n) for n in model.fixed))
    return np.array([6 * n + d for n in nodes for d in range(6)], dtype=int)


def floating_nodes(model: FrameModel) -> list[int]:
    """Nodes with no path of elements to a clamped node.

    Every element (all of E, G, A, Iy, Iz, J > 0) ties all six DOFs of its two ends, so a
    frame has zero-energy motions (rigid-body modes, mechanisms) exactly when some connected
    part holds no clamped node; this is that part.
    """
    count = model.node_count
    ends = np.array([(el.i, el.j) for el in model.elements], dtype=int).reshape(-1, 2)
    graph = scipy.sparse.coo_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])),
                                    (count, count))
    _, label = scipy.sparse.csgraph.connected_components(graph, directed=False)
    held = {label[n] for n in model.fixed}
    return [int(n) for n in range(count) if label[n] not in held]


# ---------------------------------------------------------------------------------------------
# Eigen-solution
# ---------------------------------------------------------------------------------------------


def solve_modes(model: FrameModel, count: int, rotary_inertia: bool = False,
                dense_limit: int = DENSE_LIMIT) -> FEModes:
    """The lowest ``count`` interface-fixed (cantilevered) modes of ``model``.

    The DOFs of the ``fixed`` nodes are removed, K_ff phi = omega^2 M_ff phi is solved
    (scipy.linalg.eigh up to ``dense_limit`` free DOFs, else scipy.sparse.linalg.eigsh in
    shift-invert about a small negative shift) and the shapes are put back into 6N vectors
    with zeros at the clamped DOFs, mass-normalised.

    Raises:
        FEModelError: a malformed model (``validate``), no clamped node, ``count`` not in
            1..free DOFs, a mass matrix not positive definite on the free DOFs, or a
            zero-frequency mode among the lowest ``count`` (a mechanism, or a structure not
            held by its clamped nodes): "rigid-body mode(s) left in a cantilevered set".
    """
    where = f'frame model {model.name!r}'
    validate(model)
    if not model.fixed:
        raise FEModelError(f'{where}: no clamped node (fixed = ()): interface-fixed modes '
                           'need the interface nodes clamped')
    size = 6 * model.node_count
    clamped = fixed_dofs(model)
    free = np.setdiff1d(np.arange(size), clamped)
    if not isinstance(count, (int, np.integer)) or not 1 <= count <= free.size:
        raise FEModelError(f'{where}: count = {count!r} modes asked, expected 1..{free.size} '
                           f'(the free DOFs: {model.node_count} nodes, '
                           f'{len(set(model.fixed))} clamped)')
    use_sparse = free.size > dense_limit
    K, M = assemble(model, rotary_inertia, sparse=use_sparse)
    floating = floating_nodes(model)
    if floating:
        # a part not connected to a clamped node moves rigidly: six zero-frequency modes
        K_d = K.toarray() if use_sparse else K
        M_d = M.toarray() if use_sparse else M
        lowest = scipy.linalg.eigh(K_d[np.ix_(free, free)], M_d[np.ix_(free, free)],
                                   eigvals_only=True,
                                   subset_by_index=[0, min(6, free.size) - 1])
        raise FEModelError(
            f'{where}: rigid-body mode(s) left in a cantilevered set: omega='
            f'{np.array2string(np.sqrt(np.abs(lowest)), precision=3)} rad/s: node(s) '
            f'{floating[:12]}{" ..." if len(floating) > 12 else ""} not connected by '
            f'elements to a clamped node {list(model.fixed)}')
    K_ff = K[free][:, free]
    M_ff = M[free][:, free]
    diag_m = M_ff.diagonal()
    if np.any(diag_m <= 0.0):
        dof = int(free[np.flatnonzero(diag_m <= 0.0)[0]])
        raise FEModelError(f'{where}: DOF {DOF_NAMES[dof % 6]} of node {dof // 6} has no mass '
                           '(mass matrix not positive definite on the free DOFs)')
    scale = float(np.max(K_ff.diagonal() / diag_m))
    if use_sparse:
        # K - sigma M is positive definite for sigma < 0 even with a mechanism; close to
        # zero so that the lowest modes converge fast
        shift = -10.0 * MECHANISM_RATIO * scale
        values, vectors = scipy.sparse.linalg.eigsh(K_ff.tocsc(), k=int(count),
                                                    M=M_ff.tocsc(), sigma=shift, which='LM')
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
        # eigsh normalises to M-norm 1 already; renormalise to remove round-off
        vectors = vectors / np.sqrt(np.einsum('ik,ik->k', vectors, M_ff @ vectors))
    else:
        try:
            values, vectors = scipy.linalg.eigh(K_ff, M_ff, subset_by_index=[0, count - 1])
        except np.linalg.LinAlgError as err:
            smallest = float(scipy.linalg.eigvalsh(M_ff, subset_by_index=[0, 0])[0])
            raise FEModelError(f'{where}: mass matrix not positive definite on the free DOFs '
                               f'(smallest eigenvalue {smallest:.3e})') from err
    zero = values <= MECHANISM_RATIO * scale
    if np.any(zero):
        omega_bad = np.sqrt(np.abs(values[zero]))
        raise FEModelError(
            f'{where}: rigid-body mode(s) left in a cantilevered set: omega='
            f'{np.array2string(omega_bad, precision=3)} rad/s (modes '
            f'{np.flatnonzero(zero).tolist()}; omega^2 below {MECHANISM_RATIO:g} x the '
            f'largest diagonal stiffness/mass ratio {scale:.3e}): ill-conditioned, or a '
            'stiffness many decades below the rest')
    shapes = np.zeros((size, int(count)))
    shapes[free] = vectors
    sign = np.sign(shapes[np.argmax(np.abs(shapes), axis=0), np.arange(count)])
    shapes *= sign
    if use_sparse:
        K, M = K.toarray(), M.toarray()
    return FEModes(nodes=np.asarray(model.nodes, dtype=float).copy(), K=K, M=M,
                   shapes=shapes, omega=np.sqrt(values), fixed_dofs=clamped)


def modal_set(model: FrameModel, count: int, origin=None, damping=0.0,
              name: str | None = None, rotary_inertia: bool = False) -> ModalSet:
    """The lowest ``count`` interface-fixed modes of ``model`` as a ModalSet about ``origin``.

    P, H (3, n) are the translation and rotation rows of R_O^T M Phi (apcs_dynamics.modal
    .modal_momenta) on the full mass matrix (clamped nodes included: their DOFs do not move,
    but the consistent mass couples them to the free ones); mass, centre of mass and inertia
    about ``origin`` from the same M (modal.rigid_mass_properties). The shapes are checked
    (checks.check_fe_modes: sizes, symmetric definite M, mass-normalised, no rigid-body mode).

    Args:
        model: the frame, its interface nodes in ``fixed``.
        count: number of modes.
        origin: O_A (3,) [m] in the model's coordinates, default (0, 0, 0).
        damping: zeta, a scalar for every mode or (count,) [1].
        name: the ModalSet's name, default the model's.
        rotary_inertia: include the bending rotary inertia (see ``element_matrices``).
    """
    from .checks import check_fe_modes

    modes = solve_modes(model, count, rotary_inertia)
    origin = np.zeros(3) if origin is None else np.asarray(origin, dtype=float)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise FEModelError(f'frame model {model.name!r}: origin {origin!r}, expected a '
                           'finite 3-vector [m]')
    zeta = np.broadcast_to(np.asarray(damping, dtype=float), (int(count),)).copy() \
        if np.ndim(damping) == 0 else np.asarray(damping, dtype=float)
    if zeta.shape != (int(count),) or not np.all(np.isfinite(zeta)) or np.any(zeta < 0.0):
        raise FEModelError(f'frame model {model.name!r}: damping {damping!r}, expected a '
                           f'scalar or ({count},) array of finite values >= 0')
    check_fe_modes(modes.nodes, modes.M, modes.shapes, modes.omega,
                   where=f'frame model {model.name!r}', fixed=tuple(model.fixed))
    momenta = modal.modal_momenta(modes.M, modes.shapes, modes.nodes, origin)
    rigid = modal.rigid_mass_properties(modes.M, modes.nodes, origin)
    return ModalSet(
        name=model.name if name is None else name, frequencies=modes.omega, damping=zeta,
        P=momenta.P, H=momenta.H, origin=origin, mass=rigid.mass,
        center_of_mass=origin + rigid.first_moment / rigid.mass, inertia=rigid.inertia,
        nodes=modes.nodes, mass_matrix=modes.M, shapes=modes.shapes,
        source=(f'apcs_structures.frame: {len(model.elements)} Euler-Bernoulli beam elements,'
                f' consistent mass{" with bending rotary inertia" if rotary_inertia else ""}, '
                f'{len(model.point_masses)} point masses, clamped nodes {list(model.fixed)}'),
        extra={'fixed': tuple(int(n) for n in model.fixed)})
