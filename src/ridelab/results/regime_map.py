"""The frozen, labelled result of a regime map over two parameters
(:func:`ridelab.nonlinear.regime_map`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import ParameterError, ParameterTypeError, UnknownOutputError
from ridelab.results._shared import _check_quantities, _getstate, _setstate
from ridelab.results.base import Result, _rounded, frozen_array, frozen_map
from ridelab.results.regimes import regime_name

__all__ = ["RegimeMapResult", "canonical", "parameter_label", "curve_axes", "check_curves"]

#: the accepted spellings of the excitation parameters and their canonical paths (as
#: :data:`ridelab.nonlinear.continuation.PARAMETER_ALIASES`)
_CANONICAL = {
    "excitation.frequency_hz": "excitation.frequency_hz",
    "frequency_hz": "excitation.frequency_hz",
    "frequency": "excitation.frequency_hz",
    "excitation.amplitude": "excitation.amplitude",
    "excitation.amplitude_n": "excitation.amplitude",
    "amplitude": "excitation.amplitude",
    "speed": "speed",
}


def canonical(path: str) -> str:
    """The canonical parameter path (``"frequency"`` → ``"excitation.frequency_hz"``)."""
    return _CANONICAL.get(path, path)


def parameter_label(path: str, unit: str) -> str:
    """The axis label of a parameter in words with its unit: ``"forcing frequency [Hz]"``,
    ``"road amplitude [m]"`` (``"force amplitude [N]"``), ``"vehicle speed [m/s]"``, or
    ``"k3 of suspension [N/m^3]"`` for a model path ``"suspension.k3"``."""
    p = canonical(path)
    if p == "excitation.frequency_hz":
        words = "forcing frequency"
    elif p == "excitation.amplitude":
        words = "force amplitude" if unit == "N" else "road amplitude"
    elif p == "speed":
        words = "vehicle speed"
    elif "." in p:
        owner, name = p.split(".", 1)
        words = f"{name} of {owner}"
    else:
        words = p
    return f"{words} [{unit}]"


def curve_axes(curve, x_parameter: str, y_parameter: str) -> tuple[str, str]:
    """The curve's parameter paths drawn on the map's x and y axes (either order); a
    :class:`~ridelab.errors.ParameterError` naming both pairs when they are not the map's."""
    params = tuple(getattr(curve, "parameters", ()))
    by = {canonical(p): p for p in params}
    x, y = canonical(x_parameter), canonical(y_parameter)
    if len(params) != 2 or set(by) != {x, y}:
        raise ParameterError(
            f"curves: the {getattr(curve, 'kind', '?')} curve is in the parameters "
            f"{', '.join(map(repr, params)) or '(none)'}, the regime map in "
            f"{x_parameter!r} (x) and {y_parameter!r} (y): a curve drawn over the map must be "
            "continued in the map's two parameters (either order)"
        )
    return by[x], by[y]


def check_curves(curves, x_parameter: str, y_parameter: str) -> list:
    """``curves`` as a list (one curve or a sequence), each checked against the map's axes
    (:func:`curve_axes`)."""
    if curves is None:
        return []
    if hasattr(curves, "parameters") and hasattr(curves, "values"):
        curves = [curves]
    try:
        out = list(curves)
    except TypeError:
        raise ParameterTypeError(
            f"curves = {curves!r} ({type(curves).__name__}): expected a BifurcationCurve or a "
            "sequence of them (rl.nonlinear.continue_bifurcation)"
        ) from None
    for i, c in enumerate(out):
        if not (hasattr(c, "parameters") and hasattr(c, "values")
                and hasattr(c, "special_points")):  # fmt: skip
            raise ParameterTypeError(
                f"curves[{i}] = {c!r} ({type(c).__name__}): expected a BifurcationCurve "
                "(rl.nonlinear.continue_bifurcation)"
            )
        curve_axes(c, x_parameter, y_parameter)
    return out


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
    curves : tuple of BifurcationCurve
        Bifurcation curves in the map's two parameters (``regime_map(..., curves=)``), drawn
        over the cells by :meth:`plot`.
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
    curves: tuple = ()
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
        object.__setattr__(self, "curves",
                           tuple(check_curves(self.curves, self.x_parameter, self.y_parameter)))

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

    def _html_table(self) -> tuple[list[str], list[list[str]]]:
        """Per direction and regime: the cells in it, their fraction of the grid and their
        largest LLE (1/s)."""
        rows = []
        cells = self.x.size * self.y.size
        for d, name in enumerate(self.directions):
            codes, counts = np.unique(self.regime_code[d], return_counts=True)
            for c, n in zip(codes, counts, strict=True):
                lle = self.lle[d][self.regime_code[d] == c]
                top = float(np.max(lle[np.isfinite(lle)])) if np.isfinite(lle).any() else None
                rows.append([name, regime_name(c), str(int(n)), _rounded(n / cells),
                             _rounded(top)])  # fmt: skip
        head = ["direction", "regime", "cells", "fraction [1]", "largest LLE [1/s]"]
        return head, rows

    def plot(self, outputs=None, ax=None, curves=None):
        """The regime of each cell (colours per regime; one panel per direction), or the
        equivalent RMS of a named quantity, with bifurcation curves drawn over the cells;
        returns the Figure.

        Parameters
        ----------
        outputs : str, optional
            A quantity of ``equivalent_rms`` to draw instead of the regimes.
        ax : Axes or array of Axes, optional
            One per direction (default a new figure).
        curves : BifurcationCurve or sequence of them, optional
            Drawn over every panel with the stored :attr:`curves`: each curve in the map's
            two parameters (its two parameters matched to the axes in either order), its
            special points (cusps, fold–Neimark–Sacker points, …) marked, one legend of
            regimes, curves and point kinds.

        Raises
        ------
        ParameterError
            A curve whose two parameters are not the map's (naming both).
        ParameterTypeError
            ``curves`` not a BifurcationCurve or a sequence of them.
        UnknownOutputError
            ``outputs`` not a quantity of the map.
        """
        from ridelab.plot.periodic import plot_regime_map
        from ridelab.plot.regime_curves import draw_curves

        names = _check_quantities(self, outputs, default=())
        for n in names:
            if n not in self.equivalent_rms:
                raise UnknownOutputError(
                    f"{n!r}: the map holds {', '.join(self.equivalent_rms)}"
                )
        drawn = [*self.curves, *check_curves(curves, self.x_parameter, self.y_parameter)]
        fig = plot_regime_map(self, names[0] if names else None, ax=ax)
        nd = len(self.directions)
        axes = list(np.atleast_1d(ax).ravel()[:nd]) if ax is not None else fig.axes[:nd]
        paths = [curve_axes(c, self.x_parameter, self.y_parameter) for c in drawn]
        for a in axes:
            a.set_xlabel(parameter_label(self.x_parameter, self.x_unit))
            a.set_ylabel(parameter_label(self.y_parameter, self.y_unit))
            if drawn:
                x0, x1, y0, y1 = a.get_xlim() + a.get_ylim()
                draw_curves(a, drawn, paths)
                a.set_xlim(x0, x1)  # the map's extent: a curve beyond it is clipped
                a.set_ylim(y0, y1)
        return fig
