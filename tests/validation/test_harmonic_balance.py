"""Harmonic balance, continuation and stability against closed forms, reference tables and
time-domain runs of the compiled kernel (../shared/reference/nonlinear-references.md).

Duffing oscillator ``x'' + c x' + x + γx³ = F cos ωt`` assembled from elements
(:func:`ridelab.model.builders.forced_oscillator`, unit mass, force ``F sin(ωt + π/2)``), the
frequency in Hz ``ω/2π``.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment

import ridelab as rl
from _agreement import record_agreement
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear.aft import AFTSystem, Forcing, fourier_basis
from ridelab.nonlinear.forcing import HarmonicForce, period_samples

TWO_PI = 2 * np.pi
# nonlinear-references.md, Duffing table: (c, γ, F) -> one-harmonic and converged (H >= 5) folds
CASES = {
    "A": ((0.05, 0.1, 0.18), (1.267537, 1.115586), (1.2696020, 1.1157003)),
    "B": ((0.1, 0.1, 0.18), (1.102974, 1.099980), (1.1033778, 1.1001550)),
}


def _duffing(c, gamma):
    return forced_oscillator("duffing", k1=1.0, k3=gamma, c=c)


def _force(F):
    return HarmonicForce(at("mass"), F, np.pi / 2)  # F cos(ωt)


def _branch(case, H, **kw):
    (c, g, F), _, _ = CASES[case]
    return rl.continuation(_duffing(c, g), "excitation.frequency_hz", 0.8 / TWO_PI,
                           1.6 / TWO_PI, excitation=_force(F), harmonics=H, **kw)  # fmt: skip


def _folds(br):
    return sorted((TWO_PI * v for v in br.folds()), reverse=True)


@pytest.mark.parametrize("case", ["A", "B"])
def test_one_harmonic_branch_is_the_closed_form_frequency_response(case):
    (c, g, F), one, _ = CASES[case]
    br = _branch(case, 1, step=rl.nonlinear.StepControl(tol=1e-13))
    w = TWO_PI * br.values
    a = br.harmonics["disp"][:, 1]
    # a²[(1 − ω² + ¾γa²)² + (cω)²] = F² on every point, stable and unstable
    lhs = a**2 * ((1 - w**2 + 0.75 * g * a**2) ** 2 + (c * w) ** 2)
    record_agreement(
        f"Duffing case {case}, H = 1: every branch point on the closed form",
        np.abs(lhs / F**2 - 1).max(),
        1e-11,
        "a²[(1 − ω² + ¾γa²)² + (cω)²] = F²",
    )
    record_agreement(
        f"Duffing case {case}, H = 1: fold frequencies",
        np.abs(np.subtract(_folds(br), one)).max(),
        1e-6,
        "one-harmonic folds (reference table)",
        metric="max abs. difference, rad/s",
    )
    np.testing.assert_allclose(lhs, F**2, rtol=1e-11)
    assert (~br.stable).any() and br.stable.any()  # the middle branch is unstable
    np.testing.assert_allclose(_folds(br), one, atol=1e-6)  # table rounded to 1e-6


@pytest.mark.parametrize("case", ["A", "B"])
def test_converged_folds_by_the_extended_system_match_the_reference(case):
    (c, g, F), _, ref = CASES[case]
    br = _branch(case, 9)
    folds = [b for b in br.bifurcations if b.kind == "fold"]
    assert len(folds) == 2 and all(b.located_by == "minimally-extended-system" for b in folds)
    # the table's 8 digits (its rounding is 5e-8; the issue asks for 1e-6)
    record_agreement(
        f"Duffing case {case}, H = 9: folds by the extended system",
        np.abs(np.subtract(_folds(br), ref)).max(),
        2e-7,
        "converged HB folds (reference table)",
        metric="max abs. difference, rad/s",
    )
    np.testing.assert_allclose(_folds(br), ref, atol=2e-7)
    # the same folds by regula falsi on the tangent's parameter component (achieved 4e-13)
    bis = _branch(case, 9, options={"locate_folds": "bisection"})
    record_agreement(
        f"Duffing case {case}, H = 9: folds by bisection",
        np.abs(np.subtract(_folds(bis), _folds(br))).max(),
        3e-12,
        "folds by the extended system",
        metric="max abs. difference, rad/s",
    )
    record_agreement(
        f"Duffing case {case}, H = 9: fold multiplier",
        max(abs(b.critical - 1.0) for b in folds),
        3e-6,
        "1 (a fold)",
        metric="max |μ − 1|",
    )
    assert all(b.located_by == "bisection" for b in bis.bifurcations)
    np.testing.assert_allclose(_folds(bis), _folds(br), atol=3e-12)
    for b in folds:
        # the fold multiplier is 1 (issue: within 1e-4; achieved 4e-7 with H = 9) and the
        # product of both is exp(−cT) (Liouville: the trace of the Jacobian is −c)
        assert abs(b.critical - 1.0) < 3e-6
        T = 1.0 / b.value
        np.testing.assert_allclose(np.prod(b.multipliers).real, np.exp(-c * T), rtol=1e-7)
    # H = 5 already converges the fold frequencies to the reference digits
    np.testing.assert_allclose(_folds(_branch(case, 5)), ref, atol=2e-7)


def _section_amplitude(system, exc, f, x0, periods, steps=256):
    R, RD, L = period_samples(system, exc, f, steps)
    st, _, P, X, *_ = system.kernel.periodic(x0, periods, steps, 1.0 / f, R, RD, L,
                                              record_from=periods - 1)  # fmt: skip
    assert st == 0
    return 0.5 * np.ptp(X[:, 0])


def test_long_dwell_time_domain_jumps_bracket_the_folds():
    (c, g, F), _, _ = CASES["A"]
    model, exc = _duffing(c, g), _force(F)
    br = _branch("A", 9)
    system = rl.assemble(model, require_stable=False)
    up, lo = sorted(br.folds(), reverse=True)
    d = 1e-3 * up  # dwell 2000 periods 0.1 % either side of each fold
    amp = br.harmonics["disp"][:, 1]

    def stable_orbit(f, large):
        # the HB orbit at f on the large (or small) stable branch, from the nearest point
        pick = br.stable & ((amp > 1.5) if large else (amp < 1.0))
        i = int(np.flatnonzero(pick)[np.argmin(np.abs(br.values[pick] - f))])
        return rl.harmonic_balance(model, f, excitation=exc, harmonics=9,
                                   initial_guess=br.orbit(i)).x0  # fmt: skip

    # upper fold: started on the large orbit, it survives below the fold and jumps down above
    big = stable_orbit(up - d, True)
    a_below = _section_amplitude(system, exc, up - d, big, 2000)
    a_above = _section_amplitude(system, exc, up + d, big, 2000)
    assert a_below > 2.0 and a_above < 1.5
    # lower fold: started on the small orbit, it survives above the fold and jumps up below
    small = stable_orbit(lo + d, False)
    a_above = _section_amplitude(system, exc, lo + d, small, 2000)
    a_below = _section_amplitude(system, exc, lo - d, small, 2000)
    assert a_above < 1.5 and a_below > 2.0


def test_time_domain_steady_state_balances_the_hb_equations():
    (c, g, F), _, _ = CASES["A"]
    model, exc = _duffing(c, g), _force(F)
    system = rl.assemble(model, require_stable=False)
    f = 1.0 / TWO_PI
    H, N, steps = 15, 64, 4096
    R, RD, L = period_samples(system, exc, f, steps)
    st, _, P, X, *_ = system.kernel.periodic(np.zeros(2), 801, steps, 1.0 / f, R, RD, L,
                                              record_from=800, out_every=steps // N)  # fmt: skip
    assert st == 0
    basis = fourier_basis(H, N)
    C = basis.P @ X  # the time-domain orbit's harmonics
    aft = AFTSystem(Forcing(system, exc, f), basis)
    res, _ = aft.residual(C)
    record_agreement(
        "Duffing: HB residual of the time-domain steady state (H = 15)",
        aft.relative(res, C),
        1e-8,
        "RK4 steady state (800 periods)",
        metric="‖R‖ / ‖ωDC‖",
    )
    assert aft.relative(res, C) < 1e-8
    orb = rl.harmonic_balance(model, f, excitation=exc, harmonics=H)
    record_agreement(
        "Duffing: HB coefficients against the time-domain orbit (H = 15)",
        np.abs(orb.coefficients - C).max(),
        1e-8,
        "DFT of the RK4 steady state",
        metric="max abs. difference, m or m/s",
    )
    np.testing.assert_allclose(orb.coefficients, C, atol=1e-8)


def test_hb_orbit_returns_to_itself_as_harmonics_grow():
    (c, g, F), _, _ = CASES["A"]
    model, exc = _duffing(c, g), _force(F)
    f = 1.2 / TWO_PI  # on the resonant branch, a₃/a₁ ≈ 2 %
    errs = []
    guess = None
    for H in (1, 3, 5, 7, 9):
        orb = rl.harmonic_balance(model, f, excitation=exc, harmonics=H, initial_guess=guess,
                                  options={"floquet_steps": 4000})  # fmt: skip
        guess = orb
        errs.append(orb.return_error)
    # algebraic-to-exponential decay down to the RK4 floor (~2e-13 here)
    assert np.all(np.diff(errs[:4]) < 0) and np.all(np.diff(np.log10(errs[:4])) < -2)
    record_agreement(
        "Duffing: HB orbit's return error at H = 7 and 9",
        max(errs[3:]),
        1e-12,
        "RK4 over one period from the HB state",
        metric="return error, -",
    )
    assert errs[0] > 1e-4 and max(errs[3:]) < 1e-12


def _linear_quarter_car():
    qc = rl.preset("bifurcation-quarter-car")
    return qc.replace({"suspension.k3": 0.0, "suspension_damper.c1": 1500.0,
                       "suspension_damper.c3": 0.0, "tyre.k_cubic": 0.0})  # fmt: skip


def test_linear_quarter_car_hb_equals_frequency_response_and_floquet_exp_lambda_t():
    car = _linear_quarter_car()
    A_road = 0.01
    outs = ["body_acc", "wheel_acc", "sws", "dtl"]
    system = rl.assemble(car)
    A, _ = system.linear().state_space()
    lam = sla.eigvals(A)
    worst = {"phasor": 0.0, "floquet": 0.0, "hill": 0.0}
    for f in (1.3, 4.2, 11.0, 24.0):
        orb = rl.harmonic_balance(car, f, A_road, harmonics=4)  # default Floquet steps
        frf = rl.frequency_response(car, [f], outs)
        for o in outs:
            expected = frf.H[0, frf.outputs.index(o), 0] * (-1j * A_road)  # r = A sin ωt
            got = orb.phasors(o)[1]
            worst["phasor"] = max(worst["phasor"], abs(got - expected) / abs(expected))
            assert abs(got - expected) <= 3e-13 * abs(expected)  # issue: 1e-10; achieved 4e-14
            assert np.all(orb.harmonics[o][2:] <= 1e-13 * abs(expected))
        mu = np.exp(lam / f)
        # Floquet (RK4, |λ|h <= 0.02) to 1e-8, achieved 3e-9; Hill (the tangents by central
        # differences) achieved 3e-10
        for m, tol in ((orb.floquet_multipliers, 1e-8), (orb.hill_multipliers, 2e-9)):
            cost = np.abs(m[:, None] - mu[None, :])
            r, cidx = linear_sum_assignment(cost)
            key = "floquet" if m is orb.floquet_multipliers else "hill"
            worst[key] = max(worst[key], cost[r, cidx].max())
            assert cost[r, cidx].max() < tol
    record_agreement(
        "linear quarter car: HB phasors (H = 4)",
        worst["phasor"],
        3e-13,
        "rl.frequency_response × amplitude",
    )
    record_agreement(
        "linear quarter car: Floquet multipliers",
        worst["floquet"],
        1e-8,
        "exp(λT) of the linear system",
        metric="max |Δμ|",
    )
    record_agreement(
        "linear quarter car: Hill multipliers",
        worst["hill"],
        2e-9,
        "exp(λT) of the linear system",
        metric="max |Δμ|",
    )


def test_wheel_delays_enter_every_harmonic_as_a_phase():
    car = rl.preset("ford-granada-half-car")  # alpha = 1: linear Bouc-Wen springs
    speed, A_road, f = 20.0, 0.005, 3.0
    system = rl.assemble(car, speed=speed)
    tau = system.delays
    assert tau[1] > 0
    outs = ["body_acc_front", "body_acc_rear", "pitch_acc", "sws_front"]
    orb = rl.harmonic_balance(car, f, A_road, harmonics=3, speed=speed, outputs=outs)
    frf = rl.frequency_response(car, [f], outs, speed=speed)
    phase = np.exp(-1j * TWO_PI * f * tau)
    worst = 0.0
    for o in outs:
        expected = frf.H[0, frf.outputs.index(o)] @ phase * (-1j * A_road)
        worst = max(worst, abs(orb.phasors(o)[1] - expected) / abs(expected))
        assert abs(orb.phasors(o)[1] - expected) <= 1e-13 * abs(expected)  # achieved 2e-15
    record_agreement(
        "half car at 20 m/s: HB phasors with the wheelbase delay",
        worst,
        1e-13,
        "FRF × e^{−iωτ} × amplitude",
    )


def test_shooting_agrees_with_harmonic_balance_on_the_duffing_orbit():
    (c, g, F), _, _ = CASES["A"]
    model, exc = _duffing(c, g), _force(F)
    f = 1.0 / TWO_PI
    hb = rl.harmonic_balance(model, f, excitation=exc, harmonics=11,
                             options={"floquet_steps": 2000})
    sh = rl.nonlinear.shooting(model, f, excitation=exc, steps=2000)
    assert sh.method == "shooting" and sh.converged
    record_agreement(
        "Duffing: shooting against HB (H = 11), initial state",
        np.abs(hb.x0 - sh.x0).max(),
        5e-11,
        "harmonic balance",
        metric="max abs. difference, m or m/s",
    )
    record_agreement(
        "Duffing: shooting against HB, Floquet multipliers",
        np.abs(sh.floquet_multipliers - hb.floquet_multipliers).max(),
        1e-10,
        "harmonic balance",
        metric="max |Δμ|",
    )
    record_agreement(
        "Duffing: Hill against Floquet multipliers (H = 11)",
        hb.stability_disagreement,
        5e-9,
        "Floquet (monodromy)",
        metric="max |Δμ|",
    )
    # achieved: states 7e-12, multipliers 1e-11, Hill against Floquet 1e-9
    np.testing.assert_allclose(hb.x0, sh.x0, rtol=0, atol=5e-11)
    np.testing.assert_allclose(sh.floquet_multipliers, hb.floquet_multipliers, rtol=0, atol=1e-10)
    assert hb.stability_disagreement < 5e-9
