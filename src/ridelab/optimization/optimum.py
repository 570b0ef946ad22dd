"""Gradient-based design of a vehicle on a random road: :func:`optimize`.

Metrics
-------
A *metric* is named by a string:

``"<output>"`` (e.g. ``"body_acc"``, ``"sws"``, ``"dtl_front"``)
    the RMS of that output, output unit, by the route of ``analysis`` (``"lyapunov"``: over the
    whole frequency axis; ``"pem"``: the trapezoidal integral over ``f``);
``"weighted:<output>"`` (e.g. ``"weighted:body_acc"``)
    the ISO 2631-1 Wk-weighted RMS a_w (0.5–80 Hz) of an m/s² acceleration output, m/s²,
    always by PEM on ``f`` (a frequency weighting has no Lyapunov form here);
``"ratio:<output>"`` (e.g. ``"ratio:dtl"``)
    the RMS of a dynamic-tyre-load output over that tyre's static load, dimensionless (the
    ``dtl_ratio`` of :class:`~ridelab.results.RandomResponse`); the static load's own
    parameter derivative (masses, geometry) enters its gradient, by central differences of the
    static equilibrium.

The objective is one metric, each constraint a metric with ``("<=", limit)`` or
``(">=", limit)`` (limit in the metric's unit). Every metric and its exact gradient come from
:func:`ridelab.optimization.sensitivity`; :func:`scipy.optimize.minimize` searches the parameters
scaled to ``[0, 1]`` by their bounds, the objective scaled by its value at the start and each
constraint by its limit.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError, ParameterTypeError, UnknownOutputError, parameter_error
from ridelab.model.system import check_model
from ridelab.model.vehicle import VehicleModel
from ridelab.optimization._matrices import parameter_unit, parameter_values
from ridelab.optimization._metrics import (
    RATIO_PREFIX,
    WEIGHTED_PREFIX,
    Case,
    Evaluator,
    base_metric,
    check_cases,
)
from ridelab.results.base import Result, frozen_map
from ridelab.road.spectral import SpectralRoad

__all__ = ["Optimum", "optimize", "METHODS", "STATUSES", "WEIGHTED_PREFIX", "RATIO_PREFIX"]

#: scipy.optimize.minimize methods that take the bounds and (except L-BFGS-B) constraints
METHODS = ("SLSQP", "trust-constr", "L-BFGS-B")
#: what :attr:`Optimum.status` may say
STATUSES = ("converged", "infeasible", "max-iterations", "failed")
#: relative violation of a constraint (share of |limit|) above which the result is infeasible
FEASIBILITY_TOL = 1e-6


@dataclass(frozen=True)
class Optimum(Result):
    """The result of :func:`optimize` (see its Returns): the optimal parameters, the metrics
    and their gradients there, the status and the history of every metric evaluation.

    ``outputs`` are the metric names (objective first, then the constraints) and ``units``
    the unit of each metric and parameter.
    """

    analysis: ClassVar[str] = "optimize"
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    parameters: Mapping[str, float]
    objective: float
    objective_name: str
    objective_gradient: Mapping[str, float]
    constraints: Mapping[str, float]
    constraint_limits: Mapping[str, tuple[str, float]]
    constraint_gradients: Mapping[str, Mapping[str, float]]
    violations: Mapping[str, float]
    status: str
    message: str
    history: tuple[Mapping[str, float], ...]
    n_evaluations: int
    start: Mapping[str, float]
    bounds: Mapping[str, tuple[float, float]]
    method: str
    model: VehicleModel = field(repr=False)
    model_name: str = ""
    speed: float = 0.0
    road: Any = field(default=None, repr=False)
    route: str = "lyapunov"
    cases: tuple[Case, ...] = field(default=(), repr=False)
    case_values: tuple[Mapping[str, float], ...] = field(default=(), repr=False)
    metrics: tuple[str, ...] = ()

    @property
    def success(self) -> bool:
        """True when ``status == "converged"``."""
        return self.status == "converged"

    def to_xarray(self):
        """The history as a Dataset over ``evaluation`` (one variable per parameter and per
        metric, units in ``attrs``); the optimum and the status in ``attrs``."""
        import xarray as xr

        n = len(self.history)
        names = [*self.parameters, *self.outputs]
        ds = xr.Dataset(
            {k: ("evaluation", [h.get(k, np.nan) for h in self.history]) for k in names},
            coords={"evaluation": np.arange(n)},
        )
        for k in names:
            ds[k].attrs["units"] = self.units[k]
        ds.attrs.update(
            model=self.model_name, speed_m_s=self.speed, status=self.status,
            objective=self.objective_name, method=self.method, route=self.route,
        )  # fmt: skip
        return ds

    def summary(self) -> dict[str, Any]:
        """The optimum: parameters, objective, constraints (values, limits, violations),
        status, message, number of evaluations."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "method": self.method,
            "route": self.route,
            "cases": [{"road": repr(c.road), "speed_m_s": c.speed, "weight": c.weight,
                       "route": c.analysis} for c in self.cases],
            "case_values": [dict(v) for v in self.case_values],
            "status": self.status,
            "message": self.message,
            "parameters": dict(self.parameters),
            "objective": {self.objective_name: self.objective},
            "objective_gradient": dict(self.objective_gradient),
            "constraints": dict(self.constraints),
            "constraint_limits": {k: list(v) for k, v in self.constraint_limits.items()},
            "violations": dict(self.violations),
            "n_evaluations": self.n_evaluations,
        }

    def verify(self, n: int = 16, *, duration: float = 60.0, dt: float = 1e-3, seed=0,
               confidence: float = 0.99, case: int = 0, **monte_carlo_kw):  # fmt: skip
        """A Monte Carlo of the optimal model on the road and speed of case ``case`` (0: the
        only one of a single-road problem), each metric's interval beside its predicted value
        (:func:`ridelab.optimization.verify_optimum`)."""
        from ridelab.optimization.verify import verify_optimum

        return verify_optimum(self, n=n, duration=duration, dt=dt, seed=seed,
                              confidence=confidence, case=case, **monte_carlo_kw)  # fmt: skip

    def plot(self, outputs=None, ax=None):
        """Each metric over the evaluations (constraint limits dashed); returns the figure."""
        from ridelab.optimization._figure import panels
        from ridelab.results.base import check_output_names

        outputs = check_output_names(self, outputs)
        fig, axes = panels(len(outputs), ax)
        k = np.arange(len(self.history))
        for a, name in zip(axes, outputs, strict=False):
            a.plot(k, [h[name] for h in self.history], marker=".", lw=0.8)
            if name in self.constraint_limits:
                op, limit = self.constraint_limits[name]
                a.axhline(limit, ls="--", color="k", lw=0.8, label=f"limit {op} {limit:.4g}")
                a.legend(fontsize=7)
            a.set_xlabel("metric evaluation [-]")
            a.set_ylabel(f"{name} [{self.units[name]}]")
            a.set_title(f"{name}: {'objective' if name == self.objective_name else 'constraint'}",
                        fontsize=9)  # fmt: skip
            a.grid(True, alpha=0.3)
        fig.suptitle(f"{self.model_name}: optimization ({self.method}) — {self.status}",
                     fontsize=10)  # fmt: skip
        return fig


