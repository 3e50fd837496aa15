# Calibrated by `monorail-sim calibrate` (calibrate_table_2_5, calibrate_table_2_5.yaml) from vehicle.yaml: the entries it moved say so in
# their source, the value and source they replaced in the comment above them. RMS of the targets'
# relative errors: 5.30 %.
# Vehicle parameters of monorail-sim: a Hitachi large-type straddle monorail car on an
# 850 mm beam (Chongqing lines 2/3, Osaka 1000 series family), as in the reference thesis.
#
# The one source of truth for every number of the vehicle: the MuJoCo model
# (mjcf/monorail.xml, written by `python -m monorail_sim.vehicle.mjcf`) and the reduced
# models read this file through monorail_sim.vehicle.params.load_params.
#
# Every entry is {value, unit, source}:
#   - value in SI units (kg, m, s, N, rad); the thesis's t, kN/m, kN s/m are converted.
#   - unit is checked against the schema (a wrong unit is an error, not a conversion).
#   - source is "thesis <where>" or "estimate: <reason>". Estimates fill what the thesis
#     leaves out (longitudinal distances, inertias, tire sizes; mjcf/README.md tells how
#     each was derived); replace them when you have better data.
# Unknown or missing keys and non-positive stiffnesses, masses, inertias or lengths raise.
# Write exponents with a sign and a dot (1.0e+7): YAML 1.1 reads 1e7 as text.
#
# Axes: vehicle frame ISO 8855 (x forward, y left, z up). Heights are above the beam top
# (the running surface), which is also the track centreline the beam cants about.
#
# Heights: the thesis gives the vertical chain bogie COG -> lateral air suspension (Lz2)
# -> car-body COG (Lz1), and bogie COG -> guide tires (Lz3) -> stabilizing tires (Lz4),
# but not where the bogie COG is. The guide tires must run on the beam side, below its
# top: Lz6 - Lz3 + guide width / 2 <= 0, so the bogie COG can sit at most 0.7375 m above
# the beam top; we put it at about running-axle height, Lz6 = 0.53 m. Then
#   bogie COG          0.53   m   (Lz6)
#   suspension plane   0.63   m   (Lz6 + Lz2; air springs, lateral spring, traction link)
#   car-body COG       1.515  m   (Lz6 + Lz2 + Lz1)
#   running-tire axle  0.503  m   (Lz5 = running-tire radius)
#   guide-tire centres -0.3075 m  (Lz6 - Lz3)
#   stab-tire centres  -1.2775 m  (Lz6 - Lz3 - Lz4; the beam is 1.5 m deep)
# A first estimate of the body COG, "about 1.85 m" (an air-spring seat at 0.95 m + Lz1),
# would need the bogie COG at 0.865 m and put the guide-tire centres 0.03 m above the beam
# top: rejected.

# Car body (thesis m11), inertia about its COG.
body:
  mass: {value: 14220.0, unit: kg, source: "thesis Appendix B: m11 = 14.22 t"}
  Ixx: {value: 27000.0, unit: kg m^2, source: "estimate: uniform box 14.8 x 2.9 x 3.74 m, m (w^2 + h^2) / 12 = 2.65e4"}
  Iyy: {value: 280000.0, unit: kg m^2, source: "estimate: uniform box 14.8 x 2.9 x 3.74 m, m (l^2 + h^2) / 12 = 2.76e5"}
  Izz: {value: 270000.0, unit: kg m^2, source: "estimate: uniform box 14.8 x 2.9 x 3.74 m, m (l^2 + w^2) / 12 = 2.70e5"}
  length: {value: 14.8, unit: m, source: "estimate: Osaka 1000 series body shell length (high confidence)"}
  width: {value: 2.9, unit: m, source: "estimate: Osaka 1000 series body width (high confidence)"}
  height: {value: 3.74, unit: m, source: "estimate: Osaka 1000 series body height (high confidence)"}
  side_area: {value: 52.0, unit: m^2, source: "estimate: wind reference area, side: 14.8 m x 3.74 m = 55.4 m^2 less rounded ends and roof"}
  front_area: {value: 10.0, unit: m^2, source: "estimate: wind reference area, front: 2.9 m x 3.74 m = 10.8 m^2 less rounded corners"}

