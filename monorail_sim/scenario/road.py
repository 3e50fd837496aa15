"""Road section of a scenario: what the quarter car (thesis chapter 5) runs over.

``thesis_fig5_3`` is the rig's road of Fig. 5.3: a random ISO 8608 stage at the scenario's
speed, a steep ramp and a bump, with the stage numbers of the quarter-car parameter file
(``road:`` of ``params/quarter_car.yaml``, each with its source). ``iso8608`` is the random
road of Sec. 5.4: one ISO 8608 class (or level) at the scenario's speed for ``duration``.
"""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import field_validator, model_validator

from monorail_sim.scenario.base import StrictModel, quantity, rule_error

#: Stages of the Fig. 5.3 road, in order (the quarter car's metric regions).
STAGES = ("random", "ramp", "bump")
# ISO 8608's band edges [cycles/m], the default band of the random road
ISO_BAND = (0.011, 2.83)


class Road(StrictModel):
    """The road under the quarter car's wheel."""

    profile: Literal["thesis_fig5_3", "iso8608"] = quantity(
        "thesis_fig5_3: the rig's road of Fig. 5.3 (random stage, steep ramp, bump; stage"
        " numbers from the quarter-car parameter file); iso8608: a random ISO 8608 road"
        " (Sec. 5.4).", "")
    class_: Literal["A", "B", "C", "D", "E", "F", "G", "H"] | None = quantity(
        "ISO 8608 road class; G_d(n0) = its geometric mean (thesis Table 2.2). iso8608 only;"
        " give class or level.", "", None, alias="class")
    level: float | None = quantity(
        "G_d(n0) at n0 = 0.1 cycles/m (thesis eq. 2.21). iso8608 only; give class or level.",
        "m^3/cycle", None, gt=0)
    band: Any = quantity(
        "Spatial band [n_low, n_high] of the random road. iso8608 only; default ISO 8608's"
        " [0.011, 2.83].", "cycles/m", None, label="[float, float]")

    @field_validator("band", mode="plain")
    @classmethod
    def _band(cls, value: Any) -> Any:
        if value is None:
            return None
        numbers = isinstance(value, list) and len(value) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        if not numbers:
            raise rule_error(f"must be [n_low, n_high] in cycles/m, got {value!r}")
        low, high = (float(v) for v in value)
        if not (math.isfinite(low) and math.isfinite(high)) or not 0 < low < high:
            raise rule_error(f"must be [n_low, n_high] with 0 < n_low < n_high cycles/m, "
                             f"got {value!r}")
        return [low, high]

    @model_validator(mode="after")
    def _fields_of_profile(self) -> Road:
        given = {("class" if f == "class_" else f) for f in self.model_fields_set} - {"profile"}
        if self.profile == "thesis_fig5_3":
            for name in sorted(given):
                raise rule_error("not used by profile thesis_fig5_3 (its random stage is the"
                                 " quarter-car parameter file's road.iso_level and band)",
                                 (name,))
        elif self.class_ is None and self.level is None:
            raise rule_error("profile iso8608 needs class (A-H) or level", ("class",))
        elif self.class_ is not None and self.level is not None:
            raise rule_error("give class or level, not both", ("level",))
        return self

    @property
    def stages(self) -> tuple[str, ...]:
        """Names of the road's stages (metric regions)."""
        return STAGES if self.profile == "thesis_fig5_3" else ("random",)
