"""The vehicle's MR dampers as one vectorised set.

Dampers in thesis eq. 2.50 order (FR, FM, FL, RR, RM, RL) for the vehicle.

Sign conventions (one set for the whole class)
----------------------------------------------
- ``stroke`` [m]: extension of the damper from its installed length, positive when the two
  ends move apart (the LVDT reading of ``monorail_sim.control.Measurements``); ``stroke_rate``
  [m/s] its rate.
- ``force`` [N]: the force the damper exerts PUSHING ITS TWO ENDS APART, along the damper
  axis: the co-simulation applies +force on the top end along bottom -> top and -force on
  the bottom end. A dissipating damper has force * stroke_rate <= 0 (apart from the small
  stiffness terms of the models and the Bouc-Wen accumulator preload). The thesis's f of
  eq. 2.6 (and Spencer's F) is the damper's TENSION: ``tension = -force``.
- ``desired_voltage`` takes the desired force in the same push-apart sign as ``force``.
- :mod:`monorail_sim.reduced.model` takes its damper forces as TENSION (f > 0 pulls the
  ends together, the thesis's sign): feed it ``MRDamperSet.tension``, not ``force``.

Time stepping: :meth:`MRDamperSet.step` is given the stroke and its rate at time t and the
voltage command held over [t, t + dt]; it clips the command to [0, v_max] (counting every
clipped damper-step in ``clipped_count``, never silently), advances the voltage lag, the coil
and the hysteresis state exactly (LuGre) or with a stable implicit sub-stepped update
(Bouc-Wen, sub-steps chosen per damper) to t + dt and returns the force there, from the
end-of-step states and the given stroke rate.

One physics implementation: the step is that of the ``monorail.mr_damper`` engine plugin
(``plugins/src/mr_damper.cc``), called through its C function ``monorail_mr_damper_step``
(ctypes); ``use_kernel=False`` steps with the numpy reference of ``lugre.py``,
``bouc_wen.py`` and ``coil.py`` instead, which the tests hold the plugin to. The states are
one array ``state`` of shape (n, 7) in the plugin state's layout
(:data:`monorail_sim.dampers.actuator.STATE`).
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Sequence

import numpy as np

import monorail_plugins
from monorail_sim.dampers import actuator, bouc_wen, coil, lugre
from monorail_sim.dampers.params import DamperParams, load_params

#: Damper models of :class:`MRDamperSet`.
MODELS = ("lugre", "bouc_wen")


class MRDamperSet:
    """N MR dampers of one model, stepped together.

    Parameters
    ----------
    model_name : str
        ``"lugre"`` (thesis eq. 2.6-2.7, 3.3) or ``"bouc_wen"`` (Spencer et al. 1997).
    params : DamperParams, optional
        Parameter file contents; the shipped ``params/mr_damper.yaml`` when omitted. The
        set simulates the SCALED coefficients (``force_scale``).
    n : int
        Number of dampers (the vehicle has six, thesis eq. 2.50 order).
    names : sequence of str, optional
        Damper names, used in error messages.
    use_kernel : bool
        Step with the plugin library's C step (default) or with the numpy reference.

    Attributes
    ----------
    force : numpy.ndarray
        Push-apart force after the last step [N], shape (n,). :meth:`step` returns this
        same array, overwritten by the next step: copy it to keep it.
    power : numpy.ndarray
        Electrical power v i at the end of the last step [W].
    energy : numpy.ndarray
        Electrical energy since :meth:`reset`, exact integral of v i [J].
    current : numpy.ndarray
        Coil current [A].
    z : numpy.ndarray
        Internal state [m]: LuGre z (|z| <= 1 / a0) or Bouc-Wen z (|z| <= z_max).
    y : numpy.ndarray
        Bouc-Wen internal displacement [m] (zeros for LuGre).
    voltage_command : numpy.ndarray
        Last command after clipping to [0, v_max] [V] (what the coil is driven with).
    voltage_applied : numpy.ndarray
        Voltage the force model sees, after clipping and the lag [V] (Bouc-Wen: u).
    clipped_count : numpy.ndarray of int
        Per damper, the number of steps whose command was outside [0, v_max] (a copy).
    state : numpy.ndarray
        Every state, shape (n, 7), columns :data:`monorail_sim.dampers.actuator.STATE`;
        ``z``, ``y``, ``voltage_applied``, ``current``, ``energy`` and ``power`` are views
        of its columns.
    """

    def __init__(self, model_name: str, params: DamperParams | None = None, n: int = 6, *,
                 names: Sequence[str] | None = None, use_kernel: bool = True) -> None:  # fmt: skip
        if model_name not in MODELS:
            raise ValueError(f"unknown MR damper model {model_name!r}; expected one of: "
                             f"{', '.join(MODELS)}")  # fmt: skip
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ValueError(f"n: must be an integer >= 1, got {n!r}")
        self.model_name = model_name
        self.params = load_params() if params is None else params
        self.n = int(n)
        self.names = tuple(names) if names is not None else tuple(f"damper[{i}]" for i in range(n))
        if len(self.names) != self.n:
            raise ValueError(f"names: expected {self.n} names, got {len(self.names)}")
        self.use_kernel = bool(use_kernel)
        self.v_max = self.params.v_max
        if model_name == "lugre":
            self.model = self.params.lugre_scaled()
        else:
            self.model = self.params.bouc_wen_scaled()
        self._numbers = np.array(actuator.numbers(self.params, 1.0), dtype=float)
        self._model_code = actuator.MODELS.index(model_name)
        self.state = np.zeros((self.n, len(actuator.STATE)))
        col = {key: self.state[:, k] for k, key in enumerate(actuator.STATE)}
        self.z, self.y, self.voltage_applied = col["z"], col["y"], col["voltage"]
        self.current, self.energy, self.power = col["current"], col["energy"], col["power"]
        self._clipped = col["clipped_steps"]
        self.force = np.zeros(self.n)
        self.voltage_command = np.zeros(self.n)
        self._c_args = None
        self.reset()

    @property
    def clipped_count(self) -> np.ndarray:
        """Per damper, the steps whose command was outside [0, v_max] (a copy)."""
        return self._clipped.astype(np.int64)

    def reset(self, stroke: np.ndarray | float | None = None) -> None:
        """Zero every state, count and output.

        Parameters
        ----------
        stroke : array_like, optional
            Initial stroke [m]; the Bouc-Wen internal displacement y starts there (so that
            y_dot = 0 at rest). Zero when omitted.
        """
        for a in (self.state, self.force, self.voltage_command):
            a[...] = 0.0
        self.y[:] = 0.0 if stroke is None else self._vector(stroke, "stroke")

    def _vector(self, value, name: str) -> np.ndarray:
        if (type(value) is np.ndarray and value.shape == (self.n,)
                and value.dtype == np.float64 and value.flags.c_contiguous):  # fmt: skip
            return value  # the hot path: the loop's own buffers, no copy
        a = np.asarray(value, dtype=float)
        if a.shape not in ((), (self.n,)):
            raise ValueError(f"{name}: expected a scalar or shape ({self.n},), got {a.shape}")
        return np.ascontiguousarray(np.broadcast_to(a, (self.n,)))

    def step(self, stroke, stroke_rate, voltage, dt: float) -> np.ndarray:
        """Advance all dampers by one step and return their forces.

        Parameters
        ----------
        stroke : array_like
            Stroke at the start of the step, extension positive [m], shape (n,) or scalar
            (the LuGre model does not use it).
        stroke_rate : array_like
            Stroke rate, held over the step [m/s], extension positive.
        voltage : array_like
            Voltage command held over the step [V]; outside [0, v_max] it is clipped and
            counted in ``clipped_count``.
        dt : float
            Step [s], > 0.

        Returns
        -------
        numpy.ndarray
            Push-apart force at the end of the step [N] (the ``force`` array itself).

        Raises
        ------
        ValueError
            For a non-finite input (naming the damper) or a step that is not > 0.
        """
        if not (isinstance(dt, int | float | np.floating) and math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt: must be a finite number > 0 s, got {dt!r}")
        dt = float(dt)
        x = self._vector(stroke, "stroke")
        xd = self._vector(stroke_rate, "stroke_rate")
        v = self._vector(voltage, "voltage")
        if self.use_kernel:
            bad = self._kernel_step(x, xd, v, dt)
        else:
            bad = self._reference_step(x, xd, v, dt)
        if bad >= 0:
            raise ValueError(
                f"{self.names[bad]}: non-finite input (stroke {x[bad]!r} m, stroke_rate "
                f"{xd[bad]!r} m/s, voltage {v[bad]!r} V)"
            )
        return self.force

    def _kernel_step(self, x, xd, v, dt) -> int:
        if self._c_args is None:
            # fixed buffers, their addresses taken once (ctypes' per-call lookups cost more
            # than the step itself)
            self._inputs = np.zeros((3, self.n))
            self._c_args = (self._model_code, self._numbers.ctypes.data, self.n,
                            *(row.ctypes.data for row in self._inputs))
            self._c_out = (self.state.ctypes.data, self.force.ctypes.data)
        inputs = self._inputs
        inputs[0], inputs[1], inputs[2] = x, xd, v
        bad = _c_step()(*self._c_args, dt, *self._c_out)
        if bad < 0:
            np.clip(v, 0.0, self.v_max, out=self.voltage_command)
        return bad

    def _reference_step(self, x, xd, v, dt) -> int:
        """The numpy reference of the plugin (same order of operations)."""
        finite = np.isfinite(xd) & np.isfinite(v)
        if self.model_name == "bouc_wen":
            finite &= np.isfinite(x)
        if not finite.all():
            return int(np.flatnonzero(~finite)[0])
        vc = np.clip(v, 0.0, self.v_max)
        self._clipped += vc != v
        self.voltage_command[:] = vc
        c = self.params.coil
        current, energy = coil.coil_step(self.current, vc, dt, c.resistance, c.inductance)
        self.current[:] = current
        self.energy += energy
        self.power[:] = vc * current
        if self.model_name == "lugre":
            p = self.model
            decay = coil.lag_factor(dt, p.lag_time_constant)
            self.voltage_applied[:] = coil.lag_step(self.voltage_applied, vc, decay)
            self.z[:] = lugre.z_update(self.z, xd, dt, p.a0)
            self.force[:] = -lugre.tension(p, self.z, xd, self.voltage_applied)
        else:
            # each damper with its own sub-steps (as the plugin: one instance per damper)
            for i in range(self.n):
                one = slice(i, i + 1)
                state = {"u": self.voltage_applied[one], "z": self.z[one], "y": self.y[one]}
                self.force[one] = -bouc_wen.step(self.model, self.v_max, state, x[one],
                                                 xd[one], vc[one], dt)  # fmt: skip
        return -1

    @property
    def tension(self) -> np.ndarray:
        """Damper tension, the thesis's f of eq. 2.6 (= -force) [N]."""
        return -self.force

    def _require_lugre(self, what: str) -> None:
        if self.model_name != "lugre":
            raise ValueError(
                f"{what}: defined for the LuGre model (thesis eq. 2.11-2.13), this set runs "
                f"{self.model_name!r}; use monorail_sim.dampers.{what}(params) for the "
                f"controller's nominal LuGre model"
            )

    def nominal_parameters(self) -> tuple[np.ndarray, np.ndarray]:
        """Parameter vectors theta_1 (3,), theta_2 (2,) of eq. 2.11.

        Of the scaled (simulated) coefficients.

        Raises
        ------
        ValueError
            For a Bouc-Wen set.
        """
        self._require_lugre("nominal_parameters")
        return lugre.nominal_parameters(self.model)

    def desired_voltage(self, force_desired, stroke_rate, z=None) -> tuple[np.ndarray, np.ndarray]:
        """Voltage that gives a desired force (eq. 2.13 inverted).

        Parameters
        ----------
        force_desired : array_like
            Desired push-apart force [N] (the sign of ``force``).
        stroke_rate : array_like
            Stroke rate, extension positive [m/s].
        z : array_like, optional
            Internal state (or its estimate) [m]; the set's own ``z`` when omitted.

        Returns
        -------
        voltage : numpy.ndarray
            Voltage in [0, v_max] [V].
        clipped : numpy.ndarray of bool
            True where the desired force is not achievable and the voltage was clipped.

        Raises
        ------
        ValueError
            For a Bouc-Wen set.
        """
        self._require_lugre("desired_voltage")
        zz = self.z if z is None else z
        return lugre.desired_voltage(self.model, self.v_max, -np.asarray(force_desired, float),
                                     stroke_rate, zz)  # fmt: skip