def _check_metric(model: VehicleModel, name: Any, role: str, f=None) -> str:
    if not isinstance(name, str):
        raise ParameterTypeError(f"{role} = {name!r}: expected a metric name such as 'body_acc' "
                                 "or 'weighted:body_acc'")  # fmt: skip
    out = name
    for prefix in (WEIGHTED_PREFIX, RATIO_PREFIX):
        if name.startswith(prefix):
            out = name[len(prefix) :]
    try:
        o = model.output(out)
    except UnknownOutputError as exc:
        raise UnknownOutputError(f"{role} {name!r}: {exc}") from None
    if name.startswith(RATIO_PREFIX) and (o.kind != "dynamic_tyre_load" or o.element is None):
        raise parameter_error(role, name, "a ratio metric needs a dynamic-tyre-load output "
                              f"({out!r} is a {o.kind})")  # fmt: skip
    if name.startswith(WEIGHTED_PREFIX):
        if not (o.kind == "acceleration" and o.unit == "m/s^2"):
            raise parameter_error(role, name, "a Wk-weighted metric needs an m/s² acceleration "
                                  f"output ({out!r} is a {o.kind} in {o.unit})")  # fmt: skip
    return name


def _check_constraints(model, constraints, f) -> dict[str, tuple[str, float]]:
    if constraints is None:
        return {}
    if not isinstance(constraints, Mapping):
        raise ParameterTypeError(f"constraints = {constraints!r}: expected a mapping metric -> "
                                 "(op, limit), e.g. {'sws': ('<=', 0.012)}")  # fmt: skip
    out = {}
    for name, spec in constraints.items():
        _check_metric(model, name, "constraint", f)
        if not (isinstance(spec, Sequence) and len(spec) == 2 and spec[0] in ("<=", ">=")):
            raise parameter_error(f"constraints[{name!r}]", spec,
                                  "must be ('<=', limit) or ('>=', limit)")  # fmt: skip
        limit = V.real(f"constraints[{name!r}] limit", spec[1], "the metric's unit", "positive")
        out[name] = (spec[0], limit)
    return out


