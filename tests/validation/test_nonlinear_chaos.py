"""Lyapunov exponents of forced systems against the literature and the reference table
(``../shared/reference/nonlinear-references.md``): Duffing–Holmes
x'' + 0.2x' − x + x³ = 0.3 cos t assembled from elements."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from _agreement import record_agreement
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear import lyapunov_spectrum
from ridelab.options import PeriodicOptions

REFERENCE = (0.1574, 0.0003)  # here, ± 1 s.e. (2e6 time units)
LITERATURE = 0.1589  # a third-party tool's output
F = 1.0 / (2.0 * np.pi)  # ω = 1 rad/s


@pytest.fixture(scope="module")
def holmes():
    return forced_oscillator("duffing-holmes", mass=1.0, k1=-1.0, k3=1.0, c=0.2)


@pytest.fixture(scope="module")
def forcing():
    return rl.HarmonicForce(at("mass"), 0.3, np.pi / 2)


def test_duffing_holmes_lle_within_the_reference_interval_and_5_percent_of_literature(
    holmes, forcing
):
    pr = rl.periodic_response(holmes, F, excitation=forcing, initial_state={"mass.z": 1.0},
                              options=PeriodicOptions(transient_periods=100, record_periods=5000,
                                                      steps_per_period=400, samples_per_period=40),
                              outputs=["disp"])  # fmt: skip
    assert pr.regime == "chaotic"
    lo, hi = pr.lle_ci
    record_agreement(
        "Duffing–Holmes LLE (5000 periods)",
        abs(pr.lle / LITERATURE - 1),
        0.05,
        "published value 0.1589 1/s",
    )
    # the reference's ± 1 s.e. interval overlaps this run's 95 % interval
    assert lo <= REFERENCE[0] + REFERENCE[1] and REFERENCE[0] - REFERENCE[1] <= hi
    assert pr.lle == pytest.approx(LITERATURE, rel=0.05)
    assert hi - lo < 0.02  # 5000 periods pin it to about ± 2 %
    assert pr.line_fraction < 0.9  # a broadband spectrum


def test_lyapunov_spectrum_sums_to_the_trace(holmes, forcing):
    ls = lyapunov_spectrum(holmes, F, excitation=forcing, initial_state={"mass.z": 1.0},
                           options=PeriodicOptions(transient_periods=100, record_periods=600,
                                                   steps_per_period=400))  # fmt: skip
    # trace of ∂f/∂x is −c/m = −0.2 everywhere (achieved 2e-8)
    record_agreement(
        "Duffing–Holmes: sum of the Lyapunov spectrum",
        abs(ls.total + 0.2),
        1e-6,
        "trace of the Jacobian, −c/m",
        metric="abs. difference, 1/s",
    )
    assert ls.total == pytest.approx(-0.2, abs=1e-6)
    assert ls.exponents[0] > 0 > ls.exponents[1]
    assert 2.0 < ls.kaplan_yorke_dimension < 3.0  # a strange attractor of the extended flow


def test_lyapunov_spectrum_of_a_linear_system_is_its_eigenvalue_real_parts():
    qc = rl.preset("bifurcation-quarter-car").replace(
        {"suspension.k3": 0.0, "suspension_damper.c1": 1500.0, "suspension_damper.c3": 0.0,
         "tyre.k_cubic": 0.0})  # fmt: skip
    A, _ = rl.assemble(qc).linear().state_space()
    lam = np.sort(np.linalg.eigvals(A).real)[::-1]
    ls = lyapunov_spectrum(qc, 5.0, 0.01, options=PeriodicOptions(transient_periods=20,
                                                                  record_periods=300))
    # pairs of a complex mode share −ζω; the sum is log det of the RK4 propagator
    # (achieved 2e-5: RK4's det differs from exp(trace·h) by O((h|λ|)^5) per step)
    record_agreement(
        "linear quarter car: sum of the Lyapunov spectrum",
        abs(ls.total / lam.sum() - 1),
        1e-4,
        "sum of the eigenvalues' real parts",
    )
    record_agreement(
        "linear quarter car: Lyapunov spectrum",
        np.abs(ls.exponents / lam - 1).max(),
        0.02,
        "eigenvalues' real parts",
    )
    assert ls.total == pytest.approx(lam.sum(), rel=1e-4)
    np.testing.assert_allclose(ls.exponents, lam, rtol=0.02)


@pytest.mark.slow
def test_duffing_holmes_lle_over_the_reference_run_length(holmes, forcing):
    """8 initial states × 40000 periods (2e6 time units, as the reference): the mean within
    two combined standard errors of the reference value."""
    est = []
    for x0 in np.linspace(-1.5, 1.5, 8):
        pr = rl.periodic_response(holmes, F, excitation=forcing,
                                  initial_state={"mass.z": float(x0), "mass.z_dot": 0.1},
                                  options=PeriodicOptions(transient_periods=100,
                                                          record_periods=40000,
                                                          steps_per_period=400,
                                                          samples_per_period=8),
                                  outputs=["disp"])  # fmt: skip
        assert pr.regime == "chaotic"
        est.append(pr.lle)
    m, se = np.mean(est), np.std(est, ddof=1) / np.sqrt(len(est))
    record_agreement(
        "Duffing–Holmes LLE, 8 × 40000 periods",
        abs(m - REFERENCE[0]),
        2 * np.hypot(se, REFERENCE[1]),
        "reference value 0.1574 ± 0.0003 1/s",
        metric="|mean − reference|, 1/s (tolerance: 2 combined s.e.)",
    )
    record_agreement(
        "Duffing–Holmes LLE, 8 × 40000 periods, against the literature",
        abs(m / LITERATURE - 1),
        0.05,
        "published value 0.1589 1/s",
    )
    assert abs(m - REFERENCE[0]) <= 2 * np.hypot(se, REFERENCE[1]), (m, se)
    assert m == pytest.approx(LITERATURE, rel=0.05)
