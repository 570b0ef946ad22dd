"""Small validation helpers shared by the road modules (private)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ridelab.errors import ParameterTypeError, RoadError, parameter_error

__all__ = ["positive", "finite", "road_error", "as_float_array"]


def road_error(path: str, value: Any, rule: str) -> RoadError:
    """Build a :class:`~ridelab.errors.RoadError` with the standard ``path = value: rule`` text."""
    return RoadError(f"{path} = {value!r}: {rule}")


def _as_float(path: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterTypeError(
            f"{path} = {value!r}: must be a real number, got {type(value).__name__}"
        )
    return float(value)


def finite(path: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float, raising unless it is a finite real number."""
    v = _as_float(path, value)
    if not math.isfinite(v):
        raise parameter_error(path, value, f"must be finite{f' ({unit})' if unit else ''}")
    return v


def positive(path: str, value: Any, unit: str = "", *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float, raising unless it is finite and > 0 (or >= 0)."""
    v = finite(path, value, unit)
    if v < 0.0 or (v == 0.0 and not allow_zero):
        op = ">= 0" if allow_zero else "> 0"
        raise parameter_error(path, value, f"must be {op}{f' ({unit})' if unit else ''}")
    return v


def as_float_array(path: str, value: Any, *, ndim: int | None = 1) -> np.ndarray:
    """Return a finite float64 array copy of ``value`` (read-only), raising on bad input."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterTypeError(
            f"{path} = {value!r}: must be an array of real numbers ({exc})"
        ) from None
    if ndim is not None and arr.ndim != ndim:
        raise road_error(path, f"<array of shape {arr.shape}>", f"must be {ndim}-dimensional")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        raise road_error(path, f"<array, element {bad} = {arr.ravel()[bad]}>", "must be finite")
    arr.setflags(write=False)
    return arr
