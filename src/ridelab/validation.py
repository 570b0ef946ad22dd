"""The one validation module: boundary checks with one error policy.

Every public function checks its arguments with these helpers, so the same bad value gets the
same exception class and message shape everywhere:

- a wrong *type* is a :class:`~ridelab.errors.ParameterTypeError`:
  ``"speed = '20' (str): expected a real number (m/s)"``;
- a wrong *value* is a :class:`~ridelab.errors.ParameterError` (``error=RoadError`` for road
  descriptions):
  ``"speed = -1.0: must be finite and >= 0 (m/s)"``;
- an unknown name is the matching ``Unknown…Error`` listing the known ones.

Messages name the argument, its value and the rule (with the unit).
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from ridelab.errors import ParameterError, ParameterTypeError

__all__ = [
    "short",
    "real",
    "integer",
    "choice",
    "boolean",
    "real_array",
    "frequency_grid",
    "seed_sequence",
]

Rule = Literal["any", "positive", "nonnegative", "unit_interval", "open_unit_interval"]

_RULES = {
    "any": (lambda x: True, "must be finite"),
    "positive": (lambda x: x > 0, "must be finite and > 0"),
    "nonnegative": (lambda x: x >= 0, "must be finite and >= 0"),
    "unit_interval": (lambda x: 0 < x <= 1, "must lie in (0, 1]"),
    "open_unit_interval": (lambda x: 0 < x < 1, "must lie in (0, 1)"),
}


def short(value: Any) -> Any:
    """A value small enough to quote in a message (large arrays by shape and dtype).

    Parameters
    ----------
    value : Any
        The value to quote; arrays, lists and tuples of more than six items are summarized.
    """
    if isinstance(value, np.ndarray) and value.size > 6:
        return f"array(shape={value.shape}, dtype={value.dtype})"
    if isinstance(value, list | tuple) and len(value) > 6:
        return f"{type(value).__name__} of {len(value)} items"
    return value


def _unit(unit: str) -> str:
    return f" ({unit})" if unit else ""


def real(name: str, value: Any, unit: str = "", rule: Rule = "any", *, error=ParameterError):
    """``value`` as a float, checked against ``rule``.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : Any
        The value.
    unit : str
        SI unit for the message.
    rule : {"any", "positive", "nonnegative", "unit_interval", "open_unit_interval"}
        What the value must satisfy (finiteness always).
    error : type
        Exception class of a bad value (``ParameterError``; ``RoadError`` for roads).
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterTypeError(
            f"{name} = {short(value)!r} ({type(value).__name__}): expected a real number"
            f"{_unit(unit)}"
        )
    v = float(value)
    check, text = _RULES[rule]
    if not math.isfinite(v) or not check(v):
        raise error(f"{name} = {value!r}: {text}{_unit(unit)}")
    return v


def integer(name: str, value: Any, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an int within ``[minimum, maximum]``.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : Any
        The value (an int or a numpy integer; bool is rejected).
    minimum, maximum : int or None
        Inclusive bounds; None = unbounded on that side.
    """
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ParameterTypeError(
            f"{name} = {short(value)!r} ({type(value).__name__}): expected an int"
        )
    v = int(value)
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum):
        lo = f">= {minimum}" if minimum is not None else ""
        hi = f"<= {maximum}" if maximum is not None else ""
        rule = " and ".join(filter(None, (lo, hi)))
        raise ParameterError(f"{name} = {value!r}: must be an int {rule}")
    return v


def choice(name: str, value: Any, options) -> Any:
    """``value`` if it is one of ``options``.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : Any
        The value (a str, int, float or None).
    options : iterable
        The allowed values.
    """
    if not isinstance(value, str | int | float | type(None)) or value not in tuple(options):
        raise ParameterError(
            f"{name} = {short(value)!r}: must be one of {', '.join(map(repr, options))}"
        )
    return value


def boolean(name: str, value: Any) -> bool:
    """``value`` if it is True or False.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : Any
        The value (a bool or a numpy bool).
    """
    if not isinstance(value, bool | np.bool_):
        raise ParameterTypeError(
            f"{name} = {short(value)!r} ({type(value).__name__}): expected True or False"
        )
    return bool(value)


def real_array(name: str, value: Any, *, ndim: int | None = None, error=ParameterError):
    """A finite float64 array copy of ``value``.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : Any
        Array-like of real numbers (a str or bytes is rejected).
    ndim : int or None
        Required number of dimensions; None = any.
    error : type
        Exception class of a bad shape or a non-finite entry (``ParameterError``; ``RoadError``
        for roads).
    """
    if isinstance(value, str | bytes):
        raise ParameterTypeError(f"{name} = {value!r} (str): expected an array of real numbers")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterTypeError(
            f"{name} = {short(value)!r} ({type(value).__name__}): expected an array of real "
            "numbers"
        ) from None
    if ndim is not None and arr.ndim != ndim:
        raise error(f"{name} has shape {arr.shape}: expected a {ndim}-D array")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        raise error(f"{name}[{bad}] = {float(arr.ravel()[bad])!r}: must be finite")
    return arr


def frequency_grid(
    name: str, value: Any, *, allow_zero: bool = True, min_points: int = 2
) -> np.ndarray:
    """A frequency grid, Hz: 1-D, at least ``min_points`` points, finite, >= 0 (> 0 without
    ``allow_zero``), strictly increasing.

    The default of two points makes a one-point grid an error where RMS values are integrals
    over the grid.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : Any
        Array-like of frequencies, Hz (a :class:`ridelab.options.FrequencyGrid` is one).
    allow_zero : bool
        Whether the first frequency may be 0.
    min_points : int
        Smallest number of points.
    """
    f = real_array(name, value)  # a FrequencyGrid is array_like (its __array__)
    if f.ndim != 1 or f.size < min_points:
        what = "frequency" if min_points == 1 else "frequencies"
        raise ParameterError(
            f"{name} has shape {f.shape}: expected a 1-D array of at least {min_points} "
            f"{what} (Hz)"
        )
    if f[0] < 0 or (not allow_zero and f[0] == 0):
        rule = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name}[0] = {f[0]!r}: frequencies must be {rule} Hz")
    d = np.diff(f)
    if np.any(d <= 0):
        i = int(np.argmax(d <= 0))
        raise ParameterError(
            f"{name} = {short(value)!r}: must be strictly increasing (Hz; {name}[{i}] = "
            f"{float(f[i])!r} >= {name}[{i + 1}] = {float(f[i + 1])!r}): sort it"
        )
    return f


def seed_sequence(name: str, seed: Any) -> np.random.SeedSequence:
    """A :class:`numpy.random.SeedSequence` from an int >= 0, a SeedSequence or None.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    seed : int, SeedSequence or None
        An int >= 0 (a fixed sequence), a SeedSequence (returned as is) or None (fresh entropy).
    """
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is None:
        return np.random.SeedSequence()
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ParameterTypeError(
            f"{name} = {short(seed)!r} ({type(seed).__name__}): expected an int >= 0, a numpy "
            "SeedSequence or None"
        )
    if seed < 0:
        raise ParameterError(f"{name} = {seed!r}: must be an int >= 0")
    return np.random.SeedSequence(int(seed))

