# Calibration of the vehicle file's estimates against the thesis's UM co-simulation:
# Table 2.5, UM column (maximum curving speed in m/s, 13 kN preload, R 50-300 m, cant 3-12 %;
# the values are withheld from our copy of the thesis and quoted in issue 16).
#
# Each target is the full model's maximum curving speed, the root of the stabilizing-tire
# margin (monorail_sim/study/curving.py) on the route `monorail-sim max-speed` checks.
# Freed: the four estimates that move that speed most in
# scenarios/studies/sensitivity_max_speed.yaml (README, Studies), each inside the range its
# own reason allows (monorail_sim/params/vehicle.yaml, reference/parameters.md). Nothing
# outside a physical range is tried: the answer may be that no physical set reaches the table.
name: calibrate_table_2_5
description: >-
  The guide-tire spacing, the air springs' shear stiffness, the running-tire wheelbase and
  the bogie's centre-of-gravity height calibrated to the UM column of thesis Table 2.5.
vehicle: ../../monorail_sim/params/vehicle.yaml
output: vehicle_calibrated_table_2_5.yaml
free:
  vehicle.geometry.Lx4: {range: [1.1, 1.4], reason: "guide tires near the ends of the 2.8 m bogie frame, outside the running axles (0.75 m)"}
  vehicle.suspension.K6: {range: [1.0e+5, 2.0e+5], reason: "air-spring shear stiffness of metro bogies, 0.1-0.2 MN/m"}
  vehicle.geometry.Lx3: {range: [0.7, 0.8], reason: "running-tire wheelbase 1.4-1.6 m"}
  vehicle.geometry.Lz6: {range: [0.50, 0.55], reason: "bogie COG at running-axle height, 0.50-0.55 m (reference/parameters.md)"}
loss: linear
max_evaluations: 5
tolerance: 0.01
targets:
  - {max_speed: {radius: 50, cant: 0.03, preload: 13000}, value: 9.15, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 50, cant: 0.05, preload: 13000}, value: 9.7, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 50, cant: 0.08, preload: 13000}, value: 10.42, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 50, cant: 0.12, preload: 13000}, value: 11.3, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 100, cant: 0.03, preload: 13000}, value: 12.6, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 100, cant: 0.05, preload: 13000}, value: 13.4, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 100, cant: 0.08, preload: 13000}, value: 14.45, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 100, cant: 0.12, preload: 13000}, value: 15.75, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 150, cant: 0.03, preload: 13000}, value: 15.4, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 150, cant: 0.05, preload: 13000}, value: 16.35, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 150, cant: 0.08, preload: 13000}, value: 17.65, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 150, cant: 0.12, preload: 13000}, value: 19.22, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 200, cant: 0.03, preload: 13000}, value: 17.8, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 200, cant: 0.05, preload: 13000}, value: 18.85, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 200, cant: 0.08, preload: 13000}, value: 20.35, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 200, cant: 0.12, preload: 13000}, value: 22.19, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 300, cant: 0.03, preload: 13000}, value: 21.6, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 300, cant: 0.05, preload: 13000}, value: 23.0, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 300, cant: 0.08, preload: 13000}, value: 24.95, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
  - {max_speed: {radius: 300, cant: 0.12, preload: 13000}, value: 27.2, unit: m/s, source: "thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16)"}
