"""Bad input to random_response and equivalent_linearization gives clear errors."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import EquilibriumError, ParameterError, ParameterTypeError, UnknownOutputError

F = np.linspace(0.1, 30, 100)


@pytest.mark.parametrize("fn", ["random_response", "equivalent_linearization"])
@pytest.mark.parametrize("speed", [0.0, -5.0, float("nan")])
def test_bad_speed(half_car, seed_road, fn, speed):
    with pytest.raises(ParameterError, match=r"speed = .*m/s"):
        getattr(rl, fn)(half_car, seed_road, speed=speed, f=F)


def test_speed_type(half_car, seed_road):
    with pytest.raises(ParameterTypeError, match="speed"):
        rl.random_response(half_car, seed_road, speed="20", f=F)


@pytest.mark.parametrize("fn", ["random_response", "equivalent_linearization"])
@pytest.mark.parametrize(
    ("f", "match"),
    [
        ([], "at least 2 frequencies"),
        ([5.0], "at least 2 frequencies"),  # one point would integrate to an RMS of 0
        ([1.0, 3.0, 2.0], "strictly increasing"),
        ([-1.0, 1.0], ">= 0"),
        ([[1.0, 2.0]], "1-D"),
        ([1.0, np.inf], r"f\[1\] = .*inf.*must be finite"),
    ],
)
def test_bad_frequencies(half_car, seed_road, fn, f, match):
    with pytest.raises(ParameterError, match=match):
        getattr(rl, fn)(half_car, seed_road, speed=20.0, f=f)


@pytest.mark.parametrize("fn", ["random_response", "equivalent_linearization"])
def test_unknown_output(half_car, seed_road, fn):
    with pytest.raises(UnknownOutputError, match="body_acc_nose.*available: body_acc_front"):
        getattr(rl, fn)(half_car, seed_road, speed=20.0, f=F, outputs=["body_acc_nose"])


def test_bad_method_and_solver(half_car, seed_road):
    with pytest.raises(ParameterError, match="method.*rl.monte_carlo"):
        rl.random_response(half_car, seed_road, speed=20.0, f=F, method="monte-carlo")
    with pytest.raises(ParameterError, match="solver"):
        rl.random_response(half_car, seed_road, speed=20.0, f=F, solver="fast")


def test_bad_road(half_car):
    with pytest.raises(ParameterTypeError, match="spectral road"):
        rl.random_response(half_car, "C", speed=20.0, f=F)


def test_unstable_linear_system(seed_road):
    """Seed 002's quarter car has negative linear damping (−250 N·s/m): self-exciting."""
    car = rl.preset("bifurcation-quarter-car", tyre_damping=0.0)
    with pytest.raises(EquilibriumError, match="not asymptotically stable"):
        rl.random_response(car, seed_road, speed=20.0, f=F)


def test_no_stable_equilibrium(seed_road):
    car = rl.preset("elantra-quarter-car").replace({"suspension.k1": 0.0})
    with pytest.raises(EquilibriumError):
        rl.random_response(car, seed_road, speed=20.0, f=F)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"tol": 0.0}, "tol = 0.0: must be finite and > 0"),
        ({"relaxation": 1.5}, r"relaxation = 1.5: must lie in \(0, 1\]"),
        ({"relaxation": 0}, "relaxation = 0"),
        ({"max_iter": 0}, "max_iter = 0: must be an int >= 1"),
    ],
)
def test_bad_iteration_settings(half_car, seed_road, kw, match):
    with pytest.raises(ParameterError, match=match):
        rl.equivalent_linearization(half_car, seed_road, speed=20.0, f=F, options=kw)


def test_lyapunov_options_only_with_the_lyapunov_method(half_car, seed_road):
    with pytest.raises(ParameterError, match="options = .*method='lyapunov' only"):
        rl.random_response(half_car, seed_road, speed=20.0, f=F, options={"pade_order": 2})
    with pytest.raises(ParameterError, match="pade_order = 0: must be an int >= 1"):
        rl.random_response(half_car, seed_road, speed=20.0, f=F, method="lyapunov",
                           options={"pade_order": 0})  # fmt: skip
    with pytest.raises(rl.errors.ParameterTypeError, match="now options=LyapunovOptions"):
        rl.random_response(half_car, seed_road, speed=20.0, f=F, pade_order=2)


def test_lazy_exports():
    import ridelab.spectral as sp

    assert rl.random_response is sp.random_response
    assert rl.equivalent_linearization is sp.equivalent_linearization
    for name in (
        "modes",
        "frequency_response",
        "frf_matrices",
        "RandomResponse",
        "EquivalentLinearization",
    ):
        assert hasattr(sp, name)
