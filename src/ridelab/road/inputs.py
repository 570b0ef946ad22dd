"""Road inputs in the frequency domain: temporal PSD and the wheels' input spectral matrix.

This is the one description of the road excitation that the frequency-domain analyses (PEM,
FRF) consume; the time-domain path uses the same road through :func:`ridelab.road.synthesize`
and :meth:`Profile.at_wheels`, with the same delays ``τ_j = x_j / v``.
"""

from __future__ import annotations

import numpy as np

from ridelab.errors import ParameterTypeError
from ridelab.road._validate import as_float_array, positive, road_error
from ridelab.road.base import wheel_delays
from ridelab.road.spectral import SpectralRoad
from ridelab.road.synthesis import _coherence_values

__all__ = ["temporal_psd", "input_spectral_matrix", "wheel_delays"]


def temporal_psd(road: SpectralRoad, f, speed: float) -> np.ndarray:
    """One-sided temporal PSD ``G(f) = Gd(f/v)/v`` of one track at constant speed.

    Parameters
    ----------
    road : SpectralRoad
        Spatial PSD ``Gd(n)`` (m³).
    f : array_like
        Frequency, Hz.
    speed : float
        m/s (> 0).

    Returns
    -------
    numpy.ndarray
        m²/Hz, one-sided (``∫ G df`` is the elevation variance, m²).

    Examples
    --------
    >>> import ridelab as rl
    >>> float(temporal_psd(rl.road.iso8608("C"), 2.0, 20.0))  # Gd(0.1)/20
    1.28e-05
    """
    if not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {road!r} ({type(road).__name__}): expected a spectral road "
            "(rl.road.iso8608, two_slope, tabulated, ...)"
        )
    return road.temporal_psd(f, speed)


def input_spectral_matrix(
    road: SpectralRoad,
    f,
    speed: float,
    wheel_offsets,
    tracks=None,
    coherence=None,
) -> np.ndarray:
    """Cross-spectral matrix of the road elevations under the wheels.

    Parameters
    ----------
    road : SpectralRoad
        PSD of each track, ``Gd(n)`` in m³.
    f : array_like
        Frequencies, Hz, shape (n_f,).
    speed : float
        m/s (> 0).
    wheel_offsets : array_like
        Distance of each wheel behind the first wheel, m (≥ 0), shape (n_wheels,).
    tracks : array_like of int, optional
        Track of each wheel, 0 (left) or 1 (right); default all on track 0 (one track).
    coherence : float or callable, optional
        Magnitude-squared coherence ``γ²(n)`` between the two tracks, in [0, 1]: a constant or
        a function of ``n`` (cycles/m). ``None``: independent tracks.

    Returns
    -------
    numpy.ndarray
        Complex, shape (n_f, n_wheels, n_wheels), m²/Hz, one-sided, Hermitian in the wheel
        axes: ``S[i, j, k] = G(f_i) · c_jk(f_i/v) · exp(−i 2π f_i (τ_j − τ_k))``, with
        ``G(f) = Gd(f/v)/v``, ``τ_j = x_j/v``, ``c_jk = 1`` on the same track and
        ``sqrt(γ²)`` across tracks.

    Notes
    -----
    Wheel j's input is ``u_j(t) = z_track(j)(v t − x_j)``, i.e. the track delayed by ``τ_j``:
    ``U_j(f) = Z(f)·exp(−i2πfτ_j)`` and ``S_jk = E[U_j U_k*]``. A response PSD is then
    ``H(f) S(f) H(f)^H`` with ``H`` the (n_out, n_wheels) FRF to the wheel inputs.

    Examples
    --------
    >>> import numpy as np, ridelab as rl
    >>> S = input_spectral_matrix(rl.road.iso8608("C"), [1.0, 2.0], 20.0, [0.0, 2.8])
    >>> S.shape
    (2, 2, 2)
    """
    if not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {road!r} ({type(road).__name__}): expected a spectral road "
            "(rl.road.iso8608, two_slope, tabulated, ...)"
        )
    v = positive("speed", speed, "m/s")
    f = np.atleast_1d(as_float_array("f", f, ndim=None))
    if f.ndim != 1:
        raise road_error("f", f"<array of shape {f.shape}>", "must be 1-D (Hz)")
    if np.any(f < 0):
        raise road_error("f", float(f[f < 0][0]), "frequencies must be >= 0 Hz")
    tau = wheel_delays(wheel_offsets, v)
    nw = tau.size
    if tracks is None:
        tr = np.zeros(nw, dtype=int)
    else:
        tr = np.atleast_1d(np.asarray(tracks))
        if tr.shape != (nw,) or not np.all(np.isin(tr, (0, 1))):
            raise road_error(
                "tracks",
                np.asarray(tracks).tolist(),
                f"must give track 0 or 1 for each of the {nw} wheels",
            )
    g = road.temporal_psd(f, v)
    same = tr[:, None] == tr[None, :]
    rho = np.sqrt(_coherence_values(coherence, f / v))
    c = np.where(same[None, :, :], 1.0, rho[:, None, None])
    phase = np.exp(-2j * np.pi * f[:, None, None] * (tau[None, :, None] - tau[None, None, :]))
    return g[:, None, None] * c * phase
