# Sensitivity of the full model's maximum curving speed (thesis Table 2.5's check: the
# highest speed at which no stabilizing tire loses its load on the circle, 13 kN preload)
# at R 50 m / 5 % and R 200 m / 5 % to the estimates of monorail_sim/params/vehicle.yaml:
# Morris elementary effects, 4 trajectories of 38 parameters = 156 parameter sets, each
# the root of the stabilizing-tire margin on both curves to 0.02 m/s
# (monorail_sim/study/curving.py, 6-10 full-model runs a curve).
#
# Every estimate of the file that enters the dynamics is here, each varied over the spread
# its own reason allows. Left out, with the reason:
#   - body.length, width, height, bogie.length, the tires' width: the drawn shapes only
#     (the inertias are their own entries);
#   - body.side_area, front_area: the crosswind's reference areas; this route has no wind;
#   - tires.*.rated_load: the load-margin metrics only;
#   - tires.*.armature: 0 by design (the drivetrain is not modelled, the drive holds the
#     speed), not a quantity with a spread;
#   - tires.running.radius, geometry.Lz5, geometry.Ly1, geometry.beam_width: tied by the
#     file's consistency rules (Lz5 = the running-tire radius, Ly1 = beam_width / 2), so
#     none moves alone; the beam is the guideway's, not the vehicle's;
#   - geometry.beam_depth, floor_height: the drawn beam and the accelerometer sites.
name: sensitivity_max_speed
description: >-
  Morris screening of the full model's maximum curving speed at R 50 m and R 200 m with
  5 % cant and 13 kN preload against the vehicle file's estimates.
