"""Declarative, validated parameters shared by bodies and elements.

A parameter is a dataclass field declared with :func:`param`, which records its unit and the rule
it must obey. :func:`validate_fields` runs on construction of every body and element, so a model
can never hold an invalid value, and every message names the parameter path, the value and the
rule.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from numbers import Real
from typing import Any

from ridelab.errors import ParameterTypeError, parameter_error

_RULES = {
    "any": (lambda x: True, "any real number"),
    "positive": (lambda x: x > 0, "must be > 0"),
    "nonnegative": (lambda x: x >= 0, "must be >= 0"),
    "at_most_one": (lambda x: x <= 1, "must be <= 1"),
    "at_least_one": (lambda x: x >= 1, "must be >= 1"),
}


#: physical ranges of the inertias, by unit: ``(refused, warned)`` — outside the first the value
#: is an error (1e-300 kg gave modes at 3e151 Hz without a word), outside the second a
#: :class:`RuntimeWarning` (a 1 g absorber mass to a 1000 t vehicle; 1e-4 to 1e7 kg·m²)
INERTIA_RANGES = {
    "kg": ((1e-9, 1e9), (1e-3, 1e6)),
    "kg*m^2": ((1e-12, 1e12), (1e-4, 1e7)),
}


def _check_range(path: str, value: float, unit: str) -> None:
    """Refuse an inertia outside its physical range, warn outside its usual one."""
    if unit not in INERTIA_RANGES:
        return
    (lo, hi), (wlo, whi) = INERTIA_RANGES[unit]
    if not lo <= value <= hi:
        raise parameter_error(path, value, f"must lie in [{lo:g}, {hi:g}] {unit} (no vehicle "
                              "or absorber body is outside it; check the units)")  # fmt: skip
    if not wlo <= value <= whi:
        warnings.warn(f"{path} = {value!r} {unit} is outside the usual range [{wlo:g}, "
                      f"{whi:g}] {unit} of vehicle bodies: check the units", RuntimeWarning,
                      stacklevel=4)  # fmt: skip


def param(default: Any = dataclasses.MISSING, *, unit: str, rule: str = "any", doc: str = ""):
    """Declare a physical parameter field.

    Parameters
    ----------
    default : float, optional
        Default value; omit for a required parameter.
    unit : str
        SI unit, e.g. ``"N/m"``; ``"-"`` for dimensionless.
    rule : {"any", "positive", "nonnegative", "at_most_one", "at_least_one"}
        Validation rule applied on construction.
    doc : str
        One-line meaning, shown in error messages and preset listings.
    """
    if rule not in _RULES:
        raise ValueError(f"unknown rule {rule!r}")
    meta = {"unit": unit, "rule": rule, "doc": doc}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def parameter_fields(obj: Any) -> dict[str, dataclasses.Field]:
    """The parameter fields (declared with :func:`param`) of a body or element."""
    return {f.name: f for f in dataclasses.fields(obj) if "unit" in f.metadata}


def validate_fields(obj: Any) -> None:
    """Validate every parameter of ``obj``; raise naming ``name.parameter``, value and rule."""
    owner = getattr(obj, "name", type(obj).__name__)
    for name, f in parameter_fields(obj).items():
        value = getattr(obj, name)
        path = f"{owner}.{name}"
        if value is None and f.default is None:
            continue
        if isinstance(value, bool) or not isinstance(value, Real):
            raise ParameterTypeError(
                f"{path} = {value!r} ({type(value).__name__}): expected a real number in "
                f"{f.metadata['unit']}"
            )
        if not math.isfinite(float(value)):
            raise parameter_error(path, value, f"must be finite ({f.metadata['unit']})")
        check, text = _RULES[f.metadata["rule"]]
        if not check(float(value)):
            raise parameter_error(path, value, f"{text} ({f.metadata['unit']})")
        if f.metadata["rule"] == "positive":
            _check_range(path, float(value), f.metadata["unit"])
        object.__setattr__(obj, name, float(value))
