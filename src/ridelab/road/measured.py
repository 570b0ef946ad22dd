"""Measured profiles: Welch PSD estimate, tabulated road from a profile, ISO class estimate."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ridelab.road._validate import positive, road_error
from ridelab.road.profile import Profile, read_profile_csv
from ridelab.road.spectral import (
    DEFAULT_N_MAX,
    DEFAULT_N_MIN,
    ISO8608_CLASSES,
    SpectralRoad,
    TabulatedRoad,
)

__all__ = ["welch_psd", "measured", "estimate_class", "ClassEstimate"]


def _uniform(profile: Profile) -> tuple[np.ndarray, float]:
    dx = profile.dx
    if math.isnan(dx):
        # resample on a uniform grid with the mean spacing
        n = profile.x.size
        dx = profile.length / (n - 1)
        x = profile.x[0] + dx * np.arange(n)
        return np.interp(x, profile.x, profile.z), dx
    return profile.z, dx


def welch_psd(profile: Profile, *, segment_length: float | None = None, window: str = "hann"):
    """One-sided spatial PSD of a profile by Welch's method (scipy.signal.welch).

    Parameters
    ----------
    profile : Profile
        Elevation (m) along distance (m); resampled linearly if not uniformly spaced.
    segment_length : float, optional
        Welch segment length, m (default: the profile length / 8, at least 1/0.011 m when the
        profile allows it); 50 % overlap, linear detrend per segment.
    window : str
        Window name for scipy.signal.welch (default Hann).

    Returns
    -------
    n : numpy.ndarray
        Spatial frequency, cycles/m.
    gd : numpy.ndarray
        ``Gd(n)``, m³, one-sided (density scaling, ``fs = 1/dx`` samples/m).
    """
    from scipy.signal import welch

    if not isinstance(profile, Profile):
        raise road_error("profile", profile, "must be a ridelab.road.Profile")
    z, dx = _uniform(profile)
    if segment_length is None:
        segment_length = max(profile.length / 8.0, min(profile.length, 1.0 / DEFAULT_N_MIN))
    seg = positive("segment_length", segment_length, "m")
    nperseg = max(8, min(z.size, int(round(seg / dx))))
    n, gd = welch(z, fs=1.0 / dx, window=window, nperseg=nperseg, detrend="linear")
    return n, gd


def measured(
    source: Profile | str | Path,
    *,
    segment_length: float | None = None,
    n_min: float | None = None,
    n_max: float | None = None,
) -> TabulatedRoad:
    """Spectral road estimated from a measured profile (or a CSV file of distance, elevation).

    Parameters
    ----------
    source : Profile or path
        The profile, or a CSV file read with :func:`read_profile_csv`.
    segment_length : float, optional
        Welch segment length, m (see :func:`welch_psd`).
    n_min, n_max : float, optional
        Band of the returned road, cycles/m (default: the lowest non-zero Welch frequency and
        the Nyquist frequency ``1/(2 dx)``).

    Returns
    -------
    TabulatedRoad
        The Welch estimate, linearly interpolated.
    """
    profile = source if isinstance(source, Profile) else read_profile_csv(source)
    n, gd = welch_psd(profile, segment_length=segment_length)
    n, gd = n[1:], gd[1:]
    from ridelab.road.spectral import tabulated

    return tabulated(
        n,
        gd,
        interpolation="linear",
        n_min=n_min,
        n_max=n_max,
        source=profile.source or "profile",
    )


@dataclass(frozen=True)
class ClassEstimate:
    """Result of :func:`estimate_class`.

    Parameters
    ----------
    road_class : str
        ISO 8608 class letter A–H whose bounds contain ``gd_n0``.
    gd_n0 : float
        Fitted ``Gd(n0)`` with the waviness held at ``w``, m³.
    w : float
        Waviness exponent used in the fit, -.
    n0 : float
        Reference frequency, cycles/m.
    n_min, n_max : float
        Fitted band, cycles/m.
    """

    road_class: str
    gd_n0: float
    w: float = 2.0
    n0: float = 0.1
    n_min: float = DEFAULT_N_MIN
    n_max: float = DEFAULT_N_MAX

    def __str__(self) -> str:
        return self.road_class


def _class_of(gd_n0: float) -> str:
    gd_n0 = float(f"{gd_n0:.10g}")  # a value on a class bound belongs to the upper class
    for letter, (lo, _, hi) in ISO8608_CLASSES.items():
        if (math.isnan(lo) or gd_n0 >= lo) and (math.isnan(hi) or gd_n0 < hi):
            return letter
    raise AssertionError("unreachable")  # pragma: no cover


def estimate_class(
    source,
    *,
    w: float = 2.0,
    n0: float = 0.1,
    n_min: float | None = None,
    n_max: float | None = None,
) -> ClassEstimate:
    """Estimate the ISO 8608 class of a road, a profile or a PSD table.

    ``Gd(n0)`` is fitted with the waviness fixed at ``w``: the geometric mean, over the octave
    bands of ``[n_min, n_max]``, of the ratio of the source's band power ``∫ Gd dn`` to that of
    ``(n/n0)^−w`` (ISO 8608 fits the PSD in octave bands). The class is the one whose bounds
    (ISO 8608 Table 1) contain the fitted value; a value on a bound belongs to the class above.
    Band powers of a table ``(n, gd)`` (or of a profile's Welch PSD) are integrated on the
    table interpolated log-log (linearly if it holds zeros).

    Parameters
    ----------
    source : SpectralRoad, Profile, or tuple (n, gd)
        A spectral road, a profile (its Welch PSD is used), or arrays of n (cycles/m) and Gd (m³).
    w : float
        Waviness exponent held in the fit, - (default 2).
    n0 : float
        Reference spatial frequency, cycles/m (default 0.1).
    n_min, n_max : float, optional
        Fitted band, cycles/m (default 0.011–2.83, clipped to what the source covers).

    Returns
    -------
    ClassEstimate

    Examples
    --------
    >>> import ridelab as rl
    >>> estimate_class(rl.road.iso8608("D")).road_class
    'D'
    """
    if isinstance(source, SpectralRoad):
        lo_avail, hi_avail = source.n_min, source.n_max

        def band_power(a, b):
            return source.integral(a, b)
    else:
        if isinstance(source, Profile):
            n, gd = welch_psd(source)
        else:
            try:
                n, gd = (np.asarray(v, dtype=float) for v in source)
            except (TypeError, ValueError):
                raise road_error(
                    "source", source, "must be a SpectralRoad, a Profile or a tuple (n, gd)"
                ) from None
        keep = n > 0
        n, gd = n[keep], gd[keep]
        if n.size < 2:
            raise road_error("source", "<PSD table>", "needs at least 2 points with n > 0")
        lo_avail, hi_avail = float(n[0]), float(n[-1])

        loglog = bool(np.all(gd > 0))
        ln, lg = np.log(n), np.log(np.where(gd > 0, gd, 1.0))

        def band_power(a, b):
            # log-log interpolation of the table (linear if it holds zeros), fine trapezoid
            out = []
            for ai, bi in zip(np.atleast_1d(a), np.atleast_1d(b), strict=True):
                grid = np.geomspace(ai, bi, 513)
                val = np.exp(np.interp(np.log(grid), ln, lg)) if loglog else np.interp(grid, n, gd)
                out.append(np.trapezoid(val, grid))
            return np.array(out)

    lo = max(DEFAULT_N_MIN if n_min is None else n_min, lo_avail)
    hi = min(DEFAULT_N_MAX if n_max is None else n_max, hi_avail)
    if not hi > lo:
        raise road_error(
            "n_min, n_max",
            (n_min, n_max),
            f"no overlap with the source's band [{lo_avail:g}, {hi_avail:g}] cycles/m",
        )
    n_bands = max(1, round(math.log2(hi / lo)))
    edges = np.geomspace(lo, hi, n_bands + 1)
    p = np.asarray(band_power(edges[:-1], edges[1:]), dtype=float)
    q = 1.0 - w
    a, b = edges[:-1], edges[1:]
    unit = (
        n0 * (np.log(b / n0) - np.log(a / n0))
        if abs(q) < 1e-12
        else n0 * ((b / n0) ** q - (a / n0) ** q) / q
    )
    ok = p > 0
    if not np.any(ok):
        raise road_error("source", "<PSD>", "has no power in the fitted band")
    gd_n0 = float(np.exp(np.mean(np.log(p[ok] / unit[ok]))))
    return ClassEstimate(_class_of(gd_n0), gd_n0, w, n0, float(lo), float(hi))
