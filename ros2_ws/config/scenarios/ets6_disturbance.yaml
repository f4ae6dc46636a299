# The default ETS-VI scenario (docs/MODEL.md section 4): a 0.05 deg ADCS step command at 1 s (the
# paper's Fig. 9 step, on the flight-like plant), then, once it has settled, the paper's
# "reasonable disturbance torque" of 1 N m for 0.4 s about body x at 10 s. The step comes
# first so that its settling is not measured through the paddle vibration the disturbance
# leaves behind (lightly damped, zeta 0.005).
apcs_scenario: 1
name: ets6_disturbance
description: 0.05 deg adcs/command step in x at t = 1 s; 1 N m for 0.4 s about body x at t = 10 s
period: 0.01
events:
  - {kind: step, topic: adcs/command, start: 1.0, value: [0.05, 0.0], unit: deg}
  - {kind: pulse, topic: disturbance/torque, start: 10.0, duration: 0.4, value: [1.0, 0.0, 0.0], unit: N m}
