"""The vehicle's twenty tires as arrays, with the tire model plugin of each group.

Tires are ordered by group (8 running, 8 guide, 4 stabilizing; front bogie first within
each group), so that a group is a contiguous slice of every per-tire array. The
``monorail.guideway_contact`` plugin computes the forces (its configuration:
:meth:`TireSet.plugin_config`); the Python tire model instances give it their parameters
and are its reference, called once on a group's slice. The guide and stabilizing tires
are pressed onto the beam by a geometric interference: their unloaded radius is the
wheel's radius plus ``preload / radial stiffness`` (thesis Table 2.4: 9.75 kN is 30 mm at
325 kN/m).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from monorail_sim import registry
from monorail_sim.contact import GUIDE, RUNNING, STABILIZING
from monorail_sim.tires.base import TireGroupParams
from monorail_sim.track.roughness import SURFACES
from monorail_sim.vehicle import names
from monorail_sim.vehicle.mjcf import config_numbers, guideway_config

GROUPS = ("running", "guide", "stabilizing")
_GROUP_CODE = {"running": RUNNING, "guide": GUIDE, "stabilizing": STABILIZING}
_GROUP_TIRES = {"running": names.RUNNING_TIRES, "guide": names.GUIDE_TIRES,
                "stabilizing": names.STAB_TIRES}
_SURFACE_PREFIX = {"running": "run", "guide": "guide", "stabilizing": "stab"}


def group_params(params, group: str) -> TireGroupParams:
    """The tire-model parameters of one group from the vehicle parameter file.

    The thesis gives no aligning stiffness for guide and stabilizing tires (their
    'lateral' direction is the vehicle's vertical): zero; one relaxation length serves
    both slip directions.
    """
    t = getattr(params.tires, group)
    radial = {"running": ("K2", "C2", "Ky2"), "guide": ("K3", "C3", "Ky3"),
              "stabilizing": ("K4", "C4", "Ky4")}[group]
    return TireGroupParams(
        radial_stiffness=getattr(t, radial[0]),
        radial_damping=getattr(t, radial[1]),
        cornering_stiffness=getattr(t, radial[2]),
        aligning_stiffness=getattr(t, "Ktz", 0.0),
        longitudinal_stiffness=t.Kx,
        friction=t.mu,
        relaxation_length_lateral=t.relaxation_length,
        relaxation_length_longitudinal=t.relaxation_length,
    )


@dataclass
class TireSet:
    """Per-tire constants (arrays of length 20) and the model of each group.

    Attributes
    ----------
    names : tuple of str
        Wheel body names in array order.
    body, group, side, surface, radius, offset, axis_local : numpy.ndarray
        Per-tire constants: the contact plugin's configuration (:meth:`plugin_config`)
        and the inputs of :func:`monorail_sim.contact.contact_reference`.
    max_deflection : numpy.ndarray
        Per tire the deflection past which it is flat to its hub [m] (the wheel's
        unloaded radius): the contact plugin flags a run that goes past it.
    slices : dict
        Group name -> slice of the arrays.
    models : dict
        Group name -> tire model instance (from the ``monorail_sim.tire_models`` plugins).
    sigma : dict
        Group name -> (lateral, longitudinal) relaxation length [m].
    model_names : dict
        Group name -> the scenario's tire model name (the plugin's table knows the same).
    """

    names: tuple[str, ...]
    body: np.ndarray
    group: np.ndarray
    side: np.ndarray
    surface: np.ndarray
    radius: np.ndarray
    offset: np.ndarray
    axis_local: np.ndarray
    max_deflection: np.ndarray
    slices: dict
    models: dict
    sigma: dict
    model_names: dict

    @classmethod
    def build(cls, model: mujoco.MjModel, params, tires_spec, preload: float) -> "TireSet":
        """Collect the tires of the model and instantiate each group's tire model.

        Parameters
        ----------
        model : mujoco.MjModel
            The vehicle.
        params : VehicleParams
            Vehicle parameters.
        tires_spec : scenario ``tires`` section
            Per group: ``model`` (plugin name) and ``params``.
        preload : float
            Guide and stabilizing tire pre-pressure [N].
        """
        rows, slices, models, sigma = [], {}, {}, {}
        for group in GROUPS:
            spec = getattr(tires_spec, group)
            gp = group_params(params, group)
            cls_ = registry.load(registry.TIRE_MODELS, spec.model)
            models[group] = cls_.from_config(gp, dict(spec.params))
            sigma[group] = (gp.relaxation_length_lateral, gp.relaxation_length_longitudinal)
            radius = flat = getattr(params.tires, group).radius
            offset = 0.0
            if group != "running":
                radius += preload / gp.radial_stiffness
                offset = params.geometry.beam_width / 2.0
            start = len(rows)
            for bogie in names.BOGIES:
                for tire in _GROUP_TIRES[group]:
                    body = model.body(names.wheel(bogie, tire)).id
                    jnt = model.joint(names.spin_joint(bogie, tire)).id
                    side = 1.0 if tire.endswith("L") or tire[-2] == "L" else -1.0
                    surface = SURFACES.index(f"{_SURFACE_PREFIX[group]}_{'L' if side > 0 else 'R'}")
                    rows.append((names.wheel(bogie, tire), body, _GROUP_CODE[group], side,
                                 surface, radius, offset, model.jnt_axis[jnt].copy(), flat))
            slices[group] = slice(start, len(rows))
        cols = list(zip(*rows))
        return cls(
            names=tuple(cols[0]),
            body=np.array(cols[1], dtype=np.int64),
            group=np.array(cols[2], dtype=np.int64),
            side=np.array(cols[3], dtype=float),
            surface=np.array(cols[4], dtype=np.int64),
            radius=np.array(cols[5], dtype=float),
            offset=np.array(cols[6], dtype=float),
            axis_local=np.ascontiguousarray(np.array(cols[7], dtype=float)),
            max_deflection=np.array(cols[8], dtype=float),
            slices=slices, models=models, sigma=sigma,
            model_names={g: getattr(tires_spec, g).model for g in GROUPS},
        )

    def plugin_config(self, guideway_file=None, tangential: bool = True,
                      straight_beam: tuple[float, float] | None = None) -> dict[str, str]:
        """Configuration of the ``monorail.guideway_contact`` plugin for these tires.

        Parameters
        ----------
        guideway_file : path-like, optional
            The scenario's guideway file (``track.guideway_file``).
        tangential : bool
            Slip forces on (off: normal forces only, a frictionless beam).
        straight_beam : (float, float), optional
            Instead of a file: a straight level smooth beam along world x from x0, of a
            length [m] (the committed test scene).
        """
        config = guideway_config(guideway_file, straight_beam)
        config.update({
            "wheels": " ".join(self.names),
            "spin_axis": config_numbers(self.axis_local),
            "group": " ".join(str(int(g)) for g in self.group),
            "side": config_numbers(self.side),
            "surface": " ".join(str(int(s)) for s in self.surface),
            "radius_m": config_numbers(self.radius),
            "offset_m": config_numbers(self.offset),
            "max_deflection_m": config_numbers(self.max_deflection),
            "tangential": "1" if tangential else "0",
        })
        for group in GROUPS:
            config[f"{group}_model"] = self.model_names[group]
            config[f"{group}_params"] = config_numbers(self.models[group].plugin_params)
            config[f"{group}_relaxation_m"] = config_numbers(self.sigma[group])
        return config

    @property
    def n(self) -> int:
        """Number of tires."""
        return self.body.size
