"""The values the thesis prints, as data (``reference/thesis.txt``).

Every entry is copied from the thesis's own tables: table id, row, column, value, unit.
Cells the thesis marks "[withheld ...]" are absent (Table 2.5, Table 6.1 and the values
behind Fig. 6.13): our value stands alone there, marked ``withheld``. Figures whose values
the thesis draws but does not print (Fig. 5.11-5.13, 6.4, 6.12) are marked ``not
printed``. Tables of runs that match no thesis study are marked ``none``.

Column naming of the thesis: in chapter 5 "Passive" is the MR damper at a constant 1.5 V
(our ``constant``, voltage 1.5) and "Uncontrolled" the damper removed (our
``uncontrolled``); in chapters 4 and 6 "Passive" is our ``passive`` (0 V) and "Adaptive"
the QLF-based adaptive controller (our ``qlf``).
"""

from __future__ import annotations

from typing import NamedTuple


class ThesisValue(NamedTuple):
    """One printed cell of a thesis table."""

    table: str   # "4.1", "5.2", ...
    row: str     # row key (see the table builders in monorail_sim.report.studies)
    column: str  # column key
    value: float
    unit: str


# Availability of the thesis's numbers per table or figure id.
PRINTED = "printed"
WITHHELD = "withheld"
NOT_PRINTED = "not printed"
# A table of our own runs that reproduces nothing of the thesis.
NO_THESIS = "none"
AVAILABILITY = {
    "2.5": WITHHELD, "4.1": PRINTED, "4.2": PRINTED, "4.3": PRINTED, "5.2": PRINTED,
    "5.3": PRINTED, "5.4": PRINTED, "5.11": NOT_PRINTED, "5.12": NOT_PRINTED,
    "5.13": NOT_PRINTED, "6.1": WITHHELD, "6.4": NOT_PRINTED, "6.12": NOT_PRINTED,
    "6.13": WITHHELD,
}

_MS2, _RADS2, _PCT = "m/s^2", "rad/s^2", "%"


def _table(table: str, rows: dict[str, tuple[str, dict[str, float]]]) -> list[ThesisValue]:
    return [ThesisValue(table, row, column, value, unit)
            for row, (unit, cells) in rows.items() for column, value in cells.items()]


def _cols(columns: tuple[str, ...], values: tuple[float, ...]) -> dict[str, float]:
    return dict(zip(columns, values, strict=True))


# Table 4.1 (thesis l. 906): RMS and peak to peak body accelerations on the Sec. 4.1 route.
_T41 = tuple(f"{kind}/{c}" for kind in ("rms", "ptp") for c in ("passive", "hinf", "adaptive"))
TABLE_4_1 = _table("4.1", {
    "vertical": (_MS2, _cols(_T41, (0.014, 0.011, 0.019, 0.112, 0.149, 0.377))),
    "lateral": (_MS2, _cols(_T41, (0.195, 0.152, 0.142, 3.933, 3.921, 4.058))),
    "roll": (_RADS2, _cols(_T41, (0.173, 0.123, 0.113, 1.563, 1.524, 1.306))),
    "yaw": (_RADS2, _cols(_T41, (0.014, 0.014, 0.014, 0.221, 0.215, 0.247))),
    "reduction_vertical": (_PCT, _cols(_T41, (49.47, 79.66, 6.036, 32.88, -0.83, -60.60))),
    "reduction_lateral": (_PCT, _cols(_T41, (34.09, 73.23, 85.04, 0.57, 0.88, -2.54))),
    "reduction_roll": (_PCT, _cols(_T41, (41.13, 97.87, 115.47, 7.32, 10.06, 28.50))),
    "reduction_yaw": (_PCT, _cols(_T41, (2.27, 2.32, 2.52, 2.43, 4.86, -8.45))),
})

