# The paper's Table 3 question as a campaign: the subreflector boom's critical parameters
# (damping zeta_ASB, tip slope Phi'_AS, tip displacement Phi_AS of each drive axis' mode) each
# uniform within +-30 % of nominal, Latin hypercube, 1,000 sampled plants; for each, the ADCS
# loop gain at the boom resonance against the nominal plant's (the paper: +3.6 dB for its
# worst case, -1.1 dB for the test data) and the margin there (the design asks >= 6 dB).
#   apcs-campaign ros2_ws/config/campaigns/table3.yaml --out out/table3
apcs_campaign: 1
name: table3
description: >-
  Table 3 as a campaign: boom zeta_ASB, Phi'_AS and Phi_AS uniform within +-30 % of nominal
  (Latin hypercube, 1,000 plants); the ADCS loop gain change at the boom resonance and the
  margin there, from the linear model of each sampled plant
system: ../systems/ets6.yaml
duration: 0.0                 # the linear model only: no time-domain run
samples: 1000
seed: 3
plan: lhs
parameters:
  - {name: zeta_ASB, path: plant.boom.zeta, distribution: {kind: percent, percent: 30}}
  - {name: slope_AS, path: plant.boom.slope, distribution: {kind: percent, percent: 30}}
  - {name: displacement_AS, path: plant.boom.displacement,
     distribution: {kind: percent, percent: 30}}
metrics: [adcs_gain_change_db, boom_margin_db]
budgets:
  boom_margin_db: {min: 6.0}          # the ADCS design's gain margin at the boom resonance
references:
  adcs_gain_change_db: {paper worst case: 3.6, paper test data: -1.1}
