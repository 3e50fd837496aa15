"""Shared fixtures of the monorail-sim test suite."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
# the scenarios with a route (not model: quarter_car, which runs over a road)
ROUTE_SCENARIOS = [p for p in SCENARIOS if "model: quarter_car" not in p.read_text()]

#: The thesis's Sec. 6.1 route at R 200 m (15 m/s, 5 % cant, ISO 8608 roughness, seed 1),
#: on which every controller's full-vehicle effect is measured against ``passive``.
R200 = ROOT / "scenarios" / "thesis_sec6_1_r200_passive.yaml"
#: The car body's channels a controller's effect is read from, besides the metrics.
BODY_CHANNELS = ("car_body/vertical", "car_body/lateral", "car_body/roll", "car_body/yaw")


def whole_r200(controller: str) -> tuple[dict, dict[str, np.ndarray]]:
    """Run the whole R 200 m route under one controller (its default parameters).

    Parameters
    ----------
    controller : str
        Controller name (``passive``, ``skyhook``, ``qlf``, ...).

    Returns
    -------
    (dict, dict)
        The run's summary (``metrics`` among it) and copies of :data:`BODY_CHANNELS`
        (the run's own buffer is let go).
    """
    from monorail_sim.run import run_scenario
    from monorail_sim.scenario import load, override

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the thesis route breaks eq. 2.15, 2.18 (it warns)
        sc = override(load(R200), {"controller.name": controller, "outputs.mcap": False,
                                   "outputs.rerun": False})
    result, summary = run_scenario(sc)
    assert summary["status"] == "complete", summary.get("message")
    return summary, {name: np.array(result[name]) for name in BODY_CHANNELS}


@pytest.fixture(scope="session")
def r200_passive() -> tuple[dict, dict[str, np.ndarray]]:
    """The R 200 m route with the dampers at 0 V: what every controller is held against."""
    return whole_r200("passive")


@pytest.fixture
def root() -> Path:
    """The repository's top folder."""
    return ROOT
