# Apparatus 2 (paper Fig. 8, Table 2) under a 0.05 deg step command, closed loop (Fig. 9):
#   apcs-launch ros2_ws/config/systems/apparatus2_step.yaml --duration 60 --record out/a2
# dynamics (plants/apparatus2.yaml: the boom's first mode and the driven mirror, Eqs. 22-24,
# exact ZOH at 1 ms) -> sensors (the mirror's drive angle, and the beam of Eq. 24 as the
# paper's autocollimator saw it) -> mirror_pd (PD on the drive angle,
# src/apcs_adcs/MIRROR_PD.md) -> dynamics; the scenario gives the step. Everything at
# 100 Hz, lock-step.
apcs_system: 1
name: apparatus2_step
description: apparatus 2, mirror drive PD, 0.05 deg step command, for Fig. 9
namespace: /apcs
domain_id: auto
on_node_exit: stop
nodes:
  - name: dynamics
    package: apcs_dynamics
    executable: apcs-dynamics
    component: apcs_dynamics.ros.node:DynamicsNode
    parameters:
      plant_file: package://apcs_dynamics/config/plants/apparatus2.yaml
      step: 0.001
      integrator: zoh
      input_topics: ['adcs/torque']
      input_limits: [0.1]
      input_timeout: 10.0
      on_timeout: stop
  - name: sensors
    package: apcs_sensors
    executable: apcs-sensors
    component: apcs_sensors.ros.node:SensorsNode
    parameters:
      # mirror: the drive angle for the loop (ideal: the paper gives no sensor data).
      # rf: the autocollimator: beam x of Eq. 24 (K_B = 1), ideal inside the +-0.1 deg range
      # (the paper: "the narrow measurement range of the autocollimator"); not in the loop.
      sensors: [rf, mirror]
      rf.noise: 0.0
      rf.quantization: 0.0
  - name: mirror_pd
    package: apcs_adcs
    executable: apcs-mirror-pd
    component: apcs_adcs.ros.mirror_node:MirrorPdNode
    params_file: package://apcs_adcs/config/mirror_pd.yaml
  - name: scenario
    package: apcs_bringup
    executable: apcs-scenario
    component: apcs_bringup.ros.scenario_node:ScenarioNode
    parameters:
      scenario_file: ../scenarios/apparatus2_step.yaml
