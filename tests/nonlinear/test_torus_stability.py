"""Stability of quasi-periodic tori (rl.nonlinear.torus_stability): transverse Lyapunov
exponents of the variational equation along the torus. Oracles: first-order averaging of the
forced Rayleigh oscillator (transverse exponent −εa²/4), scipy solve_ivp of its closed-form
ODE (distance to the torus falling or growing like exp(λt)), and a time simulation of seed
002's car converging onto its torus at 3.5 Hz."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import ridelab as rl
from ridelab.errors import ParameterError, ParameterTypeError
from ridelab.model.ports import at


def _rayleigh(eps):
    """x'' − ε(ẋ − ẋ³/3) + x = F(t) from elements (as tests/nonlinear/test_quasi_periodic.py):
    a unit mass, a unit spring, a PolynomialDamper c1 = −ε, c3 = ε/3."""
    from ridelab.model.bodies import PointMass
    from ridelab.model.elements import PolynomialDamper, PolynomialSpring
    from ridelab.model.ports import road
    from ridelab.model.vehicle import Output, RoadInput, VehicleModel

    top, ground = at("mass"), road("ground")
    return VehicleModel(
        name=f"rayleigh-{eps:g}", bodies=(PointMass(name="mass", mass=1.0),),
        elements=(PolynomialSpring(name="spring", top=top, bottom=ground, k1=1.0),
                  PolynomialDamper(name="damper", top=top, bottom=ground, c1=-eps,
                                   c3=eps / 3)),
        road_inputs=(RoadInput("ground"),),
        outputs=(Output("disp", "displacement", top, unit="m", description="displacement"),),
        gravity=0.0,
    )  # fmt: skip

W, F = 2.5, 1.0  # rad/s, N: Rayleigh forcing (no resonance of order <= 4)
B = F / (W * W - 1)
A2 = 4 - 2 * (B * W) ** 2  # averaging: the free line's amplitude squared


@pytest.fixture(scope="module")
def rayleigh_tori():
    exc = rl.HarmonicForce(at("mass"), F, np.pi / 2)
    q = rl.nonlinear.quasi_periodic(_rayleigh(0.1), W / (2 * np.pi), excitation=exc,
                                    harmonics=(3, 3))  # fmt: skip
    # ε < 0: the same torus repels; Newton from the attracting one finds it
    qn = rl.nonlinear.quasi_periodic(_rayleigh(-0.1), W / (2 * np.pi), excitation=exc,
                                     harmonics=(3, 3), initial_guess=q)  # fmt: skip
    return {0.1: q, -0.1: qn}


def _distance(qp, t, X, scale):
    """Distance of states X (at times t) to the torus curve θ₁ = ω₁t, min over θ₂."""
    return qp.distance(t, X, scale)


@pytest.mark.parametrize("eps", [0.1, -0.1])
def test_rayleigh_exponent_equals_averaging(rayleigh_tori, eps):
    # averaging: da/dt = (ε/2) a (1 − (a² + 2B²ω²)/4) → λ = −εa²/4 = ∓0.08866 1/s; measured
    # −0.08871 / +0.08871 (5e-5 off: the O(ε²) of averaging), intervals ±0.0024 (200 periods)
    st = rl.nonlinear.torus_stability(rayleigh_tori[eps], periods=200)
    lam = -eps * A2 / 4
    assert st.exponents.shape == (1,)
    assert abs(st.largest - lam) < 5e-4
    assert st.ci[0, 0] < lam < st.ci[0, 1]
    assert st.stable is (eps > 0)
    assert abs(st.tangent_exponent) < 5e-3  # measured 8e-4 / 1.1e-3: the zero exponent
    # Σλ + λ_tangent = ⟨trace J⟩ up to the record ends (measured 1.2e-3 1/s)
    assert st.liouville_error < 5e-3


def test_interval_narrows_with_the_record(rayleigh_tori):
    # the batch-means interval narrows with the record: on a quasi-periodic (deterministic)
    # record a block mean of the bounded per-period growth errs by O(1/length), so like
    # 1/periods, not 1/sqrt(periods): measured 0.0079 → 0.0018 1/s (ratio 4.4) from 100 to
    # 400 periods; each interval holds the averaging value
    lam = -0.1 * A2 / 4
    widths = []
    for n in (100, 400):
        st = rl.nonlinear.torus_stability(rayleigh_tori[0.1], periods=n)
        assert st.ci[0, 0] < lam < st.ci[0, 1]
        widths.append(st.ci[0, 1] - st.ci[0, 0])
    assert 2.5 < widths[0] / widths[1] < 8.0


@pytest.mark.parametrize("eps", [0.1, -0.1])
def test_rayleigh_time_domain_moves_at_the_predicted_rate(rayleigh_tori, eps):
    # x'' = ε(ẋ − ẋ³/3) − x + F cos ωt by scipy's DOP853 (rtol 1e-11), sampled once a forcing
    # period: ε > 0 started 0.3 off the torus comes back, ε < 0 started on it leaves (from the
    # series' truncation error, ~5e-3 at H = (3, 3)); over the distances 0.01–0.3 (above that
    # floor, below the nonlinear range) the log distance's slope is the exponent: measured
    # −0.0906 / +0.0906 1/s against −0.0887 / +0.0887 (2.1 % both); asserted within 10 %
    qp = rayleigh_tori[eps]
    lam = rl.nonlinear.torus_stability(qp, periods=200).largest
    T = 2 * np.pi / W
    x0 = qp.x0 + (np.array([0.3, 0.0]) if eps > 0 else np.zeros(2))

    def rhs(t, y):
        return [y[1], eps * (y[1] - y[1] ** 3 / 3) - y[0] + F * np.cos(W * t)]

    n = 40 if eps > 0 else 25
    t = T * np.arange(n + 1)
    sol = solve_ivp(rhs, (0, t[-1]), x0, method="DOP853", rtol=1e-11, atol=1e-12, t_eval=t)
    assert sol.success
    d = _distance(qp, t, sol.y.T, np.ones(2))
    keep = (d > 1e-2) & (d < 0.3)
    slope = np.polyfit(t[keep], np.log(d[keep]), 1)[0]
    assert keep.sum() >= 8
    assert slope == pytest.approx(lam, rel=0.1)
    assert bool(d[-1] < d[0]) == (eps > 0)


@pytest.fixture(scope="module")
def car_qp(qc):
    return rl.nonlinear.quasi_periodic(qc, 3.5, 0.01, harmonics=(4, 4))


def test_car_torus_attracts_and_a_simulation_converges_onto_it(qc, car_qp):
    # seed 002 at 3.5 Hz: largest transverse exponent −0.58 1/s (interval [−0.68, −0.49] over
    # 400 periods), the pair −4.28 ± …; a start 5 % off in body.z falls to the series' floor
    # (<= 2.7e-3 of the scaled states, the truncation at H = (4, 4)) within 4 s, stays there
    qp = car_qp
    st = qp.stability(periods=200)
    assert st.stable is True and st.ci[0, 1] < 0
    assert np.all(st.exponents[1:] < st.largest)
    assert abs(st.tangent_exponent) < 0.1 and st.liouville_error < 0.2
    scale = qp.evaluate(np.linspace(0, 50, 5000)).std(axis=0)
    x0 = qp.x0.copy()
    x0[0] += 0.05 * scale[0]
    T = 1 / 3.5
    sim = rl.simulate(qc, rl.road.harmonic(0.01, frequency=3.5), speed=0.0, duration=40 * T,
                      dt=T / 400, initial_state=x0)  # fmt: skip
    k = np.arange(0, sim.t.size, 400)
    d = _distance(qp, sim.t[k], sim.states[k], scale)
    assert d[0] > 0.03 and d[14:].max() < d[0] / 10  # measured 2.7e-3 (the floor) vs 0.035


def test_stability_stored_on_the_branch_equals_the_single_torus(qc, car_qp):
    # 3.5 → 3.52 Hz with the exponents at every point: the last one against torus_stability
    # of an independent quasi_periodic solve at that frequency (the same torus to the Newton
    # tolerance): measured 2.4e-9 1/s apart, and at the start point (the same orbit, rebuilt
    # from the branch's coefficients) 1.8e-10 on one x86 machine, 1.2e-9 on another (AMD EPYC):
    # 40 periods of exponents follow the round-off of the rebuilt orbit
    tb = rl.nonlinear.continue_torus(car_qp, 3.52, stability=True,
                                     stability_options={"periods": 40},
                                     step={"initial": 0.25, "maximum": 0.5})  # fmt: skip
    assert 3 <= len(tb) <= 8
    assert tb.termination == "reached stop" and len(tb.stability) == len(tb)
    first = rl.nonlinear.torus_stability(car_qp, periods=40)
    np.testing.assert_allclose(tb.stability[0].exponents, first.exponents, rtol=0, atol=1e-8)
    other = rl.nonlinear.quasi_periodic(qc, 3.52, 0.01, harmonics=(4, 4))
    last = rl.nonlinear.torus_stability(other, periods=40)
    np.testing.assert_allclose(tb.stability[-1].exponents, last.exponents, rtol=0, atol=1e-8)
    assert np.all(tb.largest_exponent < 0)
    assert tb.to_xarray()["largest_exponent"].values[-1] == tb.stability[-1].largest


def test_bad_input_is_named(rayleigh_tori):
    q = rayleigh_tori[0.1]
    with pytest.raises(ParameterTypeError, match="expected a QuasiPeriodicOrbit"):
        rl.nonlinear.torus_stability([1, 2])
    with pytest.raises(ParameterError, match="periods"):
        rl.nonlinear.torus_stability(q, periods=5)
    import dataclasses

    bare = dataclasses.replace(q, context=None)
    with pytest.raises(ParameterTypeError, match="context"):
        bare.stability()
    with pytest.raises(ParameterTypeError, match="context"):
        rl.nonlinear.torus_stability(bare)


def test_docstring_example_runs():
    import doctest
    import importlib

    mod = importlib.import_module("ridelab.nonlinear.torus_stability")
    assert doctest.testmod(mod, optionflags=doctest.ELLIPSIS).failed == 0