def _check_bounds(parameters, bounds, start) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(bounds, Mapping):
        missing = [p for p in parameters if p not in bounds]
        extra = [b for b in bounds if b not in parameters]
        if missing or extra:
            raise parameter_error("bounds", dict(bounds), f"must give (lo, hi) for exactly the "
                                  f"parameters {list(parameters)}")  # fmt: skip
        pairs = [bounds[p] for p in parameters]
    elif isinstance(bounds, Sequence) and len(bounds) == len(parameters):
        pairs = list(bounds)
    else:
        raise parameter_error("bounds", bounds, "must be a mapping path -> (lo, hi) or one "
                              "(lo, hi) per parameter")  # fmt: skip
    lo, hi = np.empty(len(parameters)), np.empty(len(parameters))
    for i, (p, pair) in enumerate(zip(parameters, pairs, strict=True)):
        if not (isinstance(pair, Sequence) and len(pair) == 2):
            raise parameter_error(f"bounds[{p!r}]", pair, "must be a pair (lo, hi)")
        a = V.real(f"bounds[{p!r}] lo", pair[0], "the parameter's unit")
        b = V.real(f"bounds[{p!r}] hi", pair[1], "the parameter's unit")
        if not a < b:
            raise parameter_error(f"bounds[{p!r}]", pair, "must satisfy lo < hi")
        if not a <= start[p] <= b:
            raise parameter_error(f"bounds[{p!r}]", pair,
                                  f"excludes the start value {start[p]!r}")  # fmt: skip
        lo[i], hi[i] = a, b
    return lo, hi


