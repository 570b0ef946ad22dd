"""Harmonic-balance continuation against the brute-force sweep (issue 11). Ratios go to
``benchmark.extra_info``; no timed asserts.

- seed 002's quarter car (``bifurcation-quarter-car``), road amplitude 1 cm, 1–20 Hz: the
  HB continuation with H = 16, Floquet multipliers on every point and Hill's where the
  stability can change (the default ``stability="changes"``), against a
  forward + backward 141-point time-domain sweep over the same range with the compiled
  kernel (300 transient + 100 recorded periods of 200 RK4 steps per value, the final state
  carried to the next value) — target: the continuation no slower than the sweep, while it
  also gives the unstable branches and the bifurcations;
- the same on the 9-DOF half vehicle with HNES (``hnes-half-vehicle``, 16 states) at 20 m/s
  (wheelbase delay) with H = 8.

Also: the lazy stability (``stability="changes"``) against Hill on every point
(``"every-point"``) on the same branch, interleaved rounds, with each run's share of the time
in the stability analyses.

Reported: time ratio sweep / continuation (and with Floquet only, without Hill's
eigenproblem of the (2H+1)·n Hill matrix, which dominates the half vehicle), points on the
branch (chosen by the step control), bifurcations, the share of a Newton step spent in the
linear solve and in AFT (residual, tangents and Galerkin assembly), and the time in the
stability analysis.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import ridelab as rl
from ridelab.nonlinear.forcing import HarmonicRoad

_spec = importlib.util.spec_from_file_location(
    "hb_kernel_sweep", Path(__file__).parents[1] / "tests" / "nonlinear" / "kernel_sweep.py"
)
_mod = sys.modules.setdefault("hb_kernel_sweep", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(_mod)

CASES = {
    "seed002-quarter-car": ("bifurcation-quarter-car", 0.0, 16),
    "hnes-half-vehicle": ("hnes-half-vehicle", 20.0, 8),
}
A_ROAD, F_LO, F_HI, N_SWEEP = 0.01, 1.0, 20.0, 141


def _continuation(model, speed, H, hill=True):
    return rl.continuation(model, "excitation.frequency_hz", F_LO, F_HI, amplitude=A_ROAD,
                           harmonics=H, speed=speed, options={"hill": hill})  # fmt: skip


ROUNDS = {"seed002-quarter-car": 2, "hnes-half-vehicle": 1}


@pytest.mark.parametrize("case", list(CASES))
def test_continuation_vs_time_domain_sweep(benchmark, case):
    """The continuation against the two-way sweep it replaces, the contenders in turn in
    every round: the kernel sweep of ``tests/nonlinear/kernel_sweep.py`` (one thread, states
    and sections only) and, for seed 002's car, ``rl.sweep_response(direction="both",
    workers=2)`` (the library's sweep, both directions on two threads, statistics, sections
    and regimes, no Lyapunov exponents), each 141 values, 300 + 100 periods of 200 steps."""
    from _timing import interleaved

    name, speed, H = CASES[case]
    model = rl.preset(name)
    system = rl.assemble(model, speed=speed, require_stable=False)
    values = np.linspace(F_LO, F_HI, N_SWEEP)
    opts = {"transient_periods": 300, "record_periods": 100, "steps_per_period": 200}
    # compile every path first (cached kernels load in milliseconds afterwards)
    _mod.kernel_sweep(system, HarmonicRoad(A_ROAD), values[:2], transient=2, recorded=1)
    rl.continuation(model, "excitation.frequency_hz", 4.0, 4.2, amplitude=A_ROAD,
                    harmonics=H, speed=speed)  # fmt: skip
    rl.sweep_response(model, "excitation.frequency_hz", values[:2], amplitude=A_ROAD,
                      speed=speed, direction="both", workers=2,
                      options={**opts, "transient_periods": 2, "record_periods": 2})  # fmt: skip
    out: dict = {}

    def keep(key, fn):
        def go():
            out[key] = fn()
        return go

    fns = {
        "continuation": keep("br", lambda: _continuation(model, speed, H)),
        "floquet only": lambda: _continuation(model, speed, H, hill=False),
        "kernel sweep": keep("sweep", lambda: _mod.kernel_sweep(
            system, HarmonicRoad(A_ROAD), values, transient=300, recorded=100, steps=200)),
    }  # fmt: skip
    if case == "seed002-quarter-car":  # the sweep of the row
        # without Lyapunov exponents: with them, the records near the Neimark-Sacker points
        # are lengthened up to 800 periods and the sweep takes ~10x longer (75 s measured)
        fns["sweep_response"] = lambda: rl.sweep_response(
            model, "excitation.frequency_hz", values, amplitude=A_ROAD, speed=speed,
            direction="both", workers=2, options={**opts, "lyapunov": False})  # fmt: skip
    t = interleaved(fns, rounds=ROUNDS[case], warmup=0)
    benchmark.pedantic(lambda: None, rounds=1, iterations=1)
    br, sweep = out["br"], out["sweep"]
    t_cont, t_sweep = t["continuation"][0], t["kernel sweep"][0]
    t_floquet_only = t["floquet only"][0]
    t_lib = t.get("sweep_response", (np.nan,))[0]
    ratio_lib = t_lib / t_cont
    lib = (f", {ratio_lib:.2f}x than rl.sweep_response on 2 workers without LLE "
           f"({t_lib:.2f} s)"
           if np.isfinite(t_lib) else "")  # fmt: skip
    print(f"\ncontinuation vs the two-way sweep ({name}, H = {H}, {len(br)} points, "
          f"{N_SWEEP} values each way): measured {t_sweep / t_cont:.2f}x faster than the "
          f"kernel sweep on one thread ({t_sweep:.2f} s){lib} (continuation {t_cont:.2f} s, "
          f"Floquet only {t_floquet_only:.2f} s; fastest of {ROUNDS[case]} interleaved "
          f"rounds) (target >= 2x)")  # fmt: skip
    st = br.stats
    benchmark.extra_info.update({
        "model": name,
        "harmonics": H,
        "unknowns": int(br.coefficients.shape[1] * br.coefficients.shape[2]),
        "sweep_time_s": t_sweep,
        "continuation_time_s": t_cont,
        "sweep_over_continuation": t_sweep / t_cont,
        "sweep_over_continuation_floquet_only": t_sweep / t_floquet_only,
        "sweep_response_2_workers_time_s": t_lib,
        "sweep_response_2_workers_over_continuation": ratio_lib,
        "points_on_branch": len(br),
        "rejected_steps": int(st["rejected_steps"]),
        "newton_steps": int(st["newton_steps"]),
        "unstable_points": int((~br.stable).sum()),
        "bifurcations": [(b.kind, round(b.value, 6)) for b in br.bifurcations],
        "newton_step_share_linear_solve": st["solve_share_of_newton_step"],
        "newton_step_share_aft": st["aft_share_of_newton_step"],
        "time_per_newton_step_s": st["time_per_newton_step_s"],
        "time_stability_s": st["time_stability_s"],
        "time_bifurcation_location_s": st["time_location_s"],
        "max_hill_floquet_disagreement": float(np.nanmax(br.stability_disagreement)),
        "max_return_error": float(np.nanmax(br.return_error)),
        "sweep_values_not_periodic": int(np.sum(sweep.forward.spread > 1e-3)
                                         + np.sum(sweep.backward.spread > 1e-3)),  # fmt: skip
    })
    assert br.termination == "reached stop"


def test_lazy_stability_vs_every_point(benchmark):
    """Seed 002's car at 1 cm, 1–20 Hz, H = 16: Hill's eigenproblem where the stability can
    change (``stability="changes"``, the default) against every point (the former default),
    interleaved rounds on the same branch. Reported: the time ratio (min and median), each
    run's share of the branch time in the stability analyses (Floquet + Hill, target <= 25 %
    for the lazy run), the Hill evaluations and the points; asserted: the same points and
    bifurcations (no timed assert)."""
    from _timing import interleaved

    model = rl.preset("bifurcation-quarter-car")
    out: dict = {}

    shares: dict = {"changes": [], "every-point": []}

    def run(mode):
        def go():
            b = rl.continuation(model, "excitation.frequency_hz", F_LO, F_HI,
                                amplitude=A_ROAD, harmonics=16,
                                options={"stability": mode})  # fmt: skip
            out[mode] = b
            shares[mode].append(b.stats["time_stability_s"] / b.stats["time_total_s"])
        return go

    rl.continuation(model, "excitation.frequency_hz", 4.0, 4.2, amplitude=A_ROAD,
                    harmonics=16)  # compile  # fmt: skip
    t = interleaved({"changes": run("changes"), "every-point": run("every-point")},
                    rounds=2, warmup=0)  # fmt: skip
    benchmark.pedantic(lambda: None, rounds=1, iterations=1)
    lazy, full = out["changes"], out["every-point"]
    share = {m: b.stats["time_stability_s"] / b.stats["time_total_s"] for m, b in out.items()}
    st = lazy.stats
    lo, hi = min(shares["changes"]), max(shares["changes"])
    print(f"\ncontinuation of the seed-002 car (1-20 Hz, H = 16, {len(lazy)} points): "
          f"stability share measured {lo:.0%}–{hi:.0%} (every point: "
          f"{min(shares['every-point']):.0%}–{max(shares['every-point']):.0%}) (target <= 25 %); "
          f"the branch {t['every-point'][0] / t['changes'][0]:.2f}x (median "
          f"{t['every-point'][1] / t['changes'][1]:.2f}x) faster than Hill on every point "
          f"(target >= 2x); {lazy.stats['hill_points']} Hill points; of the lazy run's "
          f"{st['time_total_s']:.2f} s: stability {st['time_stability_s']:.2f} s (Hill "
          f"{st['time_hill_s']:.2f} s), AFT {st['time_aft_s']:.2f} s, linear solve "
          f"{st['time_linear_solve_s']:.2f} s")  # fmt: skip
    benchmark.extra_info.update({
        "every_point_over_lazy_min": t["every-point"][0] / t["changes"][0],
        "every_point_over_lazy_median": t["every-point"][1] / t["changes"][1],
        "lazy_time_s": t["changes"][0],
        "every_point_time_s": t["every-point"][0],
        "stability_share_lazy": share["changes"],
        "stability_share_lazy_per_round": shares["changes"],
        "stability_share_every_point": share["every-point"],
        "hill_share_every_point": full.stats["time_hill_s"] / full.stats["time_total_s"],
        "points": len(lazy),
        "hill_points_lazy": lazy.stats["hill_points"],
        "coarse_floquet_points_lazy": lazy.stats["coarse_floquet_points"],
        "bifurcations": [(b.kind, round(b.value, 6)) for b in lazy.bifurcations],
    })
    assert len(lazy) == len(full)
    assert [(b.kind, b.value) for b in lazy.bifurcations] == [
        (b.kind, b.value) for b in full.bifurcations]  # fmt: skip


# --- Newton from a neighbouring point, and the cost of a Newton step against H --------------
HS = (4, 8, 16, 32, 64)
F_AT, F_NEIGHBOUR = 4.0, 3.9


def _hb_problem(system, H):
    from ridelab.nonlinear.aft import Forcing, default_n_time, fourier_basis
    from ridelab.nonlinear.harmonic_balance import HBProblem

    basis = fourier_basis(H, default_n_time(H))
    return HBProblem(lambda p: Forcing(system, HarmonicRoad(A_ROAD), p), basis, F_AT)


def test_newton_iterations_from_a_neighbouring_point(benchmark):
    """Seed 002's car, 1 cm, H = 4 … 64: Newton (:func:`~ridelab.nonlinear.problem.newton`,
    the solver of ``rl.harmonic_balance``) at the point of the 1–20 Hz continuation (H = 16)
    nearest 4 Hz, from the orbit of the branch's previous point (a zero-order predictor;
    the continuation's tangent predictor starts closer) and from the orbit 0.1 Hz below; its
    iterations and scaled residuals (target ≤ 6 iterations, quadratic convergence:
    ``r_{k+1} / r_k²`` bounded), against the cold start from the linear response; and the
    continuation's corrector iterations per point."""
    from ridelab.nonlinear.aft import resample
    from ridelab.nonlinear.problem import newton

    model = rl.preset("bifurcation-quarter-car")
    system = rl.assemble(model, require_stable=False)
    br = benchmark.pedantic(lambda: rl.continuation(
        model, "excitation.frequency_hz", F_LO, F_HI, amplitude=A_ROAD, harmonics=16),
        rounds=1, iterations=1)  # fmt: skip
    i = int(np.argmin(np.abs(br.values - F_AT)))
    p_at, p_nb = float(br.values[i]), float(br.values[i - 1])
    rows = {}
    for H in HS:
        pb = _hb_problem(system, H)
        u_nb = resample(br.coefficients[i - 1], H).ravel()
        hist: list[float] = []
        out = newton(pb, u_nb, p_at, tol=1e-10, max_iter=40, history=hist)
        far = newton(pb, pb.guess(p_at - 0.1), p_at - 0.1, tol=1e-10, max_iter=40)
        far_hist: list[float] = []
        far = newton(pb, far[0], p_at, tol=1e-10, max_iter=40, history=far_hist)
        cold = newton(pb, pb.guess(p_at), p_at, tol=1e-10, max_iter=40)
        q = [b / a**2 for a, b in zip(hist[:-1], hist[1:], strict=True) if a < 1e-2]
        rows[H] = {"iterations": out[2], "converged": out[3], "history": hist,
                   "quadratic_ratios": q,
                   "iterations_from_0.1_Hz": far[2], "history_from_0.1_Hz": far_hist,
                   "cold_iterations": cold[2], "cold_converged": cold[3]}  # fmt: skip
    its = np.asarray(br.iterations)[1:]
    benchmark.extra_info.update({"hb_newton": rows, "at_hz": p_at, "neighbour_hz": p_nb,
                                 "continuation_iterations_mean": float(its.mean()),
                                 "continuation_iterations_max": int(its.max())})  # fmt: skip
    iters = [rows[H]["iterations"] for H in HS]
    print(f"\nNewton iterations per HB solve from a neighbouring point (seed-002 car at "
          f"{p_at:.4f} Hz from the branch's point at {p_nb:.4f} Hz, H = "
          f"{', '.join(map(str, HS))}): measured {min(iters)}–{max(iters)} (from 0.1 Hz "
          f"below: {[rows[H]['iterations_from_0.1_Hz'] for H in HS]}; cold start from the "
          f"linear response: {[rows[H]['cold_iterations'] for H in HS]}; the continuation's "
          f"corrector: {its.mean():.1f} on average, {its.max()} at most per point) "
          f"(target <= 6)")  # fmt: skip
    for H in HS:
        h = rows[H]["history"]
        print(f"  H = {H}: scaled residuals {' -> '.join(f'{v:.1e}' for v in h)}; "
              f"r_(k+1)/r_k^2 = {', '.join(f'{v:.3g}' for v in rows[H]['quadratic_ratios'])}")
    print(f"  from 0.1 Hz below, H = 16: "
          f"{' -> '.join(f'{v:.1e}' for v in rows[16]['history_from_0.1_Hz'])}")
    assert all(rows[H]["converged"] for H in HS)


