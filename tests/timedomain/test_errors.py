"""Bad input gets a clear error; unstable parameters a DivergenceError, never NaN."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import DivergenceError, ParameterError, ParameterTypeError
from ridelab.integrators import by_name
from ridelab.model import (
    PointMass,
    PolynomialDamper,
    PolynomialSpring,
    RoadInput,
    Tyre,
    VehicleModel,
    at,
    road,
)
from ridelab.model.builders import quarter_car_outputs


@pytest.fixture(scope="module")
def car():
    return rl.preset("seed000-calibrated-half-car", alpha=0.7)


@pytest.fixture(scope="module")
def bump():
    return rl.road.bump(0.02, start=0.1, duration=0.1)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf")])
def test_dt_must_be_positive(car, bump, dt):
    with pytest.raises(ParameterError, match="dt"):
        rl.simulate(car, bump, speed=20.0, duration=1.0, dt=dt)


@pytest.mark.parametrize("duration", [0.0, -2.0])
def test_duration_must_be_positive(car, bump, duration):
    with pytest.raises(ParameterError, match="duration"):
        rl.simulate(car, bump, speed=20.0, duration=duration, dt=1e-3)


def test_duration_must_be_whole_steps(car, bump):
    with pytest.raises(ParameterError, match="whole number of steps"):
        rl.simulate(car, bump, speed=20.0, duration=1.00035, dt=1e-3)


def test_dt_too_large_for_the_highest_frequency(car, bump):
    with pytest.raises(ParameterError, match=r"dt = 0\.04.*Hz.*use dt <="):
        rl.simulate(car, bump, speed=20.0, duration=1.0, dt=0.04)
    # the adaptive method only needs the grid to sample the fastest mode
    rl.simulate(car, bump, speed=20.0, duration=1.0, dt=0.02, integrator=rl.Dopri5())
    with pytest.raises(ParameterError, match="sample"):
        rl.simulate(car, bump, speed=20.0, duration=1.0, dt=0.05, integrator=rl.Dopri5())


def test_profile_shorter_than_the_run(car):
    prof = rl.road.synthesize(rl.road.iso8608("C"), length=100.0, dx=0.05, seed=1)
    with pytest.raises(ParameterError, match=r"profile covers 0–100 m.*longer profile"):
        rl.simulate(car, prof, speed=20.0, duration=10.0, dt=1e-3)


def test_time_history_shorter_than_the_run(car):
    t = np.linspace(0.0, 2.0, 201)
    rec = rl.road.from_arrays(t, 0.01 * np.sin(2 * np.pi * t), domain="time")
    with pytest.raises(ParameterError, match=r"ends at t = 2 s.*until 3 s"):
        rl.simulate(car, rec, speed=20.0, duration=3.0, dt=1e-3)
    rl.simulate(car, rec, speed=20.0, duration=2.0, dt=1e-3)  # the rear wheel reads 0 before


def test_unknown_method_output_and_excitation(car, bump):
    with pytest.raises(ParameterTypeError, match="integrator = 'euler'"):
        rl.simulate(car, bump, speed=20.0, duration=1.0, dt=1e-3, integrator="euler")
    with pytest.raises(ParameterError, match="method = 'euler'"):
        by_name("euler")
    with pytest.raises(KeyError, match="available"):
        rl.simulate(car, bump, speed=20.0, duration=1.0, dt=1e-3, outputs=["nope"])
    with pytest.raises(ParameterTypeError, match="road input"):
        rl.simulate(car, np.zeros(10), speed=20.0, duration=1.0, dt=1e-3)
    with pytest.raises(ParameterTypeError, match="spectral road"):
        rl.simulate(car, rl.road.iso8608("C"), speed=20.0, duration=1.0, dt=1e-3)
    with pytest.raises(ParameterError, match="speed"):
        rl.simulate(car, bump, speed=-1.0, duration=1.0, dt=1e-3)


def _model(spring, damper):
    return VehicleModel(
        name="unstable",
        bodies=(PointMass(name="body", mass=250.0), PointMass(name="wheel", mass=35.0)),
        elements=(
            spring(top=at("body"), bottom=at("wheel")),
            damper(top=at("body"), bottom=at("wheel")),
            Tyre(name="tyre", top=at("wheel"), bottom=road("road"), k=160000.0, lift_off=False),
        ),
        road_inputs=(RoadInput("road"),),
        outputs=quarter_car_outputs(),
    )


def test_negative_damping_diverges_with_time_and_state():
    car = _model(
        lambda **kw: PolynomialSpring(name="suspension", k1=16000.0, **kw),
        lambda **kw: PolynomialDamper(name="damper", c1=-3000.0, **kw),
    )
    b = rl.road.bump(0.01, start=0.0, duration=0.1)
    for integrator in (rl.RK4(), rl.Dopri5(), rl.ScipyIVP("RK45")):
        with pytest.raises(DivergenceError, match=r"at t = .* s.*state: body\.z") as info:
            rl.simulate(car, b, speed=10.0, duration=30.0, dt=1e-3, integrator=integrator)
        assert 0 < info.value.t < 30.0
        assert "body.z" in info.value.state


def test_softening_spring_escape_is_reported_not_nan():
    car = _model(
        lambda **kw: PolynomialSpring(name="suspension", k1=16000.0, k3=-1e5, **kw),
        lambda **kw: PolynomialDamper(name="damper", c1=500.0, **kw),
    )
    b = rl.road.bump(0.3, start=0.0, duration=0.2)
    with pytest.raises(DivergenceError, match="diverg|non-finite"):
        rl.simulate(car, b, speed=10.0, duration=5.0, dt=1e-3)


def test_stiff_mr_damper_with_rk4_suggests_dopri5():
    car = rl.preset("mr-half-vehicle")
    b = rl.road.bump(0.11, start=0.5, duration=0.25)
    with pytest.raises(DivergenceError, match=r"rl\.Dopri5\(\)"):
        rl.simulate(car, b, speed=20.0, duration=1.0, dt=1e-3)


def test_monte_carlo_needs_a_band_limited_road():
    """A rational road spectrum over all wavenumbers (n_min = 0, n_max = inf) cannot be
    synthesized: a RoadError naming the band, not a ZeroDivisionError."""
    from ridelab.errors import RoadError
    from ridelab.spectral import filtered_iso8608

    road = filtered_iso8608(2.56e-4, n_cut=0.01)
    with pytest.raises(RoadError, match=r"band \[n_min, n_max\] = \[0, inf\]"):
        rl.monte_carlo(rl.preset("elantra-quarter-car"), road, speed=20.0, n=2, duration=2.0,
                       dt=1e-3, seed=1)  # fmt: skip