def optimize(
    model: VehicleModel,
    road: SpectralRoad | Sequence[SpectralRoad] | None = None,
    *,
    speed: float | Sequence[float] | None = None,
    objective: str,
    constraints: Mapping[str, tuple[str, float]] | None = None,
    parameters: Sequence[str],
    bounds: Mapping[str, tuple[float, float]] | Sequence[tuple[float, float]],
    cases: Sequence[tuple] | None = None,
    weights: Sequence[float] | None = None,
    method: str = "SLSQP",
    start: Mapping[str, float] | None = None,
    analysis: str | None = None,
    f=None,
    options: Mapping[str, Any] | None = None,
    maxiter: int = 100,
    tol: float = 1e-10,
    journal=None,
) -> Optimum:
    """Minimize a random-response metric over parameter paths, subject to metric constraints.

    Parameters
    ----------
    model : VehicleModel
        The vehicle (linearized about its static equilibrium at every point).
    road : SpectralRoad or sequence of SpectralRoad, optional
        The road; a list gives one case per road (with ``speed`` one number or one per road).
    speed : float or sequence of float, optional
        Vehicle speed, m/s; a list gives one case per speed.
    objective : str
        Metric to minimize (module docstring: ``"body_acc"`` = its RMS, ``"weighted:body_acc"``
        = its ISO 2631-1 Wk-weighted RMS); over several cases, its weighted sum
        ``Σ w_k m_k``.
    constraints : mapping of str to (str, float), optional
        ``{metric: ("<=" | ">=", limit)}``, limit in the metric's unit (> 0), e.g.
        ``{"sws": ("<=", 0.012)}`` (m); over several cases it holds in each (one row
        ``"sws@k"`` per case ``k``).
    parameters : sequence of str
        Parameter paths to vary (``"suspension_damper.c1"`` …), numbers.
    bounds : mapping of str to (float, float), or sequence of pairs
        ``(lo, hi)`` of each parameter, its unit; they must contain the start.
    cases : sequence of (road, speed, weight), optional
        A weighted set of roads and speeds instead of ``road``/``speed``/``weights``
        (speed m/s, weight > 0, -).
    weights : sequence of float, optional
        Weight of each case of ``road``/``speed`` lists (> 0; default ``1/K`` each).
    method : {"SLSQP", "trust-constr", "L-BFGS-B"}
        :func:`scipy.optimize.minimize` method (L-BFGS-B without constraints only).
    start : mapping of str to float, optional
        Start values (default the model's).
    analysis : {None, "lyapunov", "pem"}
        Route of the unweighted RMS metrics (:func:`ridelab.optimization.sensitivity`). None
        (default): per case, ``"lyapunov"`` where the road's shaping filter is exact (a
        :func:`ridelab.spectral.filtered_iso8608` road), ``"pem"`` otherwise (e.g. an ISO
        8608 road, whose first-order filter is an approximation that biases the optimum);
        :attr:`Optimum.route` says which.
    f : array_like, optional
        Frequency grid, Hz, of PEM and of weighted metrics (default: 2000 geometric points
        over the road's band ``n_min·v``–``n_max·v``; a road without a finite band needs it).
    options : mapping, optional
        :class:`ridelab.options.LyapunovOptions` fields for the Lyapunov route.
    maxiter : int
        Iteration limit of the optimizer.
    tol : float
        Tolerance of the optimizer on the scaled objective (its value at the start is 1).
    journal : Journal, optional
        A :class:`ridelab.optimization.journal.Journal`: each design evaluation is looked up
        there first and added when computed (a resumable run).

    Returns
    -------
    Optimum
        ``parameters`` (path → value at the optimum, SI), ``objective`` (metric unit),
        ``constraints`` (metric → value at the optimum) with ``constraint_gradients`` and
        ``objective_gradient`` (metric unit per parameter unit), ``violations`` (metric →
        amount by which its limit is exceeded, 0 when met), ``status`` (``"converged"``,
        ``"infeasible"``, ``"max-iterations"``, ``"failed"``), ``message``, ``history`` (one
        row per metric evaluation: parameters and metrics), ``n_evaluations``, ``model``
        (the model with the optimal parameters), ``route`` (``"lyapunov"``, ``"pem"`` or
        ``"lyapunov+pem"``), ``cases`` and ``case_values`` (each case's metrics at the
        optimum).

    Raises
    ------
    ParameterError
        Bad bounds (not ``lo < hi``, or excluding the start), constraints, method, analysis,
        cases or weights; PEM or a weighted metric without ``f`` on a road without a band.
    UnknownOutputError, UnknownParameterError, ParameterTypeError
        As :func:`ridelab.optimization.sensitivity`.

    Notes
    -----
    Parameters are scaled to ``x = (p − lo)/(hi − lo)``; the objective by its start value; a
    constraint ``m <= L`` becomes ``(L − m)/L >= 0``. The gradients are exact (adjoint), so the
    optimizer converges to ``tol``. A result whose constraints are violated by more than
    ``1e-6·|limit|`` is reported ``"infeasible"`` with the violations — never as an optimum.

    Examples
    --------
    >>> import ridelab as rl
    >>> car = rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})
    >>> road = rl.spectral.filtered_iso8608(2.56e-4, n_cut=0.01)
    >>> opt = rl.optimize(car, road, speed=20.0, objective="body_acc",
    ...                   constraints={"sws": ("<=", 0.02)},
    ...                   parameters=["suspension_damper.c1"],
    ...                   bounds={"suspension_damper.c1": (300.0, 5000.0)})
    >>> opt.status
    'converged'
    """
    prob = problem(model, road, speed=speed, cases=cases, weights=weights,
                   objective=objective, constraints=constraints, parameters=parameters,
                   bounds=bounds, method=method, start=start, analysis=analysis, f=f,
                   options=options, maxiter=maxiter, tol=tol)  # fmt: skip
    return solve(prob, journal=journal)


@dataclass(frozen=True, eq=False)
class Problem:
    """A validated design problem (:func:`problem`): what :func:`solve` minimizes.

    ``constraints`` maps each metric to ``(op, limit)``; it holds in every case, or on the
    weighted sum for the metrics in ``summed``. ``lo``, ``hi``: the bounds, parameter units.
    """

    model: VehicleModel
    cases: tuple[Case, ...]
    objective: str
    constraints: Mapping[str, tuple[str, float]]
    parameters: tuple[str, ...]
    lo: np.ndarray
    hi: np.ndarray
    start: Mapping[str, float]
    method: str
    maxiter: int
    tol: float
    options: Any = None
    summed: tuple[str, ...] = ()

    def with_(self, **changes) -> Problem:
        """A copy with fields changed (a new objective, constraints, start …)."""
        from dataclasses import replace

        return replace(self, **changes)

    def evaluator(self, journal=None) -> Evaluator:
        """The :class:`~ridelab.optimization._metrics.Evaluator` of this problem."""
        return Evaluator(self.model, self.cases, self.objective, list(self.constraints),
                         self.parameters, self.options, summed=self.summed,
                         journal=journal)  # fmt: skip


