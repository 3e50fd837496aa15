"""Crosswind on the vehicle: the full and the reduced model alike."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from monorail_sim import reduced
from monorail_sim.full.cosim import CoSimulation
from monorail_sim.scenario import loads


def _scenario(wind_speed: float, model: str = "full"):
    text = (f"name: w\nspeed: 15.0\nmodel: {model}\ntrack:\n  segments:\n"
            f"    - {{type: straight, length: 200}}\n"
            f"wind: {{speed: {wind_speed}, direction_deg: 90}}\n"
            + ("settle: 1.0\n" if model == "full" else ""))  # the reduced model needs none
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return loads(text, "w.yaml")


def _steady(result, channel):
    return float(np.mean(result[channel][result.time > 4.0]))


@pytest.fixture(scope="module")
def runs():
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for w in (0.0, 3.0, 5.0):
            out[("full", w)] = CoSimulation(_scenario(w)).run(duration=6.0)
            out[("reduced", w)] = reduced.run(_scenario(w, "reduced"), duration=6.0)
    return out


def test_crosswind_pushes_leeward_and_offsets_grow_with_wind_speed(runs):
    for model in ("full", "reduced"):
        lat = [_steady(runs[(model, w)], "car_body/lateral") for w in (0.0, 3.0, 5.0)]
        roll = [_steady(runs[(model, w)], "car_body/roll") for w in (0.0, 3.0, 5.0)]
        # wind from the left (+y): the body moves to -y and rolls to leeward (top to -y,
        # positive roll about the track's x)
        assert abs(lat[0]) < 1e-9 and lat[0] > lat[1] > lat[2]
        assert roll[2] > roll[1] > 0.0


def test_full_and_reduced_models_agree_under_wind(runs):
    for channel in ("car_body/lateral", "car_body/roll", "bogie_front/lateral",
                    "bogie_rear/roll"):
        full, red = _steady(runs[("full", 5.0)], channel), _steady(runs[("reduced", 5.0)], channel)
        assert red == pytest.approx(full, rel=0.10), channel
