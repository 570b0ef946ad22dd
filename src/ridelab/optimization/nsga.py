"""Pareto fronts of discrete or non-smooth designs by NSGA-II (pymoo): ``rl.pareto(...,
method="nsga2")``.

The design vector is the continuous ``parameters`` (within their bounds) followed by the
discrete ``choices`` (path → the values it may take), each encoded as an index in
``[0, len − 1]`` that a repair step rounds to an integer after every variation. Each distinct
design is evaluated once (the same metrics, weighted over the cases, as
:func:`ridelab.optimize`); the front returned is the non-dominated subset of *every* design
evaluated (an archive), ordered from ``argmin m1`` to ``argmin m2``.

Needs pymoo: ``pip install ridelab[moo]``.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterTypeError, parameter_error
from ridelab.optimization._matrices import parameter_unit, parameter_values
from ridelab.optimization._metrics import WEIGHTED_PREFIX, Evaluator, check_cases
from ridelab.optimization.optimum import _check_bounds, metric_unit
from ridelab.results.base import frozen_map

__all__ = ["nsga2_front", "non_dominated", "TIE_RTOL"]

#: relative difference below which two metric values tie in :func:`non_dominated`
TIE_RTOL = 1e-9


def _pymoo():
    try:
        importlib.import_module("pymoo")
    except ImportError:
        raise ImportError("rl.pareto(method='nsga2') needs pymoo: pip install 'ridelab[moo]' "
                          "(or pip install pymoo)") from None  # fmt: skip


def non_dominated(F: np.ndarray, rtol: float = TIE_RTOL) -> np.ndarray:
    """Indices of the rows of ``F`` (shape (n, m), minimized) that no other row dominates: no
    worse in every column and better in one, both by more than ``rtol`` (relative) so that
    metrics equal up to rounding (e.g. the working space, which does not depend on the
    spring) tie; of tied rows the first is kept."""
    F = np.asarray(F, float)
    scale = np.abs(F) * rtol
    keep = []
    for i in range(len(F)):
        no_worse = np.all(F <= F[i] + scale[i], axis=1)
        better = no_worse & np.any(F < F[i] - scale[i], axis=1)
        tie = np.flatnonzero(no_worse & np.all(F >= F[i] - scale[i], axis=1))
        if not np.any(better) and tie[0] == i:
            keep.append(i)
    return np.asarray(keep, dtype=np.int64)


def _check_choices(model, choices) -> dict[str, np.ndarray]:
    if choices is None:
        return {}
    if not isinstance(choices, Mapping):
        raise ParameterTypeError(f"choices = {choices!r}: expected a mapping path -> values")
    parameter_values(model, list(choices))  # paths known and numeric
    out = {}
    for path, vals in choices.items():
        arr = V.real_array(f"choices[{path!r}]", vals, ndim=1)
        if arr.size < 2 or len(np.unique(arr)) != arr.size:
            raise parameter_error(f"choices[{path!r}]", list(vals), "must list at least 2 "
                                  "distinct values")  # fmt: skip
        out[path] = arr
    return out


def nsga2_front(model, road, m1: str, m2: str, *, parameters: Sequence[str], bounds, choices,
                pop_size: int, n_gen: int, seed: int, speed, cases, weights, analysis, f,
                options, maxiter=None, tol=None):  # fmt: skip
    """NSGA-II front of ``(m1, m2)`` (module docstring); a
    :class:`~ridelab.optimization.ParetoFront` with ``method="nsga2"``, every point's status
    ``"non-dominated"`` and ``epsilon`` its ``m2``."""
    _pymoo()
    from ridelab.optimization.front import ParetoFront

    discrete = _check_choices(model, choices)
    cont = list(parameters or [])
    overlap = [p for p in cont if p in discrete]
    if overlap:
        raise parameter_error("choices", list(discrete), f"name {overlap}, also in parameters")
    if not cont and not discrete:
        raise parameter_error("parameters", [], "NSGA-II needs parameters or choices")
    if cont:
        nominal = parameter_values(model, cont)
        if bounds is None:
            raise parameter_error("bounds", bounds, "must give (lo, hi) for each parameter")
        lo, hi = _check_bounds(cont, bounds, {p: _inside(bounds, p, v, cont)
                                              for p, v in nominal.items()})  # fmt: skip
    else:
        lo, hi = np.empty(0), np.empty(0)
    pop_size = V.integer("pop_size", pop_size, 4)
    n_gen = V.integer("n_gen", n_gen, 1)
    needs_grid = any(m.startswith(WEIGHTED_PREFIX) for m in (m1, m2))
    case_list = check_cases(road, speed, cases, weights, analysis, f, needs_grid)
    paths = [*cont, *discrete]
    ev = Evaluator(model, case_list, m1, [m2], paths, options, summed=(m2,))
    designs, F = _run(ev, lo, hi, discrete, pop_size, n_gen, seed, m1, m2)
    keep = non_dominated(F)
    keep = keep[np.argsort(-F[keep, 1], kind="stable")]  # argmin m1 first
    units = {m: metric_unit(model, m) for m in (m1, m2)}
    units.update({p: parameter_unit(model, p) for p in paths})
    case = case_list[0]
    return ParetoFront(
        outputs=(m1, m2),
        units=frozen_map(units),
        parameter_names=tuple(paths),
        points=tuple(frozen_map(dict(zip(paths, map(float, designs[i]), strict=True)))
                     for i in keep),  # fmt: skip
        values=frozen_map({m1: F[keep, 0].copy(), m2: F[keep, 1].copy()}),
        epsilon=F[keep, 1].copy(),
        statuses=("non-dominated",) * len(keep),
        optima=(),
        single=(),
        n_evaluations=len(ev.history),
        method="nsga2",
        model=model,
        road=case.road,
        metric_options=frozen_map({"analysis": case.analysis, "f": case.f, "options": options}),
        model_name=model.name,
        speed=float(case.speed),
        route="+".join(sorted({c.analysis for c in case_list})),
        computed=ev.computed,
    )


def _inside(bounds, p, v, cont) -> float:
    """The nominal value clipped into the bounds (NSGA-II has no start to check)."""
    pair = bounds[p] if isinstance(bounds, Mapping) else bounds[cont.index(p)]
    try:
        return float(min(max(v, float(pair[0])), float(pair[1])))
    except (TypeError, ValueError, IndexError):
        return v  # _check_bounds names the problem


def _run(ev: Evaluator, lo, hi, discrete: dict[str, np.ndarray], pop_size: int, n_gen: int,
         seed: int, m1: str, m2: str):  # fmt: skip
    # pymoo by name: an optional dependency without type information
    NSGA2: Any = importlib.import_module("pymoo.algorithms.moo.nsga2").NSGA2
    MooProblem: Any = importlib.import_module("pymoo.core.problem").Problem
    Repair: Any = importlib.import_module("pymoo.core.repair").Repair
    minimize: Any = importlib.import_module("pymoo.optimize").minimize

    n_c = len(lo)
    levels = [v for v in discrete.values()]
    xl = np.concatenate([lo, np.zeros(len(levels))])
    xu = np.concatenate([hi, [len(v) - 1.0 for v in levels]])

    def decode(x: np.ndarray) -> np.ndarray:
        idx = [v[int(round(xi))] for v, xi in zip(levels, x[n_c:], strict=True)]
        return np.concatenate([x[:n_c], idx]) if idx else np.asarray(x[:n_c], float)

    class _Round(Repair):
        def _do(self, problem, X, **kwargs):
            X = np.array(X, float)
            X[:, n_c:] = np.round(X[:, n_c:])
            return X

    class _Moo(MooProblem):
        def _evaluate(self, X, out, *args, **kwargs):
            rows = []
            for x in np.atleast_2d(X):
                v, _ = ev(decode(np.asarray(x, float)))
                rows.append((v[m1], v[m2]))
            out["F"] = np.asarray(rows, float)

    problem: Any = _Moo(n_var=len(xl), n_obj=2, xl=xl, xu=xu)
    algo = NSGA2(pop_size=pop_size, repair=_Round(), eliminate_duplicates=True)
    minimize(problem, algo, ("n_gen", n_gen), seed=int(seed), verbose=False)
    designs = np.array([[h[p] for p in ev.parameters] for h in ev.history], float)
    F = np.array([(h[m1], h[m2]) for h in ev.history], float)
    return designs, F