def problem(model, road=None, *, speed=None, cases=None, weights=None, objective,
            constraints=None, parameters, bounds, method="SLSQP", start=None, analysis=None,
            f=None, options=None, maxiter=100, tol=1e-10) -> Problem:  # fmt: skip
    """The checked :class:`Problem` of :func:`optimize`'s arguments (same meaning, same
    errors)."""
    check_model(model)
    V.choice("method", method, METHODS)
    _check_metric(model, objective, "objective")
    cons = _check_constraints(model, constraints, f)
    if cons and method == "L-BFGS-B":
        raise parameter_error("method", method, "takes no constraints; use 'SLSQP' or "
                              "'trust-constr'")  # fmt: skip
    needs_grid = any(n.startswith(WEIGHTED_PREFIX) for n in (objective, *cons))
    case_list = check_cases(road, speed, cases, weights, analysis, f, needs_grid)
    maxiter = V.integer("maxiter", maxiter, 1)
    tol = V.real("tol", tol, "-", "positive")
    start_values = _check_start(parameter_values(model, parameters), start)
    pars = tuple(start_values)
    lo, hi = _check_bounds(pars, bounds, start_values)
    return Problem(model=model, cases=case_list, objective=objective, constraints=cons,
                   parameters=pars, lo=lo, hi=hi, start=start_values, method=method,
                   maxiter=maxiter, tol=tol, options=options)  # fmt: skip


def solve(prob: Problem, journal=None) -> Optimum:
    """Minimize a :class:`Problem` (:func:`optimize`); each design evaluation looked up in
    and added to ``journal`` (a :class:`~ridelab.optimization.journal.Journal`) where given."""
    ev = prob.evaluator(journal)
    x0 = (np.array([prob.start[p] for p in prob.parameters]) - prob.lo) / (prob.hi - prob.lo)
    res, p_opt = _minimize(ev, prob, x0)
    return _optimum(prob, ev, p_opt, res)


def _check_start(nominal: dict[str, float], start) -> dict[str, float]:
    """The start values: the model's, with ``start`` (path → value) applied."""
    start_values = dict(nominal)
    if start is not None:
        if not isinstance(start, Mapping):
            raise ParameterTypeError(f"start = {start!r}: expected a mapping path -> value")
        unknown = [p for p in start if p not in nominal]
        if unknown:
            raise parameter_error("start", dict(start), f"names {unknown} not in parameters")
        for p, v in start.items():
            start_values[p] = V.real(f"start[{p!r}]", v, "the parameter's unit")
    return start_values


def _minimize(ev: Evaluator, prob: Problem, x0: np.ndarray):
    """:func:`scipy.optimize.minimize` on the scaled problem (module docstring); returns the
    scipy result and the parameters it ended at (SI)."""
    from scipy.optimize import minimize

    lo, hi, objective, method = prob.lo, prob.hi, prob.objective, prob.method
    span = hi - lo

    def point(x):
        return lo + np.clip(x, 0.0, 1.0) * span

    v0, _ = ev(point(x0))
    scale = v0[objective] if v0[objective] > 0 else 1.0

    def fun(x):
        v, g = ev(point(x))
        return v[objective] / scale, g[objective] * span / scale

    scipy_cons = []
    for row in ev.rows():
        op, limit = prob.constraints[base_metric(row)]
        sign = 1.0 if op == "<=" else -1.0

        def c_fun(x, row=row, limit=limit, sign=sign):
            return sign * (limit - ev(point(x))[0][row]) / limit

        def c_jac(x, row=row, limit=limit, sign=sign):
            return -sign * ev(point(x))[1][row] * span / limit

        scipy_cons.append({"type": "ineq", "fun": c_fun, "jac": c_jac})
    kw: dict[str, Any] = {"method": method, "jac": True, "bounds": [(0.0, 1.0)] * len(x0)}
    if scipy_cons:
        kw["constraints"] = scipy_cons
    tol, maxiter = prob.tol, prob.maxiter
    if method == "SLSQP":
        kw["options"] = {"maxiter": maxiter, "ftol": tol}
    elif method == "trust-constr":
        kw["options"] = {"maxiter": maxiter, "gtol": tol, "xtol": tol, "barrier_tol": tol}
    else:
        kw["options"] = {"maxiter": maxiter, "ftol": tol, "gtol": tol}
    with warnings.catch_warnings():
        # trust-constr's quasi-Newton update warns when a step leaves the gradient unchanged
        # (a converged 1-D problem); benign
        warnings.filterwarnings("ignore", message="delta_grad == 0.0", category=UserWarning)
        res = minimize(fun, x0, **kw)
    return res, point(res.x)


