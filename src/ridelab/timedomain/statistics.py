"""Ensemble statistics over independent realizations: the :class:`MonteCarloResult` of a run,
with the Student intervals of :mod:`ridelab.intervals` (re-exported here)."""

from __future__ import annotations

import numpy as np

from ridelab.errors import DivergenceError
from ridelab.intervals import mean_interval, rms_interval, student_quantile
from ridelab.results.timedomain import MonteCarloResult

__all__ = ["student_quantile", "mean_interval", "rms_interval", "ensemble_result"]


def ensemble_result(plan, stats_all, ok, psd_sum, psd_sq, f) -> MonteCarloResult:
    """The :class:`MonteCarloResult` of the per-realization statistics ``stats_all`` (n,
    n_out, 3: time mean, mean square, Wk-weighted mean square), the good realizations ``ok``
    and the sums of their Welch PSDs and of their squares."""
    n, good = plan.n, int(ok.sum())
    if good < 2:
        raise DivergenceError(
            f"monte_carlo: only {good} of {n} realizations finished (the others diverged); "
            "the model is unstable on this road"
        )
    outputs, psd_names, c = plan.outputs, plan.psd_names, plan.confidence
    tm, ms_ok, wms = stats_all[ok, :, 0], stats_all[ok, :, 1], stats_all[ok, :, 2]
    mean, half = mean_interval(ms_ok, c)
    ymean = tm.mean(axis=0)
    pm = psd_sum / good
    pvar = np.maximum(psd_sq / good - pm * pm, 0.0) * good / (good - 1)
    phalf = student_quantile(c, good) * np.sqrt(pvar / good)
    road = plan.road
    return MonteCarloResult(
        n=good,
        outputs=tuple(outputs),
        mean={o: float(ymean[j]) for j, o in enumerate(outputs)},
        std={o: float(np.sqrt(max(mean[j] - ymean[j] ** 2, 0.0))) for j, o in enumerate(outputs)},
        rms={o: float(np.sqrt(mean[j])) for j, o in enumerate(outputs)},
        rms_ci={
            o: (float(np.sqrt(max(mean[j] - half[j], 0.0))), float(np.sqrt(mean[j] + half[j])))
            for j, o in enumerate(outputs)
        },
        rms_samples={o: np.sqrt(ms_ok[:, j]) for j, o in enumerate(outputs)},
        mean_samples={o: tm[:, j].copy() for j, o in enumerate(outputs)},
        weighted_rms={outputs[j]: float(np.sqrt(np.mean(wms[:, j]))) for j in plan.acc},
        f=f,
        psd={o: pm[j] for j, o in enumerate(psd_names)},
        psd_ci={
            o: np.column_stack([np.maximum(pm[j] - phalf[j], 0.0), pm[j] + phalf[j]])
            for j, o in enumerate(psd_names)
        },
        units=plan.units,
        confidence=float(c),
        discard=plan.keep_from * plan.dt,
        duration=plan.duration,
        dt=plan.dt,
        speed=plan.speed,
        seed=plan.seed,
        failed=n - good,
        model_name=plan.system.model.name,
        band_hz=None if road is None else (road.n_min * plan.speed, road.n_max * plan.speed),
    )
