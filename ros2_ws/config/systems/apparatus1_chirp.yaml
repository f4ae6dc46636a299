# Apparatus 1 under a torque chirp, distributed (dynamics and scenario processes):
#   apcs-launch ros2_ws/config/systems/apparatus1_chirp.yaml --duration 290 --record out/a1
apcs_system: 1
name: apparatus1_chirp
description: apparatus 1 (Table 1), torque chirp, for the transfer function of Fig. 7
namespace: /apcs
nodes:
  - name: dynamics
    package: apcs_dynamics
    executable: apcs-dynamics
    component: apcs_dynamics.ros.node:DynamicsNode
    parameters:
      plant_file: package://apcs_dynamics/config/plants/apparatus1.yaml
      input_topics: ['disturbance/torque']
      input_limits: [1.0]
  - name: scenario
    package: apcs_bringup
    executable: apcs-scenario
    component: apcs_bringup.ros.scenario_node:ScenarioNode
    parameters:
      scenario_file: ../scenarios/apparatus1_chirp.yaml
