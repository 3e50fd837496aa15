# Thesis Table 4.3 (Sec. 4.2.1, numerical study of the controllers): RMS vertical and lateral
# car body accelerations (results columns body_vertical_accel_rms, body_lateral_accel_rms) on
# the Sec. 2.4 route (50 m straight, circles R 350, 200, 150 m with cant 2.92, 5.1, 6.8 %,
# 20 m clothoids, 10 m/s) with the ISO 8608 track-beam roughness of Sec. 2.3, for the
# H-infinity, QLF and BLF controllers; the thesis gives the reduction relative to the
# uncontrolled case, which is run here too. The thesis prints two H-infinity designs
# ("position" and "acc."); controllers/hinf.py has one objective, so one hinf run stands
# for both (monorail-sim report says so). hinf needs slycot for its synthesis unless its
# design is cached (pip install monorail-sim[hinf]). 4 runs of 41 s each.
base: ../thesis_sec4_2_1_roughness.yaml
description: Thesis Table 4.3, RMS body accelerations on the rough route per controller.
grid:
  # the thesis tested its controllers on the 15-DOF model first (chapter 4): both models
  model: [full, reduced]
  controller.name: [uncontrolled, hinf, qlf, blf]
