"""Plant parameters: the validated content of a plant file (docs/PLANT_FILE.md).

:func:`parse_plant` validates a parsed YAML plant file into a frozen :class:`PlantParams`.
Every check that needs only the file is done here; the check that needs the assembled equations
(the mass matrix is positive definite) is done by :func:`apcs_dynamics.assembly.assemble`, which
``apcs_dynamics.plant.load_plant`` runs before it returns, so a plant that loads is a plant
that integrates. (This module does not import the assembly: the assembly imports it.)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ModalDataError, ParameterError
from .modal import ModalMomenta, check_modal_data, lumped_mass_matrix, modal_momenta
from .quantities import Section

SCHEMA_VERSION = 1
BODY_DOFS = ('rx', 'ry', 'rz', 'tx', 'ty', 'tz')
APPENDAGE_KINDS = ('reflector', 'paddle', 'generic')
MAX_FREQUENCY = 1e6   # rad/s (160 kHz): far above any structural mode of a pointing model; the
# solvers lose every digit of the low modes against one of 1e10 rad/s or more
DEFAULT_BODY_SENSITIVITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


@dataclass(frozen=True)
class BodyParams:
    """Rigid main body; mass properties are those of the whole spacecraft (docs/MODEL.md J)."""

    dofs: tuple[str, ...]
    mass: float                      # [kg]
    center_of_mass: np.ndarray       # [m] (3,), body frame, from the body origin
    inertia: np.ndarray              # [kg m^2] (3, 3) about the body origin
    has_wheels: bool = False
    wheel_momentum: np.ndarray = field(default_factory=lambda: np.zeros(3))  # [N m s]

    @property
    def rotation_axes(self) -> tuple[int, ...]:
        return tuple(i for i, name in enumerate(BODY_DOFS[:3]) if name in self.dofs)

    @property
    def translation_axes(self) -> tuple[int, ...]:
        return tuple(i for i, name in enumerate(BODY_DOFS[3:]) if name in self.dofs)


@dataclass(frozen=True)
class AppendageParams:
    """Multipoint-connected flexible appendage (docs/MODEL.md section 1)."""

    name: str
    kind: str
    origin_B: np.ndarray            # R [m] (3,)
    dcm_BA: np.ndarray              # C_A^S (3, 3)
    mass: float                     # [kg]
    omega: np.ndarray               # [rad/s] (n,)
    zeta: np.ndarray                # [1] (n,)
    momenta: ModalMomenta           # P [kg^0.5], H [kg^0.5 m] about O_A, appendage frame
    beam_sensitivity: np.ndarray    # K_V [rad kg^-0.5 m^-1] (2, n)

    @property
    def mode_count(self) -> int:
        return self.omega.shape[0]


@dataclass(frozen=True)
class DriveAxis:
    """One APM drive axis, in the boom frame."""

    name: str
    axis: np.ndarray                     # unit vector (3,)
    displacement_direction: np.ndarray   # unit vector (3,)


@dataclass(frozen=True)
class SubreflectorParams:
    """Flexible boom with an APM-driven rigid subreflector at its tip (docs/MODEL.md section 2)."""

    name: str
    axes: tuple[DriveAxis, ...]
    boom_origin_B: np.ndarray       # [m] (3,)
    boom_dcm_BA: np.ndarray         # (3, 3)
    omega: np.ndarray               # w_ASB [rad/s] (n,)
    zeta: np.ndarray                # zeta_ASB (n,)
    boom_momenta: ModalMomenta      # bare boom, about its root, boom frame
    tip_position: np.ndarray        # drive centre [m] (3,), boom frame
    tip_translation: np.ndarray     # Phi_AS [kg^-0.5] (3, n), boom frame
    tip_rotation: np.ndarray        # Phi'_AS [kg^-0.5 m^-1] (3, n), boom frame
    mass: float                     # [kg]
    center_of_mass: np.ndarray      # [m] (3,) from the drive centre, boom frame
    inertia: np.ndarray             # [kg m^2] (3, 3) about the drive centre, boom frame
    bearing_stiffness: np.ndarray   # k_p [N m/rad] (n_axes,)
    bearing_damping: np.ndarray     # [N m s/rad] (n_axes,)
    drive_ratio: np.ndarray         # K_B (2, n_axes)
    gamma: float                    # [rad/m]
    beam_sensitivity: np.ndarray | None  # K_E override (2, n) or None for Eq. 24

    @property
    def mode_count(self) -> int:
        return self.omega.shape[0]

    @property
    def axis_names(self) -> tuple[str, ...]:
        return tuple(axis.name for axis in self.axes)


@dataclass(frozen=True)
class PlantParams:
    """Everything a plant file says, validated."""

    name: str
    description: str
    body: BodyParams
    appendages: tuple[AppendageParams, ...]
    subreflector: SubreflectorParams | None
    body_sensitivity: np.ndarray    # (2, 3) beam angles per body rotation
    path: Path | None = None


def parse_plant(data: dict, path: str | Path = '<memory>') -> PlantParams:
    """Validate an already-parsed plant mapping (``plant.load_plant`` reads a file)."""
    top = Section(data, path)
    version = top.raw('apcs_plant')
    if isinstance(version, bool) or version != SCHEMA_VERSION:
        raise top.error(f'schema version {version!r} is not supported; expected '
                        f'{SCHEMA_VERSION}', 'apcs_plant')
    name = top.text('name')
    description = top.text('description')
    body = _parse_body(top.section('body'))
    appendages = tuple(_parse_appendage(s) for s in top.sections('appendages'))
    sub_section = top.section('subreflector', required=False)
    subreflector = _parse_subreflector(sub_section) if sub_section else None
    beam = top.section('beam', required=False)
    sensitivity = DEFAULT_BODY_SENSITIVITY.copy()
    if beam is not None:
        sensitivity = beam.quantity('body_sensitivity', '1', (2, 3), required=False,
                                    default=sensitivity)
        beam.finish()
    top.finish()
    names = [a.name for a in appendages] + ([subreflector.name] if subreflector else [])
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise top.error(f'appendage names {duplicates} are used more than once; '
                        'expected unique names')
    return PlantParams(name, description, body, appendages, subreflector, sensitivity,
                       Path(path))


def _parse_body(section: Section) -> BodyParams:
    dofs_raw = section.raw('dofs', default=list(BODY_DOFS), required=False)
    if (not isinstance(dofs_raw, list) or any(d not in BODY_DOFS for d in dofs_raw)
            or len(set(dofs_raw)) != len(dofs_raw)):
        raise section.error(f'got {dofs_raw!r}, expected a list of distinct names from '
                            f'{list(BODY_DOFS)}', 'dofs')
    mass = section.quantity('mass', 'kg', minimum=0.0, exclusive_minimum=True)
    com = section.quantity('center_of_mass', 'm', (3,))
    inertia = section.quantity('inertia', 'kg m^2', (3, 3))
    _check_spd(section, 'inertia', inertia)
    wheels = section.section('wheels', required=False)
    momentum = np.zeros(3)
    if wheels is not None:
        momentum = wheels.quantity('momentum', 'N m s', (3,))
        wheels.finish()
    section.finish()
    return BodyParams(tuple(d for d in BODY_DOFS if d in dofs_raw), mass, com, inertia,
                      wheels is not None, momentum)


def _parse_modes(section: Section) -> tuple[np.ndarray, np.ndarray, int]:
    omega = section.quantity('frequencies', 'rad/s', None, minimum=0.0,
                             exclusive_minimum=True, below=MAX_FREQUENCY)
    if np.ndim(omega) != 1 or np.size(omega) == 0:
        raise section.error(f'expected a non-empty list of frequencies, got shape '
                            f'{np.shape(omega)}', 'frequencies')
    count = omega.shape[0]
    zeta = section.quantity('damping', '1', (count,), minimum=0.0, below=1.0)
    return omega, zeta, count


def _parse_frame(section: Section, origin_key: str = 'origin') -> tuple[np.ndarray, np.ndarray]:
    origin = section.quantity(origin_key, 'm', (3,))
    dcm = section.quantity('dcm_BA', '1', (3, 3), required=False, default=np.eye(3))
    orthogonality = np.max(np.abs(dcm @ dcm.T - np.eye(3)))
    if orthogonality > 1e-6 or np.linalg.det(dcm) < 0:
        raise section.error(f'not a proper rotation matrix (max |C C^T - I| = '
                            f'{orthogonality:.2e}, det {np.linalg.det(dcm):.3f}); expected '
                            'an orthonormal matrix with determinant +1', 'dcm_BA')
    return origin, dcm


def _parse_momenta(section: Section, count: int) -> ModalMomenta:
    """P and H given directly, or computed from an ``fe`` block."""
    if section.has('fe'):
        if section.has('P') or section.has('H'):
            raise section.error('give either P and H or fe, not both', 'fe')
        return _parse_fe(section.section('fe'), count)
    P = section.quantity('P', 'kg^0.5', (3, count))
    H = section.quantity('H', 'kg^0.5 m', (3, count))
    return ModalMomenta(P, H)


def _parse_fe(section: Section, count: int) -> ModalMomenta:
    nodes = section.quantity('nodes', 'm', None)
    if nodes.ndim != 2 or nodes.shape[1] != 3:
        raise section.error(f'nodes have shape {nodes.shape}, expected (N, 3)', 'nodes')
    node_count = nodes.shape[0]
    if section.has('mass_matrix'):
        if section.has('nodal_mass'):
            raise section.error('give either mass_matrix or nodal_mass, not both', 'mass_matrix')
        mass_matrix = section.quantity('mass_matrix', '1', (6 * node_count, 6 * node_count))
    else:
        nodal_mass = section.quantity('nodal_mass', 'kg', (node_count,), minimum=0.0)
        inertia = section.quantity('nodal_inertia', 'kg m^2', None, required=False)
        try:
            mass_matrix = lumped_mass_matrix(nodal_mass, inertia)
        except ModalDataError as exc:
            raise section.error(str(exc), 'nodal_inertia') from None
    modes = section.quantity('modes', 'kg^-0.5', (6 * node_count, count))
    section.finish()
    try:
        check_modal_data(mass_matrix, modes, nodes, where='modes')
    except ModalDataError as exc:
        raise section.error(str(exc)) from None
    return modal_momenta(mass_matrix, modes, nodes)


def _parse_appendage(section: Section) -> AppendageParams:
    name = section.text('name')
    kind = section.text('kind', required=False, default='generic', choices=APPENDAGE_KINDS)
    origin, dcm = _parse_frame(section)
    mass = section.quantity('mass', 'kg', minimum=0.0, exclusive_minimum=True)
    omega, zeta, count = _parse_modes(section)
    momenta = _parse_momenta(section, count)
    k_v = section.quantity('beam_sensitivity', 'kg^-0.5 m^-1', (2, count), required=False,
                           default=np.zeros((2, count)))
    section.finish()
    return AppendageParams(name, kind, origin, dcm, mass, omega, zeta, momenta, k_v)


def _parse_axis(section: Section) -> DriveAxis:
    name = section.text('name')
    vectors = []
    for key in ('axis', 'displacement_direction'):
        vector = section.quantity(key, '1', (3,))
        norm = np.linalg.norm(vector)
        if abs(norm - 1.0) > 1e-6:
            raise section.error(f'vector {vector.tolist()} has length {norm:.6g}; expected a '
                                'unit vector', key)
        vectors.append(vector)
    section.finish()
    return DriveAxis(name, vectors[0], vectors[1])


def _parse_subreflector(section: Section) -> SubreflectorParams:
    name = section.text('name')
    axes = tuple(_parse_axis(s) for s in section.sections('axes', required=True))
    if len(axes) not in (1, 2):
        raise section.error(f'got {len(axes)} drive axes, expected 1 or 2', 'axes')
    axis_names = [a.name for a in axes]
    if len(set(axis_names)) != len(axis_names):
        raise section.error(f'drive axis names {axis_names} repeat; expected distinct names',
                            'axes')
    n_axes = len(axes)
    boom = section.section('boom')
    boom_origin, boom_dcm = _parse_frame(boom)
    omega, zeta, count = _parse_modes(boom)
    boom_momenta = _parse_momenta(boom, count)
    tip_position = boom.quantity('tip_position', 'm', (3,))
    tip_translation = boom.quantity('tip_translation', 'kg^-0.5', (3, count))
    tip_rotation = boom.quantity('tip_rotation', 'kg^-0.5 m^-1', (3, count))
    boom.finish()
    mass = section.quantity('mass', 'kg', minimum=0.0, exclusive_minimum=True)
    com = section.quantity('center_of_mass', 'm', (3,))
    inertia = section.quantity('inertia', 'kg m^2', (3, 3))
    _check_spd(section, 'inertia', inertia)
    k_p = section.quantity('bearing_stiffness', 'N m/rad', (n_axes,), minimum=0.0)
    c_p = section.quantity('bearing_damping', 'N m s/rad', (n_axes,), required=False,
                           default=np.zeros(n_axes), minimum=0.0)
    k_b = section.quantity('drive_ratio', '1', (2, n_axes))
    gamma = section.quantity('gamma', 'rad/m')
    k_e = section.quantity('beam_sensitivity', 'kg^-0.5 m^-1', (2, count), required=False)
    section.finish()
    return SubreflectorParams(name, axes, boom_origin, boom_dcm, omega, zeta, boom_momenta,
                              tip_position, tip_translation, tip_rotation, mass, com, inertia,
                              k_p, c_p, k_b, gamma, k_e)


def _check_spd(section: Section, key: str, matrix: np.ndarray) -> None:
    asym = np.max(np.abs(matrix - matrix.T))
    if asym > 1e-9 * max(np.max(np.abs(matrix)), 1e-300):
        raise section.error(f'matrix is not symmetric (max |A - A^T| = {asym:.3e}); '
                            'expected a symmetric positive definite inertia', key)
    smallest = np.linalg.eigvalsh(matrix)[0]
    if smallest <= 0:
        raise section.error(f'matrix is not positive definite (smallest eigenvalue '
                            f'{smallest:.3e}); expected a symmetric positive definite inertia',
                            key)


__all__ = ['AppendageParams', 'BodyParams', 'DriveAxis', 'ParameterError', 'PlantParams',
           'SubreflectorParams', 'parse_plant']
