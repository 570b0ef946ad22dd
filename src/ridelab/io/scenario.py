"""Scenario files: TOML validated by pydantic.

A scenario names a vehicle (a preset plus parameter overrides), a road, the speeds and the
analyses to run. Unknown keys are errors, and every problem is reported at once with its key
path. Example::

    name = "alpha sweep point"
    speeds = [15.0, 20.0, 30.0]          # m/s

    [vehicle]
    preset = "seed000-calibrated-half-car"
    [vehicle.set]
    "front_suspension.alpha" = 0.7       # parameter paths, SI units

    [road]
    gd_n0 = 5.07e-4                      # or: iso8608 = "C"; two_slope = "B"

    [modes]
    about = "equilibrium"
    [frf]
    fmin = 0.1                           # Hz
    fmax = 50.0
    [random]
    method = "pem"
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ridelab.errors import RidelabError, ScenarioError

__all__ = [
    "Scenario",
    "VehicleSpec",
    "RoadSpec",
    "load_scenario",
    "parse_scenario",
]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class VehicleSpec(_Strict):
    """The vehicle: a preset, its options and parameter overrides (``"element.param"``)."""

    preset: str
    options: dict[str, Any] = Field(default_factory=dict)
    set: dict[str, float | bool] = Field(default_factory=dict)

    def build(self):
        """The validated :class:`~ridelab.model.VehicleModel`."""
        import ridelab as rl

        model = rl.preset(self.preset, **self.options)
        return model.replace(self.set) if self.set else model


class RoadSpec(_Strict):
    """A spectral road: one of ``iso8608`` (class letter), ``gd_n0`` (m³, with ``w``) or
    ``two_slope`` (class letter)."""

    iso8608: str | None = None
    gd_n0: float | None = Field(None, gt=0)
    w: float = Field(2.0, gt=0)
    two_slope: str | None = None
    bound: Literal["mean", "lower", "upper"] = "mean"

    @model_validator(mode="after")
    def _one_kind(self):
        given = [k for k in ("iso8608", "gd_n0", "two_slope") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                f"give exactly one of iso8608, gd_n0, two_slope (got {given or 'none'})"
            )
        return self

    def build(self):
        """The :class:`~ridelab.road.SpectralRoad`."""
        from ridelab import road

        if self.iso8608 is not None:
            return road.iso8608(self.iso8608, w=self.w, bound=self.bound)
        if self.gd_n0 is not None:
            return road.iso8608(gd_n0=self.gd_n0, w=self.w)
        return road.two_slope(self.two_slope, bound=self.bound)


class ModesSpec(_Strict):
    about: Literal["equilibrium", "origin"] = "equilibrium"


class FrequencyGrid(_Strict):
    fmin: float = Field(0.1, gt=0, description="lowest frequency, Hz")
    fmax: float = Field(50.0, gt=0, description="highest frequency, Hz")
    n: int = Field(1000, ge=2, le=200_000, description="number of frequencies")

    @model_validator(mode="after")
    def _ordered(self):
        if self.fmax <= self.fmin:
            raise ValueError(f"fmax = {self.fmax} must be > fmin = {self.fmin} (Hz)")
        return self


class FrfSpec(FrequencyGrid):
    pass


class RandomSpec(FrequencyGrid):
    fmin: float = Field(0.05, gt=0)
    fmax: float = Field(80.0, gt=0)
    n: int = Field(2000, ge=2, le=200_000)
    method: Literal["pem", "lyapunov"] = "pem"
    outputs: list[str] | None = None


class LinearizationSpec(RandomSpec):
    tol: float = Field(1e-4, gt=0)
    relaxation: float = Field(0.5, gt=0, le=1)
    max_iter: int = Field(200, ge=1)


class SimulateSpec(_Strict):
    duration: float = Field(20.0, gt=0, description="s")
    dt: float = Field(1e-3, gt=0, description="s")
    method: str = "rk4"
    seed: int = 1


class SweepSpec(_Strict):
    """Design parameters to sweep: parameter path to its values; the grid is their product."""

    parameters: dict[str, list[float | bool]] = Field(min_length=1)
    workers: int | None = Field(None, ge=1, description="local worker processes")
    scheduler: str | None = Field(None, description="Dask scheduler address tcp://HOST:PORT")

    @model_validator(mode="after")
    def _nonempty(self):
        empty = [k for k, v in self.parameters.items() if not v]
        if empty:
            raise ValueError(f"sweep parameters {empty} have no values")
        return self


class Scenario(_Strict):
    """A validated scenario."""

    name: str = "scenario"
    speeds: list[Annotated[float, Field(gt=0)]] = Field(min_length=1, description="m/s")
    vehicle: VehicleSpec
    road: RoadSpec | None = None
    modes: ModesSpec | None = None
    frf: FrfSpec | None = None
    random: RandomSpec | None = None
    equivalent_linearization: LinearizationSpec | None = None
    simulate: SimulateSpec | None = None
    sweep: SweepSpec | None = None

    @model_validator(mode="after")
    def _consistent(self):
        needs_road = [
            k
            for k in ("random", "equivalent_linearization", "simulate")
            if getattr(self, k) is not None
        ]
        if needs_road and self.road is None:
            raise ValueError(f"analyses {needs_road} need a [road] table")
        return self


def _format(exc: ValidationError, source: str) -> str:
    lines = [f"{source}: {exc.error_count()} problem(s)"]
    for err in exc.errors():
        path = ".".join(str(p) for p in err["loc"]) or "(top level)"
        value = err.get("input")
        shown = "" if isinstance(value, dict) else f" (got {value!r})"
        lines.append(f"  {path}: {err['msg']}{shown}")
    return "\n".join(lines)


def parse_scenario(data: dict, *, source: str = "scenario") -> Scenario:
    """Validate a scenario mapping; also builds the vehicle so parameter paths are checked.

    Raises
    ------
    ScenarioError
        Listing every problem with its key path.
    """
    try:
        sc = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(_format(exc, source)) from None
    problems = []
    try:
        model = sc.vehicle.build()
        if sc.sweep is not None:
            from ridelab.sweep import parameter_grid

            for point in parameter_grid(sc.sweep.parameters):
                model.replace(point)
    except RidelabError as exc:
        problems.append(f"  vehicle: {exc}")
    if sc.road is not None:
        try:
            sc.road.build()
        except RidelabError as exc:
            problems.append(f"  road: {exc}")
    if problems:
        raise ScenarioError("\n".join([f"{source}: {len(problems)} problem(s)", *problems]))
    return sc


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ScenarioError(f"scenario file {str(path)!r} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    return parse_scenario(data, source=str(path))
