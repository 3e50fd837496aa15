"""The control layer shared by every model: the controller contract, sensors and loop.

Controllers (the ``controllers`` package and any plugin) import :class:`Controller`,
:class:`Design` and :class:`Measurements` from here; the models close their loop through
:class:`ControlLoop`. Nothing here imports a model or a controller.
"""

from monorail_sim.control.contract import Controller, Design, Measurements, Mount
from monorail_sim.control.loop import ControlError, ControlLoop
from monorail_sim.control.sensors import Sensors

__all__ = ["ControlError", "ControlLoop", "Controller", "Design", "Measurements", "Sensors",
           "Mount"]