# Bogie assembly (thesis m21 = m22) INCLUDING its ten wheels, inertia about the assembly
# COG. The MJCF gives the wheels their own bodies (tires.*.mass, spin_inertia) and the
# bogie frame the rest, so that each bogie subtree totals exactly these values.
bogie:
  mass: {value: 6200.0, unit: kg, source: "thesis Appendix B: m21 = m22 = 6.20 t"}
  Ixx: {value: 3000.0, unit: kg m^2, source: "estimate: box 2.8 x 2.1 x 1.8 m (4.0e3) reduced for mass concentrated in tires and motors near the axes"}
  Iyy: {value: 4500.0, unit: kg m^2, source: "estimate: box 2.8 x 2.1 x 1.8 m (5.7e3) reduced for mass concentrated in tires and motors"}
  Izz: {value: 5000.0, unit: kg m^2, source: "estimate: box 2.8 x 2.1 x 1.8 m (6.3e3) reduced for mass concentrated in tires and motors"}
  length: {value: 2.8, unit: m, source: "estimate: bogie frame length, guide tires near the frame ends (visual frame members)"}

# Secondary suspension, per element: two vertical air springs per bogie at +-Ly2, one
# lateral air suspension and one traction link per bogie.
suspension:
  K1: {value: 900000.0, unit: N/m, source: "thesis Appendix B: K1 = 900 kN/m, vertical air spring, each"}
  C1: {value: 22800.0, unit: N s/m, source: "thesis Appendix B: C1 = 22.8 kN s/m, vertical air spring, each"}
  K5: {value: 980000.0, unit: N/m, source: "thesis Appendix B: K5 = 980 kN/m, lateral air suspension, one per bogie"}
  C5: {value: 333600.0, unit: N s/m, source: "thesis Appendix B: C5 = 333.6 kN s/m, lateral air suspension"}
  # K6 / C6: horizontal (shear) stiffness of each vertical air spring; the thesis uses it
  # longitudinally (R6, eq. 2.34: pitch eq. 2.41 and yaw eq. 2.42, 2.47) and puts all the
  # lateral stiffness in K5 ("a lateral spring component that represents the lateral
  # stiffness effect of vertical air springs", thesis ch. 6), i.e. 490 kN/m per spring. An
  # isotropic bellows would then have K6 = K5 / 2 = 490 kN/m, but that makes the bogie yaw
  # stiffness 2 K6 Ly2^2 = 0.88 MN m/rad, 43 % of the guide tires' 4 K3 Lx4^2 =
  # 2.03 MN m/rad: at R = 50 m (bogie yaw Lx1 / R = 0.096 rad) the guide tires would be
  # pushed 36 mm, beyond their 30 mm preload, and the car could not take its own minimum
  # curve. Metro air springs have 0.1-0.2 MN/m shear stiffness; 150 kN/m (about 0.3 x K5/2)
  # gives 0.27 MN m/rad and 14 mm at R = 50 m.
  # calibration calibrate_table_2_5 (was 150000 N/m, source 'estimate: air-spring shear stiffness, metro range 0.1-0.2 MN/m, about 0.3 x K5/2; K5/2 = 490 kN/m would block bogie yaw in curves (see comment)')
  K6: {value: 100010.0, unit: N/m, source: "calibrated: thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16), residual 5.3 %"}
  C6: {value: 3800.0, unit: N s/m, source: "estimate: same damping-to-stiffness ratio as the vertical air spring, C1/K1 = 25.3 ms: 0.0253 s x 150 kN/m"}
  # Traction link (body-bogie longitudinal), not in the 15-DOF model.
  K_traction: {value: 10000000.0, unit: N/m, source: "estimate: rubber-bushed traction rod, 5-20 MN/m for metro bogies; 10 MN/m keeps a bogie within 0.7 mm of its pivot at 1 m/s^2 (7.1 kN per link), mode 6.4 Hz, far inside the 1 ms step's limit"}
  C_traction: {value: 50000.0, unit: N s/m, source: "estimate: 10 % of critical damping of a 6200 kg bogie on the link, 0.2 sqrt(K m) = 4.98e4"}

