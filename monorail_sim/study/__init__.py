"""Studies of the model's parameters: sensitivity, calibration, controller tuning.

>>> from monorail_sim.study import load_sensitivity, run_sensitivity
>>> result = run_sensitivity(load_sensitivity("scenarios/studies/sensitivity_r200.yaml"))
>>> result.indices  # metric, parameter, mu*, its interval, mu, sigma

A study file names what it varies by path: any scenario field (``dampers.force_scale``) or
any entry of the scenario's parameter files (``vehicle.suspension.K6``,
:mod:`~monorail_sim.study.parameters`); :mod:`~monorail_sim.study.schema` checks the file,
:mod:`~monorail_sim.study.plan` every parameter set it makes, and
:mod:`~monorail_sim.study.evaluate` runs them on Dask, one folder each, kept across reruns.
:mod:`~monorail_sim.study.curving` gives the maximum curving speed as a continuous function
of the parameters.
"""

from monorail_sim.study.schema import StudyError
from monorail_sim.study.sensitivity import (
    Sensitivity,
    SensitivityResult,
    load_sensitivity,
    run_sensitivity,
)

__all__ = ["Sensitivity", "SensitivityResult", "StudyError", "load_sensitivity",
           "run_sensitivity"]
