# The default ETS-VI scenario (MODEL.md section 4): a 1 N m, 0.4 s body torque (the paper's
# "reasonable disturbance torque"), then a 0.05 deg ADCS step command once it has settled.
apcs_scenario: 1
name: ets6_disturbance
description: 1 N m for 0.4 s about body x at t = 1 s; 0.05 deg adcs/command step in x at t = 20 s
period: 0.01
events:
  - {kind: pulse, topic: disturbance/torque, start: 1.0, duration: 0.4, value: [1.0, 0.0, 0.0], unit: N m}
  - {kind: step, topic: adcs/command, start: 20.0, value: [0.05, 0.0], unit: deg}
