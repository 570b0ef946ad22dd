"""Road profiles (distance, elevation): synthesized, measured or given as arrays."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ridelab.road._validate import as_float_array, road_error
from ridelab.road.base import RoadInput

__all__ = ["Profile", "TrackPair", "read_profile_csv"]

_OUTSIDE = ("raise", "hold", "zero")
#: a distance within NODE_TOL × the spacing of a sample counts as on it
#: (:meth:`Profile.elevation_and_slope`)
NODE_TOL = 1e-9


@dataclass(frozen=True, eq=False, repr=False)
class Profile(RoadInput):
    """One track's elevation along distance; sampled by linear interpolation.

    Parameters
    ----------
    x : numpy.ndarray
        Distance, m, strictly increasing, shape (N,).
    z : numpy.ndarray
        Elevation, m, shape (N,).
    outside : {"raise", "hold", "zero"}
        What :meth:`elevation` does at distances outside ``[x[0], x[-1]]``: raise a
        :class:`~ridelab.errors.RoadError` (default), hold the end values, or return 0 m.
    source : str
        Free text for the repr (road and seed, or file name).

    Notes
    -----
    A synthesized profile is periodic with period ``length``: ``z[-1] == z[0]`` and the ``N-1``
    first samples are one full period (use ``z[:-1]`` for spectral estimates and statistics).
    """

    x: np.ndarray
    z: np.ndarray
    outside: str = "raise"
    source: str = ""
    domain = "distance"

    def __post_init__(self) -> None:
        x = as_float_array("x", self.x)
        z = as_float_array("z", self.z)
        if x.shape != z.shape:
            raise road_error("z", f"<array of shape {z.shape}>", f"must have x's shape {x.shape}")
        if x.size < 2:
            raise road_error("x", x.tolist(), "needs at least 2 samples")
        d = np.diff(x)
        if np.any(d <= 0):
            i = int(np.flatnonzero(d <= 0)[0]) + 1
            raise road_error(
                f"x[{i}]",
                float(x[i]),
                f"distance must be strictly increasing (x[{i - 1}] = {x[i - 1]!r} m)",
            )
        if self.outside not in _OUTSIDE:
            raise road_error("outside", self.outside, f"must be one of {_OUTSIDE}")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z", z)

    @property
    def length(self) -> float:
        """Covered distance ``x[-1] - x[0]``, m."""
        return float(self.x[-1] - self.x[0])

    @functools.cached_property
    def dx(self) -> float:
        """Sample spacing, m (``nan`` if the spacing is not uniform to 1e-9 relative)."""
        d = np.diff(self.x)
        mean = (self.x[-1] - self.x[0]) / (self.x.size - 1)
        return float(mean) if np.allclose(d, mean, rtol=1e-9, atol=0.0) else math.nan

    def elevation(self, s) -> np.ndarray:
        """Elevation (m) at distances ``s`` (m), any shape, by linear interpolation (np.interp).

        Raises
        ------
        ridelab.errors.RoadError
            If ``outside == "raise"`` and some ``s`` lies outside ``[x[0], x[-1]]``.
        """
        s = np.asarray(s, dtype=float)
        if s.size and self.outside == "raise":
            lo, hi = float(np.min(s)), float(np.max(s))
            if lo < self.x[0] or hi > self.x[-1]:
                raise road_error(
                    "distance",
                    (lo, hi),
                    f"outside the profile [{self.x[0]!r}, {self.x[-1]!r}] m; use a longer "
                    "profile, a later start, or Profile(..., outside='hold' or 'zero')",
                )
        if self.outside == "zero":
            return np.interp(s, self.x, self.z, left=0.0, right=0.0)
        return np.interp(s, self.x, self.z)

    def elevation_and_slope(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Elevation (m) and slope dz/dx (-) at distances ``s`` (m) of the linear interpolant.

        The slope is that of the segment containing ``s`` — on a sample (within ``1e-9`` of
        the spacing), the mean of the two adjacent segments' slopes — and 0 where the profile
        holds or zeroes its end
        values outside ``[x[0], x[-1]]``. On a uniform grid both are computed as the compiled
        kernels compute them (``u = (s − x0)/dx``, segment ``floor(u)``), so every integrator
        reads the same road.
        """
        s = np.asarray(s, dtype=float)
        self.elevation(s[:0] if s.size == 0 else np.array([s.min(), s.max()]))  # range check
        x, z = self.x, self.z
        n = x.size
        if np.isfinite(self.dx):
            u = (s - x[0]) * (1.0 / self.dx)
        else:
            j = np.searchsorted(x, s, side="right") - 1
            jc = np.clip(j, 0, n - 2)
            u = jc + (s - x[jc]) / (x[jc + 1] - x[jc])
        inside = (u > 0.0) & (u < n - 1)
        j = np.clip(np.floor(u).astype(np.int64), 0, n - 2)
        fr = u - j
        dz = z[j + 1] - z[j]
        width = x[j + 1] - x[j] if not np.isfinite(self.dx) else np.full(j.shape, self.dx)
        value = z[j] + dz * fr
        slope = dz / width
        # on a sample (within NODE_TOL of the spacing): the mean of both adjacent slopes
        left = inside & (fr < NODE_TOL) & (j > 0)
        right = inside & (fr > 1.0 - NODE_TOL) & (j + 2 < n)
        if np.any(left):
            jl = j[left]
            slope[left] = 0.5 * (slope[left] + (z[jl] - z[jl - 1]) / (x[jl] - x[jl - 1]
                                  if not np.isfinite(self.dx) else self.dx))  # fmt: skip
        if np.any(right):
            jr = j[right]
            slope[right] = 0.5 * (slope[right] + (z[jr + 2] - z[jr + 1]) / (
                x[jr + 2] - x[jr + 1] if not np.isfinite(self.dx) else self.dx))  # fmt: skip
        below, above = u <= 0.0, u >= n - 1
        end = 0.0 if self.outside == "zero" else None
        value = np.where(below, z[0] if end is None else end, value)
        value = np.where(above, z[-1] if end is None else end, value)
        slope = np.where(inside, slope, 0.0)
        return value, slope

    def with_outside(self, outside: str) -> Profile:
        """Copy with another ``outside`` policy ("raise", "hold" or "zero")."""
        return Profile(self.x, self.z, outside=outside, source=self.source)

    def to_csv(self, path: str | Path) -> Path:
        """Write ``distance_m,elevation_m`` with a header line; returns the path."""
        path = Path(path)
        np.savetxt(
            path,
            np.column_stack([self.x, self.z]),
            delimiter=",",
            fmt="%.12g",
            header="distance_m,elevation_m",
            comments="",
        )
        return path

    def __repr__(self) -> str:
        src = f", {self.source}" if self.source else ""
        rms = float(np.std(self.z))
        return (
            f"Profile({self.x.size} samples, {self.x[0]:g}-{self.x[-1]:g} m, "
            f"rms = {1e3 * rms:.4g} mm{src})"
        )


