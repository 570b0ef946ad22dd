"""Harmonic balance on vehicle models against time-domain runs of the compiled kernel: sweep
jumps at the folds, Neimark–Sacker points at the edge of seed 002's quasi-periodic motion,
Bouc–Wen loops, a tyre that lifts off, and the period-doubling branch of a forced oscillator.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import ridelab as rl
from _agreement import record_agreement
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad, period_samples

_spec = importlib.util.spec_from_file_location(
    "hb_kernel_sweep", Path(__file__).parents[1] / "nonlinear" / "kernel_sweep.py"
)
_mod = sys.modules.setdefault("hb_kernel_sweep", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(_mod)
kernel_sweep = _mod.kernel_sweep

SEED002 = rl.preset("bifurcation-quarter-car")


def _quarter_car(**changes):
    """Seed 002's quarter car with positive damping and the given changes."""
    base = {"suspension.k3": 0.0, "suspension_damper.c1": 1500.0, "suspension_damper.c3": 0.0,
            "tyre.k_cubic": 0.0}  # fmt: skip
    return SEED002.replace({**base, **changes})


def _steady(system, exc, f, x0, periods, steps):
    """The last of ``periods`` RK4 periods: ``(sections, X of the last period)``."""
    R, RD, L = period_samples(system, exc, f, steps)
    st, _, P, X, *_ = system.kernel.periodic(x0, periods, steps, 1.0 / f, R, RD, L,
                                              record_from=periods - 6)  # fmt: skip
    assert st == 0
    return P, X[-steps:]


def test_hardening_quarter_car_folds_are_the_sweep_jumps():
    # ks3 > 0 (hardening), light linear damping, a 3 mm road: a Duffing-like body resonance
    car = _quarter_car(**{"suspension.k3": 3e7, "suspension_damper.c1": 400.0})
    A = 0.003
    br = rl.continuation(car, "excitation.frequency_hz", 3.5, 6.0, amplitude=A, harmonics=12)
    up, lo = sorted(br.folds(), reverse=True)
    assert all(b.located_by == "minimally-extended-system" for b in br.bifurcations)
    values = np.linspace(4.2, 5.0, 41)  # step 0.02 Hz
    step = values[1] - values[0]
    sw = kernel_sweep(rl.assemble(car), HarmonicRoad(A), values, outputs=["sws"])
    jump_error = 0.0
    for d, fold, sign in ((sw.forward, up, -1), (sw.backward, lo, +1)):
        y = d.equivalent_rms["sws"]
        k = int(np.argmax(sign * np.diff(y)))  # the largest drop (forward) / rise (backward)
        jump = 0.5 * (d.values[k] + d.values[k + 1])
        jump_error = max(jump_error, abs(jump - fold))
        assert abs(np.diff(y)[k]) > 0.3 * y.max()
        assert abs(jump - fold) <= step, (jump, fold)
    record_agreement(
        "hardening quarter car: sweep jumps at the HB folds",
        jump_error,
        step,
        "folds of the HB branch (H = 12)",
        metric="|jump − fold|, Hz (tolerance: one sweep step)",
    )
    # every steady state of the sweeps is the HB orbit solved at its frequency from the
    # nearest stable branch point with the same amplitude (the sweep's branch)
    y = br.equivalent_rms["sws"]
    worst = 0.0
    for d in (sw.forward, sw.backward):
        for v, ys in zip(d.values, d.equivalent_rms["sws"], strict=True):
            near = br.stable * (np.abs(br.values - v) + 10 * np.abs(y / ys - 1))
            i = int(np.argmin(np.where(br.stable, near, np.inf)))
            orb = rl.harmonic_balance(car, v, A, harmonics=12, initial_guess=br.orbit(i))
            worst = max(worst, abs(orb.equivalent_rms["sws"] / ys - 1))
    record_agreement(
        "hardening quarter car: sweep steady states on the HB branch",
        worst,
        3e-6,
        "HB orbit at each swept frequency",
        metric="max rel. difference of sws",
    )
    assert worst < 3e-6, worst  # achieved 6e-7 (RK4, 200 steps per period)


