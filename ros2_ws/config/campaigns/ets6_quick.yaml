# A small campaign on the default ETS-VI system: the boom's Table 3 parameters and the RF
# sensor's noise varied, 20 s runs (the 0.05 deg step at 1 s, the 1 N m x 0.4 s disturbance at
# 10 s), the pointing figures and the ADCS loop at the boom resonance per run.
#   apcs-campaign ros2_ws/config/campaigns/ets6_quick.yaml --out out/ets6_quick
apcs_campaign: 1
name: ets6_quick
description: boom Table 3 parameters +-30 % and RF sensor noise, 20 s runs of the default system
system: ../systems/ets6.yaml
duration: 20.0
samples: 24
seed: 7
plan: lhs
parameters:
  - {name: zeta_ASB, path: plant.boom.zeta, distribution: {kind: percent, percent: 30}}
  - {name: slope_AS, path: plant.boom.slope, distribution: {kind: percent, percent: 30}}
  - {name: displacement_AS, path: plant.boom.displacement,
     distribution: {kind: percent, percent: 30}}
  - {name: rf_noise, path: sensors.rf.noise,
     distribution: {kind: uniform, low: 1.0e-6, high: 4.0e-6}}
metrics: [peak_after_disturbance_deg, rms_deg, stability_1s_deg, step_overshoot_pct,
          step_settling_s, reflector_share_deg, adcs_gain_change_db, boom_margin_db]
budgets: {peak_after_disturbance_deg: 0.015, reflector_share_deg: 0.001}
