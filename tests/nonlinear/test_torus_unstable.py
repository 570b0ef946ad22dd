"""An unstable torus of seed 002's quarter car (A = 0.01 m): the torus born at the subcritical
Neimark–Sacker point 4.2314 Hz of the harmonic-balance branch (its second frequency the
wheel-hop mode, 25.2 Hz, which the branch switch reads off Hill's eigenvector), continued up to
4.235 Hz where the periodic orbit is stable again and this torus repels. Oracle: an
rl.simulate run started 1e-3 off it leaves at the rate of its largest transverse exponent."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl

A = 0.01


@pytest.fixture(scope="module")
def torus(qc):
    br = rl.continuation(qc, "excitation.frequency_hz", 4.0, 4.4, amplitude=A, harmonics=8)
    ns = [b for b in br.bifurcations if b.kind == "neimark-sacker"][-1]
    assert abs(ns.value - 4.2314) < 1e-3
    tb = rl.nonlinear.continue_torus(ns, 4.24)
    return ns, tb, tb.orbit(int(np.argmin(np.abs(tb.values - 4.235))))


def test_subcritical_torus_lies_on_the_stable_side_with_the_wheel_hop_frequency(torus):
    ns, tb, orb = torus
    assert tb.termination == "reached stop" and np.all(tb.values >= ns.value - 1e-12)
    f_ns = ns.value * abs(np.angle(ns.critical)) / (2 * np.pi)
    f2 = tb.second_frequency_hz[0]
    # the multiplier fixes f2 modulo f: 25.209 Hz = 6 f − f·θ/2π (measured 3.8e-8 Hz)
    err = min(abs(f2 % ns.value - f_ns), abs(-f2 % ns.value - f_ns))
    assert err < 2e-7
    assert 20.0 < f2 < 30.0


def test_unstable_torus_repels_at_its_exponent(qc, torus):
    # exponents +0.117, +0.093, −0.092 1/s (interval of the largest [0.111, 0.123], 200
    # periods); RK4 (T/400) from 1e-3 off in body.z: the scaled distance grows from 1e-3 to
    # 0.07 in 38 s; its log slope over 2e-3–0.1 measured 0.098 1/s against 0.117 (16 %: the
    # second exponent, +0.093, shares the growth over so short a window); asserted 30 %
    _, _, orb = torus
    st = orb.stability(periods=200)
    assert st.stable is False and st.ci[0, 0] > 0
    scale = orb.evaluate(np.linspace(0, 50, 5000)).std(axis=0)
    f1 = orb.frequencies_hz[0]
    T = 1 / f1
    x0 = orb.x0.copy()
    x0[0] += 1e-3 * scale[0]
    sim = rl.simulate(qc, rl.road.harmonic(A, frequency=f1), speed=0.0,
                      duration=round(45 / T) * T, dt=T / 400, initial_state=x0)  # fmt: skip
    k = np.arange(0, sim.t.size, 400 * 4)
    d = orb.distance(sim.t[k], sim.states[k], scale)
    keep = (d > 2e-3) & (d < 0.1)
    slope = np.polyfit(sim.t[k][keep], np.log(d[keep]), 1)[0]
    assert keep.sum() >= 15
    assert slope == pytest.approx(st.largest, rel=0.3)
    assert d[-1] > 20 * d[0]
