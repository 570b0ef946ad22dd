"""Ensemble statistics over independent realizations: the :class:`MonteCarloResult` of a run,
with the Student intervals of :mod:`ridelab.intervals` (re-exported here)."""

from __future__ import annotations

import numpy as np

from ridelab.errors import DivergenceError
from ridelab.intervals import mean_interval, rms_interval, student_quantile
from ridelab.results.timedomain import MonteCarloResult

__all__ = ["student_quantile", "mean_interval", "rms_interval", "ensemble_result",
           "merge_chunks"]  # fmt: skip


def merge_chunks(plan, results, report=None) -> MonteCarloResult:
    """The :class:`MonteCarloResult` of ``plan``'s chunk results (an iterable of
    :class:`~ridelab.timedomain.chunks.ChunkResult`, in chunk order): the per-realization
    statistics put in place and the Welch sums added chunk after chunk, so that a run gives
    the same bits however its chunks were computed (threads, processes, Dask workers).

    A diverged realization raises (``plan.raise_on_failure``, the first in realization order)
    or is excluded; ``report(done, label=)`` is called after each chunk when given.
    """
    n = plan.n
    stats_all = np.zeros((n, len(plan.outputs), 3))
    ok = np.ones(n, dtype=bool)
    psd_sum = psd_sq = None
    f = np.zeros(0)
    for res in results:
        f = res.f
        for k, i in enumerate(res.idx):
            if res.status[k] != 0:
                if plan.raise_on_failure:
                    err = res.errors[k]
                    raise type(err)(f"realization {i}: {err}") from None
                ok[i] = False
        stats_all[res.idx.start : res.idx.stop] = res.stats
        psd_sum = res.psd_sum if psd_sum is None else psd_sum + res.psd_sum
        psd_sq = res.psd_sq if psd_sq is None else psd_sq + res.psd_sq
        if report is not None:
            report(res.idx.stop, label=f"{res.idx.stop} of {n} realizations")
    return ensemble_result(plan, stats_all, ok, psd_sum, psd_sq, f)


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
