# Tuning of the thesis's BLF controller (Sec. 4.2) for ride comfort on the Sec. 6.1 route
# (R 200 m, 5 % cant, 15 m/s, ISO 8608 roughness): with the thesis's gains (Table 5.5) it
# raises comfort_vertical_wk from 0.037 m/s^2 (passive) to 0.048 m/s^2, its voltage switching
# between 0 and 2 V almost every sample (the asked force is out of the damper's reach 98-99 %
# of the samples: its report's force_outside). The search runs on the reduced model in
# closed loop with the controller, then tuned, default and passive run on both models.
name: tune_blf_r200
description: >-
  BLF's backstepping gains and nonlinear-filter gain for comfort_vertical_wk on the Sec. 6.1
  R 200 m route, the dampers inside their travel and the front bogie no further out than
  with passive dampers.
base: ../thesis_sec6_1_r200_blf.yaml
controller: blf
params:
  kappa1: {range: [10.0, 5000.0], log: true, reason: "the thesis's 800 (Table 5.5) from two decades below to six times above"}
  kappa2: {range: [10.0, 5000.0], log: true, reason: "the thesis's 800 (Table 5.5): kappa2 m sets the force asked per m/s of tracking error"}
  K1: {range: [1.0, 1000.0], log: true, reason: "the thesis's 100 (eq. 4.14-4.16 filter gain) two decades down, one up"}
objective: comfort_vertical_wk
constraints:
  - "nsd_ptp <= 1"                       # every damper inside its +-25 mm working space
  - "front_bogie_lateral_ptp <= 0.066"   # passive's 0.0632 m (full model) + 5 %
models: [reduced, full]
max_evaluations: 60                      # 4 generations of 15
seed: 7
