"""Semi-active MR dampers: models, electrics, the vehicle's set.

- :mod:`~monorail_sim.dampers.lugre`: modified LuGre model, thesis eq. 2.6-2.13 (Table 2.1),
  with an exact update of its internal state;
- :mod:`~monorail_sim.dampers.bouc_wen`: Spencer et al. (1997) modified Bouc-Wen model,
  with a stable implicit sub-stepped update;
- :mod:`~monorail_sim.dampers.coil`: the first-order voltage lag (thesis eq. 3.3) and the coil
  (current, power and energy of thesis eq. 5.1);
- :mod:`~monorail_sim.dampers.actuator`: the ``monorail.mr_damper`` engine plugin's MJCF
  elements (tendon, actuator, sensors, attributes) and its state layout; the plugin
  (``plugins/src/mr_damper.cc``) is the one physics implementation, these modules its
  numpy reference;
- :mod:`~monorail_sim.dampers.set`: :class:`MRDamperSet`, and the LuGre helpers the
  controllers need (:func:`nominal_parameters`, :func:`desired_voltage`, and
  :func:`z_update`, the exact update of the LuGre state an observer runs);
- :mod:`~monorail_sim.dampers.params`: strict loader of ``params/mr_damper.yaml``.

Signs: ``stroke`` is extension (ends moving apart) positive; ``force`` is the force pushing
the two ends apart (a dissipating damper has force * stroke_rate <= 0); the models' own f
(thesis eq. 2.6) is the tension, -force. See :mod:`monorail_sim.dampers.set`.
"""

from monorail_sim.dampers.params import (
    DEFAULT_PATH,
    BoucWenParams,
    CoilParams,
    DamperParams,
    LuGreParams,
    load_params,
    parse_params,
)
from monorail_sim.dampers.lugre import z_update
from monorail_sim.dampers.set import MODELS, MRDamperSet, desired_voltage, nominal_parameters

__all__ = [
    "DEFAULT_PATH",
    "MODELS",
    "BoucWenParams",
    "CoilParams",
    "DamperParams",
    "LuGreParams",
    "MRDamperSet",
    "desired_voltage",
    "load_params",
    "nominal_parameters",
    "parse_params",
    "z_update",
]
