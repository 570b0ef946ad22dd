"""Fold–Neimark–Sacker points along bifurcation curves
(:func:`ridelab.nonlinear.continue_bifurcation`, ``special_points`` of kind
``"fold-neimark-sacker"``) against oracles that are not the curve's test functions.

The model, assembled from elements: a hardening Duffing oscillator (mass ``m1``, k1 = 1,
k3 = 0.1, c = 0.05, forced by ``F cos ωt``) coupled (k = 0.2) to a second mass ``m2`` on a
spring (k = 2.5) and a van der Pol damper (c1 = −0.02, c3 = 0.05) to the ground. The second
mode is self-excited unless the forced orbit is large enough to quench it, so along the fold
curve of the Duffing resonance a complex pair of Floquet multipliers (the second mode) crosses
the unit circle: a fold–Neimark–Sacker point near F = 0.1392 N, ω = 1.2454 rad/s.

Oracles: (1) the folds that :func:`ridelab.continuation` locates on one-parameter frequency
branches at fixed F, with the time-domain multipliers of those fold orbits; scipy's brentq on F
finds where the pair there reaches the unit circle; (2) the Neimark–Sacker bifurcations of
those branches change sides of the fold there (they merge with it); (3) the Neimark–Sacker
curve, continued by its own extended system, meets the fold curve at the same point; (4) the
exact orbit there by shooting has a multiplier +1 and a pair on the unit circle.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

import ridelab as rl
from ridelab.model import at
from ridelab.model.bodies import PointMass
from ridelab.model.elements import LinearSpringDamper, PolynomialDamper, PolynomialSpring
from ridelab.model.ports import road
from ridelab.model.vehicle import Output, RoadInput, VehicleModel

P, A = "excitation.frequency_hz", "excitation.amplitude"
TWO_PI = 2 * np.pi
H = 10


@pytest.fixture(scope="module")
def model():
    g = road("ground")
    return VehicleModel(
        name="duffing-van-der-pol",
        bodies=(PointMass(name="m1", mass=1.0), PointMass(name="m2", mass=1.0)),
        elements=(
            PolynomialSpring(name="spring", top=at("m1"), bottom=g, k1=1.0, k3=0.1),
            LinearSpringDamper(name="damper", top=at("m1"), bottom=g, c=0.05),
            LinearSpringDamper(name="coupling", top=at("m2"), bottom=at("m1"), k=0.2),
            LinearSpringDamper(name="spring2", top=at("m2"), bottom=g, k=2.5),
            PolynomialDamper(name="vdp", top=at("m2"), bottom=g, c1=-0.02, c3=0.05),
        ),
        road_inputs=(RoadInput("ground"),),
        outputs=(Output("disp1", "displacement", at("m1"), unit="m"),),
        gravity=0.0,
    )


def _force(F):
    return rl.HarmonicForce(at("m1"), F, np.pi / 2)  # F cos ωt


def _branch(model, F, lo=0.7, hi=1.6):
    return rl.continuation(model, P, lo / TWO_PI, hi / TWO_PI, excitation=_force(F),
                           harmonics=H, options={"hill": False})  # fmt: skip


def _of(br, kind):
    return [b for b in br.bifurcations if b.kind == kind]


@pytest.fixture(scope="module")
def branch(model):
    """F = 0.2 N: Neimark–Sacker on the upper branch, the jump-down fold, a second
    Neimark–Sacker on the middle branch, the jump-up fold."""
    br = _branch(model, 0.2)
    assert [b.kind for b in br.bifurcations] == ["neimark-sacker", "fold", "neimark-sacker",
                                                  "fold"]  # fmt: skip
    return br


@pytest.fixture(scope="module")
def fold_curve(branch):
    return rl.nonlinear.continue_bifurcation(_of(branch, "fold")[0], A, 0.2, 0.12)


def _fns(curve):
    return [s for s in curve.special_points if s.kind == "fold-neimark-sacker"]


def _pair_modulus(mu):
    """|μ| − 1 of the complex pair among multipliers ``mu`` (the one nearest +1 removed)."""
    rest = np.delete(mu, np.argmin(np.abs(mu - 1.0)))
    pair = rest[np.abs(rest.imag) > 1e-6]
    assert pair.size == 2
    return float(np.abs(pair[0]) - 1.0)


def test_fold_curve_finds_where_the_folds_of_continuations_gain_a_critical_pair(model,
                                                                               fold_curve):
    (sp,) = _fns(fold_curve)
    assert sp.converged and sp.residual < 1e-10
    folds = {}

    def pair_at_fold(F):  # the one-parameter fold at F and its time-domain multipliers
        folds[F] = _of(_branch(model, F, 1.1, 1.3), "fold")[0]
        return _pair_modulus(folds[F].multipliers)

    F0 = brentq(pair_at_fold, 0.135, 0.145, xtol=1e-12)
    fold = folds[F0] if F0 in folds else _of(_branch(model, F0, 1.1, 1.3), "fold")[0]
    # measured: 5.8e-11 N at H = 6
    assert sp.values[A] == pytest.approx(F0, abs=1e-9)
    assert sp.values[P] == pytest.approx(fold.value, abs=1e-9)
    # the multipliers stored at the point: +1 (the fold) and a pair on the unit circle
    assert np.min(np.abs(sp.multipliers - 1.0)) < 1e-4
    assert abs(_pair_modulus(sp.multipliers)) < 1e-9
    # the pair is not at a resonance (θ = 2.07 rad)
    assert 1.5 < abs(np.angle(sp.multipliers[np.argmax(np.abs(sp.multipliers.imag))])) < 2.5


def test_neimark_sacker_bifurcations_of_continuations_change_sides_of_the_fold(model,
                                                                              fold_curve):
    """The Neimark–Sacker curve touches the fold curve there: just above the point one of the
    branch's two Neimark–Sacker bifurcations lies on the middle branch (between the folds),
    just below both lie on the upper branch (before the jump-down fold)."""
    (sp,) = _fns(fold_curve)
    Fz = sp.values[A]
    for F, between in ((Fz * 1.001, 1), (Fz * 0.9995, 0)):
        br = _branch(model, F, 1.1, 1.35)
        f1, f2 = _of(br, "fold")
        ns = _of(br, "neimark-sacker")
        assert len(ns) == 2
        assert sum(f1.arclength < n.arclength < f2.arclength for n in ns) == between


def test_neimark_sacker_curve_meets_the_fold_curve_at_the_same_point(branch, fold_curve):
    """From the upper branch's Neimark–Sacker point: down in F, along the curve a real
    multiplier reaches +1 (the "plus" test) where the fold curve's pair reaches the circle."""
    ns = rl.nonlinear.continue_bifurcation(_of(branch, "neimark-sacker")[0], A, 0.2, 0.12)
    kinds = [s.kind for s in ns.special_points]
    assert "fold-neimark-sacker" in kinds
    (a,), (b,) = _fns(ns), _fns(fold_curve)
    # measured: 1.5e-11 N and 4e-15 Hz at H = 10 (9e-7 N at H = 6: the fold curve's fold is
    # HB's, the Neimark–Sacker curve's +1 the time domain's)
    assert a.values[A] == pytest.approx(b.values[A], abs=1e-9)
    assert a.values[P] == pytest.approx(b.values[P], abs=1e-9)
    # along the curve the stored multipliers keep the critical pair on the circle
    mu = ns.multipliers
    assert np.all(np.isfinite(mu))
    on_circle = np.sort(np.abs(np.abs(mu) - 1.0), axis=1)[:, :2]
    assert on_circle.max() < 1e-5


