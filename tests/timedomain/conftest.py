"""Shared fixtures of the simulate tests: small models (on preset structures where one serves)."""

from __future__ import annotations

import dataclasses

import pytest

import ridelab as rl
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
    """A 2-DOF linear quarter car: the Elantra preset with these masses, linear coefficients,
    tyre and gravity (its polynomial spring and damper have no higher terms), so that the
    tests share the preset's compiled kernel instead of compiling a structure of their own."""
    car = rl.preset("elantra-quarter-car").replace(
        {"body.mass": ms, "wheel.mass": mu, "suspension.k1": ks, "suspension_damper.c1": cs,
         "tyre.k": kt, "tyre.c": ct, "tyre.lift_off": lift_off}
    )  # fmt: skip
    return dataclasses.replace(car, name=name, gravity=gravity)


def _elements_quarter_car(*, cs, ct, lift_off, gravity, ks, kt, ms, mu, name="built"):
    """The same quarter car built from elements (a spring-damper and a tyre): the check that
    :func:`linear_quarter_car` is the model it says (tests/test_startup.py)."""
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
