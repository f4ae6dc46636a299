"""ModalSet: the interface-fixed modal data of one flexible appendage.

The currency between the FE model (``frame``), the importers (``calculix``, ``flex42``), the
exporters and the plant file. Quantities (docs/MODEL.md section 1):

- ``frequencies`` w_k [rad/s] and ``damping`` zeta_k [1], (n,);
- ``P`` (3, n) [kg^0.5], modal momentum sum m_i phi_i;
- ``H`` (3, n) [kg^0.5 m], modal angular momentum about ``origin``;
- ``origin`` (3,) [m], the point O_A about which H is taken, in the FE model's coordinates;
- rigid mass properties: ``mass`` [kg], ``center_of_mass`` (3,) [m], ``inertia`` (3, 3)
  [kg m^2] about ``origin``;
- optionally the FE data they came from: ``nodes`` (N, 3), ``mass_matrix`` (6N, 6N) and
  ``shapes`` (6N, n), DOF order ux uy uz rx ry rz per node, mass-normalised.

Moving the origin (Eq. 17): P' = P, H' = H - (r x) P with r = O' - O.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from apcs_dynamics.modal import ModalMomenta, shift_origin, skew

from .errors import FEDataError


@dataclass(frozen=True)
class ModalSet:
    name: str
    frequencies: np.ndarray
    damping: np.ndarray
    P: np.ndarray
    H: np.ndarray
    origin: np.ndarray
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    nodes: np.ndarray | None = None
    mass_matrix: np.ndarray | None = None
    shapes: np.ndarray | None = None
    source: str = ''
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = np.shape(self.frequencies)[0] if np.ndim(self.frequencies) == 1 else -1
        where = f'modal set {self.name!r}'
        if n < 0:
            raise FEDataError(f'{where}: frequencies have shape {np.shape(self.frequencies)}, '
                              'expected (n,)')
        for label, value, shape in (('damping', self.damping, (n,)),
                                    ('P', self.P, (3, n)), ('H', self.H, (3, n)),
                                    ('origin', self.origin, (3,)),
                                    ('center_of_mass', self.center_of_mass, (3,)),
                                    ('inertia', self.inertia, (3, 3))):
            if np.shape(value) != shape:
                raise FEDataError(f'{where}: {label} has shape {np.shape(value)}, '
                                  f'expected {shape}')
            if not np.all(np.isfinite(value)):
                raise FEDataError(f'{where}: {label} has non-finite values')
        if np.any(np.asarray(self.frequencies) <= 0.0) or not np.all(
                np.isfinite(self.frequencies)):
            raise FEDataError(
                f'{where}: frequencies {np.array2string(np.asarray(self.frequencies), precision=4)}'
                ' rad/s must be finite and > 0 (interface-fixed modes have no rigid-body '
                'modes)')
        if not (np.isfinite(self.mass) and self.mass > 0.0):
            raise FEDataError(f'{where}: mass {self.mass!r} kg, expected > 0')
        zeta = np.asarray(self.damping, dtype=float)
        if np.any(zeta < 0.0) or np.any(zeta >= 1.0):
            raise FEDataError(
                f'{where}: damping {np.array2string(zeta, precision=4)}, expected ratios in '
                '[0, 1) (the plant file\'s range)')

    @property
    def mode_count(self) -> int:
        return int(np.shape(self.frequencies)[0])

    def about(self, origin: np.ndarray) -> 'ModalSet':
        """The same modes with H and the inertia taken about ``origin`` (Eq. 17)."""
        origin = np.asarray(origin, dtype=float)
        offset = origin - self.origin
        c_rel_new = self.center_of_mass - origin
        c_rel_old = self.center_of_mass - self.origin
        # inertia about the centre of mass, then back out to the new origin
        i_cm = self.inertia + self.mass * skew(c_rel_old) @ skew(c_rel_old)
        inertia = i_cm - self.mass * skew(c_rel_new) @ skew(c_rel_new)
        moved = shift_origin(ModalMomenta(self.P, self.H), offset)
        return replace(self, H=moved.H, origin=origin, inertia=inertia)

    def select(self, modes) -> 'ModalSet':
        """A subset of the modes, by index."""
        index = np.asarray(modes, dtype=int)
        return replace(self, frequencies=self.frequencies[index], damping=self.damping[index],
                       P=self.P[:, index], H=self.H[:, index],
                       shapes=None if self.shapes is None else self.shapes[:, index])

    def effective_mass(self) -> np.ndarray:
        """sum_k P_k P_k^T (3, 3) [kg]: the translational mass the modes carry."""
        return self.P @ self.P.T

    def appendage_mapping(self, name: str, kind: str, origin_B, dcm_BA,
                          source: str) -> dict:
        """A plant-file ``appendages`` entry (docs/PLANT_FILE.md) for these modes, with
        H about ``self.origin`` taken as the appendage origin O_A. ``source`` says where the
        modes came from; it is written into every value's ``source``."""
        def q(value, unit, what):
            value = np.asarray(value, dtype=float)
            return {'value': value.tolist() if value.ndim else float(value), 'unit': unit,
                    'source': f'{what}; {source}'}
        return {
            'name': name, 'kind': kind,
            'origin': q(origin_B, 'm', 'appendage origin O_A in the body frame'),
            'dcm_BA': q(dcm_BA, '1', 'appendage frame to body frame'),
            'mass': q(self.mass, 'kg', 'appendage mass'),
            'frequencies': q(self.frequencies, 'rad/s', 'interface-fixed modes'),
            'damping': q(self.damping, '1', 'modal damping'),
            'P': q(self.P, 'kg^0.5', 'modal momentum, appendage frame'),
            'H': q(self.H, 'kg^0.5 m', 'modal angular momentum about O_A, appendage frame'),
        }
