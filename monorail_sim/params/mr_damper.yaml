# MR damper parameters of monorail-sim: the six semi-active dampers next to the secondary
# suspension (thesis eq. 2.50: front vertical right, front lateral, front vertical left,
# then the rear ones), all of one type.
#
# Read by monorail_sim.dampers.params.load_params (strict: an unknown or missing key, a
# wrong unit or a missing source raises, naming the file, line and key).
# Every entry is {value, unit, source}, SI units; source "thesis <where>",
# "literature: <reference>" or "estimate: <reason>".
# Write exponents with a sign and a dot (1.0e+6): YAML 1.1 reads 1e6 as text.
#
# The coefficients below are the PUBLISHED ones (a laboratory damper); the simulated damper
# multiplies every force coefficient of the model in use by force_scale.
#
# Force scale: why 10
# -------------------
# The Table 2.1 damper is a lab damper. At steady velocity (z = sign(x_dot) / a0, thesis
# eq. 2.6-2.7) its force is (sigma_a + sigma_0 v) / a0 + (sigma_2 + sigma_b v) x_dot:
#                   0 V        2 V
#   0.1 m/s       122.5 N    642.6 N
#   0.3 m/s       353.1 N    999.3 N
# A damper beside the monorail's secondary suspension must add damping of the order of the
# suspension's own:
#   - vertical air spring C1 = 22.8 kN s/m (thesis Appendix B) gives 2.3 kN at 0.1 m/s; the
#     lab damper's viscous part at 2 V, sigma_2 + 2 sigma_b = 1783 N s/m, reaches C1 at a
#     scale of 12.8;
#   - lateral air suspension C5 = 333.6 kN s/m gives 33 kN at 0.1 m/s; a x10 damper adds
#     6.4 kN there (19 %): meaningful, the thesis doubles the dampers for it (Sec. 4.1);
#   - the thesis says a mid-size MR damper supplies the force (Sec. 6.1), i.e. peak forces
#     of the order of 10 kN at the 0.2-0.3 m/s of suspension strokes: x10 gives 8.2 kN at
#     0.2 m/s and 10.0 kN at 0.3 m/s, 2 V.
# The thesis's own nominal actuator model, eq. 3.3, also carries a factor 10 in front of
# its gain (G_m = 10 * 1360 / (0.001 s + 1)), though the thesis does not say why.
# We take 10 (round, between the two criteria). Scaling every force coefficient by one
# factor scales the force by it and leaves z (and the Bouc-Wen y, z) and the loop shape
# unchanged: a0 is not scaled. The simulated (x10) LuGre damper then gives
#                   0 V        2 V
#   0.1 m/s      1224.7 N   6426.2 N     (equivalent damping 12.2 / 64.3 kN s/m)
#   0.3 m/s      3531.3 N   9992.8 N     (11.8 / 33.3 kN s/m)
# (tests/test_dampers.py checks these numbers against the model.) The x10 Bouc-Wen damper
# (Spencer's prototype is stronger than the Table 2.1 damper) gives a tension of
# 2.9 / 11.4 kN at 0.1 m/s and 6.8 / 16.7 kN at 0.3 m/s (0 / 2 V) at the end of a 20 mm
# stroke from rest (including the accumulator's -0.7 kN).

v_max: {value: 2.0, unit: V, source: "thesis Table 5.5: V_max = 2 (largest damper voltage of the semi-active controllers)"}
force_scale: {value: 10.0, unit: "-", source: "estimate: mid-size monorail damper from the Table 2.1 lab damper: peak 10.0 kN at 0.3 m/s and 2 V; field-on viscous part 17.8 kN s/m ~ C1 = 22.8 kN s/m (see the comment above)"}

# Coil of the damper's electromagnet, L di/dt = v - R i, driven by the clipped command v.
# Power P = v i (thesis eq. 5.1), energy its exact integral. The electrical side is NOT
# scaled with the force: it is the thesis's 0-2 V driver and coil, so that energies compare
# with Table 5.4 (1.5 V held: 0.45 W; Table 5.4's passive 15.6 J in the random stage would
# be 35 s of it). A real 10 kN damper draws several watts: lower R to model one
# (P = v^2 / R at a given voltage).
coil:
  resistance: {value: 5.0, unit: ohm, source: "estimate: coil resistance of the Lord RD-8040 / RD-1005 class of MR dampers, 5 ohm at 25 C (7 ohm at 71 C), quoted from memory"}
  inductance: {value: 0.005, unit: H, source: "estimate: L / R = 1 ms, equal to the thesis's identified voltage-to-force lag (eq. 3.3): the field cannot build faster than the coil current"}