_C_STEP = None


def _c_step():
    """``monorail_mr_damper_step`` of the plugin library, typed once."""
    global _C_STEP
    if _C_STEP is None:
        fn = monorail_plugins.load().monorail_mr_damper_step
        fn.restype = ctypes.c_int
        p, c_int = ctypes.c_void_p, ctypes.c_int
        fn.argtypes = [c_int, p, c_int, p, p, p, ctypes.c_double, p, p]
        _C_STEP = fn
    return _C_STEP


def nominal_parameters(params: DamperParams | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 2.11 parameter vectors of the scaled LuGre model.

    Parameters
    ----------
    params : DamperParams, optional
        Parameter file contents; the shipped file when omitted.

    Returns
    -------
    theta1 : numpy.ndarray
        [sigma_a N/m, sigma_0 N/(m V), sigma_1 a0 N s/m^2].
    theta2 : numpy.ndarray
        [sigma_1 + sigma_2 N s/m, sigma_b N s/(m V)].
    """
    params = load_params() if params is None else params
    return lugre.nominal_parameters(params.lugre_scaled())


def desired_voltage(force_desired, stroke_rate, z,
                    params: DamperParams | None = None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Voltage for a desired push-apart force (eq. 2.13 inverted).

    Uses the scaled LuGre model of the parameter file.

    Parameters
    ----------
    force_desired : array_like
        Desired push-apart force [N] (= minus the tension f of eq. 2.6).
    stroke_rate : array_like
        Stroke rate, extension positive [m/s].
    z : array_like
        Internal state (or its estimate) [m].
    params : DamperParams, optional
        Parameter file contents; the shipped file when omitted.

    Returns
    -------
    voltage : numpy.ndarray
        Voltage in [0, v_max] [V].
    clipped : numpy.ndarray of bool
        True where the desired force is not achievable and the voltage was clipped.
    """
    params = load_params() if params is None else params
    return lugre.desired_voltage(params.lugre_scaled(), params.v_max,
                                 -np.asarray(force_desired, float), stroke_rate, z)  # fmt: skip
