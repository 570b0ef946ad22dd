"""Equivalent linearization: convergence, consistency with PEM, element types, failure paths."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ConvergenceError


def test_linear_model_equals_pem(half_car, seed_road, f_std):
    """α = 1 (and lift-off improbable): EL ≈ tangent PEM (only the tyres' lift-off EL differs)."""
    el = rl.equivalent_linearization(half_car, seed_road, speed=20.0, f=f_std)
    ref = rl.random_response(half_car, seed_road, speed=20.0, f=f_std)
    assert el.converged
    for o in ("body_acc_front", "sws_rear", "dtl_front"):
        assert el.response.rms[o] == pytest.approx(ref.rms[o], rel=2e-3)


@pytest.mark.parametrize("alpha", [0.9, 0.7, 0.5])
def test_bouc_wen_converges_and_is_consistent(seed_road, f_std, alpha):
    car = rl.preset("seed000-calibrated-half-car", alpha=alpha)
    el = rl.equivalent_linearization(car, seed_road, speed=20.0, f=f_std, options={"tol": 1e-6})
    assert el.converged and el.epsilon < 1e-6
    assert el.iterations == len(el.history) > 2
    hist = el.history_dataframe()
    assert hist["epsilon"].iloc[-1] == el.epsilon
    # fixed point: the element stats of the final response give back its coefficients
    e = el.system.model.element("front_suspension")
    st = el.element_stats["front_suspension"]
    lin = e.equivalent_linear(st, speed=20.0)
    np.testing.assert_allclose(lin.rate_z, el.coefficients["front_suspension"].rate_z, rtol=1e-5)
    # Wen's coefficients: ż = −c_e δ̇ − k_e z with k_e > 0 and a Bouc–Wen state in the system
    assert lin.rate_z[0, 0] < 0
    assert "front_suspension.z" in el.system.state_names
    # the Bouc-Wen state std is below its saturation A/(β+γ) = 10 mm
    assert 0 < np.sqrt(st.cov[2, 2]) < 0.01


def test_hysteresis_softens_the_body_mode(seed_road, f_std):
    f1 = []
    for alpha in (1.0, 0.7, 0.5):
        car = rl.preset("seed000-calibrated-half-car", alpha=alpha)
        el = rl.equivalent_linearization(car, seed_road, speed=20.0, f=f_std)
        f1.append(el.response.peak_frequencies("body_acc_front", band=(0.2, 3.0))[0])
    assert f1[0] > f1[1] > f1[2] > np.sqrt(0.5) * f1[0]


def test_relaxation_fixed_and_auto_reach_the_same_point(seed_road, f_std):
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    a = rl.equivalent_linearization(car, seed_road, speed=20.0, f=f_std,
                                  options={"relaxation": 0.5, "tol": 1e-6})
    b = rl.equivalent_linearization(car, seed_road, speed=20.0, f=f_std, options={"tol": 1e-6})
    assert a.converged and b.converged
    assert a.history[0]["relaxation"] == 0.5
    assert a.rms["body_acc_rear"] == pytest.approx(b.rms["body_acc_rear"], rel=1e-5)


def test_not_converged_raises_or_reports(seed_road, f_std):
    car = rl.preset("seed000-calibrated-half-car", alpha=0.5)
    with pytest.raises(ConvergenceError, match="not converged after 2 iterations"):
        rl.equivalent_linearization(car, seed_road, speed=20.0, f=f_std, options={"max_iter": 2})
    el = rl.equivalent_linearization(
        car, seed_road, speed=20.0, f=f_std, options={"max_iter": 2}, raise_on_failure=False
    )
    assert not el.converged and el.iterations == 2 and el.epsilon > el.tol
    assert "not converged" in el.message


def test_polynomial_spring_quarter_car_with_means(f_std):
    """Asymmetric polynomial spring (k2 ≠ 0): Gauss–Hermite coefficients and a mean shift."""
    car = rl.preset("elantra-quarter-car-nl-spring")
    road = rl.road.iso8608("D", n_min=1e-3, n_max=10.0)
    el = rl.equivalent_linearization(car, road, speed=20.0, f=f_std)
    assert el.converged
    st = el.element_stats["suspension"]
    eq = rl.model.static_equilibrium(car, speed=20.0)
    e = car.element("suspension")
    s = np.sqrt(st.cov[0, 0])
    d0 = st.mean[0]
    # E[∂f/∂δ] of f = k0 + k1 d + k2 d² + k3 d³ for d ~ N(d0, s²)
    k_exact = e.k1 + 2 * e.k2 * d0 + 3 * e.k3 * (d0**2 + s**2)
    assert e.equivalent_linear(st, speed=20.0).k == pytest.approx(k_exact, rel=1e-8)
    assert el.coefficients["suspension"].k == pytest.approx(k_exact, rel=1e-3)  # within tol
    # mean-force balance: E[f] equals the static force
    assert el.coefficients["suspension"].f0 == pytest.approx(eq.forces["suspension"], rel=1e-3)
    # the mean moved so that E[f] balances the load: f(d0) + (k2 + 3 k3 d0) s² = f_static
    shift = d0 - eq.deflections["suspension"]
    assert abs(shift) > 1e-4
    f_mean = e.force(d0, 0.0) + (e.k2 + 3 * e.k3 * d0) * s**2
    assert f_mean == pytest.approx(eq.forces["suspension"], rel=1e-3)


def test_callback_and_summary(seed_road, f_std):
    seen = []
    car = rl.preset("seed000-calibrated-half-car", alpha=0.9)
    el = rl.equivalent_linearization(car, seed_road, speed=20.0, f=f_std, callback=seen.append)
    assert len(seen) == el.iterations
    s = el.summary()
    assert s["converged"] and "front_suspension" in s["coefficients"]


def test_monte_carlo_check_is_supplied_from_outside(seed_road, f_std):
    """``check=`` takes a callable composed outside the analysis (rl.crosscheck); its Monte
    Carlo interval holds the equivalent-linear RMS of a Bouc-Wen car (seed 000, α = 0.7)."""
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    check = rl.crosscheck.monte_carlo_check(8, duration=30.0)
    el = rl.equivalent_linearization(car, seed_road, speed=20.0, f=f_std,
                                     outputs=["body_acc_front", "sws_front"], check=check)
    assert el.check["n"] == 8 and el.check["failed"] == 0
    assert el.check["dt_s"] <= 1e-3
    for o in ("body_acc_front", "sws_front"):
        row = el.check["outputs"][o]
        assert row["el_rms"] == el.rms[o]
        assert row["mc_rms_ci"][0] < row["mc_rms"] < row["mc_rms_ci"][1]
        assert abs(row["rms_rel_diff"]) < 0.1  # 8 x 30 s: the interval is about ±5 %


def test_check_must_be_a_callable(seed_road, f_std, half_car):
    with pytest.raises(rl.errors.ParameterTypeError, match="check = 8 .*monte_carlo_check"):
        rl.equivalent_linearization(half_car, seed_road, speed=20.0, f=f_std, check=8)
    with pytest.raises(ValueError, match="n = 1"):
        rl.crosscheck.monte_carlo_check(1)
