"""The metric reference: name, unit, key, models, definition."""

from __future__ import annotations

from typing import NamedTuple


class Metric(NamedTuple):
    """One row of the metric reference."""

    name: str
    unit: str
    per: str  # "" for a scalar, "wheel" or "damper" for a dict keyed by that
    models: str  # F full, R reduced, Q quarter car
    definition: str


_V = ("the car body's vertical acceleration: F `car_body/accel_centre/track_z` - g "
      "(floor-centre specific force along the canted track frame's z axis less the "
      "9.81 m/s^2 it reads at rest on level track; not mean-removed, so it keeps the "
      "quasi-static part on canted curves); Q `sprung/acceleration`")
_L = ("`car_body/accel_centre/track_y`, the floor-centre specific force along the canted "
      "track frame's y axis (unbalanced acceleration plus dynamics)")
_R = ("d^2/dt^2 of `car_body/roll` (roll relative to the track plane), quintic "
      "Savitzky-Golay over 0.05 s (within 1 % to 10 Hz); the track's own cant acceleration, "
      "zero inside every segment, is left out")
_Y = ("(`car_body/accel_front/y` - `car_body/accel_rear/y`) / (Lx1 + Lx2), car-body axes: "
      "the absolute yaw angular acceleration")

METRICS = (
    Metric("body_vertical_accel_rms", "m/s^2", "", "F, Q", f"RMS (eq. 4.11) of {_V}"),
    Metric("body_vertical_accel_ptp", "m/s^2", "", "F, Q",
           "Peak to peak (global max - global min, Table 4.1) of the same signal"),
    Metric("body_lateral_accel_rms", "m/s^2", "", "F", f"RMS of {_L}"),
    Metric("body_lateral_accel_ptp", "m/s^2", "", "F", "Peak to peak of the same signal"),
    Metric("body_roll_accel_rms", "rad/s^2", "", "F, R", f"RMS of {_R}"),
    Metric("body_roll_accel_ptp", "rad/s^2", "", "F, R", "Peak to peak of the same signal"),
    Metric("body_yaw_accel_rms", "rad/s^2", "", "F", f"RMS of {_Y}"),
    Metric("body_yaw_accel_ptp", "rad/s^2", "", "F", "Peak to peak of the same signal"),
    Metric("unsprung_vertical_accel_rms", "m/s^2", "", "Q",
           "RMS of `unsprung/acceleration`, the wheel's vertical acceleration (Table 5.2, 5.3 "
           "RMS x3'')"),
    Metric("unsprung_vertical_accel_ptp", "m/s^2", "", "Q", "Peak to peak of the same signal"),
    Metric("comfort_vertical_wk", "m/s^2", "", "F, Q",
           "ISO 2631-1 frequency-weighted RMS (eq. 4.12, Table 4.2, Fig. 5.11): W_k of the "
           "vertical acceleration above; the whole run is filtered, then the region's "
           "samples are taken"),
    Metric("comfort_lateral_wd", "m/s^2", "", "F",
           "The same with W_d of the lateral acceleration above"),
    Metric("front_bogie_lateral_ptp", "m", "", "F, R",
           "Peak to peak of `bogie_front/lateral`, the bogie's lateral offset in the canted "
           "track frame (Table 6.1, Fig. 6.4, 6.13)"),
    Metric("rear_bogie_lateral_ptp", "m", "", "F, R", "The same of `bogie_rear/lateral`"),
    Metric("body_lateral_ptp", "m", "", "F, R",
           "Peak to peak of `car_body/lateral` (Fig. 6.5)"),
    Metric("body_roll_ptp", "rad", "", "F, R",
           "Peak to peak of `car_body/roll`, relative to the track plane (Fig. 6.6, 6.12)"),
    Metric("stab_tire_min_deflection", "m", "wheel", "F",
           "Minimum of `tire/<wheel>/deflection` (radial compression, preload included) "
           "per stabilizing tire (Fig. 6.7)"),
    Metric("stab_tire_contact_loss_s", "s", "wheel", "F",
           "Time with zero normal force (`normal_force` <= 0) per stabilizing tire: the "
           "number of such samples times the sample period"),
    Metric("running_tire_slip_angle_peak", "rad", "wheel", "F",
           "max abs(`tire/<wheel>/slip_angle`) per running tire (Fig. 6.14)"),
    Metric("running_tire_vertical_force_peak", "N", "wheel", "F",
           "max `tire/<wheel>/normal_force` per running tire (Fig. 4.9)"),
    Metric("suspension_travel_ptp", "m", "damper", "F, R, Q",
           "Peak to peak of `damper/<name>/stroke` (Q: `suspension/travel`, key "
           "`quarter_car`)"),
    Metric("nsd_ptp", "-", "damper", "F, R, Q",
           "Normalised suspension deflection, peak to peak (Table 5.2, 5.3): "
           "suspension_travel_ptp / travel limit; limit Q 17.5 mm (BLF barrier m1, Table "
           "5.5), F and R 25 mm (estimate: the thesis's MR damper working space +-25 mm, "
           "Fig. 4.12); `travel_limit=` overrides"),
    Metric("dlc", "-", "wheel", "F, Q",
           "Dynamic load coefficient (Table 5.2): std of the tire's vertical force over its "
           "static load. Q: std(`tire/dynamic_force`) / ((m_s + m_u) g), key `quarter_car`; "
           "F: std / mean of `normal_force` per running tire (the region's mean stands for "
           "the static load, so over a whole route the curving load transfer counts too)"),
    Metric("damper_energy_j", "J", "damper", "F, Q",
           "Electrical energy W = integral of v i dt (eq. 5.1, Table 5.4): trapezoidal "
           "integral of `damper/<name>/power` over the intervals inside the region"),
    Metric("unbalanced_accel_peak", "m/s^2", "", "F, R",
           "max abs(V^2 kappa cos(theta) + g sin(theta)) (eq. 2.58, exact form; magnitude "
           "V^2 / R cos(theta) - g sin(theta)), kappa and signed cant theta of the guideway "
           "at `car_body/station`, V = `speed`; needs the guideway; samples off the route "
           "are skipped"),
)


def metrics_reference() -> str:
    """The metric reference as a Markdown table (for the README).

    Returns
    -------
    str
        One row per metric: name, unit, key of a per-wheel or per-damper dict, the models
        that have it (F full, R reduced, Q quarter car) and its definition.
    """
    lines = ["| metric | unit | per | models | definition |", "|---|---|---|---|---|"]
    for m in METRICS:
        lines.append(f"| `{m.name}` | {m.unit} | {m.per or '-'} | {m.models} | {m.definition} |")
    return "\n".join(lines) + "\n"
