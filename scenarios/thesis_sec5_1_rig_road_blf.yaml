# Thesis Sec. 5.1 (experimental quarter car, Fig. 5.1-5.3, Table 5.1-5.4): the rig's road of
# Fig. 5.3, a random ISO 8608 class B stage at 10 m/s, then a steep ramp and a bump, under
# the BLF controller (Sec. 4.2, gains Table 5.5).
#
# The rig's parameters are Table 5.1 (monorail_sim/params/quarter_car.yaml, the default
# parameter file of model: quarter_car); the stage lengths, the ramp and the bump are not
# given in the thesis: that file states the chosen numbers and why. The damper is the lab
# damper of Table 2.1 unscaled (dampers.force_scale 1, the quarter car's default), as on
# the rig. "The sampling rate was chosen as 250 Hz (4 ms) for all signals" (Sec. 5.1): the
# controller samples at 250 Hz; the plant is integrated at 1 ms. The rig's sensor noise is
# not given: the thesis's eq. 3.6 sensor-noise weight stands for it.
#
# summary.json holds the metrics of the whole road under `metrics` and those of each stage
# under `stage_metrics` (random: Table 5.2, ramp and bump: Table 5.3, damper_energy_j:
# Table 5.4). The four cases of the tables are scenarios/sweeps/thesis_quarter_car.yaml.
name: thesis_sec5_1_rig_road_blf
description: >-
  Thesis Sec. 5.1 quarter-car rig, road of Fig. 5.3 (ISO B random stage at 10 m/s, steep
  ramp, bump), blf control at 250 Hz.
model: quarter_car
speed: 10.0                # m/s, the random stage (Sec. 5.1)
road: {profile: thesis_fig5_3}
controller: blf
dampers: {model: lugre}
sensors: {rate: 250, noise: thesis_eq3_6}   # Hz, Sec. 5.1
physics_step: 0.001        # s
duration: to_end           # the three stages, 40 s
seed: 1
