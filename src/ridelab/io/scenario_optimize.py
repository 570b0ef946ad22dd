"""The ``[optimize]`` table of a scenario: ``ridelab optimize SCENARIO``
(:func:`ridelab.cli.optimize.run_optimize`). Example::

    [optimize]
    kind = "optimize"                    # or "pareto"
    objective = "body_acc"               # pareto: objectives = ["weighted:body_acc", "sws"]
    method = "SLSQP"                     # trust-constr, L-BFGS-B; pareto: SLSQP, nsga2
    analysis = "auto"                    # PEM unless the road's shaping filter is exact
    [optimize.constraints]
    sws = ["<=", 0.012]                  # metric = [op, limit (metric unit)]
    [optimize.parameters]
    "suspension_damper.c1" = { lo = 300.0, hi = 5000.0 }    # SI units; start optional
    [[optimize.cases]]                   # optional: default the [road] at every speed
    road = { iso8608 = "C" }
    speed = 20.0                         # m/s
    weight = 1.0                         # -
    [optimize.verify]                    # Monte Carlo of the optimum (n = 0: none)
    n = 16
    duration = 60.0                      # s

Checks that need the vehicle (metric names, parameter paths, bounds around the start) are
:func:`optimize_problems`, called by :func:`ridelab.io.scenario.parse_scenario`.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ridelab.options import FrequencyGrid

__all__ = ["OptimizeSpec", "BoundSpec", "CaseSpec", "VerifySpec", "optimize_problems"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class BoundSpec(_Strict):
    """A design parameter's range (its SI unit) and, optionally, its start."""

    lo: float = Field(description="lower bound, the parameter's unit")
    hi: float = Field(description="upper bound, the parameter's unit")
    start: float | None = Field(None, description="start value (default the vehicle's)")

    @model_validator(mode="after")
    def _ordered(self):
        if not self.lo < self.hi:
            raise ValueError(f"lo = {self.lo} must be < hi = {self.hi}")
        if self.start is not None and not self.lo <= self.start <= self.hi:
            raise ValueError(f"start = {self.start} is outside [lo, hi] = [{self.lo}, {self.hi}]")
        return self


class CaseSpec(_Strict):
    """One road and speed of a weighted set."""

    road: dict[str, Any] = Field(description="a [road] table (iso8608, gd_n0 + w, two_slope)")
    speed: float = Field(gt=0, description="vehicle speed, m/s")
    weight: float = Field(1.0, gt=0, description="weight in the objective, -")

    def road_spec(self, road_spec: type[BaseModel]) -> Any:
        """The road table validated by ``road_spec`` (:class:`ridelab.io.scenario.RoadSpec`,
        passed in: that module imports this one)."""
        return road_spec.model_validate(self.road)


class VerifySpec(_Strict):
    """The Monte Carlo check of the optimum (:meth:`ridelab.optimization.Optimum.verify`)."""

    n: int = Field(16, ge=0, le=100_000, description="realizations (0: no check)")
    duration: float = Field(60.0, gt=0, description="simulated time of each run, s")
    dt: float = Field(1e-3, gt=0, description="time step, s")
    seed: int = Field(0, ge=0, description="root seed (numpy SeedSequence)")
    confidence: float = Field(0.99, gt=0, lt=1, description="level of the intervals, -")

    @model_validator(mode="after")
    def _step(self):
        if self.n == 1:
            raise ValueError("n = 1: an interval needs n >= 2 realizations (or n = 0: none)")
        if self.dt >= self.duration:
            raise ValueError(f"dt = {self.dt} must be < duration = {self.duration} (s)")
        return self


