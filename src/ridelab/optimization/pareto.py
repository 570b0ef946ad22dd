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
from typing import Any

import numpy as np

from ridelab import validation as V
from ridelab.errors import ConvergenceError, ParameterTypeError, parameter_error
from ridelab.model.system import check_model
from ridelab.model.vehicle import VehicleModel
from ridelab.optimization.front import ParetoFront
from ridelab.optimization.optimum import (
    Optimum,
    Problem,
    _check_metric,
    metric_unit,
    problem,
    solve,
)
from ridelab.results.base import frozen_map
from ridelab.road.spectral import SpectralRoad

__all__ = ["ParetoFront", "pareto", "END_SLACK"]

#: relative slack of the lexicographic end points (module docstring)
END_SLACK = 1e-9
#: the optimizer methods that take constraints
_METHODS = ("SLSQP", "trust-constr")


def _check_objectives(model, objectives) -> tuple[str, str]:
    if isinstance(objectives, str) or not isinstance(objectives, Sequence):
        raise ParameterTypeError(f"objectives = {objectives!r}: expected two metric names, "
                                 "e.g. ('weighted:body_acc', 'sws')")  # fmt: skip
    names = tuple(objectives)
    if len(names) != 2 or names[0] == names[1]:
        raise parameter_error("objectives", names, "must be two different metric names")
    for k, name in enumerate(names):
        _check_metric(model, name, f"objectives[{k}]")
    return names[0], names[1]


