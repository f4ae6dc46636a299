# Pointing budget of the ETS-VI antenna, for apcs-analyze --budget (docs/POINTING.md).
# Without --budget apcs-analyze applies these same values (apcs_bags.budget.PAPER).
apcs_budget: 1
windows:
  mean_s: 10.0               # [s] MPE's window and each of PDE's two windows: 10 s, the
                             #     window the paper's 10 s stability figure used
  relative_s: 1.0            # [s] RPE's window: 1 s, the short-term stability window
  drift_separation_s: 20.0   # [s] PDE: from the first window's start to the second's; a 40 s
                             #     run with its first step settled by 4 s holds such a pair
budgets:
  total:                     # the whole antenna pointing error
    contributor: total
    index: ape
    bound_deg: 0.015         # [deg] paper: total antenna pointing accuracy
    source: paper, total antenna pointing accuracy 0.015 deg
  main_reflector:            # beam motion from the main reflector's modes, K_V xi
    contributor: reflectors
    index: ape
    bound_deg: 0.001         # [deg] paper: less than 0.001 deg from the main reflectors
    source: paper, main reflector share below 0.001 deg
  adcs_control:              # what the ADCS leaves of the beam error once a step has settled
    contributor: total
    index: ape
    bound_deg: 0.002         # [deg] paper: ADCS pointing control accuracy
    source: paper, ADCS pointing control accuracy 0.002 deg
