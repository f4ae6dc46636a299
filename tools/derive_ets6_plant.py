#!/usr/bin/env python3
"""Derive the representative ETS-VI plant file ``ros2_ws/config/plants/ets6.yaml``.

The paper (docs/MODEL.md section 4) gives no flight values for ETS-VI's masses, inertias or
frequencies. This script builds a representative set from a few public figures (about 2 t in
geostationary orbit, a bus of about 3 x 2 x 2.8 m, a 30 m solar paddle span, a 3.5 m main
reflector connected at two points, zero-momentum three-axis control), the paper's Table 3
boom parameters, and physical reasoning. Every assumption is a named constant below with its
reasoning; every number written to the plant file is derived from them, and its ``source``
text says how.

Models (interface-fixed, mass-normalised; DOF order ux uy uz rx ry rz):

- solar paddles: the apcs_structures FE model ``structures.paddle`` (3-D Euler-Bernoulli
  frame, consistent mass: CFRP tube yoke, equivalent spine with cross-members carrying the
  panel mass; docs/FE.md), its spine tuned to the first out-of-plane, torsion and in-plane
  frequencies below; the modes retained by their effective mass within the controllers' band;
- main reflector: the apcs_structures FE model ``structures.reflector`` (offset paraboloid of
  CFRP tube ribs and rim carrying the shell mass, two CFRP deployment arms clamped at the two
  hinges: paper Fig. 3), untuned, as validated against CalculiX (tests/test_calculix.py); the
  modes retained by their beam sensitivity; K_V from the dish's best-fit rigid motion per FE
  mode (``reflector_beam_sensitivity``);
- subreflector support: the paper's Table 3 critical mode, one per lateral direction, built
  as the antenna tower + boom assembly rocking on the compliance of its base (lumped masses:
  Table 3 is the paper's own FE data for the boom; the FE tube ``structures.boom`` does not
  give its Phi_AS, Phi'_AS, see ``fe_boom_check``);
- whole spacecraft: bus box plus every part's rigid mass properties (the paddles' and the
  reflector's from their FE mass matrices) by parallel-axis sums.

P and H are the translation and rotation rows of R^T M Phi (R the rigid-body modes about the
appendage origin), i.e. P = sum m_i phi_i, H = sum (r_i x m_i phi_i + I_i sigma_i).

Run from the repository root with the project's venv (numpy, scipy, apcs_structures,
apcs_dynamics; the YAML is written as plain text):

    .venv/bin/python tools/derive_ets6_plant.py            # writes the file and prints a table
    .venv/bin/python tools/derive_ets6_plant.py --out X    # write elsewhere
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO / 'ros2_ws' / 'config' / 'plants' / 'ets6.yaml'
sys.path[:0] = [str(package) for package in sorted((REPO / 'src').glob('*'))
                if (package / package.name).is_dir() and str(package) not in sys.path]

from apcs_dynamics import modal                               # noqa: E402
from apcs_structures import frame, structures                 # noqa: E402
from apcs_structures.modalset import ModalSet                 # noqa: E402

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

# --- solar paddles (apcs_structures.structures.paddle; docs/FE.md) -----------------------------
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
PADDLE_YOKE_MASS = 6.0      # kg: CFRP tube frame (r 40 mm, t 1.2 mm) and its hinges.
PADDLE_YOKE_WIDTH = 1.0     # m: the V-shaped yoke meets the inner hinge line at y = +-0.5 m.
PADDLE_ROOT_WIDTH = 0.3     # m: the yoke's two root fittings on the drive flange (the
#                             interface, both clamped) at y = +-0.15 m.
PADDLE_STATIONS_PER_PANEL = 4   # FE stations (spine elements, cross-members) per panel.
F_PADDLE_OUT_OF_PLANE = 0.12  # Hz. Large rigid-panel wings of the era: 0.1-0.2 Hz; a 14 m
#                             four-panel wing with a 2 m yoke, whose flexibility is in the
#                             panel hinges and the yoke, sits near the low end.
F_PADDLE_TORSION = 0.40     # Hz. Typical 0.3-0.5 Hz: the 2.4 m wide panels give the wing a
#                             large polar inertia, the closed-loop hinge lines a fair torsional
#                             stiffness.
F_PADDLE_IN_PLANE = 0.70    # Hz. Typical 0.5-1 Hz: in-plane the wing is 2.4 m deep, the
#                             stiffness is that of the yoke and the hinge pairs.
#                             The FE spine's Iy, J, Iz (the panels and hinge lines smeared) are
#                             tuned by structures.paddle so that the first mode of each family
#                             is at these three frequencies; the others follow from the FE model.
ZETA_PADDLE = 0.005         # structural damping of a hinged CFRP wing (brief: ~0.005).
PADDLE_MODES_COMPUTED = 12  # lowest FE modes computed (to ~4 Hz).
PADDLE_BAND_HZ = 1.0        # Hz: retention band. The paddles reach the beam only through the
#                             body; the ACS (crossover 0.012 Hz, roll-off 0.04 Hz) and the ADCS
#                             (crossover 0.3 Hz, the boom resonance it gain-stabilises at
#                             1-1.2 Hz) act below 1 Hz. Above it a wing mode's mass is left in
#                             the rigid body (modal truncation; body.inertia has all of it).
PADDLE_MIN_SHARE = 0.05     # retain a mode in the band if it carries >= 5 % of the wing's mass
#                             (P_j^2/m) or of its inertia about the root (H_j^2/I_jj) in some
#                             direction j.

# --- main reflector (apcs_structures.structures.reflector; docs/FE.md) --------------------------
REFL_DIAMETER = 3.5         # m, projected aperture (paper: 3.5 m main reflector).
REFL_FOCAL_LENGTH = 2.8     # m, parent paraboloid: F/D = 0.8 on the projected aperture, usual
#                             for an offset multibeam reflector.
REFL_OFFSET = 2.0           # m, aperture centre from the parent axis: clearance 0.25 m between
#                             the aperture and the parent axis (no blockage by the subreflector).
REFL_SHELL_AREAL_MASS = 1.6   # kg/m^2 over the curved surface: CFRP skins on honeycomb, lumped
#                             on the FE dish nodes; the 12 radial back ribs (CFRP tubes r 40 mm,
#                             t 0.8 mm) and the rim ring (r 30 mm, t 0.9 mm) are FE members with
#                             their own mass (together ~0.65 kg/m^2 more).
REFL_ARM_MASS = 2.5         # kg each: two CFRP deployment arms (tube r 40 mm, t 1.0 mm) with the
#                             moving halves of the hinges and latches (the paper: connected at
#                             two points via its deployment mechanisms, Fig. 3).
REFL_HINGE_HALF_SPACING = 0.6   # m: the two hinges at y = +-0.6 m on the east (+x) face.
REFL_HINGE_Z = -1.0         # m: hinge height on the east face, level with the dish's inner part.
#                             The rest of the reflector (12 ribs of 4 elements, rim with 2
#                             elements per rib bay, arms to the ribs' second station, CFRP
#                             E 120 GPa, G 45 GPa, 1600 kg/m^3) is structures.reflector's
#                             default, as validated against CalculiX; its frequencies are the FE
#                             model's own (2.7-14 Hz for the retained modes, against 2.5-8 Hz
#                             assumed by the earlier lumped model): all a decade above the ADCS
#                             crossover and above the boom resonance, so no controller depends
#                             on them, and Fig. 11 sweeps the rigidity anyway; not tuned.
REFL_MODES_COMPUTED = 16    # lowest FE modes computed (to ~90 Hz).
REFL_MIN_BEAM_SHARE = 0.01  # retain a reflector mode if its quasi-static beam response to a
#                             body angular acceleration, max_ij |K_V,ik Omega_AR,jk| / w_k^2,
#                             is >= 1 % of the largest mode's: the reflector is kept for its
#                             share of the pointing error (the body sees its modes only far
#                             above the ACS band; their mass stays in the rigid body).
ZETA_REFL = 0.005           # CFRP with latched hinges, lightly damped.
FEED_EDGE_TAPER_DB = -10.0  # dB: the main reflector's illumination at the aperture rim
#                             (amplitude, parabolic on a pedestal over the aperture), usual
#                             for a low-spillover multibeam feed. K_V's beam deviation is
#                             computed from it for the offset geometry (beam_deviation_matrix).
BEAM_DEVIATION_FACTOR = 0.85  # scalar BDF, used for K_B (the subreflector drive, axial
#                             approximation; K_V uses beam_deviation_matrix): Lo's formula
#                             BDF = (1 + k (D/4F)^2)/(1 + (D/4F)^2), k ~ 0.36 for a ~-10 dB
#                             taper, gives 0.94 for the offset aperture (D = 3.5 m) and 0.80
#                             for its parent (D = 7.5 m); an offset reflector falls in between
#                             (both bounds are recomputed and printed by lo_bdf below). The
#                             offset matrix gives 0.848 for the apm_az image motion (across
#                             the central ray), i.e. this value.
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
# Lumped-mass helpers for the tower + boom model (same definitions as apcs_dynamics.modal;
# cross_check compares them).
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
# Solar paddles and main reflector: the apcs_structures FE models (docs/FE.md).
# =============================================================================================


@dataclass
class FEAppendage:
    """An appendage from the apcs_structures frame FE model.

    ``computed`` holds the lowest FE modes (P, H about the appendage origin, the FE mass matrix
    and shapes, the rigid mass properties of the whole FE model); ``modes`` the retained ones
    (``computed.select(retained)``), which go to the plant file.
    """

    structure: structures.Structure
    computed: ModalSet
    retained: tuple[int, ...]
    share: np.ndarray              # (n_computed,) the retention measure of every computed mode
    K_V: np.ndarray | None = None            # (2, n_retained), reflector only
    K_V_computed: np.ndarray | None = None   # (2, n_computed)
    K_V_area: np.ndarray | None = None       # (2, n_computed): area-weighted fit (comparison)

    @property
    def modes(self) -> ModalSet:
        return self.computed.select(list(self.retained))

    @property
    def omega(self) -> np.ndarray:
        return self.modes.frequencies

    @property
    def P(self) -> np.ndarray:
        return self.modes.P

    @property
    def H(self) -> np.ndarray:
        return self.modes.H

    @property
    def mass(self) -> float:
        return float(self.computed.mass)

    @property
    def origin(self) -> np.ndarray:
        return self.computed.origin


def paddle_length() -> float:
    return (PADDLE_SPAN - BUS_SIZE[1]) / 2.0


def build_paddle() -> FEAppendage:
    """One wing as ``structures.paddle`` (paddle frame: x along the span from the drive, y
    in-plane across the panels, z normal to the cells), its spine tuned to the three
    frequencies; modes retained by ``PADDLE_BAND_HZ`` and ``PADDLE_MIN_SHARE``."""
    panel_length = (paddle_length() - PADDLE_YOKE_LENGTH) / PADDLE_PANELS
    built = structures.paddle(
        frequencies_hz=(F_PADDLE_OUT_OF_PLANE, F_PADDLE_TORSION, F_PADDLE_IN_PLANE),
        panels=PADDLE_PANELS, panel_length=panel_length, width=PADDLE_WIDTH,
        areal_mass=PADDLE_PANEL_AREAL_MASS, yoke_length=PADDLE_YOKE_LENGTH,
        yoke_width=PADDLE_YOKE_WIDTH, root_width=PADDLE_ROOT_WIDTH,
        yoke_mass=PADDLE_YOKE_MASS, stations_per_panel=PADDLE_STATIONS_PER_PANEL)
    computed = frame.modal_set(built.model, PADDLE_MODES_COMPUTED, origin=built.origin,
                               damping=ZETA_PADDLE, name='paddle')
    share = paddle_shares(computed)
    in_band = computed.frequencies < TWO_PI * PADDLE_BAND_HZ
    retained = tuple(int(k) for k in np.flatnonzero(in_band & (share >= PADDLE_MIN_SHARE)))
    families = tuple(built.parameters['mode_index'])
    if not set(families) <= set(retained):
        raise AssertionError(f'paddle: the first out-of-plane, torsion and in-plane modes '
                             f'{families} are not all retained ({retained})')
    return FEAppendage(built, computed, retained, share)


def paddle_shares(modes: ModalSet) -> np.ndarray:
    """Per mode, the largest share of the rigid property in one direction: max over j of
    P_jk^2 / m and H_jk^2 / I_jj (about the appendage origin)."""
    mass_share = modes.P ** 2 / modes.mass
    inertia_share = modes.H ** 2 / np.diag(modes.inertia)[:, None]
    return np.vstack([mass_share, inertia_share]).max(axis=0)


def lo_bdf(diameter: float, focal_length: float, k: float = LO_TAPER_K) -> float:
    """Lo's beam deviation factor of a paraboloid (feed lateral offset)."""
    x = (diameter / (4.0 * focal_length)) ** 2
    return (1.0 + k * x) / (1.0 + x)


