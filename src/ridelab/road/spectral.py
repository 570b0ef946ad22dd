"""Spectral road descriptions: one-sided spatial PSDs ``Gd(n)`` in m³, n in cycles/m.

Every road here is band-limited: ``psd(n)`` is the formula inside ``[n_min, n_max]`` (cycles/m,
both ends included) and exactly zero outside. ``variance()`` is ``∫ Gd dn`` over that band, in m²,
computed in closed form (no quadrature). ``temporal_psd(f, speed)`` is the one-sided PSD per Hz
``G(f) = Gd(f/v)/v`` seen by a wheel at constant speed ``v``, in m²/Hz.

Conventions: SI units; one-sided PSDs so that the integral from 0 to ∞ is the
variance; spatial frequency ``n`` in cycles/m (not rad/m: ``Gd(Ω) = Gd(n)/(2π)``, ``Ω = 2πn``).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ridelab.road._validate import as_float_array, finite, positive, road_error

__all__ = [
    "SpectralRoad",
    "ISO8608Road",
    "TwoSlopeRoad",
    "TabulatedRoad",
    "iso8608",
    "two_slope",
    "tabulated",
    "ISO8608_CLASSES",
    "TWO_SLOPE_CLASSES",
    "DEFAULT_N_MIN",
    "DEFAULT_N_MAX",
]

#: Default spatial band of ISO 8608 / GB/T 7031 (seed 003 eq 31), cycles/m.
DEFAULT_N_MIN = 0.011
DEFAULT_N_MAX = 2.83

_LETTERS = "ABCDEFGH"

#: ISO 8608 classes: letter -> (lower bound, geometric mean, upper bound) of Gd(n0 = 0.1), m³.
#: Class A has no lower bound and class H no upper bound (``nan``).
ISO8608_CLASSES: dict[str, tuple[float, float, float]] = {
    c: (
        16e-6 * 4**k / 2 if k > 0 else math.nan,
        16e-6 * 4**k,
        16e-6 * 4**k * 2 if k < 7 else math.nan,
    )
    for k, c in enumerate(_LETTERS)
}

#: Two-slope classes (Wong's reproduction of the ISO draft, seed 001): letter -> (lower, geometric
#: mean, upper) of Sg(Ω0 = 1/(2π) cycles/m), m³. A has no lower bound, H no upper bound; H's mean
#: (65536e-6 m³) extends the ×4 pattern of the table, which prints only "> 32768e-6".
TWO_SLOPE_CLASSES: dict[str, tuple[float, float, float]] = {
    c: (
        4e-6 * 4**k / 2 if k > 0 else math.nan,
        4e-6 * 4**k,
        4e-6 * 4**k * 2 if k < 7 else math.nan,
    )
    for k, c in enumerate(_LETTERS)
}

Bound = Literal["mean", "lower", "upper"]


def _power_law_integral(g_ref: float, n_ref: float, w: float, a, b):
    """``∫_a^b g_ref (n/n_ref)^(-w) dn`` (vectorized over a, b > 0), in m²."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    q = 1.0 - w
    la = np.log(a / n_ref)
    lb = np.log(b / n_ref)
    if abs(q) < 1e-12:
        return g_ref * n_ref * (lb - la)
    return g_ref * n_ref * (np.exp(q * lb) - np.exp(q * la)) / q


