"""Abstract base of every elevation input that can be sampled at the wheels."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ridelab.road._validate import as_float_array, positive, road_error

__all__ = ["RoadInput", "wheel_delays"]


def wheel_delays(wheel_offsets, speed: float) -> np.ndarray:
    """Delays of the wheels behind the first one.

    Parameters
    ----------
    wheel_offsets : array_like
        Longitudinal distance of each wheel behind the first wheel, m (≥ 0), shape (n_wheels,).
    speed : float
        Vehicle speed, m/s (> 0).

    Returns
    -------
    numpy.ndarray
        ``τ_j = x_j / v`` in s, shape (n_wheels,).

    Examples
    --------
    >>> wheel_delays([0.0, 3.0], 20.0).tolist()
    [0.0, 0.15]
    """
    v = positive("speed", speed, "m/s")
    x = np.atleast_1d(as_float_array("wheel_offsets", wheel_offsets, ndim=None))
    if x.ndim != 1:
        raise road_error("wheel_offsets", x.tolist(), "must be a 1-D sequence of distances (m)")
    if np.any(x < 0):
        i = int(np.flatnonzero(x < 0)[0])
        raise road_error(
            f"wheel_offsets[{i}]", float(x[i]), "must be >= 0 m (distance behind the first wheel)"
        )
    return x / v


class RoadInput(ABC):
    """An elevation input ``z(s)`` along a coordinate ``s``: time (s) or distance (m).

    Final subclasses define ``domain`` (``"time"`` or ``"distance"``) and ``elevation``.
    """

    domain: str

    @abstractmethod
    def elevation(self, s) -> np.ndarray:
        """Elevation at coordinate ``s`` (s if ``domain == "time"``, m if ``"distance"``), m."""

    def sample(self, s) -> np.ndarray:
        """Alias of :meth:`elevation`: elevation (m) at ``s`` (s or m, by ``domain``)."""
        return self.elevation(s)

    def at_wheels(self, t, speed: float, wheel_offsets=(0.0,)) -> np.ndarray:
        """Elevation under each wheel at each time, vectorized.

        Wheel ``j`` sees the input delayed by ``τ_j = x_j / v``: a time-domain input is read at
        ``t - τ_j``, a distance-domain one at ``v·t - x_j`` (the first wheel is at distance
        ``v·t``).

        Parameters
        ----------
        t : array_like
            Times, s, shape (n_t,).
        speed : float
            Vehicle speed, m/s (> 0).
        wheel_offsets : array_like
            Distance of each wheel behind the first wheel, m (≥ 0), shape (n_wheels,).

        Returns
        -------
        numpy.ndarray
            Elevations in m, shape (n_t, n_wheels).
        """
        t = np.asarray(t, dtype=float)
        tau = wheel_delays(wheel_offsets, speed)
        if self.domain == "time":
            s = t[:, None] - tau[None, :]
        else:
            s = speed * (t[:, None] - tau[None, :])
        return self.elevation(s)
