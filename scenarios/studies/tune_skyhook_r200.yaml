# Tuning of the skyhook baseline's gain for ride comfort on the Sec. 6.1 route (R 200 m,
# 5 % cant, 15 m/s, ISO 8608 roughness): continuous skyhook, c_sky over two decades about
# its default (the damper's largest viscous coefficient, sigma_2 + 2 V sigma_b, x10: 17.8
# kN s/m). The search runs on the reduced model, then tuned, default and passive run on both.
name: tune_skyhook_r200
description: >-
  Skyhook's c_sky for comfort_vertical_wk on the Sec. 6.1 R 200 m route, the dampers inside
  their travel and the front bogie no further out than with passive dampers.
base: ../thesis_sec6_1_r200_passive.yaml
controller: skyhook
params:
  c_sky: {range: [1000.0, 200000.0], log: true, reason: "a decade below the default 17.8 kN s/m to ten times it (the damper saturates there)"}
objective: comfort_vertical_wk
constraints:
  - "nsd_ptp <= 1"
  - "front_bogie_lateral_ptp <= 0.066"
models: [reduced, full]
max_evaluations: 20                      # 4 generations of 5
seed: 7
