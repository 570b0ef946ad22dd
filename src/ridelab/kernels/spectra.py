"""Compiled helpers of the ensemble PSDs: the element-wise work of Welch's method around the
batched FFT (:func:`ridelab.timedomain.ensemble.welch`), fused and parallel over the records.

Windowing with the mean removed, and the mean squared magnitude over the segments, are each one
pass over memory here instead of the several temporary arrays numpy needs; the FFT between them
stays scipy's (multi-threaded pocketfft).
"""

from __future__ import annotations

import sys

from numba import njit, prange

__all__ = ["detrended_segments", "mean_power"]


@njit(parallel=True, error_model="numpy")
def detrended_segments(Y, nperseg, step, window, out):  # pragma: no cover - compiled
    """Segments of each record with their own mean removed, times the window.

    Parameters
    ----------
    Y : ndarray, shape (n_rec, n)
        Records.
    nperseg, step : int
        Segment length and hop, samples.
    window : ndarray, shape (nperseg,)
    out : ndarray, shape (n_rec, n_seg, nperseg)
        Filled: ``out[r, s] = (Y[r, s·step : s·step + nperseg] − mean) · window``.
    """
    n_rec, n_seg = out.shape[0], out.shape[1]
    for r in prange(n_rec):
        for s in range(n_seg):
            o = s * step
            total = 0.0
            for j in range(nperseg):
                total += Y[r, o + j]
            mean = total / nperseg
            for j in range(nperseg):
                out[r, s, j] = (Y[r, o + j] - mean) * window[j]


@njit(parallel=True, error_model="numpy")
def mean_power(spec, scale, out):  # pragma: no cover - compiled
    """``out[r, k] = scale · mean_s |spec[r, s, k]|²`` (the mean periodogram of the segments).

    Parameters
    ----------
    spec : ndarray of complex, shape (n_rec, n_seg, n_f)
    scale : float
    out : ndarray, shape (n_rec, n_f)
    """
    n_rec, n_seg, n_f = spec.shape
    c = scale / n_seg
    for r in prange(n_rec):
        for k in range(n_f):
            out[r, k] = 0.0
        for s in range(n_seg):
            for k in range(n_f):
                z = spec[r, s, k]
                out[r, k] += z.real * z.real + z.imag * z.imag
        for k in range(n_f):
            out[r, k] *= c


# compiled code kept in the private, checked kernel cache, not numba's unchecked cache=True
from ridelab.kernels.cache import verified  # noqa: E402 - after the functions it protects

verified(sys.modules[__name__])
