"""Regime classification of a forced steady state from its stroboscopic section, its largest
Lyapunov exponent and its spectrum.

The rules (:func:`classify`), in order:

1. **diverged** — the integration failed (non-finite state or beyond the divergence limit).
2. **period-k** — the section repeats after ``k`` periods: with the orbit size ``s_i`` of each
   state (its range over the recorded trajectory, floored at ``1e-6`` of the largest range),
   ``D_k = max_n max_i |P_{n+k,i} − P_{n,i}| / s_i`` over the second half of the recorded
   section is at most ``section_tol``; ``k`` is the smallest such ``k ≤ max_period``.
3. otherwise the largest Lyapunov exponent ``λ`` (1/s) with its confidence interval
   ``[λ_lo, λ_hi]`` decides, measured per forcing period (``λT``) against a zero band
   ``±lle_zero``:

   - ``λ_lo·T > lle_zero`` — **chaotic** (significantly positive);
   - ``λ_hi·T < −lle_zero`` — an attracting periodic orbit that has not settled within
     ``section_tol`` (a slow transient near a bifurcation): **period-k** with the ``k`` of the
     smallest ``D_k``, and a note saying so;
   - ``|λ|·T`` inside the band with its interval — **quasi-periodic** (a torus: ``λ = 0``);
   - the interval straddles an edge of the band (:func:`band_position` ``"straddles"``):
     **undecided** (``straddle="undecided"``, what :func:`ridelab.periodic_response` uses
     once it has lengthened the record as far as ``PeriodicOptions.lle_max_record_periods``
     allows), with a note of what the spectrum suggests; or, with ``straddle="spectrum"``,
     the spectrum decides — discrete lines (the largest ``N_LINES`` lines of the normalized
     state spectrum hold at least ``LINE_FRACTION`` of its power) mean **quasi-periodic**,
     a broadband spectrum **chaotic**.

   Without a Lyapunov exponent (``lyapunov=False``) the spectrum alone separates
   quasi-periodic from chaotic motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridelab.results.regimes import REGIME_CODES, regime_code, regime_name

__all__ = [
    "Classification",
    "classify",
    "orbit_scale",
    "section_distances",
    "line_fraction",
    "band_position",
    "REGIME_CODES",
    "regime_code",
    "regime_name",
    "N_LINES",
    "LINE_FRACTION",
]

#: number of spectral lines of the line-fraction test
N_LINES = 24
#: fraction of the spectral power the largest lines must hold for a discrete (line) spectrum
LINE_FRACTION = 0.9



@dataclass(frozen=True)
class Classification:
    """The regime of one steady state and the evidence behind it.

    Attributes
    ----------
    regime : str
        ``"period-k"``, ``"quasi-periodic"``, ``"chaotic"``, ``"diverged"`` or
        ``"undecided"``.
    period : int
        ``k`` of a period-k orbit, 0 otherwise.
    section_spread : ndarray, shape (max_period,)
        ``D_k`` for ``k = 1 … max_period`` (relative to the orbit size, -); NaN beyond the
        period found.
    line_fraction : float
        Fraction of the normalized state spectrum's power in its largest lines, - (1 for a
        period-k orbit, not computed).
    notes : tuple of str
        What was uncertain (a periodic orbit still settling, an interval on the band edge).
    """

    regime: str
    period: int
    section_spread: np.ndarray
    line_fraction: float
    notes: tuple[str, ...] = ()
    #: where the exponent's interval lies against the zero band (:func:`band_position`;
    #: ``""`` when the section or a missing exponent decided)
    band: str = ""


def band_position(lle_ci: tuple[float, float], period_s: float, lle_zero: float) -> str:
    """Where an exponent's interval ``[λ_lo, λ_hi]`` (1/s) lies against the zero band
    ``|λ·T| <= lle_zero``: ``"above"`` (``λ_lo·T > lle_zero``), ``"below"``
    (``λ_hi·T < −lle_zero``), ``"inside"`` (the whole interval in the band) or
    ``"straddles"`` (it contains an edge of the band: more record, or undecided).

    Examples
    --------
    >>> band_position((0.05, 0.07), 1.0, 0.02), band_position((-0.01, 0.03), 1.0, 0.02)
    ('above', 'straddles')
    """
    lo, hi = lle_ci[0] * period_s, lle_ci[1] * period_s
    if lo > lle_zero:
        return "above"
    if hi < -lle_zero:
        return "below"
    if -lle_zero <= lo and hi <= lle_zero:
        return "inside"
    return "straddles"


def orbit_scale(X: np.ndarray | None = None, *, ranges: np.ndarray | None = None) -> np.ndarray:
    """Orbit size of each state: its range over the trajectory ``X`` (rows = samples) or the
    given ``ranges``, floored at ``1e-6`` of the largest range (and at a tiny absolute
    value)."""
    rng = np.ptp(np.asarray(X, float), axis=0) if ranges is None else np.asarray(ranges, float)
    return np.maximum(rng, max(1e-6 * float(rng.max(initial=0.0)), 1e-300))


def section_distances(P: np.ndarray, scale: np.ndarray, max_period: int,
                      stop_below: float | None = None) -> np.ndarray:  # fmt: skip
    """``D_k`` (module docstring) for ``k = 1 … max_period`` over the second half of the
    section ``P`` (rows = periods); ``inf`` where the section is too short for ``k``. With
    ``stop_below``, the search stops at the first ``D_k <= stop_below`` (NaN beyond it)."""
    n = P.shape[0]
    start = n // 2
    out = np.full(max_period, np.inf)
    Q = P / scale
    for k in range(1, max_period + 1):
        if n - start <= k:
            start = max(0, n - k - 1)
        if n <= k:
            break
        d = np.abs(Q[start + k :] - Q[start : n - k])
        out[k - 1] = float(d.max()) if d.size else np.inf
        if stop_below is not None and out[k - 1] <= stop_below:
            out[k:] = np.nan
            break
    return out


def line_fraction(X: np.ndarray) -> float:
    """Fraction of the power of the normalized state spectrum held by its :data:`N_LINES`
    largest lines (each line with its two neighbour bins, Hann window): close to 1 for
    periodic and quasi-periodic motion, small for broadband (chaotic) motion."""
    X = np.asarray(X, float)
    if X.shape[0] < 8:
        return 1.0
    Xc = X - X.mean(axis=0)
    sd = Xc.std(axis=0)
    keep = sd > 1e-12 * max(float(sd.max(initial=0.0)), 1e-300)
    if not np.any(keep):
        return 1.0
    w = np.hanning(X.shape[0])[:, None]
    spec = np.abs(np.fft.rfft(Xc[:, keep] / sd[keep] * w, axis=0)) ** 2
    p = spec.sum(axis=1)
    p[0] = 0.0
    total = float(p.sum())
    if total <= 0:
        return 1.0
    # local maxima, the largest N_LINES of them, each with its neighbours
    peak = np.flatnonzero((p[1:-1] >= p[:-2]) & (p[1:-1] >= p[2:])) + 1
    peak = peak[np.argsort(p[peak])[::-1][:N_LINES]]
    mask = np.zeros(p.size, bool)
    for i in peak:
        mask[max(i - 2, 0) : i + 3] = True
    return float(p[mask].sum() / total)


def classify(
    sections: np.ndarray,
    trajectory: np.ndarray,
    period_s: float,
    lle: float | None,
    lle_ci: tuple[float, float] | None,
    *,
    max_period: int = 16,
    section_tol: float = 1e-4,
    lle_zero: float = 0.02,
    ranges: np.ndarray | None = None,
    straddle: str = "undecided",
) -> Classification:
    """Classify a steady state (module docstring).

    Parameters
    ----------
    sections : ndarray, shape (n_rec, n_x)
        Stroboscopic section, one row per forcing period.
    trajectory : ndarray, shape (n_t, n_x)
        The recorded trajectory (sets the orbit size and the spectrum).
    period_s : float
        Forcing period T, s.
    lle, lle_ci : float and (float, float), or None
        Largest Lyapunov exponent and its confidence interval, 1/s (None: not computed).
    max_period : int
        Largest k tried.
    section_tol : float
        Largest relative section spread of a period-k orbit, -.
    lle_zero : float
        Half-width of the zero band of ``λT`` (per forcing period), -.
    ranges : ndarray, shape (n_x,), optional
        Each state's range over ``trajectory`` when already known.
    straddle : {"undecided", "spectrum"}
        The regime of an interval that straddles an edge of the zero band: ``"undecided"``,
        or the spectrum's verdict (module docstring).
    """
    scale = orbit_scale(trajectory, ranges=ranges)
    D = section_distances(np.asarray(sections, float), scale, max_period, stop_below=section_tol)
    hits = np.flatnonzero(D <= section_tol)
    if hits.size:
        k = int(hits[0]) + 1
        return Classification(f"period-{k}", k, D, 1.0)  # a periodic signal is all lines
    lf = line_fraction(trajectory)
    notes: list[str] = []
    lines = lf >= LINE_FRACTION
    if lle is None or lle_ci is None or not np.isfinite(lle):
        regime = "quasi-periodic" if lines else "chaotic"
        notes.append("no Lyapunov exponent: classified by the spectrum alone")
        return Classification(regime, 0, D, lf, tuple(notes))
    band = band_position(lle_ci, period_s, lle_zero)
    if band == "above":
        return Classification("chaotic", 0, D, lf, band=band)
    if band == "below":
        k = int(np.nanargmin(D)) + 1
        notes.append(
            f"negative LLE ({lle:.4g} 1/s) but the section has not settled within "
            f"section_tol = {section_tol:g} (spread {D[k - 1]:.2g} at k = {k}): a periodic "
            "orbit still converging; more transient_periods would confirm it"
        )
        return Classification(f"period-{k}", k, D, lf, tuple(notes), band=band)
    if band == "inside":
        regime = "quasi-periodic"
        if not lines:
            notes.append(
                f"LLE within the zero band but a broadband spectrum (line fraction {lf:.2f})"
            )
        return Classification(regime, 0, D, lf, tuple(notes), band=band)
    suggests = "quasi-periodic" if lines else "chaotic"
    if straddle == "spectrum":
        notes.append(
            f"LLE interval [{lle_ci[0]:.3g}, {lle_ci[1]:.3g}] 1/s straddles the zero band "
            f"±{lle_zero:g}/T: decided by the spectrum (line fraction {lf:.2f})"
        )
        return Classification(suggests, 0, D, lf, tuple(notes), band=band)
    notes.append(
        f"LLE interval [{lle_ci[0]:.3g}, {lle_ci[1]:.3g}] 1/s straddles the zero band "
        f"±{lle_zero:g}/T: undecided (the spectrum suggests {suggests}, line fraction "
        f"{lf:.2f}); a longer record (PeriodicOptions.lle_max_record_periods) may decide"
    )
    return Classification("undecided", 0, D, lf, tuple(notes), band=band)
