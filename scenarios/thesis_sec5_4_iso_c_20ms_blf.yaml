# Thesis Sec. 5.4 (control performance under varying operating conditions, Fig. 5.11-5.13):
# the quarter car of Table 5.1 on a random ISO 8608 road, here class C at 20 m/s (72 km/h),
# under the BLF controller with the gains of Table 5.5 and every parameter known
# ("all system parameters are assumed to be known").
#
# The thesis runs ISO classes A-D at "different speed levels" without listing them; the
# sweep scenarios/sweeps/thesis_sec5_4.yaml takes 5, 10, 20 and 30 m/s (18-108 km/h), which
# spans its remark that class D suits speeds below 30 km/h. 30 s of road per run: at 5 m/s
# that is 150 m, 1.6 wavelengths of the 0.011 cycles/m band edge and 40 periods of the
# 1.36 Hz body mode. Metrics: comfort_vertical_wk (Fig. 5.11), suspension_travel_ptp
# (Fig. 5.12), dlc (Fig. 5.13). Sensors without noise, at the rig's 250 Hz.
name: thesis_sec5_4_iso_c_20ms_blf
description: >-
  Thesis Sec. 5.4 quarter car on an ISO 8608 class C road at 20 m/s, blf control.
model: quarter_car
speed: 20.0                # m/s
road: {profile: iso8608, class: C}
controller: blf
sensors: {rate: 250}       # Hz
physics_step: 0.001        # s
duration: 30.0             # s
seed: 1