tires:
  preload: {value: 9750.0, unit: N, source: "thesis Table 2.4: 9.75 kN (30 mm pre-compression at K3 = 325 kN/m), guide and stabilizing tires"}
  # The thesis lists cornering (Ky*) and aligning (Ktz) stiffnesses "in kN/m"; eq. 2.43-2.47
  # multiply them by slip angles, so they are force (moment) per radian: N/rad, N m/rad.
  running:
    K2: {value: 509580.0, unit: N/m, source: "thesis Appendix B: K2 = 509.58 kN/m, radial"}
    C2: {value: 13050.0, unit: N s/m, source: "thesis Appendix B: C2 = 13.05 kN s/m, radial"}
    Ky2: {value: 255820.0, unit: N/rad, source: "thesis Appendix B: Ky2 = 255.82 'kN/m', cornering stiffness, force per slip angle in eq. 2.44"}
    Ktz: {value: 25582.0, unit: N m/rad, source: "thesis Appendix B: Ktz = 25.582 'kN/m', aligning stiffness, moment per slip angle in eq. 2.47"}
    Kx: {value: 380000.0, unit: N, source: "estimate: longitudinal slip stiffness (thesis C_x, eq. 2.3-2.4) about 1.5 x Ky2, the usual ratio for radial truck tires; 12 x the static load 32.6 kN"}
    mu: {value: 0.7, unit: "-", source: "estimate: rubber on dry concrete, 0.6-0.8"}
    relaxation_length: {value: 0.5, unit: m, source: "estimate: about one tire radius, the usual order for pneumatic tires"}
    radius: {value: 0.503, unit: m, source: "estimate: 1006 mm running tire of the large-type bogie"}
    width: {value: 0.30, unit: m, source: "estimate: bounded by Ly4 = 0.17 m on an 850 mm beam"}
    mass: {value: 150.0, unit: kg, source: "estimate: truck-size tire 65 kg + steel rim 45 kg + run-flat core 40 kg"}
    spin_inertia: {value: 18.0, unit: kg m^2, source: "estimate: tire 65 kg at radius of gyration 0.42 m + rim 45 kg at 0.25 m + core 40 kg at 0.30 m"}
    armature: {value: 0.0, unit: kg m^2, source: "estimate: drivetrain (motor rotor, gearbox) inertia not modelled; the drive controller holds the speed"}
  # Guide tires: radial = vehicle-lateral; Ky3 ("vertical stiffness" in Appendix B) is the
  # force per slip angle tangential to the beam side, i.e. vehicle-vertical (eq. 2.43).
  guide:
    K3: {value: 325000.0, unit: N/m, source: "thesis Appendix B: K3 = 325 kN/m, radial (vehicle-lateral)"}
    C3: {value: 92750.0, unit: N s/m, source: "thesis Appendix B: C3 = 92.75 kN s/m, radial"}
    Ky3: {value: 55820.0, unit: N/rad, source: "thesis Appendix B: Ky3 = 55.82 'kN/m', tangential (vehicle-vertical) force per slip angle in eq. 2.43"}
    Kx: {value: 84000.0, unit: N, source: "estimate: longitudinal slip stiffness about 1.5 x Ky3, as for the running tire"}
    mu: {value: 0.7, unit: "-", source: "estimate: rubber on dry concrete, 0.6-0.8"}
    relaxation_length: {value: 0.35, unit: m, source: "estimate: about one tire radius"}
    radius: {value: 0.365, unit: m, source: "estimate: 730 mm guide tire"}
    width: {value: 0.20, unit: m, source: "estimate: guide tire tread width (low confidence)"}
    mass: {value: 50.0, unit: kg, source: "estimate: light-truck-size tire 25 kg + rim and hub 25 kg"}
    spin_inertia: {value: 3.0, unit: kg m^2, source: "estimate: tire 25 kg at radius of gyration 0.30 m + rim 25 kg at 0.18 m"}
    armature: {value: 0.0, unit: kg m^2, source: "estimate: free-rolling idler, no drivetrain"}
    rated_load: {value: 21400.0, unit: N, source: "estimate: load capacity of a 7.50R15 heavy-duty radial (about 770 mm, the nearest size to the 730 mm tire), load index 135 = 2180 kg = 21.4 kN single fitment (low confidence: no monorail guide-tire rating found); 2.2 x the 9.75 kN preload"}
  stabilizing:
    K4: {value: 325000.0, unit: N/m, source: "thesis Appendix B: K4 = 325 kN/m, radial (vehicle-lateral)"}
    C4: {value: 92750.0, unit: N s/m, source: "thesis Appendix B: C4 = 92.75 kN s/m, radial"}
    Ky4: {value: 55820.0, unit: N/rad, source: "thesis Appendix B: Ky4 = 55.82 'kN/m', tangential (vehicle-vertical) force per slip angle in eq. 2.43"}
    Kx: {value: 84000.0, unit: N, source: "estimate: longitudinal slip stiffness about 1.5 x Ky4, as for the running tire"}
    mu: {value: 0.7, unit: "-", source: "estimate: rubber on dry concrete, 0.6-0.8"}
    relaxation_length: {value: 0.35, unit: m, source: "estimate: about one tire radius"}
    radius: {value: 0.365, unit: m, source: "estimate: 730 mm stabilizing tire, same as the guide tire"}
    width: {value: 0.20, unit: m, source: "estimate: same as the guide tire (low confidence)"}
    mass: {value: 50.0, unit: kg, source: "estimate: same as the guide tire"}
    spin_inertia: {value: 3.0, unit: kg m^2, source: "estimate: same as the guide tire"}
    armature: {value: 0.0, unit: kg m^2, source: "estimate: free-rolling idler, no drivetrain"}
    rated_load: {value: 21400.0, unit: N, source: "estimate: same tire as the guide tire (7.50R15, load index 135, 21.4 kN; low confidence)"}

