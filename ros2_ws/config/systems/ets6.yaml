# The default ETS-VI system: the representative plant, all sensors, ACS and ADCS, the default
# scenario (0.05 deg ADCS step at 1 s; 1 N m for 0.4 s about body x at 10 s).
#   apcs-launch ros2_ws/config/systems/ets6.yaml --duration 40 --record out/bag
# Rates: dynamics 1 kHz, truth and /clock 100 Hz, gyro / RF / APM sensors 100 Hz, earth sensor
# 10 Hz, ADCS 100 Hz, ACS 10 Hz, scenario 100 Hz.
apcs_system: 1
name: ets6
description: representative ETS-VI, distributed, lock-step, default scenario
namespace: /apcs
domain_id: auto
on_node_exit: stop
nodes:
  - name: dynamics
    package: apcs_dynamics
    executable: apcs-dynamics
    component: apcs_dynamics.ros.node:DynamicsNode
    parameters:
      plant_file: package://apcs_dynamics/config/plants/ets6.yaml
      step: 0.001
      integrator: zoh
      input_topics: ['acs/torque', 'adcs/torque', 'disturbance/torque']
      input_limits: [1.0, 1.0, 100.0]
      input_timeout: 10.0
      on_timeout: stop
  - name: sensors
    package: apcs_sensors
    executable: apcs-sensors
    component: apcs_sensors.ros.node:SensorsNode
  - name: acs
    package: apcs_acs
    executable: apcs-acs
    component: apcs_acs.ros.node:AcsNode
    params_file: package://apcs_acs/config/acs.yaml
  - name: adcs
    package: apcs_adcs
    executable: apcs-adcs
    component: apcs_adcs.ros.node:AdcsNode
    params_file: package://apcs_adcs/config/adcs.yaml
  - name: scenario
    package: apcs_bringup
    executable: apcs-scenario
    component: apcs_bringup.ros.scenario_node:ScenarioNode
    parameters:
      scenario_file: ../scenarios/ets6_disturbance.yaml
