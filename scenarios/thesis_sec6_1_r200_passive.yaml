# Thesis Sec. 6.1 (co-simulation, curving): 100 m straight, 30 m transition, 300 m circle,
# 30 m transition, 100 m straight; here the 200 m radius of the thesis's radius sweep
# (60-300 m, Fig. 6.4) with 5 % cant, at a constant 15 m/s, ISO 8608 roughness, no wind.
#
# The thesis prescribes different roughness levels for the left and right tires but does not
# give them; both sides carry the Sec. 2.3 levels (running 3e-6, guide 1.5e-6, stabilizing
# 2e-6 m^3/cycle at n0 = 0.1 cycles/m), and every surface gets its own random phases.
# This is the thesis's route as it ran it, and it departs from the design rules at 54 km/h:
# eq. 2.15 asks for 56 m of transition (30 m given) and eq. 2.18 for 11.5 % cant (5 % given).
# Loading it therefore warns (track.strict is false). The thesis runs BLF and QLF control
# here; this file is the passive baseline (thesis_sec6_1_r200_blf.yaml is the BLF case, and
# scenarios/sweeps/thesis_table_6_1.yaml runs all four controllers).
name: thesis_sec6_1_r200_passive
description: >-
  Thesis Sec. 6.1 curving route with a 300 m circle of R 200 m, 5 % cant, 15 m/s,
  ISO 8608 roughness per side, passive dampers.
model: full
speed: 15.0                # m/s
track:
  segments:
    - {type: straight, length: 100}
    - {type: transition, length: 30}
    - {type: circular, length: 300, radius: 200, cant: 0.05, hand: right}
    - {type: transition, length: 30}
    - {type: straight, length: 100}
  strict: false            # the thesis's route breaks eq. 2.15 and 2.18: warn, do not fail
roughness:
  running:     {psd: iso8608, left: 3.0e-6, right: 3.0e-6}    # m^3/cycle
  guide:       {psd: iso8608, left: 1.5e-6, right: 1.5e-6}
  stabilizing: {psd: iso8608, left: 2.0e-6, right: 2.0e-6}
  band: [0.01, 10.0]       # cycles/m
wind: {speed: 0.0}
tires: {running: fiala, guide: linear, stabilizing: linear}
preload: 9750              # N, thesis Table 2.4
controller: {name: passive}
sensors: {rate: 1000, noise: none}
physics_step: 0.001        # s
duration: to_end
seed: 1
