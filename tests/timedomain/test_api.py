"""Public API: names, the callable ``rl.simulate``, docstring examples."""

from __future__ import annotations

import doctest
import importlib

import pytest

import ridelab as rl


def test_simulate_is_callable_after_the_subpackage_is_imported():
    import ridelab.simulate as sim_pkg

    car = rl.preset("elantra-quarter-car")
    b = rl.road.bump(0.01, start=0.0, duration=0.1)
    a = rl.simulate(car, b, speed=10.0, duration=0.2, dt=1e-3)
    c = sim_pkg.simulate(car, b, speed=10.0, duration=0.2, dt=1e-3)
    assert (a.states == c.states).all()
    assert rl.monte_carlo is sim_pkg.monte_carlo
    for name in (
        "simulate",
        "monte_carlo",
        "SimulationResult",
        "MonteCarloResult",
        "SemiActiveDamper",
        "PIDActuator",
        "time_metrics",
        "METHODS",
    ):
        assert name in sim_pkg.__all__


@pytest.mark.parametrize("name", ["ridelab.simulate.core", "ridelab.model.elements.control"])
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
