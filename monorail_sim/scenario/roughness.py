"""Roughness section of a scenario: the guideway surface PSD per tire group.

``RoughnessSpec.to_config()`` (``model_dump(by_alias=True, exclude_none=True)``) is the plain
dict that ``monorail_sim.track.roughness.Roughness.from_config(section, seed)`` takes.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from annotated_types import Len
from pydantic import model_validator

from monorail_sim.scenario.base import StrictModel, quantity, rule_error

# Fields each PSD accepts besides `psd` itself (thesis eq. 2.21 ISO 8608, eq. 2.24 Lee 2005).
_ACCEPTS = {
    "iso8608": {"class", "level", "left", "right", "waviness"},
    "lee2005": {"alpha", "beta", "exponent"},
    "none": set(),
}

# Memory of one sinusoid while the profile is tabulated (Roughness.tabulate: the cos and sin
# of a block of 512 nodes, 8 kB, and 256 block starts' coefficients, 14 kB, and the 6 x N
# draws): at most 32 kB.
BYTES_PER_COMPONENT = 32_000
# Most sinusoids per surface: 0.64 GB of tabulation, ten times the default 2000. Ten lines in
# the half-power band of a mode need N >= 5 ln(n_max/n_min)/zeta (roughness module): 20 000
# covers zeta = 0.5 % over six decades of band.
MAX_COMPONENTS = 20_000


class RoughnessGroup(StrictModel):
    """PSD of the surfaces of one tire group (both sides)."""

    psd: Literal["iso8608", "lee2005", "none"] = quantity(
        "PSD model: ISO 8608 (thesis eq. 2.21), Lee 2005 (eq. 2.24) or a smooth surface.", ""
    )
    class_: Literal["A", "B", "C", "D", "E", "F", "G", "H"] | None = quantity(
        "ISO 8608 road class; G_d(n0) = its geometric mean (thesis Table 2.2). iso8608 only.",
        "",
        None,
        alias="class",
    )
    level: float | None = quantity(
        "G_d(n0) at n0 = 0.1 cycles/m, both sides (thesis eq. 2.21); without class or level:"
        " the thesis level of the group (running 3e-6, guide 1.5e-6, stabilizing 2e-6,"
        " thesis Sec. 2.3). iso8608 only.",
        "m^3/cycle",
        None,
        gt=0,
    )
    left: float | None = quantity(
        "G_d(n0) of the left surface, overriding class/level. iso8608 only.",
        "m^3/cycle",
        None,
        gt=0,
    )
    right: float | None = quantity(
        "G_d(n0) of the right surface, overriding class/level. iso8608 only.",
        "m^3/cycle",
        None,
        gt=0,
    )
    waviness: float | None = quantity(
        "Waviness w of G_d(n) = G_d(n0) (n/n0)^-w (thesis eq. 2.21); not set: 2."
        " iso8608 only.",
        "-",
        None,
        gt=0,
    )
    alpha: float | None = quantity(
        "Coefficient alpha of eq. 2.24, G_d(n) = alpha / (n^p + beta^p), in SI (the thesis's"
        " 0.0005 read in cm^2 is 5e-8); not set: the thesis value of the group. lee2005 only.",
        "m^2 (cycles/m)^(p-1)",
        None,
        gt=0,
    )
    beta: float | None = quantity(
        "Shape parameter (corner frequency) beta of eq. 2.24; not set: the thesis value."
        " lee2005 only.",
        "cycles/m",
        None,
        gt=0,
    )
    exponent: float | None = quantity(
        "Power p of eq. 2.24; not set: the thesis value. lee2005 only.", "-", None, gt=0
    )

    @model_validator(mode="after")
    def _fields_fit_psd(self) -> RoughnessGroup:
        given = {
            (field.alias or name)
            for name, field in type(self).model_fields.items()
            if name in self.model_fields_set and name != "psd"
        }
        extra = sorted(given - _ACCEPTS[self.psd])
        if extra:
            takes = ", ".join(sorted(_ACCEPTS[self.psd])) or "nothing else"
            raise rule_error(f"psd {self.psd} does not take {extra[0]!r}; it takes: {takes}",
                             (extra[0],))
        if self.class_ is not None and self.level is not None:
            raise rule_error("'class' and 'level' are mutually exclusive; give one", ("level",))
        return self


def _smooth() -> RoughnessGroup:
    return RoughnessGroup(psd="none")


class RoughnessSpec(StrictModel):
    """Guideway roughness of the running, guide, stabilizing faces."""

    running: RoughnessGroup = quantity(
        "Running surface (top of the beam), left and right.", "", default_factory=_smooth
    )
    guide: RoughnessGroup = quantity(
        "Guide surfaces (upper sides of the beam).", "", default_factory=_smooth
    )
    stabilizing: RoughnessGroup = quantity(
        "Stabilizing surfaces (lower sides of the beam).", "", default_factory=_smooth
    )
    band: Annotated[list[float], Len(2, 2)] = quantity(
        "Spatial frequency band [n_min, n_max] of the generated profile, 0 < n_min < n_max.",
        "cycles/m",
        default_factory=lambda: [0.01, 10.0],
    )
    n_components: int | None = quantity(
        "Number of sinusoids per surface (eq. 2.22); default: the roughness module's choice"
        f" (2000); at most {MAX_COMPONENTS}, bounded by the memory of the profile's"
        " tabulation.",
        "",
        None,
        gt=0,
        le=MAX_COMPONENTS,
        notes={"le": f"the profile's tabulation holds about {BYTES_PER_COMPONENT // 1000} kB"
                     f" per component: {MAX_COMPONENTS} need"
                     f" {MAX_COMPONENTS * BYTES_PER_COMPONENT / 1e9:.1f} GB"},
    )

    @model_validator(mode="after")
    def _band_ordered(self) -> RoughnessSpec:
        n_min, n_max = self.band
        if n_min <= 0:
            raise rule_error(f"n_min must be > 0 cycles/m, got {n_min!r}", ("band", 0))
        if n_max <= n_min:
            raise rule_error(
                f"must be [n_min, n_max] with n_min < n_max, got [{n_min!r}, {n_max!r}]", ("band",)
            )
        return self

    def to_config(self) -> dict[str, Any]:
        """Plain dict for ``Roughness.from_config(section, seed)``."""
        return self.model_dump(by_alias=True, exclude_none=True)