def beam_deviation_matrix(diameter: float = REFL_DIAMETER,
                          focal_length: float = REFL_FOCAL_LENGTH, offset: float = REFL_OFFSET,
                          edge_taper_db: float = FEED_EDGE_TAPER_DB,
                          samples: int = 241) -> np.ndarray:
    """G (2, 3) [rad/m]: the beam direction's x, y change per displacement delta_f (x, y, z)
    of the paraboloid's focus away from a fixed feed; parent axis +z, the aperture (a circle
    of ``diameter``) centred ``offset`` from it along +x.

    First-order geometric optics: the path feed -> surface point -> aperture plane changes by
    u . delta_f, u the unit vector from the focus to the surface point, and the beam peak turns
    to the amplitude-weighted least-squares slope of the path change over the aperture (the
    far-field peak under a small phase error; amplitude parabolic on a pedestal, the rim at
    ``edge_taper_db``). Axisymmetric (offset 0): G = BDF/F on the lateral axes, BDF = 0.945 at
    D/F = 1.25 against Lo's formula 0.943 (k = 0.36), no axial term. Offset: the offset plane's
    lateral term is smaller (the dish sees the focus 39 deg off its axis here) and an axial
    displacement of the focus steers the beam in the offset plane (it crosses the central ray).
    """
    F, R = focal_length, diameter / 2.0
    grid = np.linspace(-R, R, samples)
    X, Y = np.meshgrid(grid, grid)
    inside = X ** 2 + Y ** 2 <= R * R
    pedestal = 10.0 ** (edge_taper_db / 20.0)
    weight = pedestal + (1.0 - pedestal) * (1.0 - (X[inside] ** 2 + Y[inside] ** 2) / R ** 2)
    X, Y = X[inside] + offset, Y[inside]
    u = np.column_stack([X, Y, (X ** 2 + Y ** 2) / (4.0 * F) - F])
    u /= np.linalg.norm(u, axis=1)[:, None]
    basis = np.column_stack([np.ones_like(X), X, Y]) * np.sqrt(weight)[:, None]
    slopes = np.linalg.lstsq(basis, u * np.sqrt(weight)[:, None], rcond=None)[0]   # (3, 3)
    G = slopes[1:3]
    G[np.abs(G) < 1e-12 * np.abs(G).max()] = 0.0      # round-off where symmetry gives zero
    return G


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


def reflector_hinges() -> np.ndarray:
    east = BUS_SIZE[0] / 2.0
    return np.array([[east, s * REFL_HINGE_HALF_SPACING, REFL_HINGE_Z] for s in (-1, 1)])


