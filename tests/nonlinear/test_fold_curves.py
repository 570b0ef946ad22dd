"""Fold curves in two parameters (:func:`ridelab.nonlinear.continue_bifurcation`) against
oracles that are not this code: the one-harmonic amplitude equation of the Duffing oscillator
solved by scipy's root finder, and the folds of one-parameter continuations.

Duffing ``x'' + c x' + x + γx³ = F cos ωt`` (c = 0.05, γ = 0.1) assembled from elements
(:func:`~ridelab.model.builders.forced_oscillator`: a point mass on a polynomial spring and a
linear damper, driven by a force at the mass). With one harmonic, HB is exactly the amplitude
equation ``G = X[(1 − ω² + ¾γX)² + (cω)²] − F² = 0`` (``X = a²``, alias-free AFT); a fold in ω
is ``G = G_X = 0``, the cusp ``G = G_X = G_XX = 0``.
"""

from __future__ import annotations

import dataclasses
import doctest
import json

import numpy as np
import pytest
from scipy.optimize import root

import ridelab as rl
from ridelab.errors import ParameterError, ParameterTypeError, UnknownParameterError
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear import curves
from ridelab.results import Result

C, GAMMA, F0 = 0.05, 0.1, 0.18
P, A = "excitation.frequency_hz", "excitation.amplitude"
TWO_PI = 2 * np.pi


def _G(X, w, F):
    s = 1 - w * w + 0.75 * GAMMA * X
    return X * (s * s + (C * w) ** 2) - F * F


def _GX(X, w):
    s = 1 - w * w + 0.75 * GAMMA * X
    return s * s + (C * w) ** 2 + 1.5 * GAMMA * X * s


def _GXX(X, w):
    s = 1 - w * w + 0.75 * GAMMA * X
    return 3.0 * GAMMA * s + 2 * X * (0.75 * GAMMA) ** 2


def _fold_oracle(F, a_guess, f_guess):
    """``(f, a)`` of the one-harmonic fold at force amplitude F nearest the guess."""
    sol = root(lambda z: [_G(z[0], z[1], F), _GX(z[0], z[1])],
               [a_guess**2, TWO_PI * f_guess], tol=1e-15)  # fmt: skip
    assert np.max(np.abs(sol.fun)) < 1e-14  # hybr may stop "without progress" when exact
    return sol.x[1] / TWO_PI, np.sqrt(sol.x[0])


@pytest.fixture(scope="module")
def duffing():
    return forced_oscillator("duffing", mass=1.0, k1=1.0, k3=GAMMA, c=C)


def _force(F):
    return rl.HarmonicForce(at("mass"), F, np.pi / 2)  # F cos ωt


def _branch(model, F, H, top=1.6):
    return rl.continuation(model, P, 0.8 / TWO_PI, top / TWO_PI, excitation=_force(F),
                           harmonics=H, options={"hill": False})  # fmt: skip


def _folds(br):
    return [b for b in br.bifurcations if b.kind == "fold"]


@pytest.fixture(scope="module")
def branch1(duffing):
    return _branch(duffing, F0, 1)


@pytest.fixture(scope="module")
def curve1(branch1):
    """From the upper (jump-down) fold at F = 0.18 down through the cusp and back."""
    return rl.nonlinear.continue_bifurcation(_folds(branch1)[0], A, F0, 0.01, branch=branch1)


# --- (a) H = 1: the amplitude equation ------------------------------------------------------
def test_one_harmonic_fold_curve_is_the_amplitude_equation(curve1):
    f, F = curve1.values[P], curve1.values[A]
    a = curve1.amplitudes["mass.z"][:, 1]
    assert len(curve1) > 20 and curve1.termination == "left the range"
    err_f, err_a = [], []
    for fi, Fi, ai in zip(f, F, a, strict=True):
        fo, ao = _fold_oracle(Fi, ai, fi)
        err_f.append(abs(fi - fo))
        err_a.append(abs(ai - ao))
    # measured: 1.2e-11 Hz in the frequency; 2.3e-8 m in the response amplitude (the
    # state along the null vector, set by the central-difference Jacobian's rounding)
    assert max(err_f) < 1e-9
    assert max(err_a) < 1e-7
    # both fold branches are on the curve: it comes back past F0 on the lower one
    assert F[-1] > F0 and f[0] - f[-1] > 0.02


