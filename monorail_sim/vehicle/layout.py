"""Vehicle layout: where every body, wheel and site sits, and the mass split.

Pure geometry from the vehicle parameters (a
:class:`~monorail_sim.vehicle.params.VehicleParams`, read by attribute); the MJCF
writer turns it into XML. Positions are in the frame of the body that carries
them (vehicle axes: x forward, y left, z up), the home pose has the beam top at
z = 0 with its centreline on the world x axis.

This module sits below :mod:`monorail_sim.vehicle.params`, which checks with
:func:`bogie_frame` that a parameter file leaves a physical bogie frame: of the package
it imports :mod:`~monorail_sim.vehicle.names` alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from monorail_sim.vehicle import names

#: Which tire group each wheel belongs to and its (x, y) signs: +x front end, +y left.
_WHEEL_SIGNS = {
    "run_FL": ("running", 1, 1), "run_FR": ("running", 1, -1),
    "run_RL": ("running", -1, 1), "run_RR": ("running", -1, -1),
    "guide_FL": ("guide", 1, 1), "guide_FR": ("guide", 1, -1),
    "guide_RL": ("guide", -1, 1), "guide_RR": ("guide", -1, -1),
    "stab_L": ("stabilizing", 0, 1), "stab_R": ("stabilizing", 0, -1),
}


@dataclass(frozen=True)
class Wheel:
    """One wheel of a bogie, in the bogie frame.

    Attributes
    ----------
    tire : str
        Local name, e.g. ``run_FL``.
    group : str
        ``running``, ``guide`` or ``stabilizing``.
    centre, contact : numpy.ndarray
        Wheel centre and nominal contact point in the bogie frame [m].
    normal : numpy.ndarray
        Unit outward normal of the beam surface at the contact (toward the tire).
    mass : float
        Wheel mass [kg].
    inertia : numpy.ndarray
        Principal inertia about the centre in bogie axes [kg m^2].
    """

    tire: str
    group: str
    centre: np.ndarray
    contact: np.ndarray
    normal: np.ndarray
    mass: float
    inertia: np.ndarray


@dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass (body frame) and principal inertia of a body."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Site:
    """A named site: the body that carries it and its position there [m]."""

    name: str
    body: str
    pos: np.ndarray
    zaxis: tuple[float, float, float] | None = None


def wheel_inertia(group_params, group: str) -> np.ndarray:
    """Principal inertia of a wheel about its centre, bogie axes [kg m^2].

    Parameters
    ----------
    group_params : TireConstants
        The tire group's parameters (mass, spin inertia, width).
    group : str
        ``running`` (spin about y) or ``guide`` / ``stabilizing`` (about z).

    Returns
    -------
    numpy.ndarray
        (Ixx, Iyy, Izz). The transverse inertia is that of a body of revolution
        whose mass spans the tread width w: I_t = I_spin / 2 + m w^2 / 12 (exact
        for any hollow cylinder).
    """
    spin = group_params.spin_inertia
    trans = spin / 2.0 + group_params.mass * group_params.width**2 / 12.0
    if group == "running":
        return np.array([trans, spin, trans])
    return np.array([trans, trans, spin])


def wheels(p) -> list[Wheel]:
    """The ten wheels of one bogie (both bogies are identical).

    Parameters
    ----------
    p : VehicleParams
        Vehicle parameters.

    Returns
    -------
    list of Wheel
        In :data:`names.WHEELS` order.
    """
    g = p.geometry
    out = []
    for tire in names.WHEELS:
        group, sx, sy = _WHEEL_SIGNS[tire]
        gp = getattr(p.tires, group)
        if group == "running":
            # running tires on the beam top: centre Lz5 above it, the bogie COG Lz6 above it
            centre = [sx * g.Lx3, sy * g.Ly4, g.Lz5 - g.Lz6]
            contact = [sx * g.Lx3, sy * g.Ly4, -g.Lz6]
            normal = [0.0, 0.0, 1.0]
        else:
            # guide tires Lz3 below the bogie COG, stabilizing tires Lz4 further down
            z = -g.Lz3 if group == "guide" else -g.Lz3 - g.Lz4
            x = sx * g.Lx4
            centre = [x, sy * (g.Ly1 + gp.radius), z]
            contact = [x, sy * g.Ly1, z]
            normal = [0.0, float(sy), 0.0]
        out.append(Wheel(tire, group, np.array(centre), np.array(contact), np.array(normal),
                         gp.mass, wheel_inertia(gp, group)))
    return out


def bogie_frame(p) -> Inertial:
    """Bogie frame inertial: the assembly minus its ten wheels.

    Parameters
    ----------
    p : VehicleParams
        Vehicle parameters; ``p.bogie`` describes the whole assembly about its COG
        (the bogie body origin).

    Returns
    -------
    Inertial
        Frame mass [kg], COM in the bogie frame [m] (so the assembly COM is at the
        origin) and principal inertia about that COM [kg m^2].

    Raises
    ------
    ParameterError
        If the wheels weigh as much as the assembly or leave a frame inertia that is
        not physical (non-positive or violating the triangle inequality).
    """
    ws = wheels(p)
    mass = p.bogie.mass - sum(w.mass for w in ws)
    if mass <= 0.0:
        raise p.error("bogie.mass", f"the ten wheels weigh {p.bogie.mass - mass:g} kg, "
                      f"no less than the whole bogie ({p.bogie.mass:g} kg)")
    com = -sum(w.mass * w.centre for w in ws) / mass
    inertia = np.diag([p.bogie.Ixx, p.bogie.Iyy, p.bogie.Izz]).astype(float)
    for w in ws:
        inertia -= np.diag(w.inertia) + _steiner(w.mass, w.centre)
    inertia -= _steiner(mass, com)
    # the layout is mirror-symmetric in x and y: products of inertia cancel
    diag = np.diag(inertia).copy()
    for i, key in enumerate(("bogie.Ixx", "bogie.Iyy", "bogie.Izz")):
        others = diag[(i + 1) % 3] + diag[(i + 2) % 3]
        if diag[i] <= 0.0 or diag[i] > others:
            raise p.error(key, f"leaves the bogie frame (assembly minus wheels) with "
                          f"inertia {np.array2string(diag, precision=1)} kg m^2, not physical")
    return Inertial(mass, com, diag)


def _steiner(mass: float, r: np.ndarray) -> np.ndarray:
    """Parallel-axis term m (|r|^2 E - r r^T)."""
    return mass * (float(r @ r) * np.eye(3) - np.outer(r, r))


def root_positions(p) -> dict[str, np.ndarray]:
    """World positions of the car body and bogie origins (COGs) at home [m]."""
    g = p.geometry
    return {
        names.CAR_BODY: np.array([0.0, 0.0, g.body_cog_height]),
        "bogie_front": np.array([g.Lx1, 0.0, g.bogie_cog_height]),
        "bogie_rear": np.array([-g.Lx2, 0.0, g.bogie_cog_height]),
    }


def body_sites(p) -> list[Site]:
    """Accelerometer sites on the car floor, in the car-body frame."""
    g = p.geometry
    z = g.floor_height - g.body_cog_height
    xs = (g.Lx1, 0.0, -g.Lx2)
    return [Site(f"{names.CAR_BODY}/{a}", names.CAR_BODY, np.array([x, 0.0, z]))
            for a, x in zip(names.ACCELEROMETERS, xs, strict=True)]


def attachment_sites(p, bogie: str) -> list[Site]:
    """Both ends of every force element between the car body and one bogie.

    Parameters
    ----------
    p : VehicleParams
        Vehicle parameters.
    bogie : str
        ``bogie_front`` or ``bogie_rear``.

    Returns
    -------
    list of Site
        ``<element>/top`` on the car body, ``<element>/bottom`` on the bogie. Every
        element's midpoint lies in the secondary-suspension plane (Lz1 below the
        body COG, Lz2 above the bogie COG: thesis eq. 2.33, 2.34, 2.40) over the
        bogie centre, except the vertical air springs and dampers, which stand at
        +-Ly2 and -a / +b. The line bottom -> top is the element's axis: +z for
        vertical elements, +y for lateral ones, +x for the traction link.
    """
    g, d = p.geometry, p.mr_dampers
    x_bogie = g.Lx1 if bogie == "bogie_front" else -g.Lx2
    top_z, bottom_z = -g.Lz1, g.Lz2  # the suspension plane in each body's frame

    def pair(name: str, offset, half) -> list[Site]:
        offset, half = np.asarray(offset, float), np.asarray(half, float)
        return [
            Site(f"{name}/top", names.CAR_BODY,
                 np.array([x_bogie, 0.0, top_z]) + offset + half),
            Site(f"{name}/bottom", bogie, np.array([0.0, 0.0, bottom_z]) + offset - half),
        ]

    vertical_r, lateral, vertical_l = names.mr_dampers(bogie)
    sites = []
    for spring, side in zip(names.AIR_SPRINGS, (1.0, -1.0), strict=True):
        sites += pair(f"{bogie}/{spring}", [0, side * g.Ly2, 0], [0, 0, g.air_spring_height / 2])
    sites += pair(f"{bogie}/{names.LATERAL_SPRING}", [0, 0, 0],
                  [0, g.lateral_spring_length / 2, 0])
    sites += pair(f"{bogie}/{names.TRACTION_LINK}", [0, 0, 0],
                  [g.traction_link_length / 2, 0, 0])
    sites += pair(vertical_r, [0, -d.a, 0], [0, 0, d.vertical_length / 2])
    sites += pair(lateral, [0, 0, 0], [0, d.lateral_length / 2, 0])
    sites += pair(vertical_l, [0, d.b, 0], [0, 0, d.vertical_length / 2])
    return sites


def damper_mounts(p) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every MR damper's upper end and line, in the car-body frame.

    Returns
    -------
    dict
        Damper name (``names.MR_DAMPERS``) -> (position of its car-body end relative to
        the body's COG [m], unit vector bottom -> top at home).
    """
    roots = root_positions(p)
    out = {}
    for bogie in names.BOGIES:
        sites = {s.name: (s.body, s.pos) for s in attachment_sites(p, bogie)}
        for damper in names.mr_dampers(bogie):
            (tb, top), (bb, bottom) = sites[f"{damper}/top"], sites[f"{damper}/bottom"]
            axis = (roots[tb] + top) - (roots[bb] + bottom)
            out[damper] = (top, axis / np.linalg.norm(axis))
    return out
