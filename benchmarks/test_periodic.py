"""Periodic-forcing benchmarks (issue 10). Ratios go to ``benchmark.extra_info``; no timed
asserts.

The task: seed 002's quarter car, a forward + backward sweep of 141 frequencies 2–16 Hz at
A = 0.2 m, each value 300 transient + 100 recorded periods × 200 RK4 steps from the previous
final state, with the stroboscopic section, the recorded states, the largest Lyapunov
exponent (tangent vector over the recorded periods) and the equivalent rms, mean, min and max
of every state and of the body acceleration.

- ``rl.sweep_response`` against the same sweep with a kernel hand-specialized to the seed-002
  equations (written below: scalar RK4, analytic Jacobian-vector products, the same
  post-processing in numpy) — target ≤ 1.3×;
- against ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-8, a hand-written Python right-hand
  side, states only — no tangent, so the ratio is conservative), timed on a few frequencies and
  extrapolated to the 282 values — target ≥ 150×;
- the two directions on two threads against one after the other — target ≥ 1.7×.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp

import ridelab as rl

F = np.linspace(2.0, 16.0, 141)
A = 0.2
TRANSIENT, RECORD, STEPS = 300, 100, 200
#: seed 002, Table 1, cH = 100 N·s/m (the preset): m2, m1, ks1, ks3, cs1, cs3, kH1, kH3, cH, g
P = np.array([250.0, 40.0, 2e5, 3e5, 250.0, 25.0, 8e5, 1.6e5, 100.0, 9.81])
QC = rl.preset("bifurcation-quarter-car")


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


@njit(inline="always")
def _f(x0, x1, v0, v1, r, rd, p):
    """Accelerations of the seed-002 equations (8)."""
    m2, m1, ks1, ks3, cs1, cs3, kh1, kh3, ch, g = p
    d = x0 - x1
    v = v0 - v1
    fs = ks1 * d - ks3 * d * d * d - cs1 * v + cs3 * v * v * v
    dt = x1 - r
    ft = kh1 * dt + kh3 * dt * dt * dt + ch * (v1 - rd)
    return (-fs - m2 * g) / m2, (fs - ft - m1 * g) / m1


@njit(inline="always")
def _jv(x0, x1, v0, v1, r, u0, u1, u2, u3, p):
    """J·u of the seed-002 equations (analytic): the accelerations' part."""
    m2, m1, ks1, ks3, cs1, cs3, kh1, kh3, ch, g = p
    d = x0 - x1
    v = v0 - v1
    dt = x1 - r
    dfs = (ks1 - 3.0 * ks3 * d * d) * (u0 - u1) + (-cs1 + 3.0 * cs3 * v * v) * (u2 - u3)
    dft = (kh1 + 3.0 * kh3 * dt * dt) * u1 + ch * u3
    return -dfs / m2, (dfs - dft) / m1