def test_seed002_quasi_periodic_sweep_values_lie_on_the_unstable_branch_with_ns_edges():
    # the printed model (negative linear damping) at 1 cm: the periodic branch is stable only
    # near the body resonance, where the forced amplitude lets the cubic damping win
    A = 0.01
    br = rl.continuation(SEED002, "excitation.frequency_hz", 3.6, 4.4, amplitude=A,
                         harmonics=16)  # fmt: skip
    ns = [b.value for b in br.bifurcations if b.kind == "neimark-sacker"]
    assert len(ns) >= 2 and all(b.kind == "neimark-sacker" for b in br.bifurcations)
    values = np.linspace(3.6, 4.4, 41)
    step = values[1] - values[0]
    sw = kernel_sweep(rl.assemble(SEED002, require_stable=False), HarmonicRoad(A), values,
                      direction="forward")  # fmt: skip
    # Poincaré sections that do not close (spread over the amplitude); next to a
    # Neimark–Sacker point (|μ| → 1) 300 transient periods do not settle: undecided
    quasi = sw.forward.spread > 0.1
    periodic = sw.forward.spread < 1e-3
    assert quasi.sum() > 20 and periodic.sum() > 10 and (quasi | periodic).sum() >= 39
    stable_at = np.interp(values, br.values, br.stable.astype(float))
    assert np.all(stable_at[quasi] == 0.0)  # every quasi-periodic value: unstable branch
    assert np.all(stable_at[periodic] == 1.0)
    k = np.flatnonzero(quasi | periodic)
    change = periodic[k][1:] != periodic[k][:-1]
    edges = 0.5 * (values[k][1:] + values[k][:-1])[change]
    assert edges.size == 2
    record_agreement(
        "seed 002 at 1 cm: edges of the periodic window at Neimark–Sacker points",
        max(min(abs(np.array(ns) - e)) for e in edges),
        step,
        "Neimark–Sacker points of the HB branch (H = 16)",
        metric="|edge − NS|, Hz (tolerance: one sweep step)",
    )
    for e in edges:  # each edge of the periodic window has a Neimark–Sacker point
        assert min(abs(np.array(ns) - e)) <= step
    # and on the periodic window HB equals the time-domain steady state
    i = np.flatnonzero(periodic)
    hb = np.interp(values[i], br.values, br.equivalent_rms["body.z"])
    record_agreement(
        "seed 002 at 1 cm: periodic sweep values on the HB branch",
        np.abs(hb / sw.forward.equivalent_rms["body.z"][i] - 1).max(),
        2e-3,
        "HB branch (interpolated)",
        metric="max rel. difference of body.z eq. rms",
    )
    np.testing.assert_allclose(hb, sw.forward.equivalent_rms["body.z"][i], rtol=2e-3)  # 6e-4


