"""Seeded time-domain synthesis of road profiles from a spectral road.

Both methods build the same random process: a sum of harmonics

    z(x) = Σ_k A_k · sin(2π n_k x + θ_k),      A_k = sqrt(2 · ∫_{bin k} Gd(n) dn),

with phases ``θ_k`` uniform on [−π, π) (seed 003 eqs 27–31, Appendix B) drawn from
``numpy.random.default_rng(seed)`` in order of increasing ``n_k``. By default the harmonics lie on
the FFT grid ``n_k = k / L`` of the profile's period ``L = length``, bin k being
``[(k − ½)/L, (k + ½)/L] ∩ [n_min, n_max]``; the sum is then evaluated either by one inverse real
FFT (``method="ifft"``, O(N log N), default) or by direct superposition (``method="harmonic"``,
O(N·K)), and the two agree to rounding (1e-12 m). Using the exact bin integral of ``Gd`` (rather
than seed 003's midpoint value ``Gd(n_mid)·Δn``) makes the profile's variance over one period
equal ``∫ Gd dn`` over the band exactly (the amplitudes are deterministic, only phases are random).
(If ``n_max`` reaches the Nyquist frequency ``1/(2 dx)``, that one harmonic is
``A sinθ (−1)^m``, whose variance is ``A² sin²θ`` rather than ``A²/2``.)
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterTypeError
from ridelab.road._validate import positive, road_error
from ridelab.road.profile import Profile, TrackPair
from ridelab.road.spectral import SpectralRoad

__all__ = ["synthesize", "synthesize_tracks", "synthesize_many", "harmonic_grid", "SeedLike"]

SeedLike = int | np.random.SeedSequence | np.random.Generator | None

_CHUNK = 4_000_000  # elements per block of the direct superposition


def _rng(seed: SeedLike) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(V.seed_sequence("seed", seed))


def _check(road: SpectralRoad, length: float, dx: float) -> tuple[float, float, int]:
    if not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {road!r} ({type(road).__name__}): expected a spectral road "
            "(rl.road.iso8608, two_slope, tabulated, ...)"
        )
    length = positive("length", length, "m")
    dx = positive("dx", dx, "m")
    dx_max = 1.0 / (2.0 * road.n_max)
    if dx > dx_max * (1 + 1e-12):
        raise road_error(
            "dx",
            dx,
            f"must be <= half the shortest wavelength 1/(2 n_max) = {dx_max:.6g} m "
            f"(n_max = {road.n_max:g} cycles/m); use a smaller dx or lower the road's n_max",
        )
    n_samples = round(length / dx)
    if length < 1.0 / road.n_min * (1 - 1e-12):
        raise road_error(
            "length",
            length,
            f"must be >= the longest wavelength 1/n_min = {1.0 / road.n_min:.6g} m "
            f"(n_min = {road.n_min:g} cycles/m); use a longer profile or raise the road's n_min",
        )
    return length, dx, n_samples


def harmonic_grid(road: SpectralRoad, length: float, n_harmonics: int | None = None):
    """Frequencies and amplitudes of the harmonics used by :func:`synthesize`.

    Parameters
    ----------
    road : SpectralRoad
        Spectral road.
    length : float
        Profile period ``L``, m.
    n_harmonics : int, optional
        ``None`` (default): the FFT grid ``n_k = k/L`` inside the band, bins of width ``1/L``
        clipped to the band. An int K: K equal bins over ``[n_min, n_max]`` at their midpoints
        (seed 003 eq 28), not on the FFT grid.

    Returns
    -------
    k : numpy.ndarray of int or None
        FFT bin indices (``None`` for the midpoint grid).
    n : numpy.ndarray
        Harmonic spatial frequencies, cycles/m.
    amplitude : numpy.ndarray
        ``A = sqrt(2 ∫_bin Gd dn)``, m.
    """
    if n_harmonics is None:
        k = np.arange(
            math.ceil(road.n_min * length - 0.5), math.floor(road.n_max * length + 0.5) + 1
        )
        k = k[k >= 1]
        lo, hi = (k - 0.5) / length, (k + 0.5) / length
        power = np.asarray(road.integral(lo, hi))
        keep = power > 0
        k = k[keep]
        return k, k / length, np.sqrt(2.0 * power[keep])
    if isinstance(n_harmonics, bool) or not isinstance(n_harmonics, (int, np.integer)):
        raise road_error("n_harmonics", n_harmonics, "must be a positive int or None")
    if n_harmonics < 1:
        raise road_error("n_harmonics", n_harmonics, "must be >= 1")
    edges = np.linspace(road.n_min, road.n_max, int(n_harmonics) + 1)
    return None, 0.5 * (edges[:-1] + edges[1:]), np.sqrt(2.0 * road.integral(edges[:-1], edges[1:]))


def _superpose(x: np.ndarray, n: np.ndarray, a: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Direct ``Σ a sin(2π n x + θ)``, O(len(x)·len(n)), in blocks to bound memory."""
    z = np.zeros(x.size)
    step = max(1, _CHUNK // max(1, n.size))
    w = 2.0 * np.pi * n
    for i in range(0, x.size, step):
        xs = x[i : i + step]
        z[i : i + step] = np.sin(np.multiply.outer(xs, w) + theta) @ a
    return z


def _ifft(n_samples: int, k: np.ndarray, a: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``z_m = Σ a_k sin(2π k m / N + θ_k)`` by one inverse real FFT."""
    spec = np.zeros(n_samples // 2 + 1, dtype=complex)
    c = -1j * a * np.exp(1j * theta)  # a sin(φ+θ) = Re(c e^{iφ})
    spec[k] = 0.5 * n_samples * c
    if n_samples % 2 == 0 and k.size and k[-1] == n_samples // 2:
        spec[-1] = n_samples * c[-1].real  # Nyquist bin is real: a sin(πm + θ) = a sinθ (-1)^m
    return np.fft.irfft(spec, n=n_samples)


def _finish(z: np.ndarray, dx: float, source: str) -> Profile:
    """Profile over one period plus the closing sample ``z[N] = z[0]``."""
    return Profile(dx * np.arange(z.size + 1), np.append(z, z[0]), source=source)


def synthesize(
    road: SpectralRoad,
    length: float,
    dx: float,
    *,
    seed: SeedLike = None,
    method: Literal["ifft", "harmonic"] = "ifft",
    n_harmonics: int | None = None,
) -> Profile:
    """Synthesize one track of a spectral road, seeded.

    Parameters
    ----------
    road : SpectralRoad
        Target one-sided spatial PSD (e.g. ``iso8608("C")``).
    length : float
        Profile length (period), m; rounded to a multiple of ``dx``; must be ≥ ``1/n_min``.
    dx : float
        Sample spacing, m; must be ≤ ``1/(2·n_max)`` (half the shortest wavelength).
    seed : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Source of the phases; the same seed gives the same profile with either method.
    method : {"ifft", "harmonic"}
        Inverse FFT (O(N log N), default) or direct harmonic superposition (O(N·K)).
    n_harmonics : int, optional
        Harmonic method only: use K equal bins over the band at their midpoints instead of the
        FFT grid (seed 003 eq 28); the result is then not periodic over ``length``.

    Returns
    -------
    Profile
        ``x = 0, dx, …, N·dx`` (m) and elevation ``z`` (m), ``N = round(length/dx)``; periodic,
        ``z[-1] == z[0]``, so ``z[:-1]`` is exactly one period.

    Raises
    ------
    ridelab.errors.ParameterError
        Non-positive length or dx.
    ridelab.errors.RoadError
        ``dx`` above half the shortest wavelength, ``length`` below the longest wavelength,
        unknown method, or a road that is not spectral.

    Examples
    --------
    >>> import ridelab as rl
    >>> prof = rl.road.synthesize(rl.road.iso8608("C"), length=500.0, dx=0.05, seed=1)
    >>> prof.x.size, float(prof.x[-1])
    (10001, 500.0)
    """
    if method not in ("ifft", "harmonic"):
        raise road_error("method", method, "must be 'ifft' or 'harmonic'")
    length, dx, n_samples = _check(road, length, dx)
    length = n_samples * dx
    rng = _rng(seed)
    k, n, a = harmonic_grid(road, length, n_harmonics)
    theta = rng.uniform(-np.pi, np.pi, a.size)
    if method == "ifft":
        if k is None:
            raise road_error(
                "n_harmonics",
                n_harmonics,
                "must be None for method='ifft' (the IFFT uses the FFT grid k/length)",
            )
        z = _ifft(n_samples, k, a, theta)
    else:
        z = _superpose(dx * np.arange(n_samples), n, a, theta)
    return _finish(z, dx, f"{type(road).__name__}, {method}, seed={seed!r}")


def _coherence_values(coherence, n: np.ndarray) -> np.ndarray:
    if coherence is None:
        return np.zeros(n.shape)
    g = coherence(n) if callable(coherence) else np.full(n.shape, coherence, dtype=float)
    g = np.broadcast_to(np.asarray(g, dtype=float), n.shape)
    if np.any(~np.isfinite(g)) or np.any(g < 0) or np.any(g > 1):
        i = int(np.flatnonzero(~((g >= 0) & (g <= 1)))[0])
        raise road_error(
            f"coherence(n = {n[i]:g} cycles/m)",
            float(g[i]),
            "magnitude-squared coherence must lie in [0, 1]",
        )
    return g


def synthesize_tracks(
    road: SpectralRoad,
    length: float,
    dx: float,
    *,
    coherence=None,
    seed: SeedLike = None,
    method: Literal["ifft", "harmonic"] = "ifft",
) -> TrackPair:
    """Synthesize left and right tracks with a prescribed coherence.

    Both tracks have the PSD of ``road``. Harmonic k of the right track is
    ``ρ_k·(left harmonic) + sqrt(1 − ρ_k²)·(independent harmonic)`` with ``ρ_k = sqrt(γ²(n_k))``,
    so the cross-PSD is ``sqrt(γ²)·Gd`` (real, in phase) and the magnitude-squared coherence is
    ``γ²(n)`` — the quantity ``scipy.signal.coherence`` estimates. The left track's variance
    over one period is exactly ``∫ Gd dn``; the right track's equals it in expectation only
    (the cross terms ``2ρ√(1−ρ²) cos(θ_k − φ_k)`` average to zero over the random phases).

    Parameters
    ----------
    road : SpectralRoad
        PSD of each track.
    length, dx : float
        As in :func:`synthesize`, m.
    coherence : float or callable, optional
        Magnitude-squared coherence ``γ²`` in [0, 1]: a constant or a function of ``n``
        (cycles/m, array in, array out). ``None``: independent tracks (γ² = 0).
    seed : int, SeedSequence, Generator or None
        The left track uses the same phases as ``synthesize(road, length, dx, seed=seed)``, so
        it is identical to it; the right track's independent phases are drawn next.
    method : {"ifft", "harmonic"}
        As in :func:`synthesize`.

    Returns
    -------
    TrackPair
    """
    if method not in ("ifft", "harmonic"):
        raise road_error("method", method, "must be 'ifft' or 'harmonic'")
    length, dx, n_samples = _check(road, length, dx)
    length = n_samples * dx
    rng = _rng(seed)
    k, n, a = harmonic_grid(road, length)
    rho = np.sqrt(_coherence_values(coherence, n))
    th_left = rng.uniform(-np.pi, np.pi, a.size)
    th_ind = rng.uniform(-np.pi, np.pi, a.size)
    x_period = dx * np.arange(n_samples)
    ampl = a * np.sqrt(1.0 - rho**2)
    if method == "ifft":
        zl = _ifft(n_samples, k, a, th_left)
        zr = _ifft(n_samples, k, a * rho, th_left) + _ifft(n_samples, k, ampl, th_ind)
    else:
        zl = _superpose(x_period, n, a, th_left)
        zr = _superpose(x_period, n, a * rho, th_left) + _superpose(x_period, n, ampl, th_ind)
    src = f"{type(road).__name__}, {method}, seed={seed!r}"
    desc = (
        "independent"
        if coherence is None
        else (
            f"gamma^2 = {coherence:g}"
            if not callable(coherence)
            else getattr(coherence, "__name__", "callable")
        )
    )
    return TrackPair(
        _finish(zl, dx, src + ", left"),
        _finish(zr, dx, src + ", right"),
        coherence=desc,
    )


def synthesize_many(
    road: SpectralRoad,
    length: float,
    dx: float,
    seeds,
    *,
    two_tracks: bool = False,
    coherence=None,
    workers: int = 1,
) -> np.ndarray:
    """Many IFFT realizations at once: the profiles :func:`synthesize` (one track) or
    :func:`synthesize_tracks` (two tracks) give for each seed, in one batched inverse FFT.

    Parameters
    ----------
    road : SpectralRoad
        PSD of each track.
    length, dx : float
        As in :func:`synthesize`, m.
    seeds : sequence of int, SeedSequence or Generator
        One seed per realization.
    two_tracks : bool
        Left and right tracks with ``coherence`` (as :func:`synthesize_tracks`).
    coherence : float or callable, optional
        Magnitude-squared coherence of the tracks, as :func:`synthesize_tracks`.
    workers : int
        Threads of the inverse FFT (:func:`scipy.fft.irfft`).

    Returns
    -------
    numpy.ndarray, shape (n_seeds, n_tracks, n_samples + 1)
        Elevations, m, on the grid ``x = dx·arange(n_samples + 1)`` (the closing sample
        equals the first, as in :func:`synthesize`).
    """
    from scipy import fft

    from ridelab.road._harmonics import add_harmonics

    length, dx, n_samples = _check(road, length, dx)
    length = n_samples * dx
    k, n, a = harmonic_grid(road, length)
    rho = np.sqrt(_coherence_values(coherence, n)) if two_tracks else None
    n_tr = 2 if two_tracks else 1
    spec = np.zeros((len(seeds), n_tr, n_samples // 2 + 1), dtype=complex)
    nyquist = bool(n_samples % 2 == 0 and k.size and k[-1] == n_samples // 2)
    bins = np.ascontiguousarray(k, dtype=np.int64)

    def put(i, t, amp, theta):  # the spectrum of _ifft, accumulated (the IFFT is linear)
        add_harmonics(spec[i, t], bins, 0.5 * n_samples * amp, theta, nyquist)

    for i, seed in enumerate(seeds):
        rng = _rng(seed)
        th_left = rng.uniform(-np.pi, np.pi, a.size)
        put(i, 0, a, th_left)
        if rho is not None:  # two tracks
            th_ind = rng.uniform(-np.pi, np.pi, a.size)
            put(i, 1, a * rho, th_left)
            put(i, 1, a * np.sqrt(1.0 - rho**2), th_ind)
    z = fft.irfft(spec, n=n_samples, axis=-1, workers=workers)
    return np.concatenate([z, z[..., :1]], axis=-1)
