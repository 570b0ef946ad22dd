"""A spectral road with an exact first-order shaping filter (for PEM = Lyapunov checks)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridelab.errors import parameter_error
from ridelab.road.spectral import ISO8608Road, SpectralRoad

__all__ = ["FilteredISORoad", "filtered_iso8608"]


@dataclass(frozen=True, repr=False)
class FilteredISORoad(SpectralRoad):
    """ISO 8608 road (w = 2) with a first-order low-frequency roll-off, unbounded band.

    ``Gd(n) = gd_n0·n0² / (n² + n_cut²)`` (m³, n in cycles/m) for every ``n >= 0``: above
    ``n_cut`` it is the ISO PSD ``gd_n0·(n/n0)^-2``. At any speed ``v`` its temporal PSD
    ``Gd(n0)·n0²·v/(f² + (n_cut·v)²)`` is *exactly* the output PSD of
    :func:`ridelab.road.shaping_filter` with the same ``n_cut``, so the PEM and the Lyapunov
    paths see the same road (no band edges, no fit error).

    Parameters
    ----------
    gd_n0 : float
        ``Gd(n0)``, m³ (> 0).
    n_cut : float
        Roll-off spatial frequency, cycles/m (> 0).
    n0 : float
        Reference spatial frequency, cycles/m.
    n_min, n_max : float
        Band of the road, cycles/m (default 0 to ∞: the PSD holds for every ``n >= 0``).
    """

    gd_n0: float
    n_cut: float = 0.011
    n0: float = 0.1
    n_min: float = 0.0
    n_max: float = math.inf

    def __post_init__(self) -> None:
        for name in ("gd_n0", "n_cut", "n0"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise parameter_error(name, v, "must be a finite number > 0")

    @property
    def w(self) -> float:
        """Waviness above the roll-off (2), dimensionless."""
        return 2.0

    def _gd(self, n):
        return self.gd_n0 * self.n0**2 / (n**2 + self.n_cut**2)

    def _integral(self, a, b):
        c = self.gd_n0 * self.n0**2 / self.n_cut
        return c * (np.arctan(b / self.n_cut) - np.arctan(a / self.n_cut))

    def as_iso(self) -> ISO8608Road:
        """The ISO 8608 road with the same ``Gd(n0)`` (for :func:`ridelab.road.shaping_filter`)."""
        return ISO8608Road(gd_n0=self.gd_n0, w=2.0, n0=self.n0)

    def __repr__(self) -> str:
        return (
            f"FilteredISORoad(Gd(n0={self.n0:g}) = {self.gd_n0:.6g} m^3, "
            f"n_cut = {self.n_cut:g} cycles/m)"
        )


def filtered_iso8608(gd_n0: float, *, n_cut: float = 0.011, n0: float = 0.1) -> FilteredISORoad:
    """ISO 8608 (w = 2) road with a first-order roll-off below ``n_cut`` (cycles/m).

    Parameters
    ----------
    gd_n0 : float
        ``Gd(n0)``, m³ (> 0).
    n_cut : float
        Roll-off spatial frequency, cycles/m (> 0).
    n0 : float
        Reference spatial frequency, cycles/m (> 0).

    Returns
    -------
    FilteredISORoad

    Examples
    --------
    >>> road = filtered_iso8608(2.56e-4, n_cut=0.01)
    >>> round(float(road.psd(1.0)) / 2.56e-6, 6)   # ≈ ISO value Gd(n0)(n/n0)^-2 at n = 1
    0.9999
    """
    return FilteredISORoad(gd_n0=float(gd_n0), n_cut=float(n_cut), n0=float(n0))
