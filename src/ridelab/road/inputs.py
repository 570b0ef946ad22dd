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

__all__ = [
    "temporal_psd",
    "input_spectral_matrix",
    "input_pseudo_excitations",
    "input_excitation_factors",
    "excitation_factors",
    "wheel_delays",
]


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
    v, f, tau, tr = _checked(road, f, speed, wheel_offsets, tracks)
    g = road.temporal_psd(f, v)
    same = tr[:, None] == tr[None, :]
    rho = np.sqrt(_coherence_values(coherence, f / v))
    c = np.where(same[None, :, :], 1.0, rho[:, None, None])
    phase = np.exp(-2j * np.pi * f[:, None, None] * (tau[None, :, None] - tau[None, None, :]))
    return g[:, None, None] * c * phase


def _checked(road, f, speed, wheel_offsets, tracks):
    """Validated speed (m/s), frequencies (Hz), wheel delays (s) and tracks (0/1)."""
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
    return v, f, tau, tr


def input_pseudo_excitations(
    road: SpectralRoad,
    f,
    speed: float,
    wheel_offsets,
    tracks=None,
    coherence=None,
    *,
    rtol: float = 1e-12,
) -> np.ndarray:
    """Eigen-factors of :func:`input_spectral_matrix` without an eigenproblem per frequency.

    The input spectral matrix is ``S(f) = G(f)·D(f)·C(f)·D(f)^H`` with ``D = diag(e^{−iωτ_j})``
    unitary and the coherence matrix ``C = E·K·Eᵀ``, ``E`` the wheels' track incidence
    (n_wheels × 2) and ``K = [[1, ρ], [ρ, 1]]``, ``ρ = sqrt(γ²)``. With ``N = EᵀE`` (the
    number of wheels on each track) the non-zero eigenpairs of ``C`` are those of the 2 × 2
    matrix ``M = N^{1/2} K N^{1/2} = W Λ Wᵀ``, with eigenvectors ``E N^{−1/2} W``. So
    ``P = √G · D · E N^{−1/2} W Λ^{1/2}`` is the eigen-factorization of ``S`` — the one
    2 × 2 eigenproblem is solved once for a constant coherence (or independent tracks) and
    batched over the frequencies for a coherence function of ``n``.

    Parameters
    ----------
    road, f, speed, wheel_offsets, tracks, coherence
        As :func:`input_spectral_matrix` (m³, Hz, m/s, m, 0/1, magnitude-squared coherence).
    rtol : float
        Eigenvalues below ``rtol·max λ`` (over the grid) do not count towards the rank.

    Returns
    -------
    numpy.ndarray
        Complex, shape (n_f, n_wheels, m), m/√Hz: ``P P^H = S`` at every frequency, columns
        in ascending order of their eigenvalue, ``m`` the largest numerical rank over the grid
        (1 for one track, at most 2).

    Examples
    --------
    >>> import numpy as np, ridelab as rl
    >>> from ridelab.road.inputs import input_pseudo_excitations, input_spectral_matrix
    >>> args = (rl.road.iso8608("C"), [1.0, 2.0], 20.0, [0.0, 0.0, 2.8, 2.8], [0, 1, 0, 1])
    >>> P = input_pseudo_excitations(*args, coherence=0.3)
    >>> S = input_spectral_matrix(*args, coherence=0.3)
    >>> P.shape, bool(np.allclose(P @ np.conj(np.swapaxes(P, 1, 2)), S, rtol=0, atol=1e-12))
    ((2, 4, 2), True)
    """
    v, f, tau, tr = _checked(road, f, speed, wheel_offsets, tracks)
    g, vec, lam_m, m = _track_factors(road, f, v, tr, coherence, rtol)
    phase = np.exp(-2j * np.pi * f[:, None] * tau[None, :])  # D, (n_f, n_wheels)
    if vec is None:  # one track: rank one, S = G φ φ^H
        return (g[:, None] * phase)[:, :, None]
    scale = g[:, None] * np.sqrt(lam_m[:, -m:])  # (n_f, m)
    return phase[:, :, None] * vec[:, :, -m:] * scale[:, None, :]


