"""Metric evaluation of a design: one road and speed (:class:`_Metrics`) or a weighted set of
them (:class:`Evaluator`), with the route each case takes and its frequency grid.

Route of a case (``analysis=None``, the default of :func:`ridelab.optimize`)
---------------------------------------------------------------------------
- ``"lyapunov"`` where the road has an *exact* rational shaping filter
  (:func:`exact_rational_filter`: a :func:`ridelab.spectral.filtered_iso8608` road over its
  whole band, whose PSD is exactly the first-order filter's output): the covariance then is the
  road's, over the whole frequency axis;
- ``"pem"`` otherwise (an ISO 8608 road is band-limited, ``n_min``–``n_max``, which the
  first-order filter only approximates: its corner, its missing upper cut): the trapezoidal
  integral over ``f`` — by default :func:`default_grid`, 2000 geometric points spanning the
  road's temporal band ``n_min·v``–``n_max·v`` exactly, where the road's PSD is non-zero.

Weighted sets
-------------
With cases ``k = 0..K-1`` (road ``r_k``, speed ``v_k``, weight ``w_k > 0``) the objective is
``Σ_k w_k·m(r_k, v_k)`` and its gradient the same sum of the per-case exact gradients. A
constraint holds in every case (one row ``"<metric>@<k>"`` per case; with one case the row is
the metric's own name) or, for the ε-constraints of :func:`ridelab.pareto`, on the weighted sum.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterTypeError, parameter_error
from ridelab.model.vehicle import VehicleModel
from ridelab.optimization.sensitivity import sensitivity
from ridelab.road.spectral import SpectralRoad
from ridelab.spectral.roads import FilteredISORoad

__all__ = ["Case", "Evaluator", "check_cases", "default_grid", "exact_rational_filter",
           "WEIGHTED_PREFIX", "RATIO_PREFIX", "DEFAULT_GRID_POINTS"]  # fmt: skip

#: prefix of the ISO 2631-1 Wk-weighted RMS metrics
WEIGHTED_PREFIX = "weighted:"
#: prefix of the dynamic-tyre-load ratio metrics (RMS over the static load)
RATIO_PREFIX = "ratio:"
#: points of :func:`default_grid`
DEFAULT_GRID_POINTS = 2000


def exact_rational_filter(road: Any) -> bool:
    """Whether the Lyapunov route's shaping filter is *exactly* ``road``'s PSD: a
    :func:`ridelab.spectral.filtered_iso8608` road over its whole band (``n_min = 0``,
    ``n_max = ∞``). An ISO 8608 road with w = 2 has a filter too, but only an approximation
    (a first-order corner at ``n_min``, no upper cut)."""
    return (isinstance(road, FilteredISORoad) and float(road.n_min) == 0.0
            and math.isinf(float(road.n_max)))  # fmt: skip


def default_grid(road: SpectralRoad, speed: float) -> np.ndarray | None:
    """The PEM grid of a band-limited road at ``speed``: :data:`DEFAULT_GRID_POINTS` geometric
    points from ``n_min·v`` to ``n_max·v`` (Hz), the band where its temporal PSD is non-zero;
    None for a road without a finite band (``n_min = 0`` or ``n_max = ∞``)."""
    lo, hi = float(getattr(road, "n_min", 0.0)), float(getattr(road, "n_max", math.inf))
    if not (lo > 0.0 and math.isfinite(hi) and hi > lo):
        return None
    return np.geomspace(lo * speed, hi * speed, DEFAULT_GRID_POINTS)


@dataclass(frozen=True, eq=False)
class Case:
    """One road and speed of a design problem.

    Attributes
    ----------
    road : SpectralRoad
    speed : float
        m/s.
    weight : float
        Weight of the case in the objective, -.
    analysis : str
        Route of its unweighted metrics, ``"lyapunov"`` or ``"pem"``.
    f : ndarray or None
        Frequency grid, Hz (PEM and the weighted metrics).
    """

    road: Any
    speed: float
    weight: float
    analysis: str
    f: np.ndarray | None

    def describe(self) -> str:
        """``"<road repr> at <v> m/s, weight <w> (<analysis>)"``."""
        return f"{self.road!r} at {self.speed:g} m/s, weight {self.weight:g} ({self.analysis})"


def _as_list(value) -> list | None:
    if isinstance(value, list | tuple):
        return list(value)
    return None


def _raw_cases(road, speed, cases, weights) -> list[tuple[Any, Any, float | None]]:
    if cases is not None:
        if road is not None or speed is not None or weights is not None:
            raise parameter_error("cases", "given", "replaces road, speed and weights: give "
                                  "either cases or road/speed/weights")  # fmt: skip
        if not isinstance(cases, Sequence) or isinstance(cases, str) or not cases:
            raise ParameterTypeError(f"cases = {cases!r}: expected a non-empty sequence of "
                                     "(road, speed, weight)")  # fmt: skip
        out = []
        for k, c in enumerate(cases):
            if not (isinstance(c, Sequence) and len(c) in (2, 3)):
                raise parameter_error(f"cases[{k}]", c, "must be (road, speed) or "
                                      "(road, speed, weight)")  # fmt: skip
            out.append((c[0], c[1], c[2] if len(c) == 3 else None))
        return out
    if road is None or speed is None:
        raise parameter_error("road" if road is None else "speed", None,
                              "is required (or cases=[(road, speed, weight), ...])")  # fmt: skip
    roads, speeds = _as_list(road), _as_list(speed)
    n = max(len(roads) if roads else 1, len(speeds) if speeds else 1)
    if roads is not None and speeds is not None and len(roads) != len(speeds):
        raise parameter_error("speed", speed, f"must have one speed per road ({len(roads)} "
                              "roads), or be one number")  # fmt: skip
    roads = roads if roads is not None else [road] * n
    speeds = speeds if speeds is not None else [speed] * n
    ws = _as_list(weights) if weights is not None else [None] * n
    if ws is None or len(ws) != n:
        raise parameter_error("weights", weights, f"must give one weight per case ({n})")
    return list(zip(roads, speeds, ws, strict=True))


def check_cases(road, speed, cases, weights, analysis: str | None, f,
                needs_grid: bool) -> tuple[Case, ...]:  # fmt: skip
    """The validated cases (module docstring): weights > 0 (default ``1/K``), the route of
    each (``analysis`` or, when None, by :func:`exact_rational_filter`), and its grid (``f``,
    or :func:`default_grid` where PEM or a weighted metric (``needs_grid``) needs one)."""
    from ridelab.spectral.response import check_road, road_speed

    raw = _raw_cases(road, speed, cases, weights)
    if analysis is not None:
        V.choice("analysis", analysis, ("lyapunov", "pem"))
    grid = None if f is None else V.frequency_grid("f", f)
    out = []
    for k, (r, v, w) in enumerate(raw):
        check_road(r)
        v = road_speed(v)
        w = 1.0 / len(raw) if w is None else V.real(f"weights[{k}]", w, "-", "positive")
        route = analysis or ("lyapunov" if exact_rational_filter(r) else "pem")
        fk = grid
        if fk is None and (route == "pem" or needs_grid):
            fk = default_grid(r, v)
            if fk is None:
                why = "analysis='pem'" if route == "pem" else "a weighted metric (by PEM)"
                raise parameter_error("f", None, f"{why} needs a frequency grid f (Hz): "
                                      f"the road {r!r} has no finite band")  # fmt: skip
        out.append(Case(road=r, speed=v, weight=w, analysis=route, f=fk))
    return tuple(out)


class _Metrics:
    """Metric values and gradients at a parameter point, one road and speed, one sensitivity
    per route, cached."""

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
            pem = self.analysis == "pem"
            s = sensitivity(model, self.road, speed=self.speed, outputs=self.plain,
                            parameters=self.parameters, method=self.analysis,
                            f=self.f if pem else None,
                            options=None if pem else self.options)  # fmt: skip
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


def row_name(metric: str, k: int, n_cases: int) -> str:
    """The constraint row of ``metric`` in case ``k``: the metric itself with one case,
    ``"<metric>@<k>"`` with several."""
    return metric if n_cases == 1 else f"{metric}@{k}"


def base_metric(row: str) -> str:
    """The metric of a constraint row (:func:`row_name`)."""
    head, sep, tail = row.rpartition("@")
    return head if sep and tail.isdigit() else row


class Evaluator:
    """The objective and the constraint rows of a design over its cases (module docstring),
    with their gradients in the parameters; every design evaluated once (in memory, and in
    ``journal`` where given: :class:`ridelab.optimization.journal.Journal`).

    ``__call__(p)`` returns ``(values, grads)``: ``values[objective]`` the weighted sum, a
    value per constraint row; ``grads`` the same keys, arrays over the parameters.
    """

    def __init__(self, model, cases: Sequence[Case], objective: str,
                 constraints: Sequence[str], parameters: Sequence[str], options=None,
                 summed: Sequence[str] = (), journal=None):  # fmt: skip
        self.cases = tuple(cases)
        self.objective = objective
        self.constraints = list(constraints)
        self.summed = set(summed)
        self.parameters = list(parameters)
        self.journal = journal
        names = [objective, *self.constraints]
        self.case_metrics = [_Metrics(model, c.road, c.speed, names, parameters, c.analysis,
                                      c.f, options) for c in self.cases]  # fmt: skip
        self._cache: dict[bytes, tuple[dict, dict, list]] = {}
        self.history: list[dict[str, float]] = []
        self.computed = 0
        self.replayed = 0

    def rows(self) -> list[str]:
        """The constraint rows, in order."""
        n = len(self.cases)
        out: list[str] = []
        for c in self.constraints:
            out.extend([c] if c in self.summed else [row_name(c, k, n) for k in range(n)])
        return out

    def _combine(self, per_case: list[tuple[dict, dict]]):
        n = len(self.cases)
        values: dict[str, float] = {}
        grads: dict[str, np.ndarray] = {}
        for name in {self.objective, *self.summed}:
            values[name] = float(sum(c.weight * v[name]
                                     for c, (v, _) in zip(self.cases, per_case, strict=True)))
            grads[name] = sum(c.weight * g[name]
                              for c, (_, g) in zip(self.cases, per_case, strict=True))  # type: ignore[assignment]
        for name in self.constraints:
            if name in self.summed:
                continue
            for k, (v, g) in enumerate(per_case):
                values[row_name(name, k, n)] = float(v[name])
                grads[row_name(name, k, n)] = np.asarray(g[name], float)
        return values, grads

    def __call__(self, p: np.ndarray) -> tuple[dict[str, float], dict[str, np.ndarray]]:
        p = np.asarray(p, float)
        key = p.tobytes()
        if key in self._cache:
            v, g, _ = self._cache[key]
            return v, g
        names = [self.objective, *self.constraints]
        per_case = None if self.journal is None else self.journal.get(p, len(self.cases))
        if per_case is None:
            per_case = []
            for m in self.case_metrics:
                v, g = m(p)
                per_case.append(({n: v[n] for n in names}, {n: g[n] for n in names}))
            self.computed += 1
            if self.journal is not None:
                self.journal.put(p, per_case)
        else:
            self.replayed += 1
        values, grads = self._combine(per_case)
        self.history.append({**dict(zip(self.parameters, map(float, p), strict=True)),
                             **values})  # fmt: skip
        self._cache[key] = (values, grads, per_case)
        return values, grads

    def case_values(self, p: np.ndarray) -> list[Mapping[str, float]]:
        """Each case's metric values at the (evaluated) design ``p``."""
        self(p)
        return [dict(v) for v, _ in self._cache[np.asarray(p, float).tobytes()][2]]
