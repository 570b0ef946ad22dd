"""Branch switching at a symmetry-breaking pitchfork (rl.nonlinear.switch_branch at a
"branch-point") and the symmetry-breaking warning, on Ueda's oscillator
x'' + 0.05 x' + x³ = 7.5 cos ωt assembled from elements (``forced_oscillator`` with k1 = 0):
its symmetric period-1 orbit (odd harmonics only) meets a pitchfork near ω = 1.4933 rad/s,
below which a pair of mirrored asymmetric orbits (with a mean and even harmonics) branches off
and leads into the period-doubling cascade near ω = 1.35.

Oracles, none of them harmonic balance: the shooting continuation's branch point (RK4
monodromy, 1000 steps a period); ``rl.periodic_response`` steady states (RK4 time domain,
long transients) started next to the new branch's orbits; and the root of the time-domain
orbits' squared mean (the even part that vanishes at a pitchfork, ∝ ω_bp − ω) fitted over
four frequencies below the point."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear.bifurcation import SYMMETRY_TOL, symmetry_breaking
from ridelab.nonlinear.continuation import _problem
from ridelab.nonlinear.forcing import HarmonicForce

W = 2 * np.pi  # rad/s per Hz
COS = np.pi / 2  # HarmonicForce is F sin(2πft + phase)


@pytest.fixture(scope="module")
def ueda():
    return forced_oscillator("ueda", k1=0.0, k3=1.0, c=0.05)


@pytest.fixture(scope="module")
def force():
    return HarmonicForce(at("mass"), 7.5, COS)


@pytest.fixture(scope="module")
def symmetric(ueda, force):
    return rl.continuation(ueda, "excitation.frequency_hz", 1.6 / W, 1.4 / W, harmonics=16,
                           excitation=force, initial_state={"mass.z": 2.0})  # fmt: skip


@pytest.fixture(scope="module")
def bp(symmetric):
    (b,) = [b for b in symmetric.bifurcations if b.kind == "branch-point"]
    return b


@pytest.fixture(scope="module")
def broken(symmetric, bp):
    return rl.nonlinear.switch_branch(symmetric, bp, stop=1.4 / W)


def _even(C):
    """Largest even-harmonic amplitude (the mean included) of coefficient rows C (m, n_x)."""
    H = (C.shape[0] - 1) // 2
    ev = [abs(C[0])] + [np.hypot(C[2 * j - 1], C[2 * j]) for j in range(2, H + 1, 2)]
    return float(np.max(ev))


def test_branch_point_is_where_shooting_finds_it(ueda, force, symmetric, bp, broken):
    # the old branch is symmetric: even harmonics at round-off on every orbit
    assert max(_even(C) for C in symmetric.coefficients) < 1e-10  # measured 4.5e-13
    assert abs(bp.critical - 1) < 1e-4  # multiplier +1 (measured 6.4e-6, RK4 monodromy)
    sh = rl.continuation(ueda, "excitation.frequency_hz", 1.6 / W, 1.4 / W, method="shooting",
                         options={"shooting_steps": 1000}, excitation=force,
                         initial_state={"mass.z": 2.0})  # fmt: skip
    (sbp,) = [b for b in sh.bifurcations if b.kind == "branch-point"]
    assert abs(W * (sbp.value - bp.value)) < 3e-9  # measured 5.2e-10 rad/s
    assert W * bp.value == pytest.approx(1.4932522, abs=1e-6)
    # switched on the shooting branch (the null vector of [Φ − I, x_p]): the same broken
    # orbits, the mean of shooting's RK4 orbit against HB's at 1.4 rad/s (one half or its
    # mirror: |mean|), measured 1.1e-10
    two = rl.nonlinear.switch_branch(sh, sbp, stop=1.4 / W)
    assert two.termination == "reached stop" and two.values[-1] == broken.values[-1]
    assert two.stats["branch_point_old_tangent_in_null_space"] > 0.999
    m_sh, m_hb = two.coefficients[-1][0, 0], broken.coefficients[-1][0, 0]
    assert abs(abs(m_sh) - abs(m_hb)) < 1e-9 and abs(m_hb) > 0.03


def test_switched_branch_breaks_the_symmetry_and_warns(symmetric, bp, broken):
    st = broken.stats
    # the direction came from a two-dimensional null space holding the old tangent
    assert st["branch_point_null_singular_value"] < 1e-8  # measured 1.4e-11
    assert st["branch_point_next_singular_value"] > 1e-3  # measured 1.8e-2
    assert st["branch_point_old_tangent_in_null_space"] > 0.999  # measured 0.999999
    assert broken.termination == "reached stop" and broken.subharmonic == 1
    assert W * broken.values[0] == pytest.approx(W * bp.value, abs=1e-4)
    # the orbits have a mean and even harmonics that grow like sqrt(ω_bp − ω)
    ev = np.array([_even(C) for C in broken.coefficients])
    assert ev[-1] > 0.05 and np.all(ev[1:] > SYMMETRY_TOL)
    assert any("break the symmetry" in w for w in broken.warnings)
    assert not any("break the symmetry" in w for w in symmetric.warnings)
    # the other half of the pitchfork is the mirror image 2x_eq − x(t + T/2)
    other = rl.nonlinear.switch_branch(symmetric, bp, stop=1.4 / W, amplitude=-0.02)
    i = int(np.argmin(np.abs(other.values - broken.values[-1])))
    assert other.values[i] == pytest.approx(broken.values[-1], abs=1e-12)
    C, D = broken.coefficients[-1][:, 0], other.coefficients[i][:, 0]
    sign = np.where(np.concatenate([[0], np.repeat(np.arange(1, 17), 2)]) % 2 == 1, 1, -1)
    np.testing.assert_allclose(D, sign * C, atol=1e-10)  # measured 4.4e-16
    fold = rl.continuation(forced_oscillator("duff", k1=1.0, k3=0.1, c=0.05),
                           "excitation.frequency_hz", 0.8 / W, 1.6 / W, harmonics=5,
                           excitation=HarmonicForce(at("mass"), 0.18, COS))  # fmt: skip
    assert fold.bifurcations[0].kind == "fold"
    with pytest.raises(ParameterError, match="branch-point"):
        rl.nonlinear.switch_branch(fold, fold.bifurcations[0])


@pytest.mark.parametrize("w", [1.47, 1.42])
def test_broken_orbits_are_time_domain_steady_states(ueda, force, broken, w):
    i = int(np.argmin(np.abs(broken.values * W - w)))
    assert broken.stable[i]
    x0 = broken.x0[i]
    res = rl.periodic_response(ueda, broken.values[i], excitation=force,
                               initial_state={"mass.z": x0[0] + 1e-3, "mass.z_dot": x0[1]},
                               options={"transient_periods": 3000, "record_periods": 20,
                                        "steps_per_period": 1000})  # fmt: skip
    assert res.regime == "period-1"
    # measured 2.2e-6 / 7.7e-6 (HB's truncation at H = 16 and RK4's step error)
    np.testing.assert_allclose(res.poincare[-1], x0, atol=3e-5)
    # the time domain breaks the symmetry as much: its mean is the orbit's
    m0 = broken.coefficients[i][0, 0]
    assert res.harmonics["mass.z"][0] == pytest.approx(m0, abs=2e-9)  # measured 2.3e-10


def test_branch_point_is_where_the_time_domain_mean_vanishes(ueda, force, bp, broken):
    # |mean|² ∝ ω_bp − ω at a pitchfork: a quadratic fit over four time-domain orbits'
    # squared means (1000 periods of transient from next to the new branch), its root
    ws = np.array([1.477, 1.481, 1.485, 1.489])
    means = []
    for w in ws:
        i = int(np.argmin(np.abs(broken.values * W - w)))
        orb = rl.harmonic_balance(ueda, w / W, excitation=force, harmonics=16,
                                  initial_guess=broken.orbit(i))  # fmt: skip
        x0 = dict(zip(orb.state_names, orb.x0 + 1e-5, strict=True))
        res = rl.periodic_response(ueda, w / W, excitation=force, initial_state=x0,
                                   options={"transient_periods": 3000, "record_periods": 20})
        assert res.regime == "period-1"
        means.append(res.harmonics["mass.z"][0])
    roots = np.roots(np.polyfit(ws, np.square(means), 2))
    root = roots[np.argmin(np.abs(roots - W * bp.value))].real
    assert abs(root - W * bp.value) < 5e-5  # measured 1.4e-5 rad/s (the fit's curvature)


def test_warning_needs_a_symmetric_model(ueda, force, symmetric):
    # the symmetric branch: no broken orbit
    pb = _problem(symmetric.context, symmetric.values[0])
    assert symmetry_breaking(symmetric, pb, np.zeros(2)) is None
    # Duffing–Holmes in-well orbits: a symmetric model, orbits off the symmetry -> warning
    holmes = forced_oscillator("holmes", k1=-1.0, k3=1.0, c=0.3)
    e = HarmonicForce(at("mass"), 0.2, COS)
    hw = rl.continuation(holmes, "excitation.amplitude", 0.2, 0.22, frequency_hz=1.2 / W,
                         excitation=e, harmonics=16, initial_state={"mass.z": 1.0})
    pb = _problem(hw.context, hw.values[0])
    assert "break the symmetry" in symmetry_breaking(hw, pb, np.zeros(2))
    # gravity on a hardening spring: the law is not odd about the sagged equilibrium, the
    # mirrored orbit does not balance -> no warning although even harmonics are there
    sag = forced_oscillator("sag", k1=1.0, k3=1.0, c=0.1, gravity=9.81)
    sb = rl.continuation(sag, "excitation.amplitude", 0.5, 0.6, frequency_hz=1.2 / W,
                         excitation=HarmonicForce(at("mass"), 0.5, COS), harmonics=16)
    C = sb.coefficients[-1][:, 0]
    assert np.hypot(C[3], C[4]) > 1e-3 * np.hypot(C[1], C[2])  # a second harmonic
    xs = rl.assemble(sag, require_stable=False).x_static
    pb = _problem(sb.context, sb.values[0])
    assert symmetry_breaking(sb, pb, xs) is None
