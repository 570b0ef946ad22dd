"""Public API: names, the plain function ``rl.simulate``, integrator strategies, docstring
examples."""

from __future__ import annotations

import doctest
import importlib
import types

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError, ParameterTypeError
from ridelab.integrators import by_name


def test_simulate_is_a_plain_function_and_the_package_is_timedomain():
    import ridelab.timedomain as td

    assert isinstance(rl.simulate, types.FunctionType) and rl.simulate is td.simulate
    assert rl.monte_carlo is td.monte_carlo
    for name in ("simulate", "monte_carlo", "SimulationResult", "MonteCarloResult", "RK4",
                 "Dopri5", "Newmark", "ScipyIVP", "time_metrics", "METHODS"):  # fmt: skip
        assert name in td.__all__
    assert rl.RK4 is td.RK4 and rl.Dopri5 is td.Dopri5


def test_integrator_names_and_objects_agree():
    car = rl.preset("elantra-quarter-car")
    b = rl.road.bump(0.01, start=0.0, duration=0.1)
    kw = dict(speed=10.0, duration=0.2, dt=1e-3)
    a = rl.simulate(car, b, **kw)
    c = rl.simulate(car, b, integrator=rl.RK4(1e-3), **kw)
    np.testing.assert_array_equal(a.states, c.states)
    d = rl.simulate(car, b, integrator=by_name("dopri5", rtol=1e-9, atol=1e-12), **kw)
    e = rl.simulate(car, b, integrator=rl.Dopri5(rtol=1e-9, atol=1e-12), **kw)
    np.testing.assert_array_equal(d.states, e.states)
    assert e.method == "dopri5" and a.method == "rk4"
    assert by_name("scipy-Radau") == rl.ScipyIVP("Radau") and by_name("newmark") == rl.Newmark()


@pytest.mark.parametrize(("kw", "replacement"), [
    ({"method": "dopri5", "rtol": 1e-9, "atol": 1e-12},
     r"integrator=rl\.Dopri5\(rtol=1e-09, atol=1e-12\)"),
    ({"method": "rk4"}, r"integrator=rl\.RK4\(\)"),
    ({"method": "newmark", "rtol": 1e-12}, r"integrator=rl\.Newmark\(tol=1e-12\)"),
    ({"method": "scipy-Radau"}, r"integrator=rl\.ScipyIVP\('Radau'\)"),
    ({"rtol": 1e-6}, r"integrator=rl\.Dopri5\(rtol=1e-06\)"),
    ({"max_steps": 10}, r"integrator=rl\.Dopri5\(max_steps=10\)"),
])  # fmt: skip
def test_removed_keywords_name_their_replacement(kw, replacement):
    car = rl.preset("elantra-quarter-car")
    b = rl.road.bump(0.01, start=0.0, duration=0.1)
    with pytest.raises(ParameterTypeError, match="was removed: pass " + replacement):
        rl.simulate(car, b, speed=10.0, duration=0.2, dt=1e-3, **kw)
    with pytest.raises(ParameterTypeError, match="was removed: pass " + replacement):
        rl.monte_carlo(car, rl.road.iso8608("C"), speed=10.0, n=2, duration=1.0, dt=1e-3, **kw)
    with pytest.raises(TypeError, match="unexpected keyword argument 'nope'"):
        rl.simulate(car, b, speed=10.0, duration=0.2, dt=1e-3, nope=1)
    with pytest.raises(ParameterTypeError, match=r"by_name\('dopri5'\)"):
        rl.simulate(car, b, speed=10.0, duration=0.2, dt=1e-3, integrator="dopri5")


def test_rk4_step_finer_than_the_output_grid():
    car = rl.preset("elantra-quarter-car")
    b = rl.road.bump(0.01, start=0.0, duration=0.1)
    fine = rl.simulate(car, b, speed=10.0, duration=0.2, dt=1e-3, integrator=rl.RK4(2.5e-4))
    ref = rl.simulate(car, b, speed=10.0, duration=0.2, dt=2.5e-4)
    assert fine.t.size == 201 and fine.dt == 1e-3
    # the same steps, every fourth one kept (outputs computed at the kept steps)
    np.testing.assert_allclose(fine.states, ref.states[::4], rtol=0, atol=1e-15)
    np.testing.assert_allclose(fine["body_acc"], ref["body_acc"][::4], rtol=1e-12, atol=1e-12)
    with pytest.raises(ParameterError, match="whole number of RK4 steps"):
        rl.simulate(car, b, speed=10.0, duration=0.2, dt=1e-3, integrator=rl.RK4(3e-4))


def test_dopri5_without_dt_uses_the_default_output_interval():
    car = rl.preset("elantra-quarter-car")
    b = rl.road.bump(0.01, start=0.0, duration=0.1)
    sim = rl.simulate(car, b, speed=10.0, duration=0.2, integrator=rl.Dopri5())
    assert sim.dt == 1e-3 and sim.t.size == 201


def test_initial_state_by_name():
    qc = rl.preset("bifurcation-quarter-car")
    h = rl.road.harmonic(0.2, frequency=4.0)
    sim = rl.simulate(qc, h, speed=20.0, duration=0.1, dt=1e-3,
                      initial_state={"body.z": -0.47, "body.z_dot": -2.29})  # fmt: skip
    assert sim.state("body.z")[0] == -0.47 and sim.state("body.z_dot")[0] == -2.29
    assert sim.state_names[:2] == ("body.z", "wheel.z")
    again = rl.simulate(qc, h, speed=20.0, duration=0.1, dt=1e-3, initial_state=sim.states[0])
    np.testing.assert_array_equal(again.states, sim.states)


def test_bad_integrator_arguments():
    with pytest.raises(ParameterError, match="RK4.dt = -1"):
        rl.RK4(-1.0)
    with pytest.raises(ParameterTypeError, match="Dopri5.max_steps"):
        rl.Dopri5(max_steps=1.5)
    with pytest.raises(ParameterError, match="ScipyIVP.method = 'Euler'"):
        rl.ScipyIVP("Euler")
    car = rl.preset("elantra-quarter-car")
    b = rl.road.bump(0.01, start=0.0, duration=0.1)
    with pytest.raises(ParameterTypeError, match="integrator = 'rk4'"):
        rl.simulate(car, b, speed=10.0, duration=0.2, dt=1e-3, integrator="rk4")


@pytest.mark.parametrize(
    "name",
    ["ridelab.timedomain.simulate", "ridelab.timedomain.ensemble", "ridelab.intervals",
     "ridelab.integrators.strategies", "ridelab.model.elements.control", "ridelab.model.system"],
)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
