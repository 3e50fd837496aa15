# Sensitivity of the Sec. 6.1 R 200 m route's curving and ride metrics (passive dampers) to
# the vehicle file's estimates that act on the curving dynamics, and to the damper force
# scale: Morris elementary effects, 10 trajectories of 8 parameters = 90 runs.
# Each range is the spread the estimate's own reason allows (monorail_sim/params/
# vehicle.yaml, mr_damper.yaml); the issue's speed figure is this file on 2 workers.
name: sensitivity_r200_passive
description: >-
  Morris screening of front_bogie_lateral_ptp, body_roll_ptp and comfort_vertical_wk on the
  thesis Sec. 6.1 route (R 200 m, 5 % cant, 15 m/s, ISO 8608 roughness), passive dampers.
base: ../thesis_sec6_1_r200_passive.yaml
method: morris
samples: 10                # trajectories: 10 x (8 + 1) = 90 runs
levels: 4
seed: 16
parameters:
  vehicle.suspension.K6:
    range: [1.0e+5, 2.0e+5]
    reason: "air-spring shear stiffness of metro bogies, 0.1-0.2 MN/m (the estimate's source)"
  vehicle.suspension.C6:
    range: [1900.0, 7600.0]
    reason: "C6 / K6 from half to twice the vertical air spring's C1 / K1 = 25.3 ms at 150 kN/m"
  vehicle.body.Ixx:
    range: [2.0e+4, 3.5e+4]
    reason: "uniform box 2.65e4 kg m^2 +-30 %: roof equipment raises it, the empty shell lowers it"
  vehicle.bogie.Izz:
    range: [3500.0, 5500.0]
    reason: "the 5.0e3 estimate +-30 %, at most 5.5e3: above it, with the guide tires at Lx4 = 1.1 m, the frame without its wheels breaks Izz <= Ixx + Iyy"
  vehicle.tires.running.relaxation_length:
    range: [0.25, 0.75]
    reason: "half to one and a half running-tire radii (the estimate: about one radius)"
  vehicle.geometry.Lz6:
    range: [0.50, 0.55]
    reason: "bogie COG at running-axle height, 0.50-0.55 m (reference/parameters.md)"
  vehicle.geometry.Lx4:
    range: [1.1, 1.4]
    reason: "guide tires near the ends of the 2.8 m bogie frame, outside the running axles at 0.75 m"
  dampers.force_scale:
    range: [5.0, 20.0]
    reason: "half to twice the x10 mid-size damper (10 kN at 0.3 m/s, 2 V; mr_damper.yaml)"
metrics: [front_bogie_lateral_ptp, body_roll_ptp, comfort_vertical_wk]