method: morris
samples: 4                 # trajectories: 4 x (38 + 1) = 156 parameter sets
levels: 4
seed: 25
tolerance: 0.02            # m/s, of each maximum speed
parameters:
  # the body's three inertias are tied by Ixx + Iyy >= Izz and Ixx + Izz >= Iyy (the box's
  # Iyy - Izz is 6.6e3): Iyy and Izz move by 2 % so that every sample stays a body
  vehicle.body.Ixx: {range: [2.2e+4, 3.2e+4], reason: "uniform box 2.65e4 kg m^2 -17 %/+20 %: roof equipment raises it"}
  vehicle.body.Iyy: {range: [2.74e+5, 2.86e+5], reason: "the 2.80e5 estimate +-2 %: with Izz, tied to Ixx by the triangle inequalities"}
  vehicle.body.Izz: {range: [2.65e+5, 2.75e+5], reason: "the 2.70e5 estimate +-2 %: with Iyy, tied to Ixx by the triangle inequalities"}
  vehicle.bogie.Ixx: {range: [2700.0, 3300.0], reason: "the 3.0e3 estimate +-10 % (the three bogie inertias together must leave a physical frame)"}
  vehicle.bogie.Iyy: {range: [4000.0, 5000.0], reason: "the 4.5e3 estimate +-10 %"}
  vehicle.bogie.Izz: {range: [4500.0, 5300.0], reason: "the 5.0e3 estimate -10 %/+6 %: higher, with Ixx and Iyy low, the frame without its wheels breaks Izz <= Ixx + Iyy"}
  vehicle.suspension.K6: {range: [1.0e+5, 2.0e+5], reason: "air-spring shear stiffness of metro bogies, 0.1-0.2 MN/m"}
  vehicle.suspension.C6: {range: [1900.0, 7600.0], reason: "C6 / K6 from half to twice C1 / K1 = 25.3 ms at 150 kN/m"}
  vehicle.suspension.K_traction: {range: [5.0e+6, 2.0e+7], reason: "rubber-bushed traction rods of metro bogies, 5-20 MN/m"}
  vehicle.suspension.C_traction: {range: [2.5e+4, 1.0e+5], reason: "5-20 % of the link's critical damping"}
  vehicle.tires.running.Kx: {range: [2.6e+5, 5.1e+5], reason: "longitudinal slip stiffness 1-2 x Ky2"}
  vehicle.tires.running.mu: {range: [0.6, 0.8], reason: "rubber on dry concrete, 0.6-0.8"}
  vehicle.tires.running.relaxation_length: {range: [0.25, 0.75], reason: "half to one and a half tire radii"}
  vehicle.tires.running.mass: {range: [120.0, 180.0], reason: "tire, rim and run-flat core 150 kg +-20 % (inside the bogie's 6.2 t)"}
  vehicle.tires.running.spin_inertia: {range: [14.0, 22.0], reason: "the 18 kg m^2 estimate +-20 %"}
  vehicle.tires.guide.Kx: {range: [5.6e+4, 1.1e+5], reason: "1-2 x Ky3"}
  vehicle.tires.guide.mu: {range: [0.6, 0.8], reason: "rubber on dry concrete, 0.6-0.8"}
  vehicle.tires.guide.relaxation_length: {range: [0.18, 0.55], reason: "half to one and a half tire radii"}
  vehicle.tires.guide.radius: {range: [0.35, 0.38], reason: "730 mm guide tire +-4 % (the nearest truck sizes)"}
  vehicle.tires.guide.mass: {range: [40.0, 60.0], reason: "the 50 kg estimate +-20 %"}
  vehicle.tires.guide.spin_inertia: {range: [2.4, 3.6], reason: "the 3 kg m^2 estimate +-20 %"}
  vehicle.tires.stabilizing.Kx: {range: [5.6e+4, 1.1e+5], reason: "1-2 x Ky4"}
  vehicle.tires.stabilizing.mu: {range: [0.6, 0.8], reason: "rubber on dry concrete, 0.6-0.8"}
  vehicle.tires.stabilizing.relaxation_length: {range: [0.18, 0.55], reason: "half to one and a half tire radii"}
  vehicle.tires.stabilizing.radius: {range: [0.35, 0.38], reason: "730 mm tire +-4 %, as the guide tire"}
  vehicle.tires.stabilizing.mass: {range: [40.0, 60.0], reason: "the 50 kg estimate +-20 %"}
  vehicle.tires.stabilizing.spin_inertia: {range: [2.4, 3.6], reason: "the 3 kg m^2 estimate +-20 %"}
  vehicle.geometry.Lx1: {range: [4.6, 5.0], reason: "bogie centres 9.6 m apart +-0.4 m (Chongqing literature)"}
  vehicle.geometry.Lx2: {range: [4.6, 5.0], reason: "bogie centres 9.6 m apart +-0.4 m"}
  vehicle.geometry.Lx3: {range: [0.7, 0.8], reason: "running-tire wheelbase 1.4-1.6 m"}
  vehicle.geometry.Lx4: {range: [1.1, 1.4], reason: "guide tires near the ends of the 2.8 m frame, outside the running axles"}
  vehicle.geometry.Lz6: {range: [0.50, 0.55], reason: "bogie COG at running-axle height, 0.50-0.55 m (reference/parameters.md)"}
  vehicle.geometry.air_spring_height: {range: [0.2, 0.3], reason: "working height of metro air springs, 0.2-0.3 m"}
  vehicle.geometry.lateral_spring_length: {range: [0.2, 0.4], reason: "installed length of the lateral air suspension"}
  vehicle.geometry.traction_link_length: {range: [0.5, 0.7], reason: "traction rods of metro bogies, 0.5-0.7 m"}
  vehicle.mr_dampers.a: {range: [0.5, 0.7], reason: "inboard of the air springs at 0.949 m, clear of a 0.6-0.7 m bellows"}
  vehicle.mr_dampers.b: {range: [0.5, 0.7], reason: "as a"}
  vehicle.drive.speed_gain: {range: [2.0, 8.0], reason: "PI closed-loop poles from -1 to -4 rad/s, below the suspension modes"}
metrics:
  - {max_speed: {radius: 50, cant: 0.05, preload: 13000}}
  - {max_speed: {radius: 200, cant: 0.05, preload: 13000}}
