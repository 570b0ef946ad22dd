"""The option objects are both the Python arguments and the scenario tables."""

from __future__ import annotations

import doctest
import inspect

import numpy as np
import pydantic
import pytest

import ridelab as rl
import ridelab.options
from ridelab.errors import ParameterError, ParameterTypeError
from ridelab.io import scenario as S
from ridelab.options import FrequencyGrid, IterationOptions, LyapunovOptions, PeriodicOptions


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


def test_iteration_options_are_the_options_of_the_linearization():
    car = rl.preset("seed000-calibrated-half-car", alpha=0.8)
    road = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
    opts = IterationOptions(tol=1e-6, relaxation=0.8, max_iter=50)
    f = FrequencyGrid(n=500)
    el = rl.equivalent_linearization(car, road, speed=20.0, f=f, options=opts)
    assert el.converged and el.tol == 1e-6 and el.history[0]["relaxation"] == 0.8
    same = rl.equivalent_linearization(car, road, speed=20.0, f=f, options=opts.model_dump())
    assert same.rms == el.rms
    with pytest.raises(ParameterTypeError, match=r"now options=IterationOptions\(tol=1e-06\)"):
        rl.equivalent_linearization(car, road, speed=20.0, f=f, tol=1e-6)
    with pytest.raises(ParameterError, match="relaxation = 1.5: must lie in"):
        rl.equivalent_linearization(car, road, speed=20.0, f=f, options={"relaxation": 1.5})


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
        (PeriodicOptions, {"steps_per_period": 8}, "steps_per_period = 8: must be an int >= 16"),
        (PeriodicOptions, {"samples_per_period": 30}, "samples_per_period = 30: must divide"),
        (PeriodicOptions, {"divergence_limit": float("inf")}, "divergence_limit = inf"),
        (PeriodicOptions, {"lyapunov": "yes"}, "lyapunov = 'yes' \\(str\\): expected True"),
        (PeriodicOptions, {"transient": 10}, "transient"),
    ],
)
def test_bad_options_name_the_field(cls, kw, words):
    with pytest.raises(pydantic.ValidationError, match=words):
        cls(**kw)


PERIODIC = [rl.periodic_response, rl.sweep_response, rl.nonlinear.regime_map, rl.basins,
            rl.nonlinear.lyapunov_spectrum]  # fmt: skip


@pytest.mark.parametrize("function", PERIODIC, ids=lambda f: f.__name__)
def test_the_periodic_analyses_take_one_options_object(function):
    params = inspect.signature(function).parameters
    assert params["options"].kind is inspect.Parameter.KEYWORD_ONLY
    assert not set(params) & set(PeriodicOptions.model_fields)  # no flat copies of the fields
    assert "periods" not in params and "n_batches" not in params


def test_periodic_options_are_frozen_and_a_dict_changes_the_default():
    opts = PeriodicOptions(transient_periods=10)
    with pytest.raises(pydantic.ValidationError):
        opts.transient_periods = 20
    from ridelab.nonlinear.basins import DEFAULT_OPTIONS
    from ridelab.options import options_of

    assert options_of(PeriodicOptions, None, default=DEFAULT_OPTIONS).record_periods == 64
    changed = options_of(PeriodicOptions, {"transient_periods": 5}, default=DEFAULT_OPTIONS)
    assert (changed.transient_periods, changed.record_periods) == (5, 64)
    assert options_of(PeriodicOptions, opts, default=DEFAULT_OPTIONS) is opts  # as it is
    assert opts.recorded_per_period == 200 and opts.out_every == 1 and opts.n_periods == 110


def test_option_examples_run():
    result = doctest.testmod(ridelab.options)
    assert result.attempted > 0 and result.failed == 0