def build_reflector(focus: np.ndarray) -> FEAppendage:
    """The main reflector as ``structures.reflector`` in the body frame (parent vertex at the
    prime focus less F along z, both hinges clamped), P and H about the hinge-line midpoint
    O_A; K_V per FE mode; modes retained by ``REFL_MIN_BEAM_SHARE``."""
    built = structures.reflector(
        diameter=REFL_DIAMETER, focal_length=REFL_FOCAL_LENGTH, offset=REFL_OFFSET,
        vertex=tuple(focus - np.array([0.0, 0.0, REFL_FOCAL_LENGTH])),
        hinges=tuple(map(tuple, reflector_hinges())), shell_areal_mass=REFL_SHELL_AREAL_MASS,
        arm_mass=REFL_ARM_MASS)
    computed = frame.modal_set(built.model, REFL_MODES_COMPUTED, origin=built.origin,
                               damping=ZETA_REFL, name='main_reflector')
    K_V = reflector_beam_sensitivity(built, computed, focus)
    K_V_area = reflector_beam_sensitivity(built, computed, focus, weighting='area')
    share = beam_shares(computed, K_V)
    retained = tuple(int(k) for k in np.flatnonzero(share >= REFL_MIN_BEAM_SHARE))
    return FEAppendage(built, computed, retained, share, K_V=K_V[:, list(retained)],
                       K_V_computed=K_V, K_V_area=K_V_area)


def beam_shares(modes: ModalSet, K_V: np.ndarray) -> np.ndarray:
    """Per mode, the quasi-static beam response to a body angular acceleration (a mode that
    follows the body: xi_k = -Omega_AR,k^T omega' / w_k^2), max_ij |K_V,ik Omega_AR,jk| / w_k^2,
    relative to the largest. Omega_AR about the body origin (C = E; independent of O_A)."""
    omega_ar = modes.H + modal.skew(modes.origin) @ modes.P            # Eq. 16
    size = np.abs(K_V).max(axis=0) * np.abs(omega_ar).max(axis=0) / modes.frequencies ** 2
    return size / size.max()


def dish_nodes(built: structures.Structure) -> np.ndarray:
    """The dish's nodes (hub, ribs, rim), without the arms and hinges."""
    g = built.groups
    return np.array(sorted(set(g['hub']) | set(g['ribs']) | set(g['rim'])))


def dish_mass_matrix(built: structures.Structure) -> np.ndarray:
    """The consistent mass matrix (6N, 6N) of the dish alone: its rib and rim elements and the
    shell masses lumped on its nodes (the arms' elements and the hinge masses left out). The
    other nodes are passed as clamped only so that the frame validates; their rows are zero."""
    model = built.model
    on_dish = set(int(n) for n in dish_nodes(built))
    elements = tuple(e for e in model.elements if e.i in on_dish and e.j in on_dish)
    masses = tuple(p for p in model.point_masses if p.node in on_dish)
    others = tuple(i for i in range(model.node_count) if i not in on_dish)
    dish = frame.FrameModel(model.nodes, elements, masses, others, 'dish')
    return frame.assemble(dish)[1]


def reflector_beam_sensitivity(built: structures.Structure, modes: ModalSet,
                               focus: np.ndarray, weighting: str = 'mass') -> np.ndarray:
    """K_V (2, n): beam angles about body x, y per modal coordinate, from the FE mode shapes.

    Each mode's dish motion (hub, ribs, rim; not the arms) is fitted by a rigid motion
    t + theta x (r - c) about the dish's centre of mass c:

    - ``weighting='mass'`` (used): weighted by the dish's own FE mass, i.e. the rigid motion
      with the same linear and angular momentum as the mode's dish motion,
      s = (R^T M_d R)^-1 R^T M_d phi, M_d the consistent mass matrix of the dish elements and
      the shell masses (``dish_mass_matrix``), R its rigid-body modes about c (translations and
      rotations of every dish node);
    - ``weighting='area'`` (comparison): least squares on the translations of the nodes that
      carry shell mass, weighted by that mass, which is the curved surface area each node
      stands for (the aperture the RF sees).

    With the feed image (through the body-mounted subreflector) fixed, the boresight b = +z
    moves by
        delta_b = theta x z + G delta_f,   delta_f = t + theta x (F1 - c),
    the first term the dish axis turning, the second the dish focus moving away from the fixed
    feed image, G the offset paraboloid's beam deviation matrix (``beam_deviation_matrix``; on
    an axisymmetric dish G = BDF/F laterally). Turned about the prime focus, the beam turns with
    the dish; turned about the aperture centre's surface point, by ~2 theta in the offset plane
    (the law of reflection; tests/test_ets6_plant.py). Beam angles are rotations: beam =
    z x delta_b -> (beam_x, beam_y) = (-db_y, db_x).
    """
    nodes = dish_nodes(built)
    xyz = built.model.nodes[nodes]
    if weighting == 'mass':
        dofs = (6 * nodes[:, None] + np.arange(6)).ravel()
        M_d = dish_mass_matrix(built)[np.ix_(dofs, dofs)]
        rigid = modal.rigid_mass_properties(M_d, xyz, np.zeros(3))
        c = rigid.first_moment / rigid.mass
        R = modal.rigid_body_modes(xyz, c)
        fit = np.linalg.solve(R.T @ M_d @ R, R.T @ M_d @ modes.shapes[dofs])      # (6, n)
    elif weighting == 'area':
        shell = np.zeros(built.model.node_count)
        for p in built.model.point_masses:
            shell[p.node] += p.mass
        carrying = nodes[shell[nodes] > 0.0]
        w = shell[carrying]
        r = built.model.nodes[carrying]
        c = (w[:, None] * r).sum(axis=0) / w.sum()
        A = np.zeros((3 * len(carrying), 6))
        for j, rj in enumerate(r - c):
            A[3 * j:3 * j + 3, 0:3] = np.eye(3)
            A[3 * j:3 * j + 3, 3:6] = -skew(rj)
        rows = (6 * carrying[:, None] + np.arange(3)).ravel()
        weights = np.repeat(np.sqrt(w), 3)
        fit = np.linalg.lstsq(A * weights[:, None], modes.shapes[rows] * weights[:, None],
                              rcond=None)[0]
    else:
        raise ValueError(f'weighting {weighting!r}, expected mass or area')
    t, theta = fit[0:3], fit[3:6]
    delta_f = t + np.cross(theta.T, focus - c).T
    p = built.parameters
    G = beam_deviation_matrix(p['diameter'], p['focal_length'], p['offset'])
    db = np.cross(theta.T, [0.0, 0.0, 1.0]).T[0:2] + G @ delta_f
    return np.vstack([-db[1], db[0]])


def aperture_centre_turns(refl: FEAppendage, focus: np.ndarray) -> dict[str, float]:
    """The whole dish turned rigidly about the aperture centre's surface point: the beam turn
    per dish turn about x and y through ``reflector_beam_sensitivity`` ('x', 'y'), the law of
    reflection's turn of the central ray ('law_x', 'law_y') and the angle between that ray's
    incident part (prime focus to aperture centre) and the parent axis ('offset_deg')."""
    p = refl.structure.parameters
    F, x0 = p['focal_length'], p['offset']
    centre = np.asarray(p['vertex']) + [x0, 0.0, x0 ** 2 / (4.0 * F)]
    nodes = refl.structure.model.nodes
    shapes = np.zeros((6 * len(nodes), 2))
    for k in range(2):
        axis = np.eye(3)[k]
        for i, node in enumerate(nodes):
            shapes[6 * i:6 * i + 3, k] = np.cross(axis, node - centre)
            shapes[6 * i + 3:6 * i + 6, k] = axis
    K = reflector_beam_sensitivity(refl.structure, dataclasses.replace(refl.computed,
                                                                       shapes=shapes), focus)
    incident = (centre - focus) / np.linalg.norm(centre - focus)
    normal = np.array([-x0 / (2.0 * F), 0.0, 1.0])
    normal /= np.linalg.norm(normal)
    law = []
    for axis in np.eye(3)[:2]:
        turned = np.cross(axis, normal)
        reflected = -2.0 * ((incident @ turned) * normal + (incident @ normal) * turned)
        law.append(np.cross([0.0, 0.0, 1.0], reflected)[0:2])
    return {'x': float(K[0, 0]), 'y': float(K[1, 1]), 'law_x': float(law[0][0]),
            'law_y': float(law[1][1]),
            'offset_deg': math.degrees(math.acos(-incident[2]))}


