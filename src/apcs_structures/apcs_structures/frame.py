"""A small 3-D frame FE model: Euler-Bernoulli beam elements with consistent mass.

Data model (fixed: ``calculix`` writes the same model as a CalculiX deck):

- ``Material(E, G, rho)`` [Pa, Pa, kg/m^3];
- ``Section(area, Iy, Iz, J)`` [m^2, m^4, m^4, m^4]: Iy, Iz second moments about the
  element's local y and z axes, J the torsion constant; ``polar`` (Iy + Iz) is used for the
  rotary (torsional) mass; optional ``shape`` ('rect' with ``dims`` (a, b) or 'pipe' with
  ``dims`` (r_outer, t), or None for a general section) is what the CalculiX deck uses;
- ``Element(i, j, section, material, orientation)``: nodes i, j (0-based); ``orientation`` a
  vector in the local x-y plane, not parallel to the element (local y is its component normal
  to x; z = x cross y);
- ``PointMass(node, mass, inertia)``: a lumped mass [kg] with an inertia (3, 3) [kg m^2] about
  the node;
- ``FrameModel(nodes, elements, point_masses, fixed)``: ``fixed`` the node indices clamped
  (all six DOFs) - the interface points of an interface-fixed (cantilevered) model.

Node DOF order: ux uy uz rx ry rz.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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
