"""Quasi-periodic benchmark (issue 18): the torus solve against the time simulation that resolves
the second frequency as well. Ratios go to ``benchmark.extra_info`` and are printed; no timed
asserts.

The task: seed 002's quarter car at f₁ = 3.5 Hz, A = 0.01 m (below its Neimark–Sacker point:
a torus whose second frequency f₂ ≈ 3.9734 Hz is the van der Pol damper's limit cycle).

- The torus: ``rl.nonlinear.quasi_periodic(..., harmonics=(4, 4))``, f₂ an unknown of
  two-frequency harmonic balance. Its accuracy ε is its distance from the (6, 6) torus (the
  (5, 5) one lies within 1e-8 Hz of that).
- The time simulation: ``rl.periodic_response`` (the compiled RK4 kernel, 300 transient
  periods from rest, no Lyapunov exponent), f₂ named from the record as the library names it
  (:attr:`PeriodicResult.second_frequency_hz`: the largest off-harmonic Hann-windowed peak,
  refined by a parabola through the log magnitudes). That estimate's error is a fraction c of
  the bin ``f₁/L`` (L recorded periods: the parabola's bias on a Hann peak); c is measured
  on records of 800, 1600 and 3200 periods against the (6, 6) torus, and the record that
  resolves f₂ to ε is ``L = c·f₁/ε`` periods (the median c). A record that long (~10⁵
  periods, about a minute of RK4) is not run: its time is extrapolated from the timed
  3200-period run at the measured cost per period (the cost is linear in L: the kernel steps
  RK4 and the spectrum is one FFT).

Target: the torus ≥ 10× faster than that record.
"""

from __future__ import annotations

import time

import numpy as np

import ridelab as rl

F1, A = 3.5, 0.01
LENGTHS = (800, 1600, 3200)


def _record(qc, periods: int):
    return rl.periodic_response(qc, F1, A, options={"record_periods": periods,
                                                    "lyapunov": False})  # fmt: skip


def test_torus_vs_time_simulation_for_the_second_frequency(benchmark):
    from _timing import interleaved

    qc = rl.preset("bifurcation-quarter-car")
    ref = rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(6, 6)).second_frequency_hz
    qp = rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(4, 4))
    eps = abs(qp.second_frequency_hz - ref)
    # the refined peak's error as a fraction of the bin, on records of increasing length
    c, cost = [], {}
    for L in LENGTHS:
        t0 = time.perf_counter()
        res = _record(qc, L)
        cost[L] = time.perf_counter() - t0
        assert res.regime == "quasi-periodic"
        c.append(abs(res.second_frequency_hz - ref) / (F1 / L))
    c_med = float(np.median(c))
    L_req = c_med * F1 / eps
    t = interleaved({"torus": lambda: rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(4, 4)),
                     "record": lambda: _record(qc, LENGTHS[-1])}, rounds=2, warmup=0)
    per_period = max((cost[LENGTHS[-1]] - cost[LENGTHS[0]]) / (LENGTHS[-1] - LENGTHS[0]), 0.0)
    per_period = max(per_period, t["record"][0] / (LENGTHS[-1] + 300))  # a lower bound too
    t_req = t["record"][0] + per_period * max(L_req - LENGTHS[-1], 0.0)
    ratio = t_req / t["torus"][0]
    benchmark.pedantic(lambda: rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(4, 4)),
                       rounds=1, iterations=1)  # fmt: skip
    info = {
        "f2_reference_hz": ref,
        "torus_f2_error_hz": eps,
        "bin_fraction_c": c,
        "bin_fraction_c_median": c_med,
        "record_periods_needed": L_req,
        "record_seconds_needed": L_req / F1,
        "torus_time_s": t["torus"][0],
        "record_3200_time_s": t["record"][0],
        "record_time_per_period_s": per_period,
        "record_needed_time_s": t_req,
        "record_over_torus": ratio,
    }
    benchmark.extra_info.update(info)
    print(f"\nquasi-periodic f2: torus (4, 4) {t['torus'][0]:.2f} s, f2 error {eps:.2g} Hz; "
          f"the record resolving it: {L_req:.0f} periods (c = {c_med:.3g} of the bin), "
          f"{t_req:.1f} s extrapolated ({per_period * 1e3:.3f} ms a period): "
          f"{ratio:.1f}x (target >= 10x)")  # fmt: skip
    assert qp.converged and np.isfinite(ratio)
