# A shorter torque chirp for apparatus 1 (Table 1), for the quick Fig. 7 (apcs-reproduce
# --quick, tests): 0.2 -> 2.0 Hz over 140 s, 0.02 N m, from t = 5 s (run 145 s). With Welch
# segments of 4096 samples (41 s, 0.024 Hz) it still resolves the anti-resonance at 0.7226 Hz
# (4.54 rad/s) and the resonance at 1.1216 Hz (7.047 rad/s); the full chirp is
# apparatus1_chirp.yaml (0.1 -> 2.5 Hz over 280 s).
#   apcs-launch ros2_ws/config/systems/apparatus1_chirp.yaml --duration 145 --record out/a1q \
#       --set scenario.scenario_file=$PWD/ros2_ws/config/scenarios/apparatus1_chirp_quick.yaml
apcs_scenario: 1
name: apparatus1_chirp_quick
description: 0.02 N m torque chirp about z, 0.2 to 2.0 Hz over 140 s from t = 5 s
period: 0.01
events:
  - {kind: chirp, topic: disturbance/torque, start: 5.0, duration: 140.0, amplitude: [0.0, 0.0, 0.02], unit: N m, f0: 0.2, f1: 2.0}
