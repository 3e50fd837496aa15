"""MR damper parameters: strict loader of mr_damper.yaml.

Every entry of the file is ``{value, unit, source}`` (as ``params/vehicle.yaml``): the unit
must be the one this schema expects, the source starts with ``thesis``, ``literature:`` or
``estimate:`` (with a reason). The file holds the PUBLISHED coefficients (thesis Table 2.1
for the LuGre model, Spencer et al. 1997 for the Bouc-Wen model) and one ``force_scale``;
:meth:`DamperParams.lugre_scaled` and :meth:`DamperParams.bouc_wen_scaled` multiply every
force coefficient by it. Scaling all of them by one factor scales the force by that factor
and leaves the internal states (z, y) and the hysteresis shape unchanged, because the
state equations (thesis eq. 2.7; Spencer's z and y equations) do not contain them or contain
them only as ratios.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

from monorail_sim import params_file
from monorail_sim.params_file import ParameterError  # noqa: F401  (raised, re-exported)

#: The shipped parameter file.
DEFAULT_PATH = Path(__file__).resolve().parents[1] / "params" / "mr_damper.yaml"

_SOURCE_PREFIXES = ("thesis", "literature:", "estimate:", "calibrated:")


def _q(unit: str, rule: str = "positive", force: bool = False) -> Any:
    """Declare one quantity: unit, sign rule and whether it is a force coefficient."""
    return params_file.quantity_field(unit, rule, force=force)


@dataclass(frozen=True)
class LuGreParams:
    """Modified LuGre MR damper (thesis eq. 2.6-2.7, Table 2.1).

    f = sigma_a z + sigma_0 z v + sigma_1 z_dot + sigma_2 x_dot + sigma_b x_dot v,
    z_dot = x_dot - a0 |x_dot| z; f is the tension of the damper (positive resisting
    extension).

    Parameters
    ----------
    sigma_a : float
        Stiffness of z [N/m].
    sigma_0 : float
        Stiffness of z per volt [N/(m V)].
    sigma_1 : float
        Damping of z_dot [N s/m].
    sigma_2 : float
        Viscous damping [N s/m].
    sigma_b : float
        Viscous damping per volt [N s/(m V)].
    a0 : float
        Saturation constant of z [1/m]; |z| <= 1 / a0.
    lag_time_constant : float
        Time constant of the first-order voltage lag (thesis eq. 3.3, D) [s], >= 0.
    """

    sigma_a: float = _q("N/m", "nonnegative", force=True)
    sigma_0: float = _q("N/(m V)", "nonnegative", force=True)
    sigma_1: float = _q("N s/m", "nonnegative", force=True)
    sigma_2: float = _q("N s/m", "nonnegative", force=True)
    sigma_b: float = _q("N s/(m V)", "nonnegative", force=True)
    a0: float = _q("1/m")
    lag_time_constant: float = _q("s", "nonnegative")


@dataclass(frozen=True)
class BoucWenParams:
    """Modified Bouc-Wen MR damper (Spencer et al. 1997).

    Spencer, Dyke, Sain and Carlson (1997)::

        F = c1 y_dot + k1 (x - x0)
        y_dot = (alpha z + c0 x_dot + k0 (x - y)) / (c0 + c1)
        z_dot = -gamma |w| z |z|^(n-1) - beta w |z|^n + A w,   w = x_dot - y_dot
        alpha = alpha_a + alpha_b u, c0 = c0a + c0b u, c1 = c1a + c1b u
        u_dot = -eta (u - v)

    F is the tension of the damper (positive resisting extension).

    Parameters
    ----------
    alpha_a, alpha_b : float
        Evolutionary-variable stiffness [N/m] and its voltage slope [N/(m V)].
    c0a, c0b : float
        Viscous damping at large velocity [N s/m] and its voltage slope [N s/(m V)].
    c1a, c1b : float
        Viscous damping for the roll-off at low velocity [N s/m], [N s/(m V)].
    k0 : float
        Stiffness at large velocity [N/m].
    k1 : float
        Accumulator stiffness [N/m].
    x0 : float
        Initial displacement of the accumulator spring k1 [m].
    gamma, beta : float
        Hysteresis shape [1/m^n]; the stable implicit update needs gamma >= |beta|.
    A : float
        Hysteresis scale [-], > 0.
    n : float
        Hysteresis exponent [-], >= 1.
    eta : float
        Rate of the first-order voltage filter [1/s].
    """

    alpha_a: float = _q("N/m", "nonnegative", force=True)
    alpha_b: float = _q("N/(m V)", "nonnegative", force=True)
    c0a: float = _q("N s/m", "positive", force=True)
    c0b: float = _q("N s/(m V)", "nonnegative", force=True)
    c1a: float = _q("N s/m", "positive", force=True)
    c1b: float = _q("N s/(m V)", "nonnegative", force=True)
    k0: float = _q("N/m", "nonnegative", force=True)
    k1: float = _q("N/m", "nonnegative", force=True)
    x0: float = _q("m", "any")
    gamma: float = _q("1/m^n", "nonnegative")
    beta: float = _q("1/m^n", "any")
    A: float = _q("-")
    n: float = _q("-")
    eta: float = _q("1/s")

    @property
    def z_max(self) -> float:
        """Bound of z, (A / (gamma + beta))^(1/n) [m]."""
        return (self.A / (self.gamma + self.beta)) ** (1.0 / self.n)


@dataclass(frozen=True)
class CoilParams:
    """Electromagnet coil of one damper: L di/dt = v - R i.

    Parameters
    ----------
    resistance : float
        Coil resistance R [ohm], > 0.
    inductance : float
        Coil inductance L [H], >= 0 (0: the current follows the voltage at once).
    """

    resistance: float = _q("ohm")
    inductance: float = _q("H", "nonnegative")

    @property
    def time_constant(self) -> float:
        """Electrical time constant L / R [s]."""
        return self.inductance / self.resistance


@dataclass(frozen=True)
class DamperParams:
    """Everything in ``mr_damper.yaml``, in SI units.

    Parameters
    ----------
    v_max : float
        Largest voltage the damper driver applies [V] (thesis Table 5.5).
    force_scale : float
        Factor on every force coefficient of both models [-].
    coil : CoilParams
        Coil used for power and energy (thesis eq. 5.1).
    lugre : LuGreParams
        Published (unscaled) LuGre coefficients.
    bouc_wen : BoucWenParams
        Published (unscaled) Bouc-Wen coefficients.
    path : str
        File the parameters came from.
    sources : Mapping
        Dotted key path -> source text.
    """

    v_max: float = _q("V")
    force_scale: float = _q("-")
    coil: CoilParams
    lugre: LuGreParams
    bouc_wen: BoucWenParams
    path: str = field(default="<string>", metadata={"yaml": False}, compare=False)
    sources: Mapping[str, str] = field(
        default_factory=dict, metadata={"yaml": False}, compare=False, repr=False
    )

    def lugre_scaled(self) -> LuGreParams:
        """LuGre coefficients, force coefficients times force_scale."""
        return _scaled(self.lugre, self.force_scale)

    def bouc_wen_scaled(self) -> BoucWenParams:
        """Bouc-Wen coefficients, force coefficients times force_scale."""
        return _scaled(self.bouc_wen, self.force_scale)

    def with_scale(self, force_scale: float) -> "DamperParams":
        """A copy with another force scale [-] (> 0)."""
        if not (isinstance(force_scale, int | float) and math.isfinite(force_scale)
                and force_scale > 0.0):  # fmt: skip
            raise ValueError(f"force_scale: must be a finite number > 0, got {force_scale!r}")
        return replace(self, force_scale=float(force_scale))


def _scaled(p: Any, scale: float) -> Any:
    return replace(p, **{f.name: getattr(p, f.name) * scale
                         for f in fields(p) if f.metadata.get("force")})  # fmt: skip


def load_params(path: str | Path | None = None) -> DamperParams:
    """Load and validate an MR damper parameter file.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        YAML file; the shipped ``monorail_sim/params/mr_damper.yaml`` when omitted.

    Returns
    -------
    DamperParams
        As :func:`parse_params` gives it, which also says what it raises (an unreadable
        file is a ParameterError too).
    """
    return params_file.load(path, DEFAULT_PATH, parse_params)


def parse_params(text: str, filename: str = "<string>") -> DamperParams:
    """Parse and validate MR damper parameters from YAML text.

    Parameters
    ----------
    text : str
        YAML document in the layout of ``params/mr_damper.yaml``.
    filename : str, optional
        Name used in error messages.

    Returns
    -------
    DamperParams
        The parameters in SI units (published coefficients and the force scale).

    Raises
    ------
    ParameterError
        On an unknown or missing key, a wrong unit, a missing source or a value out of
        range; the message names the file, line and key path.
    """
    data, ctx = params_file.parse(text, filename)
    values = params_file.build(DamperParams, data, "", ctx, top=DamperParams,
                               sources=_SOURCE_PREFIXES)
    params = DamperParams(**values, path=filename, sources=MappingProxyType(ctx.sources))
    bw = params.bouc_wen
    if bw.gamma < abs(bw.beta):
        raise ctx.error("bouc_wen.gamma",
                        f"must be >= |beta| ({abs(bw.beta):g}) for a bounded, well-posed "
                        f"hysteresis (and the implicit update), got {bw.gamma:g}")
    if bw.n < 1.0:
        raise ctx.error("bouc_wen.n", f"must be >= 1, got {bw.n:g}")
    return params