def test_bouc_wen_hb_loop_is_the_time_domain_hysteresis_loop():
    car = rl.preset("ford-granada-half-car").replace(
        {"front_suspension.alpha": 0.5, "rear_suspension.alpha": 0.5}
    )
    speed, A, f, steps = 20.0, 0.02, 1.5, 4096
    system = rl.assemble(car, speed=speed)
    exc = HarmonicRoad(A)
    P, X = _steady(system, exc, f, system.x_static, 400, steps)
    assert np.ptp(P, axis=0).max() < 1e-12  # a settled orbit
    t = np.arange(steps) / steps / f
    R, RD, L = period_samples(system, exc, f, steps)
    _, _, F_td = system.kernel.evaluate(X, R[:-1:2], RD[:-1:2], L[:-1:2])
    e = system.element_names.index("front_suspension")
    n = system.n_dof
    d_td = X[:, :n] @ system.G[e] + R[:-1:2] @ system.H[e]
    errors = {}
    for H in (16, 64):
        orb = rl.harmonic_balance(car, f, A, harmonics=H, speed=speed)
        Xh = orb.evaluate(t)
        _, _, F_hb = system.kernel.evaluate(Xh, R[:-1:2], RD[:-1:2], L[:-1:2])
        d_hb = Xh[:, :n] @ system.G[e] + R[:-1:2] @ system.H[e]
        f_scale = np.ptp(F_td[:, e])
        errors[H] = (np.max(np.abs(F_hb[:, e] - F_td[:, e])) / f_scale,
                     np.max(np.abs(d_hb - d_td)) / np.ptp(d_td))  # fmt: skip
        # the dissipated energy per cycle: the loop area ∮ f dδ
        area = [np.trapezoid(np.append(F[:, e], F[0, e]), np.append(d, d[0]))
                for F, d in ((F_hb, d_hb), (F_td, d_td))]  # fmt: skip
        assert area[1] > 0
        errors[H] += (abs(area[0] / area[1] - 1),)
    # convergence in H (|δ̇| in the Bouc–Wen law: algebraic): achieved (force, deflection,
    # loop area) 2.3e-4, 6.6e-6, 2.4e-6 at H = 16 and 1.3e-5, 5.1e-7, 3.8e-7 at H = 64
    for H, tol in ((16, 1e-3), (64, 5e-5)):
        record_agreement(
            f"Bouc–Wen half car: HB hysteresis loop, H = {H}",
            max(errors[H]),
            tol,
            "time-domain steady state (4096 RK4 steps per period)",
            metric="max rel. error of force, deflection, loop area",
        )
    assert max(errors[16]) < 1e-3
    assert max(errors[64]) < 5e-5
    assert errors[64][0] < 0.1 * errors[16][0]


def test_lift_off_tyre_hb_shooting_and_time_domain_agree():
    car = _quarter_car(**{"tyre.lift_off": True, "tyre.c": 400.0})
    f, A, steps = 10.0, 0.02, 8192
    system = rl.assemble(car)
    P, X = _steady(system, HarmonicRoad(A), f, system.x_static, 2000, steps)
    scale = np.ptp(X, axis=0)
    # the wheel is in the air for a tenth of the period
    Y, _ = system.kernel.signals(X, *period_samples(system, HarmonicRoad(A), f, steps)[:2], 2,
                                 outputs=["tyre_force"])  # fmt: skip
    air = float(np.mean(Y[0] <= 0.0))
    assert 0.05 < air < 0.2
    sh = rl.nonlinear.shooting(car, f, A, steps=steps)
    assert sh.stable
    record_agreement(
        "lift-off tyre: shooting against the time-domain steady state",
        np.abs(sh.x0 - P[-1]).max() / scale.max(),
        1e-9,
        "RK4, 2000 periods",
        metric="max |Δx0| / largest state range",
    )
    np.testing.assert_allclose(sh.x0, P[-1], rtol=0, atol=1e-9 * scale.max())
    t = np.arange(steps) / steps / f
    err = {}
    for H in (16, 64):
        hb = rl.harmonic_balance(car, f, A, harmonics=H, options={"floquet_steps": steps})
        err[H] = (float(np.max(np.abs(hb.evaluate(t) - X) / scale)),
                  float(np.max(np.abs(hb.x0 - sh.x0) / scale)))  # fmt: skip
        assert hb.stable
    # the touchdown force step c·δ̇ makes the convergence slow (achieved over the period
    # 9.8e-5 at H = 16, 2.8e-5 at H = 64; at t = 0: 2.7e-6, 4.2e-6)
    record_agreement(
        "lift-off tyre: HB (H = 64) against the time domain and shooting",
        max(err[64]),
        1e-4,
        "RK4 steady state; shooting",
        metric="max |Δx| / state range over the period",
    )
    assert max(err[64]) < 1e-4
    assert err[64][0] < 0.5 * err[16][0]
    # the convergence report: the orbit's change from one H to the next shrinks
    table = rl.nonlinear.harmonic_convergence(car, f, A, harmonics=(8, 16, 32),
                                              options={"floquet_steps": 2000})  # fmt: skip
    assert list(table.index) == [8, 16, 32] and table["residual"].max() < 1e-10
    ch = table["change"].to_numpy()
    assert np.isnan(ch[0]) and ch[2] < ch[1] < 1e-3


