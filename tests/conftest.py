"""Shared fixtures of the monorail-sim test suite."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
# the scenarios with a route (not model: quarter_car, which runs over a road)
ROUTE_SCENARIOS = [p for p in SCENARIOS if "model: quarter_car" not in p.read_text()]


@pytest.fixture
def root() -> Path:
    """The repository's top folder."""
    return ROOT
