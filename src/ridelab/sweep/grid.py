"""Parameter grids: the cartesian product of parameter values."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

from ridelab.errors import ParameterError

__all__ = ["parameter_grid"]


def parameter_grid(values: Mapping[str, Sequence[float]]) -> list[dict[str, float]]:
    """Every combination of the given parameter values, in row-major order.

    Parameters
    ----------
    values : mapping of str to sequence
        Parameter path (``"front_suspension.alpha"``) to its values (SI units).

    Examples
    --------
    >>> parameter_grid({"a.k": [1.0, 2.0], "a.c": [3.0]})
    [{'a.k': 1.0, 'a.c': 3.0}, {'a.k': 2.0, 'a.c': 3.0}]
    """
    for path, vals in values.items():
        if len(vals) == 0:
            raise ParameterError(f"sweep values of {path!r} are empty: give at least one")
    keys = list(values)
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*values.values())]
