"""The frozen, labelled result of a basins-of-attraction computation
(:func:`ridelab.basins`): the label grid and the attractors found.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import ClassVar

import numpy as np

from ridelab.errors import ParameterError
from ridelab.results._shared import _getstate, _setstate
from ridelab.results.base import Result, _rounded, frozen_array

__all__ = ["BasinsResult", "Attractor"]


@dataclass(frozen=True)
class Attractor:
    """One attractor found by :func:`ridelab.basins`.

    Attributes
    ----------
    label : int
        Its label in :attr:`BasinsResult.labels`.
    regime : str
        ``"period-k"``, ``"quasi-periodic"`` or ``"chaotic"``.
    period : int
        k, or 0.
    points : ndarray, shape (n_points, n_x)
        Its section points (the k points of a period-k cycle, the cloud otherwise).
    lle : float
        Largest Lyapunov exponent of a representative trajectory, 1/s.
    fraction : float
        Fraction of the grid in its basin, -.
    """

    label: int
    regime: str
    period: int
    points: np.ndarray
    lle: float
    fraction: float

    def as_dict(self, state_names) -> dict:
        return {"label": self.label, "regime": self.regime, "period": self.period,
                "lle_1_s": None if not np.isfinite(self.lle) else float(self.lle),
                "fraction": self.fraction,
                "first_point": dict(zip(state_names, self.points[0].tolist(),
                                        strict=True))}  # fmt: skip


@dataclass(frozen=True, eq=False)
class BasinsResult(Result):
    """Basins of attraction over a 2-D grid of initial states (:func:`ridelab.basins`).

    Attributes
    ----------
    names : (str, str)
        The two states varied (the others at ``base_state``).
    grid : (ndarray, ndarray)
        Their values (state units).
    labels : ndarray of int, shape (n_0, n_1)
        Attractor reached from each grid point (index into :attr:`attractors`); −1 diverged.
    attractors : tuple of Attractor
    base_state : ndarray, shape (n_x,)
        The other states of every initial state.
    frequency_hz : float
        Forcing frequency, Hz.
    excitation : str
    state_names : tuple of str
    units : mapping of str to str
    model_name : str
    outputs : tuple of str
        Empty (a basin result has no outputs).
    """

    names: tuple[str, str]
    grid: tuple[np.ndarray, np.ndarray]
    labels: np.ndarray
    attractors: tuple[Attractor, ...]
    base_state: np.ndarray
    frequency_hz: float
    excitation: str
    state_names: tuple[str, ...]
    units: Mapping[str, str]
    model_name: str
    outputs: tuple[str, ...] = ()
    analysis: ClassVar[str] = "basins"

    __getstate__ = _getstate
    __setstate__ = _setstate

    def __post_init__(self) -> None:
        object.__setattr__(self, "grid", tuple(frozen_array(g) for g in self.grid))
        object.__setattr__(self, "labels", frozen_array(self.labels, np.int64))
        object.__setattr__(self, "base_state", frozen_array(self.base_state))
        object.__setattr__(self, "attractors", tuple(self.attractors))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    @property
    def diverged_fraction(self) -> float:
        """Fraction of the grid that diverged, -."""
        return float(np.mean(self.labels < 0))

    def _repr_items(self) -> list[str]:
        shape = "×".join(str(g.size) for g in self.grid)
        return [repr(self.model_name), f"{_rounded(self.frequency_hz)} Hz", f"{shape} grid",
                f"{len(self.attractors)} attractors",
                f"diverged {_rounded(self.diverged_fraction)}"]

    _html_skip = ("attractors", "grid")  # the table below, the grid's ranges

    def _html_table(self) -> tuple[list[str], list[list[str]]]:
        rows = [[str(t.label), t.regime, str(t.period), _rounded(t.fraction), _rounded(t.lle)]
                for t in self.attractors]
        rows.append(["diverged", "–", "–", _rounded(self.diverged_fraction), "–"])
        return ["attractor", "regime", "period", "basin fraction [1]", "LLE [1/s]"], rows

    def to_xarray(self):
        """``labels`` over the two state axes; the attractors in the attributes."""
        import json

        import xarray as xr

        a, b = self.names
        return xr.Dataset(
            {"labels": ((a, b), self.labels,
                        {"units": "-", "meaning": "attractor index, -1 diverged"})},
            coords={a: (a, self.grid[0], {"units": self.units.get(a, "")}),
                    b: (b, self.grid[1], {"units": self.units.get(b, "")})},
            attrs={"model": self.model_name, "frequency_hz": self.frequency_hz,
                   "excitation": self.excitation,
                   "attractors": json.dumps([t.as_dict(self.state_names)
                                             for t in self.attractors])},
        )  # fmt: skip

    def summary(self) -> dict:
        """The attractors and the fraction of the grid in each basin."""
        return {"analysis": self.analysis, "model": self.model_name,
                "frequency_hz": self.frequency_hz, "excitation": self.excitation,
                "grid": {n: [float(g[0]), float(g[-1]), int(g.size)]
                         for n, g in zip(self.names, self.grid, strict=True)},
                "attractors": [t.as_dict(self.state_names) for t in self.attractors],
                "diverged_fraction": self.diverged_fraction, "outputs": [],
                "units": dict(self.units)}  # fmt: skip

    def plot(self, outputs=None, ax=None):
        """The basins (one colour per attractor, grey diverged) with the attractors' section
        points; returns the Figure (``outputs`` must be None)."""
        from ridelab.plot.periodic import plot_basins

        if outputs is not None:
            raise ParameterError("outputs: a basin plot has no outputs; leave it None")
        return plot_basins(self, ax=ax)
