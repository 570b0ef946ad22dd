"""Boundary checks shared by the comfort modules (private)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ridelab.errors import ParameterTypeError, parameter_error


def _short(value: Any) -> Any:
    """A value small enough to quote in an error message."""
    arr = np.asarray(value) if not isinstance(value, str) else None
    if arr is not None and arr.ndim > 0 and arr.size > 6:
        return f"array(shape={arr.shape}, dtype={arr.dtype})"
    return value


def real_array(name: str, value: Any, *, min_ndim: int = 0) -> np.ndarray:
    """Convert to a finite real float array or raise."""
    try:
        arr = np.asarray(value)
    except Exception as exc:  # pragma: no cover - exotic inputs
        raise ParameterTypeError(f"{name} = {value!r}: must be array-like of real numbers") from exc
    if arr.dtype == object or not (
        np.issubdtype(arr.dtype, np.number) or np.issubdtype(arr.dtype, np.bool_)
    ):
        raise ParameterTypeError(
            f"{name} = {_short(value)!r}: must be array-like of real numbers, got dtype {arr.dtype}"
        )
    if np.iscomplexobj(arr):
        raise ParameterTypeError(
            f"{name} = {_short(value)!r}: must be real, got complex dtype {arr.dtype}"
        )
    arr = arr.astype(float, copy=False)
    if arr.ndim < min_ndim:
        raise parameter_error(name, _short(value), f"must have at least {min_ndim} dimension(s)")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        raise parameter_error(
            name,
            _short(value),
            f"must be finite (no NaN or inf); first non-finite entry at flat index {bad}",
        )
    return arr


def signal_array(name: str, value: Any) -> np.ndarray:
    """A time history: finite, real, at least 1-D with time along axis 0, non-empty."""
    arr = real_array(name, value, min_ndim=1)
    if arr.shape[0] == 0:
        raise parameter_error(name, _short(value), "must hold at least one sample along axis 0")
    return arr


def positive_scalar(name: str, value: Any, unit: str) -> float:
    """A finite scalar > 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterTypeError(f"{name} = {value!r}: must be a real number ({unit})")
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise parameter_error(name, value, f"must be finite and > 0 ({unit})")
    return v


def frequency_grid(name: str, value: Any) -> np.ndarray:
    """A 1-D frequency grid in Hz: finite, >= 0, strictly increasing, at least 2 points."""
    f = real_array(name, value)
    if f.ndim != 1 or f.size < 2:
        raise parameter_error(name, _short(value), "must be a 1-D array of at least 2 frequencies")
    if f[0] < 0.0:
        raise parameter_error(name, _short(value), "must be >= 0 Hz")
    d = np.diff(f)
    if np.any(d <= 0.0):
        i = int(np.flatnonzero(d <= 0.0)[0])
        raise parameter_error(
            name,
            _short(value),
            f"must be strictly increasing (Hz); f[{i}] = {f[i]!r} >= f[{i + 1}] = {f[i + 1]!r}",
        )
    return f
