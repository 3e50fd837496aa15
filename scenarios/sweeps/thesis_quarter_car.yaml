# Thesis Table 5.2-5.4 (Sec. 5.1-5.2, experimental quarter car): the road of Fig. 5.3 under
# the four cases of the tables. "Uncontrolled correspond to the suspension system without
# MR damper and passive stands for the case when the MR damper is supplied with constant
# 1.5 V" (Sec. 5): the thesis's Passive column is our `constant` controller at 1.5 V (our
# `passive` is the damper at 0 V). Per-stage results are each run's summary.json
# `stage_metrics` (random: Table 5.2; ramp, bump: Table 5.3; damper_energy_j: Table 5.4);
# `monorail-sim report` lays them out as the thesis does. 4 runs of 40 s.
base: ../thesis_sec5_1_rig_road_blf.yaml
description: Thesis Table 5.2-5.4, quarter-car rig road per controller.
set:
  name: thesis_quarter_car
grid:
  controller:
    - uncontrolled
    - {name: constant, params: {voltage: 1.5}}   # V, the thesis's "passive"
    - qlf
    - blf