def drive_ratio_offset(sub: 'Subreflector', geom: dict) -> tuple[float, float]:
    """K_B of apm_az and apm_el (axes body y and x) with the drive's image motion 2 t b (a x u)
    along the real ray direction u (sub to prime focus, not -z) and the offset reflector's
    beam deviation matrix: beam_y per apm_az, beam_x per apm_el [1]."""
    G = beam_deviation_matrix()
    u = geom['u_dish']
    az = float(G[0] @ (-2.0 * sub.b * np.cross([0.0, 1.0, 0.0], u)))
    el = float(-G[1] @ (-2.0 * sub.b * np.cross([1.0, 0.0, 0.0], u)))
    return az, el


def fe_boom_check() -> dict:
    """Phi_AS and Phi'_AS of the FE boom ``structures.boom`` (defaults: CFRP tube 2 m, r 40 mm,
    t 1.5 mm, clamped, the subreflector and APM at the tip) for the first bending pair, to
    compare with Table 3 (0.060 m, -0.157 rad per unit modal coordinate)."""
    built = structures.boom()
    modes = frame.modal_set(built.model, 2, origin=built.origin, name='boom')
    tip = built.groups['tip'][0]
    translation = modes.shapes[6 * tip:6 * tip + 3]
    rotation = modes.shapes[6 * tip + 3:6 * tip + 6]
    return {'frequencies_hz': modes.frequencies / TWO_PI,
            'Phi': np.linalg.norm(translation, axis=0),
            'Phi_slope': np.linalg.norm(rotation, axis=0),
            'parameters': built.parameters}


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
                   dt: float = 0.002) -> np.ndarray:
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
    """Generalised mass matrix over [omega, v, xi..., eta, theta_AS] (docs/MODEL.md)."""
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
    """Round round-off to zero for readability: entries below 1e-8 of the largest (the FE
    eigen-solutions carry ~1e-9 of it where a mode has no component by symmetry)."""
    a = np.array(a, dtype=float)
    scale = max(np.max(np.abs(a)), 1e-300)
    a[np.abs(a) < 1e-8 * scale] = 0.0
    return a


# =============================================================================================
# Main
# =============================================================================================


def rigid_in_body(modes: ModalSet, origin_B: np.ndarray,
                  dcm_BA: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """An appendage's rigid mass properties from its FE mass matrix (``modes.mass``,
    ``center_of_mass``, ``inertia`` about ``modes.origin``, appendage frame) placed with its
    origin at ``origin_B`` and turned by ``dcm_BA``: mass [kg], centre of mass [m] and inertia
    about the body origin [kg m^2], body frame (parallel-axis theorem)."""
    m = float(modes.mass)
    d = modes.center_of_mass - modes.origin
    inertia_cm = modes.inertia - m * (d @ d * np.eye(3) - np.outer(d, d))
    com = origin_B + dcm_BA @ d
    inertia = dcm_BA @ inertia_cm @ dcm_BA.T + m * (com @ com * np.eye(3) - np.outer(com, com))
    return m, com, inertia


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
        parts.append((name, *rigid_in_body(paddle.computed, origin, dcm)))
    parts.append(('main_reflector', *rigid_in_body(refl.computed, refl.origin, np.eye(3))))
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
                parts=parts, J=J, com=com, m_bus=m_bus, bus_inertia=bus_inertia,
                focus=focus, fe_boom=fe_boom_check())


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
                          ('main_reflector', refl.P, refl.mass),
                          ('tower_and_boom', boom.P, float(boom.body.mass.sum()))):
        effective[name] = (P ** 2).sum(axis=0)
        bound[name] = (float(np.linalg.eigvalsh(P @ P.T)[-1]), mass)
    return dict(M=M, eig=eig, couplings=couplings, effective=effective, bound=bound,
                pulse=pulse, K_E=K_E)


def section_masses(model) -> dict[str, float]:
    """Mass [kg] of the frame's beam elements by section name (rho A L)."""
    out: dict[str, float] = {}
    for el in model.elements:
        length = float(np.linalg.norm(model.nodes[el.j] - model.nodes[el.i]))
        out[el.section.name] = out.get(el.section.name, 0.0) \
            + el.material.rho * el.section.area * length
    return out


def tube(model, name: str) -> str:
    """'r 40 mm, t 0.8 mm' of the pipe section ``name`` in ``model``."""
    for el in model.elements:
        if el.section.name == name and el.section.shape == 'pipe':
            r, t = el.section.dims
            return f'r {r * 1e3:g} mm, t {t * 1e3:g} mm'
    raise KeyError(name)


PADDLE_FAMILIES = ('out-of-plane bending', 'torsion', 'in-plane bending')


def paddle_mode_labels(paddle: FEAppendage) -> list[str]:
    """'first out-of-plane bending', ... for the retained modes: the family of a mode is that
    of its largest share (P_z or H_y: out-of-plane; H_x: torsion; P_y or H_z: in-plane)."""
    m = paddle.computed
    mass_share = m.P ** 2 / m.mass
    inertia_share = m.H ** 2 / np.diag(m.inertia)[:, None]
    out_of_plane = np.maximum(mass_share[2], inertia_share[1])
    in_plane = np.maximum(mass_share[1], inertia_share[2])
    family = np.argmax(np.vstack([out_of_plane, inertia_share[0], in_plane]), axis=0)
    ordinal = ('first', 'second', 'third', 'fourth', 'fifth')
    labels, seen = [], [0, 0, 0]
    for k in range(m.mode_count):
        f = int(family[k])
        if k in paddle.retained:
            labels.append(f'{ordinal[min(seen[f], 4)]} {PADDLE_FAMILIES[f]}')
        seen[f] += 1
    return labels


def arm_energy_share(refl: FEAppendage) -> np.ndarray:
    """Per retained mode, the share of its strain energy in the two deployment arms."""
    model = refl.structure.model
    arm = tuple(e for e in model.elements if e.section.name == 'arm_tube')
    on_arm = {n for e in arm for n in (e.i, e.j)}
    arms = frame.FrameModel(model.nodes, arm, (),
                            tuple(i for i in range(model.node_count) if i not in on_arm), 'arms')
    K_arms = frame.assemble(arms)[0]
    K = frame.assemble(model)[0]
    phi = refl.modes.shapes
    return np.einsum('ik,ij,jk->k', phi, K_arms, phi) / np.einsum('ik,ij,jk->k', phi, K, phi)


def dish_motion(refl: FEAppendage, k: int) -> str:
    """A few words on the retained mode k's dish motion: its best-fit rotation axis and
    translation (the fit of ``reflector_beam_sensitivity``)."""
    m = refl.modes
    P = m.P[:, k]
    direction = 'xyz'[int(np.argmax(np.abs(P)))]
    omega_ar = m.H[:, k] + modal.skew(m.origin) @ P
    about = 'xyz'[int(np.argmax(np.abs(omega_ar)))]
    return (f'{m.frequencies[k] / TWO_PI:.3g} Hz (effective mass {P @ P:.1f} kg, mostly along '
            f'{direction}; largest coupling Omega_AR about body {about})')


