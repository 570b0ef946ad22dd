"""Shared models and roads of the random-vibration tests."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.model import LinearSpringDamper, Output, PointMass, RoadInput, VehicleModel, at, road


def sdof_model(m: float = 250.0, k: float = 16000.0, c: float = 1200.0) -> VehicleModel:
    """One mass on a spring–damper to the road, no gravity; output ``rel`` = body − road."""
    r = road("road")
    return VehicleModel(
        name="sdof",
        bodies=(PointMass(name="body", mass=m),),
        elements=(LinearSpringDamper(name="spring", top=at("body"), bottom=r, k=k, c=c),),
        road_inputs=(RoadInput("road"),),
        outputs=(
            Output("rel", "displacement", at("body") - r, unit="m"),
            Output("body_disp", "displacement", at("body"), unit="m"),
        ),
        gravity=0.0,
    )


@pytest.fixture(scope="session")
def sdof():
    return sdof_model()


@pytest.fixture(scope="session")
def quarter_car():
    return rl.preset("elantra-quarter-car")


@pytest.fixture(scope="session")
def half_car():
    return rl.preset("seed000-calibrated-half-car")


@pytest.fixture(scope="session")
def seed_road():
    return rl.road.iso8608(gd_n0=5.07e-4, n_min=1e-3, n_max=10.0)


@pytest.fixture(scope="session")
def f_std():
    return np.linspace(0.05, 80.0, 4000)
