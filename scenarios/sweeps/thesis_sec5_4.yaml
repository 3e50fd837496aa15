# Thesis Sec. 5.4, Fig. 5.11-5.13: the quarter car on random ISO 8608 roads of class A-D at
# several speeds under the thesis's three semi-active cases: the damper at a constant 1.5 V
# (the thesis's "passive", Sec. 5), QLF and BLF. Results columns comfort_vertical_wk
# (Fig. 5.11), suspension_travel_ptp[quarter_car] (Fig. 5.12) and dlc[quarter_car]
# (Fig. 5.13). The speeds are not listed in the thesis: 5-30 m/s (18-108 km/h), see the base
# file. 48 runs of 30 s.
base: ../thesis_sec5_4_iso_c_20ms_blf.yaml
description: Thesis Fig. 5.11-5.13, ISO class x speed x controller on the quarter car.
set:
  name: thesis_sec5_4
grid:
  road.class: [A, B, C, D]
  speed: [5.0, 10.0, 20.0, 30.0]                      # m/s
  controller:
    - {name: constant, params: {voltage: 1.5}}        # V, the thesis's "passive"
    - qlf
    - blf
