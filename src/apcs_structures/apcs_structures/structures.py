"""Representative ETS-VI appendages as frame models (``frame.FrameModel``).

The paper gives no structural data (docs/MODEL.md section 4). The sizes and masses below follow
tools/derive_ets6_plant.py (its header gives the public figures and the reasoning); docs/FE.md
tabulates them. Each builder returns a ``Structure``: the FrameModel (interface nodes clamped)
plus the node groups and the numbers it was built from.

- ``paddle``: one solar wing, 2 m braced CFRP yoke + 4 panels of 3 x 2.4 m (12 m), 89.5 kg;
  panels as a fishbone grid (an equivalent centre-line spine with cross-members at every
  station carrying the panel mass to the edges, so that the width inertia is the plate's).
  The spine's Iy, Iz, J are tuned so that the first out-of-plane bending, torsion and
  in-plane bending modes fall at the ETS-VI frequencies (0.12, 0.40, 0.70 Hz), or left as
  given.
- ``boom``: a CFRP tube cantilever with the subreflector + APM as a tip mass and inertia.
- ``reflector``: the 3.5 m offset dish (F = 2.8 m, offset 2.0 m) as a hub, radial CFRP
  tube ribs and a rim ring, the shell mass lumped on the rib nodes, two deployment arms to
  two hinges on the bus face (both clamped) - paper Fig. 3.
- ``reflector_one_point``: Fig. 4, the same reflector connected at ONE point A (hinge A
  clamped) through a beam AB from A to B, B the node where hinge B was (the root of arm B,
  now free); AB's E and G are those of the arms times E_R, G_R, its density a tiny fraction.
  As E_R, G_R grow, B is held ever more rigidly at A and the modes, P and H tend to those
  of ``reflector`` (Fig. 5).

All coordinates are in the body frame of tools/derive_ets6_plant.py (origin at the bus
centre, x east, y south, z toward the earth) for the reflector, so that H about the body
origin with C = E is what Fig. 5 plots; the paddle and the boom are built in their own
appendage frames with the root at the origin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import FEModelError
from .frame import Element, FrameModel, Material, PointMass, Section, solve_modes
from apcs_dynamics import modal

#: CFRP (quasi-isotropic laminate of high-modulus fibre, typical of 1990s antenna and paddle
#: structures): E 120 GPa, G 45 GPa, 1600 kg/m^3
CFRP = Material(E=120e9, G=45e9, rho=1600.0, name='cfrp')
#: aluminium alloy 6061-T6: E 69 GPa, G 26 GPa, 2700 kg/m^3
ALUMINIUM = Material(E=69e9, G=26e9, rho=2700.0, name='al6061')


@dataclass(frozen=True)
class Structure:
    """A built appendage.

    Attributes:
        model: the frame, interface nodes clamped.
        origin: a natural appendage origin O_A [m] (paddle and boom: the root; reflector:
            the hinge-line midpoint), in the model's coordinates.
        groups: node indices by part ('root', 'hinges', 'hub', 'ribs', 'rim', 'arms', ...).
        parameters: the numbers the model was built from (dimensions [m], masses [kg],
            tuned stiffnesses), JSON-serialisable.
    """

    model: FrameModel
    origin: np.ndarray
    groups: dict[str, tuple[int, ...]] = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)


def _orientation(vector: np.ndarray, preferred=(0.0, 0.0, 1.0)) -> tuple[float, float, float]:
    """``preferred`` unless nearly parallel to ``vector``, then global x or y."""
    unit = vector / np.linalg.norm(vector)
    for candidate in (preferred, (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)):
        c = np.asarray(candidate, dtype=float)
        if np.linalg.norm(np.cross(unit, c / np.linalg.norm(c))) > 0.3:
            return tuple(float(v) for v in c)
    raise AssertionError('unreachable')


class _Builder:
    """Nodes and elements accumulated by the builders."""

    def __init__(self) -> None:
        self.nodes: list[np.ndarray] = []
        self.elements: list[Element] = []
        self.masses: list[PointMass] = []

    def node(self, xyz) -> int:
        self.nodes.append(np.asarray(xyz, dtype=float))
        return len(self.nodes) - 1

    def beam(self, i: int, j: int, section: Section, material: Material,
             orientation=None) -> None:
        vector = self.nodes[j] - self.nodes[i]
        o = _orientation(vector) if orientation is None else tuple(orientation)
        self.elements.append(Element(i, j, section, material, o))

    def line(self, i: int, j: int, count: int, section: Section, material: Material,
             orientation=None) -> list[int]:
        """``count`` elements from node i to node j; returns the node indices i..j."""
        a, b = self.nodes[i], self.nodes[j]
        chain = [i] + [self.node(a + (b - a) * k / count) for k in range(1, count)] + [j]
        for p, q in zip(chain[:-1], chain[1:]):
            self.beam(p, q, section, material, orientation)
        return chain

    def mass(self, node: int, mass: float, inertia=None) -> None:
        self.masses.append(PointMass(node, float(mass),
                                     np.zeros((3, 3)) if inertia is None
                                     else np.asarray(inertia, dtype=float)))

    def model(self, fixed, name: str) -> FrameModel:
        return FrameModel(np.array(self.nodes), tuple(self.elements), tuple(self.masses),
                          tuple(int(n) for n in fixed), name)


def _beam_mass(model: FrameModel, elements) -> float:
    return float(sum(el.material.rho * el.section.area
                     * np.linalg.norm(model.nodes[el.j] - model.nodes[el.i])
                     for el in elements))


# =============================================================================================
# Solar paddle
# =============================================================================================

PADDLE_TARGETS_HZ = (0.12, 0.40, 0.70)   # out-of-plane bending, torsion, in-plane bending


def paddle(frequencies_hz: tuple[float, float, float] | None = PADDLE_TARGETS_HZ,
           panels: int = 4, panel_length: float = 3.0, width: float = 2.4,
           areal_mass: float = 2.9, yoke_length: float = 2.0, yoke_width: float = 1.0,
           root_width: float = 0.3, yoke_mass: float = 6.0, stations_per_panel: int = 4,
           spine: Section | None = None, material: Material = CFRP,
           tolerance: float = 1e-6) -> Structure:
    """One solar wing, clamped at the drive (SADM) output flange about the origin.

    Paddle frame: x along the span from the root, y in-plane across the panels, z normal to
    the cells (as tools/derive_ets6_plant.py). Parts:

    - yoke: two CFRP tubes (r 40 mm, t 1.2 mm) from the two root fittings on the drive
      flange, (0, +-``root_width``/2, 0), both clamped (the interface), to the inner hinge
      line at x = ``yoke_length``, y = +-``yoke_width``/2, braced by the two diagonals (an
      X, not joined where they cross: without them the trapezoid is a four-bar linkage, and
      a V meeting in one point an in-plane hinge, held only by the tubes' bending), and a
      crossbar of the same tube between the yoke's hinges (it carries the wing's root moments
      into the yoke); the rest of ``yoke_mass`` (hinges, brackets) as point masses at the
      two yoke-panel hinges;
    - panels: ``panels`` x ``panel_length`` along x, ``width`` across, ``areal_mass``
      [kg/m^2] (substrate, cells, harness); a centre-line spine of equivalent stiffness
      (the panels and their hinge lines smeared, section general: Iy out-of-plane, Iz
      in-plane, J torsion) with ``stations_per_panel`` elements per panel, and a CFRP
      cross-member (r 25 mm, t 0.8 mm) at every station to nodes at y = +-width/2. Each
      station's share of the panel mass (trapezoid rule along x), less the spine and
      cross-member masses, is lumped on the spine and edge nodes such that the station's
      inertia about the centre line is the uniform plate's, m w^2 / 12.

    Args:
        frequencies_hz: targets (out-of-plane bending, torsion, in-plane bending) [Hz]; the
            spine's Iy, Iz, J are scaled until the first mode of each family is within
            ``tolerance`` (relative) of its target. None: use ``spine`` as given.
        spine: the spine section (start of the tuning), default: Iy, Iz, J from the
            equivalent-beam stiffnesses of the earlier lumped model of
            tools/derive_ets6_plant.py (EI_out 1.23e4 N m^2, EI_in 4.23e5 N m^2,
            GJ 1.67e3 N m^2 in CFRP), area 4e-4 m^2.

    Returns:
        Structure; ``parameters`` holds the tuned spine (Iy, Iz, J), the frequencies found
        [Hz] and the mode index of each family.
    """
    if spine is None:
        spine = Section(area=4e-4, Iy=1.23e4 / material.E, Iz=4.23e5 / material.E,
                        J=1.67e3 / material.G, name='paddle_spine')
    yoke_tube = Section.pipe(0.040, 0.0012, name='yoke_tube')
    cross = Section.pipe(0.025, 0.0008, name='paddle_cross_member')
    built = _paddle_model(spine, yoke_tube, cross, material, panels, panel_length, width,
                          areal_mass, yoke_length, yoke_width, root_width, yoke_mass,
                          stations_per_panel)
    if frequencies_hz is None:
        found, index = _paddle_families(built)
        return replace(built, parameters={**built.parameters, 'frequencies_hz': found,
                                          'mode_index': index})
    targets = np.asarray(frequencies_hz, dtype=float)
    if targets.shape != (3,) or np.any(targets <= 0.0) or not np.all(np.isfinite(targets)):
        raise FEModelError(f'paddle: frequencies_hz {frequencies_hz!r}, expected three '
                           'finite targets > 0 Hz (out-of-plane, torsion, in-plane)')
    # f ~ (spine stiffness)^s per family, s = 1/2 while the spine dominates the compliance,
    # less where the yoke takes a share: secant steps in log space, s from the last two
    log_scale = np.zeros(3)
    slope = np.full(3, 0.5)
    previous = None
    for _ in range(40):
        scale = np.exp(log_scale)
        section = replace(spine, Iy=spine.Iy * scale[0], J=spine.J * scale[1],
                          Iz=spine.Iz * scale[2])
        built = _paddle_model(section, yoke_tube, cross, material, panels, panel_length,
                              width, areal_mass, yoke_length, yoke_width, root_width,
                              yoke_mass, stations_per_panel)
        found, index = _paddle_families(built)
        log_f = np.log(found)
        if np.all(np.abs(np.asarray(found) / targets - 1.0) < tolerance):
            break
        if previous is not None:
            step = log_scale - previous[0]
            moved = np.abs(step) > 1e-12
            slope[moved] = np.clip((log_f - previous[1])[moved] / step[moved], 0.05, 0.5)
        previous = (log_scale.copy(), log_f)
        log_scale = log_scale + (np.log(targets) - log_f) / slope
    else:
        raise FEModelError(f'paddle: tuning to {targets.tolist()} Hz did not converge '
                           f'(found {found} Hz): is a target beyond what the yoke allows?')
    return replace(built, parameters={**built.parameters, 'frequencies_hz': found,
                                      'mode_index': index,
                                      'spine': {'Iy': section.Iy, 'Iz': section.Iz,
                                                'J': section.J, 'area': section.area},
                                      'EI_out': material.E * section.Iy,
                                      'EI_in': material.E * section.Iz,
                                      'GJ': material.G * section.J})


def _paddle_model(spine, yoke_tube, cross, material, panels, panel_length, width, areal_mass,
                  yoke_length, yoke_width, root_width, yoke_mass,
                  stations_per_panel) -> Structure:
    for label, value in (('panels', panels), ('stations_per_panel', stations_per_panel)):
        if not isinstance(value, int) or value < 1:
            raise FEModelError(f'paddle: {label} = {value!r}, expected an integer >= 1')
    for label, value in (('panel_length', panel_length), ('width', width),
                         ('areal_mass', areal_mass), ('yoke_length', yoke_length),
                         ('yoke_width', yoke_width), ('root_width', root_width),
                         ('yoke_mass', yoke_mass)):
        if not (math.isfinite(value) and value > 0.0):
            raise FEModelError(f'paddle: {label} = {value!r}, expected finite and > 0')
    if yoke_width > width:
        raise FEModelError(f'paddle: yoke_width {yoke_width} m wider than the panels '
                           f'({width} m)')
    b = _Builder()
    roots = [b.node([0.0, sign * root_width / 2.0, 0.0]) for sign in (-1.0, 1.0)]
    span = panels * panel_length
    count = panels * stations_per_panel
    xs = yoke_length + span * np.arange(count + 1) / count
    half = width / 2.0
    normal = (0.0, 0.0, 1.0)
    spine_nodes, edge_nodes = [], []
    for x in xs:
        spine_nodes.append(b.node([x, 0.0, 0.0]))
        edge_nodes.append((b.node([x, -half, 0.0]), b.node([x, half, 0.0])))
    # inner hinge line: the yoke meets it at y = +-yoke_width/2
    yoke_ends = []
    for sign in (-1.0, 1.0):
        y = sign * yoke_width / 2.0
        if abs(abs(y) - half) < 1e-9:
            yoke_ends.append(edge_nodes[0][0 if sign < 0 else 1])
        else:
            yoke_ends.append(b.node([xs[0], y, 0.0]))
    yoke_nodes = []
    for root, end in zip(roots, yoke_ends):
        yoke_nodes += b.line(root, end, 2, yoke_tube, material, normal)[1:-1]
    for root, end in zip(roots, yoke_ends[::-1]):      # the X bracing (crossing, not joined)
        b.beam(root, end, yoke_tube, material, normal)
    for k, s in enumerate(spine_nodes):
        left, right = edge_nodes[k]
        if k == 0:
            inner = sorted([left, right, s] + [e for e in yoke_ends if e not in (left, right)],
                           key=lambda n: b.nodes[n][1])
            for p, q in zip(inner[:-1], inner[1:]):
                # the yoke's crossbar between its hinges, the panel frame outboard of them
                inside = max(abs(b.nodes[p][1]), abs(b.nodes[q][1])) <= yoke_width / 2.0 + 1e-9
                b.beam(p, q, yoke_tube if inside else cross, material, normal)
        else:
            b.beam(left, s, cross, material, normal)
            b.beam(s, right, cross, material, normal)
        if k > 0:
            b.beam(spine_nodes[k - 1], s, spine, material, (0.0, 1.0, 0.0))
    provisional = b.model(roots, 'paddle')
    # masses: yoke hinges take what the yoke tubes leave of yoke_mass
    yoke_elements = [el for el in provisional.elements if el.section is yoke_tube]
    tube_mass = _beam_mass(provisional, yoke_elements)
    if tube_mass > yoke_mass:
        raise FEModelError(f'paddle: yoke tubes weigh {tube_mass:.3f} kg, more than '
                           f'yoke_mass {yoke_mass} kg')
    for end in yoke_ends:
        b.mass(end, (yoke_mass - tube_mass) / 2.0)
    dx = span / count
    spine_mu = material.rho * spine.area
    for k, s in enumerate(spine_nodes):
        share = 0.5 if k in (0, count) else 1.0
        station = areal_mass * width * dx * share
        # the station's cross-member (at station 0 only outboard of the yoke's crossbar,
        # whose mass counts against yoke_mass): its mass and inertia about the centre line
        inner = yoke_width / 2.0 if k == 0 else 0.0
        mu_c = material.rho * cross.area
        cross_mass = mu_c * 2.0 * (half - inner)
        cross_inertia = mu_c * 2.0 * (half ** 3 - inner ** 3) / 3.0
        # the rest on the spine node and the two edge nodes, such that the station's inertia
        # about the centre line is the plate's: 2 m_e (w/2)^2 + cross_inertia = m w^2 / 12
        edge = (station * width ** 2 / 12.0 - cross_inertia) / (width ** 2 / 2.0)
        centre = station - share * dx * spine_mu - cross_mass - 2.0 * edge
        if centre < 0.0 or edge < 0.0:
            raise FEModelError(f'paddle: spine and cross-members outweigh the panel mass '
                               f'left at station {k} ({station:.3f} kg)')
        b.mass(s, centre)
        for e in edge_nodes[k]:
            b.mass(e, edge)
    model = b.model(roots, 'paddle')
    return Structure(model=model, origin=np.zeros(3),
                     groups={'root': tuple(roots), 'spine': tuple(spine_nodes),
                             'edges': tuple(n for pair in edge_nodes for n in pair),
                             'yoke': tuple(yoke_nodes + yoke_ends)},
                     parameters={'panels': panels, 'panel_length': panel_length,
                                 'width': width, 'areal_mass': areal_mass,
                                 'yoke_length': yoke_length, 'yoke_width': yoke_width,
                                 'root_width': root_width, 'yoke_mass': yoke_mass,
                                 'panel_mass': areal_mass * width * span,
                                 'mass': yoke_mass + areal_mass * width * span})


def _paddle_families(built: Structure, count: int = 12) -> tuple[list[float], list[int]]:
    """Frequencies [Hz] and indices of the first out-of-plane bending, torsion and in-plane
    bending modes: the lowest mode whose share of the rigid property (P_z^2 / m, H_x^2 / I_xx
    about the root, P_y^2 / m) exceeds 0.3."""
    model = built.model
    count = min(count, 6 * (model.node_count - 1))
    modes = solve_modes(model, count)
    momenta = modal.modal_momenta(modes.M, modes.shapes, modes.nodes, built.origin)
    rigid = modal.rigid_mass_properties(modes.M, modes.nodes, built.origin)
    shares = (momenta.P[2] ** 2 / rigid.mass, momenta.H[0] ** 2 / rigid.inertia[0, 0],
              momenta.P[1] ** 2 / rigid.mass)
    found, index = [], []
    for label, share in zip(('out-of-plane', 'torsion', 'in-plane'), shares):
        hits = np.flatnonzero(share > 0.3)
        if hits.size == 0:
            raise FEModelError(f'paddle: no {label} mode among the lowest {count} '
                               f'(largest share {share.max():.3f})')
        index.append(int(hits[0]))
        found.append(float(modes.frequencies_hz[hits[0]]))
    return found, index


# =============================================================================================
# Boom
# =============================================================================================

#: subreflector (4.36 kg, balanced about its drive centre; inertia from
#: tools/derive_ets6_plant.py build_subreflector) + APM stator (3.0 kg) at the boom tip
BOOM_TIP_MASS = 7.36
BOOM_TIP_INERTIA = np.diag([0.1126, 0.1126, 0.1682])


def boom(length: float = 2.0, r_outer: float = 0.040, thickness: float = 0.0015,
         tip_mass: float = BOOM_TIP_MASS, tip_inertia=BOOM_TIP_INERTIA, elements: int = 10,
         material: Material = CFRP) -> Structure:
    """A tube cantilever along x from the root (clamped, origin) with the subreflector and
    APM as a point mass and inertia (about the tip node, boom frame) at the tip.

    Defaults: a CFRP tube of 2 m, r 40 mm, t 1.5 mm (0.6 kg/m): first bending near 7 Hz.
    The plant file's 1-1.2 Hz "critical boom mode" (Table 3 data) also contains the tower and
    the compliance of its base, which a clamped tube leaves out.
    """
    if not (isinstance(elements, int) and elements >= 1):
        raise FEModelError(f'boom: elements = {elements!r}, expected an integer >= 1')
    if not (math.isfinite(length) and length > 0.0):
        raise FEModelError(f'boom: length = {length!r} m, expected finite and > 0')
    section = Section.pipe(r_outer, thickness, name='boom_tube')
    b = _Builder()
    root = b.node([0.0, 0.0, 0.0])
    tip = b.node([length, 0.0, 0.0])
    chain = b.line(root, tip, elements, section, material, (0.0, 1.0, 0.0))
    b.mass(tip, tip_mass, tip_inertia)
    model = b.model((root,), 'boom')
    return Structure(model=model, origin=np.zeros(3),
                     groups={'root': (root,), 'tip': (tip,), 'tube': tuple(chain)},
                     parameters={'length': length, 'r_outer': r_outer,
                                 'thickness': thickness, 'tip_mass': tip_mass,
                                 'tip_inertia': np.asarray(tip_inertia).tolist(),
                                 'tube_mass': material.rho * section.area * length})


# =============================================================================================
# Main reflector
# =============================================================================================

#: derive_ets6_plant.py places the parent paraboloid's vertex at the prime focus
#: (1.765, 0, 1.336) m less F = 2.8 m along z, and the hinges on the east (+x) bus face
REFLECTOR_VERTEX = (1.765, 0.0, -1.464)
REFLECTOR_HINGES = ((1.5, -0.6, -1.0), (1.5, 0.6, -1.0))


def _dish(diameter, focal_length, offset, vertex, hinges, ribs, rib_elements, rim_subdivision,
          arm_station, arm_elements, shell_areal_mass, arm_mass, rib_section, rim_section,
          arm_section, material):
    """The shared geometry of both reflector models; returns the builder and the groups."""
    for label, value in (('ribs', ribs), ('rib_elements', rib_elements),
                         ('rim_subdivision', rim_subdivision), ('arm_elements', arm_elements)):
        if not isinstance(value, int) or value < 1:
            raise FEModelError(f'reflector: {label} = {value!r}, expected an integer >= 1')
    if ribs < 4:
        raise FEModelError(f'reflector: ribs = {ribs}, expected >= 4')
    if not (isinstance(arm_station, int) and 1 <= arm_station <= rib_elements):
        raise FEModelError(f'reflector: arm_station = {arm_station!r}, expected 1..'
                           f'{rib_elements} (rib node the arms attach to)')
    F = focal_length
    R = diameter / 2.0
    vertex = np.asarray(vertex, dtype=float)
    hinges = np.asarray(hinges, dtype=float)
    if hinges.shape != (2, 3):
        raise FEModelError(f'reflector: hinges have shape {hinges.shape}, expected (2, 3)')

    def surface(X, Y):
        return vertex + np.array([X, Y, (X * X + Y * Y) / (4.0 * F)])

    def normal(X, Y):
        n = np.array([-X / (2.0 * F), -Y / (2.0 * F), 1.0])
        return n / np.linalg.norm(n)

    b = _Builder()
    hub = b.node(surface(offset, 0.0))
    angles = 2.0 * math.pi * (np.arange(ribs) + 0.5) / ribs   # symmetric about y = 0
    rib_nodes = []
    for th in angles:
        chain = [hub]
        for k in range(1, rib_elements + 1):
            r = R * k / rib_elements
            chain.append(b.node(surface(offset + r * math.cos(th), r * math.sin(th))))
        rib_nodes.append(chain)
    rim_nodes = []
    for k in range(ribs):
        rim_nodes.append(rib_nodes[k][-1])
        for s in range(1, rim_subdivision):
            th = angles[k] + 2.0 * math.pi / ribs * s / rim_subdivision
            rim_nodes.append(b.node(surface(offset + R * math.cos(th), R * math.sin(th))))

    def surface_normal_at(node_a, node_b):
        mid = 0.5 * (b.nodes[node_a] + b.nodes[node_b]) - vertex
        return normal(mid[0], mid[1])

    for chain in rib_nodes:
        for p, q in zip(chain[:-1], chain[1:]):
            b.beam(p, q, rib_section, material, surface_normal_at(p, q))
    for p, q in zip(rim_nodes, rim_nodes[1:] + rim_nodes[:1]):
        b.beam(p, q, rim_section, material, surface_normal_at(p, q))
    # shell mass: a fine polar grid over the projected aperture (area x the paraboloid's
    # stretch), each sample given to the nearest dish node (projected distance)
    dish_nodes = np.array([hub] + [n for chain in rib_nodes for n in chain[1:]]
                          + [n for n in rim_nodes if n not in {c[-1] for c in rib_nodes}])
    xy = np.array([b.nodes[n][:2] for n in dish_nodes]) - vertex[:2]
    shell = np.zeros(len(dish_nodes))
    rings = 40
    shell_area = 0.0
    for k in range(rings):
        r0, r1 = R * k / rings, R * (k + 1) / rings
        rc = 0.5 * (r0 + r1)
        sectors = 8 * (2 * k + 1)
        th = 2.0 * math.pi * (np.arange(sectors) + 0.5) / sectors
        X, Y = offset + rc * np.cos(th), rc * np.sin(th)
        area = 0.5 * (r1 ** 2 - r0 ** 2) * 2.0 * math.pi / sectors \
            * np.sqrt(1.0 + (X ** 2 + Y ** 2) / (4.0 * F * F))
        shell_area += float(area.sum())
        nearest = np.argmin((X[:, None] - xy[None, :, 0]) ** 2
                            + (Y[:, None] - xy[None, :, 1]) ** 2, axis=1)
        np.add.at(shell, nearest, shell_areal_mass * area)
    for node, m in zip(dish_nodes, shell):
        if m > 0.0:
            b.mass(int(node), m)
    # deployment arms: hinge -> the rib node nearest the hinge's direction, station
    # arm_station
    hinge_nodes, arm_nodes = [], []
    centre = surface(offset, 0.0)
    for hinge in hinges:
        direction = math.atan2(hinge[1] - centre[1], hinge[0] - centre[0]) % (2.0 * math.pi)
        gap = np.abs((angles - direction + math.pi) % (2.0 * math.pi) - math.pi)
        rib = int(np.argmin(gap))
        attach = rib_nodes[rib][arm_station]
        h = b.node(hinge)
        hinge_nodes.append(h)
        arm_nodes += b.line(h, attach, arm_elements, arm_section, material)[1:-1]
        arm_vector = b.nodes[attach] - b.nodes[h]
        tube = material.rho * arm_section.area * float(np.linalg.norm(arm_vector))
        if tube > arm_mass:
            raise FEModelError(f'reflector: arm tube weighs {tube:.3f} kg, more than '
                               f'arm_mass {arm_mass} kg')
        b.mass(h, arm_mass - tube)          # the moving half of the hinge, latch, harness
    if hinge_nodes[0] == hinge_nodes[1]:
        raise FEModelError('reflector: both hinges at the same node')
    groups = {'hub': (hub,), 'ribs': tuple(n for c in rib_nodes for n in c[1:]),
              'rim': tuple(rim_nodes), 'arms': tuple(arm_nodes), 'hinges': tuple(hinge_nodes)}
    parameters = {'diameter': diameter, 'focal_length': focal_length, 'offset': offset,
                  'vertex': vertex.tolist(), 'hinges': hinges.tolist(), 'ribs': ribs,
                  'rib_elements': rib_elements, 'rim_subdivision': rim_subdivision,
                  'arm_station': arm_station, 'shell_areal_mass': shell_areal_mass,
                  'shell_area': shell_area, 'shell_mass': float(shell.sum()),
                  'arm_mass': arm_mass}
    return b, groups, parameters


def _reflector_defaults(kwargs: dict) -> dict:
    defaults = dict(diameter=3.5, focal_length=2.8, offset=2.0, vertex=REFLECTOR_VERTEX,
                    hinges=REFLECTOR_HINGES, ribs=12, rib_elements=4, rim_subdivision=2,
                    arm_station=2, arm_elements=4, shell_areal_mass=1.6, arm_mass=2.5,
                    rib_section=Section.pipe(0.040, 0.0008, name='rib_tube'),
                    rim_section=Section.pipe(0.030, 0.0009, name='rim_tube'),
                    arm_section=Section.pipe(0.040, 0.0010, name='arm_tube'),
                    material=CFRP)
    unknown = set(kwargs) - set(defaults)
    if unknown:
        raise FEModelError(f'reflector: unknown parameter(s) {sorted(unknown)}')
    return {**defaults, **kwargs}


def reflector(**geometry) -> Structure:
    """The 3.5 m main reflector connected at TWO points (paper Fig. 3): both hinges clamped.

    Dish: offset paraboloid (``diameter`` 3.5 m projected aperture, ``focal_length`` 2.8 m,
    aperture centre ``offset`` 2.0 m from the parent axis, ``vertex`` in the body frame);
    hub at the aperture centre, ``ribs`` (12) radial CFRP tube ribs (r 40 mm, t 0.8 mm) of
    ``rib_elements`` (4) elements on the surface, a rim ring (r 30 mm, t 0.9 mm, ~3 kg) with
    ``rim_subdivision`` elements per rib bay; the shell (CFRP sandwich,
    ``shell_areal_mass`` 1.6 kg/m^2) lumped on the dish nodes; two CFRP arms (r 40 mm,
    t 1.0 mm, ``arm_elements`` elements) from the ``hinges`` (1.5, +-0.6, -1.0) m to the rib
    node ``arm_station`` of the rib nearest each hinge; each arm with its hinge half and
    latch weighs ``arm_mass`` (2.5 kg; the rest over the tube at the hinge node).
    ``origin``: the hinge-line midpoint. Keyword arguments override these defaults.

    With the defaults: 69 nodes, 31.7 kg, first modes 2.69, 4.66, 10.7, 13.9, 20.0 Hz (the
    dish swinging and twisting on its arms, then dish bending), against the 2.5 / 3.2 / 4.0 /
    8.0 Hz the earlier lumped model of tools/derive_ets6_plant.py assumed (a frame of ribs has
    no shell stiffness, the arms are the softest part). The script now takes ets6.yaml's main
    reflector from this model.
    """
    p = _reflector_defaults(geometry)
    b, groups, parameters = _dish(**p)
    model = b.model(groups['hinges'], 'reflector_two_point')
    origin = np.mean([model.nodes[h] for h in groups['hinges']], axis=0)
    parameters['mass_frame'] = float(np.sum([pm.mass for pm in model.point_masses])
                                     + _beam_mass(model, model.elements))
    return Structure(model=model, origin=origin, groups=groups, parameters=parameters)


def reflector_one_point(E_R: float, G_R: float, density_ratio: float = 1e-6,
                        ab_section: Section | None = None, **geometry) -> Structure:
    """The same reflector connected at ONE point A (paper Fig. 4): hinge A clamped, hinge B
    free and tied to A by beam AB (one element, A to B along the hinge line).

    AB has the arms' section (or ``ab_section``) and material with E x ``E_R``, G x ``G_R``
    and rho x ``density_ratio`` (1e-6: AB weighs ~1e-6 kg, nothing against the reflector's
    ~31 kg; a single element adds no node, so no massless DOF). E_R = G_R = 1: AB as stiff as
    a deployment arm. As E_R, G_R -> infinity node B is held at A as rigidly as the clamp of
    ``reflector`` holds it, and the interface-fixed modes (and P, H about any point) converge
    to the two-point model's; node numbering is the same in both.
    """
    for label, value in (('E_R', E_R), ('G_R', G_R), ('density_ratio', density_ratio)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
            raise FEModelError(f'reflector_one_point: {label} = {value!r}, expected finite '
                               'and > 0')
    p = _reflector_defaults(geometry)
    b, groups, parameters = _dish(**p)
    a, bnode = groups['hinges']
    base = p['material']
    ab_material = Material(E=base.E * E_R, G=base.G * G_R, rho=base.rho * density_ratio,
                           name=f'ab_E{E_R:g}_G{G_R:g}')
    section = p['arm_section'] if ab_section is None else ab_section
    b.beam(a, bnode, section, ab_material)
    model = b.model((a,), 'reflector_one_point')
    origin = np.mean([model.nodes[h] for h in groups['hinges']], axis=0)
    parameters.update(E_R=E_R, G_R=G_R, density_ratio=density_ratio,
                      ab_length=float(np.linalg.norm(model.nodes[bnode] - model.nodes[a])))
    return Structure(model=model, origin=origin, groups={**groups, 'A': (a,), 'B': (bnode,)},
                     parameters=parameters)
