"""Two-objective design of a vehicle on a random road: :func:`pareto` (an ε-constraint scan).

With metrics ``m1`` and ``m2`` (the names of :mod:`ridelab.optimization.optimum`: an output's
RMS, ``"weighted:<output>"``, ``"ratio:<output>"``), the front is traced by

1. the two single-objective optima ``a = argmin m1`` and ``b = argmin m2``
   (:func:`ridelab.optimization.optimize`, exact adjoint gradients);
2. the range ``ε`` from ``m2(a)`` down to ``m2(b)`` in ``n`` equal steps;
3. at each interior ``ε``: ``min m1`` subject to ``m2 <= ε``, started from the previous point
   (the front is continuous in ``ε``, so each start is close to its optimum).

The end points are *lexicographic* optima, so that neither is dominated where a single-objective
optimum is not unique (e.g. the quarter car's working space under white road velocity does not
depend on the spring rate): the first end point is ``min m2`` subject to
``m1 <= m1(a)·(1 + END_SLACK)`` started at ``a``, the last ``min m1`` subject to
``m2 <= m2(b)·(1 + END_SLACK)`` started at ``b``. Each equals its single-objective optimum's
metric to ``END_SLACK`` (relative) and is otherwise the best point there.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ridelab import validation as V
from ridelab.errors import ConvergenceError, ParameterTypeError, parameter_error
from ridelab.model.system import check_model
from ridelab.model.vehicle import VehicleModel
from ridelab.optimization.optimum import (
    RATIO_PREFIX,
    WEIGHTED_PREFIX,
    Optimum,
    _check_metric,
    _Metrics,
    optimize,
)
from ridelab.results.base import Result, frozen_array, frozen_map
from ridelab.road.spectral import SpectralRoad

__all__ = ["ParetoFront", "pareto", "END_SLACK"]

#: relative slack of the lexicographic end points (module docstring)
END_SLACK = 1e-9
#: the optimizer methods that take constraints
_METHODS = ("SLSQP", "trust-constr")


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
        Metric evaluations (each one sensitivity analysis) of the whole scan.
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

    def __post_init__(self) -> None:
        object.__setattr__(self, "epsilon", frozen_array(self.epsilon))

    def __len__(self) -> int:
        return len(self.points)

    @property
    def success(self) -> bool:
        """True when every point converged."""
        return all(s == "converged" for s in self.statuses)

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


def _check_objectives(model, objectives, f) -> tuple[str, str]:
    if isinstance(objectives, str) or not isinstance(objectives, Sequence):
        raise ParameterTypeError(f"objectives = {objectives!r}: expected two metric names, "
                                 "e.g. ('weighted:body_acc', 'sws')")  # fmt: skip
    names = tuple(objectives)
    if len(names) != 2 or names[0] == names[1]:
        raise parameter_error("objectives", names, "must be two different metric names")
    for k, name in enumerate(names):
        _check_metric(model, name, f"objectives[{k}]", f)
    return names[0], names[1]


def pareto(
    model: VehicleModel,
    road: SpectralRoad,
    *,
    speed: float,
    objectives: Sequence[str] = ("weighted:body_acc", "sws"),
    parameters: Sequence[str],
    bounds: Mapping[str, tuple[float, float]] | Sequence[tuple[float, float]],
    n: int = 15,
    method: str = "SLSQP",
    start: Mapping[str, float] | None = None,
    analysis: str = "lyapunov",
    f=None,
    options: Mapping[str, Any] | None = None,
    maxiter: int = 100,
    tol: float = 1e-10,
) -> ParetoFront:
    """Pareto front of two random-response metrics by an ε-constraint scan (module docstring).

    Parameters
    ----------
    model : VehicleModel
        The vehicle (linearized about its static equilibrium at every point).
    road : SpectralRoad
        The road.
    speed : float
        Vehicle speed, m/s.
    objectives : pair of str
        The two metrics ``(m1, m2)`` to minimize (names of :func:`ridelab.optimize`:
        ``"body_acc"``, ``"weighted:body_acc"`` (needs ``f``), ``"sws"``, ``"ratio:dtl"`` …).
    parameters : sequence of str
        Parameter paths to vary.
    bounds : mapping of str to (float, float), or sequence of pairs
        ``(lo, hi)`` of each parameter, its unit.
    n : int
        Points on the front (>= 2), end points included.
    method : {"SLSQP", "trust-constr"}
        :func:`scipy.optimize.minimize` method.
    start : mapping of str to float, optional
        Start of the two single-objective optimizations (default the model's values).
    analysis, f, options, maxiter, tol
        As :func:`ridelab.optimize` (``f`` in Hz).

    Returns
    -------
    ParetoFront
        ``points`` (designs), ``values[m1]``, ``values[m2]`` (metric units), ``epsilon``,
        ``statuses``, the optimizations behind them; ``plot()``, ``to_dataframe()``,
        ``summary()``.

    Raises
    ------
    ParameterError
        Bad objectives (not two different metrics), ``n``, ``method``, bounds;
        as :func:`ridelab.optimize`.
    ConvergenceError
        A single-objective optimum (an end of the ε range) did not converge.

    Notes
    -----
    Where the two metrics do not conflict (``m2(argmin m1) <= m2(argmin m2)·(1 + END_SLACK)``)
    the front is the one point ``argmin m1``. Interior points that end infeasible or
    unconverged keep their status in ``statuses``; the scan goes on from the last converged
    point.

    Examples
    --------
    >>> import ridelab as rl
    >>> car = rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})
    >>> road = rl.spectral.filtered_iso8608(2.56e-4, n_cut=0.01)
    >>> front = rl.pareto(car, road, speed=20.0, objectives=("body_acc", "sws"),
    ...                   parameters=["suspension_damper.c1"],
    ...                   bounds={"suspension_damper.c1": (300.0, 5000.0)}, n=5)
    >>> len(front), front.success
    (5, True)
    >>> bool(all(front.values["sws"][1:] < front.values["sws"][:-1]))
    True
    """
    check_model(model)
    if f is not None:
        f = V.frequency_grid("f", f)
    m1, m2 = _check_objectives(model, objectives, f)
    n = V.integer("n", n, 2)
    V.choice("method", method, _METHODS)
    kw: dict[str, Any] = dict(speed=speed, parameters=parameters, bounds=bounds, method=method,
                              analysis=analysis, f=f, options=options, maxiter=maxiter,
                              tol=tol)  # fmt: skip
    a = optimize(model, road, objective=m1, start=start, **kw)
    b = optimize(model, road, objective=m2, start=start, **kw)
    for opt, name in ((a, m1), (b, m2)):
        if not opt.success:
            raise ConvergenceError(f"pareto: the single-objective optimum of {name!r} did not "
                                   f"converge ({opt.status}: {opt.message})")  # fmt: skip
    metric_options = {"analysis": analysis, "f": f, "options": options}
    hi_eps = _evaluate(model, road, speed, m2, a.parameters, metric_options)
    lo_eps = b.objective
    single = (a, b)
    evals = a.n_evaluations + b.n_evaluations
    opts, eps = _scan(model, road, m1, m2, a, b, hi_eps, lo_eps, n, kw)
    evals += sum(o.n_evaluations for o in opts)
    return _front(model, road, speed, (m1, m2), opts, single, eps, evals, method,
                  metric_options)  # fmt: skip


def _scan(model, road, m1, m2, a, b, hi_eps, lo_eps, n, kw):
    """The ε-constraint optimizations from ``argmin m1`` (``a``) to ``argmin m2`` (``b``)
    (module docstring) and their bounds on ``m2``."""
    if hi_eps <= lo_eps * (1.0 + END_SLACK):
        opts = [a]
        eps = np.array([hi_eps])
    else:
        first = optimize(model, road, objective=m2, start=a.parameters,
                         constraints={m1: ("<=", a.objective * (1.0 + END_SLACK))},
                         **kw)  # fmt: skip
        opts = [first]
        eps = np.linspace(hi_eps, lo_eps, n)
        prev = first
        for e in eps[1:-1]:
            o = optimize(model, road, objective=m1, start=prev.parameters,
                         constraints={m2: ("<=", float(e))}, **kw)  # fmt: skip
            opts.append(o)
            if o.success:
                prev = o
        last = optimize(model, road, objective=m1, start=b.parameters,
                        constraints={m2: ("<=", lo_eps * (1.0 + END_SLACK))}, **kw)  # fmt: skip
        opts.append(last)
        eps = eps.copy()
        eps[-1] = lo_eps * (1.0 + END_SLACK)
    return opts, eps


def _evaluate(model, road, speed, metric: str, params: Mapping[str, float],
              metric_options: Mapping[str, Any]) -> float:  # fmt: skip
    """One metric of the design ``params`` (path → value), as :func:`ridelab.optimize`
    evaluates it."""
    ev = _Metrics(model, road, speed, [metric], list(params), metric_options["analysis"],
                  metric_options["f"], metric_options["options"])  # fmt: skip
    return float(ev(np.array([params[p] for p in params], float))[0][metric])


def _front(model, road, speed, names, opts, single, eps, evals, method, metric_options):
    m1, m2 = names
    a = single[0]
    values = {m1: np.empty(len(opts)), m2: np.empty(len(opts))}
    for i, o in enumerate(opts):
        for m in names:
            if m == o.objective_name:
                values[m][i] = o.objective
            elif m in o.constraints:
                values[m][i] = o.constraints[m]
            else:  # the single-point front (non-conflicting metrics): m2 at argmin m1
                values[m][i] = _evaluate(model, road, speed, m, o.parameters, metric_options)
    units = dict(a.units)
    for m in names:
        units[m] = _unit(model, m)
    return ParetoFront(
        outputs=(m1, m2),
        units=frozen_map(units),
        parameter_names=tuple(a.parameters),
        points=tuple(frozen_map(dict(o.parameters)) for o in opts),
        values=frozen_map(values),
        epsilon=np.asarray(eps, float),
        statuses=tuple(o.status for o in opts),
        optima=tuple(opts),
        single=tuple(single),
        n_evaluations=int(evals),
        method=method,
        model=model,
        road=road,
        metric_options=frozen_map(metric_options),
        model_name=model.name,
        speed=float(speed),
    )


def _unit(model: VehicleModel, metric: str) -> str:
    if metric.startswith(WEIGHTED_PREFIX):
        return "m/s^2"
    if metric.startswith(RATIO_PREFIX):
        return "-"
    return model.output(metric).unit