def test_period_doubling_of_a_forced_oscillator_and_its_period_two_branch():
    # Duffing–Holmes x'' + 0.3x' − x + x³ = γ cos(1.2t), orbit in the right-hand well
    model = forced_oscillator("holmes", k1=-1.0, k3=1.0, c=0.3)
    fz = 1.2 / (2 * np.pi)
    exc = HarmonicForce(at("mass"), 0.2, np.pi / 2)
    kw = dict(frequency_hz=fz, excitation=exc, initial_state={"mass.z": 1.0})
    br = rl.continuation(model, "excitation.amplitude", 0.2, 0.3, harmonics=16, **kw)
    pd = [b for b in br.bifurcations if b.kind == "period-doubling"]
    if len(pd) == 1:
        record_agreement(
            "Duffing–Holmes: period-doubling multiplier",
            abs(pd[0].critical + 1),
            1e-6,
            "−1 (a period doubling)",
            metric="|μ + 1|",
        )
    assert len(pd) == 1 and abs(pd[0].critical + 1) < 1e-6
    # the independent method: shooting locates the same period doubling (achieved 6e-10)
    sh = rl.continuation(model, "excitation.amplitude", 0.2, 0.3, method="shooting",
                         options={"shooting_steps": 1000}, **kw)  # fmt: skip
    record_agreement(
        "Duffing–Holmes: period doubling by shooting and by HB",
        max(abs(b.value - pd[0].value) for b in sh.bifurcations),
        3e-9,
        "HB continuation (H = 16)",
        metric="max abs. difference, N",
    )
    np.testing.assert_allclose([b.value for b in sh.bifurcations], pd[0].value, atol=3e-9)
    # the period-1 orbit written over two forcing periods: the period doubling is a
    # symmetry-breaking pitchfork there, found by the sign of the augmented determinant
    embedded = rl.continuation(model, "excitation.amplitude", 0.2, 0.28, harmonics=24,
                               subharmonic=2, frequency_hz=fz, excitation=exc,
                               initial_guess=br.orbit(0))  # fmt: skip
    (bp,) = embedded.bifurcations
    record_agreement(
        "Duffing–Holmes: branch point on the embedded period-2 branch",
        abs(bp.value - pd[0].value),
        3e-9,
        "the period doubling (H = 16)",
        metric="abs. difference, N",
    )
    assert bp.kind == "branch-point" and abs(bp.critical - 1) < 5e-8  # achieved 8e-9
    assert abs(bp.value - pd[0].value) < 3e-9  # achieved 5e-10
    two = rl.nonlinear.switch_branch(br, pd[0], stop=0.28)
    assert two.subharmonic == 2 and two.values[-1] == pytest.approx(0.28)
    assert two.stable[: len(two) // 2].all()
    # time domain just below and above: a fixed point of the period map, then a 2-cycle that
    # is the period-2 HB orbit
    system = rl.assemble(model, require_stable=False)
    for g, period in ((pd[0].value - 2e-3, 1), (pd[0].value + 4e-3, 2)):
        e = HarmonicForce(at("mass"), g, np.pi / 2)
        P, _ = _steady(system, e, fz, br.x0[0], 3000, 1000)
        if period == 1:
            assert np.ptp(P, axis=0).max() < 1e-8
            continue
        assert np.ptp(P, axis=0).max() > 1e-3  # a 2-cycle
        np.testing.assert_allclose(P[-1], P[-3], atol=1e-9)
        i = int(np.argmin(np.abs(two.values - g)))
        orb = rl.harmonic_balance(model, fz, excitation=e, subharmonic=2, harmonics=32,
                                  initial_guess=two.orbit(i))  # fmt: skip
        x_half = orb.evaluate([1.0 / fz])[0]
        d = min(np.abs(orb.x0 - P[-1]).max(), np.abs(x_half - P[-1]).max())
        record_agreement(
            "Duffing–Holmes: period-2 HB orbit against the time-domain 2-cycle",
            d,
            1e-10,
            "RK4, 3000 periods",
            metric="max abs. difference, m or m/s",
        )
        assert d < 1e-10  # achieved 2e-11 (RK4 with 1000 steps per period)