@dataclass(frozen=True, eq=False, repr=False)
class TrackPair:
    """Left and right tracks of a full car on the same distance grid.

    Parameters
    ----------
    left, right : Profile
        The two tracks (same ``x``).
    coherence : str
        Description of the prescribed magnitude-squared coherence, for the repr.
    """

    left: Profile
    right: Profile
    coherence: str = "independent"

    def __post_init__(self) -> None:
        if self.left.x.shape != self.right.x.shape or not np.array_equal(self.left.x, self.right.x):
            raise road_error("right.x", "<array>", "must equal left.x (same distance grid)")

    @property
    def x(self) -> np.ndarray:
        """Distance, m."""
        return self.left.x

    def __repr__(self) -> str:
        return f"TrackPair(left={self.left!r}, right={self.right!r}, coherence={self.coherence})"


def read_profile_csv(path: str | Path, *, outside: str = "raise") -> Profile:
    """Read a measured profile from CSV: distance (m), elevation (m).

    The first two columns are used; a header line (any text) is skipped if present.

    Parameters
    ----------
    path : str or pathlib.Path
        CSV file.
    outside : {"raise", "hold", "zero"}
        Extrapolation policy of the returned profile.

    Returns
    -------
    Profile

    Raises
    ------
    ridelab.errors.RoadError
        Missing file, fewer than two numeric columns, non-finite values, or distance not
        strictly increasing (the message names the row).
    """
    path = Path(path)
    if not path.is_file():
        raise road_error("path", str(path), "no such CSV file")
    with path.open() as fh:
        first = fh.readline()
    try:
        [float(v) for v in first.strip().split(",")[:2]]
        skip = 0
    except ValueError:
        skip = 1
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2, usecols=(0, 1))
    except (ValueError, IndexError) as exc:
        raise road_error(
            "path", str(path), f"must hold two numeric columns distance_m,elevation_m ({exc})"
        ) from None
    x, z = data[:, 0], data[:, 1]
    d = np.diff(x)
    if np.any(~(d > 0)):
        i = int(np.flatnonzero(~(d > 0))[0]) + 1
        raise road_error(
            f"{path.name}: distance in data row {i + 1}",
            float(x[i]),
            f"must be strictly increasing (previous row: {x[i - 1]!r} m)",
        )
    return Profile(x, z, outside=outside, source=path.name)
