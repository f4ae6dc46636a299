#!/usr/bin/env python3
"""Derive the representative ETS-VI plant file ``ros2_ws/config/plants/ets6.yaml``.

The paper (MODEL.md section 4) gives no flight values for ETS-VI's masses, inertias or
frequencies. This script builds a representative set from a few public figures (about 2 t in
geostationary orbit, a bus of about 3 x 2 x 2.8 m, a 30 m solar paddle span, a 3.5 m main
reflector connected at two points, zero-momentum three-axis control), the paper's Table 3
boom parameters, and physical reasoning. Every assumption is a named constant below with its
reasoning; every number written to the plant file is derived from them, and its ``source``
text says how.

Models (all lumped-mass, mass-normalised, interface-fixed; DOF order ux uy uz rx ry rz):

- solar paddles: Euler-Bernoulli cantilever (Hermite beam elements, lumped masses with the
  strips' rotary inertia) for the out-of-plane and in-plane bending modes, a torsion rod with
  the panels' polar inertia for the torsion mode; stiffness scaled to the chosen frequency;
- main reflector: offset-paraboloid shell lumped on a polar grid plus rim ring and two
  deployment arms; three modes of the (rigid) dish rotating on the flexibility of its two-point
  hinge support about the principal axes through the hinge-line midpoint, plus one dish
  bending mode (rim flapping about the arm attachments, M-orthogonalised to the others);
- subreflector support: the paper's Table 3 critical mode, one per lateral direction, built
  as the antenna tower + boom assembly rocking on the compliance of its base;
- whole spacecraft: bus box plus every part's rigid mass properties by parallel-axis sums.

P and H are the translation and rotation rows of R^T M Phi (R the rigid-body modes about the
appendage origin), i.e. P = sum m_i phi_i, H = sum (r_i x m_i phi_i + I_i sigma_i).

Run from the repository root (numpy and scipy only; the YAML is written as plain text):

    python tools/derive_ets6_plant.py            # writes the file and prints a table
    python tools/derive_ets6_plant.py --out X    # write elsewhere
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO / 'ros2_ws' / 'config' / 'plants' / 'ets6.yaml'

TWO_PI = 2.0 * math.pi

# =============================================================================================
# Assumptions. Body frame: origin at the bus geometric centre; x east (roll, along the orbital
# velocity), y south (pitch, negative orbit normal), z toward the earth (yaw; the antenna
# boresight). Usual geostationary roll/pitch/yaw axes.
# =============================================================================================

# --- whole spacecraft --------------------------------------------------------------------------
M_TOTAL = 2000.0            # kg. Public figure: ETS-VI about 2 t in geostationary orbit.
BUS_SIZE = np.array([3.0, 2.0, 2.8])   # m, x (E-W) * y (N-S) * z (earth-anti-earth). Public
#                             figure "about 3 x 2 x 2.8 m"; the 2 m side is N-S so that the
#                             largest faces (3 x 2.8 m) face north and south, as the radiator
#                             faces of a 3-axis GEO bus do; the paddles sit on those faces.
#                             The bus (everything not modelled below: structure, propellant,
#                             payload, other antennas) is a uniform box centred on the origin:
#                             tanks near the centre and equipment on the walls roughly cancel
#                             against a uniform density.
WHEEL_MOMENTUM = np.zeros(3)  # N m s. Public figure: zero-momentum 3-axis control (reaction
#                             wheels run about zero bias).

# --- solar paddles ---------------------------------------------------------------------------
PADDLE_SPAN = 30.0          # m tip to tip (public figure).
PADDLE_YOKE_LENGTH = 2.0    # m: yoke from the drive (SADM) to the first panel; keeps the panels
#                             out of the shadow of the bus and its deployed appendages.
PADDLE_PANELS = 4           # rigid panels per wing; (30 - 2)/2 - 2 = 12 m of panels, 3 m each.
PADDLE_WIDTH = 2.4          # m panel width: 2 wings x 4 x 3 m x 2.4 m = 57.6 m^2, about 5 kW
#                             at the beginning of life at ~90 W/m^2 (silicon cells of the era),
#                             the power class of a 2 t GEO test satellite.
PADDLE_PANEL_AREAL_MASS = 2.9   # kg/m^2: CFRP-skin honeycomb substrate, Si cells and cover
#                             glass, harness, hinges and hold-down points (rigid panels of the
#                             1990s: 2.5-3.5 kg/m^2).
PADDLE_YOKE_MASS = 6.0      # kg: CFRP tube frame and its hinges.
PADDLE_YOKE_WIDTH = 1.0     # m: effective width of the V-shaped yoke for its rotary inertia.
PADDLE_ELEMENTS_PER_M = 3   # beam elements per metre (42 elements of 1/3 m over 14 m).
F_PADDLE_OUT_OF_PLANE = 0.12  # Hz. Large rigid-panel wings of the era: 0.1-0.2 Hz; a 14 m
#                             four-panel wing with a 2 m yoke, whose flexibility is in the
#                             panel hinges and the yoke, sits near the low end.
F_PADDLE_TORSION = 0.40     # Hz. Typical 0.3-0.5 Hz: the 2.4 m wide panels give the wing a
#                             large polar inertia, the closed-loop hinge lines a fair torsional
#                             stiffness.
F_PADDLE_IN_PLANE = 0.70    # Hz. Typical 0.5-1 Hz: in-plane the wing is 2.4 m deep, the
#                             stiffness is that of the yoke and the hinge pairs.
ZETA_PADDLE = 0.005         # structural damping of a hinged CFRP wing (brief: ~0.005).

# --- main reflector --------------------------------------------------------------------------
REFL_DIAMETER = 3.5         # m, projected aperture (paper: 3.5 m main reflector).
REFL_FOCAL_LENGTH = 2.8     # m, parent paraboloid: F/D = 0.8 on the projected aperture, usual
#                             for an offset multibeam reflector.
REFL_OFFSET = 2.0           # m, aperture centre from the parent axis: clearance 0.25 m between
#                             the aperture and the parent axis (no blockage by the subreflector).
REFL_SHELL_AREAL_MASS = 2.2   # kg/m^2 over the curved surface: CFRP skins on honeycomb
#                             (~1.6 kg/m^2) plus the radial back ribs (~0.6 kg/m^2).
REFL_RIM_MASS = 3.0         # kg: edge stiffening ring.
REFL_ARM_MASS = 2.5         # kg each: two CFRP deployment arms with the moving halves of the
#                             hinges and latches (the paper: connected at two points via its
#                             deployment mechanisms, Fig. 3).
REFL_HINGE_HALF_SPACING = 0.6   # m: the two hinges at y = +-0.6 m on the east (+x) face.
REFL_HINGE_Z = -1.0         # m: hinge height on the east face, level with the dish's inner part.
REFL_ARM_ATTACH_INSET = 0.8  # m: arms meet the dish back 0.8 m inboard of the aperture centre
#                             (toward the bus), 0.15 m behind the surface.
REFL_ARM_STANDOFF = 0.15    # m.
F_REFL_FLAP = 2.5           # Hz: dish rotating about the hinge line (the softest direction of a
#                             two-point support). Deployed antennas are specified above ~1-2 Hz
#                             to stay a decade clear of the ACS and the paddle modes, and a
#                             3.5 m dish on latched hinges reaches 2-4 Hz; Fig. 11 sweeps this
#                             rigidity and finds the beam deviation far below 0.001 deg, so a
#                             mid-range nominal is taken (checked below with the paper's pulse).
F_REFL_TWIST = 3.2          # Hz: rotation about the arm direction, resisted by differential
#                             out-of-plane stiffness of the two hinges 1.2 m apart.
F_REFL_SWAY = 4.0           # Hz: rotation about the remaining axis (dish swinging sideways),
#                             resisted by differential axial stiffness of the arms.
F_REFL_BENDING = 8.0        # Hz: first dish (shell) bending relative to its back support; a
#                             ribbed CFRP sandwich dish of 3.5 m is well above the support modes.
ZETA_REFL = 0.005           # CFRP with latched hinges, lightly damped.
BEAM_DEVIATION_FACTOR = 0.85  # BDF of the main reflector: Lo's formula
#                             BDF = (1 + k (D/4F)^2)/(1 + (D/4F)^2), k ~ 0.36 for a ~-10 dB
#                             taper, gives 0.94 for the offset aperture (D = 3.5 m) and 0.80
#                             for its parent (D = 7.5 m); an offset reflector falls in between
#                             (both bounds are recomputed and printed by lo_bdf below).
LO_TAPER_K = 0.36

# --- antenna tower, subreflector support boom, APM -------------------------------------------
TOWER_BASE = np.array([0.5, 0.0, 1.4])   # m: antenna tower on the earth face (z = +1.4 m),
#                             toward its east edge, on the side of the east reflector (far
#                             enough in that the ray cone between the dish and the subreflector
#                             clears the bus corner).
TOWER_HEIGHT = 2.0          # m: carries the feeds of the multibeam antennas.
TOWER_DEPTH_X = 0.6         # m: truss depth along x (longerons at +-0.3 m).
TOWER_ELEMENTS = 20
BOOM_REACH_X = 0.9          # m: the subreflector boom reaches 0.9 m east from the tower axis.
BOOM_ARM_MASS = 3.0         # kg: CFRP arm with harness.
APM_STATOR_MASS = 3.0       # kg: APM base, stators, sensors at the drive centre (boom side).
ZETA_BOOM = 0.01            # Table 3 nominal zeta_ASB.
PHI_SLOPE = -0.157          # kg^-0.5 m^-1 (rad per unit modal coordinate): Table 3 nominal.
PHI_DISPLACEMENT = 0.060    # kg^-0.5 (m per unit modal coordinate): Table 3 nominal.
F_BOOM_AZ = 1.0             # Hz: critical mode seen by apm_az (rocking about y).
F_BOOM_EL = 1.2             # Hz: critical mode seen by apm_el (rocking about x); the truss is
#                             deeper in y than in x (solved below), so a little stiffer.
#                             Both about a decade above the ADCS bandwidth (below), so the
#                             boom resonance is gain-stabilised, which is how the paper's
#                             Fig. 12 / Table 3 discussion treats it (gain margin).
SUB_DIAMETER = 0.7          # m subreflector (brief: ~0.7 m).
SUB_SHELL_MASS = 1.6        # kg: CFRP sandwich shell, 0.38 m^2 at ~4 kg/m^2 (a subreflector
#                             is built stiffer and more accurate than the main dish).
SUB_RING_MASS = 0.8         # kg: back ring, radius 0.25 m.
SUB_GIMBAL_MASS = 1.4       # kg: rotating parts of the two-axis APM (gimbal ring of radius
#                             0.12 m, motor rotors, encoder discs).
SUB_SHELL_OFFSET = 0.06     # m: shell mid-surface in front of the drive centre.
SUB_RING_OFFSET = 0.02      # m: back ring in front of the drive centre.
SUB_COUNTERWEIGHT_ARM = 0.20  # m: counterweight behind the drive centre, sized to balance.
ADCS_BANDWIDTH_HZ = 0.1     # Hz: assumed fine-pointing (RF sensor) loop bandwidth, used only to
#                             place the boom and APM frequencies relative to it.
APM_SUSPENSION_HZ = 0.05    # Hz: flexure-pivot suspension frequency sqrt(k_p/I_AS)/2pi. A
#                             fine-pointing APM with a ~+-1 deg stroke on soft (launch-locked)
#                             flexural pivots and direct-drive torquers has no stiction or
#                             backlash (needed for 0.002 deg); designed soft, at half the ADCS
#                             bandwidth, so the loop dominates and the holding torque is tiny.
GREGORIAN_MAGNIFICATION = 3.0   # M = a/b of the dual-reflector optics (feed-side over
#                             focus-side distance of the subreflector). M ~ 2-4 is usual for an
#                             offset dual reflector with a compact feed array.

# =============================================================================================
# Lumped-mass helpers (same definitions as apcs_dynamics.modal, kept here so the script is
# standalone).
# =============================================================================================


def skew(v: np.ndarray) -> np.ndarray:
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass
class Lumped:
    """Point masses with rotary inertias; nodes in some frame [m]."""

    nodes: np.ndarray                 # (N, 3)
    mass: np.ndarray                  # (N,)
    inertia: np.ndarray = None        # (N, 3, 3)

    def __post_init__(self):
        if self.inertia is None:
            self.inertia = np.zeros((len(self.mass), 3, 3))

    @property
    def count(self) -> int:
        return len(self.mass)

    def mass_matrix(self) -> np.ndarray:
        M = np.zeros((6 * self.count, 6 * self.count))
        for i in range(self.count):
            M[6 * i:6 * i + 3, 6 * i:6 * i + 3] = self.mass[i] * np.eye(3)
            M[6 * i + 3:6 * i + 6, 6 * i + 3:6 * i + 6] = self.inertia[i]
        return M

    def rigid_modes(self, origin: np.ndarray) -> np.ndarray:
        R = np.zeros((6 * self.count, 6))
        for i, r in enumerate(self.nodes - origin):
            R[6 * i:6 * i + 3, 0:3] = np.eye(3)
            R[6 * i:6 * i + 3, 3:6] = -skew(r)
            R[6 * i + 3:6 * i + 6, 3:6] = np.eye(3)
        return R

    def rigid_properties(self, origin: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Mass [kg], centre of mass from ``origin`` [m], inertia about ``origin`` [kg m^2]."""
        m = float(self.mass.sum())
        r = self.nodes - origin
        com = (self.mass[:, None] * r).sum(axis=0) / m
        inertia = self.inertia.sum(axis=0).copy()
        for mi, ri in zip(self.mass, r):
            inertia += mi * (ri @ ri * np.eye(3) - np.outer(ri, ri))
        return m, com, inertia

    def momenta(self, modes: np.ndarray, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """P (3, n) [kg^0.5] and H (3, n) [kg^0.5 m] about ``origin``: rows of R^T M Phi."""
        projected = self.rigid_modes(origin).T @ self.mass_matrix() @ modes
        return projected[0:3], projected[3:6]

    def rotation_mode(self, axis: np.ndarray, point: np.ndarray, amplitude: float) -> np.ndarray:
        """Rigid rotation by ``amplitude`` about ``axis`` through ``point`` (6N,)."""
        phi = np.zeros(6 * self.count)
        for i, r in enumerate(self.nodes - point):
            phi[6 * i:6 * i + 3] = amplitude * np.cross(axis, r)
            phi[6 * i + 3:6 * i + 6] = amplitude * axis
        return phi

    def join(self, other: 'Lumped') -> 'Lumped':
        return Lumped(np.vstack([self.nodes, other.nodes]),
                      np.concatenate([self.mass, other.mass]),
                      np.concatenate([self.inertia, other.inertia]))


def line_masses(start: np.ndarray, end: np.ndarray, mass: float, nodes: int) -> Lumped:
    """A uniform straight member lumped onto ``nodes`` equally spaced nodes (trapezoid rule)."""
    t = np.linspace(0.0, 1.0, nodes)
    weights = np.full(nodes, 1.0)
    weights[[0, -1]] = 0.5
    return Lumped(start + np.outer(t, end - start), mass * weights / weights.sum())


def check_mass_normalised(body: Lumped, modes: np.ndarray, what: str) -> float:
    generalised = modes.T @ body.mass_matrix() @ modes
    error = float(np.max(np.abs(generalised - np.eye(modes.shape[1]))))
    if error > 1e-9:
        raise AssertionError(f'{what}: modes not mass-normalised (max |Phi^T M Phi - I| '
                             f'{error:.2e})')
    return error


# =============================================================================================
# Solar paddle: cantilever Euler-Bernoulli beam (bending) and torsion rod, lumped masses.
# =============================================================================================


@dataclass
class PaddleModel:
    body: Lumped                  # paddle frame: x_a along the span from the root, y_a in-plane
    #                               across the panels, z_a normal to the cells
    modes: np.ndarray             # (6N, 3): out-of-plane bending, torsion, in-plane bending
    omega: np.ndarray             # rad/s
    stiffness: dict[str, float]   # EI_out, GJ, EI_in [N m^2]
    mass: float
    length: float
    P: np.ndarray = field(default=None)
    H: np.ndarray = field(default=None)


def _beam_stiffness(n_el: int, dx: float) -> np.ndarray:
    """Hermite cubic beam, unit EI, DOFs (w_i, dw/dx_i) for nodes 0..n_el."""
    k = np.array([[12, 6 * dx, -12, 6 * dx], [6 * dx, 4 * dx ** 2, -6 * dx, 2 * dx ** 2],
                  [-12, -6 * dx, 12, -6 * dx], [6 * dx, 2 * dx ** 2, -6 * dx, 4 * dx ** 2]])
    k = k / dx ** 3
    K = np.zeros((2 * (n_el + 1), 2 * (n_el + 1)))
    for e in range(n_el):
        idx = slice(2 * e, 2 * e + 4)
        K[idx, idx] += k
    return K


def _first_mode(K: np.ndarray, M: np.ndarray) -> tuple[float, np.ndarray]:
    values, vectors = scipy.linalg.eigh(K, M, subset_by_index=[0, 0])
    return float(values[0]), vectors[:, 0]


def build_paddle() -> PaddleModel:
    length = (PADDLE_SPAN - BUS_SIZE[1]) / 2.0
    panel_length = length - PADDLE_YOKE_LENGTH
    n_el = int(round(length * PADDLE_ELEMENTS_PER_M))
    dx = length / n_el
    s = np.linspace(0.0, length, n_el + 1)
    mid = 0.5 * (s[:-1] + s[1:])
    in_yoke = mid < PADDLE_YOKE_LENGTH
    panel_mass = PADDLE_PANEL_AREAL_MASS * panel_length * PADDLE_WIDTH
    mu = np.where(in_yoke, PADDLE_YOKE_MASS / PADDLE_YOKE_LENGTH, panel_mass / panel_length)
    width = np.where(in_yoke, PADDLE_YOKE_WIDTH, PADDLE_WIDTH)
    m_el = mu * dx
    nodal_mass = np.zeros(n_el + 1)
    spin = np.zeros(n_el + 1)            # about x_a: sum (m_e/2) w_e^2/12 (panel polar inertia)
    for e in range(n_el):
        for node in (e, e + 1):
            nodal_mass[node] += 0.5 * m_el[e]
            spin[node] += 0.5 * m_el[e] * width[e] ** 2 / 12.0
    strip = nodal_mass * dx ** 2 / 12.0  # each node's strip (length dx) about its own centre
    inertia = np.zeros((n_el + 1, 3, 3))
    inertia[:, 0, 0] = spin
    inertia[:, 1, 1] = strip
    inertia[:, 2, 2] = spin + strip
    body = Lumped(np.column_stack([s, np.zeros_like(s), np.zeros_like(s)]), nodal_mass,
                  inertia)

    free = slice(2, None)                # node 0 (the drive root) clamped
    K_unit = _beam_stiffness(n_el, dx)[free, free]

    def bending(rotary: np.ndarray, f_hz: float) -> tuple[float, np.ndarray, np.ndarray]:
        M = np.diag(np.column_stack([nodal_mass, rotary]).ravel())[free, free]
        lam, vec = _first_mode(K_unit, M)
        ei = (TWO_PI * f_hz) ** 2 / lam
        w = np.concatenate([[0.0], vec[0::2]])
        slope = np.concatenate([[0.0], vec[1::2]])
        sign = np.sign(w[-1])
        return ei, sign * w, sign * slope

    modes = np.zeros((6 * body.count, 3))
    # out-of-plane: displacement along z_a, rotation about y_a = -dw/dx
    ei_out, w, slope = bending(inertia[:, 1, 1], F_PADDLE_OUT_OF_PLANE)
    modes[2::6, 0] = w
    modes[4::6, 0] = -slope
    # torsion rod: rotation about x_a, polar inertia per node
    k_t = np.zeros((n_el + 1, n_el + 1))
    for e in range(n_el):
        k_t[e:e + 2, e:e + 2] += np.array([[1.0, -1.0], [-1.0, 1.0]]) / dx
    lam, vec = _first_mode(k_t[1:, 1:], np.diag(spin[1:]))
    gj = (TWO_PI * F_PADDLE_TORSION) ** 2 / lam
    theta = np.concatenate([[0.0], vec]) * np.sign(vec[-1])
    modes[3::6, 1] = theta
    # in-plane: displacement along y_a, rotation about z_a = +dv/dx
    ei_in, v, slope = bending(inertia[:, 2, 2], F_PADDLE_IN_PLANE)
    modes[1::6, 2] = v
    modes[5::6, 2] = slope

    check_mass_normalised(body, modes, 'paddle')
    omega = TWO_PI * np.array([F_PADDLE_OUT_OF_PLANE, F_PADDLE_TORSION, F_PADDLE_IN_PLANE])
    model = PaddleModel(body, modes, omega, {'EI_out': ei_out, 'GJ': gj, 'EI_in': ei_in},
                        float(nodal_mass.sum()), length)
    model.P, model.H = body.momenta(modes, np.zeros(3))
    return model


# =============================================================================================
# Main reflector: offset paraboloid on two hinges.
# =============================================================================================


@dataclass
class ReflectorModel:
    body: Lumped                   # body-frame coordinates
    dish: np.ndarray               # (N,) bool: shell and rim nodes
    origin: np.ndarray             # hinge-line midpoint O_A
    hinges: np.ndarray             # (2, 3)
    focus: np.ndarray              # prime focus F1 (moves with the dish)
    centre: np.ndarray             # aperture centre point on the surface
    modes: np.ndarray
    omega: np.ndarray
    axes: np.ndarray               # (3, 3) rotation axes of the three support modes (columns)
    axis_inertia: np.ndarray       # (3,) inertia about them through O_A
    P: np.ndarray = None
    H: np.ndarray = None
    K_V: np.ndarray = None
    bending_fraction: float = 0.0  # share of the bending shape left after orthogonalisation
    shell_area: float = 0.0


def lo_bdf(diameter: float, focal_length: float, k: float = LO_TAPER_K) -> float:
    """Lo's beam deviation factor of a paraboloid (feed lateral offset)."""
    x = (diameter / (4.0 * focal_length)) ** 2
    return (1.0 + k * x) / (1.0 + x)


def dish_geometry() -> dict[str, np.ndarray]:
    """Parent-paraboloid geometry relative to the prime focus F1 (axis along +z)."""
    F = REFL_FOCAL_LENGTH
    R = REFL_DIAMETER / 2.0
    centre_rel = np.array([REFL_OFFSET, 0.0, -F + REFL_OFFSET ** 2 / (4 * F)])
    near = np.array([REFL_OFFSET - R, 0.0, -F + (REFL_OFFSET - R) ** 2 / (4 * F)])
    far = np.array([REFL_OFFSET + R, 0.0, -F + (REFL_OFFSET + R) ** 2 / (4 * F)])
    angle = lambda v: math.atan2(v[0], -v[2])   # from -z toward +x
    half_angle = 0.5 * (angle(far) - angle(near))
    return {'centre_rel': centre_rel, 'half_angle': half_angle,
            'u_dish': centre_rel / np.linalg.norm(centre_rel)}


def build_reflector(focus: np.ndarray) -> ReflectorModel:
    F = REFL_FOCAL_LENGTH
    R = REFL_DIAMETER / 2.0
    vertex = focus - np.array([0.0, 0.0, F])

    def surface(X, Y):
        return vertex + np.array([X, Y, (X ** 2 + Y ** 2) / (4 * F)])

    def normal(X, Y):
        n = np.array([-X / (2 * F), -Y / (2 * F), 1.0])
        return n / np.linalg.norm(n)

    # shell: polar grid over the projected aperture, nodal mass ~ curved-surface area
    rings = 12
    pts, areas = [], []
    for k in range(rings):
        r0, r1 = k * R / rings, (k + 1) * R / rings
        rc = 0.5 * (r0 + r1)
        sectors = 6 * (2 * k + 1)
        for j in range(sectors):
            th = TWO_PI * (j + 0.5) / sectors
            X, Y = REFL_OFFSET + rc * math.cos(th), rc * math.sin(th)
            stretch = math.sqrt(1.0 + (X ** 2 + Y ** 2) / (4 * F ** 2))
            pts.append(surface(X, Y))
            areas.append(0.5 * (r1 ** 2 - r0 ** 2) * TWO_PI / sectors * stretch)
    areas = np.array(areas)
    shell_area = float(areas.sum())
    shell = Lumped(np.array(pts), REFL_SHELL_AREAL_MASS * areas)
    rim_n = 72
    th = TWO_PI * (np.arange(rim_n) + 0.5) / rim_n
    rim = Lumped(np.array([surface(REFL_OFFSET + R * math.cos(t), R * math.sin(t)) for t in th]),
                 np.full(rim_n, REFL_RIM_MASS / rim_n))
    dish = shell.join(rim)
    n_dish = dish.count

    east = BUS_SIZE[0] / 2.0
    hinges = np.array([[east, s * REFL_HINGE_HALF_SPACING, REFL_HINGE_Z] for s in (-1, 1)])
    origin = hinges.mean(axis=0)
    body = dish
    for hinge in hinges:
        X, Y = REFL_OFFSET - REFL_ARM_ATTACH_INSET, hinge[1]
        attach = surface(X, Y) - REFL_ARM_STANDOFF * normal(X, Y)
        body = body.join(line_masses(hinge, attach, REFL_ARM_MASS, 8))
    is_dish = np.zeros(body.count, dtype=bool)
    is_dish[:n_dish] = True

    # support modes: rigid rotations about the principal axes of the inertia about O_A
    _, _, inertia = body.rigid_properties(origin)
    values, vectors = np.linalg.eigh(inertia)
    flap = int(np.argmax(np.abs(vectors[1])))            # the axis along the hinge line (y)
    others = [i for i in range(3) if i != flap]
    centre = surface(REFL_OFFSET, 0.0)
    arm_dir = (centre - origin) / np.linalg.norm(centre - origin)
    twist = max(others, key=lambda i: abs(vectors[:, i] @ arm_dir))
    sway = [i for i in others if i != twist][0]
    axes = []
    for i in (flap, twist, sway):
        axis = vectors[:, i] * np.sign(vectors[np.argmax(np.abs(vectors[:, i])), i])
        axes.append(axis)
    axes = np.column_stack(axes)
    axis_inertia = np.array([axes[:, k] @ inertia @ axes[:, k] for k in range(3)])
    modes = np.zeros((6 * body.count, 4))
    for k in range(3):
        modes[:, k] = body.rotation_mode(axes[:, k], origin, 1.0 / math.sqrt(axis_inertia[k]))

    # dish bending: rim flapping along the surface normal about the arm attachments
    # (w = rho_s^2 / R^2, rho_s the projected distance from the attachment centre line),
    # M-orthogonalised to the support modes and mass-normalised. Arms do not move.
    M = body.mass_matrix()
    shape = np.zeros(6 * body.count)
    X_s = REFL_OFFSET - REFL_ARM_ATTACH_INSET
    for i in range(n_dish):
        X, Y = body.nodes[i, 0] - vertex[0], body.nodes[i, 1] - vertex[1]
        w = ((X - X_s) ** 2 + Y ** 2) / R ** 2
        shape[6 * i:6 * i + 3] = w * normal(X, Y)
    raw_norm = math.sqrt(shape @ M @ shape)
    for k in range(3):
        shape -= (modes[:, k] @ M @ shape) * modes[:, k]
    left = math.sqrt(shape @ M @ shape)
    modes[:, 3] = shape / left
    check_mass_normalised(body, modes, 'main reflector')
    omega = TWO_PI * np.array([F_REFL_FLAP, F_REFL_TWIST, F_REFL_SWAY, F_REFL_BENDING])
    model = ReflectorModel(body, is_dish, origin, hinges, focus, centre, modes, omega, axes,
                           axis_inertia, bending_fraction=left / raw_norm,
                           shell_area=shell_area)
    model.P, model.H = body.momenta(modes, origin)
    # the rigid support modes agree with the closed forms
    # P = m (e x c)/sqrt(I_e), H = I e/sqrt(I_e)
    m_r, c_r, i_r = body.rigid_properties(origin)
    for k in range(3):
        e, root_i = axes[:, k], math.sqrt(axis_inertia[k])
        assert np.allclose(model.P[:, k], m_r * np.cross(e, c_r) / root_i, atol=1e-9)
        assert np.allclose(model.H[:, k], i_r @ e / root_i, atol=1e-9)
    model.K_V = reflector_beam_sensitivity(model)
    return model


def reflector_beam_sensitivity(model: ReflectorModel) -> np.ndarray:
    """K_V (2, n): beam angles about body x, y per modal coordinate.

    Each mode's dish displacement is fitted (mass-weighted least squares over the shell and rim)
    by a rigid motion u = t + theta x (r - c). With the feed image (through the body-mounted
    subreflector) fixed, the boresight b = +z moves by
        delta_b = theta x z + (BDF / F) * delta_f,   delta_f = t + theta x (F1 - c),
    the first term the dish axis turning, the second the dish focus moving away from the fixed
    feed image (a lateral feed offset d steers the beam by -BDF d / F). For a tilt alpha about
    the vertex this is (1 + BDF) alpha ~ 1.85 alpha, i.e. "2 alpha times a BDF" of ~0.92.
    Beam angles are rotations: beam = z x delta_b -> (beam_x, beam_y) = (-db_y, db_x).
    """
    body = model.body
    idx = np.flatnonzero(model.dish)
    r = body.nodes[idx]
    w = body.mass[idx]
    c = (w[:, None] * r).sum(axis=0) / w.sum()
    A = np.zeros((3 * len(idx), 6))
    for j, rj in enumerate(r - c):
        A[3 * j:3 * j + 3, 0:3] = np.eye(3)
        A[3 * j:3 * j + 3, 3:6] = -skew(rj)
    weights = np.repeat(np.sqrt(w), 3)
    K_V = np.zeros((2, model.modes.shape[1]))
    for k in range(model.modes.shape[1]):
        u = np.concatenate([model.modes[6 * i:6 * i + 3, k] for i in idx])
        sol, *_ = np.linalg.lstsq(A * weights[:, None], u * weights, rcond=None)
        t, theta = sol[:3], sol[3:]
        delta_f = t + np.cross(theta, model.focus - c)
        db = np.cross(theta, [0.0, 0.0, 1.0]) + BEAM_DEVIATION_FACTOR / REFL_FOCAL_LENGTH * delta_f
        K_V[:, k] = [-db[1], db[0]]
    return K_V


# =============================================================================================
# Tower + boom (the paper's "support boom", Table 3) and the subreflector.
# =============================================================================================


@dataclass
class BoomModel:
    body: Lumped                   # body-frame coordinates; boom frame = body frame
    root: np.ndarray               # tower base (boom origin)
    tip: np.ndarray                # drive centre, body frame
    modes: np.ndarray              # (6N, 2): rocking about y (apm_az), about x (apm_el)
    omega: np.ndarray
    tower_mass: float
    tower_depth_y: float
    lever: float
    P: np.ndarray = None
    H: np.ndarray = None
    tip_translation: np.ndarray = None
    tip_rotation: np.ndarray = None


def build_boom() -> BoomModel:
    """The critical support mode of Table 3, one per lateral direction.

    A mass-normalised mode that turns the drive centre by Phi' and moves it laterally by Phi
    is, to first order, a rotation by Phi' about an axis Phi/|Phi'| = 0.382 m from the drive
    centre, and its effective inertia about that axis is 1/Phi'^2 = 40.6 kg m^2 (effective
    lateral mass at the drive centre 1/Phi^2 = 278 kg). A bare CFRP boom of 10-20 kg would have
    Phi ~ 0.5 kg^-0.5; these numbers are those of the antenna tower + boom assembly moving
    together. Model: the tower, the boom arm and the APM stator rock rigidly on the compliance of
    the tower base (the earth-panel inserts and the two-point latches), about axes parallel to
    body y and x through the base. The drive centre is placed 0.382 m above the base (the boom
    leaves the tower low and reaches east), so the lateral lever is Phi/|Phi'|; the boom's
    0.9 m eastward reach moves the subreflector along the boresight (defocus), which does not
    steer the beam. The tower mass and its truss depth in y are the two numbers solved so that
    both rocking inertias equal 1/Phi'^2.
    """
    lever = PHI_DISPLACEMENT / abs(PHI_SLOPE)
    root = TOWER_BASE.copy()
    tip = root + np.array([BOOM_REACH_X, 0.0, lever])
    target = 1.0 / PHI_SLOPE ** 2
    boom = line_masses(root + [0.0, 0.0, lever], tip, BOOM_ARM_MASS, 10)
    boom = boom.join(Lumped(tip[None, :], np.array([APM_STATOR_MASS])))
    _, _, i_boom = boom.rigid_properties(root)
    unit = line_masses(root, root + [0.0, 0.0, TOWER_HEIGHT], 1.0, TOWER_ELEMENTS + 1)
    z2 = float((unit.mass * (unit.nodes[:, 2] - root[2]) ** 2).sum())  # per kg of tower
    tower_mass = (target - i_boom[1, 1]) / (z2 + TOWER_DEPTH_X ** 2 / 4.0)
    depth_y = 2.0 * math.sqrt((target - i_boom[0, 0]) / tower_mass - z2)
    tower = line_masses(root, root + [0.0, 0.0, TOWER_HEIGHT], tower_mass, TOWER_ELEMENTS + 1)
    # longerons at the truss corners: nodal inertia of the cross-section
    tower.inertia = np.einsum('n,ij->nij', tower.mass, np.diag(
        [depth_y ** 2 / 4.0, TOWER_DEPTH_X ** 2 / 4.0, (depth_y ** 2 + TOWER_DEPTH_X ** 2) / 4.0]))
    body = tower.join(boom)
    _, _, inertia = body.rigid_properties(root)
    assert abs(inertia[0, 0] - target) < 1e-9 and abs(inertia[1, 1] - target) < 1e-9
    assert abs(inertia[0, 1]) < 1e-12
    modes = np.column_stack([body.rotation_mode(np.array([0.0, 1.0, 0.0]), root, PHI_SLOPE),
                             body.rotation_mode(np.array([1.0, 0.0, 0.0]), root, PHI_SLOPE)])
    check_mass_normalised(body, modes, 'tower + boom')
    model = BoomModel(body, root, tip, modes, TWO_PI * np.array([F_BOOM_AZ, F_BOOM_EL]),
                      tower_mass, depth_y, lever)
    model.P, model.H = body.momenta(modes, root)
    r = tip - root
    model.tip_rotation = np.column_stack([PHI_SLOPE * np.array([0.0, 1.0, 0.0]),
                                          PHI_SLOPE * np.array([1.0, 0.0, 0.0])])
    model.tip_translation = np.column_stack([np.cross(model.tip_rotation[:, k], r)
                                             for k in range(2)])
    return model


@dataclass
class Subreflector:
    mass: float
    inertia: np.ndarray            # about the drive centre, body/boom frame
    counterweight: float
    b: float                       # subreflector vertex to prime focus [m]
    K_B: float
    gamma: float
    k_p: float


def build_subreflector(half_angle: float) -> Subreflector:
    """Balanced subreflector about its drive centre; axis along z (axial approximation)."""
    R = SUB_DIAMETER / 2.0
    # the shell and ring sit in front (-z, toward the prime focus) of the drive centre;
    # a counterweight behind balances them (centre of mass at the drive centre)
    moment = SUB_SHELL_MASS * SUB_SHELL_OFFSET + SUB_RING_MASS * SUB_RING_OFFSET
    cw = moment / SUB_COUNTERWEIGHT_ARM
    mass = SUB_SHELL_MASS + SUB_RING_MASS + SUB_GIMBAL_MASS + cw

    def disc(m, radius, z):        # thin disc
        return m * np.diag([radius ** 2 / 4 + z ** 2, radius ** 2 / 4 + z ** 2, radius ** 2 / 2])

    def ring(m, radius, z):        # thin ring
        return m * np.diag([radius ** 2 / 2 + z ** 2, radius ** 2 / 2 + z ** 2, radius ** 2])

    inertia = (disc(SUB_SHELL_MASS, R, -SUB_SHELL_OFFSET)
               + ring(SUB_RING_MASS, 0.25, -SUB_RING_OFFSET)
               + ring(SUB_GIMBAL_MASS, 0.12, 0.0)
               + cw * np.diag([SUB_COUNTERWEIGHT_ARM ** 2, SUB_COUNTERWEIGHT_ARM ** 2, 0.0]))
    # optics: the subreflector intercepts the cone the dish subtends at its focus
    b = R / math.tan(half_angle)
    K_B = BEAM_DEVIATION_FACTOR * 2.0 * b / REFL_FOCAL_LENGTH
    gamma = (1.0 + 1.0 / GREGORIAN_MAGNIFICATION) / (2.0 * b)
    k_p = inertia[0, 0] * (TWO_PI * APM_SUSPENSION_HZ) ** 2
    return Subreflector(mass, inertia, cw, b, K_B, gamma, k_p)


# =============================================================================================
# Assembly check (same equations as apcs_dynamics.assembly; independent few lines).
# =============================================================================================


def pulse_response(M: np.ndarray, K: np.ndarray, D: np.ndarray, outputs: np.ndarray,
                   torque: np.ndarray, pulse: float = 0.4, duration: float = 30.0,
                   dt: float = 0.005) -> np.ndarray:
    """Peak |outputs @ q| of M q'' + D q' + K q = [T; 0] for a torque pulse (exact ZOH)."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])
    force = np.zeros(n)
    force[0:3] = torque
    B = np.concatenate([np.zeros(n), Minv @ force])
    aug = np.zeros((2 * n + 1, 2 * n + 1))
    aug[:2 * n, :2 * n] = A * dt
    aug[:2 * n, 2 * n] = B * dt
    step = scipy.linalg.expm(aug)
    Ad, Bd = step[:2 * n, :2 * n], step[:2 * n, 2 * n]
    x = np.zeros(2 * n)
    peak = np.zeros(outputs.shape[0])
    for i in range(int(round(duration / dt))):
        x = Ad @ x + (Bd if i * dt < pulse - 1e-12 else 0.0)
        peak = np.maximum(peak, np.abs(outputs @ x[:n]))
    return peak


def mass_matrix(J, m, com, apps, boom: BoomModel, sub: Subreflector, axes, boom_origin):
    """Generalised mass matrix over [omega, v, xi..., eta, theta_AS] (MODEL.md)."""
    n_app = sum(a['P'].shape[1] for a in apps)
    n_b, n_a = boom.modes.shape[1], axes.shape[1]
    size = 6 + n_app + n_b + n_a
    M = np.zeros((size, size))
    M[0:3, 0:3] = J
    M[0:3, 3:6] = skew(m * com)
    M[3:6, 0:3] = skew(m * com).T
    M[3:6, 3:6] = m * np.eye(3)
    col = 6
    for a in apps:
        n = a['P'].shape[1]
        at = a['dcm'] @ a['P']
        ar = a['dcm'] @ a['H'] + skew(a['origin']) @ at
        M[0:3, col:col + n], M[3:6, col:col + n] = ar, at
        M[col:col + n, 0:3], M[col:col + n, 3:6] = ar.T, at.T
        M[col:col + n, col:col + n] = np.eye(n)
        col += n
    # subreflector kinetic energy (balanced): drive centre p moves v + w x p + Phi eta',
    # turns w + Phi' eta' + A theta'
    eta = slice(col, col + n_b)
    drv = slice(col + n_b, size)
    p = boom_origin + boom.tip - boom.root
    L = np.zeros((3, size))
    L[:, 0:3] = -skew(p)
    L[:, 3:6] = np.eye(3)
    L[:, eta] = boom.tip_translation
    W = np.zeros((3, size))
    W[:, 0:3] = np.eye(3)
    W[:, eta] = boom.tip_rotation
    W[:, drv] = axes
    m_sub = sub.mass * L.T @ L + W.T @ sub.inertia @ W
    at = boom.P
    ar = boom.H + skew(boom_origin) @ at
    M[0:3, eta] += ar
    M[eta, 0:3] += ar.T
    M[3:6, eta] += at
    M[eta, 3:6] += at.T
    M[eta, eta] += np.eye(n_b)
    keep = np.ones((size, size), dtype=bool)
    keep[0:6, 0:6] = False                     # the rigid sub blocks are already in J, m, com
    M = M + np.where(keep, m_sub, 0.0)
    return M


# =============================================================================================
# YAML writing (plain text: flow-style arrays, folded sources)
# =============================================================================================


def number(x: float) -> str:
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f'non-finite value {x}')
    if x == 0.0:
        return '0.0'
    text = f'{x:.7g}'
    if 'e' in text:
        mantissa, exponent = text.split('e')
        if '.' not in mantissa:
            mantissa += '.0'
        return f'{mantissa}e{int(exponent):+03d}'   # YAML 1.1 floats need '.' and a signed exp
    return text if '.' in text else text + '.0'


def flow(value) -> str:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        return number(array)
    return '[' + ', '.join(flow(v) for v in array) + ']'


def folded(text: str, indent: int) -> str:
    pad = ' ' * indent
    lines = textwrap.wrap(' '.join(text.split()), width=max(40, 99 - indent),
                          break_on_hyphens=False)
    return '>-\n' + '\n'.join(pad + line for line in lines)


class Writer:
    def __init__(self):
        self.lines: list[str] = []
        self.count = 0

    def raw(self, text: str):
        self.lines.append(text)

    def key(self, indent: int, key: str, value: str | None = None):
        pad = ' ' * indent
        self.lines.append(f'{pad}{key}:' + ('' if value is None else f' {value}'))

    def text(self, indent: int, key: str, text: str):
        self.key(indent, key, folded(text, indent + 2))

    def q(self, indent: int, key: str, value, unit: str, source: str):
        """A quantity {value, unit, source}."""
        assert source.strip(), key
        self.key(indent, key)
        self.key(indent + 2, 'value', flow(value))
        self.key(indent + 2, 'unit', json.dumps(unit))
        self.text(indent + 2, 'source', source)
        self.count += 1

    def dump(self) -> str:
        return '\n'.join(self.lines) + '\n'


def nums(values, fmt: str = '.1f') -> str:
    """'a, b, c' for a source text."""
    return ', '.join(format(float(x), fmt) for x in values)


def mat(a: np.ndarray) -> np.ndarray:
    """Round tiny round-off to zero for readability."""
    a = np.array(a, dtype=float)
    scale = max(np.max(np.abs(a)), 1e-300)
    a[np.abs(a) < 1e-12 * scale] = 0.0
    return a


# =============================================================================================
# Main
# =============================================================================================


def derive() -> dict:
    # ---- paddles ------------------------------------------------------------------------
    paddle = build_paddle()
    half_y = BUS_SIZE[1] / 2.0
    dcm_north = np.column_stack([[0, -1, 0], [-1, 0, 0], [0, 0, -1]]).astype(float)
    dcm_south = np.column_stack([[0, 1, 0], [1, 0, 0], [0, 0, -1]]).astype(float)
    paddles = [('paddle_north', np.array([0.0, -half_y, 0.0]), dcm_north),
               ('paddle_south', np.array([0.0, half_y, 0.0]), dcm_south)]

    # ---- tower + boom, subreflector, main reflector -------------------------------------
    boom = build_boom()
    geom = dish_geometry()
    sub = build_subreflector(geom['half_angle'])
    focus = boom.tip + sub.b * geom['u_dish']       # Gregorian: F1 between sub and dish
    refl = build_reflector(focus)

    # ---- whole-spacecraft mass properties about the body origin -------------------------
    parts = []   # (name, mass, com_B, inertia about origin)
    for name, origin, dcm in paddles:
        nodes_B = origin + paddle.body.nodes @ dcm.T
        inertia_B = np.einsum('ij,njk,lk->nil', dcm, paddle.body.inertia, dcm)
        parts.append((name, *Lumped(nodes_B, paddle.body.mass, inertia_B)
                      .rigid_properties(np.zeros(3))))
    parts.append(('main_reflector', *refl.body.rigid_properties(np.zeros(3))))
    parts.append(('tower_and_boom', *boom.body.rigid_properties(np.zeros(3))))
    tip = boom.tip
    sub_inertia_O = sub.inertia + sub.mass * (tip @ tip * np.eye(3) - np.outer(tip, tip))
    parts.append(('subreflector', sub.mass, tip.copy(), sub_inertia_O))
    m_bus = M_TOTAL - sum(p[1] for p in parts)
    a, b, c = BUS_SIZE
    bus_inertia = m_bus / 12.0 * np.diag([b ** 2 + c ** 2, a ** 2 + c ** 2, a ** 2 + b ** 2])
    parts.insert(0, ('bus', m_bus, np.zeros(3), bus_inertia))
    J = sum(p[3] for p in parts)
    com = sum(p[1] * p[2] for p in parts) / M_TOTAL

    return dict(paddle=paddle, paddles=paddles, boom=boom, sub=sub, refl=refl, geom=geom,
                parts=parts, J=J, com=com, m_bus=m_bus, bus_inertia=bus_inertia)


def check(d: dict) -> dict:
    paddle, refl, boom, sub = d['paddle'], d['refl'], d['boom'], d['sub']
    apps = [dict(P=paddle.P, H=paddle.H, dcm=dcm, origin=origin)
            for _, origin, dcm in d['paddles']]
    apps.append(dict(P=refl.P, H=refl.H, dcm=np.eye(3), origin=refl.origin))
    axes = np.column_stack([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    M = mass_matrix(d['J'], M_TOTAL, d['com'], apps, boom, sub, axes, boom.root)
    eig = np.linalg.eigvalsh(M)
    # rotation coupling taken by the flexible parts (Schur complement on the rotation block)
    couplings = np.zeros((3, 3))
    for a in apps:
        at = a['dcm'] @ a['P']
        ar = a['dcm'] @ a['H'] + skew(a['origin']) @ at
        couplings += ar @ ar.T
    ar = boom.H + skew(boom.root) @ boom.P
    couplings += ar @ ar.T
    # stiffness and damping on the same coordinates; the paper's 1 N m x 0.4 s pulse
    n = M.shape[0]
    K = np.zeros((n, n))
    D = np.zeros((n, n))
    col = 6
    for omega, zeta in [(paddle.omega, ZETA_PADDLE)] * 2 + [(refl.omega, ZETA_REFL)]:
        for k, w in enumerate(omega):
            K[col + k, col + k] = w ** 2
            D[col + k, col + k] = 2 * zeta * w
        col += len(omega)
    refl_cols = slice(col - len(refl.omega), col)
    boom_cols = slice(col, col + 2)
    for k, w in enumerate(boom.omega):
        K[col + k, col + k] = w ** 2
        D[col + k, col + k] = 2 * ZETA_BOOM * math.sqrt(M[col + k, col + k] * w ** 2)
    for k in range(2):
        K[col + 2 + k, col + 2 + k] = sub.k_p
    k_b = np.array([[0.0, sub.K_B], [sub.K_B, 0.0]])
    directions = np.column_stack([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    per_axis = (sub.gamma * directions.T @ boom.tip_translation + axes.T @ boom.tip_rotation)
    K_E = k_b @ per_axis
    out_refl = np.zeros((2, n))
    out_refl[:, refl_cols] = refl.K_V
    out_boom = np.zeros((2, n))
    out_boom[:, boom_cols] = K_E
    pulse = {}
    for i, axis in enumerate('xyz'):
        torque = np.zeros(3)
        torque[i] = 1.0
        peaks = pulse_response(M, K, D, np.vstack([out_refl, out_boom]), torque)
        pulse[axis] = {'reflector': peaks[0:2], 'boom': peaks[2:4]}
    # effective masses per mode, and the Bessel bound sum_k P_k P_k^T <= m E (every direction)
    effective, bound = {}, {}
    for name, P, mass in (('paddle', paddle.P, paddle.mass),
                          ('main_reflector', refl.P, float(refl.body.mass.sum())),
                          ('tower_and_boom', boom.P, float(boom.body.mass.sum()))):
        effective[name] = (P ** 2).sum(axis=0)
        bound[name] = (float(np.linalg.eigvalsh(P @ P.T)[-1]), mass)
    return dict(M=M, eig=eig, couplings=couplings, effective=effective, bound=bound,
                pulse=pulse, K_E=K_E)


def write_yaml(d: dict, c: dict, path: Path) -> int:
    paddle, refl, boom, sub, geom = d['paddle'], d['refl'], d['boom'], d['sub'], d['geom']
    pulse_refl = {a: math.degrees(float(v['reflector'].max())) for a, v in c['pulse'].items()}
    parts = {p[0]: p for p in d['parts']}
    hz = lambda w: ', '.join(f'{x / TWO_PI:.3g}' for x in w)
    w = Writer()
    for line in textwrap.wrap(
            'Representative ETS-VI plant, generated by tools/derive_ets6_plant.py: do not edit by '
            'hand; change the assumptions at the top of that script and run it again. The paper '
            'gives no flight values (MODEL.md section 4): every number below is derived from '
            'public figures (2 t in orbit, bus about 3 x 2 x 2.8 m, 30 m paddle span, 3.5 m '
            'reflector on two points, zero-momentum 3-axis control), the paper\'s Table 3 and '
            'stated reasoning. Body frame: origin at the bus geometric centre; x east (roll), '
            'y south (pitch), z toward the earth (yaw, antenna boresight). Modal coordinates '
            'are mass-normalised.', width=92, break_on_hyphens=False):
        w.raw('# ' + line)
    w.raw('apcs_plant: 1')
    w.raw('name: ets6')
    w.text(0, 'description',
           'Representative ETS-VI (Engineering Test Satellite VI): three-axis stabilised body '
           'with zero-momentum reaction wheels; a 3.5 m offset main reflector deployed on the '
           'east face and connected at two hinges (three support modes and one dish bending '
           'mode); north and south solar paddles of 30 m span (out-of-plane, torsion and '
           'in-plane modes); the antenna tower and subreflector boom with the paper\'s '
           'Table 3 critical mode in each lateral direction, carrying a 0.7 m subreflector on '
           'a two-axis APM (apm_az, apm_el). '
           'Derived by tools/derive_ets6_plant.py; representative, not flight data.')

    # ---- body ---------------------------------------------------------------------------
    w.key(0, 'body')
    w.key(2, 'dofs', '[rx, ry, rz, tx, ty, tz]')
    w.q(2, 'mass', M_TOTAL, 'kg',
        'public figure: ETS-VI about 2 t in geostationary orbit. Budget used here: bus '
        f'{d["m_bus"]:.1f} kg (uniform box), two paddles {parts["paddle_north"][1]:.1f} kg '
        f'each, main reflector {parts["main_reflector"][1]:.1f} kg, antenna tower + boom '
        f'{parts["tower_and_boom"][1]:.1f} kg, subreflector with APM rotor {sub.mass:.2f} kg.')
    w.q(2, 'center_of_mass', mat(d['com']), 'm',
        'whole spacecraft, from the bus geometric centre: sum of m_k c_k / m over the bus '
        '(centred on the origin) and the lumped paddle, reflector, tower + boom and subreflector '
        'models (reflector on the east side, tower on the earth face).')
    w.q(2, 'inertia', mat(d['J']), 'kg m^2',
        f'whole spacecraft about the bus geometric centre, appendages undeformed, subreflector at '
        f'zero drive angle. Bus: uniform box {BUS_SIZE[0]} x {BUS_SIZE[1]} x {BUS_SIZE[2]} m of '
        f'{d["m_bus"]:.1f} kg, m (b^2 + c^2)/12 = diag({d["bus_inertia"][0, 0]:.0f}, '
        f'{d["bus_inertia"][1, 1]:.0f}, {d["bus_inertia"][2, 2]:.0f}). Plus, by parallel-axis '
        f'sums over their lumped models (sum m_i (|r_i|^2 E - r_i r_i^T) + I_i): each paddle '
        f'(diag {np.diag(parts["paddle_north"][3]).round(0).tolist()}), the main reflector '
        f'(diag {np.diag(parts["main_reflector"][3]).round(0).tolist()}), the tower + boom '
        f'(diag {np.diag(parts["tower_and_boom"][3]).round(1).tolist()}) and the subreflector '
        f'(diag {np.diag(parts["subreflector"][3]).round(1).tolist()}). The paddles dominate '
        'roll and yaw; the reflector on the east side gives the x-z product of inertia.')
    w.key(2, 'wheels')
    w.q(4, 'momentum', WHEEL_MOMENTUM, 'N m s',
        'public figure: zero-momentum three-axis attitude control (reaction wheels near zero '
        'bias); initial stored wheel momentum zero.')

    # ---- appendages ---------------------------------------------------------------------
    w.key(0, 'appendages')
    eff = (paddle.P ** 2).sum(axis=0)
    panels = paddle.length - PADDLE_YOKE_LENGTH
    panel_mass = PADDLE_PANEL_AREAL_MASS * panels * PADDLE_WIDTH
    stiff = paddle.stiffness
    dx = paddle.length / (paddle.body.count - 1)
    for name, origin, dcm in d['paddles']:
        side = 'north (-y)' if name == 'paddle_north' else 'south (+y)'
        w.raw(f'  - name: {name}')
        w.key(4, 'kind', 'paddle')
        w.q(4, 'origin', origin, 'm',
            f'paddle root at the drive (SADM) on the centre of the {side} face of the '
            f'{BUS_SIZE[1]} m deep bus; (30 m span - {BUS_SIZE[1]} m)/2 = {paddle.length} m wing.')
        w.q(4, 'dcm_BA', dcm, '1',
            'paddle frame to body frame, columns = paddle axes in the body frame: x_a along the '
            'span outward, y_a across the panels (in-plane), z_a normal to the cells. Drawn at '
            'local noon with the cells facing the sun (anti-earth, -z); the drive turns the wing '
            'about its span once per day, which turns the x and z components of C P and C H into '
            'each other.')
        w.q(4, 'mass', paddle.mass, 'kg',
            f'{PADDLE_PANELS} rigid panels of {panels / PADDLE_PANELS:g} x {PADDLE_WIDTH} m at '
            f'{PADDLE_PANEL_AREAL_MASS} kg/m^2 (CFRP honeycomb, Si cells, harness, hinges) = '
            f'{panel_mass:.1f} kg, plus a {PADDLE_YOKE_LENGTH} m yoke of {PADDLE_YOKE_MASS} kg. '
            f'{2 * panels * PADDLE_WIDTH:.1f} m^2 of array in all, about 5 kW at the beginning '
            'of life.')
        w.q(4, 'frequencies', paddle.omega, 'rad/s',
            f'{hz(paddle.omega)} Hz: first out-of-plane bending, first torsion, first in-plane '
            'bending of the cantilevered wing; typical of large rigid-panel wings of the era '
            '(out-of-plane 0.1-0.2 Hz, torsion 0.3-0.5 Hz, in-plane 0.5-1 Hz): out-of-plane at '
            'the low end for a 14 m four-panel wing whose flexibility is in its hinges and yoke, '
            'torsion and in-plane mid-range. '
            f'Equivalent uniform stiffnesses that give them: EI_out = {stiff["EI_out"]:.4g}, '
            f'GJ = {stiff["GJ"]:.4g}, EI_in = {stiff["EI_in"]:.4g} N m^2.')
        w.q(4, 'damping', [ZETA_PADDLE] * 3, '1',
            'structural damping of a hinged CFRP wing, 0.5 % (low, as measured on deployed '
            'arrays; no added damping).')
        src_ph = (f'uniform-stiffness cantilever wing, {paddle.length} m, {paddle.mass:.1f} kg '
                  f'(2 m yoke of {PADDLE_YOKE_MASS} kg, 12 m of panels), lumped into '
                  f'{paddle.body.count - 1} elements of {dx:.3g} m '
                  '(nodal masses, each strip\'s rotary inertia m (dx^2 + w^2)/12); bending modes '
                  'from Hermite Euler-Bernoulli elements, torsion from a torsion rod with the '
                  'panels\' polar inertia m w^2/12 per node; root clamped, modes mass-normalised '
                  '(Phi^T M Phi = I). Columns: out-of-plane, torsion, in-plane.')
        w.q(4, 'P', mat(paddle.P), 'kg^0.5',
            src_ph + ' P = sum m_i phi_i about the root, paddle frame. Effective masses P^2 = '
            f'{nums(eff)} kg; per direction (x_a, y_a, z_a) the sum over modes, diag(sum P P^T) = '
            f'{nums(np.diag(paddle.P @ paddle.P.T))} kg, stays below the wing\'s '
            f'{paddle.mass:.1f} kg (a uniform cantilever\'s first mode takes 61 %; '
            'the root strip and the higher modes take the rest).')
        w.q(4, 'H', mat(paddle.H), 'kg^0.5 m',
            src_ph + ' H = sum (r_i x m_i phi_i + I_i sigma_i) about the root, paddle frame. '
            f'Effective inertias H^2 about the root: '
            f'{nums((paddle.H ** 2).sum(axis=0), ".0f")} kg m^2.')

    # main reflector
    r = refl
    eff_r = (r.P ** 2).sum(axis=0)
    w.raw('  - name: main_reflector')
    w.key(4, 'kind', 'reflector')
    w.q(4, 'origin', mat(r.origin), 'm',
        f'midpoint of the two deployment hinges, which are on the east face (x = '
        f'{BUS_SIZE[0] / 2}) at y = +-{REFL_HINGE_HALF_SPACING}, z = {REFL_HINGE_Z} m (paper '
        'Fig. 3: two-point connection). Appendage frame parallel to the body frame (dcm_BA '
        'omitted = identity).')
    w.q(4, 'mass', float(r.body.mass.sum()), 'kg',
        f'offset CFRP dish of {REFL_DIAMETER} m projected diameter ({r.shell_area:.2f} m^2 of '
        f'curved surface at {REFL_SHELL_AREAL_MASS} kg/m^2, skins on honeycomb with radial back '
        f'ribs = {REFL_SHELL_AREAL_MASS * r.shell_area:.1f} kg), rim ring {REFL_RIM_MASS} kg, two '
        f'deployment arms with hinge halves {REFL_ARM_MASS} kg each.')
    w.q(4, 'frequencies', r.omega, 'rad/s',
        f'{hz(r.omega)} Hz: dish on its two-point support rotating about the hinge line (flap), '
        'about the arm direction (twist), about the third principal axis (sway), then the first '
        'dish bending mode. Deployed antennas are specified above ~1-2 Hz (a decade clear of the '
        'ACS bandwidth and the paddle modes); the paper\'s Fig. 11 sweeps this rigidity and '
        'finds the beam deviation far below 0.001 deg over its range, so a mid-range nominal is '
        'used: with these values the paper\'s 1 N m, 0.4 s body torque moves the beam through the '
        'reflector modes (K_V xi) by at most '
        f'{pulse_refl["x"]:.1e}, {pulse_refl["y"]:.1e}, {pulse_refl["z"]:.1e} deg for a torque '
        'about x, y, z (linear model, computed by the script). The support modes follow the '
        'two-point geometry (hinge line softest); a ribbed sandwich dish bends well above them.')
    w.q(4, 'damping', [ZETA_REFL] * 4, '1',
        'CFRP dish on latched hinges: 0.5 % (lightly damped; the paper does not give zeta_A).')
    src_r = (f'lumped model: offset paraboloid (F = {REFL_FOCAL_LENGTH} m, aperture centre '
             f'{REFL_OFFSET} m off the parent axis) on a polar grid of '
             f'{int(r.dish.sum()) - 72} shell nodes (mass ~ curved area) + 72 rim nodes + 2 arms '
             'of 8 nodes. Modes 0-2: rigid rotation by alpha = 1/sqrt(I_axis) about the '
             'principal axes of the reflector\'s inertia about the hinge midpoint (axes '
             f'{(np.round(r.axes.T, 3) + 0.0).tolist()}, I_axis {nums(r.axis_inertia)} '
             'kg m^2), i.e. the dish moving on the flexibility of its two hinges; mode 3: rim '
             'flapping along the surface normal, w = rho^2/R^2 about the arm attachments, '
             'M-orthogonalised to modes 0-2 '
             f'({100 * r.bending_fraction:.0f} % of the shape remains) and mass-normalised; '
             'arms fixed in mode 3.')
    w.q(4, 'P', mat(r.P), 'kg^0.5',
        src_r + ' P = sum m_i phi_i = m (e x (c - O_A))/sqrt(I_axis) for the rigid modes. '
        f'Effective masses {", ".join(f"{x:.1f}" for x in eff_r)} kg; largest eigenvalue of '
        f'sum P P^T {np.linalg.eigvalsh(r.P @ r.P.T)[-1]:.1f} kg < {r.body.mass.sum():.1f} kg.')
    w.q(4, 'H', mat(r.H), 'kg^0.5 m',
        src_r + ' H = sum r_i x m_i phi_i about the hinge midpoint = I_OA e/sqrt(I_axis) for '
        'the rigid modes.')
    w.q(4, 'beam_sensitivity', mat(r.K_V), 'rad kg^-0.5 m^-1',
        'K_V, beam angles (rotations about body x, y; boresight +z) per modal coordinate. Each '
        'mode\'s dish displacement is fitted by a rigid motion (translation t, rotation theta, '
        'mass-weighted least squares); with the feed image fixed to the body, the boresight '
        'moves by theta x z + (BDF/F) delta_f, delta_f the displacement of the dish focus: the '
        'dish axis turning plus the focus leaving the feed image (a lateral feed offset d steers '
        f'the beam by -BDF d/F). BDF = {BEAM_DEVIATION_FACTOR}, between the values of Lo\'s '
        f'formula (k = {LO_TAPER_K}) for the 3.5 m offset aperture, '
        f'{lo_bdf(REFL_DIAMETER, REFL_FOCAL_LENGTH):.2f}, and for its parent dish of '
        f'{2 * (REFL_OFFSET + REFL_DIAMETER / 2)} m, '
        f'{lo_bdf(2 * (REFL_OFFSET + REFL_DIAMETER / 2), REFL_FOCAL_LENGTH):.2f}; F = '
        f'{REFL_FOCAL_LENGTH} m. For a tilt alpha about the vertex this gives (1 + BDF) alpha = '
        f'{1 + BEAM_DEVIATION_FACTOR:.2f} alpha, i.e. 2 alpha times an effective factor '
        f'{(1 + BEAM_DEVIATION_FACTOR) / 2:.3f}; tilts about the hinges also move the focus, '
        'which the second term adds.')

    # ---- subreflector -------------------------------------------------------------------
    bm = boom
    tip_rel = bm.tip - bm.root
    w.key(0, 'subreflector')
    w.key(2, 'name', 'subreflector_boom')
    w.key(2, 'axes')
    axis_src = ('APM drive axes in the boom frame (= body frame): apm_az turns the '
                'subreflector about y (beam east-west), apm_el about x (beam north-south).')
    disp_src = ('Gregorian-type optics, axial approximation (the subreflector axis taken along '
                'z; the prime focus F1 lies between it and the main dish, i.e. on its -z side): '
                'a drive rotation t about axis a turns the reflected ray by 2t and moves the '
                'focal image by 2 t b (a x u), u = -z; a lateral translation delta moves it by '
                'delta (1 + 1/M) along delta. The direction that acts like a positive rotation '
                'is therefore a x (-z).')
    w.raw('    - name: apm_az')
    w.q(6, 'axis', [0.0, 1.0, 0.0], '1', axis_src)
    w.q(6, 'displacement_direction', [-1.0, 0.0, 0.0], '1', disp_src + ' For a = y: -x.')
    w.raw('    - name: apm_el')
    w.q(6, 'axis', [1.0, 0.0, 0.0], '1', axis_src)
    w.q(6, 'displacement_direction', [0.0, 1.0, 0.0], '1', disp_src + ' For a = x: +y.')
    w.key(2, 'boom')
    w.q(4, 'origin', bm.root, 'm',
        f'boom root = antenna tower base on the earth face (z = +{BUS_SIZE[2] / 2} m), '
        f'{TOWER_BASE[0]} m east of its centre, on the side of the east reflector. The paper\'s '
        '"support boom" is modelled as the tower + boom assembly (see P).')
    w.q(4, 'frequencies', bm.omega, 'rad/s',
        f'{hz(bm.omega)} Hz: the critical support mode seen by apm_az (rocking about y) and by '
        'apm_el (rocking about x), bare boom (subreflector excluded; K = w^2). Chosen at about a '
        f'decade above an assumed fine-pointing ADCS bandwidth of {ADCS_BANDWIDTH_HZ} Hz, so that '
        'the resonance is gain-stabilised as the paper\'s Fig. 12 treats it (gain jump within '
        'the gain margin); the x-rocking slightly stiffer (deeper truss in y). Implied base '
        f'rocking stiffness w^2/Phi\'^2 = {bm.omega[0] ** 2 / PHI_SLOPE ** 2:.0f} and '
        f'{bm.omega[1] ** 2 / PHI_SLOPE ** 2:.0f} N m/rad: a soft, latch-dominated interface.')
    w.q(4, 'damping', [ZETA_BOOM] * 2, '1', 'paper Table 3, nominal zeta_ASB = 0.01 (both modes).')
    src_b = (f'Table 3 nominal, one mode per lateral direction: Phi\'_AS = {PHI_SLOPE}, Phi_AS = '
             f'{PHI_DISPLACEMENT}. A mass-normalised mode turning the drive centre by Phi\' and '
             'moving it laterally by Phi is a rotation by Phi\' about an axis |Phi/Phi\'| = '
             f'{bm.lever:.3f} m from it, with effective inertia 1/Phi\'^2 = '
             f'{1 / PHI_SLOPE ** 2:.1f} kg m^2 about that axis (effective lateral mass at the '
             f'drive centre 1/Phi^2 = {1 / PHI_DISPLACEMENT ** 2:.0f} kg): far more than a bare '
             'CFRP boom (10-20 kg would give Phi ~ 0.5), so the mode is the antenna tower + '
             'boom assembly moving together. Lumped model: tower (CFRP truss, '
             f'{TOWER_HEIGHT} m, {bm.tower_mass:.1f} kg, longerons {TOWER_DEPTH_X} x '
             f'{bm.tower_depth_y:.3f} m), boom arm {BOOM_ARM_MASS} kg reaching {BOOM_REACH_X} m '
             f'east at {bm.lever:.3f} m above the base, APM stator {APM_STATOR_MASS} kg at the '
             'drive centre; tower mass and truss depth in y solved so that the inertia about the '
             'base is 1/Phi\'^2 about both x and y. Modes: rigid rocking by alpha = Phi\' about y '
             '(mode 0) and x (mode 1) through the base, on the compliance of the base interface.')
    w.q(4, 'P', mat(bm.P), 'kg^0.5',
        src_b + ' P = sum m_i phi_i about the root (boom frame = body frame). Effective masses '
        f'{", ".join(f"{x:.1f}" for x in (bm.P ** 2).sum(axis=0))} kg < the assembly\'s '
        f'{bm.body.mass.sum():.1f} kg.')
    w.q(4, 'H', mat(bm.H), 'kg^0.5 m',
        src_b + ' H = sum (r_i x m_i phi_i + I_i sigma_i) about the root = I_base e Phi\'; its '
        'main entries are sqrt(I_base) = 1/|Phi\'|.')
    w.q(4, 'tip_position', tip_rel, 'm',
        f'drive centre from the tower base: {BOOM_REACH_X} m east (boom reach) and '
        f'|Phi/Phi\'| = {bm.lever:.3f} m up; in the body frame {np.round(bm.tip, 3).tolist()} m, '
        f'just above the earth face near its east edge, {sub.b:.3f} m beyond the prime focus of '
        f'the east dish (Gregorian-type; F1 = {np.round(r.focus, 3).tolist()} m).')
    w.q(4, 'tip_translation', mat(bm.tip_translation), 'kg^-0.5',
        'Phi_AS as a vector: Phi\' e x r_tip of the rocking modes. Along the displacement '
        f'directions (-x for apm_az, +y for apm_el) it is +{PHI_DISPLACEMENT} = Table 3 nominal; '
        f'the z entry of mode 0 (-Phi\' x {BOOM_REACH_X} m) is a defocus, not seen by the beam.')
    w.q(4, 'tip_rotation', mat(bm.tip_rotation), 'rad kg^-0.5 m^-1',
        f'Phi\'_AS = {PHI_SLOPE} (Table 3 nominal) about y (mode 0, seen by apm_az) and about x '
        '(mode 1, seen by apm_el).')
    w.q(2, 'mass', sub.mass, 'kg',
        f'{SUB_DIAMETER} m CFRP sandwich subreflector {SUB_SHELL_MASS} kg, back ring '
        f'{SUB_RING_MASS} kg, APM rotating parts (gimbal ring, motor rotors, encoder discs) '
        f'{SUB_GIMBAL_MASS} kg, counterweight {sub.counterweight:.3f} kg at '
        f'{SUB_COUNTERWEIGHT_ARM} m behind the drive centre to balance the shell and ring.')
    w.q(2, 'center_of_mass', [0.0, 0.0, 0.0], 'm',
        'balanced by design (counterweight): centre of mass at the drive centre, so the APM '
        'torque does not react on the boom through an offset (Omega_AS = I_AS Phi\'_AS).')
    w.q(2, 'inertia', mat(sub.inertia), 'kg m^2',
        f'about the drive centre, axis along z: shell as a thin disc (m R^2/4 + m h^2, R = '
        f'{SUB_DIAMETER / 2}, h = {SUB_SHELL_OFFSET} m), back ring (m r^2/2 + m h^2, r = 0.25 m), '
        'gimbal ring (r = 0.12 m) and the counterweight (m l^2). I_AS about both drive axes '
        f'{sub.inertia[0, 0]:.4f} kg m^2.')
    w.q(2, 'bearing_stiffness', [sub.k_p, sub.k_p], 'N m/rad',
        f'flexural pivots, k_p = I_AS (2 pi {APM_SUSPENSION_HZ} Hz)^2: a fine-pointing APM with '
        'direct-drive torquers and a ~+-1 deg stroke on soft (launch-locked) flexures has no '
        'stiction or backlash (needed for 0.002 deg pointing); designed soft, its suspension '
        f'frequency at half the assumed {ADCS_BANDWIDTH_HZ} Hz ADCS bandwidth so the loop '
        f'dominates, with a holding torque of {sub.k_p * math.radians(1) * 1e3:.2f} mN m at '
        '1 deg, far below a small torquer\'s.')
    w.q(2, 'bearing_damping', [0.0, 0.0], 'N m s/rad',
        'flexure hysteresis negligible; the motor\'s electrical damping belongs to the ADCS '
        'drive loop, not to the plant.')
    w.q(2, 'drive_ratio', [[0.0, sub.K_B], [sub.K_B, 0.0]], '1',
        'K_B, beam angles (x, y) per drive angle (apm_az, apm_el). A drive rotation t moves '
        'the prime-focus image by 2 t b (b = subreflector vertex to prime focus), which steers '
        f'the main reflector\'s beam by BDF 2 t b/F: K_B = {BEAM_DEVIATION_FACTOR} x 2 x '
        f'{sub.b:.3f}/{REFL_FOCAL_LENGTH} = {sub.K_B:.4f} < 1. b from the subreflector '
        f'intercepting the cone the dish subtends at its focus: b = (D_s/2)/tan('
        f'{math.degrees(geom["half_angle"]):.1f} deg) = {sub.b:.3f} m. Positive for the '
        'Gregorian geometry (apm_az turns the beam about +y, apm_el about +x). Axial '
        'approximation: the subreflector axis is ~39 deg off z in the offset geometry, which '
        'would lower K_B by its cosine; neglected.')
    w.q(2, 'gamma', sub.gamma, 'rad/m',
        'equivalent drive angle per lateral subreflector displacement: a translation delta moves '
        'the focal image by delta (1 + 1/M) (Gregorian, real image; Cassegrain would give '
        '1 - 1/M), a rotation t by 2 t b; gamma = (1 + 1/M)/(2 b) with M = '
        f'{GREGORIAN_MAGNIFICATION} (typical offset dual-reflector magnification), b = '
        f'{sub.b:.3f} m. With Table 3 nominal, gamma Phi_AS = {sub.gamma * PHI_DISPLACEMENT:.4f} '
        f'against Phi\'_AS = {PHI_SLOPE}: the displacement steers the beam against the tilt.')

    # ---- beam ---------------------------------------------------------------------------
    w.key(0, 'beam')
    w.q(2, 'body_sensitivity', [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], '1',
        'boresight along body +z (earth): beam angles x, y are the body rotations about x and y; '
        'a rotation about z (boresight) does not move the beam centre.')
    text = w.dump()
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding='utf-8')
    return w.count


def table(d: dict, c: dict) -> str:
    """The short summary printed after writing the file."""
    paddle, refl, boom, sub = d['paddle'], d['refl'], d['boom'], d['sub']
    hz = lambda omega: ' '.join(f'{x / TWO_PI:.3g}' for x in omega)
    rows = [('part', 'mass kg', 'mode frequencies Hz', 'max|P| kg^0.5', 'max|H| kg^0.5 m')]
    rows.append(('bus (box)', f'{d["m_bus"]:.1f}', '-', '-', '-'))
    for name, model in (('paddle (each)', paddle), ('main_reflector', refl),
                        ('tower+boom', boom)):
        rows.append((name, f'{model.body.mass.sum():.1f}', hz(model.omega),
                     f'{np.abs(model.P).max():.3f}', f'{np.abs(model.H).max():.2f}'))
    rows.append(('subreflector', f'{sub.mass:.2f}', '-', '-', '-'))
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    out = ['  '.join(cell.ljust(widths[i]) for i, cell in enumerate(row)).rstrip()
           for row in rows]
    out.insert(1, '  '.join('-' * width for width in widths))
    J = d['J']
    eff = c['effective']
    out += [
        '',
        f'whole spacecraft: {M_TOTAL:.1f} kg, centre of mass {nums(d["com"], ".4f")} m',
        f'J about the origin: diag {nums(np.diag(J))} kg m^2, Ixz {J[0, 2]:.1f}',
        f'sum Omega_AR Omega_AR^T / J (diagonal, all flexible parts): '
        f'{nums(np.diag(c["couplings"]) / np.diag(J), ".3f")}',
        f'assembled mass matrix: smallest eigenvalue {c["eig"][0]:.4g} '
        f'(positive definite: {bool(c["eig"][0] > 0)})',
        f'effective masses P^2 [kg]: paddle {nums(eff["paddle"])}, reflector '
        f'{nums(eff["main_reflector"])}, tower+boom {nums(eff["tower_and_boom"])}',
        'largest eigenvalue of sum P P^T vs mass [kg]: '
        + ', '.join(f'{k} {v[0]:.1f} < {v[1]:.1f}' for k, v in c['bound'].items()),
        f'reflector K_V max {np.abs(refl.K_V).max():.4f} rad kg^-0.5 m^-1',
        f'boom: Phi_AS {PHI_DISPLACEMENT}, Phi\'_AS {PHI_SLOPE}, lever {boom.lever:.3f} m, '
        f'tower {boom.tower_mass:.2f} kg, truss depth y {boom.tower_depth_y:.3f} m',
        f'subreflector: I_AS {sub.inertia[0, 0]:.4f} kg m^2, K_B {sub.K_B:.4f}, gamma '
        f'{sub.gamma:.4f} rad/m, k_p {sub.k_p:.4f} N m/rad, K_E {c["K_E"][0, 1]:.4f}',
        'peak beam deviation [deg] for 1 N m x 0.4 s (reflector modes | boom modes):']
    for axis, v in c['pulse'].items():
        out.append(f'  torque about {axis}: {nums(np.degrees(v["reflector"]), ".2e")} | '
                   f'{nums(np.degrees(v["boom"]), ".2e")}')
    return '\n'.join(out)


def cross_check(d: dict, path: Path) -> str:
    """If apcs_dynamics is importable, recompute P, H with its helpers and load the file."""
    try:
        sys.path[:0] = [str(package) for package in sorted((REPO / 'src').glob('*'))
                        if package.is_dir()]
        from apcs_dynamics import modal
        from apcs_dynamics.params import load_plant
    except ImportError:
        return 'apcs_dynamics not importable: cross-check skipped'
    for name, model, origin in (('paddle', d['paddle'], np.zeros(3)),
                                ('main_reflector', d['refl'], d['refl'].origin),
                                ('tower+boom', d['boom'], d['boom'].root)):
        mass = modal.lumped_mass_matrix(model.body.mass, model.body.inertia)
        modal.check_modal_data(mass, model.modes, model.body.nodes, where=name)
        P, H = modal.modal_momenta(mass, model.modes, model.body.nodes, origin)
        if not (np.allclose(P, model.P, atol=1e-9) and np.allclose(H, model.H, atol=1e-9)):
            raise AssertionError(f'{name}: P, H differ from apcs_dynamics.modal')
    plant = load_plant(path)
    return (f'apcs_dynamics cross-check: P, H agree with apcs_dynamics.modal; '
            f'load_plant({path.name}) accepted plant {plant.name!r}')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--out', type=Path, default=DEFAULT_OUT, help='plant file to write')
    args = parser.parse_args(argv)
    d = derive()
    c = check(d)
    if c['eig'][0] <= 0:
        print(f'error: assembled mass matrix not positive definite ({c["eig"][0]:.3e})',
              file=sys.stderr)
        return 1
    for name, (largest, mass) in c['bound'].items():
        if largest >= mass:
            print(f'error: {name}: effective modal mass {largest:.2f} kg in one direction '
                  f'exceeds its mass {mass:.2f} kg', file=sys.stderr)
            return 1
    count = write_yaml(d, c, args.out)
    print(table(d, c))
    print(f'\nwrote {count} quantities to {args.out}')
    print(cross_check(d, args.out))
    return 0


if __name__ == '__main__':
    sys.exit(main())
