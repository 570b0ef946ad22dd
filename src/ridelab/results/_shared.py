"""Helpers shared by the periodic-forcing results (private)."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from ridelab.errors import UnknownOutputError


def _check_quantities(result, names, *, default) -> list[str]:
    """``names`` (or ``default``) after checking each is an output or a state of ``result``."""
    known = (*result.outputs, *result.state_names)
    if names is None:
        return list(default)
    if isinstance(names, str):
        names = [names]
    names = list(names)
    for n in names:
        if n not in known:
            raise UnknownOutputError(
                f"{n!r} is neither an output nor a state of this result (outputs: "
                f"{', '.join(result.outputs)}; states: {', '.join(result.state_names)})"
            )
    return names


def _getstate(self) -> dict:
    """Pickle state of a frozen result: read-only mappings as dicts (a ``MappingProxyType``
    cannot be pickled; process pools and Dask pickle results)."""
    return {k: dict(v) if isinstance(v, MappingProxyType) else v for k, v in vars(self).items()}


def _setstate(self, state: dict) -> None:
    for k, v in state.items():
        object.__setattr__(self, k, v)
    self.__post_init__()


def _floats(m: Mapping) -> dict:
    return {k: (None if v is None or not np.isfinite(v) else float(v)) for k, v in m.items()}
