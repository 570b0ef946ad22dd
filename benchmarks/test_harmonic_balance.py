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


@pytest.mark.parametrize("case", list(CASES))
def test_continuation_vs_time_domain_sweep(benchmark, case):
    name, speed, H = CASES[case]
    model = rl.preset(name)
    system = rl.assemble(model, speed=speed, require_stable=False)
    values = np.linspace(F_LO, F_HI, N_SWEEP)
    # compile both paths first (cached kernels load in milliseconds afterwards)
    _mod.kernel_sweep(system, HarmonicRoad(A_ROAD), values[:2], transient=2, recorded=1)
    rl.continuation(model, "excitation.frequency_hz", 4.0, 4.2, amplitude=A_ROAD,
                    harmonics=H, speed=speed)  # fmt: skip
    t0 = time.perf_counter()
    sweep = _mod.kernel_sweep(system, HarmonicRoad(A_ROAD), values, transient=300,
                              recorded=100, steps=200)  # fmt: skip
    t_sweep = time.perf_counter() - t0
    br = benchmark.pedantic(_continuation, args=(model, speed, H), rounds=1, iterations=1)
    t_cont = benchmark.stats.stats.median
    t0 = time.perf_counter()
    _continuation(model, speed, H, hill=False)  # Floquet only (Hill's eigenproblem skipped)
    t_floquet_only = time.perf_counter() - t0
    st = br.stats
    benchmark.extra_info.update({
        "model": name,
        "harmonics": H,
        "unknowns": int(br.coefficients.shape[1] * br.coefficients.shape[2]),
        "sweep_time_s": t_sweep,
        "continuation_time_s": t_cont,
        "sweep_over_continuation": t_sweep / t_cont,
        "sweep_over_continuation_floquet_only": t_sweep / t_floquet_only,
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

    def run(mode):
        def go():
            out[mode] = rl.continuation(model, "excitation.frequency_hz", F_LO, F_HI,
                                        amplitude=A_ROAD, harmonics=16,
                                        options={"stability": mode})  # fmt: skip
        return go

    rl.continuation(model, "excitation.frequency_hz", 4.0, 4.2, amplitude=A_ROAD,
                    harmonics=16)  # compile  # fmt: skip
    t = interleaved({"changes": run("changes"), "every-point": run("every-point")},
                    rounds=2, warmup=0)  # fmt: skip
    benchmark.pedantic(run("changes"), rounds=1, iterations=1)
    lazy, full = out["changes"], out["every-point"]
    share = {m: b.stats["time_stability_s"] / b.stats["time_total_s"] for m, b in out.items()}
    benchmark.extra_info.update({
        "every_point_over_lazy_min": t["every-point"][0] / t["changes"][0],
        "every_point_over_lazy_median": t["every-point"][1] / t["changes"][1],
        "lazy_time_s": t["changes"][0],
        "every_point_time_s": t["every-point"][0],
        "stability_share_lazy": share["changes"],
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