def pareto(
    model: VehicleModel,
    road: SpectralRoad | Sequence[SpectralRoad] | None = None,
    *,
    speed: float | Sequence[float] | None = None,
    objectives: Sequence[str] = ("weighted:body_acc", "sws"),
    parameters: Sequence[str] = (),
    bounds: Mapping[str, tuple[float, float]] | Sequence[tuple[float, float]] | None = None,
    cases: Sequence[tuple] | None = None,
    weights: Sequence[float] | None = None,
    n: int = 15,
    method: str = "SLSQP",
    start: Mapping[str, float] | None = None,
    analysis: str | None = None,
    f=None,
    options: Mapping[str, Any] | None = None,
    maxiter: int = 100,
    tol: float = 1e-10,
    workers: int | None = None,
    journal=None,
    choices: Mapping[str, Sequence[float]] | None = None,
    pop_size: int = 40,
    n_gen: int = 40,
    seed: int = 0,
) -> ParetoFront:
    """Pareto front of two random-response metrics by an ε-constraint scan (module
    docstring) or by NSGA-II (``method="nsga2"``, :mod:`ridelab.optimization.nsga`).

    Parameters
    ----------
    model : VehicleModel
        The vehicle (linearized about its static equilibrium at every point).
    road : SpectralRoad or sequence of SpectralRoad, optional
        The road, or one case per road (as :func:`ridelab.optimize`).
    speed : float or sequence of float, optional
        Vehicle speed, m/s (one per case, or one for all).
    objectives : pair of str
        The two metrics ``(m1, m2)`` to minimize (names of :func:`ridelab.optimize`:
        ``"body_acc"``, ``"weighted:body_acc"``, ``"sws"``, ``"ratio:dtl"`` …); over several
        cases, each metric's weighted sum.
    parameters : sequence of str
        Parameter paths to vary continuously (may be empty with ``choices`` and NSGA-II).
    bounds : mapping of str to (float, float), or sequence of pairs
        ``(lo, hi)`` of each parameter, its unit.
    cases, weights
        A weighted set of roads and speeds, as :func:`ridelab.optimize`.
    n : int
        Points on the front (>= 2), end points included (ε-constraint scan).
    method : {"SLSQP", "trust-constr", "nsga2"}
        :func:`scipy.optimize.minimize` method of the scan, or pymoo's NSGA-II (needs
        ``pip install ridelab[moo]``) for discrete or non-smooth designs.
    start : mapping of str to float, optional
        Start of the two single-objective optimizations (default the model's values).
    analysis, f, options, maxiter, tol
        As :func:`ridelab.optimize` (``f`` in Hz; ``analysis=None`` picks the route per road).
    workers : int, optional
        Solve the scan's points as independent tasks on this many processes
        (:func:`ridelab.sweep.runner.executor_for`), each started on the line between the two
        single-objective optima. None (default): in turn, each from the previous point.
    journal : JournalFolder, optional
        :class:`ridelab.optimization.journal.JournalFolder`: each point's evaluations
        journaled (one file per point); a rerun replays them.
    choices : mapping of str to sequence of float, optional
        NSGA-II only: discrete parameters, path → the values it may take (its unit).
    pop_size, n_gen, seed : int
        NSGA-II only: population size, generations, random seed.

    Returns
    -------
    ParetoFront
        ``points`` (designs), ``values[m1]``, ``values[m2]`` (metric units), ``epsilon``,
        ``statuses``, the optimizations behind them.

    Raises
    ------
    ParameterError
        Bad objectives, ``n``, ``method``, bounds, choices; as :func:`ridelab.optimize`.
    ConvergenceError
        A single-objective optimum (an end of the ε range) did not converge.
    ImportError
        ``method="nsga2"`` without pymoo (``pip install ridelab[moo]``).

    Notes
    -----
    Where the metrics do not conflict (``m2(argmin m1) <= m2(argmin m2)·(1 + END_SLACK)``) the
    front is the one point ``argmin m1``. Interior points that end infeasible or unconverged
    keep their status; the scan goes on from the last converged point.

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
    m1, m2 = _check_objectives(model, objectives)
    V.choice("method", method, (*_METHODS, "nsga2"))
    kw: dict[str, Any] = dict(speed=speed, cases=cases, weights=weights, analysis=analysis,
                              f=f, options=options, maxiter=maxiter, tol=tol)  # fmt: skip
    if method == "nsga2":
        from ridelab.optimization.nsga import nsga2_front

        return nsga2_front(model, road, m1, m2, parameters=parameters, bounds=bounds,
                           choices=choices, pop_size=pop_size, n_gen=n_gen, seed=seed,
                           **kw)  # fmt: skip
    if choices is not None:
        raise parameter_error("choices", dict(choices), "apply to method='nsga2' only (the "
                              "ε-constraint scan needs continuous parameters)")  # fmt: skip
    n = V.integer("n", n, 2)
    base = problem(model, road, objective=m1, parameters=parameters, bounds=bounds,
                   method=method, start=start, **kw)  # fmt: skip
    return _scan(base, m1, m2, n, workers, journal)


def _task(args) -> tuple[str, int]:
    """A pool task: solve one problem with its journal; the evaluations it computed."""
    prob, folder, label = args
    j = folder.open(label)
    solve(prob, journal=j)
    return label, j.computed


class _Runner:
    """Solves the scan's problems: in this process (warm starts possible) or, with
    ``workers``, on a pool whose workers fill the journals that this process then replays."""

    def __init__(self, workers, journal):
        self.workers, self.folder, self.computed = workers, journal, 0
        self._tmp = None
        if workers is not None and journal is None:
            import tempfile

            from ridelab.optimization.journal import JournalFolder

            self._tmp = tempfile.TemporaryDirectory(prefix="ridelab-pareto-")
            self.folder = JournalFolder(self._tmp.name, "pareto")

    def close(self) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()

    def one(self, prob: Problem, label: str) -> Optimum:
        j = None if self.folder is None else self.folder.open(label)
        opt = solve(prob, journal=j)
        self.computed += opt.n_evaluations if j is None else j.computed
        return opt

    def many(self, probs: Sequence[Problem], labels: Sequence[str]) -> list[Optimum]:
        if self.workers is None:
            return [self.one(p, k) for p, k in zip(probs, labels, strict=True)]
        from ridelab.sweep.runner import execute, executor_for

        with executor_for(workers=self.workers, tasks=len(probs)) as ex:
            done = execute(_task, [(p, self.folder, k) for p, k in zip(probs, labels,
                                                                       strict=True)],
                           executor=ex)  # fmt: skip
        self.computed += sum(c for _, c in done)
        return [self.one(p, k) for p, k in zip(probs, labels, strict=True)]  # replays


def _scan(base: Problem, m1: str, m2: str, n: int, workers, journal) -> ParetoFront:
    """The ε-constraint optimizations from ``argmin m1`` to ``argmin m2`` (module docstring)."""
    run = _Runner(workers, journal)
    try:
        a, b = run.many([base, base.with_(objective=m2)], ["min-m1", "min-m2"])
        for opt, name in ((a, m1), (b, m2)):
            if not opt.success:
                raise ConvergenceError(f"pareto: the single-objective optimum of {name!r} did "
                                       f"not converge ({opt.status}: {opt.message})")  # fmt: skip
        hi_eps = _evaluate(base, m2, a.parameters, run)
        lo_eps = b.objective
        if hi_eps <= lo_eps * (1.0 + END_SLACK):
            opts, eps = [a], np.array([hi_eps])
        else:
            opts, eps = _points(base, m1, m2, a, b, hi_eps, lo_eps, n, run)
        evals = a.n_evaluations + b.n_evaluations + 1 + sum(o.n_evaluations for o in opts)
        return _front(base, (m1, m2), opts, (a, b), eps, evals, run.computed)
    finally:
        run.close()


def _eps_problem(base: Problem, objective: str, bound_on: str, limit: float, start):
    return base.with_(objective=objective, constraints={bound_on: ("<=", float(limit))},
                      summed=(bound_on,), start=dict(start))  # fmt: skip


def _points(base, m1, m2, a, b, hi_eps, lo_eps, n, run):
    eps = np.linspace(hi_eps, lo_eps, n)
    eps[-1] = lo_eps * (1.0 + END_SLACK)
    first = _eps_problem(base, m2, m1, a.objective * (1.0 + END_SLACK), a.parameters)
    last = _eps_problem(base, m1, m2, eps[-1], b.parameters)
    labels = [f"point-{k:03d}" for k in range(n)]
    if run.workers is None:  # warm-started chain
        opts = [run.one(first, labels[0])]
        prev = opts[0]
        for k, e in enumerate(eps[1:-1], start=1):
            o = run.one(_eps_problem(base, m1, m2, e, prev.parameters), labels[k])
            opts.append(o)
            if o.success:
                prev = o
        opts.append(run.one(last, labels[-1]))
        return opts, eps
    pa = np.array([a.parameters[p] for p in base.parameters])
    pb = np.array([b.parameters[p] for p in base.parameters])
    probs = [first]
    for e in eps[1:-1]:
        t = (hi_eps - e) / (hi_eps - lo_eps)
        probs.append(_eps_problem(base, m1, m2, e, dict(zip(base.parameters,
                                                            map(float, pa + t * (pb - pa)),
                                                            strict=True))))  # fmt: skip
    probs.append(last)
    return run.many(probs, labels), eps


def _evaluate(base: Problem, metric: str, params: Mapping[str, float], run) -> float:
    """The (weighted) metric of the design ``params``, as :func:`solve` evaluates it."""
    j = None if run.folder is None else run.folder.open("eps")
    ev = base.with_(objective=metric, constraints={}).evaluator(j)
    value = float(ev(np.array([params[p] for p in base.parameters], float))[0][metric])
    run.computed += ev.computed
    return value


def _front(base: Problem, names, opts, single, eps, evals, computed) -> ParetoFront:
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
                values[m][i] = float(eps[0])
    units = dict(a.units)
    for m in names:
        units[m] = metric_unit(base.model, m)
    case = base.cases[0]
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
        method=base.method,
        model=base.model,
        road=case.road,
        metric_options=frozen_map({"analysis": case.analysis, "f": case.f,
                                   "options": base.options}),  # fmt: skip
        model_name=base.model.name,
        speed=float(case.speed),
        route=a.route,
        computed=int(computed),
    )
