"""The road modules' boundary checks: :mod:`ridelab.validation` with :class:`RoadError` as the
value error (private)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ridelab import validation as V
from ridelab.errors import RoadError

__all__ = ["positive", "finite", "road_error", "as_float_array"]


def road_error(path: str, value: Any, rule: str) -> RoadError:
    """Build a :class:`~ridelab.errors.RoadError` with the standard ``path = value: rule`` text."""
    return RoadError(f"{path} = {value!r}: {rule}")


def finite(path: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float, raising unless it is a finite real number."""
    return V.real(path, value, unit, "any", error=RoadError)


def positive(path: str, value: Any, unit: str = "", *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float, raising unless it is finite and > 0 (or >= 0)."""
    return V.real(path, value, unit, "nonnegative" if allow_zero else "positive", error=RoadError)


def as_float_array(path: str, value: Any, *, ndim: int | None = 1) -> np.ndarray:
    """Return a finite float64 array copy of ``value`` (read-only), raising on bad input."""
    arr = V.real_array(path, value, ndim=ndim, error=RoadError)
    arr.setflags(write=False)
    return arr
