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
from ridelab.optimization.sensitivity import sensitivity
from ridelab.results.base import Result, frozen_map
from ridelab.road.spectral import SpectralRoad

__all__ = ["Optimum", "optimize", "METHODS", "STATUSES", "WEIGHTED_PREFIX", "RATIO_PREFIX"]

#: scipy.optimize.minimize methods that take the bounds and (except L-BFGS-B) constraints
METHODS = ("SLSQP", "trust-constr", "L-BFGS-B")
#: what :attr:`Optimum.status` may say
STATUSES = ("converged", "infeasible", "max-iterations", "failed")
#: prefix of the ISO 2631-1 Wk-weighted RMS metrics
WEIGHTED_PREFIX = "weighted:"
#: prefix of the dynamic-tyre-load ratio metrics (RMS over the static load)
RATIO_PREFIX = "ratio:"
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
            objective=self.objective_name, method=self.method,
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
               confidence: float = 0.99, **monte_carlo_kw):  # fmt: skip
        """A Monte Carlo of the optimal model on the optimization's road, each metric's
        interval beside its predicted value (:func:`ridelab.optimization.verify_optimum`)."""
        from ridelab.optimization.verify import verify_optimum

        return verify_optimum(self, n=n, duration=duration, dt=dt, seed=seed,
                              confidence=confidence, **monte_carlo_kw)  # fmt: skip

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


class _Metrics:
    """Metric values and gradients at a parameter point, one sensitivity per route, cached."""

    def __init__(self, model, road, speed, names, parameters, analysis, f, options):
        self.model, self.road, self.speed = model, road, speed
        self.parameters = list(parameters)
        self.analysis, self.f, self.options = analysis, f, options
        self.weighted = sorted({n[len(WEIGHTED_PREFIX):] for n in names
                                if n.startswith(WEIGHTED_PREFIX)})  # fmt: skip
        self.ratio = sorted({n[len(RATIO_PREFIX) :] for n in names if n.startswith(RATIO_PREFIX)})
        plain = {n for n in names if not n.startswith((WEIGHTED_PREFIX, RATIO_PREFIX))}
        self.plain = sorted(plain | set(self.ratio))
        self._cache: dict[bytes, tuple[dict, dict]] = {}
        self.history: list[dict[str, float]] = []

    def __call__(self, p: np.ndarray) -> tuple[dict[str, float], dict[str, np.ndarray]]:
        key = np.asarray(p, float).tobytes()
        if key in self._cache:
            return self._cache[key]
        model = self.model.replace(dict(zip(self.parameters, map(float, p), strict=True)))
        values: dict[str, float] = {}
        grads: dict[str, np.ndarray] = {}
        if self.plain:
            s = sensitivity(model, self.road, speed=self.speed, outputs=self.plain,
                            parameters=self.parameters, method=self.analysis,
                            f=self.f if self.analysis == "pem" else None,
                            options=self.options)  # fmt: skip
            for o in self.plain:
                values[o] = s.rms[o]
                grads[o] = np.array([s.gradient[o][q] for q in self.parameters])
        if self.weighted:
            s = sensitivity(model, self.road, speed=self.speed, outputs=self.weighted,
                            parameters=self.parameters, method="pem", f=self.f)  # fmt: skip
            for o in self.weighted:
                values[WEIGHTED_PREFIX + o] = s.weighted_rms[o]
                grads[WEIGHTED_PREFIX + o] = np.array(
                    [s.weighted_gradient[o][q] for q in self.parameters]
                )
        for o in self.ratio:
            load, dload = self._static_load(model, o)
            values[RATIO_PREFIX + o] = values[o] / load
            grads[RATIO_PREFIX + o] = grads[o] / load - values[o] * dload / load**2
        self.history.append({**dict(zip(self.parameters, map(float, p), strict=True)), **values})
        self._cache[key] = (values, grads)
        return values, grads

    def _static_load(self, model: VehicleModel, output: str) -> tuple[float, np.ndarray]:
        """Static load of the tyre of a dynamic-tyre-load output (N) and its gradient (N per
        parameter unit): central differences of the static equilibrium, step 1e-4·|p| (the
        loads are linear in the masses, so exact there up to the equilibrium's tolerance)."""
        from ridelab.model.equilibrium import static_equilibrium

        element = model.output(output).element
        if element is None:  # pragma: no cover - refused by _check_metric
            raise parameter_error("output", output, "names no tyre element")
        load = float(static_equilibrium(model, speed=self.speed).tyre_loads[element])
        grad = np.empty(len(self.parameters))
        for i, q in enumerate(self.parameters):
            v = float(model.get(q))
            h = 1e-4 * (abs(v) if v != 0.0 else 1.0)
            lo, hi = (
                static_equilibrium(model.replace({q: v + s}), speed=self.speed).tyre_loads[element]
                for s in (-h, h)
            )
            grad[i] = (hi - lo) / (2.0 * h)
        return load, grad