def _parts(system, H, C):
    """The pieces of one HB Newton step at coefficients ``C`` (H harmonics), as callables."""
    import scipy.linalg as sla

    from ridelab.nonlinear.aft import AFTSystem, Forcing, default_n_time, fourier_basis

    N = default_n_time(H)
    b = fourier_basis(H, N)
    a = AFTSystem(Forcing(system, HarmonicRoad(A_ROAD), F_AT), b)
    k = a.kernel
    X = b.G @ C
    _, XD, _ = k.evaluate(X, a.R, a.RD, a.LOAD)
    J = k.jacobian(X, a.R, a.RD, a.LOAD, eps=1e-7)
    Ju = b.rate_jacobian(J, a.omega)
    r = np.ones(Ju.shape[0])
    W = b._product_rule[0]
    n = system.n_x

    def fft_synthesis():
        Z = np.zeros((N // 2 + 1, n), complex)
        Z[0] = C[0] * N
        Z[1 : H + 1] = (C[1::2] - 1j * C[2::2]) * (N / 2)
        return np.fft.irfft(Z, n=N, axis=0)

    def fft_projection():
        Z = np.fft.rfft(XD, axis=0)[: H + 1]
        out = np.empty((b.m, n))
        out[0] = Z[0].real / N
        out[1::2], out[2::2] = Z[1:].real * (2 / N), -Z[1:].imag * (2 / N)
        return out

    def fft_sums():
        Z = np.fft.rfft(J.reshape(N, n * n), axis=0)[: 2 * H + 1]
        return np.concatenate([Z.real, -Z.imag]) / N

    return {
        "synthesis G@C": lambda: b.G @ C,
        "kernel evaluate": lambda: k.evaluate(X, a.R, a.RD, a.LOAD),
        "projection P@f": lambda: b.P @ XD,
        "kernel tangents": lambda: k.jacobian(X, a.R, a.RD, a.LOAD, eps=1e-7),
        "Galerkin Jacobian": lambda: b.rate_jacobian(J, a.omega),
        "dense LU solve": lambda: sla.lu_solve(sla.lu_factor(Ju, check_finite=False), r,
                                               check_finite=False),  # fmt: skip
        "fft synthesis": fft_synthesis,
        "fft projection": fft_projection,
        "dense tangent sums": lambda: W @ J.reshape(N, n * n),
        "fft tangent sums": fft_sums,
    }


ROUNDS_H = 5
AFT_PARTS = ("synthesis G@C", "kernel evaluate", "projection P@f", "kernel tangents",
             "Galerkin Jacobian")  # fmt: skip


def test_hb_time_per_newton_step_vs_harmonics(benchmark):
    """Seed 002's car at 4 Hz, 1 cm: the pieces of one Newton step at H = 4 … 64 (N = the
    default AFT samples, 32 … 512), every piece at every H timed in turn in each round. The
    AFT part (synthesis ``G @ C``, the kernel's batched right-hand side, the projection
    ``P @ f``, the kernel's tangents, the Galerkin Jacobian of the product rules) against the
    dense LU solve of the (m·n)² system (m = 2H + 1). Reported: the fitted exponents of each
    part's time against H (4 → 64 and 16 → 64) and whether the AFT part stays within
    ``H log H`` (its exponent at most the fitted exponent of ``H log H`` over the same H).
    The dense solve of an (m·n)² system is O(H³) however the AFT is done; the Galerkin
    Jacobian has (m·n)² entries, so its assembly is O(H²) at best; only the residual's AFT
    (synthesis, evaluation, projection) can be O(H log H), by FFT. Also the FFT forms of the
    synthesis, the projection and the tangents' Fourier sums (``numpy.fft``) against the
    dense products the code uses."""
    from _timing import interleaved_rounds
    from ridelab.nonlinear.aft import resample

    model = rl.preset("bifurcation-quarter-car")
    system = rl.assemble(model, require_stable=False)
    orb = rl.harmonic_balance(model, F_AT, A_ROAD, harmonics=16)

    fns, reps = {}, {}
    for H in HS:
        for name, fn in _parts(system, H, resample(orb.coefficients, H)).items():
            t0 = time.perf_counter()
            fn()
            reps[H, name] = max(1, min(200, int(2e-3 / max(time.perf_counter() - t0, 1e-7))))
            fns[H, name] = (lambda f, r: lambda: [f() for _ in range(r)])(fn, reps[H, name])
    raw = interleaved_rounds({f"{H}|{name}": fn for (H, name), fn in fns.items()},
                             rounds=ROUNDS_H, warmup=1)  # fmt: skip
    benchmark.pedantic(lambda: None, rounds=1, iterations=1)
    # seconds per call: (round, H) arrays of each part
    sec = {name: np.array([[raw[f"{H}|{name}"][r] / reps[H, name] for H in HS]
                           for r in range(ROUNDS_H)])
           for name in dict.fromkeys(k for _, k in fns)}  # fmt: skip
    Hs = np.array(HS, float)

    def expo(times, lo=0):
        """Least-squares slope of log t against log H (H from HS[lo])."""
        return float(np.polyfit(np.log(Hs[lo:]), np.log(np.asarray(times)[lo:]), 1)[0])

    def rng(per_round, lo=0):
        e = [expo(row, lo) for row in per_round]
        return min(e), max(e)

    aft = sum(sec[p] for p in AFT_PARTS)
    res_aft = sum(sec[p] for p in AFT_PARTS[:3])
    jac = sec["kernel tangents"] + sec["Galerkin Jacobian"]
    solve = sec["dense LU solve"]
    step = aft + solve
    ref = (expo(Hs * np.log(Hs)), expo(Hs * np.log(Hs), 2))  # H log H over the same H

    def fast(per_round, lo=0):
        """The exponent of the fastest time of each H over the rounds."""
        return expo(per_round.min(axis=0), lo)

    def verdict(per_round):
        ok = fast(per_round) <= ref[0] and fast(per_round, 2) <= ref[1]
        return "holds" if ok else "does not hold"

    def span(per_round):
        (a, b), (c, d) = rng(per_round), rng(per_round, 2)
        return (f"{fast(per_round):.2f} (16 -> 64: {fast(per_round, 2):.2f}; per round "
                f"{a:.2f}–{b:.2f} / {c:.2f}–{d:.2f})")  # fmt: skip

    best = {name: v.min(axis=0) for name, v in sec.items()}
    info = {"seconds_fastest": {f"{H}|{k}": float(v[j]) for k, v in best.items()
                                for j, H in enumerate(HS)},
            "exponent_step_fastest": [fast(step), fast(step, 2)],
            "exponent_aft_fastest": [fast(aft), fast(aft, 2)],
            "exponent_residual_aft_fastest": [fast(res_aft), fast(res_aft, 2)],
            "exponent_solve_fastest": [fast(solve), fast(solve, 2)],
            "exponent_step": [rng(step), rng(step, 2)],
            "exponent_aft": [rng(aft), rng(aft, 2)],
            "exponent_residual_aft": [rng(res_aft), rng(res_aft, 2)],
            "exponent_jacobian": [rng(jac), rng(jac, 2)],
            "exponent_solve": [rng(solve), rng(solve, 2)],
            "exponent_hlogh": list(ref)}  # fmt: skip
    benchmark.extra_info.update(info)
    st, sv = step.min(axis=0), solve.min(axis=0)
    print(f"\nHB time per Newton step vs H (seed-002 car, H = 4 -> 64, {1e3 * st[0]:.2f} -> "
          f"{1e3 * st[-1]:.1f} ms): measured exponent {span(step)}, {ROUNDS_H} rounds "
          f"(target <= H log H, whose exponent over these H is {ref[0]:.2f} / {ref[1]:.2f}: "
          f"{verdict(step)} for the whole step — the dense solve of the (m n)^2 system is "
          f"O(H^3) whatever the AFT does, {sv[0] / st[0]:.0%} of a step at H = 4, "
          f"{sv[-1] / st[-1]:.0%} at H = 64)")
    print(f"  AFT part (synthesis, evaluate, projection, tangents, Galerkin): exponent "
          f"{span(aft)}, <= H log H {verdict(aft)}; its residual (synthesis G@C, kernel "
          f"evaluate, projection P@f): {span(res_aft)}, <= H log H {verdict(res_aft)}; its "
          f"Jacobian (tangents + Galerkin, (m n)^2 entries: O(H^2) at best): {span(jac)}; "
          f"dense LU solve: {span(solve)}")
    for name in (*AFT_PARTS, "dense LU solve"):
        v = best[name]
        print(f"  {name}: {' '.join(f'{1e6 * x:.0f}' for x in v)} us at H = "
              f"{', '.join(map(str, HS))} (exponent {span(sec[name])})")  # fmt: skip
    for dense, fft in (("synthesis G@C", "fft synthesis"), ("projection P@f", "fft projection"),
                       ("dense tangent sums", "fft tangent sums")):  # fmt: skip
        r = best[fft] / best[dense]
        print(f"  {fft} (numpy.fft) / {dense}: {' '.join(f'{x:.2f}' for x in r)} (H = "
              f"{', '.join(map(str, HS))}; > 1: the dense product the code uses is faster)")
    assert np.isfinite(step).all()
