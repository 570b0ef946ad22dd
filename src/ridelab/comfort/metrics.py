"""Comfort and road-holding metrics: ISO 2631-1 a_w, VDV, MTVV, crest factor, comfort category,
RMS, peak-to-peak, dynamic load ratio, seed 003's indices and the Gaussian lift-off probability.

Conventions: SI units, frequencies in Hz, one-sided PSDs per Hz (``∫ G df`` is the
variance), time along axis 0 of every time history.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ridelab.comfort._validate import (
    _short,
    frequency_grid,
    positive_scalar,
    real_array,
    signal_array,
)
from ridelab.comfort.weightings import Weighting, asymptotic_wd, asymptotic_wk, weighting
from ridelab.errors import ParameterTypeError, parameter_error

__all__ = [
    "STANDARD_GRAVITY",
    "COMFORT_BANDS",
    "weighted_rms_from_psd",
    "weighted_rms",
    "vdv",
    "mtvv",
    "crest_factor",
    "comfort_category",
    "comfort_categories",
    "rms",
    "peak_to_peak",
    "dynamic_load_ratio",
    "ride_comfort_index",
    "drive_safety_index",
    "liftoff_probability",
]

#: Standard acceleration of gravity (m/s²).
STANDARD_GRAVITY = 9.80665

#: ISO 2631-1:1997 Annex C.2.3 reactions to comfort: (label, lower, upper) in m/s².
#: The printed ranges overlap; see :func:`comfort_category` for the rule applied.
COMFORT_BANDS: tuple[tuple[str, float, float], ...] = (
    ("not uncomfortable", 0.0, 0.315),
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
    ("extremely uncomfortable", 2.0, math.inf),
)

_ASYMPTOTIC = {
    "asymptotic": asymptotic_wk,
    "asymptotic_wk": asymptotic_wk,
    "asymptotic_wd": asymptotic_wd,
}


def _magnitude_function(spec: Any) -> Callable[[np.ndarray], np.ndarray] | None:
    """|W(f)| as a callable for a weighting spec (name, 'asymptotic...', Weighting or None)."""
    if spec is None:
        return None
    if isinstance(spec, str) and spec.casefold() in _ASYMPTOTIC:
        return _ASYMPTOTIC[spec.casefold()]
    return weighting(spec).magnitude


def _weighted(signal: Any, fs: float, spec: str | Weighting | None) -> np.ndarray:
    x = signal_array("signal", signal)
    fs = positive_scalar("fs", fs, "Hz")
    if spec is None:
        return x
    if isinstance(spec, str) and spec.casefold() in _ASYMPTOTIC:
        raise parameter_error(
            "weighting",
            spec,
            "the asymptotic weighting has no phase and applies to PSDs only; "
            "use an ISO name such as 'Wk' for time histories",
        )
    return weighting(spec).apply(x, fs)


# ----------------------------------------------------------------------------- frequency domain
def weighted_rms_from_psd(
    f: Any,
    psd: Any,
    weighting: str | Weighting | None = "Wk",
    band: tuple[float, float] | None = (0.5, 80.0),
) -> np.ndarray | float:
    """Frequency-weighted RMS ``a_w = [∫ |W(f)|² G(f) df]^{1/2}`` from a PSD.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequency grid (Hz), strictly increasing, ≥ 0.
    psd : array_like, shape (n_f, ...)
        One-sided auto-PSD per Hz of an acceleration ((m/s²)²/Hz), frequency along axis 0;
        real and ≥ 0. Further axes (several outputs) are evaluated independently.
    weighting : str, Weighting or None, default "Wk"
        An ISO 2631-1 weighting name (see :func:`~ridelab.comfort.weighting`), a
        :class:`~ridelab.comfort.Weighting`, ``"asymptotic"`` (= ``"asymptotic_wk"``, seed 000
        eq. 29), ``"asymptotic_wd"``, or ``None`` for the unweighted RMS.
    band : (float, float) or None, default (0.5, 80.0)
        Integration band (Hz). ``None`` integrates over the whole grid.

    Returns
    -------
    float or numpy.ndarray
        a_w (m/s²); a float for a 1-D `psd`, else an array of shape ``psd.shape[1:]``.

    Raises
    ------
    ParameterError
        On a bad grid, shape mismatch, negative or non-finite PSD, a band that is not
        ``0 ≤ lo < hi`` or does not overlap the grid, or an unknown weighting name.

    Notes
    -----
    ISO 2631-1:1997 clause 6.4.2 (eq. 4: ``a_w = [Σ (W_i a_i)²]^{1/2}``, here in its continuous
    form) and seed 000 eq. (28). The integral is the trapezoidal rule on the given grid,
    restricted to the band: where a band edge falls between grid points, ``G`` is linearly
    interpolated there and ``|W|`` evaluated exactly, so the edge point joins the grid. ``G`` is
    taken as zero outside the grid (a band wider than the grid integrates only the overlap).
    """
    f = frequency_grid("f", f)
    G = real_array("psd", psd, min_ndim=1)
    if G.shape[0] != f.size:
        raise parameter_error(
            "psd",
            f"array of shape {G.shape}",
            f"must have len(f) = {f.size} entries along axis 0 (frequency first)",
        )
    if np.any(G < 0.0):
        i = int(np.flatnonzero(G.reshape(G.shape[0], -1).min(axis=1) < 0.0)[0])
        raise parameter_error(
            "psd", f"array with psd[{i}] min {G[i].min()!r}", "must be >= 0 (an auto-PSD)"
        )
    mag = _magnitude_function(weighting)

    if band is None:
        lo, hi = float(f[0]), float(f[-1])
    else:
        try:
            lo, hi = (float(b) for b in band)
        except (TypeError, ValueError):
            raise ParameterTypeError(
                f"band = {band!r}: must be a pair (lo, hi) of frequencies in Hz, or None"
            ) from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo < 0.0 or lo >= hi:
            raise parameter_error("band", band, "must satisfy 0 <= lo < hi, finite (Hz)")
        if lo >= f[-1] or hi <= f[0]:
            raise parameter_error(
                "band", band, f"does not overlap the frequency grid [{f[0]!r}, {f[-1]!r}] Hz"
            )
        lo, hi = max(lo, float(f[0])), min(hi, float(f[-1]))

    inside = (f > lo) & (f < hi)
    ff = np.concatenate(([lo], f[inside], [hi]))
    flat = G.reshape(G.shape[0], -1)
    edges = np.stack([_interp_rows(f, flat, lo), _interp_rows(f, flat, hi)])
    gg = np.concatenate((edges[:1], flat[inside], edges[1:]), axis=0)
    if mag is not None:
        gg = gg * (mag(ff) ** 2)[:, None]
    var = np.trapezoid(gg, ff, axis=0)
    out = np.sqrt(var).reshape(G.shape[1:])
    return float(out) if out.ndim == 0 else out


def _interp_rows(f: np.ndarray, flat: np.ndarray, x: float) -> np.ndarray:
    """Linearly interpolate the columns of `flat` (rows on grid `f`) at ``f[0] <= x <= f[-1]``."""
    j = int(np.clip(np.searchsorted(f, x, side="right") - 1, 0, f.size - 2))
    t = (x - f[j]) / (f[j + 1] - f[j])
    return (1.0 - t) * flat[j] + t * flat[j + 1]


# ---------------------------------------------------------------------------------- time domain
def _scalar_or_array(a: np.ndarray) -> np.ndarray | float:
    return float(a) if a.ndim == 0 else a


def rms(signal: Any) -> np.ndarray | float:
    """Root-mean-square ``[mean(x²)]^{1/2}`` along axis 0 (time), in the unit of `signal`.

    Parameters
    ----------
    signal : array_like
        Time history in any unit, time along axis 0.

    Notes
    -----
    Unweighted RMS; ISO 2631-1:1997 clause 6.1, eq. (1) when `signal` is already weighted.
    """
    x = signal_array("signal", signal)
    return _scalar_or_array(np.sqrt(np.mean(x * x, axis=0)))


def peak_to_peak(signal: Any) -> np.ndarray | float:
    """Range ``max(x) − min(x)`` along axis 0 (time), in the unit of `signal`.

    Parameters
    ----------
    signal : array_like
        Time history in any unit, time along axis 0.

    Notes
    -----
    The peak-to-peak values tabulated by seed 004 (body displacement, acceleration, suspension
    working space).
    """
    x = signal_array("signal", signal)
    return _scalar_or_array(np.max(x, axis=0) - np.min(x, axis=0))


def weighted_rms(
    signal: Any, fs: float, weighting: str | Weighting | None = "Wk"
) -> np.ndarray | float:
    """Frequency-weighted RMS acceleration a_w of a time history.

    Parameters
    ----------
    signal : array_like
        Acceleration (m/s²), time along axis 0.
    fs : float
        Sampling rate (Hz), > 0.
    weighting : str, Weighting or None, default "Wk"
        ISO 2631-1 weighting (see :func:`~ridelab.comfort.weighting`), or ``None``.

    Returns
    -------
    float or numpy.ndarray
        a_w (m/s²), one per column.

    Notes
    -----
    ISO 2631-1:1997 clause 6.1, eq. (1): ``a_w = [(1/T) ∫ a_w²(t) dt]^{1/2}`` over the whole
    record, the weighting applied by :meth:`Weighting.apply` (causal, starting at rest; the
    filter transient is included, so discard the start yourself for short records).
    """
    return rms(_weighted(signal, fs, weighting))


def vdv(signal: Any, fs: float, weighting: str | Weighting | None = "Wk") -> np.ndarray | float:
    """Fourth-power vibration dose value ``VDV = [∫ a_w⁴(t) dt]^{1/4}``.

    Parameters
    ----------
    signal : array_like
        Acceleration (m/s²), time along axis 0.
    fs : float
        Sampling rate (Hz), > 0.
    weighting : str, Weighting or None, default "Wk"
        ISO 2631-1 weighting applied first, or ``None`` if `signal` is already weighted.

    Returns
    -------
    float or numpy.ndarray
        VDV (m/s^1.75).

    Notes
    -----
    ISO 2631-1:1997 clause 6.3.2, eq. (5). The integral is the rectangle sum ``Σ a⁴ / fs`` over
    the record. For a steady sine of amplitude A and weighted modulus ``|W|`` over a duration T
    (whole periods), ``VDV = (3T/8)^{1/4}·A·|W|``.
    """
    a = _weighted(signal, fs, weighting)
    return _scalar_or_array((np.sum(a**4, axis=0) / float(fs)) ** 0.25)


def mtvv(
    signal: Any,
    fs: float,
    weighting: str | Weighting | None = "Wk",
    window: float = 1.0,
) -> np.ndarray | float:
    """Maximum transient vibration value: the largest running RMS of the weighted signal.

    Parameters
    ----------
    signal : array_like
        Acceleration (m/s²), time along axis 0.
    fs : float
        Sampling rate (Hz), > 0.
    weighting : str, Weighting or None, default "Wk"
        ISO 2631-1 weighting applied first, or ``None``.
    window : float, default 1.0
        Integration time τ (s); the standard recommends 1 s.

    Returns
    -------
    float or numpy.ndarray
        MTVV (m/s²).

    Raises
    ------
    ParameterError
        If `window` is not > 0 or the record is shorter than one window.

    Notes
    -----
    ISO 2631-1:1997 clause 6.3.1, eqs. (2)–(3): ``a_w(t0) = [(1/τ) ∫_{t0−τ}^{t0} a_w²(t) dt]^{1/2}``
    (linear integration), ``MTVV = max a_w(t0)``. The window holds ``round(τ·fs)`` samples and
    only full windows inside the record are used (none reaches before the start). For
    stationary signals MTVV ≥ a_w; for a signal whose energy sits in isolated spots further
    apart than τ it can be smaller.
    """
    a = _weighted(signal, fs, weighting)
    window = positive_scalar("window", window, "s")
    n = int(round(window * float(fs)))
    if n < 1:
        raise parameter_error(
            "window", window, f"must span at least one sample (1/fs = {1 / fs} s)"
        )
    if n > a.shape[0]:
        raise parameter_error(
            "window",
            window,
            f"must not exceed the record length {a.shape[0] / fs!r} s ({a.shape[0]} samples)",
        )
    c = np.cumsum(a * a, axis=0)
    c = np.concatenate([np.zeros((1,) + a.shape[1:]), c], axis=0)
    ms = (c[n:] - c[:-n]) / n
    return _scalar_or_array(np.sqrt(np.max(np.maximum(ms, 0.0), axis=0)))


def crest_factor(
    signal: Any, fs: float, weighting: str | Weighting | None = "Wk"
) -> np.ndarray | float:
    """Crest factor: peak modulus of the weighted acceleration over its RMS (-).

    Parameters
    ----------
    signal : array_like
        Acceleration (m/s²), time along axis 0.
    fs : float
        Sampling rate (Hz), > 0.
    weighting : str, Weighting or None, default "Wk"
        ISO 2631-1 weighting applied first, or ``None``.

    Returns
    -------
    float or numpy.ndarray
        max|a_w(t)| / a_w,rms (-). A zero signal raises rather than returning NaN.

    Notes
    -----
    ISO 2631-1:1997 clause 6.2.1; the basic (RMS) method is adequate for crest factors ≤ 9
    (clause 6.2.1), above which VDV or MTVV should be reported too (clause 6.3).
    """
    a = _weighted(signal, fs, weighting)
    r = np.sqrt(np.mean(a * a, axis=0))
    if np.any(r == 0.0):
        raise parameter_error("signal", "all-zero record", "must have a non-zero weighted RMS")
    return _scalar_or_array(np.max(np.abs(a), axis=0) / r)


def _nonnegative_scalar(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterTypeError(f"{name} = {value!r}: must be a real number (m/s²)")
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise parameter_error(name, value, "must be finite and >= 0 (m/s²)")
    return v


def comfort_category(a_w: float) -> str:
    """Likely reaction to an overall vibration total value, ISO 2631-1 Annex C.

    Parameters
    ----------
    a_w : float
        Weighted RMS acceleration (or vibration total value) (m/s²), ≥ 0.

    Returns
    -------
    str
        One of the labels of :data:`COMFORT_BANDS`.

    Notes
    -----
    ISO 2631-1:1997 Annex C.2.3 prints overlapping ranges: < 0.315 not uncomfortable;
    0.315–0.63 a little; 0.5–1 fairly; 0.8–1.6 uncomfortable; 1.25–2.5 very; > 2 extremely
    uncomfortable. Rule applied here: **a category starts at its own lower limit**, so in an
    overlap the more severe category wins and each limit belongs to the category it starts:
    [0, 0.315) not, [0.315, 0.5) a little, [0.5, 0.8) fairly, [0.8, 1.25) uncomfortable,
    [1.25, 2) very, [2, ∞) extremely uncomfortable. This errs on the side of reporting
    discomfort. :func:`comfort_categories` lists every printed range that contains `a_w`.

    Examples
    --------
    >>> from ridelab.comfort import comfort_category
    >>> comfort_category(0.6)
    'fairly uncomfortable'
    """
    v = _nonnegative_scalar("a_w", a_w)
    label = COMFORT_BANDS[0][0]
    for name, lower, _ in COMFORT_BANDS:
        if v >= lower:
            label = name
    return label


def comfort_categories(a_w: float) -> tuple[str, ...]:
    """Every ISO 2631-1 Annex C range containing `a_w` (m/s²), mildest first.

    Lower limits are inclusive and upper limits exclusive, except the first range, which is
    ``[0, 0.315)``. Inside an overlap two labels are returned; see :func:`comfort_category`.

    Parameters
    ----------
    a_w : float
        Weighted RMS acceleration (or vibration total value) (m/s²), ≥ 0.

    Returns
    -------
    tuple of str
        Labels of :data:`COMFORT_BANDS`, mildest first.
    """
    v = _nonnegative_scalar("a_w", a_w)
    return tuple(name for name, lo, hi in COMFORT_BANDS if lo <= v < hi)


# ------------------------------------------------------------------------------ tyre and indices
def _positive_array(name: str, value: Any, unit: str) -> np.ndarray:
    arr = real_array(name, value)
    if np.any(arr <= 0.0):
        raise parameter_error(name, _short(value), f"must be > 0 ({unit})")
    return arr


def dynamic_load_ratio(dtl: Any, static_load: Any) -> np.ndarray | float:
    """Ratio of the RMS dynamic tyre load to the static load (-).

    Parameters
    ----------
    dtl : array_like
        Dynamic tyre load history (N), time along axis 0 (tyre force minus its static value).
    static_load : float or array_like
        Static tyre load (N), > 0; broadcast against ``dtl.shape[1:]`` (one per wheel).

    Returns
    -------
    float or numpy.ndarray
        ``rms(dtl) / static_load`` (-).
    """
    r = np.asarray(rms(dtl))
    s = _positive_array("static_load", static_load, "N")
    return _scalar_or_array(np.asarray(r / s))


def ride_comfort_index(acceleration: Any, g: float = STANDARD_GRAVITY) -> np.ndarray | float:
    """Seed 003's ride-comfort index ``[(1/T) ∫ (ü/g)² dt]^{1/2}`` (-).

    Parameters
    ----------
    acceleration : array_like
        Body (or seat) acceleration (m/s²), time along axis 0, uniformly sampled.
    g : float, default 9.80665
        Acceleration of gravity (m/s²).

    Returns
    -------
    float or numpy.ndarray
        The index (-), i.e. the unweighted RMS acceleration in units of g.

    Notes
    -----
    Seed 003 eq. (36); the time mean is the sample mean.
    """
    g = positive_scalar("g", g, "m/s²")
    return _scalar_or_array(np.asarray(rms(acceleration)) / g)


def drive_safety_index(dynamic_load: Any, static_load: Any) -> np.ndarray | float:
    """Seed 003's drive-safety index ``[(1/T) ∫ (F_dyn/F_stat)² dt]^{1/2}`` (-).

    Parameters
    ----------
    dynamic_load : array_like
        Dynamic tyre force ``F_dyn = K_t (u − q)`` (N), time along axis 0 (seed 003 eq. 35).
    static_load : float or array_like
        Static tyre load ``F_stat`` (N), > 0, one per column of `dynamic_load`.

    Returns
    -------
    float or numpy.ndarray
        The index (-). With a constant static load it equals :func:`dynamic_load_ratio`.

    Notes
    -----
    Seed 003 eq. (37). Eq. (38) prints ``F_stat = (M1 + M_i + M2)·g``; the
    physical static load of one wheel is ``(M2·L_other/(L1+L2) + M_i + M1)·g``. The caller
    chooses and passes `static_load`.
    """
    return dynamic_load_ratio(dynamic_load, static_load)


def liftoff_probability(sigma_dtl: Any, static_load: Any) -> np.ndarray | float:
    """Gaussian probability that the tyre leaves the road, ``P(DTL < −F_static)`` (-).

    Parameters
    ----------
    sigma_dtl : float or array_like
        Standard deviation of the dynamic tyre load (N), ≥ 0.
    static_load : float or array_like
        Static tyre load (N), > 0; broadcast against `sigma_dtl`.

    Returns
    -------
    float or numpy.ndarray
        ``Φ(−F_static / σ_DTL)`` (-), with Φ the standard normal CDF; 0 when σ = 0.

    Notes
    -----
    Assumes a zero-mean Gaussian dynamic tyre load (a linear(ized) model under Gaussian road
    input). The tyre can only push, so contact is lost when the dynamic load is below minus
    the static load.
    """
    s = real_array("sigma_dtl", sigma_dtl)
    if np.any(s < 0.0):
        raise parameter_error("sigma_dtl", _short(sigma_dtl), "must be >= 0 (N)")
    f_st = _positive_array("static_load", static_load, "N")
    with np.errstate(divide="ignore"):
        z = np.where(s > 0.0, -f_st / np.where(s > 0.0, s, 1.0), -np.inf)
    from scipy import special

    return _scalar_or_array(np.asarray(special.ndtr(z)))
