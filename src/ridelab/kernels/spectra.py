"""Compiled helpers of the ensembles: the element-wise work of Welch's method around the
batched FFT (:func:`ridelab.timedomain.ensemble.welch`), fused and parallel over the records,
and the random-phase spectrum of the batched road synthesis
(:func:`ridelab.road.synthesis.synthesize_many`), without the GIL so that threads synthesize
side by side.

Windowing with the mean removed, and the mean squared magnitude over the segments, are each one
pass over memory here instead of the several temporary arrays numpy needs; the FFT between them
stays scipy's (multi-threaded pocketfft).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

__all__ = ["detrended_segments", "mean_power", "add_harmonics"]


@njit(parallel=True, cache=True, error_model="numpy")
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


@njit(parallel=True, cache=True, error_model="numpy")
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


@njit(cache=True, nogil=True, error_model="numpy")
def add_harmonics(row, bins, half, theta, nyquist):  # pragma: no cover - compiled
    """``row[bins[j]] += half[j]·(sin θ_j − i cos θ_j)``: the inverse-FFT coefficients of
    ``Σ a_j sin(2π k_j m / N + θ_j)`` with ``half = a·N/2``; the Nyquist bin (the last one,
    when ``nyquist``) is real, ``2·half·sin θ``.

    Parameters
    ----------
    row : ndarray of complex, shape (N // 2 + 1,)
        Spectrum accumulated in place.
    bins : ndarray of int, shape (n_h,)
    half, theta : ndarray, shape (n_h,)
        Half-length-scaled amplitudes (m) and phases (rad).
    nyquist : bool
    """
    n = bins.size
    for j in range(n):
        if nyquist and j == n - 1:
            row[bins[j]] += 2.0 * half[j] * np.sin(theta[j])
        else:
            row[bins[j]] += complex(half[j] * np.sin(theta[j]), -half[j] * np.cos(theta[j]))
