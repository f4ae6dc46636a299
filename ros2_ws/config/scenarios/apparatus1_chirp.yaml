# Apparatus 1 (Table 1) driven by a torque chirp about its rotation axis, to estimate its
# transfer function from a recording (paper Fig. 7): 0.1 -> 2.5 Hz over 280 s, 0.02 N m,
# starting at 5 s; the analytic anti-resonance is at 0.7226 Hz (4.54 rad/s) and the resonance
# at 1.1216 Hz (7.047 rad/s).
apcs_scenario: 1
name: apparatus1_chirp
description: 0.02 N m torque chirp about z, 0.1 to 2.5 Hz over 280 s from t = 5 s
period: 0.01
events:
  - {kind: chirp, topic: disturbance/torque, start: 5.0, duration: 280.0, amplitude: [0.0, 0.0, 0.02], unit: N m, f0: 0.1, f1: 2.5}