# Modified LuGre model, thesis eq. 2.6-2.7, identified on the lab damper (Table 2.1).
lugre:
  sigma_a: {value: 10000.0, unit: N/m, source: "thesis Table 2.1: sigma_a = 10000 N/m, stiffness of z"}
  sigma_0: {value: 320000.0, unit: N/(m V), source: "thesis Table 2.1: sigma_0 = 320000 N/(m V), stiffness of z influenced by v"}
  sigma_1: {value: 3.21, unit: N s/m, source: "thesis Table 2.1: sigma_1 = 3.21 N s/m, damping of z"}
  sigma_2: {value: 1153.3, unit: N s/m, source: "thesis Table 2.1: sigma_2 = 1153.3 N s/m, viscous damping"}
  sigma_b: {value: 315.0, unit: N s/(m V), source: "thesis Table 2.1: sigma_b = 315 N s/(m V), viscous damping influenced by v"}
  # Table 2.1 prints the unit of a0 as V/N; eq. 2.7 makes it 1/m (a0 |x_dot| z is a
  # velocity, and sigma_a z a force with sigma_a in N/m, so z is in m). |z| <= 1/a0 = 0.714 mm.
  a0: {value: 1400.0, unit: 1/m, source: "thesis Table 2.1: a0 = 1400 (printed 'V/N'; 1/m by eq. 2.7)"}
  # Eq. 3.3, G_m(s) = N / (D s + 1) = 10 * 1360 / (0.001 s + 1), is the thesis's linear
  # voltage-to-force model of the damper: a first-order lag of D = 1 ms between the voltage
  # command and the force it sets. In the nonlinear model the lag belongs on the voltage
  # (the field builds with the coil current), not on the whole force: the viscous,
  # velocity-driven part of eq. 2.6 acts at once. So v in eq. 2.6 is the command passed
  # through 1 / (D s + 1), discretised exactly for a held command.
  lag_time_constant: {value: 0.001, unit: s, source: "thesis eq. 3.3: D = 0.001 s, first-order voltage-to-force lag"}

# Modified Bouc-Wen model of Spencer, Dyke, Sain and Carlson (1997), "Phenomenological model
# for magnetorheological dampers", J. Eng. Mech. 123(3), 230-238, Table 1 (their prototype
# damper, 0-2.25 V), converted from N, cm to SI. QUOTED FROM MEMORY (the values that are
# reproduced throughout the MR-damper literature), not checked against the paper here.
# Used with the same force_scale and the v_max above.
bouc_wen:
  alpha_a: {value: 14000.0, unit: N/m, source: "literature: Spencer et al. 1997 Table 1, alpha_a = 140 N/cm (from memory)"}
  alpha_b: {value: 69500.0, unit: N/(m V), source: "literature: Spencer et al. 1997 Table 1, alpha_b = 695 N/(cm V) (from memory)"}
  c0a: {value: 2100.0, unit: N s/m, source: "literature: Spencer et al. 1997 Table 1, c0a = 21.0 N s/cm (from memory)"}
  c0b: {value: 350.0, unit: N s/(m V), source: "literature: Spencer et al. 1997 Table 1, c0b = 3.50 N s/(cm V) (from memory)"}
  c1a: {value: 28300.0, unit: N s/m, source: "literature: Spencer et al. 1997 Table 1, c1a = 283 N s/cm (from memory)"}
  c1b: {value: 295.0, unit: N s/(m V), source: "literature: Spencer et al. 1997 Table 1, c1b = 2.95 N s/(cm V) (from memory)"}
  k0: {value: 4690.0, unit: N/m, source: "literature: Spencer et al. 1997 Table 1, k0 = 46.9 N/cm (from memory)"}
  # The accumulator: k1 (x - x0) is a static tension of -k1 x0 = -71.5 N (x1 scale), i.e. the
  # gas pushes the rod out with 715 N in the x10 damper at zero stroke.
  k1: {value: 500.0, unit: N/m, source: "literature: Spencer et al. 1997 Table 1, k1 = 5.00 N/cm (from memory)"}
  x0: {value: 0.143, unit: m, source: "literature: Spencer et al. 1997 Table 1, x0 = 14.3 cm (from memory)"}
  gamma: {value: 3.63e+6, unit: 1/m^n, source: "literature: Spencer et al. 1997 Table 1, gamma = 363 cm^-2 (from memory)"}
  beta: {value: 3.63e+6, unit: 1/m^n, source: "literature: Spencer et al. 1997 Table 1, beta = 363 cm^-2 (from memory)"}
  A: {value: 301.0, unit: "-", source: "literature: Spencer et al. 1997 Table 1, A = 301 (from memory)"}
  n: {value: 2.0, unit: "-", source: "literature: Spencer et al. 1997 Table 1, n = 2 (from memory)"}
  eta: {value: 190.0, unit: 1/s, source: "literature: Spencer et al. 1997 Table 1, eta = 190 s^-1, first-order filter u_dot = -eta (u - v) (from memory)"}
