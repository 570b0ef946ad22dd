"""Ensemble statistics over independent realizations: the one Student-t interval of ridelab
(``monte_carlo`` and the seed studies use it) and the :class:`MonteCarloResult` of a run."""

from __future__ import annotations

import math

import numpy as np

from ridelab.errors import DivergenceError
from ridelab.results.timedomain import MonteCarloResult

__all__ = ["student_quantile", "mean_interval", "rms_interval", "ensemble_result"]


def student_quantile(confidence: float, n: int) -> float:
    """The two-sided Student quantile ``t_q`` at ``(1 + confidence)/2`` with ``n − 1`` degrees
    of freedom (infinite for ``n < 2``)."""
    if n < 2:
        return math.inf
    from scipy.stats import t as student

    return float(student.ppf(0.5 * (1 + confidence), n - 1))


def mean_interval(samples, confidence: float = 0.99, axis: int = 0):
    """The mean of independent ``samples`` along ``axis`` and the half-width of its Student
    interval ``t_q·s/√n`` (``s`` the sample standard deviation; infinite for one sample).

    Returns
    -------
    mean, half : float or ndarray
        Same unit as the samples.
    """
    x = np.asarray(samples, dtype=float)
    n = x.shape[axis]
    mean = x.mean(axis=axis)
    if n < 2:
        return mean, np.full_like(mean, math.inf) if np.ndim(mean) else math.inf
    return mean, student_quantile(confidence, n) * x.std(axis=axis, ddof=1) / math.sqrt(n)


def rms_interval(ms_samples, confidence: float = 0.99) -> tuple[float, tuple[float, float]]:
    """Ensemble RMS ``sqrt(mean MS_i)`` of per-realization mean squares ``MS_i`` and its
    interval ``sqrt(mean MS ± t_q·s/√n)`` (``s`` the sample std of ``MS_i``; the lower bound
    clipped at 0; ``(0, inf)`` for one realization).

    Examples
    --------
    >>> rms, (lo, hi) = rms_interval([1.0, 1.2, 0.9, 1.1])
    >>> lo < rms < hi
    True
    """
    ms, half = mean_interval(np.asarray(ms_samples, dtype=float), confidence)
    if not math.isfinite(half):
        return float(np.sqrt(ms)), (0.0, math.inf)
    return float(np.sqrt(ms)), (float(np.sqrt(max(ms - half, 0.0))), float(np.sqrt(ms + half)))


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