# Distances named as in thesis Sec. 2.4 (eq. 2.29-2.47), then beam, floor and the
# installed lengths of the suspension elements. See the height chain at the top.
geometry:
  Lx1: {value: 4.8, unit: m, source: "estimate: car-body COG to front bogie centre; bogie centres 9.6 m apart (Chongqing literature)"}
  Lx2: {value: 4.8, unit: m, source: "estimate: car-body COG to rear bogie centre; bogie centres 9.6 m apart"}
  # calibration calibrate_table_2_5 (was 0.75 m, source 'estimate: half the running-tire wheelbase of 1.5 m')
  Lx3: {value: 0.70002, unit: m, source: "calibrated: thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16), residual 5.3 %"}
  # calibration calibrate_table_2_5 (was 1.25 m, source 'estimate: guide tires near the bogie frame ends, outside the running axles (low confidence)')
  Lx4: {value: 1.4, unit: m, source: "calibrated: thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16), residual 5.3 %"}
  Ly1: {value: 0.425, unit: m, source: "estimate: lateral arm of the guide and stabilizing tire contacts = half the beam width (must equal beam_width / 2)"}
  Ly2: {value: 0.949, unit: m, source: "thesis Appendix B: Ly2 = 0.949 m, half spacing of the vertical air springs"}
  Ly4: {value: 0.17, unit: m, source: "thesis Appendix B: Ly4 = 0.17 m, half spacing of the running tires"}
  Lz1: {value: 0.885, unit: m, source: "thesis Appendix B: Lz1 = 0.885 m, car-body COG above the lateral air suspension"}
  Lz2: {value: 0.1, unit: m, source: "thesis Appendix B: Lz2 = 0.1 m, lateral air suspension above the bogie COG"}
  Lz3: {value: 0.8375, unit: m, source: "thesis Appendix B: Lz3 = 0.8375 m, guide tires below the bogie COG"}
  Lz4: {value: 0.97, unit: m, source: "thesis Appendix B: Lz4 = 0.97 m, stabilizing tires below the guide tires"}
  Lz5: {value: 0.503, unit: m, source: "estimate: running-tire axle above the running surface (eq. 2.35) = running-tire radius, tires just touching (must equal tires.running.radius)"}
  # calibration calibrate_table_2_5 (was 0.53 m, source 'estimate: bogie COG above the running surface (H_cog2i, eq. 2.35, 2.45), about running-axle height (0.50-0.55 m); it must be at most 0.7375 m for the guide tires to run on the beam side')
  Lz6: {value: 0.5, unit: m, source: "calibrated: thesis Table 2.5, UM column, 13 kN preload (quoted in issue 16), residual 5.3 %"}
  beam_width: {value: 0.85, unit: m, source: "thesis Sec. 6.2: the guideway beam 'has a width of 850 mm' (the Hitachi large-type beam, 850 x 1500 mm)"}
  beam_depth: {value: 1.5, unit: m, source: "estimate: Hitachi large-type beam 850 x 1500 mm"}
  floor_height: {value: 1.15, unit: m, source: "estimate: car floor above the running-tire tops (1.006 m) plus 0.15 m of floor structure; accelerometer sites"}
  air_spring_height: {value: 0.25, unit: m, source: "estimate: working height of a metro air spring (0.2-0.3 m), centred on the suspension plane"}
  lateral_spring_length: {value: 0.3, unit: m, source: "estimate: installed length of the lateral air suspension, along y through the bogie centre"}
  traction_link_length: {value: 0.6, unit: m, source: "estimate: traction rod length of a metro bogie (0.5-0.7 m), along x through the bogie centre"}

