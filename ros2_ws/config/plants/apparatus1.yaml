# Apparatus 1 of the paper (Fig. 6, Table 1, Eqs. 18-20): a rotating table floated by a
# magnetic bearing, carrying an aluminium beam connected to it at two points. One rotation
# axis (z), one beam mode. Reference: zeros +-j4.54 rad/s, poles 0, 0, +-j7.047 rad/s.
apcs_plant: 1
name: apparatus1
description: >-
  Rotating table with a two-point-connected aluminium beam (paper Fig. 6, Table 1).
  The table turns about z only; the beam is represented by its first interface-fixed mode.
body:
  dofs: [rz]
  mass:
    value: 10.0
    unit: kg
    source: >-
      not in the paper; irrelevant here because translation is held by the bearing
      (dofs [rz]). A plausible table + beam mass.
  center_of_mass:
    value: [0.0, 0.0, 0.0]
    unit: m
    source: table balanced on its rotation axis (Fig. 6); irrelevant with translation held
  inertia:
    value: [[0.293, 0.0, 0.0], [0.0, 0.293, 0.0], [0.0, 0.0, 0.293]]
    unit: kg m^2
    source: >-
      Table 1, I_e = 0.293 kg m^2 about the rotation axis (z), table and beam together.
      Only the zz entry acts (dofs [rz]); the x and y entries are set equal to keep the
      matrix physical.
appendages:
  - name: beam
    kind: generic
    origin:
      value: [0.0, 0.0, 0.0]
      unit: m
      source: appendage origin placed on the rotation axis, so Omega_AR = H (Eq. 16, R = 0)
    mass:
      value: 1.0
      unit: kg
      source: not in the paper; informative only (its inertia is inside I_e)
    frequencies:
      value: [4.54]
      unit: rad/s
      source: Table 1, omega_e = 4.54 rad/s (interface-fixed beam mode)
    damping:
      value: [0.0]
      unit: '1'
      source: >-
        not in the paper; Eq. 19 has no damping term and the published poles and zeros
        are undamped
    P:
      value: [[0.0], [0.0], [0.0]]
      unit: kg^0.5
      source: >-
        modal momentum does not act: translation of the table is held by the bearing, so
        only Omega_AR enters (Eq. 13 with v = 0)
    H:
      value: [[0.0], [0.0], [0.414]]
      unit: kg^0.5 m
      source: Table 1, Omega_e = 0.414 sqrt(kg) m about the rotation axis (z)