def _status(res, violations, limits, values) -> tuple[str, str]:
    bad = {n: v for n, v in violations.items() if v > FEASIBILITY_TOL * limits[n][1]}
    scipy_msg = f"scipy.optimize.minimize: {res.message}"
    if bad:
        parts = [f"{n} = {values[n]:.6g} {limits[n][0]} {limits[n][1]:.6g} violated by {v:.3g}"
                 for n, v in bad.items()]  # fmt: skip
        return "infeasible", "no feasible point found: " + "; ".join(parts) + f" ({scipy_msg})"
    if res.success:
        return "converged", scipy_msg
    text = str(res.message).lower()
    if "iteration" in text and ("limit" in text or "exceed" in text or "maximum" in text):
        return "max-iterations", scipy_msg
    return "failed", scipy_msg


def metric_unit(model: VehicleModel, metric: str) -> str:
    """Unit of a metric (or a constraint row ``"<metric>@<k>"``): m/s² for weighted metrics,
    ``"-"`` for ratios, the output's unit otherwise."""
    metric = base_metric(metric)
    if metric.startswith(WEIGHTED_PREFIX):
        return "m/s^2"
    if metric.startswith(RATIO_PREFIX):
        return "-"
    return model.output(metric).unit


def _optimum(prob: Problem, ev: Evaluator, p_opt: np.ndarray, res) -> Optimum:
    model, pars, objective = prob.model, list(prob.parameters), prob.objective
    values, grads = ev(p_opt)
    rows = ev.rows()
    limits = {r: prob.constraints[base_metric(r)] for r in rows}
    violations = {}
    for r, (op, limit) in limits.items():
        excess = values[r] - limit if op == "<=" else limit - values[r]
        violations[r] = max(0.0, float(excess))
    status, message = _status(res, violations, limits, values)
    params = {p: float(v) for p, v in zip(pars, p_opt, strict=True)}
    names = (objective, *rows)
    units = {n: metric_unit(model, n) for n in names}
    units.update({p: parameter_unit(model, p) for p in pars})
    if not all(math.isfinite(values[n]) for n in names):  # pragma: no cover - defensive
        raise ParameterError(f"optimize: a metric is not finite at {params}: {values}")
    routes = sorted({c.analysis for c in prob.cases})

    def grad_map(name):
        return frozen_map(dict(zip(pars, map(float, grads[name]), strict=True)))

    return Optimum(
        outputs=tuple(names),
        units=frozen_map(units),
        parameters=frozen_map(params),
        objective=float(values[objective]),
        objective_name=objective,
        objective_gradient=grad_map(objective),
        constraints=frozen_map({n: float(values[n]) for n in rows}),
        constraint_limits=frozen_map(limits),
        constraint_gradients=frozen_map({n: grad_map(n) for n in rows}),
        violations=frozen_map(violations),
        status=status,
        message=message,
        history=tuple(frozen_map(h) for h in ev.history),
        n_evaluations=len(ev.history),
        start=frozen_map(dict(prob.start)),
        bounds=frozen_map({p: (float(a), float(b))
                           for p, a, b in zip(pars, prob.lo, prob.hi, strict=True)}),  # fmt: skip
        method=prob.method,
        model=model.replace(params),
        model_name=model.name,
        speed=float(prob.cases[0].speed),
        road=prob.cases[0].road,
        route="+".join(routes),
        cases=prob.cases,
        case_values=tuple(frozen_map(v) for v in ev.case_values(p_opt)),
        metrics=(objective, *prob.constraints),
    )
