# Thesis Table 4.1 (Sec. 4.1, adaptive control): RMS and peak-to-peak car body accelerations
# (results columns body_*_accel_rms, body_*_accel_ptp) on the Sec. 4.1 route (50 m straight,
# 50 m clothoid, 206 m circle R 150 m, smooth guideway) for the uncontrolled and passive
# cases, H-infinity and QLF control. The thesis gives the reduction relative to the
# uncontrolled row. hinf needs slycot for its synthesis unless its design is cached
# (pip install monorail-sim[hinf]); without it that run is a failed row with the reason.
base: ../thesis_sec4_1.yaml
description: Thesis Table 4.1, body accelerations per controller.
grid:
  # the thesis tested its controllers on the 15-DOF model first (chapter 4): both models
  model: [full, reduced]
  controller.name: [uncontrolled, passive, hinf, qlf]