# MR damper placement only (the damper model comes later). Per bogie, thesis eq. 2.50:
# vertical right, lateral middle, vertical left; next to the air suspensions (Sec. 2.4),
# over the bogie centre (eq. 2.41, 2.42 use the arms Lx1, Lx2), midpoints in the
# suspension plane (the lateral damper acts Lz1 below the body COG, eq. 2.40).
mr_dampers:
  a: {value: 0.6, unit: m, source: "estimate: lateral arm of the right vertical dampers (eq. 2.40), inboard of the air springs (Ly2 = 0.949 m) so the damper clears a 0.6-0.7 m bellows"}
  b: {value: 0.6, unit: m, source: "estimate: lateral arm of the left vertical dampers (eq. 2.40), symmetric with a"}
  vertical_length: {value: 0.45, unit: m, source: "estimate: mid-stroke installed length of a mid-size vertical MR damper"}
  lateral_length: {value: 0.5, unit: m, source: "estimate: mid-stroke installed length of a rail lateral damper (0.4-0.5 m)"}

# Drive: the speed controller that holds the scenario speed (the thesis assumes a constant
# speed; UM's drive is a controller of the same kind).
drive:
  speed_gain: {value: 4.0, unit: 1/s, source: "estimate: PI with both closed-loop poles at -2 rad/s (critically damped, 0.3 Hz), well below the 1-3 Hz suspension modes"}
  speed_integral_gain: {value: 4.0, unit: 1/s^2, source: "estimate: PI with both closed-loop poles at -2 rad/s (s^2 + 4 s + 4)"}
