"""Shared fixtures: the default vehicle and its trim."""

from __future__ import annotations

import pytest

import supercav_env  # noqa: F401  (registers the ids)
from supercav_env import dynamics
from supercav_env.params import VehicleParams


@pytest.fixture(scope="session")
def params() -> VehicleParams:
    return VehicleParams()


@pytest.fixture(scope="session")
def trim_point(params: VehicleParams) -> tuple[float, float]:
    return dynamics.trim(params)
