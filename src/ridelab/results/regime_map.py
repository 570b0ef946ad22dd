"""The frozen, labelled result of a regime map over two parameters
(:func:`ridelab.nonlinear.regime_map`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import UnknownOutputError
from ridelab.results._shared import _check_quantities, _getstate, _setstate
from ridelab.results.base import Result, frozen_array, frozen_map
from ridelab.results.regimes import regime_name

__all__ = ["RegimeMapResult"]


@dataclass(frozen=True, eq=False)
class RegimeMapResult(Result):
    """The regime over a 2-D grid of two parameters (:func:`ridelab.nonlinear.regime_map`):
    rows are sweeps along ``x`` (the state carried along each row) at fixed ``y``.

    Attributes
    ----------
    x_parameter, y_parameter : str
    x_unit, y_unit : str
    x, y : ndarray
        Values of each parameter.
    directions : tuple of str
        The directions each row was swept in.
    regime_code : ndarray of int, shape (n_dir, n_y, n_x)
        ``k`` for period-k, −1 quasi-periodic, −2 chaotic, −3 diverged
        (:func:`regime_code`).
    lle : ndarray, shape (n_dir, n_y, n_x)
        1/s.
    equivalent_rms, mean : mapping of str to ndarray, shape (n_dir, n_y, n_x)
    outputs, state_names : tuple of str
    units : mapping of str to str
    model_name : str
    excitation : str
    """

    x_parameter: str
    y_parameter: str
    x_unit: str
    y_unit: str
    x: np.ndarray
    y: np.ndarray
    directions: tuple[str, ...]
    regime_code: np.ndarray
    lle: np.ndarray
    equivalent_rms: Mapping[str, np.ndarray]
    mean: Mapping[str, np.ndarray]
    outputs: tuple[str, ...]
    state_names: tuple[str, ...]
    units: Mapping[str, str]
    model_name: str
    excitation: str
    analysis: ClassVar[str] = "regime_map"

    __getstate__ = _getstate
    __setstate__ = _setstate

    def __post_init__(self) -> None:
        for name in ("x", "y", "lle"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "regime_code", frozen_array(self.regime_code, np.int64))
        for name in ("equivalent_rms", "mean"):
            object.__setattr__(self, name, frozen_map(dict(getattr(self, name))))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))
        for name in ("directions", "outputs", "state_names"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    def regime(self, direction: str | None = None) -> np.ndarray:
        """Regime names, shape (n_y, n_x), of one direction (default the first)."""
        d = self.directions.index(direction) if direction is not None else 0
        return np.vectorize(regime_name, otypes=[object])(self.regime_code[d])

    def to_xarray(self):
        """``regime_code``, ``lle`` and ``equivalent_rms.<q>``, ``mean.<q>`` over
        (``direction``, ``y``, ``x``)."""
        import xarray as xr

        dims = ("direction", "y", "x")
        data = {"regime_code": (dims, self.regime_code,
                                {"meaning": "k: period-k, -1 quasi-periodic, -2 chaotic, "
                                            "-3 diverged"}),
                "lle": (dims, self.lle, {"units": "1/s"})}  # fmt: skip
        for q, v in self.equivalent_rms.items():
            data[f"equivalent_rms.{q}"] = (dims, v, {"units": self.units.get(q, "")})
            data[f"mean.{q}"] = (dims, self.mean[q], {"units": self.units.get(q, "")})
        return xr.Dataset(
            data,
            coords={"direction": list(self.directions),
                    "x": ("x", self.x, {"units": self.x_unit, "parameter": self.x_parameter}),
                    "y": ("y", self.y, {"units": self.y_unit, "parameter": self.y_parameter})},
            attrs={"model": self.model_name, "excitation": self.excitation,
                   "x_parameter": self.x_parameter, "y_parameter": self.y_parameter},
        )  # fmt: skip

    def summary(self) -> dict:
        """Counts of each regime per direction and where the directions disagree."""
        out: dict[str, Any]
        out = {"analysis": self.analysis, "model": self.model_name,
               "x_parameter": self.x_parameter, "y_parameter": self.y_parameter,
               "x_range": [float(self.x[0]), float(self.x[-1]), int(self.x.size)],
               "y_range": [float(self.y[0]), float(self.y[-1]), int(self.y.size)],
               "excitation": self.excitation, "outputs": list(self.outputs),
               "units": dict(self.units)}  # fmt: skip
        for d, name in enumerate(self.directions):
            codes, counts = np.unique(self.regime_code[d], return_counts=True)
            out[name] = {regime_name(c): int(n) for c, n in zip(codes, counts, strict=True)}
        if len(self.directions) == 2:
            out["cells_where_directions_disagree"] = int(
                np.count_nonzero(self.regime_code[0] != self.regime_code[1])
            )
        return out

    def plot(self, outputs=None, ax=None):
        """The regime of each cell (colours per regime; one panel per direction), or the
        equivalent RMS of a named quantity; returns the Figure."""
        from ridelab.plot.periodic import plot_regime_map

        names = _check_quantities(self, outputs, default=())
        for n in names:
            if n not in self.equivalent_rms:
                raise UnknownOutputError(
                    f"{n!r}: the map holds {', '.join(self.equivalent_rms)}"
                )
        return plot_regime_map(self, names[0] if names else None, ax=ax)
