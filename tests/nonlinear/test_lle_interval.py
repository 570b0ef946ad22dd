"""The largest Lyapunov exponent of ``periodic_response`` with its interval, against
independent values: the closed form of a linear oscillator (``−c/2m``), the Floquet
multipliers of a periodic orbit (the RK4 monodromy of the HB orbit, ``log|μ|max/T``), a 10×
longer record from another initial state (a statistically independent trajectory) and, in
the slow suite, Benettin's method on the hand-written Duffing–Holmes equations with scipy's
``solve_ivp`` (DOP853). Near the zero band's edge the record is lengthened, and the label is
then right or "undecided", never a confident wrong one."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import ridelab as rl
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.results.regimes import REGIME_CODES, REGIME_COLORS, regime_code, regime_name

F = 1 / (2 * np.pi)  # ω = 1 rad/s
T = 1 / F
HW = forced_oscillator("holmes-wells", mass=1.0, k1=-1.0, k3=1.0, c=0.25)


def _push(a):
    return rl.HarmonicForce(at("mass"), a, np.pi / 2)


@pytest.fixture(scope="module")
def chaotic_reference():
    """x'' + 0.25x' − x + x³ = 0.3 cos t (chaotic): the LLE of a 1000-period record."""
    ref = rl.periodic_response(HW, F, excitation=_push(0.3), initial_state={"mass.z": 0.7},
                               options={"record_periods": 1000})  # fmt: skip
    assert ref.regime == "chaotic"
    return ref.lle


def test_periodic_cases_contain_the_closed_form_and_the_floquet_exponent():
    lin = forced_oscillator("linear-sdof", mass=1.0, k1=1.0, k3=0.0, c=0.2)
    pr = rl.periodic_response(lin, F, excitation=_push(0.5))
    lo, hi = pr.lle_ci
    assert pr.regime == "period-1" and lo <= -0.1 <= hi and hi - lo < 2e-3
    orb = rl.harmonic_balance(HW, F, excitation=_push(0.1), harmonics=12,
                              initial_state={"mass.z": 1.0})  # fmt: skip
    exact = np.log(np.abs(orb.floquet_multipliers).max()) / T  # −0.125 (= −c/2m)
    pr = rl.periodic_response(HW, F, excitation=_push(0.1), initial_state={"mass.z": 1.0})
    lo, hi = pr.lle_ci
    # measured: the estimate 3.8e-5 from it, the interval ±8.9e-4 (the partial sums' swing)
    assert pr.regime == "period-1" and lo <= exact <= hi and hi - lo < 5e-3


def test_chaotic_interval_contains_the_lle_of_a_ten_times_longer_record(chaotic_reference):
    hits = 0
    for x0 in (1.0, 0.5, -1.0):
        pr = rl.periodic_response(HW, F, excitation=_push(0.3), initial_state={"mass.z": x0})
        lo, hi = pr.lle_ci
        assert pr.regime == "chaotic" and pr.options["record_periods_used"] == 100
        assert 0.2 * pr.lle < hi - lo < 1.2 * pr.lle  # ±10 … 60 %: the scatter it reports
        hits += lo <= chaotic_reference <= hi
    assert hits == 3


def test_near_the_band_edge_the_record_is_lengthened_and_never_wrongly_labelled(
        chaotic_reference):  # fmt: skip
    """The zero band's edge at 80 % of the reference λ·T: the truth is chaotic, the
    100-period interval (±30 %) straddles the edge."""
    z = 0.8 * chaotic_reference * T
    lengthened = 0
    for x0 in (1.0, 0.5, 0.2, -1.0):
        pr = rl.periodic_response(HW, F, excitation=_push(0.3), initial_state={"mass.z": x0},
                                  options={"lle_zero": z})  # fmt: skip
        assert pr.regime in ("chaotic", "undecided"), (x0, pr.regime, pr.lle_ci)
        n = pr.options["record_periods_used"]
        lengthened += n > 100
        if n > 100:
            assert any("lengthened" in s for s in pr.notes)
            # the window kept: the last 100 periods of the n-period record, which began after
            # the shorter ones (100 + 200 + … = n − 100 periods)
            assert pr.poincare.shape[0] == 100
            assert pr.t[0] == pytest.approx((300 + 2 * (n - 100)) * T)
        if pr.regime == "undecided":
            assert n == 800 and any("undecided" in s for s in pr.notes)
    assert lengthened >= 1
    # a cap at the record length: never lengthened, undecided where it straddles
    pr = rl.periodic_response(HW, F, excitation=_push(0.3), initial_state={"mass.z": 0.2},
                              options={"lle_zero": z, "lle_max_record_periods": 100})  # fmt: skip
    assert pr.options["record_periods_used"] == 100
    assert pr.regime in ("chaotic", "undecided")


def test_undecided_is_a_regime_of_codes_colours_and_maps():
    assert regime_name(regime_code("undecided")) == "undecided"
    assert REGIME_CODES["undecided"] not in {v for k, v in REGIME_CODES.items()
                                            if k != "undecided"}  # fmt: skip
    assert REGIME_COLORS["undecided"] not in {v for k, v in REGIME_COLORS.items()
                                             if k != "undecided"}  # fmt: skip
    from ridelab.plot.periodic import regime_color

    assert regime_color("undecided") == REGIME_COLORS["undecided"]


def _benettin(a, x0, periods, transient=200, chunk=100):
    """LLE of x'' + 0.25x' − x + x³ = a cos t by Benettin's method (variational equation,
    renormalized every ``chunk`` periods), DOP853 at rtol 1e-9."""

    def rhs(t, y):
        x, v, dx, dv = y
        return [v, -0.25 * v + x - x**3 + a * np.cos(t), dv, -0.25 * dv + (1 - 3 * x * x) * dx]

    y = np.array([x0, 0.0, 1.0, 0.0])
    t0, total = 0.0, 0.0
    for k in range((transient + periods) // chunk):
        s = solve_ivp(rhs, (t0, t0 + chunk * T), y, method="DOP853", rtol=1e-9, atol=1e-12)
        y, t0 = s.y[:, -1], t0 + chunk * T
        g = np.hypot(y[2], y[3])
        if k >= transient // chunk:
            total += np.log(g)
        y[2:] /= g
    return total / (periods * T)


@pytest.mark.slow
def test_chaotic_interval_contains_benettin_with_solve_ivp():
    ref = _benettin(0.3, 0.7, 1000)
    pr = rl.periodic_response(HW, F, excitation=_push(0.3), initial_state={"mass.z": 1.0})
    lo, hi = pr.lle_ci
    assert lo <= ref <= hi, (ref, pr.lle_ci)
