# Apparatus 2 of the paper (Fig. 8, Table 2, Eqs. 22-24 without the theta_S terms): an
# aluminium beam fixed on a massive base, with a motor-driven mirror at its tip. One drive axis
# (z), one boom mode. References: Omega_AS = I_AS Phi'_AS = 1.56e-3, C = 1.846, boom mode with
# the mirror locked at w_ASB / sqrt(C) = 2.296 rad/s.
apcs_plant: 1
name: apparatus2
description: >-
  Aluminium beam on a massive base with a dc-motor-driven mirror at its tip (paper Fig. 8,
  Table 2). The beam bends in the x-y plane; the mirror turns about z.
body:
  dofs: []
  mass:
    value: 100.0
    unit: kg
    source: massive base; irrelevant because the base does not move (dofs [])
  center_of_mass:
    value: [0.0, 0.0, 0.0]
    unit: m
    source: irrelevant because the base does not move (dofs [])
  inertia:
    value: [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]]
    unit: kg m^2
    source: massive base; irrelevant because the base does not move (dofs [])
subreflector:
  name: boom
  axes:
    - name: mirror
      axis:
        value: [0.0, 0.0, 1.0]
        unit: '1'
        source: the mirror turns about z, the axis of the beam's bending slope (Fig. 8)
      displacement_direction:
        value: [0.0, 1.0, 0.0]
        unit: '1'
        source: the beam tip moves along y in the bending plane; Eq. 24's Phi_AS component
  boom:
    origin:
      value: [0.0, 0.0, 0.0]
      unit: m
      source: beam root at the base origin
    frequencies:
      value: [3.12]
      unit: rad/s
      source: Table 2, omega_ASB = 3.12 rad/s (bare-beam mode, K = omega_ASB^2)
    damping:
      value: [0.01]
      unit: '1'
      source: >-
        not in the paper; 1 % is typical of a bolted aluminium beam (Fig. 9 shows a lightly
        damped oscillation)
    P:
      value: [[0.0], [0.0], [0.0]]
      unit: kg^0.5
      source: the base does not move, so the beam's coupling with it never enters (Eq. 21 dropped)
    H:
      value: [[0.0], [0.0], [0.0]]
      unit: kg^0.5 m
      source: the base does not move, so the beam's coupling with it never enters (Eq. 21 dropped)
    tip_position:
      value: [0.745, 0.0, 0.0]
      unit: m
      source: >-
        not in the paper; a uniform cantilever with the Table 2 tip values (displacement 1.686,
        slope 3.116 per unit modal coordinate) has slope/displacement = 1.377/L, so L = 0.745 m
        (and a beam mass 4/1.686^2 = 1.41 kg). Irrelevant while the base does not move.
    tip_translation:
      value: [[0.0], [1.686], [0.0]]
      unit: kg^-0.5
      source: Table 2, Phi_AS = 1.686 (modal displacement at the mirror; OCR put it under Omega_AS)
    tip_rotation:
      value: [[0.0], [0.0], [3.116]]
      unit: kg^-0.5 m^-1
      source: Table 2, Phi'_AS = 3.116 rad (modal slope at the mirror)
  mass:
    value: 0.29591
    unit: kg
    source: >-
      not in the paper; inferred from Table 2's C = 1.846 = 1 + m Phi_AS^2 + I_AS Phi'_AS^2
      (bare beam of unit modal mass plus the rigid mirror and motor at its tip):
      m = (0.846 - 5.0e-4 * 3.116^2) / 1.686^2 = 0.2959 kg
  center_of_mass:
    value: [0.0, 0.0, 0.0]
    unit: m
    source: mirror and motor balanced on the drive axis (Eq. 22 has no offset term)
  inertia:
    value: [[3.0e-4, 0.0, 0.0], [0.0, 3.0e-4, 0.0], [0.0, 0.0, 5.0e-4]]
    unit: kg m^2
    source: >-
      Table 2, I_AS = 5.0e-4 kg m^2 about the drive axis (z); the x and y entries are not
      published and do not act (the modes have no slope about x or y)
  bearing_stiffness:
    value: [0.0]
    unit: N m/rad
    source: dc motor drive without a spring (Eq. 22's k_p term absent in the apparatus)
  drive_ratio:
    value: [[1.0], [0.0]]
    unit: '1'
    source: the autocollimator reads the mirror angle itself (K_B = 1 in Eq. 24); beam.y unused
  gamma:
    value: 0.08
    unit: rad/m
    source: Table 2, gamma = 0.08