class SpectralRoad(ABC):
    """Abstract band-limited spectral road (one-sided spatial PSD ``Gd(n)``, m³).

    Subclasses are frozen dataclasses with fields ``n_min`` and ``n_max`` (cycles/m) and
    implement only ``_gd`` (the PSD formula inside the band) and ``_cumulative`` (its exact
    antiderivative). Everything else is defined here once.
    """

    n_min: float
    n_max: float

    @abstractmethod
    def _gd(self, n: np.ndarray) -> np.ndarray:
        """PSD formula for ``n`` inside the band, m³."""

    @abstractmethod
    def _integral(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Exact ``∫_a^b Gd dn`` for ``n_min <= a <= b <= n_max``, m²."""

    def psd(self, n) -> np.ndarray:
        """One-sided spatial PSD.

        Parameters
        ----------
        n : array_like
            Spatial frequency, cycles/m (≥ 0).

        Returns
        -------
        numpy.ndarray
            ``Gd(n)`` in m³ (m² per cycle/m), same shape as ``n``; exactly 0 outside
            ``[n_min, n_max]``.
        """
        n = np.asarray(n, dtype=float)
        inside = (n >= self.n_min) & (n <= self.n_max)
        out = np.zeros(n.shape)
        if np.any(inside):
            out[inside] = self._gd(n[inside])
        return out

    def temporal_psd(self, f, speed: float) -> np.ndarray:
        """One-sided temporal PSD seen at constant speed.

        Parameters
        ----------
        f : array_like
            Frequency, Hz (≥ 0).
        speed : float
            Vehicle speed, m/s (> 0).

        Returns
        -------
        numpy.ndarray
            ``G(f) = Gd(f/v)/v`` in m²/Hz, one-sided; zero outside ``[n_min·v, n_max·v]`` Hz.
        """
        v = positive("speed", speed, "m/s")
        return self.psd(np.asarray(f, dtype=float) / v) / v

    def integral(self, a, b) -> np.ndarray | float:
        """``∫_a^b Gd(n) dn`` over the part of ``[a, b]`` inside the band, m² (vectorized; a
        float for scalar bounds)."""
        a = np.clip(np.asarray(a, dtype=float), self.n_min, self.n_max)
        b = np.clip(np.asarray(b, dtype=float), self.n_min, self.n_max)
        lo = np.minimum(a, b)
        hi = np.maximum(a, b)
        res = np.sign(b - a) * self._integral(lo, hi)
        return res if np.ndim(res) else float(res)

    def variance(self) -> float:
        """Variance of the elevation, ``∫ Gd dn`` over ``[n_min, n_max]``, m² (closed form)."""
        return float(self._integral(np.asarray(self.n_min), np.asarray(self.n_max)))

    def rms(self) -> float:
        """RMS elevation over the band, m."""
        return math.sqrt(self.variance())

    def _check_band(self) -> None:
        n_min = positive("n_min", self.n_min, "cycles/m")
        n_max = positive("n_max", self.n_max, "cycles/m")
        if not n_max > n_min:
            raise road_error("n_max", self.n_max, f"must be > n_min = {self.n_min!r} cycles/m")
        object.__setattr__(self, "n_min", n_min)
        object.__setattr__(self, "n_max", n_max)


def _class_value(table: dict, road_class: str, bound: str, what: str) -> float:
    if not isinstance(road_class, str) or road_class.upper() not in table:
        raise road_error("road_class", road_class, f"must be one of {', '.join(table)}")
    if bound not in ("mean", "lower", "upper"):
        raise road_error("bound", bound, "must be 'mean', 'lower' or 'upper'")
    lo, mean, hi = table[road_class.upper()]
    value = {"lower": lo, "mean": mean, "upper": hi}[bound]
    if math.isnan(value):
        raise road_error(
            "bound", bound, f"class {road_class.upper()} has no {bound} bound of {what}"
        )
    return value


@dataclass(frozen=True, repr=False)
class ISO8608Road(SpectralRoad):
    """ISO 8608 road: ``Gd(n) = gd_n0·(n/n0)^(-w)`` in ``[n_min, n_max]``, zero outside.

    Parameters
    ----------
    gd_n0 : float
        ``Gd(n0)``, m³ (> 0).
    w : float
        Waviness exponent, dimensionless (ISO: 2).
    n0 : float
        Reference spatial frequency, cycles/m (ISO: 0.1).
    n_min, n_max : float
        Spatial band, cycles/m (default 0.011–2.83).
    road_class : str or None
        Class letter A–H the value was taken from, for the repr only.
    bound : {"mean", "lower", "upper"}
        Which class value was taken, for the repr only.
    """

    gd_n0: float
    w: float = 2.0
    n0: float = 0.1
    n_min: float = DEFAULT_N_MIN
    n_max: float = DEFAULT_N_MAX
    road_class: str | None = None
    bound: str = "mean"

    def __post_init__(self) -> None:
        object.__setattr__(self, "gd_n0", positive("gd_n0", self.gd_n0, "m^3"))
        object.__setattr__(self, "w", finite("w", self.w))
        object.__setattr__(self, "n0", positive("n0", self.n0, "cycles/m"))
        self._check_band()

    def _gd(self, n):
        return self.gd_n0 * (n / self.n0) ** (-self.w)

    def _integral(self, a, b):
        return _power_law_integral(self.gd_n0, self.n0, self.w, a, b)

    def __repr__(self) -> str:
        cls = f"class {self.road_class} ({self.bound}), " if self.road_class else ""
        return (
            f"ISO8608Road({cls}Gd(n0={self.n0:g} cycles/m) = {self.gd_n0:.6g} m^3, "
            f"w = {self.w:g}, band {self.n_min:g}-{self.n_max:g} cycles/m, "
            f"rms = {1e3 * self.rms():.4g} mm)"
        )


def iso8608(
    road_class: str | None = None,
    *,
    gd_n0: float | None = None,
    w: float = 2.0,
    bound: Bound = "mean",
    n0: float = 0.1,
    n_min: float = DEFAULT_N_MIN,
    n_max: float = DEFAULT_N_MAX,
) -> ISO8608Road:
    """ISO 8608 road by class letter or by ``Gd(n0)``.

    Parameters
    ----------
    road_class : str, optional
        Class letter ``"A"`` … ``"H"`` (case-insensitive). Give either this or ``gd_n0``.
    gd_n0 : float, optional
        ``Gd(n0)`` in m³.
    w : float
        Waviness, dimensionless (default 2).
    bound : {"mean", "lower", "upper"}
        Which value of the class to use: geometric mean (default) or class bound
        (A has no lower, H no upper bound).
    n0 : float
        Reference spatial frequency, cycles/m (default 0.1).
    n_min, n_max : float
        Spatial band, cycles/m (default 0.011–2.83).

    Returns
    -------
    ISO8608Road

    Raises
    ------
    ridelab.errors.RoadError
        Unknown class, unknown bound, or neither / both of ``road_class`` and ``gd_n0``.

    Notes
    -----
    Class geometric means of ``Gd(0.1)``: A 16e-6, B 64e-6, C 256e-6, … H 262144e-6 m³ (×4 per
    class); the bounds are half and double the mean (ISO 8608 Table 1).

    Examples
    --------
    >>> iso8608("C").gd_n0
    0.000256
    >>> iso8608("C", bound="upper").gd_n0
    0.000512
    """
    if (road_class is None) == (gd_n0 is None):
        raise road_error(
            "road_class", road_class, "give exactly one of road_class (A-H) and gd_n0 (m^3)"
        )
    if road_class is not None:
        gd_n0 = _class_value(ISO8608_CLASSES, road_class, bound, "Gd(n0)")
        road_class = road_class.upper()
    assert gd_n0 is not None  # given, or looked up from the class
    return ISO8608Road(
        gd_n0=gd_n0, w=w, n0=n0, n_min=n_min, n_max=n_max, road_class=road_class, bound=bound
    )


@dataclass(frozen=True, repr=False)
class TwoSlopeRoad(SpectralRoad):
    """Two-slope road PSD (Dodds & Robson; seed 001), zero outside ``[n_min, n_max]``.

    ``Gd(n) = sg0·(n/n_ref)^(-w1)`` for ``n <= n_ref`` and ``sg0·(n/n_ref)^(-w2)`` above.

    Parameters
    ----------
    sg0 : float
        ``Sg(Ω0)``, the PSD at ``n_ref``, m³ (> 0).
    w1, w2 : float
        Exponents below / above ``n_ref`` (seed 001's N1 = 2, N2 = 1.5), dimensionless.
    n_ref : float
        Break frequency Ω0, cycles/m (seed 001: 1/(2π)).
    n_min, n_max : float
        Spatial band, cycles/m (default 0.011–2.83).
    road_class, bound : str
        Where ``sg0`` came from, for the repr only.
    """

    sg0: float
    w1: float = 2.0
    w2: float = 1.5
    n_ref: float = 1.0 / (2.0 * math.pi)
    n_min: float = DEFAULT_N_MIN
    n_max: float = DEFAULT_N_MAX
    road_class: str | None = None
    bound: str = "mean"

    def __post_init__(self) -> None:
        object.__setattr__(self, "sg0", positive("sg0", self.sg0, "m^3"))
        object.__setattr__(self, "w1", finite("w1", self.w1))
        object.__setattr__(self, "w2", finite("w2", self.w2))
        object.__setattr__(self, "n_ref", positive("n_ref", self.n_ref, "cycles/m"))
        self._check_band()

    def _gd(self, n):
        w = np.where(n <= self.n_ref, self.w1, self.w2)
        return self.sg0 * (n / self.n_ref) ** (-w)

    def _integral(self, a, b):
        r = self.n_ref
        low = _power_law_integral(self.sg0, r, self.w1, np.minimum(a, r), np.minimum(b, r))
        high = _power_law_integral(self.sg0, r, self.w2, np.maximum(a, r), np.maximum(b, r))
        return low + high

    def __repr__(self) -> str:
        cls = f"class {self.road_class} ({self.bound}), " if self.road_class else ""
        return (
            f"TwoSlopeRoad({cls}Sg(n_ref={self.n_ref:.4g} cycles/m) = {self.sg0:.6g} m^3, "
            f"w1 = {self.w1:g}, w2 = {self.w2:g}, band {self.n_min:g}-{self.n_max:g} cycles/m, "
            f"rms = {1e3 * self.rms():.4g} mm)"
        )


def two_slope(
    road_class: str | None = None,
    *,
    sg0: float | None = None,
    w1: float = 2.0,
    w2: float = 1.5,
    n_ref: float = 1.0 / (2.0 * math.pi),
    bound: Bound = "mean",
    n_min: float = DEFAULT_N_MIN,
    n_max: float = DEFAULT_N_MAX,
) -> TwoSlopeRoad:
    """Two-slope road of seed 001 by class letter or by ``Sg(Ω0)``.

    Parameters
    ----------
    road_class : str, optional
        Class letter A–H of the two-slope table (Wong, *Theory of Ground Vehicles*). Give
        this or ``sg0``.
    sg0 : float, optional
        ``Sg(Ω0)`` in m³.
    w1, w2 : float
        Exponents N1 (below Ω0, default 2) and N2 (above, default 1.5), dimensionless.
    n_ref : float
        Ω0, cycles/m (default 1/(2π)).
    bound : {"mean", "lower", "upper"}
        Which class value to use (A has no lower, H no upper bound).
    n_min, n_max : float
        Spatial band, cycles/m (default 0.011–2.83).

    Returns
    -------
    TwoSlopeRoad

    Notes
    -----
    The class values are **not** ISO 8608 ``Gd(0.1)`` values: class B spans 8e-6–32e-6 m³
    (mean 16e-6), the lower bound being seed 001's ``8e-6·(2πΩ)^-2``. Convert with the formula
    ``Sg(1/2π) = Gd(0.1)·(1/(2π·0.1))^-2 = 0.3948·Gd(0.1)`` only.

    Examples
    --------
    >>> two_slope("B", bound="lower").sg0
    8e-06
    """
    if (road_class is None) == (sg0 is None):
        raise road_error("road_class", road_class, "give exactly one of road_class (A-H) and sg0")
    if road_class is not None:
        sg0 = _class_value(TWO_SLOPE_CLASSES, road_class, bound, "Sg(Omega0)")
        road_class = road_class.upper()
    assert sg0 is not None  # given, or looked up from the class
    return TwoSlopeRoad(
        sg0=sg0,
        w1=w1,
        w2=w2,
        n_ref=n_ref,
        n_min=n_min,
        n_max=n_max,
        road_class=road_class,
        bound=bound,
    )


@dataclass(frozen=True, repr=False, eq=False)
class TabulatedRoad(SpectralRoad):
    """Road PSD given as a table ``(n, gd)``, interpolated, zero outside ``[n_min, n_max]``.

    Parameters
    ----------
    n : numpy.ndarray
        Spatial frequencies, cycles/m, strictly increasing, > 0.
    gd : numpy.ndarray
        ``Gd(n)``, m³, ≥ 0 (> 0 for ``"loglog"``).
    interpolation : {"loglog", "linear"}
        Straight lines in log-log axes (piecewise power law, default) or linear axes. The
        variance is the exact integral of the interpolant.
    n_min, n_max : float
        Band, cycles/m; must lie within ``[n[0], n[-1]]``.
    source : str
        Free text shown in the repr (e.g. the CSV file it was estimated from).
    """

    n: np.ndarray
    gd: np.ndarray
    interpolation: str = "loglog"
    n_min: float = math.nan
    n_max: float = math.nan
    source: str = ""

    def __post_init__(self) -> None:
        n = as_float_array("n", self.n)
        gd = as_float_array("gd", self.gd)
        if n.shape != gd.shape:
            raise road_error("gd", f"<array of shape {gd.shape}>", f"must have n's shape {n.shape}")
        if n.size < 2:
            raise road_error("n", n.tolist(), "needs at least 2 points")
        if n[0] <= 0:
            raise road_error("n[0]", float(n[0]), "must be > 0 cycles/m")
        if np.any(np.diff(n) <= 0):
            i = int(np.flatnonzero(np.diff(n) <= 0)[0])
            raise road_error(
                f"n[{i + 1}]", float(n[i + 1]), f"must be > n[{i}] = {n[i]!r} (strictly increasing)"
            )
        if self.interpolation not in ("loglog", "linear"):
            raise road_error("interpolation", self.interpolation, "must be 'loglog' or 'linear'")
        if self.interpolation == "loglog" and np.any(gd <= 0):
            i = int(np.flatnonzero(gd <= 0)[0])
            raise road_error(f"gd[{i}]", float(gd[i]), "must be > 0 m^3 for loglog interpolation")
        if np.any(gd < 0):
            i = int(np.flatnonzero(gd < 0)[0])
            raise road_error(f"gd[{i}]", float(gd[i]), "must be >= 0 m^3")
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "gd", gd)
        for name, default in (("n_min", n[0]), ("n_max", n[-1])):
            v = getattr(self, name)
            object.__setattr__(self, name, float(default) if math.isnan(v) else v)
        self._check_band()
        if self.n_min < n[0] or self.n_max > n[-1]:
            raise road_error(
                "n_min, n_max",
                (self.n_min, self.n_max),
                f"must lie within the table [{n[0]!r}, {n[-1]!r}] cycles/m",
            )
        # exact cumulative integral of the interpolant at the nodes
        seg = self._segment(np.arange(n.size - 1), n[1:])
        object.__setattr__(self, "_cum", np.concatenate([[0.0], np.cumsum(seg)]))

    def _slope(self, i):
        n, gd = self.n, self.gd
        if self.interpolation == "loglog":
            return np.log(gd[i + 1] / gd[i]) / np.log(n[i + 1] / n[i])
        return (gd[i + 1] - gd[i]) / (n[i + 1] - n[i])

    def _segment(self, i, x):
        """∫ from n[i] to x of the interpolant on segment i."""
        a, g, p = self.n[i], self.gd[i], self._slope(i)
        if self.interpolation == "linear":
            return g * (x - a) + 0.5 * p * (x - a) ** 2
        q = p + 1.0
        lx = np.log(x / a)
        small = np.abs(q) < 1e-12
        qs = np.where(small, 1.0, q)
        return g * a * np.where(small, lx, np.expm1(qs * lx) / qs)

    def _index(self, x):
        return np.clip(np.searchsorted(self.n, x, side="right") - 1, 0, self.n.size - 2)

    def _gd(self, n):
        i = self._index(n)
        if self.interpolation == "linear":
            return self.gd[i] + self._slope(i) * (n - self.n[i])
        return self.gd[i] * (n / self.n[i]) ** self._slope(i)

    def _cumulative(self, x):
        i = self._index(x)
        # _cum: set in __post_init__ through object.__setattr__ (frozen), not a field
        return self._cum[i] + self._segment(i, x)  # type: ignore[attr-defined]

    def _integral(self, a, b):
        return self._cumulative(b) - self._cumulative(a)

    def __repr__(self) -> str:
        src = f", from {self.source}" if self.source else ""
        return (
            f"TabulatedRoad({self.n.size} points, {self.interpolation}, band "
            f"{self.n_min:g}-{self.n_max:g} cycles/m, rms = {1e3 * self.rms():.4g} mm{src})"
        )


def tabulated(
    n,
    gd,
    *,
    interpolation: Literal["loglog", "linear"] = "loglog",
    n_min: float | None = None,
    n_max: float | None = None,
    source: str = "",
) -> TabulatedRoad:
    """Road from a PSD table.

    Parameters
    ----------
    n : array_like
        Spatial frequencies, cycles/m, strictly increasing, > 0.
    gd : array_like
        One-sided ``Gd(n)``, m³.
    interpolation : {"loglog", "linear"}
        Interpolation between table points (default log-log, i.e. piecewise power law).
    n_min, n_max : float, optional
        Band, cycles/m (default: the table's ends).
    source : str
        Description shown in the repr.

    Returns
    -------
    TabulatedRoad

    Examples
    --------
    >>> road = tabulated([0.01, 0.1, 1.0], [2.56e-2, 2.56e-4, 2.56e-6])
    >>> float(road.psd(0.1))
    0.000256
    """
    return TabulatedRoad(
        n=n,
        gd=gd,
        interpolation=interpolation,
        n_min=math.nan if n_min is None else n_min,
        n_max=math.nan if n_max is None else n_max,
        source=source,
    )
