"""Declarative, validated parameters shared by bodies and elements.

A parameter is a dataclass field declared with :func:`param`, which records its unit and the rule
it must obey. :func:`validate_fields` runs on construction of every body and element, so a model
can never hold an invalid value, and every message names the parameter path, the value and the
rule.
"""

from __future__ import annotations

import dataclasses
import math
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
        object.__setattr__(obj, name, float(value))
