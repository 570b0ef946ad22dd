"""Seed 002 (bifurcation quarter car, eqs (1)–(8) as printed, Table 1, cH = 100 N·s/m) against
what its text states and the eigenvalues of its linear part; the claims that do not follow from
the printed equations are tested as not reproduced, with the reasons in
``ridelab.studies.seed002``."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from _agreement import record_agreement
from ridelab.options import PeriodicOptions

#: the paper's two initial states at 4 Hz, in its order (x2, ẋ2, x1, ẋ1)
PAPER_PERIOD_1 = (-0.4737, -2.2901, -0.0728, 5.1517)
PAPER_QUASI_PERIODIC = (-0.2298, 6.0892, 0.0176, -4.1816)
ORDER = ("body.z", "body.z_dot", "wheel.z", "wheel.z_dot")
P1 = dict(zip(ORDER, PAPER_PERIOD_1, strict=True))


@pytest.fixture(scope="module")
def qc():
    return rl.preset("bifurcation-quarter-car")


def test_natural_frequencies(qc):
    m = rl.modes(qc, about="origin")
    record_agreement(
        "seed 002: natural frequencies of the linear part",
        np.abs(m.frequencies_hz - [4.0132, 25.2471]).max(),
        5e-5,
        "seed 002 (4.0132, 25.2471 Hz)",
        metric="max abs. difference, Hz",
    )
    np.testing.assert_allclose(m.frequencies_hz, [4.0132, 25.2471], atol=5e-5)


def test_period_one_orbit_at_4_hz_through_the_printed_state(qc):
    pr = rl.periodic_response(qc, 4.0, 0.2, initial_state=P1, outputs=["body_disp"])
    assert pr.regime == "period-1"
    assert pr.lle < 0 and pr.lle_ci[1] < 0
    # the printed state lies 9 % of the orbit's extent (max-norm per state) from the computed
    # orbit, closest at forcing phase 0: it is (nearly) the paper's Poincaré point
    p = np.array([P1[n] for n in pr.state_names])
    X = pr.states
    d = np.abs((X - p) / np.ptp(X, axis=0)).max(axis=1)
    record_agreement(
        "seed 002 at 4 Hz: the printed state on the computed period-1 orbit",
        d.min(),
        0.12,
        "seed 002's printed initial state",
        metric="max-norm distance / orbit extent",
    )
    assert d.min() < 0.12
    phase = (pr.t[np.argmin(d)] * pr.frequency_hz) % 1.0
    assert min(phase, 1 - phase) < 0.02


def test_the_other_printed_state_reaches_the_same_orbit_no_coexistence_at_4_hz(qc):
    a = rl.periodic_response(qc, 4.0, 0.2, initial_state=P1, outputs=["body_disp"],
                             options=PeriodicOptions(lyapunov=False))  # fmt: skip
    qp = dict(zip(ORDER, PAPER_QUASI_PERIODIC, strict=True))
    b = rl.periodic_response(qc, 4.0, 0.2, initial_state=qp, outputs=["body_disp"],
                             options=PeriodicOptions(lyapunov=False))  # fmt: skip
    assert a.regime == b.regime == "period-1"
    record_agreement(
        "seed 002 at 4 Hz: both printed states reach the same orbit",
        (np.abs(a.poincare[-1] - b.poincare[-1]) / (1e-10 + 1e-8 * np.abs(b.poincare[-1]))).max(),
        1.0,
        "the other printed state's orbit",
        metric="max |ΔP| / (1e-10 + 1e-8 |P|)",
    )
    np.testing.assert_allclose(a.poincare[-1], b.poincare[-1], rtol=1e-8, atol=1e-10)


def test_low_frequency_quasi_periodic_motion_of_the_self_excited_sprung_mode(qc):
    """Below the main resonance the negatively damped sprung mode oscillates by itself at about
    its natural frequency, beating with the road: a torus (LLE ≈ 0, discrete spectrum) whose
    strongest line off the forcing harmonics lies near 4.01 Hz."""
    f_body = rl.modes(qc, about="origin").frequencies_hz[0]
    # the LLE's interval at the default cap (800 periods, ±0.058 1/s) straddles the zero
    # band's edge (0.02/T = 0.05 1/s) and the point is "undecided"; a torus's interval narrows
    # like 1/periods, and at 1600 periods it lies inside the band
    pr = rl.periodic_response(qc, 2.5, 0.2, outputs=["body_disp"], options=PeriodicOptions(
        record_periods=200, lle_max_record_periods=3200))  # fmt: skip
    assert pr.regime == "quasi-periodic"
    assert abs(pr.lle) * pr.period_s < 0.02
    assert pr.line_fraction > 0.95
    f, amp = pr.spectrum("body.z", window="hann")
    off = np.abs(f / pr.frequency_hz - np.round(f / pr.frequency_hz)) > 0.05
    f_self = f[off][np.argmax(amp[off])]
    record_agreement(
        "seed 002 at 2.5 Hz: frequency of the self-excited line",
        abs(f_self / f_body - 1),
        0.03,
        "natural frequency of the sprung mode",
    )
    assert f_self == pytest.approx(f_body, rel=0.03)


@pytest.mark.slow
def test_printed_claims_not_reproduced_band_chaos(qc):
    """The paper's forward/backward band 3.51–4.95 Hz and its 10–14 Hz chaos do not follow from
    the printed equations: forward and backward agree over 2–16 Hz (no hysteresis) and the
    motion is period-1 from 3 to 16 Hz."""
    sw = rl.sweep_response(qc, "excitation.frequency_hz", np.linspace(2, 16, 141), amplitude=0.2,
                           direction="both", outputs=["body_disp"])  # fmt: skip
    assert sw.hysteresis == ()
    v = sw.values
    for b in sw.branches:
        sel = (v >= 3.0) & (v <= 16.0)
        assert all(r.startswith("period-") for r, s in zip(b.regime, sel, strict=True) if s)
        assert all(r == "period-1" for r, x in zip(b.regime, v, strict=True) if 10 <= x <= 14)
        qp = [x for r, x in zip(b.regime, v, strict=True) if r == "quasi-periodic"]
        assert qp and max(qp) < 3.0  # quasi-periodic only at low frequency
