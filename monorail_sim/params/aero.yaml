# Aerodynamic coefficients of the car body over the yaw angle beta (thesis eq. 6.1),
# read by monorail_sim.wind.load_aero_table.
#
#   F_i = 1/2 rho V_rel^2 A_i C_i(beta)          i = x, y, z
#   M_i = 1/2 rho V_rel^2 A_i L C_ai(beta)       about the car-body COG
#
# V_rel is the air velocity relative to the car body (wind velocity - body velocity, in
# car-body axes), beta the yaw angle of the relative wind: the direction it comes FROM,
# measured from the car's x axis, 0 = head-on, 90 = from the left, in [0, 180].
#
# THE SHIPPED TABLE HAS ONE ROW. The thesis (Table 6.2, taken from EN 14067-6:2010) gives
# the coefficients at beta = 40 deg only, so that row is used unchanged at every yaw angle,
# and monorail_sim.wind warns (once per run, naming this file and the angle) when the
# actual beta is more than tolerance_deg outside the table's range. Other angles need
# your own data (wind-tunnel or CFD curves for your vehicle): add rows, beta_deg strictly
# increasing in [0, 180]; the coefficients are interpolated linearly between rows and held
# at the end rows outside them. No curve over beta is invented here.
# What that costs: a car at 15 m/s in a 1 m/s crosswind sees beta = 3.8 deg, yet gets the
# full 40-deg side force, lift and moments of V_rel^2 = 226 m^2/s^2; a measured Cy(beta)
# falls to 0 at beta = 0, so loads this large mean only that the table lacks the angle.
#
# Axes and signs (ISO 8855 car-body axes: x forward, y left, z up). Every row is for a
# relative wind from the LEFT (beta > 0); a wind from the right uses the mirror image of
# the left-right symmetric car body: Cy, Cax, Caz change sign, Cx, Cz, Cay do not.
#   Cx  drag, positive REARWARD:           F_x = -q A Cx
#   Cy  side force along +y:               F_y =  q A Cy    (-6.368: pushed to -y, leeward)
#   Cz  lift along +z:                     F_z =  q A Cz    (+6.806: lifted)
#   Cax roll moment about +x:              M_x =  q A L Cax (+3.773: rolls to leeward, -y)
#   Cay pitch moment about +y:             M_y =  q A L Cay (+3.443: nose down)
#   Caz yaw moment about +z:               M_z =  q A L Caz (+4.840: nose to windward, +y)
# with q = 1/2 rho V_rel^2. Table 6.2's signs read this way are the physical ones for a
# wind from the left: side force leeward, lift up, roll to leeward. Its pitch (nose down)
# and yaw (nose windward) are what a load centred behind the COG gives; the thesis has no
# figure to check them against, so they are used as printed.
#
# Reference area and length: the thesis pairs "A_{x,y}" with the coefficients and writes L
# for the moments without defining either; Table 6.2 comes from EN 14067-6:2010, which
# normalises every coefficient with a fixed reference area of 10 m^2 and length of 3 m.
# We use that normalisation. Reason: on the car's own side area (52 m^2) a side-force
# coefficient of 6.4 would be four to five times what rail car bodies show at 40 deg of
# yaw (about 1-1.5 on the side area), while 6.4 x 10 / 52 = 1.2 is in that range; the same
# holds for lift. (With the side area and body length the loads would be 5x the forces and
# 25x the moments: 50 kN of side force and 38 % of the body's weight as lift at 15 m/s.)
# EN 14067-6 takes moments about a point at rail level; the thesis applies them about the
# body; we apply them about the car body's COM, as the thesis does.

source: "thesis Sec. 6.2, eq. 6.1 and Table 6.2 (coefficients taken from EN 14067-6:2010)"

air_density: {value: 1.2, unit: kg/m^3, source: "thesis Sec. 6.2: rho = 1.2 kg/m^3"}

reference:
  area:
    Cx: {value: 10.0, unit: m^2, source: "literature: EN 14067-6:2010 reference area (the normalisation of Table 6.2, see above)"}
    Cy: {value: 10.0, unit: m^2, source: "literature: EN 14067-6:2010 reference area"}
    Cz: {value: 10.0, unit: m^2, source: "literature: EN 14067-6:2010 reference area"}
    Cax: {value: 10.0, unit: m^2, source: "literature: EN 14067-6:2010 reference area"}
    Cay: {value: 10.0, unit: m^2, source: "literature: EN 14067-6:2010 reference area"}
    Caz: {value: 10.0, unit: m^2, source: "literature: EN 14067-6:2010 reference area"}
  length: {value: 3.0, unit: m, source: "literature: EN 14067-6:2010 reference length"}

# Warn when |beta| leaves [first row - tolerance, last row + tolerance].
tolerance_deg: {value: 5.0, unit: deg, source: "estimate: coefficients of a rail car body change by roughly 10-20 % over 5 deg of yaw near 40 deg"}

# EN 14067-6 'Chinese hat' gust: exponential flanks exp(-decay |tau|), tau = -1 at the
# gust's start, 0 at its peak, +1 at its end (see monorail_sim.wind.chinese_hat).
gust_shape:
  chinese_hat_decay: {value: 3.0, unit: "-", source: "estimate: the untruncated exponential flank has fallen to exp(-3) = 5 % of the gust increment at the gust's ends, so the end correction is small"}

coefficients:
  # thesis Table 6.2 (EN 14067-6:2010), the only row the thesis gives
  - {beta_deg: 40.0, Cx: 0.200, Cy: -6.368, Cz: 6.806, Cax: 3.773, Cay: 3.443, Caz: 4.840}
