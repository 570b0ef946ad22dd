"""The option objects are both the Python arguments and the scenario tables."""

from __future__ import annotations

import numpy as np
import pydantic
import pytest

import ridelab as rl
from ridelab.io import scenario as S
from ridelab.options import FrequencyGrid, IterationOptions, LyapunovOptions


def test_a_frequency_grid_is_an_f_argument():
    car = rl.preset("elantra-quarter-car")
    road = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
    grid = FrequencyGrid(fmin=0.1, fmax=40.0, n=400)
    a = rl.random_response(car, road, speed=20.0, f=grid)
    b = rl.random_response(car, road, speed=20.0, f=np.geomspace(0.1, 40.0, 400))
    np.testing.assert_array_equal(a.variance, b.variance)
    assert rl.frequency_response(car, FrequencyGrid(spacing="linear", n=10)).f[1] == pytest.approx(
        0.05 + (80.0 - 0.05) / 9
    )


def test_iteration_options_are_the_keywords_of_the_linearization():
    car = rl.preset("seed000-calibrated-half-car", alpha=0.8)
    road = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
    opts = IterationOptions(tol=1e-6, relaxation=0.8, max_iter=50)
    el = rl.equivalent_linearization(
        car, road, speed=20.0, f=FrequencyGrid(n=500), **opts.model_dump()
    )
    assert el.converged and el.tol == 1e-6


def test_scenario_tables_derive_from_the_options():
    assert issubclass(S.RandomSpec, FrequencyGrid) and issubclass(S.RandomSpec, LyapunovOptions)
    assert issubclass(S.LinearizationSpec, IterationOptions)
    spec = S.LinearizationSpec()
    assert spec.relaxation == IterationOptions().relaxation == "auto"
    assert S.RandomSpec().values().size == FrequencyGrid().n


@pytest.mark.parametrize(
    ("cls", "kw", "words"),
    [
        (FrequencyGrid, {"fmin": -1.0}, "fmin"),
        (FrequencyGrid, {"fmin": 5.0, "fmax": 1.0}, "must be > fmin"),
        (FrequencyGrid, {"n": 1}, "n"),
        (FrequencyGrid, {"fmax": float("inf")}, "finite"),
        (IterationOptions, {"relaxation": 1.5}, "relaxation"),
        (LyapunovOptions, {"pade_order": 0}, "pade_order"),
        (FrequencyGrid, {"nonsense": 1}, "nonsense"),
    ],
)
def test_bad_options_name_the_field(cls, kw, words):
    with pytest.raises(pydantic.ValidationError, match=words):
        cls(**kw)
