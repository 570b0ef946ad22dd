"""The result of a Pareto scan: :class:`ParetoFront` (:func:`ridelab.pareto`, by the
ε-constraint scan of :mod:`ridelab.optimization.pareto` or NSGA-II of
:mod:`ridelab.optimization.nsga`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import ParameterTypeError, parameter_error
from ridelab.model.vehicle import VehicleModel
from ridelab.optimization._metrics import WEIGHTED_PREFIX, _Metrics
from ridelab.optimization.optimum import Optimum
from ridelab.results.base import Result, frozen_array

__all__ = ["ParetoFront"]


def _criterion_of(tradeoff, metric: str) -> str | None:
    """The :class:`~ridelab.control.Tradeoff` criterion that measures ``metric``, if any."""
    crit = dict(tradeoff.criteria_outputs)
    if metric.startswith(WEIGHTED_PREFIX):
        return "comfort" if crit.get("comfort") == (metric[len(WEIGHTED_PREFIX) :],) else None
    for name in ("working_space", "dtl"):
        if crit.get(name) == (metric,):
            return name
    return None


@dataclass(frozen=True, eq=False)
class ParetoFront(Result):
    """The result of :func:`pareto`: the non-dominated designs of two metrics.

    Attributes
    ----------
    outputs : tuple of str
        The two metric names ``(m1, m2)``; ``units`` their units and the parameters'.
    parameter_names : tuple of str
        The parameter paths varied.
    points : tuple of dict
        Each point's design, path → value (SI), ordered from ``argmin m1`` to ``argmin m2``.
    values : mapping of str to ndarray
        Each metric at each point, shape (n_points,), metric unit.
    epsilon : ndarray
        The bound on ``m2`` of each point (the end points: their lexicographic bounds), m2 unit.
    statuses : tuple of str
        Each point's :attr:`Optimum.status`.
    optima : tuple of Optimum
        Each point's optimization (repr hidden).
    single : tuple of Optimum
        The two single-objective optima (``argmin m1``, ``argmin m2``).
    n_evaluations : int
        Design evaluations (each one sensitivity analysis per case) of the whole scan.
    method : str
        ``"SLSQP"``, ``"trust-constr"`` (the ε-constraint scan) or ``"nsga2"``.
    route : str
        Route of the metrics (:attr:`Optimum.route`).
    computed : int
        Evaluations computed in this run (the rest replayed from a journal).
    """

    analysis: ClassVar[str] = "pareto"
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    parameter_names: tuple[str, ...]
    points: tuple[Mapping[str, float], ...]
    values: Mapping[str, np.ndarray]
    epsilon: np.ndarray
    statuses: tuple[str, ...]
    optima: tuple[Optimum, ...] = field(repr=False)
    single: tuple[Optimum, ...] = field(repr=False)
    n_evaluations: int
    method: str
    model: VehicleModel = field(repr=False)
    road: Any = field(repr=False)
    metric_options: Mapping[str, Any] = field(repr=False)
    model_name: str = ""
    speed: float = 0.0
    route: str = "lyapunov"
    computed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "epsilon", frozen_array(self.epsilon))

    def __len__(self) -> int:
        return len(self.points)

    @property
    def success(self) -> bool:
        """True when every point converged (or, by NSGA-II, is non-dominated)."""
        return all(s in ("converged", "non-dominated") for s in self.statuses)

    def to_xarray(self):
        """A Dataset over ``point``: one variable per parameter and per metric, ``epsilon``
        and ``status``; units in ``attrs``."""
        import xarray as xr

        k = np.arange(len(self.points))
        data: dict[str, Any] = {p: ("point", [pt[p] for pt in self.points])
                                for p in self.parameter_names}  # fmt: skip
        data.update({m: ("point", np.asarray(self.values[m])) for m in self.outputs})
        data["epsilon"] = ("point", np.asarray(self.epsilon))
        data["status"] = ("point", np.asarray(self.statuses, dtype=object))
        ds = xr.Dataset(data, coords={"point": k})
        for name in (*self.parameter_names, *self.outputs):
            ds[name].attrs["units"] = self.units[name]
        ds["epsilon"].attrs["units"] = self.units[self.outputs[1]]
        ds["status"].attrs["units"] = "-"
        ds.attrs.update(model=self.model_name, speed_m_s=self.speed, method=self.method)
        return ds

    def summary(self) -> dict[str, Any]:
        """The front: metric values and designs per point, statuses, evaluations."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "method": self.method,
            "route": self.route,
            "parameters": [dict(p) for p in self.points],
            "values": {m: [float(v) for v in self.values[m]] for m in self.outputs},
            "statuses": list(self.statuses),
            "n_points": len(self.points),
            "n_evaluations": self.n_evaluations,
        }

    def _sweep(self, sweep: Mapping[str, Any]) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
        if not (isinstance(sweep, Mapping) and len(sweep) == 1):
            raise parameter_error("sweep", sweep, "must be one {path: values}")
        ((path, vals),) = sweep.items()
        vals = np.asarray(vals, float).ravel()
        if vals.size < 2 or not np.all(np.isfinite(vals)):
            raise parameter_error("sweep", dict(sweep), "needs at least 2 finite values")
        opts = dict(self.metric_options)
        ev = _Metrics(self.model, self.road, self.speed, list(self.outputs), [path],
                      opts["analysis"], opts["f"], opts["options"])  # fmt: skip
        m1, m2 = np.empty(vals.size), np.empty(vals.size)
        for i, v in enumerate(vals):
            got, _ = ev(np.array([v]))
            m1[i], m2[i] = got[self.outputs[0]], got[self.outputs[1]]
        return path, vals, m1, m2

    def plot(self, outputs=None, ax=None, *, overlay=None, sweep=None):
        """The front, ``m1`` over ``m2``; returns the figure.

        Parameters
        ----------
        outputs : None
            Unused (the two metrics are always drawn); for the result protocol.
        ax : matplotlib Axes, optional
        overlay : Tradeoff, optional
            A :func:`ridelab.control.tradeoff` result of the same road and speed: its passive
            and active (LQR) points drawn beside the front, by the criteria that measure the
            two metrics (``"weighted:<comfort output>"`` → comfort, the working-space and
            tyre-load outputs → theirs).
        sweep : mapping of str to array_like, optional
            ``{path: values}``: a one-parameter passive sweep of the front's model (e.g. the
            damping), evaluated with the same metrics and drawn as a line.
        """
        from ridelab.optimization._figure import panels

        m1, m2 = self.outputs
        fig, axes = panels(1, ax)
        a = axes[0]
        a.plot(self.values[m2], self.values[m1], "o-", ms=4, lw=1.2, label="Pareto front")
        if sweep is not None:
            path, vals, s1, s2 = self._sweep(sweep)
            a.plot(s2, s1, "--", lw=0.9, color="0.4",
                   label=f"passive sweep {path} {vals[0]:.4g}–{vals[-1]:.4g}")  # fmt: skip
        if overlay is not None:
            self._overlay(a, overlay)
        a.set_xlabel(f"{m2} [{self.units[m2]}]")
        a.set_ylabel(f"{m1} [{self.units[m1]}]")
        a.set_title(f"{self.model_name}: Pareto front at {self.speed:.4g} m/s", fontsize=9)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
        return fig

    def _overlay(self, a, overlay) -> None:
        from ridelab.control.tradeoff_result import Tradeoff

        if not isinstance(overlay, Tradeoff):
            raise ParameterTypeError(f"overlay = {overlay!r}: expected a "
                                     "ridelab.control.tradeoff result")  # fmt: skip
        c1, c2 = (_criterion_of(overlay, m) for m in self.outputs)
        if c1 is None or c2 is None:
            raise parameter_error("overlay", "Tradeoff", f"its criteria "
                                  f"{dict(overlay.criteria_outputs)} do not measure the "
                                  f"metrics {list(self.outputs)}")  # fmt: skip
        kinds = np.asarray(overlay.kinds)
        y, x = overlay.criterion(c1), overlay.criterion(c2)
        for kind, style in (("passive", "s"), ("active", "^"), ("semi-active", "v")):
            sel = kinds == kind
            if np.any(sel):
                order = np.argsort(x[sel])
                label = "LQR (active bound)" if kind == "active" else f"tradeoff: {kind}"
                a.plot(x[sel][order], y[sel][order], style + ":", ms=3, lw=0.8, label=label)
