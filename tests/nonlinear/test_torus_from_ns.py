"""A torus branch started at a Neimark–Sacker point (rl.nonlinear.continue_torus(bifurcation,
…)) on seed 002's quarter car (A = 0.01 m): the torus born at the 3.8485 Hz point of the
harmonic-balance branch, by the branch switch at the point (Hill's neutral pair of the orbit)
or solved ``offset`` below it from a time-domain first guess, and continued down. Oracles: the
critical Floquet multiplier of rl.continuation at the point, and each start against the
other."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ConvergenceError

A = 0.01
OFFSET = 0.005  # Hz


@pytest.fixture(scope="module")
def ns(qc):
    br = rl.continuation(qc, "excitation.frequency_hz", 3.7, 4.0, amplitude=A, harmonics=8)
    return next(b for b in br.bifurcations if b.kind == "neimark-sacker"
                and abs(b.value - 3.848) < 0.01)  # fmt: skip


@pytest.fixture(scope="module")
def switched(ns):
    return rl.nonlinear.continue_torus(ns, 3.75)


def test_branch_switch_starts_at_the_multiplier_angle(ns, switched):
    tb = switched
    assert tb.termination == "reached stop"
    assert tb.values[0] == pytest.approx(ns.value, abs=1e-12)
    assert tb.self_excited_fraction[0] == 0.0
    assert tb.converged.all() and np.all(tb.residual < 1e-9)
    # at the point f2 is Hill's neutral frequency: equal to f·θ/(2π) modulo f of the Floquet
    # multiplier (monodromy, H = 8 branch) to 1.6e-8 Hz measured
    f_ns = ns.value * abs(np.angle(ns.critical)) / (2 * np.pi)
    assert abs(tb.second_frequency_hz[0] % tb.values[0] - f_ns) < 1e-7
    # the torus grows from zero, like sqrt(p_NS − p): fraction²/distance over the first five
    # points measured constant to 2.5 %
    d = ns.value - tb.values[1:6]
    r = tb.self_excited_fraction[1:6] ** 2 / d
    assert np.all(d > 0) and r.max() / r.min() < 1.1


def test_both_starts_reach_the_same_torus(ns, switched):
    # the branch switch and the time-domain start OFFSET below the point, both continued to
    # 3.75 Hz: f2 there measured 2.7e-15 Hz apart, the body_acc RMS 1.1e-15 relative (both
    # Newton-converged at the same stop; asserted at the Newton tolerance's level)
    tb = rl.nonlinear.continue_torus(ns, 3.75, offset=OFFSET)
    assert abs(tb.second_frequency_hz[-1] - switched.second_frequency_hz[-1]) < 1e-11
    assert tb.equivalent_rms["body_acc"][-1] == pytest.approx(
        switched.equivalent_rms["body_acc"][-1], rel=1e-10)  # fmt: skip


def test_switch_towards_the_stable_side_says_where_the_torus_is(ns):
    tb = rl.nonlinear.continue_torus(ns, 3.95)
    assert tb.values[-1] < ns.value and "exists below it" in tb.message


def test_branch_from_the_point_starts_at_its_angle(ns):
    tb = rl.nonlinear.continue_torus(ns, 3.75, offset=OFFSET)
    assert tb.termination == "reached stop" and tb.values[-1] == pytest.approx(3.75, abs=1e-12)
    assert tb.values[0] == pytest.approx(ns.value - OFFSET, abs=1e-12)
    assert tb.converged.all() and np.all(tb.residual < 1e-9)
    # f2 → f·θ/(2π) modulo f at the point; OFFSET away it is off by O(|df2/dp|·OFFSET): with
    # the slope between the first two points, measured 3.2e-3 Hz = 2.1 × slope·OFFSET (f2
    # steepens towards the point, where the torus amplitude goes like sqrt(distance)); 4×
    f_ns = ns.value * abs(np.angle(ns.critical)) / (2 * np.pi)
    slope = abs(np.diff(tb.second_frequency_hz[:2]) / np.diff(tb.values[:2]))[0]
    err = abs(tb.second_frequency_hz[0] % tb.values[0] - f_ns)
    assert err <= 4 * slope * OFFSET
    # the torus grows away from the point (self-excited fraction ~ sqrt(distance))
    assert tb.self_excited_fraction[0] < 0.4 < tb.self_excited_fraction[-1]


def test_the_stable_side_has_no_attracting_torus(ns):
    # above 3.8485 Hz the periodic orbit is stable (a supercritical point): the first guess
    # falls onto it, and the error says so
    with pytest.raises(ConvergenceError, match=r"no torus was found at excitation.frequency_hz"):
        rl.nonlinear.continue_torus(ns, 3.95, offset=OFFSET)
