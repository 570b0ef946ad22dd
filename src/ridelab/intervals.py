"""Confidence intervals over independent samples — the one Student-t interval of ridelab.

A neutral module below the analyses (it imports nothing of ridelab's): ``monte_carlo``'s
ensemble statistics, the seed studies and any analysis that averages independent estimates
(realizations, blocks of a long run) use it, so the quantile and the interval are written once.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["student_quantile", "mean_interval", "rms_interval"]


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
