"""The estimate of a Lyapunov exponent from per-period log growths: :func:`lle_estimate`.

Shared by the largest exponent of :func:`ridelab.periodic_response` (one tangent vector) and
the whole spectrum of :func:`ridelab.nonlinear.lyapunov_spectrum` (one column of the QR
re-orthonormalization each); it imports neither.

Confidence intervals
--------------------
Per-period log growths ``g_k`` are averaged after discarding the first tenth (the tangent
vector's alignment); the interval is a Student-t batch-means interval over ``n_batches``
contiguous blocks (95 % by default), widened where needed to the swing of the partial sums
of ``g_k − mean`` over the record time: for a periodic orbit the finite-time estimate
converges like ``1/(total time)`` (the tangent turns within the slowest mode's plane, the
per-period growths oscillate and the batch means agree although the mean is off by the end
effect), which the batch means alone do not see. For chaotic motion the swing is below the
Student half-width (a random walk's range ~ σ√n), which then decides.
"""

from __future__ import annotations

import numpy as np

from ridelab.intervals import mean_interval

__all__ = ["lle_estimate"]


def lle_estimate(
    growth: np.ndarray, period_s: float, *, n_batches: int = 10, confidence: float = 0.95
) -> tuple[float, tuple[float, float]]:
    """Largest Lyapunov exponent (1/s) and its confidence interval from per-period log growths.

    Parameters
    ----------
    growth : ndarray, shape (n,)
        Log growth of the tangent vector over each recorded period, -.
    period_s : float
        Forcing period, s.
    n_batches : int
        Blocks of the batch-means interval.
    confidence : float
        Level of the interval.

    Returns
    -------
    lle : float
        ``mean(g)/T``, 1/s.
    ci : (float, float)
        Its interval, 1/s.

    Examples
    --------
    >>> lam, ci = lle_estimate(np.full(100, -0.05), 0.25)
    >>> round(lam, 6), tuple(round(c, 6) for c in ci)
    (-0.2, (-0.2, -0.2))
    """
    g = np.asarray(growth, float)
    g = g[len(g) // 10 :]
    if g.size == 0:
        return float("nan"), (float("nan"), float("nan"))
    lam = float(g.mean()) / period_s
    b = int(min(n_batches, g.size))
    if b < 2:
        return lam, (lam, lam)
    m = g.size // b
    blocks = g[g.size - b * m :].reshape(b, m).mean(axis=1) / period_s
    _, half = mean_interval(blocks, confidence)  # batch means: the Student interval
    # the end effect of an oscillating growth (a complex pair of a periodic orbit turns the
    # tangent vector: the batch means agree, the mean is off by the partial sums' swing)
    bridge = np.cumsum(g - g.mean())
    swing = float(np.ptp(np.concatenate([[0.0], bridge]))) / (g.size * period_s)
    half = max(float(half), swing)
    return lam, (lam - half, lam + half)