@njit(nogil=True, cache=True)
def hand_periodic(x0, f, amp, n_periods, steps, record_from, p, P_out, X_out, ACC_out, G_out,
                  x_end):  # fmt: skip
    """RK4 over n_periods of the seed-002 quarter car under A sin(2πft), hand-specialized
    (scalar state, the forcing sampled once per period at the RK4 nodes): sections, states and
    body acceleration every step of the recorded periods, per-period log growth of a tangent
    vector (Benettin, analytic J·u, renormalized every step)."""
    T = 1.0 / f
    h = T / steps
    h2 = 0.5 * h
    h6 = h / 6.0
    w = 2.0 * np.pi * f
    nn = 2 * steps + 1
    R = np.empty(nn)
    RD = np.empty(nn)
    for j in range(nn):
        t = j * (T / (2 * steps))
        R[j] = amp * np.sin(w * t)
        RD[j] = amp * w * np.cos(w * t)
    a, b, c, d = x0[0], x0[1], x0[2], x0[3]  # body.z, wheel.z, body.z_dot, wheel.z_dot
    u0 = u1 = u2 = u3 = 0.5
    row = 0
    for per in range(n_periods):
        rec = per >= record_from
        if rec:
            k = per - record_from
            P_out[k, 0], P_out[k, 1], P_out[k, 2], P_out[k, 3] = a, b, c, d
        g = 0.0
        for j in range(steps):
            r0, r1, r2 = R[2 * j], R[2 * j + 1], R[2 * j + 2]
            q0, q1, q2 = RD[2 * j], RD[2 * j + 1], RD[2 * j + 2]
            ka1, kb1 = _f(a, b, c, d, r0, q0, p)
            if rec:
                X_out[row, 0], X_out[row, 1], X_out[row, 2], X_out[row, 3] = a, b, c, d
                ACC_out[row] = ka1
                row += 1
            a2, b2, c2, d2 = a + h2 * c, b + h2 * d, c + h2 * ka1, d + h2 * kb1
            ka2, kb2 = _f(a2, b2, c2, d2, r1, q1, p)
            a3, b3, c3, d3 = a + h2 * c2, b + h2 * d2, c + h2 * ka2, d + h2 * kb2
            ka3, kb3 = _f(a3, b3, c3, d3, r1, q1, p)
            a4, b4, c4, d4 = a + h * c3, b + h * d3, c + h * ka3, d + h * kb3
            ka4, kb4 = _f(a4, b4, c4, d4, r2, q2, p)
            if rec:
                ja1, jb1 = _jv(a, b, c, d, r0, u0, u1, u2, u3, p)
                w0, w1, w2, w3 = u0 + h2 * u2, u1 + h2 * u3, u2 + h2 * ja1, u3 + h2 * jb1
                ja2, jb2 = _jv(a2, b2, c2, d2, r1, w0, w1, w2, w3, p)
                y0, y1, y2, y3 = u0 + h2 * w2, u1 + h2 * w3, u2 + h2 * ja2, u3 + h2 * jb2
                ja3, jb3 = _jv(a3, b3, c3, d3, r1, y0, y1, y2, y3, p)
                z0, z1, z2, z3 = u0 + h * y2, u1 + h * y3, u2 + h * ja3, u3 + h * jb3
                ja4, jb4 = _jv(a4, b4, c4, d4, r2, z0, z1, z2, z3, p)
                u0 += h6 * (u2 + 2.0 * w2 + 2.0 * y2 + z2)
                u1 += h6 * (u3 + 2.0 * w3 + 2.0 * y3 + z3)
                u2 += h6 * (ja1 + 2.0 * ja2 + 2.0 * ja3 + ja4)
                u3 += h6 * (jb1 + 2.0 * jb2 + 2.0 * jb3 + jb4)
                nrm = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2 + u3 * u3)
                g += np.log(nrm)
                u0, u1, u2, u3 = u0 / nrm, u1 / nrm, u2 / nrm, u3 / nrm
            a += h6 * (c + 2.0 * c2 + 2.0 * c3 + c4)
            b += h6 * (d + 2.0 * d2 + 2.0 * d3 + d4)
            c += h6 * (ka1 + 2.0 * ka2 + 2.0 * ka3 + ka4)
            d += h6 * (kb1 + 2.0 * kb2 + 2.0 * kb3 + kb4)
            if not (abs(a) < 1e3 and abs(b) < 1e3 and abs(c) < 1e3 and abs(d) < 1e3):
                return 1
        if rec:
            G_out[per - record_from] = g
    x_end[0], x_end[1], x_end[2], x_end[3] = a, b, c, d
    return 0


def hand_sweep(values, x_static):
    """The same sweep with the hand kernel and numpy post-processing, both directions."""
    out = {}
    n = TRANSIENT + RECORD
    for direction, order in (("forward", values), ("backward", values[::-1])):
        x = x_static.copy()
        rows = []
        for f in order:
            P_ = np.empty((RECORD, 4))
            X = np.empty((RECORD * STEPS, 4))
            acc = np.empty(RECORD * STEPS)
            G = np.empty(RECORD)
            x_end = np.empty(4)
            st = hand_periodic(x, f, A, n, STEPS, TRANSIENT, P, P_, X, acc, G, x_end)
            if st:
                x = x_static.copy()
                rows.append(None)
                continue
            Z = np.column_stack([acc, X])
            scale = np.ptp(X, axis=0)
            period = next((kk for kk in range(1, 17)
                           if np.abs((P_[50 + kk:] - P_[50:-kk]) / scale).max() <= 1e-4), 0)
            rows.append({"lle": G[10:].mean() * f, "period": period,
                         "eq": np.sqrt(2) * Z.std(axis=0), "mean": Z.mean(axis=0),
                         "min": Z.min(axis=0), "max": Z.max(axis=0), "sections": P_})  # fmt: skip
            x = x_end
        out[direction] = rows
    return out


def _rhs_py(x, r, rd, out):
    m2, m1, ks1, ks3, cs1, cs3, kh1, kh3, ch, g = P
    d, v = x[0] - x[1], x[2] - x[3]
    fs = ks1 * d - ks3 * d**3 - cs1 * v + cs3 * v**3
    dt = x[1] - r
    ft = kh1 * dt + kh3 * dt**3 + ch * (x[3] - rd)
    out[0], out[1] = x[2], x[3]
    out[2] = (-fs - m2 * g) / m2
    out[3] = (fs - ft - m1 * g) / m1
    return out


