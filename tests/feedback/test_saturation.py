"""The nonlinear closed loop in the equivalent linearization: the actuator saturation and
the clipped-optimal damper linearized statistically from their sensor statistics, against
Monte Carlo and against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import norm

import ridelab as rl
from ridelab.model import GaussianStats, at, road
from ridelab.model.elements import Actuator, ClippedOptimalDamper
from ridelab.model.elements.actuator import saturation_statistics

SPEED = 20.0
WEIGHTS = {"body_acc": 1.0, "sws": 1e4, "dtl": 1e-5}
OUTS = ["body_acc", "sws"]


def test_saturation_statistics_equal_quadrature():
    """Booton's gain and the clipped mean against a brute-force Gaussian expectation."""
    x = np.linspace(-12, 12, 400001)
    pdf = norm.pdf(x)
    for mean, std, limit in [(0.0, 1.0, 1.0), (0.4, 2.0, 1.5), (-3.0, 0.7, 2.0)]:
        def clipped_mean(m, std=std, limit=limit):
            return np.trapezoid(pdf * np.clip(m + std * x, -limit, limit), x)

        gain, out = saturation_statistics(mean, std, limit)
        assert out == pytest.approx(clipped_mean(mean), abs=1e-8)
        h = 1e-4  # the gain is the derivative of the clipped mean in the mean
        fd = (clipped_mean(mean + h) - clipped_mean(mean - h)) / (2 * h)
        assert gain == pytest.approx(fd, abs=1e-6)
    assert saturation_statistics(0.3, 1.0, np.inf) == (1.0, 0.3)


def test_actuator_equivalent_gain_reads_the_sensor_statistics():
    e = Actuator(name="a", top=at("body"), bottom=road("road"), max_force=100.0)
    cov = np.diag([1e-4, 1e-2, 60.0**2, 40.0**2])  # (δ, δ̇, y_s, v_s)
    cov[2, 3] = cov[3, 2] = 0.5 * 60.0 * 40.0
    lin = e.equivalent_linear(GaussianStats(mean=np.zeros(4), cov=cov))
    std = np.sqrt(60.0**2 + 40.0**2 + 60.0 * 40.0)
    expected = 2 * norm.cdf(100.0 / std) - 1
    assert lin.ks == lin.cs == pytest.approx(expected, rel=1e-12)
    assert lin.ku == pytest.approx(-expected, rel=1e-12)


@pytest.fixture(scope="module")
def design():
    car = rl.preset("elantra-quarter-car").with_actuator("actuator", across="suspension")
    return car, rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7)


def test_saturated_closed_loop_equivalent_linearization_against_monte_carlo(design):
    """Saturation at the unsaturated force RMS (156 N on ISO C at 20 m/s): the EL is within
    3 % of Monte Carlo (achieved 0.6 % body acceleration, 0.2 % stroke), and it sees the
    saturation (the body acceleration 6 % above the unsaturated loop)."""
    car, ctrl = design
    road_c = rl.road.iso8608("C")
    f = np.linspace(0.05, 60.0, 3000)
    free = rl.random_response(ctrl.apply(car), road_c, speed=SPEED, f=f, outputs=OUTS)
    limited = rl.preset("elantra-quarter-car").with_actuator(
        "actuator", across="suspension", max_force=156.0
    )
    closed = ctrl.apply(limited)
    el = rl.equivalent_linearization(closed, road_c, speed=SPEED, f=f, outputs=OUTS)
    assert el.converged and el.iterations > 1
    mc = rl.monte_carlo(closed, road_c, speed=SPEED, n=32, duration=16.0, dt=1e-3, seed=4,
                        outputs=OUTS)  # fmt: skip
    for name in OUTS:
        assert el.response.rms[name] == pytest.approx(mc.rms[name], rel=0.03), name
    assert el.response.rms["body_acc"] > 1.03 * free.rms["body_acc"]
    assert mc.rms["body_acc"] > 1.03 * free.rms["body_acc"]


def test_clipped_optimal_equivalent_linearization_against_monte_carlo(design):
    """The clipped-optimal damper is far from Gaussian-linear: the EL is 6.6 % below Monte
    Carlo in body acceleration and 5.1 % in stroke (a limit of the Gaussian closure, stated
    here; the tolerance is 1.5× what it achieves)."""
    car, ctrl = design
    semi = ctrl.clipped(car.replace({"suspension_damper.c1": 0.0}), c_min=200.0, c_max=4000.0)
    road_c = rl.road.iso8608("C")
    f = np.linspace(0.05, 60.0, 3000)
    with pytest.warns(RuntimeWarning, match="far from linear"):
        el = rl.equivalent_linearization(semi, road_c, speed=SPEED, f=f, outputs=OUTS)
    mc = rl.monte_carlo(semi, road_c, speed=SPEED, n=32, duration=16.0, dt=1e-3, seed=4,
                        outputs=OUTS)  # fmt: skip
    for name, achieved in (("body_acc", 0.066), ("sws", 0.051)):
        assert el.response.rms[name] == pytest.approx(mc.rms[name], rel=1.5 * achieved), name


def test_clipped_damper_equivalent_coefficients_at_the_two_limits():
    """A desired force far below c_min·|δ̇| leaves the passive damper c_min; with
    c_min = c_max the damper is fixed whatever the desired force (no gain on it)."""
    cov = np.diag([1e-6, 0.04, 1e-6, 1e-6])  # (δ, δ̇, y_s, v_s): a tiny desired force
    cov[1, 2] = cov[2, 1] = 0.9 * 0.2 * 1e-3
    stats = GaussianStats(mean=np.zeros(4), cov=cov)
    loose = ClippedOptimalDamper(name="d", top=at("body"), bottom=road("road"), c_min=100.0,
                                 c_max=1e6)  # fmt: skip
    lin = loose.equivalent_linear(stats)
    assert lin.ks == pytest.approx(0.0, abs=1e-6)
    assert lin.c == pytest.approx(100.0, rel=1e-6)
    big = GaussianStats(mean=np.zeros(4), cov=np.diag([1e-6, 0.04, 1e6, 1e6]))
    fixed = ClippedOptimalDamper(name="d", top=at("body"), bottom=road("road"), c_min=800.0,
                                 c_max=800.0)  # fmt: skip
    lin = fixed.equivalent_linear(big)
    assert lin.ks == pytest.approx(0.0, abs=1e-9)
    assert lin.c == pytest.approx(800.0, rel=1e-9)