def _check_metric(model: VehicleModel, name: Any, role: str, f) -> str:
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
        if f is None:
            raise parameter_error("f", f, f"{role} {name!r} (a weighted metric, by PEM) needs "
                                  "a frequency grid f (Hz)")  # fmt: skip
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
    road: SpectralRoad,
    *,
    speed: float,
    objective: str,
    constraints: Mapping[str, tuple[str, float]] | None = None,
    parameters: Sequence[str],
    bounds: Mapping[str, tuple[float, float]] | Sequence[tuple[float, float]],
    method: str = "SLSQP",
    start: Mapping[str, float] | None = None,
    analysis: str = "lyapunov",
    f=None,
    options: Mapping[str, Any] | None = None,
    maxiter: int = 100,
    tol: float = 1e-10,
) -> Optimum:
    """Minimize a random-response metric over parameter paths, subject to metric constraints.

    Parameters
    ----------
    model : VehicleModel
        The vehicle (linearized about its static equilibrium at every point).
    road : SpectralRoad
        The road.
    speed : float
        Vehicle speed, m/s.
    objective : str
        Metric to minimize (module docstring: ``"body_acc"`` = its RMS, ``"weighted:body_acc"``
        = its ISO 2631-1 Wk-weighted RMS).
    constraints : mapping of str to (str, float), optional
        ``{metric: ("<=" | ">=", limit)}``, limit in the metric's unit (> 0), e.g.
        ``{"sws": ("<=", 0.012)}`` (m).
    parameters : sequence of str
        Parameter paths to vary (``"suspension_damper.c1"`` …), numbers.
    bounds : mapping of str to (float, float), or sequence of pairs
        ``(lo, hi)`` of each parameter, its unit; they must contain the start.
    method : {"SLSQP", "trust-constr", "L-BFGS-B"}
        :func:`scipy.optimize.minimize` method (L-BFGS-B without constraints only).
    start : mapping of str to float, optional
        Start values (default the model's).
    analysis : {"lyapunov", "pem"}
        Route of the unweighted RMS metrics (:func:`ridelab.optimization.sensitivity`).
    f : array_like, optional
        Frequency grid, Hz: needed by ``analysis="pem"`` and by weighted metrics.
    options : mapping, optional
        :class:`ridelab.options.LyapunovOptions` fields for ``analysis="lyapunov"``.
    maxiter : int
        Iteration limit of the optimizer.
    tol : float
        Tolerance of the optimizer on the scaled objective (its value at the start is 1).

    Returns
    -------
    Optimum
        ``parameters`` (path → value at the optimum, SI), ``objective`` (metric unit),
        ``constraints`` (metric → value at the optimum) with ``constraint_gradients`` and
        ``objective_gradient`` (metric unit per parameter unit), ``violations`` (metric →
        amount by which its limit is exceeded, 0 when met), ``status`` (``"converged"``,
        ``"infeasible"``, ``"max-iterations"``, ``"failed"``), ``message``, ``history`` (one
        row per metric evaluation: parameters and metrics), ``n_evaluations``, and ``model``
        (the model with the optimal parameters).

    Raises
    ------
    ParameterError
        Bad bounds (not ``lo < hi``, or excluding the start), constraints, method, analysis;
        a weighted metric without ``f``.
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
    check_model(model)
    V.choice("method", method, METHODS)
    V.choice("analysis", analysis, ("lyapunov", "pem"))
    if f is not None:
        f = V.frequency_grid("f", f)
    elif analysis == "pem":
        raise parameter_error("f", f, "analysis='pem' needs a frequency grid f (Hz)")
    _check_metric(model, objective, "objective", f)
    cons = _check_constraints(model, constraints, f)
    if cons and method == "L-BFGS-B":
        raise parameter_error("method", method, "takes no constraints; use 'SLSQP' or "
                              "'trust-constr'")  # fmt: skip
    maxiter = V.integer("maxiter", maxiter, 1)
    tol = V.real("tol", tol, "-", "positive")
    start_values = _check_start(parameter_values(model, parameters), start)
    pars = list(start_values)
    lo, hi = _check_bounds(pars, bounds, start_values)
    metrics = _Metrics(model, road, speed, [objective, *cons], pars, analysis, f, options)
    x0 = (np.array([start_values[p] for p in pars]) - lo) / (hi - lo)
    res, p_opt = _minimize(metrics, objective, cons, lo, hi, x0, method, maxiter, tol)
    values, grads = metrics(p_opt)
    return _optimum(model, speed, objective, cons, pars, p_opt, values, grads, res, metrics,
                    start_values, lo, hi, method)  # fmt: skip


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


def _minimize(metrics, objective, cons, lo, hi, x0, method, maxiter, tol):
    """:func:`scipy.optimize.minimize` on the scaled problem (module docstring); returns the
    scipy result and the parameters it ended at (SI)."""
    from scipy.optimize import minimize

    span = hi - lo

    def point(x):
        return lo + np.clip(x, 0.0, 1.0) * span

    v0, _ = metrics(point(x0))
    scale = v0[objective] if v0[objective] > 0 else 1.0

    def fun(x):
        v, g = metrics(point(x))
        return v[objective] / scale, g[objective] * span / scale

    scipy_cons = []
    for name, (op, limit) in cons.items():
        sign = 1.0 if op == "<=" else -1.0

        def c_fun(x, name=name, limit=limit, sign=sign):
            return sign * (limit - metrics(point(x))[0][name]) / limit

        def c_jac(x, name=name, limit=limit, sign=sign):
            return -sign * metrics(point(x))[1][name] * span / limit

        scipy_cons.append({"type": "ineq", "fun": c_fun, "jac": c_jac})
    kw: dict[str, Any] = {"method": method, "jac": True, "bounds": [(0.0, 1.0)] * len(x0)}
    if scipy_cons:
        kw["constraints"] = scipy_cons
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


def _status(res, violations, cons, values) -> tuple[str, str]:
    bad = {n: v for n, v in violations.items() if v > FEASIBILITY_TOL * cons[n][1]}
    scipy_msg = f"scipy.optimize.minimize: {res.message}"
    if bad:
        parts = [f"{n} = {values[n]:.6g} {cons[n][0]} {cons[n][1]:.6g} violated by {v:.3g}"
                 for n, v in bad.items()]  # fmt: skip
        return "infeasible", "no feasible point found: " + "; ".join(parts) + f" ({scipy_msg})"
    if res.success:
        return "converged", scipy_msg
    text = str(res.message).lower()
    if "iteration" in text and ("limit" in text or "exceed" in text or "maximum" in text):
        return "max-iterations", scipy_msg
    return "failed", scipy_msg


def _optimum(model, speed, objective, cons, pars, p_opt, values, grads, res, metrics,
             start_values, lo, hi, method) -> Optimum:  # fmt: skip
    violations = {}
    for name, (op, limit) in cons.items():
        excess = values[name] - limit if op == "<=" else limit - values[name]
        violations[name] = max(0.0, float(excess))
    status, message = _status(res, violations, cons, values)
    params = {p: float(v) for p, v in zip(pars, p_opt, strict=True)}
    names = (objective, *cons)
    units: dict[str, str] = {}
    for n in names:
        if n.startswith(WEIGHTED_PREFIX):
            units[n] = "m/s^2"
        elif n.startswith(RATIO_PREFIX):
            units[n] = "-"
        else:
            units[n] = model.output(n).unit
    units.update({p: parameter_unit(model, p) for p in pars})
    if not all(math.isfinite(values[n]) for n in names):  # pragma: no cover - defensive
        raise ParameterError(f"optimize: a metric is not finite at {params}: {values}")
    return Optimum(
        outputs=tuple(names),
        units=frozen_map(units),
        parameters=frozen_map(params),
        objective=float(values[objective]),
        objective_name=objective,
        objective_gradient=frozen_map(
            dict(zip(pars, map(float, grads[objective]), strict=True))
        ),  # fmt: skip
        constraints=frozen_map({n: float(values[n]) for n in cons}),
        constraint_limits=frozen_map(dict(cons)),
        constraint_gradients=frozen_map(
            {n: frozen_map(dict(zip(pars, map(float, grads[n]), strict=True))) for n in cons}
        ),
        violations=frozen_map(violations),
        status=status,
        message=message,
        history=tuple(frozen_map(h) for h in metrics.history),
        n_evaluations=len(metrics.history),
        start=frozen_map(dict(start_values)),
        bounds=frozen_map({p: (float(a), float(b)) for p, a, b in zip(pars, lo, hi, strict=True)}),
        method=method,
        model=model.replace(params),
        model_name=model.name,
        speed=float(speed),
        road=metrics.road,
    )