# Table 4.2 (thesis l. 952): ISO 2631-1 weighted RMS comfort values.
_T42 = ("uncontrolled", "passive", "hinf", "adaptive")
TABLE_4_2 = _table("4.2", {
    "vertical": (_MS2, _cols(_T42, (0.0085, 0.0058, 0.0055, 0.0081))),
    "lateral": (_MS2, _cols(_T42, (0.1951, 0.1466, 0.1141, 0.1032))),
})

# Table 4.3 (thesis l. 1155): RMS body accelerations on the Sec. 4.2.1 rough route.
_T43 = ("hinf_position", "hinf_acc", "qlf", "blf")
TABLE_4_3 = _table("4.3", {
    "vertical": (_MS2, _cols(_T43, (0.0375, 0.0361, 0.0459, 0.0462))),
    "lateral": (_MS2, _cols(_T43, (0.0656, 0.0586, 0.0880, 0.0586))),
    "reduction_vertical": (_PCT, _cols(_T43, (30.203, 35.537, 6.589, 5.842))),
    "reduction_lateral": (_PCT, _cols(_T43, (48.294, 65.977, 10.564, 66.137))),
})

# Table 5.2 (thesis l. 1241): quarter-car rig, random stage.
_T5 = ("uncontrolled", "passive", "qlf", "blf")
TABLE_5_2 = _table("5.2", {
    "sprung_accel_rms": (_MS2, _cols(_T5, (1.0306, 1.1513, 0.7353, 0.6423))),
    "unsprung_accel_rms": (_MS2, _cols(_T5, (11.771, 2.3842, 2.4360, 2.3206))),
    "nsd_ptp": ("-", _cols(_T5, (1.3799, 0.1207, 0.2723, 0.2010))),
    "dlc": ("-", _cols(_T5, (0.1941, 0.1186, 0.0836, 0.0757))),
})

# Table 5.3 (thesis l. 1254): steep-ramp and bump stages; columns "<stage>/<controller>".
_T53 = tuple(f"{stage}/{c}" for stage in ("ramp", "bump") for c in _T5)
TABLE_5_3 = _table("5.3", {
    "sprung_accel_rms": (_MS2, _cols(_T53, (0.344, 0.639, 0.225, 0.274,
                                           0.245, 0.491, 0.219, 0.322))),
    "unsprung_accel_rms": (_MS2, _cols(_T53, (1.922, 1.132, 0.912, 0.882,
                                             1.903, 1.132, 0.997, 0.802))),
    "nsd_ptp": ("-", _cols(_T53, (0.468, 0.129, 0.230, 0.188, 0.305, 0.218, 0.211, 0.191))),
    "dlc": ("-", _cols(_T53, (0.042, 0.069, 0.033, 0.036, 0.036, 0.058, 0.035, 0.041))),
})

# Table 5.4 (thesis l. 1278): damper energy per stage [J]; rows are controllers.
_T54 = ("random", "ramp", "bump")
TABLE_5_4 = _table("5.4", {
    "passive": ("J", _cols(_T54, (15.640, 6.278, 6.807))),
    "qlf": ("J", _cols(_T54, (6.414, 0.258, 0.074))),
    "blf": ("J", _cols(_T54, (3.956, 0.633, 0.174))),
})

#: Every value the thesis prints, of the tables the report reproduces.
THESIS_VALUES: tuple[ThesisValue, ...] = tuple(
    TABLE_4_1 + TABLE_4_2 + TABLE_4_3 + TABLE_5_2 + TABLE_5_3 + TABLE_5_4)

_INDEX = {(v.table, v.row, v.column): v for v in THESIS_VALUES}


def thesis_value(table: str, row: str, column: str) -> ThesisValue | None:
    """The thesis's printed value of one cell, or None where it prints none.

    Parameters
    ----------
    table : str
        Table id, e.g. ``"5.2"``.
    row, column : str
        Row and column keys as in :data:`THESIS_VALUES`.
    """
    return _INDEX.get((table, row, column))


def availability(table: str) -> str:
    """``printed``, ``withheld`` or ``not printed``: what the thesis gives for a table."""
    return AVAILABILITY.get(table, NOT_PRINTED)