def test_one_harmonic_cusp_is_the_amplitude_equation(branch1, curve1):
    sol = root(lambda z: [_G(*z), _GX(z[0], z[1]), _GXX(z[0], z[1])], [0.8, 1.05, 0.05],
               tol=1e-15)  # fmt: skip
    assert np.max(np.abs(sol.fun)) < 1e-14
    X, w, F = sol.x
    cusps = [s for s in curve1.special_points if s.kind == "cusp"]
    assert len(cusps) == 1 and cusps[0].converged
    cu = cusps[0]
    # measured: 3.4e-11 Hz and 2.1e-10 N
    assert cu.values[P] == pytest.approx(w / TWO_PI, abs=1e-9)
    assert cu.values[A] == pytest.approx(F, abs=1e-9)
    assert np.hypot(*cu.coefficients[1:3, 0]) == pytest.approx(np.sqrt(X), abs=1e-6)
    # the cusp is the least force amplitude of the curve
    assert curve1.values[A].min() >= cu.values[A] - 1e-12
    # the curve from the other (jump-up) fold finds the same cusp
    other = rl.nonlinear.continue_bifurcation(_folds(branch1)[1], A, F0, 0.01, branch=branch1)
    assert other.special_points[0].values[P] == pytest.approx(w / TWO_PI, abs=1e-9)
    assert other.special_points[0].values[A] == pytest.approx(F, abs=1e-9)


# --- (b) the start meets the one-parameter fold ---------------------------------------------
def test_curve_at_its_start_meets_the_one_parameter_fold(duffing, branch1):
    folds = _folds(branch1)
    for fold in folds:
        cv = rl.nonlinear.continue_bifurcation(fold, A, F0, 0.3, branch=branch1,
                                               step={"max_points": 3})  # fmt: skip
        assert cv.values[A][0] == F0
        assert abs(cv.values[P][0] - fold.value) < 1e-10
    # a branch at F = 0.25 whose fold is carried to start = 0.18 first: the curve's first
    # point meets the fold of the continuation at 0.18 (measured <= 3e-14 Hz)
    br25 = _branch(duffing, 0.25, 1, top=2.0)
    for fold, ref in zip(_folds(br25), folds, strict=True):
        cv = rl.nonlinear.continue_bifurcation(fold, A, F0, 0.3, branch=br25,
                                               step={"max_points": 3})  # fmt: skip
        assert cv.values[A][0] == F0
        assert abs(cv.values[P][0] - ref.value) < 1e-10


# --- (c) H = 8: through the folds of continuations at other amplitudes -----------------------
def test_fold_curve_passes_through_one_parameter_folds_at_three_amplitudes(duffing):
    br = _branch(duffing, F0, 8)
    upper, lower = _folds(br)
    for F in (0.1, 0.25, 0.3):
        ref = _folds(_branch(duffing, F, 8, top=2.0))
        for fold, r in ((upper, ref[0]), (lower, ref[1])):
            cv = rl.nonlinear.continue_bifurcation(fold, A, F0, F, branch=br)
            assert cv.termination == "reached stop" and cv.values[A][-1] == F
            # measured: below 5e-12 Hz (the issue asks 1e-6)
            assert abs(cv.values[P][-1] - r.value) < 1e-9


def test_curve_in_a_model_parameter_meets_the_continuation_there(duffing, branch1):
    cv = rl.nonlinear.continue_bifurcation(_folds(branch1)[0], "spring.k3", GAMMA, 0.12,
                                           branch=branch1)  # fmt: skip
    assert cv.termination == "reached stop" and cv.parameter_units["spring.k3"] == "N/m^3"
    ref = _folds(_branch(duffing.replace({"spring.k3": 0.12}), F0, 1, top=1.8))[0]
    assert abs(cv.values[P][-1] - ref.value) < 1e-9