class OptimizeSpec(_Strict):
    """``ridelab optimize``: a constrained optimum (``kind = "optimize"``,
    :func:`ridelab.optimize`) or a Pareto front (``kind = "pareto"``, :func:`ridelab.pareto`)
    of random-response metrics over parameter paths."""

    kind: Literal["optimize", "pareto"] = Field("optimize", description="optimize or pareto")
    objective: str | None = Field(None, description="metric to minimize (kind = optimize)")
    objectives: list[str] | None = Field(None, description="two metrics (kind = pareto)")
    constraints: dict[str, tuple[Literal["<=", ">="], float]] = Field(
        default_factory=dict, description='metric = ["<=" or ">=", limit in its unit]'
    )
    parameters: dict[str, BoundSpec] = Field(
        default_factory=dict, description="parameter path = {lo, hi, start}"
    )
    choices: dict[str, list[float]] = Field(
        default_factory=dict, description="discrete parameter path = its values (nsga2)"
    )
    cases: list[CaseSpec] | None = Field(None, description="roads and speeds with weights")
    method: Literal["SLSQP", "trust-constr", "L-BFGS-B", "nsga2"] = "SLSQP"
    analysis: Literal["auto", "lyapunov", "pem"] = Field(
        "auto", description="route: auto = PEM unless the road's shaping filter is exact"
    )
    frequency: FrequencyGrid | None = Field(None, description="PEM grid, Hz (default the band)")
    n: int = Field(15, ge=2, le=1000, description="points of the front (kind = pareto)")
    maxiter: int = Field(100, ge=1, description="iterations of the optimizer")
    tol: float = Field(1e-10, gt=0, description="tolerance on the scaled objective, -")
    pop_size: int = Field(40, ge=4, description="NSGA-II population")
    n_gen: int = Field(40, ge=1, description="NSGA-II generations")
    seed: int = Field(0, ge=0, description="NSGA-II seed")
    workers: int | None = Field(None, ge=1, description="local processes (pareto points)")
    verify: VerifySpec = Field(default_factory=lambda: VerifySpec.model_validate({}))

    @model_validator(mode="after")
    def _consistent(self):
        if self.kind == "optimize":
            if self.objective is None:
                raise ValueError("kind = 'optimize' needs objective = '<metric>'")
            if self.method == "nsga2":
                raise ValueError("method = 'nsga2' applies to kind = 'pareto'")
            if self.choices:
                raise ValueError("choices apply to kind = 'pareto' with method = 'nsga2'")
        else:
            if self.objectives is None or len(self.objectives) != 2:
                raise ValueError("kind = 'pareto' needs objectives = ['<metric 1>', '<metric 2>']")
            if self.method == "L-BFGS-B":
                raise ValueError("kind = 'pareto' takes method SLSQP, trust-constr or nsga2")
            if self.constraints:
                raise ValueError("kind = 'pareto' takes no constraints (the ε bounds are its own)")
        if not self.parameters and not (self.method == "nsga2" and self.choices):
            raise ValueError("give [optimize.parameters] (path = {lo, hi})")
        if self.choices and self.method != "nsga2":
            raise ValueError("choices need method = 'nsga2'")
        return self

    def metrics(self) -> list[str]:
        """The objective(s) and constrained metrics."""
        head = [self.objective] if self.kind == "optimize" else list(self.objectives or [])
        return [m for m in head if m is not None] + list(self.constraints)


def optimize_problems(model, data: Any, road_spec, key_path) -> Iterator[str]:
    """Problems of the ``[optimize]`` table beyond its schema: the case roads (validated by
    ``road_spec``, :class:`ridelab.io.scenario.RoadSpec`), metric names, parameter paths,
    bounds around the vehicle's values, a road to run on; lines ``"  <key path>: ..."``
    (``key_path`` writes the paths; both are passed in by :mod:`ridelab.io.scenario`, which
    imports this module)."""
    from ridelab.errors import RidelabError

    raw = data.get("optimize") if isinstance(data, dict) else None
    if not isinstance(raw, dict):
        return
    try:
        spec = OptimizeSpec.model_validate(raw)
    except ValidationError:
        return  # reported by the schema
    if spec.cases is None and data.get("road") is None:
        yield "  optimize: needs a [road] table or [[optimize.cases]] (roads and speeds)"
    for k, case in enumerate(spec.cases or []):
        try:
            case.road_spec(road_spec).build()
        except ValidationError as exc:
            for err in exc.errors():
                yield f"  {key_path('optimize', 'cases', k, 'road', *err['loc'])}: {err['msg']}"
        except (RidelabError, TypeError, ValueError) as exc:
            yield f"  {key_path('optimize', 'cases', k, 'road')}: {exc}"
    if model is None:
        return
    from ridelab.optimization.optimum import _check_metric

    keys = (["objective"] if spec.kind == "optimize" else ["objectives.0", "objectives.1"])
    for key, name in zip([*keys, *(f"constraints.{c}" for c in spec.constraints)],
                         spec.metrics(), strict=True):  # fmt: skip
        try:
            _check_metric(model, name, "metric")
        except (RidelabError, TypeError, ValueError) as exc:
            yield f"  {key_path('optimize', *key.split('.', 1))}: {exc}"
    for table in ("parameters", "choices"):
        for path, spec_p in getattr(spec, table).items():
            try:
                value = float(model.get(path))
            except (RidelabError, TypeError, ValueError) as exc:
                yield f"  {key_path('optimize', table, path)}: {exc}"
                continue
            if table == "parameters" and spec_p.start is None \
                    and not spec_p.lo <= value <= spec_p.hi:  # fmt: skip
                yield (f"  {key_path('optimize', table, path)}: the vehicle's value {value!r} "
                       f"is outside [lo, hi] = [{spec_p.lo}, {spec_p.hi}]; give start")
