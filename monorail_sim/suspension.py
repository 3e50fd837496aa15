"""Secondary suspension: air springs, lateral air suspension and traction links.

Every element joins a site on the car body (``<element>/top``) to one on a bogie
(``<element>/bottom``) and is a linear bushing in the bogie's axes: per axis a stiffness,
a damping and, for the vertical air springs, the static preload that carries the car body,
so that the suspension sits at its nominal height on a level track (thesis eq. 2.29, 2.33,
2.34: K1/C1 vertical at +-Ly2, K5/C5 lateral, K6/C6 the air springs' shear; the traction
link is the longitudinal connection the 15-DOF model leaves out).

The forces are computed inside MuJoCo by the engine plugin ``monorail.bushing``
(``plugins/src/bushing.cc``), one instance per element, written into the MJCF by
``vehicle/mjcf.py`` from :func:`elements`; each instance's sensor
``suspension/<element>`` gives its deflection, rate and force. :meth:`Suspension.reference_forces`
is the plain numpy form the tests hold the plugin to.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from monorail_sim.vehicle import names

PLUGIN = "monorail.bushing"
# Sensor of each element: deflection (3), its rate (3), force on the top end (3), bogie axes.
SENSOR_DIM = 9


def sensor_name(element: str) -> str:
    """Name of an element's bushing sensor (``suspension/bogie_front/air_spring_L``)."""
    return f"suspension/{element}"


@dataclass(frozen=True)
class Element:
    """One bushing's constants, bogie axes x, y, z.

    Attributes
    ----------
    name : str
        ``bogie_front/air_spring_L``, ...
    stiffness, damping, preload : tuple of float
        [N/m], [N s/m], and the force on the car-body end at rest [N].
    """

    name: str
    stiffness: tuple[float, float, float]
    damping: tuple[float, float, float]
    preload: tuple[float, float, float]


def elements(params, gravity: float) -> list[Element]:
    """The eight body-bogie elements of the vehicle (four per bogie), front bogie first.

    The vertical preload of the air springs splits the car body's weight between the
    bogies by the lever rule on Lx1, Lx2, half on each side.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.
    gravity : float
        Gravitational acceleration [m/s^2].
    """
    s, g = params.suspension, params.geometry
    weight = params.body.mass * gravity
    share = {"bogie_front": g.Lx2 / (g.Lx1 + g.Lx2), "bogie_rear": g.Lx1 / (g.Lx1 + g.Lx2)}
    out = []
    for bogie in names.BOGIES:
        for side in names.AIR_SPRINGS:
            out.append(Element(f"{bogie}/{side}", (s.K6, s.K6, s.K1), (s.C6, s.C6, s.C1),
                               (0.0, 0.0, weight * share[bogie] / 2)))
        out.append(Element(f"{bogie}/{names.LATERAL_SPRING}", (0.0, s.K5, 0.0),
                           (0.0, s.C5, 0.0), (0.0, 0.0, 0.0)))
        out.append(Element(f"{bogie}/{names.TRACTION_LINK}", (s.K_traction, 0.0, 0.0),
                           (s.C_traction, 0.0, 0.0), (0.0, 0.0, 0.0)))
    return out