def _track_factors(road, f, v, tr, coherence, rtol):
    """``(√G, vec, λ_C, m)`` of :func:`input_pseudo_excitations`: ``vec`` and ``λ_C`` are the
    eigenpairs of the coherence matrix, shapes (n_ρ, n_w, 2) and (n_ρ, 2) (None for one
    track), ``m`` the rank kept."""
    g = np.sqrt(np.clip(road.temporal_psd(f, v), 0.0, None))
    counts = np.bincount(tr, minlength=2).astype(float)
    if counts.min() == 0:
        return g, None, None, 1
    if callable(coherence):
        rho = np.sqrt(_coherence_values(coherence, f / v))
    else:  # independent tracks or a constant: one 2 × 2 eigenproblem for the grid
        rho = np.sqrt(_coherence_values(coherence, np.zeros(1)))
    M = np.empty((rho.size, 2, 2))
    M[:, 0, 0], M[:, 1, 1] = counts
    M[:, 0, 1] = M[:, 1, 0] = rho * np.sqrt(counts[0] * counts[1])
    lam_m, W = np.linalg.eigh(M)  # ascending, (n_ρ, 2), (n_ρ, 2, 2)
    lam_m = np.clip(lam_m, 0.0, None)
    vec = W[:, tr, :] / np.sqrt(counts[tr])[None, :, None]  # eigenvectors of C, (n_ρ, n_w, 2)
    # eigenvalues of S, (n_f, 2); for a constant coherence the row of the largest √G alone
    # decides (products of non-negative numbers: the same maximum and the same count)
    lam = (g[:, None] if rho.size > 1 else g.max(initial=0.0, keepdims=True)[:, None]) ** 2 * lam_m
    top = lam.max(initial=0.0)
    keep = lam > rtol * top if top > 0 else np.zeros_like(lam, dtype=bool)
    m = max(1, int(keep.sum(axis=1).max(initial=0)))
    return g, vec, lam_m, m


def input_excitation_factors(
    road: SpectralRoad,
    f,
    speed: float,
    wheel_offsets,
    tracks=None,
    coherence=None,
    *,
    rtol: float = 1e-12,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """:func:`input_pseudo_excitations` as a product of a few per-frequency rows and a
    constant mixing matrix: what a PEM solve needs per frequency.

    Wheels at the same distance see the same phase ``e^{−iωτ_d}``, and for one track or a
    constant coherence the eigenvectors of the coherence matrix do not depend on frequency,
    so ``P[f, j, k] = √G(f) · Φ[d_j, f] · X[k, d_j, j]`` with ``Φ[d, f] = e^{−i2πf τ_d}`` for
    each distinct delay ``τ_d``: the frequency-dependent work is on the ``n_d`` distinct
    delays only, and is shared by the ``m`` pseudo-excitations.

    Parameters
    ----------
    road, f, speed, wheel_offsets, tracks, coherence, rtol
        As :func:`input_pseudo_excitations` (m³, Hz, m/s, m, 0/1, magnitude-squared
        coherence, dimensionless).

    Returns
    -------
    tuple of ndarray or None
        ``(g, Φ, X, d)``: ``g = √G`` real, shape (n_f,), m/√Hz; ``Φ`` complex, shape
        (n_d, n_f), dimensionless; ``X`` real, shape (m, n_d, n_wheels), dimensionless
        (``X[k, d, j]`` is zero unless wheel ``j`` has delay ``d``); ``d`` the delay index of
        each wheel, shape (n_wheels,). None for a coherence function of ``n`` (its
        eigenvectors change with frequency): use :func:`input_pseudo_excitations`.

    Examples
    --------
    >>> import numpy as np, ridelab as rl
    >>> args = (rl.road.iso8608("C"), [1.0, 2.0], 20.0, [0.0, 0.0, 2.8, 2.8], [0, 1, 0, 1])
    >>> g, phase, X, d = input_excitation_factors(*args, coherence=0.3)
    >>> g.shape, phase.shape, X.shape, d.tolist()
    ((2,), (2, 2), (2, 2, 4), [0, 0, 1, 1])
    >>> P = input_pseudo_excitations(*args, coherence=0.3)
    >>> bool(np.allclose(np.einsum("f,df,kdj->fjk", g, phase, X), P, rtol=1e-14, atol=0))
    True
    """
    if callable(coherence):
        return None
    v, f, tau, tr = _checked(road, f, speed, wheel_offsets, tracks)
    return excitation_factors(road, f, v, tau, tr, coherence, rtol)


def excitation_factors(road, f, v, tau, tr, coherence, rtol=1e-12):
    """:func:`input_excitation_factors` of checked arguments — frequencies ``f`` (Hz, 1-D,
    >= 0), speed ``v`` (m/s, > 0), wheel delays ``tau`` (s) and tracks ``tr`` (0/1), a
    constant or None ``coherence`` — for callers that hold them already (the PEM solve)."""
    delays = sorted(set(tau.tolist()))  # a few wheels: cheaper than np.unique
    d = np.array([delays.index(t) for t in tau.tolist()], dtype=np.intp)
    g, vec, lam_m, m = _track_factors(road, f, v, tr, coherence, rtol)
    phase = np.empty((len(delays), f.size), complex)  # (n_d, n_f)
    for i, t in enumerate(delays):
        if t == 0.0:  # the leading wheels (offsets are from the first wheel): no delay
            phase[i] = 1.0
        else:
            np.exp(f * (-2j * np.pi * t), out=phase[i])
    X = np.zeros((m, len(delays), tau.size))
    cols = np.arange(tau.size)
    if vec is None:
        X[0, d, cols] = 1.0
    else:
        X[:, d, cols] = (vec[0, :, -m:] * np.sqrt(lam_m[0, -m:])).T
    return g, phase, X, d