def test_shooting_orbit_at_the_point_has_the_multipliers(model, fold_curve):
    """The exact (time-domain) orbit there, by shooting from the curve's orbit."""
    (sp,) = _fns(fold_curve)
    exc = _force(sp.values[A])
    orb = rl.harmonic_balance(model, sp.values[P], excitation=exc, harmonics=H,
                              initial_state=dict(zip(fold_curve.state_names, sp.state,
                                                     strict=True)))  # fmt: skip
    # measured 5.7e-7: at a fold HB's Newton converges along the null vector only to about
    # the square root of its tolerance
    np.testing.assert_allclose(orb.coefficients, sp.coefficients, atol=5e-6)
    sh = rl.nonlinear.shooting(model, sp.values[P], excitation=exc, initial_guess=orb,
                               steps=4000)  # fmt: skip
    mu = sh.floquet_multipliers
    # measured at H = 10: 7e-7 from +1 (HB's truncation) and the pair 1e-8 off the circle
    assert np.min(np.abs(mu - 1.0)) < 5e-6
    assert abs(_pair_modulus(mu)) < 1e-7


def test_one_dof_fold_curve_has_no_codimension_two_point_but_its_cusp():
    """A 1-DOF Duffing oscillator's fold orbits have one other multiplier, real and inside
    (det Φ = exp(−cT)): nothing but the cusp; ``codimension_two=False`` skips the
    multipliers."""
    from ridelab.model.builders import forced_oscillator

    duff = forced_oscillator(k1=1.0, k3=0.1, c=0.05)
    br = rl.continuation(duff, P, 0.8 / TWO_PI, 1.6 / TWO_PI, excitation=_force_at("mass"),
                         harmonics=1)  # fmt: skip
    cv = rl.nonlinear.continue_bifurcation(_of(br, "fold")[0], A, 0.18, 0.01)
    assert [s.kind for s in cv.special_points] == ["cusp"]
    T = 1.0 / cv.values[P]
    # the product of the two multipliers is exp(−cT) (Liouville), the critical one +1
    np.testing.assert_allclose(np.prod(cv.multipliers, axis=1).real, np.exp(-0.05 * T),
                               rtol=1e-6)  # fmt: skip
    off = rl.nonlinear.continue_bifurcation(_of(br, "fold")[0], A, 0.18, 0.01,
                                            codimension_two=False)  # fmt: skip
    assert off.multipliers is None
    np.testing.assert_array_equal(off.values[A], cv.values[A])


def _force_at(port, F=0.18):
    return rl.HarmonicForce(at(port), F, np.pi / 2)
