# Apparatus 2 (Table 2): a 0.05 deg step of the beam command at 1 s (paper Fig. 9: "a step
# command of 0.05 deg"), for the closed-loop step response of the mirror drive
# (ros2_ws/config/systems/apparatus2_step.yaml). The 1 s at rest first shows the zero start.
apcs_scenario: 1
name: apparatus2_step
description: 0.05 deg adcs/command step in x at t = 1 s
period: 0.01
events:
  - {kind: step, topic: adcs/command, start: 1.0, value: [0.05, 0.0], unit: deg}
