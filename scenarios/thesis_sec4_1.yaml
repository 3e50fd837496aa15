# Thesis Sec. 4.1 (adaptive control, numerical study; route of Fig. 4.1 and 4.2):
# 50 m straight, 50 m clothoid, 206 m circle of radius 150 m; "road roughness is not
# considered" (Sec. 4.1, ride-comfort discussion).
#
# Sec. 4.1 states neither the speed nor the cant. They are taken from the thesis's other
# runs on R 150 m: 10 m/s with 6.8 % cant (Sec. 2.4 and 4.2.1), which is the standard cant of
# eq. 2.18 at 36 km/h. The 50 m clothoid exceeds the eq. 2.15 minimum (22.2 m at 36 km/h).
# Right-hand is assumed (not stated). The thesis compares H-infinity and QLF control with the
# uncontrolled and passive cases; this file runs the passive case, and
# scenarios/sweeps/thesis_table_4_1.yaml runs all four (Table 4.1, 4.2).
name: thesis_sec4_1
description: >-
  Thesis Sec. 4.1 route: 50 m straight, 50 m clothoid, 206 m circle R 150 m, 10 m/s,
  cant 6.8 %, smooth guideway, passive dampers.
model: full
speed: 10.0                # m/s
track:
  segments:
    - {type: straight, length: 50}
    - {type: transition, length: 50}
    - {type: circular, length: 206, radius: 150, cant: 0.068, hand: right}
controller: passive
duration: to_end