def write_yaml(d: dict, c: dict, path: Path) -> int:
    paddle, refl, boom, sub, geom = d['paddle'], d['refl'], d['boom'], d['sub'], d['geom']
    pulse_refl = {a: math.degrees(float(v['reflector'].max())) for a, v in c['pulse'].items()}
    every_refl = {a: math.degrees(float(v['reflector'].max()))
                  for a, v in c['pulse_every_paddle_mode'].items()}
    raising = c['raising_paddle_mode']
    parts = {p[0]: p for p in d['parts']}
    hz = lambda w: ', '.join(f'{x / TWO_PI:.3g}' for x in w)
    w = Writer()
    for line in textwrap.wrap(
            'Representative ETS-VI plant, generated by tools/derive_ets6_plant.py: do not edit by '
            'hand; change the assumptions at the top of that script and run it again. The paper '
            'gives no flight values (docs/MODEL.md section 4): every number below is derived from '
            'public figures (2 t in orbit, bus about 3 x 2 x 2.8 m, 30 m paddle span, 3.5 m '
            'reflector on two points, zero-momentum 3-axis control), the paper\'s Table 3 and '
            'stated reasoning; the solar paddles\' and the main reflector\'s modes, modal '
            'momenta and mass properties come from the apcs_structures frame FE models '
            '(structures.paddle, structures.reflector; docs/FE.md). Body frame: origin at the '
            'bus geometric centre; x east (roll), y south (pitch), z toward the earth (yaw, '
            'antenna boresight). Modal coordinates are mass-normalised.', width=92,
            break_on_hyphens=False):
        w.raw('# ' + line)
    w.raw('apcs_plant: 1')
    w.raw('name: ets6')
    labels = paddle_mode_labels(paddle)
    w.text(0, 'description',
           'Representative ETS-VI (Engineering Test Satellite VI): three-axis stabilised body '
           'with zero-momentum reaction wheels; a 3.5 m offset main reflector deployed on the '
           f'east face and connected at two hinges ({refl.modes.mode_count} interface-fixed '
           'modes of the apcs_structures FE reflector: the dish swinging and twisting on its '
           'two deployment arms, then dish bending); north and south solar paddles of 30 m '
           f'span ({paddle.modes.mode_count} FE modes: {", ".join(labels)}); the antenna tower '
           'and subreflector boom with the paper\'s Table 3 critical mode in each lateral '
           'direction, carrying a 0.7 m subreflector on a two-axis APM (apm_az, apm_el). '
           'Derived by tools/derive_ets6_plant.py; representative, not flight data.')

    # ---- body ---------------------------------------------------------------------------
    w.key(0, 'body')
    w.key(2, 'dofs', '[rx, ry, rz, tx, ty, tz]')
    w.q(2, 'mass', M_TOTAL, 'kg',
        'public figure: ETS-VI about 2 t in geostationary orbit. Budget used here: bus '
        f'{d["m_bus"]:.1f} kg (uniform box), two paddles {parts["paddle_north"][1]:.2f} kg '
        f'each and the main reflector {parts["main_reflector"][1]:.2f} kg (apcs_structures '
        'FE models, masses from their FE mass matrices), antenna tower + boom '
        f'{parts["tower_and_boom"][1]:.1f} kg, subreflector with APM rotor {sub.mass:.2f} kg.')
    w.q(2, 'center_of_mass', mat(d['com']), 'm',
        'whole spacecraft, from the bus geometric centre: sum of m_k c_k / m over the bus '
        '(centred on the origin), the FE paddle and reflector models (centres of mass from '
        'their FE mass matrices) and the lumped tower + boom and subreflector models '
        '(reflector on the east side, tower on the earth face).')
    w.q(2, 'inertia', mat(d['J']), 'kg m^2',
        f'whole spacecraft about the bus geometric centre, appendages undeformed, subreflector at '
        f'zero drive angle. Bus: uniform box {BUS_SIZE[0]} x {BUS_SIZE[1]} x {BUS_SIZE[2]} m of '
        f'{d["m_bus"]:.1f} kg, m (b^2 + c^2)/12 = diag({d["bus_inertia"][0, 0]:.0f}, '
        f'{d["bus_inertia"][1, 1]:.0f}, {d["bus_inertia"][2, 2]:.0f}). Plus, by the parallel-axis '
        'theorem, each appendage\'s rigid inertia: each paddle from the apcs_structures FE '
        'model\'s consistent mass matrix (R^T M R about the root, turned into the body frame '
        f'and moved to the origin: diag {np.diag(parts["paddle_north"][3]).round(0).tolist()}), '
        'the main reflector from its FE mass matrix (diag '
        f'{np.diag(parts["main_reflector"][3]).round(0).tolist()}), the tower + boom lumped '
        f'model (diag {np.diag(parts["tower_and_boom"][3]).round(1).tolist()}) and the '
        f'subreflector (diag {np.diag(parts["subreflector"][3]).round(1).tolist()}). The paddles '
        'dominate roll and yaw; the reflector on the east side gives the x-z product of inertia.')
    w.key(2, 'wheels')
    w.q(4, 'momentum', WHEEL_MOMENTUM, 'N m s',
        'public figure: zero-momentum three-axis attitude control (reaction wheels near zero '
        'bias); initial stored wheel momentum zero.')

    # ---- appendages ---------------------------------------------------------------------
    w.key(0, 'appendages')
    pm = paddle.modes
    pp = paddle.structure.parameters
    eff = (pm.P ** 2).sum(axis=0)
    panel_mass = pp['panel_mass']
    model = paddle.structure.model
    dropped = [k for k in range(paddle.computed.mode_count) if k not in paddle.retained]
    worst = max(dropped, key=lambda k: paddle.share[k])
    below = [k for k in dropped if paddle.computed.frequencies[k] < TWO_PI * PADDLE_BAND_HZ]
    src_fe = (f'apcs_structures FE model of one wing (structures.paddle, docs/FE.md): '
              f'{model.node_count} nodes, {len(model.elements)} Euler-Bernoulli beam elements '
              f'with consistent mass (CFRP E {structures.CFRP.E / 1e9:g} GPa, G '
              f'{structures.CFRP.G / 1e9:g} GPa, {structures.CFRP.rho:g} kg/m^3); '
              f'{PADDLE_YOKE_LENGTH} m yoke of CFRP tubes ({tube(model, "yoke_tube")}: two '
              f'legs from root fittings {PADDLE_ROOT_WIDTH} m apart to the hinges '
              f'{PADDLE_YOKE_WIDTH} m apart, X bracing, crossbar; the rest of its '
              f'{PADDLE_YOKE_MASS} kg at the hinges); {PADDLE_PANELS} panels of '
              f'{pp["panel_length"]:g} x {PADDLE_WIDTH} m at {PADDLE_PANEL_AREAL_MASS} kg/m^2 '
              'as an equivalent spine (panels and hinge lines smeared) with a cross-member '
              f'({tube(model, "paddle_cross_member")}) at each of {PADDLE_STATIONS_PER_PANEL} '
              'stations per panel carrying the panel mass to the edges (the plate\'s inertia '
              'about the span); both root fittings clamped at the drive flange (the interface). '
              f'Spine stiffnesses tuned to the three frequencies: EI_out = {pp["EI_out"]:.4g}, '
              f'GJ = {pp["GJ"]:.4g}, EI_in = {pp["EI_in"]:.4g} N m^2. Modes mass-normalised '
              '(Phi^T M Phi = I); sign: the largest entry of each shape positive.')
    for name, origin, dcm in d['paddles']:
        side = 'north (-y)' if name == 'paddle_north' else 'south (+y)'
        w.raw(f'  - name: {name}')
        w.key(4, 'kind', 'paddle')
        w.q(4, 'origin', origin, 'm',
            f'paddle root at the drive (SADM) on the centre of the {side} face of the '
            f'{BUS_SIZE[1]} m deep bus; (30 m span - {BUS_SIZE[1]} m)/2 = {paddle_length()} m '
            'wing.')
        w.q(4, 'dcm_BA', dcm, '1',
            'paddle frame to body frame, columns = paddle axes in the body frame: x_a along the '
            'span outward, y_a across the panels (in-plane), z_a normal to the cells. Drawn at '
            'local noon with the cells facing the sun (anti-earth, -z); the drive turns the wing '
            'about its span once per day, which turns the x and z components of C P and C H into '
            'each other.')
        w.q(4, 'mass', paddle.mass, 'kg',
            f'from the FE mass matrix of the wing (apcs_structures structures.paddle): '
            f'{PADDLE_PANELS} rigid panels of {pp["panel_length"]:g} x {PADDLE_WIDTH} m at '
            f'{PADDLE_PANEL_AREAL_MASS} kg/m^2 (CFRP honeycomb, Si cells, harness, hinges) = '
            f'{panel_mass:.2f} kg, plus a {PADDLE_YOKE_LENGTH} m yoke of {PADDLE_YOKE_MASS} kg. '
            f'{2 * PADDLE_PANELS * pp["panel_length"] * PADDLE_WIDTH:.1f} m^2 of array in all, '
            'about 5 kW at the beginning of life.')
        w.q(4, 'frequencies', pm.frequencies, 'rad/s',
            f'{hz(pm.frequencies)} Hz: {", ".join(labels)} of the cantilevered wing, the '
            'retained interface-fixed modes of the FE model (below). The spine is tuned so '
            f'that the first out-of-plane, torsion and in-plane modes are at '
            f'{F_PADDLE_OUT_OF_PLANE}, {F_PADDLE_TORSION}, {F_PADDLE_IN_PLANE} Hz, typical of '
            'large rigid-panel wings of the era (out-of-plane 0.1-0.2 Hz, torsion 0.3-0.5 Hz, '
            'in-plane 0.5-1 Hz): out-of-plane at the low end for a 14 m four-panel wing whose '
            'flexibility is in its hinges and yoke; the others follow from the FE model. '
            f'Retained of the {paddle.computed.mode_count} lowest computed (to '
            f'{paddle.computed.frequencies[-1] / TWO_PI:.2f} Hz): every mode below '
            f'{PADDLE_BAND_HZ:g} Hz (the paddles reach the beam only through the body, and the '
            'ACS and ADCS loops act below 1 Hz: crossovers 0.012 and 0.3 Hz, the boom resonance '
            f'at 1-1.2 Hz) that carries >= {100 * PADDLE_MIN_SHARE:g} % of the wing\'s mass '
            '(P_j^2/m) or of its inertia about the root (H_j^2/I_jj) in some direction j; '
            'shares '
            + ', '.join(f'{100 * paddle.share[k]:.0f} %' for k in paddle.retained)
            + (f'; dropped below {PADDLE_BAND_HZ:g} Hz: '
               + ', '.join(f'{paddle.computed.frequencies[k] / TWO_PI:.3g} Hz '
                           f'({100 * paddle.share[k]:.1f} %)' for k in below) if below else '')
            + f'. The largest dropped mode, at {paddle.computed.frequencies[worst] / TWO_PI:.3g}'
            f' Hz, carries {100 * paddle.share[worst]:.0f} %; the mass of the dropped modes stays '
            'in the rigid body (body.inertia).')
        w.q(4, 'damping', [ZETA_PADDLE] * pm.mode_count, '1',
            'structural damping of a hinged CFRP wing, 0.5 % (low, as measured on deployed '
            'arrays; no added damping).')
        w.q(4, 'P', mat(pm.P), 'kg^0.5',
            src_fe + ' P = translation rows of R^T M Phi (R the rigid-body modes about the '
            'root, M the consistent mass matrix) = sum m_i phi_i, paddle frame. Effective '
            f'masses P^2 = {nums(eff)} kg; per direction (x_a, y_a, z_a) the sum over the '
            f'retained modes, diag(sum P P^T) = {nums(np.diag(pm.P @ pm.P.T))} kg, stays below '
            f'the wing\'s {paddle.mass:.1f} kg (the higher modes and the clamped root take the '
            'rest).')
        w.q(4, 'H', mat(pm.H), 'kg^0.5 m',
            src_fe + ' H = rotation rows of R^T M Phi about the root (sum r_i x m_i phi_i + '
            'I_i sigma_i), paddle frame. Effective inertias H^2 about the root: '
            f'{nums((pm.H ** 2).sum(axis=0), ".0f")} kg m^2 (the wing\'s inertia about the root '
            f'diag {nums(np.diag(paddle.computed.inertia), ".0f")} kg m^2).')

    # main reflector
    r = refl
    rm = r.modes
    rp = r.structure.parameters
    rmodel = r.structure.model
    eff_r = (rm.P ** 2).sum(axis=0)
    masses = section_masses(rmodel)
    hinge_masses = sum(p.mass for p in rmodel.point_masses
                       if p.node in r.structure.groups['hinges'])
    dish_mass = r.mass - 2 * REFL_ARM_MASS
    dropped_r = [k for k in range(r.computed.mode_count) if k not in r.retained]
    next_r = max(dropped_r, key=lambda k: r.share[k])
    heavy = max(dropped_r, key=lambda k: float(r.computed.P[:, k] @ r.computed.P[:, k]))
    heavy_mass = float(r.computed.P[:, heavy] @ r.computed.P[:, heavy])
    omega_ar_all = r.computed.H + modal.skew(r.origin) @ r.computed.P
    heavy_j = float(np.max(omega_ar_all[:, dropped_r] ** 2 / np.diag(d['J'])[:, None]))
    arm_share = arm_energy_share(r)
    kv_area = r.K_V_area[:, list(r.retained)]
    Gn = beam_deviation_matrix() * REFL_FOCAL_LENGTH
    turns = aperture_centre_turns(r, d['focus'])
    kv_diff = float(np.max(np.abs(kv_area - r.K_V)) / np.abs(r.K_V).max())
    w.raw('  - name: main_reflector')
    w.key(4, 'kind', 'reflector')
    w.q(4, 'origin', mat(r.origin), 'm',
        f'midpoint of the two deployment hinges, which are on the east face (x = '
        f'{BUS_SIZE[0] / 2}) at y = +-{REFL_HINGE_HALF_SPACING}, z = {REFL_HINGE_Z} m (paper '
        'Fig. 3: two-point connection). Appendage frame parallel to the body frame (dcm_BA '
        'omitted = identity).')
    w.q(4, 'mass', r.mass, 'kg',
        'from the FE mass matrix of the reflector (apcs_structures structures.reflector): '
        f'offset CFRP dish of {REFL_DIAMETER} m projected diameter, {dish_mass:.2f} kg (shell '
        f'{rp["shell_area"]:.2f} m^2 of curved surface at {REFL_SHELL_AREAL_MASS} kg/m^2 = '
        f'{rp["shell_mass"]:.2f} kg, {rp["ribs"]} radial rib tubes {masses["rib_tube"]:.2f} kg, '
        f'rim tube {masses["rim_tube"]:.2f} kg), two deployment arms with hinge halves and '
        f'latches {REFL_ARM_MASS} kg each (both tubes {masses["arm_tube"]:.2f} kg, the rest, '
        f'{hinge_masses:.2f} kg, at the two hinge nodes).')
    src_r = (f'apcs_structures FE model (structures.reflector, docs/FE.md), two-point '
             f'connected, interface-fixed: {rmodel.node_count} nodes, {len(rmodel.elements)} '
             'Euler-Bernoulli beam elements with consistent mass (CFRP E '
             f'{structures.CFRP.E / 1e9:g} GPa, G {structures.CFRP.G / 1e9:g} GPa, '
             f'{structures.CFRP.rho:g} kg/m^3): offset paraboloid (F = {REFL_FOCAL_LENGTH} m, '
             f'aperture centre {REFL_OFFSET} m off the parent axis, vertex '
             f'{np.round(rp["vertex"], 4).tolist()} m, i.e. F1 at the prime focus) with a hub '
             f'at the aperture centre, {rp["ribs"]} radial rib tubes ({tube(rmodel, "rib_tube")};'
             f' {rp["rib_elements"]} elements each), a rim tube ({tube(rmodel, "rim_tube")}), '
             'the shell mass lumped on the dish nodes (nearest node, by curved area), two arm '
             f'tubes ({tube(rmodel, "arm_tube")}) from the hinges to station '
             f'{rp["arm_station"]} of the ribs nearest them; both hinge nodes clamped. '
             'Validated against CalculiX 2.20 (tests/test_calculix.py: frequencies within '
             '0.62 %, P 0.83 %, H 0.69 %). Modes mass-normalised; sign: the largest entry of '
             'each shape positive.')
    w.q(4, 'frequencies', rm.frequencies, 'rad/s',
        f'{hz(rm.frequencies)} Hz: the retained interface-fixed modes of the FE reflector: '
        + '; '.join(dish_motion(r, k) for k in range(rm.mode_count)) + '. Share of the strain '
        'energy in the two deployment arms (the rest in the dish\'s ribs and rim): '
        + ', '.join(f'{100 * x:.0f} %' for x in arm_share) + ', i.e. '
        + ', '.join('the dish moving on its arms' if x > 0.5 else 'dish bending'
                    for x in arm_share) + '. Retained of the '
        f'{r.computed.mode_count} lowest computed (to {r.computed.frequencies[-1] / TWO_PI:.0f} '
        'Hz): the modes whose quasi-static beam response to a body angular acceleration, '
        'max_ij |K_V,ik Omega_AR,jk| / w_k^2, is at least '
        f'{100 * REFL_MIN_BEAM_SHARE:g} % of the largest mode\'s (shares '
        + ', '.join(f'{100 * r.share[k]:.2g} %'.replace('1e+02', '100') for k in r.retained)
        + f'; the next, at {r.computed.frequencies[next_r] / TWO_PI:.3g} Hz, '
        f'{100 * r.share[next_r]:.2g} %). The dropped mode of largest effective mass, '
        f'{heavy_mass:.1f} kg at {r.computed.frequencies[heavy] / TWO_PI:.3g} Hz, hardly moves '
        f'the beam (|K_V| {np.abs(r.K_V_computed[:, heavy]).max():.1e}); no dropped mode '
        f'couples to the body more than {100 * heavy_j:.1f} % of J about an axis (Omega_AR^2 / '
        'J_ii); their mass stays in the rigid body (body.inertia). The FE model\'s own '
        'frequencies, not tuned: all above the ADCS crossover (0.3 Hz) and the boom '
        'resonance (1-1.2 Hz) by far; the paper\'s Fig. 11 sweeps this rigidity. With these '
        'modes the paper\'s 1 N m, 0.4 s body torque moves the beam through the reflector '
        f'modes (K_V xi) by at most {pulse_refl["x"]:.1e}, {pulse_refl["y"]:.1e}, '
        f'{pulse_refl["z"]:.1e} deg for a torque about x, y, z (linear model, body free, no '
        'ADCS; computed by the script), far below the 0.001 deg budget. With all '
        f'{paddle.computed.mode_count} computed paddle modes instead of the '
        f'{paddle.modes.mode_count} retained: {every_refl["x"]:.1e}, {every_refl["y"]:.1e}, '
        f'{every_refl["z"]:.1e} deg (the wings\' modes above {PADDLE_BAND_HZ:g} Hz, left out '
        'for the controllers\' band, are near these reflector modes: the '
        f'{paddle.computed.frequencies[raising] / TWO_PI:.2f} Hz one, '
        f'{100 * paddle.share[raising]:.0f} % of the wing\'s mass or root inertia in a '
        'direction, raises the z figure by '
        f'{100 * (every_refl["z"] / pulse_refl["z"] - 1):.0f} %).')
    w.q(4, 'damping', [ZETA_REFL] * rm.mode_count, '1',
        'CFRP dish on latched hinges: 0.5 % (lightly damped; the paper does not give zeta_A).')
    w.q(4, 'P', mat(rm.P), 'kg^0.5',
        src_r + ' P = translation rows of R^T M Phi about the hinge midpoint O_A = sum m_i '
        f'phi_i, body axes. Effective masses {", ".join(f"{x:.1f}" for x in eff_r)} kg; '
        f'largest eigenvalue of sum P P^T {np.linalg.eigvalsh(rm.P @ rm.P.T)[-1]:.1f} kg < '
        f'{r.mass:.1f} kg.')
    w.q(4, 'H', mat(rm.H), 'kg^0.5 m',
        src_r + ' H = rotation rows of R^T M Phi about the hinge midpoint O_A (sum r_i x m_i '
        'phi_i + I_i sigma_i), body axes; Omega_AR = H + (O_A x) P does not depend on O_A '
        '(Eq. 17; tests/test_ets6_plant.py).')
    w.q(4, 'beam_sensitivity', mat(r.K_V), 'rad kg^-0.5 m^-1',
        'K_V, beam angles (rotations about body x, y; boresight +z) per modal coordinate, from '
        'the FE mode shapes of the dish (hub, ribs and rim; the arms excluded). Each mode\'s '
        'dish motion is fitted by a rigid motion (translation t, rotation theta about the '
        'dish\'s centre of mass), weighted by the dish\'s FE consistent mass matrix (ribs, rim '
        'and the shell lumped by area): the rigid motion with the mode\'s linear and angular '
        'momentum of the dish; weighting by the dish area instead (shell nodes only) changes '
        f'K_V by at most {100 * kv_diff:.2g} % of its largest entry. With the feed image fixed '
        'to the body, the boresight moves by theta x z + G delta_f, delta_f the displacement '
        'of the dish focus: the dish axis turning plus the focus leaving the feed image. G is '
        'the offset paraboloid\'s beam deviation matrix (first-order geometric optics: the '
        'path change u . delta_f over the aperture, u from the focus to the surface point, '
        'fitted by a tilt weighted by the illumination, parabolic on a pedestal with '
        f'{FEED_EDGE_TAPER_DB:g} dB at the rim): F G = [[{Gn[0, 0]:.3f}, 0, {Gn[0, 2]:.3f}], '
        f'[0, {Gn[1, 1]:.3f}, 0]] for x, y, z focus displacements, F = {REFL_FOCAL_LENGTH} m. '
        'The same computation for an axisymmetric dish gives Lo\'s BDF (k = '
        f'{LO_TAPER_K}: {lo_bdf(REFL_DIAMETER, REFL_FOCAL_LENGTH):.3f} for D = {REFL_DIAMETER} '
        f'm, {lo_bdf(2 * (REFL_OFFSET + REFL_DIAMETER / 2), REFL_FOCAL_LENGTH):.3f} for the '
        f'{2 * (REFL_OFFSET + REFL_DIAMETER / 2)} m parent) on both lateral axes; the offset '
        f'dish sees its focus {turns["offset_deg"]:.0f} deg off its axis, so its offset-plane '
        '(x) term is smaller and an axial displacement of the focus steers the beam in that '
        'plane. Checks (tests/test_ets6_plant.py): the dish turned about '
        'the prime focus turns the beam with it; turned by alpha about the aperture centre\'s '
        f'surface point, by {turns["y"]:.3f} alpha about y and {turns["x"]:.3f} alpha about x '
        f'(the law of reflection at the aperture centre: {turns["law_y"]:.3f} and '
        f'{turns["law_x"]:.3f} alpha); rigid motions against the path lengths of the moved '
        'paraboloid.')

    # ---- subreflector -------------------------------------------------------------------
    bm = boom
    tip_rel = bm.tip - bm.root
    kb_az, kb_el = drive_ratio_offset(sub, geom)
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
    fb = d['fe_boom']
    src_b = (f'Table 3 nominal, one mode per lateral direction: Phi\'_AS = {PHI_SLOPE}, Phi_AS = '
             f'{PHI_DISPLACEMENT}. Table 3 is the paper\'s own FE data for the boom, so it is '
             'kept, and this entry does not come from the apcs_structures FE model: its boom '
             f'(structures.boom: clamped CFRP tube of {fb["parameters"]["length"]:g} m, '
             f'r {1e3 * fb["parameters"]["r_outer"]:g} mm, '
             f't {1e3 * fb["parameters"]["thickness"]:g} mm, subreflector and APM '
             f'{fb["parameters"]["tip_mass"]:g} kg at the tip) has its first bending pair at '
             f'{nums(fb["frequencies_hz"], ".2f")} Hz with |Phi_AS| = '
             f'{nums(fb["Phi"], ".3f")} and |Phi\'_AS| = {nums(fb["Phi_slope"], ".3f")} per unit '
             'modal coordinate, not Table 3\'s: a bare tube, without the tower and the '
             'compliance of its base that Table 3\'s critical mode contains. A '
             'mass-normalised mode turning the drive centre by Phi\' and moving it laterally by '
             'Phi is a rotation by Phi\' about an axis |Phi/Phi\'| = '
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
        f'the east dish (Gregorian-type; F1 = {np.round(d["focus"], 3).tolist()} m).')
    w.q(4, 'tip_translation', mat(bm.tip_translation), 'kg^-0.5',
        'Phi_AS as a vector: Phi\' e x r_tip of the rocking modes. Along the displacement '
        f'directions (-x for apm_az, +y for apm_el) it is +{PHI_DISPLACEMENT} = Table 3 nominal; '
        f'the z entry of mode 0 (-Phi\' x {BOOM_REACH_X} m) is taken for a defocus, not seen by '
        'the beam (axial approximation: an axial shift of the focal image does steer the '
        'offset dish\'s beam in its offset plane, the z column of the main reflector\'s beam '
        'deviation matrix, F G_xz = '
        f'{beam_deviation_matrix()[0, 2] * REFL_FOCAL_LENGTH:.3f}; not in Eq. 24\'s K_E).')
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
        'approximation: the ray from the subreflector to the prime focus is '
        f'{math.degrees(math.acos(-geom["u_dish"][2])):.0f} deg off z in '
        'the offset geometry. With the image moving along 2 t b (a x u), u that ray, and the '
        'offset reflector\'s beam deviation matrix (main_reflector beam_sensitivity) K_B '
        f'would be {kb_az:.4f} for apm_az (the image moves across the ray) and {kb_el:.4f} for '
        f'apm_el (its axis, body x, is {math.degrees(math.acos(-geom["u_dish"][2])):.0f} deg '
        'off normal to the ray; an el axis normal to it '
        f'would give {kb_az:.3f} as well); the axial value is kept for both.')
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
    for name, model, mass in (('paddle (each)', paddle, paddle.mass),
                              ('main_reflector', refl, refl.mass),
                              ('tower+boom', boom, float(boom.body.mass.sum()))):
        rows.append((name, f'{mass:.1f}', hz(model.omega),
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
        f'paddle FE modes retained {list(paddle.retained)} of {paddle.computed.mode_count} '
        f'(band < {PADDLE_BAND_HZ:g} Hz, share >= {PADDLE_MIN_SHARE:g}); shares of all: '
        f'{nums(paddle.share, ".3f")}',
        f'reflector FE modes retained {list(refl.retained)} of {refl.computed.mode_count} '
        f'(beam share >= {REFL_MIN_BEAM_SHARE:g}); shares of all: {nums(refl.share, ".1e")}',
        f'reflector K_V (x; y) rows: {nums(refl.K_V[0], ".4f")}; {nums(refl.K_V[1], ".4f")} '
        'rad kg^-0.5 m^-1',
        'reflector beam deviation matrix F G (x; y rows, per focus displacement x, y, z): '
        + '; '.join(nums(row, '.3f') for row in beam_deviation_matrix() * REFL_FOCAL_LENGTH),
        f'reflector K_V area-weighted instead of mass-weighted: largest change '
        f'{np.abs(refl.K_V_area[:, list(refl.retained)] - refl.K_V).max():.2e}',
        f'FE boom (structures.boom, not used): {nums(d["fe_boom"]["frequencies_hz"], ".2f")} Hz, '
        f'|Phi_AS| {nums(d["fe_boom"]["Phi"], ".3f")}, |Phi\'_AS| '
        f'{nums(d["fe_boom"]["Phi_slope"], ".3f")} (Table 3: 0.060, -0.157; kept)',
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
    """Recompute P, H independently and load the file.

    Tower + boom: P, H of the lumped model with apcs_dynamics.modal. Paddles and reflector:
    the FE model turned into the body frame and placed (frame.transformed), its modes solved
    again with P, H about the body origin; they must equal Omega_AT = C P and
    Omega_AR = C H + (R x) C P of the retained modes (Eq. 16, 17), up to each mode's sign.
    """
    from apcs_dynamics.plant import load_plant

    boom = d['boom']
    mass = modal.lumped_mass_matrix(boom.body.mass, boom.body.inertia)
    modal.check_modal_data(mass, boom.modes, boom.body.nodes, where='tower+boom')
    P, H = modal.modal_momenta(mass, boom.modes, boom.body.nodes, boom.root)
    if not (np.allclose(P, boom.P, atol=1e-9) and np.allclose(H, boom.H, atol=1e-9)):
        raise AssertionError('tower+boom: P, H differ from apcs_dynamics.modal')
    worst = 0.0
    placements = [(name, d['paddle'], origin, dcm) for name, origin, dcm in d['paddles']]
    placements.append(('main_reflector', d['refl'], np.zeros(3), np.eye(3)))
    for name, app, offset, dcm in placements:
        turned = frame.transformed(app.structure.model, dcm, offset)
        again = frame.modal_set(turned, app.computed.mode_count, origin=np.zeros(3))
        again = again.select(list(app.retained))
        origin_B = offset + dcm @ app.origin
        at = dcm @ app.P
        ar = dcm @ app.H + modal.skew(origin_B) @ at
        for k in range(app.modes.mode_count):
            sign = 1.0 if again.P[:, k] @ at[:, k] + again.H[:, k] @ ar[:, k] >= 0 else -1.0
            scale = max(np.abs(at[:, k]).max(), np.abs(ar[:, k]).max())
            error = max(np.abs(sign * again.P[:, k] - at[:, k]).max(),
                        np.abs(sign * again.H[:, k] - ar[:, k]).max()) / scale
            worst = max(worst, error)
        # the wing's eigenproblem is ill-conditioned (stiff cross-members, soft spine):
        # round-off moves its lowest frequency by ~2e-7 when the model is turned
        if not np.allclose(again.frequencies, app.omega, rtol=1e-5):
            raise AssertionError(f'{name}: frequencies change when the model is turned')
    if worst > 1e-4:
        raise AssertionError(f'FE appendages: C P, C H + (R x) C P differ from the modes '
                             f'solved in the body frame by {worst:.2e} (relative)')
    plant = load_plant(path)
    return (f'cross-check: tower+boom P, H agree with apcs_dynamics.modal; the FE paddles and '
            f'reflector solved again in the body frame give C P and C H + (R x) C P within '
            f'{worst:.1e} (Eq. 16, 17); load_plant({path.name}) accepted plant {plant.name!r}')


def paddle_truncation(d: dict, c: dict) -> dict:
    """The paper's pulse with every computed paddle mode retained ('pulse_every_paddle_mode'),
    and the dropped paddle mode that alone raises the reflector's share under a z torque most
    ('raising_paddle_mode')."""
    paddle = d['paddle']
    every = dataclasses.replace(paddle, retained=tuple(range(paddle.computed.mode_count)))
    pulse = check(dict(d, paddle=every))['pulse']
    base = float(c['pulse']['z']['reflector'].max())
    dropped = [k for k in range(paddle.computed.mode_count) if k not in paddle.retained]
    rise = {}
    for k in dropped:
        one = dataclasses.replace(paddle, retained=tuple(sorted(paddle.retained + (k,))))
        rise[k] = float(check(dict(d, paddle=one))['pulse']['z']['reflector'].max()) - base
    return {'pulse_every_paddle_mode': pulse, 'raising_paddle_mode': max(rise, key=rise.get)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--out', type=Path, default=DEFAULT_OUT, help='plant file to write')
    args = parser.parse_args(argv)
    d = derive()
    c = check(d)
    c.update(paddle_truncation(d, c))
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
