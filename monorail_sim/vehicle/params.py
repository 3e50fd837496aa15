"""Vehicle parameters: strict loader of ``params/vehicle.yaml``.

Every number of the vehicle lives in one YAML file. Each entry is a mapping
``{value: ..., unit: ..., source: ...}``; the unit must be the one this schema
expects and the source starts with ``thesis`` or ``estimate:`` (with a reason).
Attribute access follows the file: ``p.body.mass``, ``p.suspension.K1``,
``p.tires.running.Ky2``, ``p.geometry.Ly2``.

Frames: the body and bogie quantities are about their centres of gravity in
vehicle axes (ISO 8855: x forward, y left, z up); heights are above the beam top.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from monorail_sim import params_file
from monorail_sim.params_file import ParameterError
from monorail_sim.vehicle import layout

#: The shipped parameter file.
DEFAULT_PATH = Path(__file__).resolve().parents[1] / "params" / "vehicle.yaml"


def _q(unit: str, positive: bool = True) -> Any:
    """Declare one quantity: its unit and whether it must be > 0 (else >= 0)."""
    return params_file.quantity_field(unit, "positive" if positive else "nonnegative")


@dataclass(frozen=True)
class Body:
    """Car body (thesis m11): mass, inertia about its COG, shell size."""

    mass: float = _q("kg")
    Ixx: float = _q("kg m^2")
    Iyy: float = _q("kg m^2")
    Izz: float = _q("kg m^2")
    length: float = _q("m")
    width: float = _q("m")
    height: float = _q("m")
    side_area: float = _q("m^2")
    front_area: float = _q("m^2")


@dataclass(frozen=True)
class Bogie:
    """Bogie assembly (thesis m21, m22) including its ten wheels."""

    mass: float = _q("kg")
    Ixx: float = _q("kg m^2")
    Iyy: float = _q("kg m^2")
    Izz: float = _q("kg m^2")
    length: float = _q("m")


@dataclass(frozen=True)
class Suspension:
    """Secondary suspension between car body and each bogie."""

    K1: float = _q("N/m")
    C1: float = _q("N s/m", positive=False)
    K5: float = _q("N/m")
    C5: float = _q("N s/m", positive=False)
    K6: float = _q("N/m")
    C6: float = _q("N s/m", positive=False)
    K_traction: float = _q("N/m")
    C_traction: float = _q("N s/m", positive=False)


@dataclass(frozen=True)
class TireConstants:
    """What every tire group has: slip, size and wheel constants.

    The groups add their radial and cornering constants under the thesis's own names
    (K2 for the running tires, K3 guide, K4 stabilizing), so the file reads as Appendix B.
    """

    Kx: float = _q("N")
    mu: float = _q("-")
    relaxation_length: float = _q("m")
    radius: float = _q("m")
    width: float = _q("m")
    mass: float = _q("kg")
    spin_inertia: float = _q("kg m^2")
    armature: float = _q("kg m^2", positive=False)


@dataclass(frozen=True)
class RunningTire(TireConstants):
    """Running tire: radial K2 C2, cornering Ky2, aligning Ktz."""

    K2: float = _q("N/m")
    C2: float = _q("N s/m", positive=False)
    Ky2: float = _q("N/rad")
    Ktz: float = _q("N m/rad")


@dataclass(frozen=True)
class SideTire(TireConstants):
    """What guide and stabilizing tires add: the rated load of the tire."""

    rated_load: float = _q("N")


@dataclass(frozen=True)
class GuideTire(SideTire):
    """Guide tire: radial K3 C3, tangential (vertical) Ky3."""

    K3: float = _q("N/m")
    C3: float = _q("N s/m", positive=False)
    Ky3: float = _q("N/rad")


@dataclass(frozen=True)
class StabilizingTire(SideTire):
    """Stabilizing tire: radial K4 C4, tangential (vertical) Ky4."""

    K4: float = _q("N/m")
    C4: float = _q("N s/m", positive=False)
    Ky4: float = _q("N/rad")


@dataclass(frozen=True)
class Tires:
    """The three tire groups and the side-tire preload."""

    preload: float = _q("N")
    running: RunningTire
    guide: GuideTire
    stabilizing: StabilizingTire


@dataclass(frozen=True)
class Geometry:
    """Thesis distances Lx*, Ly*, Lz* and the beam and floor sizes."""

    Lx1: float = _q("m")
    Lx2: float = _q("m")
    Lx3: float = _q("m")
    Lx4: float = _q("m")
    Ly1: float = _q("m")
    Ly2: float = _q("m")
    Ly4: float = _q("m")
    Lz1: float = _q("m")
    Lz2: float = _q("m")
    Lz3: float = _q("m")
    Lz4: float = _q("m")
    Lz5: float = _q("m")
    Lz6: float = _q("m")
    beam_width: float = _q("m")
    beam_depth: float = _q("m")
    floor_height: float = _q("m")
    air_spring_height: float = _q("m")
    lateral_spring_length: float = _q("m")
    traction_link_length: float = _q("m")

    @property
    def bogie_cog_height(self) -> float:
        """Bogie COG above the beam top [m] (thesis H_cog2i = Lz6)."""
        return self.Lz6

    @property
    def suspension_height(self) -> float:
        """Secondary-suspension plane above the beam top [m]."""
        return self.Lz6 + self.Lz2

    @property
    def body_cog_height(self) -> float:
        """Car-body COG above the beam top [m] (Lz6 + Lz2 + Lz1)."""
        return self.Lz6 + self.Lz2 + self.Lz1

    @property
    def guide_height(self) -> float:
        """Guide-tire centres above the beam top [m] (negative: below)."""
        return self.Lz6 - self.Lz3

    @property
    def stab_height(self) -> float:
        """Stabilizing-tire centres above the beam top [m] (negative)."""
        return self.Lz6 - self.Lz3 - self.Lz4


@dataclass(frozen=True)
class MRDampers:
    """Placement of the six MR dampers (thesis eq. 2.40, 2.50)."""

    a: float = _q("m")
    b: float = _q("m")
    vertical_length: float = _q("m")
    lateral_length: float = _q("m")


@dataclass(frozen=True)
class Drive:
    """Speed controller of the traction motors: PI on the car body's speed.

    The traction force is ``m (speed_gain e + speed_integral_gain integral(e))`` with
    ``m`` the vehicle's mass and ``e`` the speed error, shared by the eight running tires.
    """

    speed_gain: float = _q("1/s")
    speed_integral_gain: float = _q("1/s^2")


@dataclass(frozen=True)
class VehicleParams:
    """All vehicle parameters, as loaded from one YAML file.

    ``sources`` maps each dotted key path to its source text; ``path`` is the
    file the parameters came from.
    """

    body: Body
    bogie: Bogie
    suspension: Suspension
    tires: Tires
    geometry: Geometry
    mr_dampers: MRDampers
    drive: Drive
    path: str = field(default="<string>", metadata={"yaml": False}, compare=False)
    sources: Mapping[str, str] = field(
        default_factory=dict, metadata={"yaml": False}, compare=False
    )
    lines: Mapping[str, int] = field(
        default_factory=dict, metadata={"yaml": False}, compare=False, repr=False
    )

    def error(self, path: str, message: str) -> ParameterError:
        """Make a ParameterError located at one key of this file.

        Parameters
        ----------
        path : str
            Dotted key path, e.g. ``bogie.Ixx``.
        message : str
            What is wrong.

        Returns
        -------
        ParameterError
            The error, with file and line filled in.
        """
        return ParameterError(self.path, self.lines.get(path), path, message)


def load_params(path: str | Path | None = None) -> VehicleParams:
    """Load and validate a vehicle parameter file.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        YAML parameter file; the shipped ``monorail_sim/params/vehicle.yaml``
        when omitted.

    Returns
    -------
    VehicleParams
        As :func:`parse_params` gives it, which also says what it raises (an unreadable
        file is a ParameterError too).
    """
    return params_file.load(path, DEFAULT_PATH, parse_params)


@functools.lru_cache(maxsize=16)
def parse_params(text: str, filename: str = "<string>") -> VehicleParams:
    """Parse and validate vehicle parameters from YAML text.

    The same text (and name) gives the same object again without parsing (it is frozen):
    a run reads its vehicle file for the model and for each recording's 3-D scene.

    Parameters
    ----------
    text : str
        YAML document in the layout of ``params/vehicle.yaml``.
    filename : str, optional
        Name used in error messages.

    Returns
    -------
    VehicleParams
        The parameters in SI units.

    Raises
    ------
    ParameterError
        On a missing or unknown key, a wrong unit, a missing source, a
        non-positive stiffness, mass, inertia or length, or an inconsistent
        geometry; the message names the file, line and key path.
    """
    data, ctx = params_file.parse(text, filename)
    groups = params_file.build(VehicleParams, data, "", ctx, top=VehicleParams)
    params = VehicleParams(
        **groups,
        path=filename,
        sources=MappingProxyType(ctx.sources),
        lines=MappingProxyType(ctx.lines),
    )
    _check_consistency(params)
    return params


def _check_consistency(p: VehicleParams) -> None:
    """Cross-checks between groups that the per-key checks cannot see."""
    g, t = p.geometry, p.tires
    # Lz5 (thesis eq. 2.35) is the running-tire axle height above the running surface.
    if not math.isclose(g.Lz5, t.running.radius, rel_tol=1e-9):
        raise p.error(
            "geometry.Lz5",
            f"must equal tires.running.radius ({t.running.radius:g} m: axle height of a "
            f"tire just touching the running surface), got {g.Lz5:g}",
        )
    # Ly1 (thesis eq. 2.45) is the lateral arm of the side-tire contacts: the beam face.
    if not math.isclose(g.Ly1, g.beam_width / 2.0, rel_tol=1e-9):
        raise p.error(
            "geometry.Ly1",
            f"must equal geometry.beam_width / 2 ({g.beam_width / 2.0:g} m: guide and "
            f"stabilizing tires touch the beam faces), got {g.Ly1:g}",
        )
    guide_top = g.guide_height + t.guide.width / 2.0
    if guide_top > 0.0:
        raise p.error(
            "geometry.Lz6",
            f"puts the guide tires' upper edge {guide_top:.4g} m above the beam top "
            f"(guide centre = Lz6 - Lz3 = {g.guide_height:.4g} m); they must run on the "
            f"beam side, so the bogie COG must sit near running-axle height",
        )
    stab_bottom = g.stab_height - t.stabilizing.width / 2.0
    if stab_bottom < -g.beam_depth:
        raise p.error(
            "geometry.beam_depth",
            f"the stabilizing tires' lower edge is {-stab_bottom:.4g} m below the beam top, "
            f"below the beam bottom ({g.beam_depth:g} m)",
        )
    body = (p.body.Ixx, p.body.Iyy, p.body.Izz)
    for i, key in enumerate(("body.Ixx", "body.Iyy", "body.Izz")):
        others = body[(i + 1) % 3] + body[(i + 2) % 3]
        if body[i] > others:  # MuJoCo refuses such a body when it compiles the model
            raise p.error(key, f"{body[i]:g} kg m^2 exceeds the sum of the other two principal"
                          f" inertias of the car body ({others:g}): not a physical body")
    layout.bogie_frame(p)  # raises if the wheels leave no positive-definite frame