def ivp_point(x0, f):
    """One value with solve_ivp (RK45, rtol 1e-8): 400 periods, the last 100 sampled."""
    w = 2 * np.pi * f
    T = 1.0 / f

    def rhs(t, x):
        return _rhs_py(x, A * np.sin(w * t), A * w * np.cos(w * t), np.empty(4))

    t_eval = T * (TRANSIENT + np.arange(RECORD * STEPS) / STEPS)
    sol = solve_ivp(rhs, (0.0, T * (TRANSIENT + RECORD)), x0, method="RK45", rtol=1e-8,
                    atol=1e-10, t_eval=t_eval)  # fmt: skip
    return sol.y.T


@pytest.fixture(scope="module")
def x_static():
    return rl.assemble(QC).x_static.copy()


def test_sweep_vs_hand_kernel_vs_solve_ivp(benchmark, x_static):
    # records never lengthened (lle_max_record_periods = record_periods): the hand sweep's
    # work, and the same statistics (a lengthened record's rms is over more periods)
    opts = {"transient_periods": TRANSIENT, "record_periods": RECORD, "steps_per_period": STEPS,
            "lle_max_record_periods": RECORD}  # fmt: skip
    kw = dict(amplitude=A, direction="both", options=opts, outputs=["body_acc"])
    rl.sweep_response(QC, "excitation.frequency_hz", F[:2], **{**kw, "workers": 1})  # compile
    hand_sweep(F[:2], x_static)  # compile

    def ours():
        return rl.sweep_response(QC, "excitation.frequency_hz", F, workers=1, **kw)

    def two():
        return rl.sweep_response(QC, "excitation.frequency_hz", F, workers=2, **kw)

    sw = benchmark.pedantic(ours, rounds=1, iterations=1)
    # the machine is shared: interleave the contenders and keep each one's best of three
    t_ours, t_hand, t_two = [benchmark.stats.stats.median], [], []
    hand = None
    for _ in range(3):
        dt, hand = _timed(lambda: hand_sweep(F, x_static))
        t_hand.append(dt)
        t_two.append(_timed(two)[0])
        t_ours.append(_timed(ours)[0])
    t_ours, t_hand, t_two = min(t_ours), min(t_hand), min(t_two)
    t_all, _ = _timed(lambda: rl.sweep_response(QC, "excitation.frequency_hz", F, workers=1,
                                                **{**kw, "outputs": None}))  # fmt: skip
    # the same numbers: LLE and equivalent rms of x2 agree with the hand-written sweep
    lle_h = np.array([r["lle"] for r in hand["forward"]])
    eq_h = np.array([r["eq"][1] for r in hand["forward"]])
    rel_eq = float(np.max(np.abs(sw.forward.equivalent_rms["body.z"] / eq_h - 1)))
    d_lle = float(np.max(np.abs(sw.forward.lle - lle_h)))
    # solve_ivp on three values, extrapolated to the 282 of the sweep
    picks = [2.0, 9.0, 16.0]
    t_ivp = []
    for f in picks:
        dt, Y = _timed(lambda f=f: ivp_point(x_static, f))
        t_ivp.append(dt)
    t_ivp_sweep = float(np.mean(t_ivp)) * 2 * F.size
    benchmark.extra_info.update({
        "timing": "best of 3 interleaved runs each (shared machine)",
        "t_sweep_s": t_ours,
        "t_hand_kernel_s": t_hand,
        "ratio_sweep_over_hand (target <= 1.3)": t_ours / t_hand,
        "t_sweep_all_7_outputs_s": t_all,
        "ratio_all_outputs_over_hand": t_all / t_hand,
        "t_solve_ivp_per_value_s": [float(x) for x in t_ivp],
        "t_solve_ivp_sweep_extrapolated_s": t_ivp_sweep,
        "ratio_solve_ivp_over_sweep (target >= 150)": t_ivp_sweep / t_ours,
        "solve_ivp_note": "RK45 rtol 1e-8, states only (no tangent), 3 of 282 values timed",
        "t_two_threads_s": t_two,
        "ratio_one_over_two_workers (target >= 1.7)": t_ours / t_two,
        "max_rel_diff_eq_rms_vs_hand": rel_eq,
        "max_abs_diff_lle_vs_hand_1_s": d_lle,
    })
    print(f"\nsweep_response (282 values, seed-002 car): measured {t_ours / t_hand:.2f}x the "
          f"hand-specialized kernel sweep (target <= 1.3x); solve_ivp extrapolated "
          f"{t_ivp_sweep / t_ours:.0f}x slower (target >= 150x); one worker over two "
          f"{t_ours / t_two:.2f}x (target >= 1.7x; best of 3 interleaved runs each)")
    assert rel_eq < 1e-6  # the hand sweep computes the same thing
