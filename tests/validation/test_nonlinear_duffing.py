"""Single-DOF forced oscillators assembled from elements (``forced_oscillator``), against the
closed forms and reference values of ``../shared/reference/nonlinear-references.md``."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

import ridelab as rl
from _agreement import record_agreement
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.options import PeriodicOptions

COS = np.pi / 2  # a cosine forcing is the sine of phase π/2


def one_harmonic_folds(c, g, F):
    """Folds of the one-harmonic Duffing curve a²[(1 − ω² + ¾γa²)² + (cω)²] = F²: the
    frequencies where the number of real amplitudes changes (the closed form of the
    reference)."""

    def n_roots(w):
        # cubic in s = a²: (9/16)γ² s³ + (3/2)γ(1−ω²) s² + ((1−ω²)² + c²ω²) s − F² = 0
        r = np.roots([9 / 16 * g**2, 1.5 * g * (1 - w**2), (1 - w**2) ** 2 + (c * w) ** 2,
                      -(F**2)])  # fmt: skip
        return int(np.sum(np.abs(r.imag) < 1e-9 * np.abs(r).max()))

    w = np.linspace(0.9, 1.4, 5001)
    n = np.array([n_roots(x) for x in w])
    edges = np.flatnonzero(np.diff(n) != 0)

    def disc(x):  # the discriminant of the cubic changes sign at a fold
        a3, a2 = 9 / 16 * g**2, 1.5 * g * (1 - x**2)
        a1, a0 = (1 - x**2) ** 2 + (c * x) ** 2, -(F**2)
        return (18 * a3 * a2 * a1 * a0 - 4 * a2**3 * a0 + a2**2 * a1**2 - 4 * a3 * a1**3
                - 27 * a3**2 * a0**2)  # fmt: skip

    return sorted(brentq(disc, w[i], w[i + 1]) for i in edges)


def test_one_harmonic_folds_of_case_b_match_the_reference_table():
    lo, hi = one_harmonic_folds(0.1, 0.1, 0.18)
    record_agreement(
        "Duffing case B: one-harmonic folds",
        max(abs(lo - 1.099980), abs(hi - 1.102974)),
        2e-6,
        "reference table (1.099980, 1.102974)",
        metric="max abs. difference, rad/s",
    )
    assert lo == pytest.approx(1.099980, abs=2e-6)
    assert hi == pytest.approx(1.102974, abs=2e-6)


def test_hardening_duffing_jumps_at_the_one_harmonic_folds_within_one_step():
    """Case B (c = 0.1, γ = 0.1, F = 0.18): the up-sweep jumps down at 1.102974, the down-sweep
    up at 1.099980 (one-harmonic), both within one 0.0005 rad/s step."""
    lo, hi = one_harmonic_folds(0.1, 0.1, 0.18)
    duf = forced_oscillator("duffing-b", mass=1.0, k1=1.0, k3=0.1, c=0.1)
    exc = rl.HarmonicForce(at("mass"), 0.18, COS)
    step = 0.0005
    w = np.concatenate([np.linspace(0.9, 1.09, 12), np.arange(1.0955, 1.1075, step)])
    sw = rl.sweep_response(duf, "excitation.frequency_hz", w / (2 * np.pi), excitation=exc,
                           direction="both", outputs=["disp"],
                           options=PeriodicOptions(transient_periods=600, record_periods=8,
                                                   steps_per_period=100,
                                                   lyapunov=False))  # fmt: skip
    jumps = {j.direction: j for j in sw.jumps
             if j.quantity == "disp" and j.measure == "equivalent_rms"}  # fmt: skip
    assert set(jumps) == {"forward", "backward"}
    fw, bw = jumps["forward"], jumps["backward"]
    assert fw.after < fw.before and bw.after > bw.before  # down in the up-sweep, up in the down
    for jump, fold in ((fw, hi), (bw, lo)):
        a, b = sorted((2 * np.pi * jump.value_before, 2 * np.pi * jump.value_after))
        assert b - a == pytest.approx(step, rel=1e-6)
        assert a - step <= fold <= b + step, (a, b, fold)
    # the two directions disagree between the jumps: the edges of that interval lie within a
    # step of the converged harmonic-balance folds of the reference (1.1001550, 1.1033778)
    ((h0, h1),) = sw.hysteresis
    record_agreement(
        "Duffing case B: hysteresis interval of the sweeps",
        max(abs(2 * np.pi * h0 - 1.1001550), abs(2 * np.pi * h1 - 1.1033778)),
        step,
        "converged HB folds (reference table)",
        metric="max |edge − fold|, rad/s (tolerance: one step)",
    )
    assert 2 * np.pi * h0 == pytest.approx(1.1001550, abs=step)
    assert 2 * np.pi * h1 == pytest.approx(1.1033778, abs=step)


def test_forcing_clock_is_exact_no_period_four_ghost_of_a_period_two_orbit():
    """Holmes' x'' + 0.3x' − x + x³ = 0.285 cos 1.2t is period-2 just before its second
    period doubling (a Floquet multiplier near −1 amplifies any clock error): after 20000
    periods its section still repeats every 2 periods to round-off."""
    osc = forced_oscillator("holmes", mass=1.0, k1=-1.0, k3=1.0, c=0.3)
    opts = PeriodicOptions(transient_periods=20000, record_periods=400, steps_per_period=200,
                           max_period=8, section_tol=1e-9)
    pr = rl.periodic_response(osc, 1.2 / (2 * np.pi), excitation=rl.HarmonicForce(
        at("mass"), 0.285, COS), initial_state={"mass.z": 1.0}, outputs=["disp"],
        options=opts)  # fmt: skip
    assert pr.regime == "period-2"
    P = pr.poincare
    spread = np.abs(P[2:] - P[:-2]).max() / np.ptp(pr.states, axis=0).max()
    record_agreement(
        "Holmes period-2 orbit after 20000 periods: section repeats",
        spread,
        1e-10,
        "exact period 2 (no clock drift)",
        metric="section spread / orbit size",
    )
    assert spread < 1e-10
    assert np.abs(P[1:] - P[:-1]).max() > 1e-2  # a true period 2, not a fixed point


def test_poincare_points_converge_at_rk4_order():
    osc = forced_oscillator("duffing-a", mass=1.0, k1=1.0, k3=0.1, c=0.05)
    exc = rl.HarmonicForce(at("mass"), 0.18, COS)

    def point(steps):
        pr = rl.periodic_response(osc, 0.8 / (2 * np.pi), excitation=exc,
                                  options=PeriodicOptions(transient_periods=200, record_periods=2,
                                                          steps_per_period=steps, lyapunov=False),
                                  outputs=["disp"])  # fmt: skip
        return pr.poincare[-1]

    ref = point(1280)
    err = [np.abs(point(n) - ref).max() for n in (20, 40, 80)]
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    record_agreement(
        "Poincaré points: RK4 order of convergence",
        np.abs(order - 4.0).max(),
        0.3,
        "theory (4)",
        metric="max |order − 4|",
    )
    assert np.all(np.abs(order - 4.0) < 0.3), order