# --- period doublings ------------------------------------------------------------------------
def test_period_doubling_curve_meets_continuations_and_has_multiplier_minus_one():
    """Duffing–Holmes x'' + 0.25x' − x + x³ = F cos ωt in the right well: the period
    doubling of the amplitude branch at ω = 1 continued in frequency. Oracles: the period
    doublings that rl.continuation locates from the time-domain Floquet multipliers (RK4
    monodromy, not HB) at two other frequencies, and the Floquet multiplier −1 of orbits on
    the curve solved afresh."""
    hw = forced_oscillator("holmes-wells", mass=1.0, k1=-1.0, k3=1.0, c=0.25)
    H, w0 = 12, 1.0 / TWO_PI

    def branch(f):
        return rl.continuation(hw, A, 0.1, 0.3, frequency_hz=f, excitation=_force(0.1),
                               harmonics=H, initial_state={"mass.z": 1.0},
                               options={"hill": False, "floquet_steps": 2000})  # fmt: skip

    def doubling(br):
        return next(b for b in br.bifurcations if b.kind == "period-doubling")

    br = branch(w0)
    pd = doubling(br)
    for fac in (1.1, 1.2):
        cv = rl.nonlinear.continue_bifurcation(pd, P, w0, fac * w0, branch=br)
        assert cv.kind == "period-doubling" and cv.termination == "reached stop"
        # measured: 6.4e-10 and 7.9e-11 N
        assert abs(cv.values[A][-1] - doubling(branch(fac * w0)).value) < 1e-8
    for i in (len(cv) // 3, len(cv) - 1):
        f, F = cv.values[P][i], cv.values[A][i]
        x0 = dict(zip(cv.state_names, cv.x0[i], strict=True))
        orb = rl.harmonic_balance(hw, f, excitation=_force(F), harmonics=H, initial_state=x0,
                                  options={"floquet_steps": 2000})  # fmt: skip
        np.testing.assert_allclose(orb.coefficients, cv.coefficients[i], atol=1e-9)
        # measured: 1.1e-7 (the RK4 monodromy with 2000 steps per period)
        assert np.min(np.abs(orb.floquet_multipliers + 1.0)) < 1e-6


@pytest.mark.slow
def test_period_doubling_curve_turning_is_an_extremum_not_a_cusp():
    """The least force amplitude of period doubling (Duffing–Holmes, ≈ 0.1716 N near
    ω = 0.82): the curve of the frequency branch's period doubling continued in amplitude
    turns there; it is labelled "extremum" (the frequency is not stationary), lies at the
    curve's least amplitude, and does not depend on the points the curve happened to take."""
    hw = forced_oscillator("holmes-wells", mass=1.0, k1=-1.0, k3=1.0, c=0.25)
    br = rl.continuation(hw, P, 1.2 / TWO_PI, 1.0 / TWO_PI, excitation=_force(0.2),
                         harmonics=6, initial_state={"mass.z": 1.0},
                         options={"hill": False})  # fmt: skip
    pd = next(b for b in br.bifurcations if b.kind == "period-doubling")
    ext = []
    for step in (None, {"maximum": 0.03, "initial": 0.01}):
        cv = rl.nonlinear.continue_bifurcation(pd, A, 0.2, 0.1, branch=br, step=step)
        (sp,) = cv.special_points
        assert sp.kind == "extremum" and sp.converged
        assert sp.values[A] <= cv.values[A].min() + 1e-12
        ext.append(sp.values)
    # measured 1.0e-10 N and 1.7e-7 Hz apart (the tangent's noise ~1e-5 along the chord: the
    # stationary amplitude's error is its square, the frequency's its first power)
    assert ext[0][A] == pytest.approx(ext[1][A], abs=1e-9)
    assert ext[0][P] == pytest.approx(ext[1][P], abs=1e-6)


# --- Neimark–Sacker points ----------------------------------------------------------------
def test_neimark_sacker_curves_meet_continuations_and_have_multipliers_on_the_circle():
    """Seed 002's quarter car at 1 cm: its two Neimark–Sacker points (3.823 and 3.848 Hz)
    continued in road amplitude to 2 cm meet the ones rl.continuation locates there from the
    time-domain Floquet multipliers; orbits on the curves solved afresh have a complex pair on
    the unit circle at the angle of the curve's exponent frequency. H = 16: at H = 8 Hill's
    method puts the first one 2e-4 Hz off."""
    qc = rl.preset("bifurcation-quarter-car")

    def branch(a, lo, hi):
        return rl.continuation(qc, P, lo, hi, amplitude=a, harmonics=16,
                               options={"hill": False, "floquet_steps": 4000})  # fmt: skip

    def ns(br):
        return [b for b in br.bifurcations if b.kind == "neimark-sacker"]

    br = branch(0.01, 3.75, 3.9)
    ref = [b.value for b in ns(branch(0.02, 3.6, 3.8))]
    assert len(ns(br)) == 2 and len(ref) == 2
    for point, r in zip(ns(br), ref, strict=True):
        cv = rl.nonlinear.continue_bifurcation(point, A, 0.01, 0.02, branch=br)
        assert cv.kind == "neimark-sacker" and cv.termination == "reached stop"
        # measured: 1.8e-10 and 6.7e-11 Hz
        assert abs(cv.values[P][-1] - r) < 2e-9
        i = len(cv) // 2
        orb = rl.harmonic_balance(qc, cv.values[P][i], cv.values[A][i], harmonics=16,
                                  options={"floquet_steps": 4000})  # fmt: skip
        np.testing.assert_allclose(orb.coefficients, cv.coefficients[i], atol=1e-8)
        mu = orb.floquet_multipliers
        pair = mu[np.abs(mu.imag) > 1e-3]
        # measured: 2.4e-9 and 2.9e-10 (RK4 monodromy, 4000 steps per period)
        assert np.min(np.abs(np.abs(pair) - 1.0)) < 1e-8
        # the curve's exponent frequency is the angle of the critical pair, exp(±iκT)
        # (measured 2.0e-9 and 1.4e-10 rad)
        theta = 2 * np.pi * cv.exponent_frequency_hz[i] / cv.values[P][i]
        err = np.abs(np.angle(pair * np.exp(-1j * theta)))
        err = np.minimum(err, np.abs(np.angle(pair * np.exp(1j * theta))))
        assert err.min() < 1e-8


# --- the result -------------------------------------------------------------------------------
def test_result_labels_units_and_stop_message(branch1, curve1):
    ds = curve1.to_xarray()
    assert ds[P].attrs["units"] == "Hz" and ds[A].attrs["units"] == "N"
    assert ds["coefficients"].shape == (len(curve1), 3, 2)
    np.testing.assert_array_equal(ds[A].values, curve1.values[A])
    fig = curve1.plot()
    ax = fig.axes[0]
    assert ax.get_xlabel() == f"{P} [Hz]" and ax.get_ylabel() == f"{A} [N]"
    s = curve1.summary()
    assert s["special_points"][0]["kind"] == "cusp" and A in s["special_points"][0]
    assert "left the range" in curve1.message and P in curve1.message
    # the result contract of every analysis
    assert isinstance(curve1, Result) and curve1.outputs == ()
    json.dumps(s)
    assert all("units" in ds[v].attrs for v in ds.data_vars)
    assert len(curve1.to_dataframe()) > 0
    events = []
    short = rl.nonlinear.continue_bifurcation(_folds(branch1)[0], A, F0, 0.01, branch=branch1,
                                              step={"max_points": 4},
                                              progress=events.append)  # fmt: skip
    assert short.termination == "max points" and len(short) == 4
    assert events and all(0 <= e.done <= e.total for e in events)
    last = short.values[A][-1]
    assert f"{A} = {last:.10g}" in short.message and "max_points" in short.message


def test_docstring_example_runs():
    res = doctest.testmod(curves, optionflags=doctest.ELLIPSIS)
    assert res.attempted > 0 and res.failed == 0


# --- bad input --------------------------------------------------------------------------------
def test_bad_input_names_the_thing(duffing, branch1):
    fold = _folds(branch1)[0]
    for kind in ("branch-point",):
        with pytest.raises(ParameterError, match=f"{kind}.*not supported yet"):
            rl.nonlinear.continue_bifurcation(dataclasses.replace(fold, kind=kind), A, F0,
                                              0.1, branch=branch1)  # fmt: skip
    for same in (P, "frequency"):
        with pytest.raises(ParameterError, match="branch's own parameter"):
            rl.nonlinear.continue_bifurcation(fold, same, 0.2, 0.1, branch=branch1)
    with pytest.raises(UnknownParameterError, match="spring.k9"):
        rl.nonlinear.continue_bifurcation(fold, "spring.k9", 0.1, 0.2, branch=branch1)
    with pytest.raises(UnknownParameterError, match="excitation.phase"):
        rl.nonlinear.continue_bifurcation(fold, "excitation.phase", 0.1, 0.2, branch=branch1)
    with pytest.raises(ParameterError, match="not one of branch.bifurcations"):
        rl.nonlinear.continue_bifurcation(dataclasses.replace(fold), A, F0, 0.1,
                                          branch=branch1)  # fmt: skip
    with pytest.raises(ParameterError, match="stop"):
        rl.nonlinear.continue_bifurcation(fold, A, F0, F0, branch=branch1)
    with pytest.raises(ParameterTypeError, match="branch"):
        rl.nonlinear.continue_bifurcation(fold, A, F0, 0.1, branch="br")
    with pytest.raises(ParameterTypeError, match="point"):
        rl.nonlinear.continue_bifurcation((fold.kind, fold.value), A, F0, 0.1, branch=branch1)


# --- seed 002's quarter car: the critical amplitude ----------------------------------------
@pytest.mark.slow
def test_quarter_car_cusp_brackets_the_birth_of_the_fold_pair():
    """The cusp of the fold curve (road amplitude over frequency) is where the hysteresis is
    born: one-parameter continuations 5 % above it find the fold pair, 5 % below none."""
    qc = rl.preset("bifurcation-quarter-car")

    def branch(a):
        return rl.continuation(qc, P, 2.0, 5.0, amplitude=a, harmonics=8,
                               options={"hill": False})  # fmt: skip

    br = branch(0.3)
    folds = _folds(br)
    assert len(folds) == 2
    cusps = [rl.nonlinear.continue_bifurcation(f, A, 0.3, 0.02, branch=br).special_points[0]
             for f in folds]  # fmt: skip
    # the two fold branches meet in one cusp (measured 7e-10 m apart, at 0.16966 m, 3.2109 Hz)
    assert cusps[0].values[A] == pytest.approx(cusps[1].values[A], abs=1e-8)
    ac = cusps[0].values[A]
    assert len(_folds(branch(1.05 * ac))) == 2
    assert len(_folds(branch(0.95 * ac))) == 0
    # the curve is the folds at an amplitude between (the upper one, 0.25 m)
    ref = _folds(branch(0.25))
    cv = rl.nonlinear.continue_bifurcation(folds[0], A, 0.3, 0.25, branch=br)
    assert abs(cv.values[P][-1] - ref[0].value) < 1e-8


def test_the_point_knows_its_branch(branch1, curve1):
    """DESIGN's call without ``branch=``: the fold carries the branch it was located on, and
    the curve equals the one with the branch given."""
    fold = _folds(branch1)[0]
    assert fold.branch is branch1
    same = rl.nonlinear.continue_bifurcation(fold, A, F0, 0.01)
    np.testing.assert_array_equal(same.values[A], curve1.values[A])
