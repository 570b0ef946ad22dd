"""The compiled inner loop of the batched road synthesis
(:func:`ridelab.road.synthesis.synthesize_many`): the random-phase spectrum accumulated without
the GIL, so that the threads of an ensemble synthesize their roads side by side (imported
lazily: the road layer needs numba only there).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["add_harmonics"]


# no disk cache: numba's cache=True would load unchecked pickles from the package folder, and
# the road layer cannot use the kernels' checked cache; this one small loop compiles in a
# fraction of a second, once per process
@njit(nogil=True, error_model="numpy")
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
