"""Shared fixtures of the simulate tests: small models built from elements."""

from __future__ import annotations

import pytest

from ridelab.model import LinearSpringDamper, PointMass, RoadInput, Tyre, VehicleModel, at, road
from ridelab.model.builders import quarter_car_outputs


def linear_quarter_car(
    *,
    cs=1000.0,
    ct=0.0,
    lift_off=False,
    gravity=9.81,
    ks=16000.0,
    kt=160000.0,
    ms=250.0,
    mu=35.0,
    name="test-quarter-car",
):
    """A 2-DOF linear quarter car built from elements."""
    return VehicleModel(
        name=name,
        bodies=(PointMass(name="body", mass=ms), PointMass(name="wheel", mass=mu)),
        elements=(
            LinearSpringDamper(name="suspension", top=at("body"), bottom=at("wheel"), k=ks, c=cs),
            Tyre(name="tyre", top=at("wheel"), bottom=road("road"), k=kt, c=ct, lift_off=lift_off),
        ),
        road_inputs=(RoadInput("road"),),
        outputs=quarter_car_outputs(),
        gravity=gravity,
    )


@pytest.fixture
def make_quarter_car():
    """Factory of linear quarter cars (keywords of :func:`linear_quarter_car`)."""
    return linear_quarter_car