def rest_vectors(model: mujoco.MjModel, element_names) -> np.ndarray:
    """Top-minus-bottom vector of each element in bogie axes at the ``home`` keyframe [m]."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_kinematics(model, data)
    rest = np.empty((len(element_names), 3))
    for i, e in enumerate(element_names):
        top, bottom = model.site(f"{e}/top").id, model.site(f"{e}/bottom").id
        R = data.xmat[model.site_bodyid[bottom]].reshape(3, 3)
        rest[i] = R.T @ (data.site_xpos[top] - data.site_xpos[bottom])
    return rest


@dataclass(frozen=True)
class SuspensionElements:
    """All body-bogie force elements of the vehicle, as arrays.

    Attributes
    ----------
    names : tuple of str
        Element names (``bogie_front/air_spring_L``, ...).
    top_site, bottom_site, top_body, bottom_body : numpy.ndarray
        Site and body ids of each element's car-body and bogie ends.
    stiffness, damping : numpy.ndarray
        (n, 3) per bogie axis x, y, z [N/m], [N s/m].
    rest : numpy.ndarray
        (n, 3) top-minus-bottom vector in bogie axes at the unloaded nominal geometry [m].
    preload : numpy.ndarray
        (n, 3) force on the car body at the rest position, bogie axes [N].
    sensor_adr : numpy.ndarray
        (n,) address of each element's sensor in ``mjData.sensordata``.
    """

    names: tuple[str, ...]
    top_site: np.ndarray
    bottom_site: np.ndarray
    top_body: np.ndarray
    bottom_body: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    rest: np.ndarray
    preload: np.ndarray
    sensor_adr: np.ndarray

    @classmethod
    def build(cls, model: mujoco.MjModel, params) -> "SuspensionElements":
        """Read the elements' sites and sensors from the model, constants from the parameters."""
        rows = elements(params, -float(model.opt.gravity[2]))
        element_names = tuple(r.name for r in rows)
        top = np.array([model.site(f"{e}/top").id for e in element_names], dtype=np.int64)
        bottom = np.array([model.site(f"{e}/bottom").id for e in element_names], dtype=np.int64)
        return cls(
            names=element_names, top_site=top, bottom_site=bottom,
            top_body=model.site_bodyid[top].astype(np.int64),
            bottom_body=model.site_bodyid[bottom].astype(np.int64),
            stiffness=np.array([r.stiffness for r in rows], dtype=float),
            damping=np.array([r.damping for r in rows], dtype=float),
            rest=rest_vectors(model, element_names),
            preload=np.array([r.preload for r in rows], dtype=float),
            sensor_adr=np.array([model.sensor_adr[model.sensor(sensor_name(e)).id]
                                 for e in element_names], dtype=np.int64),
        )

    def outputs(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(deflection, rate, force), each (n, 3) in bogie axes, from the plugin sensors."""
        block = sensordata[self.sensor_adr[:, None] + np.arange(SENSOR_DIM)]
        return block[:, 0:3], block[:, 3:6], block[:, 6:9]

    def potential_energy(self, deflection: np.ndarray) -> float:
        """Elastic energy of all elements at (n, 3) deflections from rest [J].

        The preload does work -F0 . d as the body moves: the energy of a linear spring whose
        force is F0 - K d is 1/2 K d^2 - F0 d.
        """
        return float(np.sum(0.5 * self.stiffness * deflection**2 - self.preload * deflection))

    def reference_forces(self, site_xpos, xipos, xmat, cvel, subtree_com, rootid):
        """Plain numpy form of the plugin: (deflection, rate, force), each (n, 3)."""
        R = xmat[self.bottom_body].reshape(-1, 3, 3)
        pt, pb = site_xpos[self.top_site], site_xpos[self.bottom_site]

        def point_velocity(body, p):
            com = subtree_com[rootid[body]]
            return cvel[body, 3:] + np.cross(cvel[body, :3], p - com)

        d = np.einsum("nji,nj->ni", R, pt - pb) - self.rest
        v = np.einsum("nji,nj->ni", R, point_velocity(self.top_body, pt)
                      - point_velocity(self.bottom_body, pb))
        f = -self.stiffness * d - self.damping * v + self.preload
        return d, v, f

    def reference_wrenches(self, site_xpos, xipos, xmat, cvel, subtree_com, rootid):
        """The forces as ``xfrc_applied`` rows (nbody, 6): each element's force at its
        midpoint on the car body and its opposite on the bogie, moments about each COM."""
        _, _, f = self.reference_forces(site_xpos, xipos, xmat, cvel, subtree_com, rootid)
        R = xmat[self.bottom_body].reshape(-1, 3, 3)
        fw = np.einsum("nij,nj->ni", R, f)
        mid = 0.5 * (site_xpos[self.top_site] + site_xpos[self.bottom_site])
        out = np.zeros((xipos.shape[0], 6))
        for body, sign in ((self.top_body, 1.0), (self.bottom_body, -1.0)):
            np.add.at(out[:, :3], body, sign * fw)
            np.add.at(out[:, 3:], body, np.cross(mid - xipos[body], sign * fw))
        return out
