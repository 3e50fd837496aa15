"""The baseline controllers: dampers removed, passive (0 V), constant voltage."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from monorail_sim.control import Controller, Design, Measurements


@dataclass(frozen=True)
class _NoParams:
    pass


class Uncontrolled(Controller):
    """No MR dampers on the vehicle: the conventional suspension alone."""

    Params = _NoParams
    attached = False
    sampled = False

    def step(self, meas: Measurements) -> np.ndarray:
        return np.zeros(len(self.design.damper_names))


class Passive(Controller):
    """MR dampers attached and left at 0 V (passive-off)."""

    Params = _NoParams
    sampled = False

    def step(self, meas: Measurements) -> np.ndarray:
        return np.zeros(len(self.design.damper_names))


@dataclass(frozen=True)
class ConstantParams:
    """Parameters of :class:`Constant`.

    Parameters
    ----------
    voltage : float
        Voltage applied to every damper [V]; 1.5 V as on the thesis's rig (Sec. 5).
    """

    voltage: float = 1.5

    def __post_init__(self) -> None:
        number = isinstance(self.voltage, (int, float)) and not isinstance(self.voltage, bool)
        if not number or not np.isfinite(self.voltage) or self.voltage < 0:
            raise ValueError(f"voltage: must be a finite number >= 0 V, got {self.voltage}")


class Constant(Controller):
    """Every damper held at one fixed voltage (passive-on)."""

    Params = ConstantParams
    sampled = False

    def check(self, design: Design) -> None:
        if self.params.voltage > design.v_max:
            raise ValueError(
                f"voltage: must be <= v_max = {design.v_max:g} V of the damper, got"
                f" {self.params.voltage:g}"
            )

    def step(self, meas: Measurements) -> np.ndarray:
        return np.full(len(self.design.damper_names), self.params.voltage)
