"""Parameter grids: the cartesian product of parameter values."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

from ridelab.errors import ParameterError

__all__ = ["parameter_grid", "duplicate_positions"]


def duplicate_positions(values: Sequence) -> list[tuple[int, int]]:
    """``(i, j)`` for every value at position ``j`` equal to an earlier one at ``i`` (type and
    value: ``True`` and ``1.0`` differ).

    Examples
    --------
    >>> duplicate_positions([1.0, 2.0, 1.0, True])
    [(0, 2)]
    """
    first: dict[tuple[type, object], int] = {}
    out = []
    for j, v in enumerate(values):
        key = (type(v), v)
        if key in first:
            out.append((first[key], j))
        else:
            first[key] = j
    return out


def parameter_grid(values: Mapping[str, Sequence[float]]) -> list[dict[str, float]]:
    """Every combination of the given parameter values, in row-major order.

    Parameters
    ----------
    values : mapping of str to sequence
        Parameter path (``"front_suspension.alpha"``) to its values (SI units): at least one
        value each, no value twice (two equal points would be one task).

    Raises
    ------
    ParameterError
        Naming the parameter path and the empty or repeated value.

    Examples
    --------
    >>> parameter_grid({"a.k": [1.0, 2.0], "a.c": [3.0]})
    [{'a.k': 1.0, 'a.c': 3.0}, {'a.k': 2.0, 'a.c': 3.0}]
    """
    for path, vals in values.items():
        if len(vals) == 0:
            raise ParameterError(f"sweep values of {path!r} are empty: give at least one")
        for i, j in duplicate_positions(list(vals)):
            raise ParameterError(
                f"sweep values of {path!r}: value {j} ({vals[j]!r}) repeats value {i}; "
                "give each value once"
            )
    keys = list(values)
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*values.values())]
