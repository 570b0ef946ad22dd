"""Scenario files: TOML validated by pydantic.

A scenario names a vehicle (a preset plus parameter overrides), a road, the speeds and the
analyses to run. Unknown keys are errors, and every problem is reported at once with its key
path: first the schema (types, ranges, finite numbers, distinct speeds and sweep values), then
what only the vehicle and road can tell (parameter paths, output names, the road a method
needs) — everything :func:`ridelab.io.run.run_scenario` would otherwise find out mid-run.
``ridelab schema`` prints the JSON schema. Example::

    name = "alpha sweep point"
    speeds = [15.0, 20.0, 30.0]          # m/s, each once

    [vehicle]
    preset = "seed000-calibrated-half-car"
    [vehicle.set]
    "front_suspension.alpha" = 0.7       # parameter paths, SI units

    [road]
    gd_n0 = 5.07e-4                      # or: iso8608 = "C"; two_slope = "B"; a measured
                                         # road: profile = "road.csv" (lanes for .crg)

    [modes]
    about = "equilibrium"
    [frf]
    fmin = 0.1                           # Hz
    fmax = 50.0
    [random]
    method = "pem"                       # or "lyapunov" (ISO 8608 road with w = 2)
    outputs = ["body_acc_front", "sws_front"]
    [simulate]                           # time-domain Monte Carlo on the [road]
    n = 20                               # realizations (0: only the bump below)
    duration = 20.0                      # s
    dt = 1e-3                            # s
    [simulate.bump]                      # and a deterministic (1-cos) bump
    height = 0.05                        # m
    [sweep]
    parameters = { "front_suspension.c" = [1000.0, 1500.0, 2000.0] }
    [control]                            # LQR: passive vs semi-active vs active on the [road]
    weights = { body_acc = 1.0, sws_front = 1e4 }   # output weights, 1/unit^2
    across = ["front_suspension", "rear_suspension"]
    [periodic]                           # harmonic steady state (ridelab periodic)
    frequency = 4.0                      # Hz: road A·sin(2πft) under every wheel
    amplitude = 0.02                     # m
    [frequency_sweep]                    # the steady state swept, state carried (ridelab sweep)
    start = 1.0                          # Hz
    stop = 12.0
    n_values = 41
    amplitude = 0.02                     # m
    direction = "both"                   # jumps and hysteresis
    [hbm]                                # harmonic balance + continuation (ridelab hbm)
    start = 1.0                          # Hz
    stop = 12.0
    amplitude = 0.02                     # m
    harmonics = 8
    sweep_points = 0                     # no time-domain overlay (the CLI's default: 141)

The periodic tables: :mod:`ridelab.io.scenario_periodic`.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, cast, get_args

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    ValidationError,
    field_validator,
    model_validator,
)

from ridelab.errors import RidelabError, ScenarioError, excerpt
from ridelab.io.limits import (
    MAX_NESTING,
    MAX_SCENARIO_BYTES,
    nesting_depth,
    printable,
    read_scenario_text,
)
from ridelab.io.scenario_optimize import OptimizeSpec, optimize_problems
from ridelab.io.scenario_periodic import (
    PERIODIC_TABLES,
    FrequencySweepSpec,
    HbmSpec,
    PeriodicSpec,
    periodic_problems,
)
from ridelab.io.scenario_road import RoadSpec, profile_problems
from ridelab.options import FrequencyGrid, IterationOptions, LyapunovOptions
from ridelab.sweep.grid import duplicate_positions

if TYPE_CHECKING:
    from pydantic_core import ErrorDetails

__all__ = [
    "Scenario",
    "VehicleSpec",
    "RoadSpec",
    "SimulateSpec",
    "BumpSpec",
    "SweepSpec",
    "ControlSpec",
    "PeriodicSpec",
    "FrequencySweepSpec",
    "HbmSpec",
    "ANALYSES",
    "INPUT_TABLES",
    "MAX_NESTING",
    "MAX_SCENARIO_BYTES",
    "load_scenario",
    "nesting_depth",
    "parse_scenario",
    "scenario_schema",
]

#: tables that are analyses: each is run by :func:`ridelab.io.run.run_scenario` as one task
#: per speed and sweep point
ANALYSES = ("modes", "frf", "random", "equivalent_linearization", "simulate", "control",
            *PERIODIC_TABLES)
#: tables that describe what the analyses run on
INPUT_TABLES = ("vehicle", "road", "sweep")

#: exceptions a preset, a parameter change or a road may raise for bad user input
_BUILD_ERRORS = (RidelabError, TypeError, ValueError)


def _param_value(value: Any) -> float | bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, int | float) and math.isfinite(value):
        return float(value)
    raise ValueError(f"expected a finite number (SI units) or true/false, got {excerpt(value)}")


#: a parameter value: a finite number in SI units, or a switch
ParamValue = Annotated[
    float | bool, PlainValidator(_param_value, json_schema_input_type=float | bool)
]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _no_duplicates(values: list, where: str) -> list:
    """``values`` unchanged; a ValueError naming both key paths if a value appears twice."""
    for i, j in duplicate_positions(values):
        raise ValueError(
            f"{excerpt(values[j])} at {where}.{j} repeats {where}.{i}: give each value once"
        )
    return values


class VehicleSpec(_Strict):
    """The vehicle: a preset, its options and parameter overrides (``"element.param"``)."""

    preset: str = Field(description="preset name (`ridelab presets`)")
    options: dict[str, Any] = Field(
        default_factory=dict, description="preset options, e.g. printed_stiffness = true"
    )
    set: dict[str, ParamValue] = Field(
        default_factory=dict,
        description="parameter overrides: path (`ridelab presets PRESET --parameters`) to value",
    )

    def build(self):
        """The validated :class:`~ridelab.model.VehicleModel`."""
        import ridelab as rl

        model = rl.preset(self.preset, **self.options)
        return model.replace(self.set) if self.set else model


class ModesSpec(_Strict):
    about: Literal["equilibrium", "origin"] = "equilibrium"


class FrfSpec(FrequencyGrid):
    """The frequency grid of the FRFs (``ridelab.options.FrequencyGrid``)."""

    fmin: float = Field(0.1, gt=0, description="lowest frequency, Hz")
    fmax: float = Field(50.0, gt=0, description="highest frequency, Hz")
    n: int = Field(1000, ge=2, le=200_000, description="number of frequencies")


def _distinct_outputs(outputs: list[str] | None) -> list[str] | None:
    return None if outputs is None else _no_duplicates(outputs, "outputs")


Outputs = Annotated[
    list[str] | None,
    AfterValidator(_distinct_outputs),
    Field(None, description="output names (default: every output of the preset)"),
]


class RandomSpec(FrequencyGrid, LyapunovOptions):
    """``rl.random_response``: the grid (``ridelab.options.FrequencyGrid``), the method and
    the Lyapunov approximations (``ridelab.options.LyapunovOptions``)."""

    method: Literal["pem", "lyapunov"] = Field(
        "pem", description="pem, or lyapunov (ISO 8608 roads with w = 2 only)"
    )
    outputs: Outputs = None
    force: bool = Field(False, description="run even above the memory or time limit")

    @model_validator(mode="after")
    def _pem_grid(self):
        return _integrated_grid(self) if self.method == "pem" else self


class LinearizationSpec(FrequencyGrid, IterationOptions):
    """``rl.equivalent_linearization``: the grid and the convergence control
    (``ridelab.options.FrequencyGrid``, ``ridelab.options.IterationOptions``)."""

    outputs: Outputs = None
    force: bool = Field(False, description="run even above the memory or time limit")

    @model_validator(mode="after")
    def _pem_grid(self):
        return _integrated_grid(self)


#: the fewest frequencies of a grid the RMS is integrated on
#: (``ridelab.spectral.response.MIN_GRID_POINTS``; two points of a band-limited road are
#: typically both outside its band, and every RMS would be 0)
MIN_INTEGRATED_POINTS = 16


def _integrated_grid(spec):
    if spec.n < MIN_INTEGRATED_POINTS:
        raise ValueError(f"n = {spec.n}: the RMS is integrated on the grid, give at least "
                         f"{MIN_INTEGRATED_POINTS} frequencies")  # fmt: skip
    return spec


#: the integrator names (``ridelab.integrators.METHODS``; ``by_name`` maps them to the objects)
Integrator = Literal[
    "rk4",
    "dopri5",
    "newmark",
    "scipy-RK45",
    "scipy-DOP853",
    "scipy-RK23",
    "scipy-LSODA",
    "scipy-Radau",
    "scipy-BDF",
]


class BumpSpec(_Strict):
    """A (1-cos) bump in time (seed 003), run with ``ridelab.simulate``; the rear wheels meet
    it wheelbase/speed later."""

    height: float = Field(description="peak height, m")
    start: float = Field(0.5, ge=0, description="start time, s")
    duration: float = Field(0.25, gt=0, description="bump duration, s")
    method: Integrator = Field("rk4", description="integrator of ridelab.simulate")

    def build(self):
        """The :class:`~ridelab.road.CosineBump` road input."""
        import ridelab as rl

        return rl.road.bump(self.height, start=self.start, duration=self.duration)


class SimulateSpec(_Strict):
    """Time domain: a Monte Carlo ensemble of ``n`` seeded realizations of the [road]
    (compiled RK4), and optionally one deterministic bump run."""

    n: int = Field(20, ge=0, le=100_000, description="road realizations (0: bump only)")
    duration: float = Field(20.0, gt=0, description="simulated time of each run, s")
    dt: float = Field(1e-3, gt=0, description="time step, s")
    seed: int = Field(1, ge=0, description="root seed (numpy SeedSequence)")
    outputs: Outputs = None
    discard: float | None = Field(
        None, ge=0, description="start transient left out of the statistics, s"
    )
    confidence: float = Field(0.99, gt=0, lt=1, description="level of the intervals, -")
    bump: BumpSpec | None = None
    force: bool = Field(False, description="run even above the memory or time limit")

    @model_validator(mode="after")
    def _runs_something(self):
        if self.dt >= self.duration:
            raise ValueError(f"dt = {self.dt} must be < duration = {self.duration} (s)")
        if self.discard is not None and self.discard >= self.duration:
            raise ValueError(f"discard = {self.discard} must be < duration = {self.duration} (s)")
        if self.n == 0 and self.bump is None:
            raise ValueError("n = 0 and no [simulate.bump]: nothing to run")
        return self


class SweepSpec(_Strict):
    """Design parameters to sweep: parameter path to its values; the grid is their product."""

    parameters: dict[str, list[ParamValue]] = Field(
        min_length=1, description="parameter path to its values (each once)"
    )
    workers: int | None = Field(None, ge=1, description="local worker processes")
    scheduler: str | None = Field(
        None,
        description="Dask scheduler address tcp://HOST:PORT; used only when the user allows "
        "it (ridelab run --allow-scheduler or RIDELAB_ALLOW_SCHEDULER=1)",
    )

    @field_validator("scheduler")
    @classmethod
    def _address(cls, scheduler: str | None) -> str | None:
        from ridelab.sweep.runner import check_scheduler_address

        if scheduler is None:
            return None
        try:
            return check_scheduler_address(scheduler, name="address")
        except RidelabError as exc:  # "address = '...': rule" as "rule (got '...')"
            rule = str(exc).split(": ", 1)[-1]
            raise ValueError(f"{rule} (got {excerpt(scheduler)})") from None

    @field_validator("parameters")
    @classmethod
    def _distinct(cls, parameters: dict[str, list]) -> dict[str, list]:
        empty = [k for k, v in parameters.items() if not v]
        if empty:
            raise ValueError(f"sweep parameters {empty} have no values")
        for path, values in parameters.items():
            _no_duplicates(values, key_path("sweep", "parameters", path))
        return parameters


class ControlMonteCarloSpec(_Strict):
    """The Monte Carlo ensemble of the semi-active (clipped-optimal) car."""

    n: int = Field(16, ge=2, le=100_000, description="road realizations")
    duration: float = Field(16.0, gt=0, description="simulated time of each run, s")
    dt: float = Field(1e-3, gt=0, description="time step (also of the bump runs), s")
    seed: int = Field(1, ge=0, description="root seed (numpy SeedSequence)")

    @model_validator(mode="after")
    def _step_fits(self):
        if self.dt >= self.duration:
            raise ValueError(f"dt = {self.dt} must be < duration = {self.duration} (s)")
        return self


class ControlBumpSpec(_Strict):
    """The (1-cos) bump the three designs drive over."""

    height: float = Field(0.05, description="peak height, m")
    start: float = Field(0.5, ge=0, description="start time, s")
    duration: float = Field(0.25, gt=0, description="bump duration, s")
    time: float = Field(3.0, gt=0, description="simulated time, s")


def _finite_weights(weights: dict[str, float]) -> dict[str, float]:
    for name, w in weights.items():
        if w < 0:
            raise ValueError(f"weight {excerpt(name)} = {w!r} must be >= 0 (1/unit^2)")
    return weights


class ControlSpec(FrequencyGrid):
    """``ridelab control`` as a scenario table (:func:`ridelab.cli.control.run_control`): an
    LQR design (:func:`ridelab.control.lqr`) with actuators across elements, then passive and
    active by PEM on the grid (``ridelab.options.FrequencyGrid``), semi-active by Monte Carlo,
    the three over a bump."""

    weights: Annotated[dict[str, float], AfterValidator(_finite_weights)] = Field(
        min_length=1, description="output name to its weight in the cost, 1/unit^2 (>= 0)"
    )
    force_weight: float = Field(1e-7, gt=0, description="weight of each actuator force, 1/N^2")
    force: bool = Field(False, description="run even above the memory or time limit")
    across: list[str] = Field(
        default_factory=lambda: ["suspension"], min_length=1,
        description="elements the actuators act across (each once)",
    )  # fmt: skip
    bandwidth_hz: float | None = Field(None, gt=0, description="actuator lag corner, Hz")
    max_force: float | None = Field(None, gt=0, description="actuator force limit, N")
    max_rate: float | None = Field(None, gt=0, description="actuator force-rate limit, N/s")
    semi_active: bool = Field(True, description="run the clipped-optimal semi-active car")
    c_min: float = Field(100.0, ge=0, description="variable damper, least damping, N s/m")
    c_max: float = Field(4000.0, gt=0, description="variable damper, most damping, N s/m")
    variable_dampers: list[str] | None = Field(
        None, description="passive damping paths set to 0 in the semi-active car (default "
        "<across>_damper.c1 or <across>.c)",
    )  # fmt: skip
    monte_carlo: ControlMonteCarloSpec = Field(
        default_factory=lambda: ControlMonteCarloSpec.model_validate({})
    )
    bump: ControlBumpSpec = Field(default_factory=lambda: ControlBumpSpec.model_validate({}))

    @field_validator("across")
    @classmethod
    def _distinct_across(cls, across: list[str]) -> list[str]:
        return _no_duplicates(across, "across")

    @model_validator(mode="after")
    def _damper_range(self):
        if self.c_max <= self.c_min:
            raise ValueError(f"c_max = {self.c_max} must be > c_min = {self.c_min} (N s/m)")
        return self

    def settings(self) -> dict[str, Any]:
        """The keyword settings of :func:`ridelab.cli.control.run_control`."""
        return {
            "across": list(self.across),
            "bandwidth_hz": self.bandwidth_hz,
            "max_force": self.max_force,
            "max_rate": self.max_rate,
            "semi_active": self.semi_active,
            "c_min": self.c_min,
            "c_max": self.c_max,
            "variable_dampers": self.variable_dampers,
            "f": self.values(),
            "monte_carlo": self.monte_carlo.model_dump(),
            "bump": self.bump.model_dump(),
        }


class Scenario(_Strict):
    """A validated scenario (``ridelab schema`` prints its JSON schema)."""

    name: str = "scenario"
    speeds: list[Annotated[float, Field(gt=0)]] = Field(
        min_length=1, description="vehicle speeds, m/s (each once)"
    )

    @field_validator("speeds", mode="before")
    @classmethod
    def _no_boolean_speeds(cls, speeds):
        """Booleans are not numbers (``speeds = [true]`` was 1 m/s)."""
        if isinstance(speeds, list):
            for i, v in enumerate(speeds):
                if isinstance(v, bool):
                    raise ValueError(f"speeds.{i} = {v!r} (bool): expected a speed in m/s")
        return speeds

    vehicle: VehicleSpec
    road: RoadSpec | None = None
    modes: ModesSpec | None = None
    frf: FrfSpec | None = None
    random: RandomSpec | None = None
    equivalent_linearization: LinearizationSpec | None = None
    simulate: SimulateSpec | None = None
    sweep: SweepSpec | None = None
    control: ControlSpec | None = None
    periodic: PeriodicSpec | None = None  # the periodic tables: ridelab.io.scenario_periodic
    frequency_sweep: FrequencySweepSpec | None = None
    hbm: HbmSpec | None = None
    optimize: OptimizeSpec | None = None  # `ridelab optimize` (ridelab.io.scenario_optimize)

    @field_validator("speeds")
    @classmethod
    def _distinct_speeds(cls, speeds: list[float]) -> list[float]:
        return _no_duplicates(speeds, "speeds")

    def analyses(self) -> list[str]:
        """Names of the analysis tables given, in run order."""
        return [k for k in ANALYSES if getattr(self, k) is not None]


def scenario_schema() -> dict:
    """The JSON schema of a scenario file (pydantic ``model_json_schema``)."""
    return Scenario.model_json_schema()


# --- messages ------------------------------------------------------------------------------
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
#: the most characters of a key quoted in a message
_KEY_CHARS = 80
#: the most problems listed one by one; the others are counted
MAX_PROBLEMS = 20


def _key(part) -> str:
    """A key as TOML writes it: bare when it can be, else quoted (``"body.mass"``)."""
    text = str(part)
    if len(text) > _KEY_CHARS:  # a key is quoted by an excerpt only
        text = text[: _KEY_CHARS - 1] + "…"
    if _BARE_KEY.fullmatch(text):
        return text
    return _printable(json.dumps(text, ensure_ascii=False))  # its escapes are TOML's too


_printable = printable


def key_path(*parts) -> str:
    """A key path as written in the messages: ``vehicle.set."body.mass"``, ``speeds.1``."""
    return ".".join(_key(p) for p in parts) or "(top level)"


def _message(err: ErrorDetails) -> str:
    if err["type"] == "value_error":
        return str(err["ctx"]["error"])
    return err["msg"]


def _schema_problems(exc: ValidationError) -> list[str]:
    lines = []
    for err in exc.errors():
        value = err.get("input")
        own = err["type"] == "value_error"  # ridelab's own messages show the value already
        shown = "" if own or isinstance(value, dict) else f" (got {excerpt(value)})"
        lines.append(f"  {key_path(*err['loc'])}: {_message(err)}{shown}")
    return lines


# --- checks that need the vehicle or the road ----------------------------------------------
def _section(data: Any, name: str, cls: type[BaseModel]):
    """The validated table ``name`` of ``data``; None where it is absent or invalid (its
    schema problems are reported already)."""
    if not isinstance(data, dict) or not isinstance(data.get(name), dict):
        return None
    try:
        return cls.model_validate(data[name])
    except ValidationError:
        return None


def _sections(data: Any) -> dict[str, BaseModel | None]:
    fields = Scenario.model_fields
    out: dict[str, BaseModel | None] = {}
    for name in (*INPUT_TABLES, *ANALYSES):
        annotation = fields[name].annotation
        cls = annotation if isinstance(annotation, type) else _optional_type(annotation)
        out[name] = _section(data, name, cls)
    return out


def _optional_type(annotation) -> type[BaseModel]:
    return next(a for a in get_args(annotation) if a is not type(None))


def _raw_table(data: Any, *keys: str) -> dict:
    for key in keys:
        data = data.get(key) if isinstance(data, dict) else None
    return data if isinstance(data, dict) else {}


def _valid_value(value: Any) -> bool:
    try:
        _param_value(value)
    except ValueError:
        return False
    return True


def _vehicle(data: Any) -> tuple[Any, list[str]]:
    """The preset with every well-typed ``vehicle.set`` override that it accepts (for the
    checks that follow), and the problems naming ``vehicle.*`` key paths. Works on the raw
    table, so that a mistyped value does not hide an unknown parameter path beside it."""
    raw = _raw_table(data, "vehicle")
    preset, options = raw.get("preset"), raw.get("options", {})
    if not isinstance(preset, str) or not isinstance(options, dict):
        return None, []  # reported by the schema
    import ridelab as rl

    try:
        model = rl.preset(preset, **{str(k): v for k, v in options.items()})
    except _BUILD_ERRORS as exc:
        return None, [
            f"  {'vehicle.options' if preset in rl.presets() else 'vehicle.preset'}: {exc}"
        ]
    problems = []
    for path, value in _raw_table(raw, "set").items():
        if not _valid_value(value):
            continue  # reported by the schema
        try:
            model = model.replace({path: _param_value(value)})
        except _BUILD_ERRORS as exc:
            problems.append(f"  {key_path('vehicle', 'set', path)}: {exc}")
    return model, problems


def _check_sweep(model, sweep: SweepSpec | None) -> Iterator[str]:
    if model is None or sweep is None:
        return
    for path, values in sweep.parameters.items():
        for j, value in enumerate(values):
            try:
                model.replace({path: value})
            except _BUILD_ERRORS as exc:
                yield f"  {key_path('sweep', 'parameters', path, j)}: {exc}"
                break


def _check_outputs(model, data: Any) -> Iterator[str]:
    if model is None:
        return
    known = model.output_names
    for name in ("random", "equivalent_linearization", "simulate"):
        outputs = _raw_table(data, name).get("outputs")
        for j, out in enumerate(outputs if isinstance(outputs, list) else []):
            if isinstance(out, str) and out not in known:
                yield (
                    f"  {key_path(name, 'outputs', j)}: output {excerpt(out)} is not defined for "
                    f"preset {model.name!r} (available: {', '.join(known)})"
                )


def _check_road(data: Any, sections: dict) -> Iterator[str]:
    road = sections["road"]
    if road is not None and road.is_profile:
        yield from profile_problems(data, road, sections)
    elif road is not None:
        try:
            road.build()
        except _BUILD_ERRORS as exc:
            yield f"  road: {exc}"
    simulate = sections["simulate"]
    needs = [k for k in ("random", "equivalent_linearization", "control")
             if sections[k] is not None]  # fmt: skip
    if simulate is not None and simulate.n > 0:
        needs.append("simulate")
    has_road = isinstance(data, dict) and data.get("road") is not None
    if needs and not has_road:
        yield f"  road: analyses {needs} need a [road] table (a spectral road)"
    method = _raw_table(data, "random").get("method")
    if method == "lyapunov" and road is not None and not road.is_profile:
        if not road.has_rational_filter:
            kind = f"two_slope = {road.two_slope!r}" if road.two_slope else f"w = {road.w:g}"
            yield (
                f"  random.method: 'lyapunov' supports ISO 8608 roads with w = 2 only (the "
                f"[road] has {kind}); use method = 'pem'"
            )


def _check_bump(sections: dict) -> Iterator[str]:
    simulate = sections["simulate"]
    if simulate is None or simulate.bump is None:
        return
    try:
        simulate.bump.build()
    except _BUILD_ERRORS as exc:
        yield f"  simulate.bump: {exc}"


def _check_control(model, control: ControlSpec | None) -> Iterator[str]:
    """The actuators' elements, the weighted outputs and the variable dampers' paths of
    ``[control]`` against the vehicle (the design itself runs with the scenario)."""
    if model is None or control is None:
        return
    from ridelab.cli.control import actuated

    act = {"bandwidth_hz": control.bandwidth_hz, "max_force": control.max_force,
           "max_rate": control.max_rate}  # fmt: skip
    try:
        car = actuated(model, control.across, **act)
    except _BUILD_ERRORS as exc:
        yield f"  {key_path('control', 'across')}: {exc}"
        return
    for name in control.weights:
        if name not in car.output_names:
            yield (
                f"  {key_path('control', 'weights', name)}: output {excerpt(name)} is not "
                f"defined for preset {model.name!r} with its actuators (available: "
                f"{', '.join(car.output_names)})"
            )
    for j, path in enumerate(control.variable_dampers or []):
        try:
            model.get(path)
        except _BUILD_ERRORS as exc:
            yield f"  {key_path('control', 'variable_dampers', j)}: {exc}"


def _lyapunov_problems(sc: Scenario) -> list[str]:
    """``method = "lyapunov"`` also rejects outputs that the shaping filter's white noise
    drives directly (tyre damping): a covariance solve at each speed (milliseconds) finds
    them now rather than in the middle of a run. Run on a scenario valid otherwise."""
    if sc.random is None or sc.random.method != "lyapunov":
        return []
    import numpy as np

    import ridelab as rl

    assert sc.road is not None  # _check_road: random needs a [road] table
    model, road, spec = sc.vehicle.build(), sc.road.build(), sc.random
    for speed in sc.speeds:
        try:
            rl.random_response(
                model,
                road,
                speed=speed,
                f=np.array([spec.fmin, spec.fmax]),
                outputs=spec.outputs,
                method="lyapunov",
            )
        except _BUILD_ERRORS as exc:
            return [f"  random: {exc}"]
    return []


def _semantic_problems(data: Any) -> list[str]:
    sections = _sections(data)
    model, problems = _vehicle(data)
    checks: list[Callable[[], Iterator[str]]] = [
        lambda: _check_sweep(model, cast("SweepSpec | None", sections["sweep"])),
        lambda: _check_outputs(model, data),
        lambda: _check_road(data, sections),
        lambda: _check_bump(sections),
        lambda: _check_control(model, cast("ControlSpec | None", sections["control"])),
        lambda: optimize_problems(model, data, RoadSpec, key_path),
        lambda: periodic_problems(model, data, key_path),
    ]
    for check in checks:
        problems.extend(check())
    return problems


def parse_scenario(data: dict, *, source: str = "scenario") -> Scenario:
    """Validate a scenario mapping: the schema, then the parameter paths and values, output
    names and road requirements against the preset and the road; on a scenario valid so far,
    ``method = "lyapunov"`` is tried at every speed (a covariance solve, milliseconds).

    Raises
    ------
    ScenarioError
        Listing every problem with its key path (``speeds.1``, ``vehicle.set."body.mass"``,
        ``random.outputs.0``, ...).
    """
    problems: list[str] = []
    sc = None
    try:
        sc = Scenario.model_validate(data)
    except ValidationError as exc:
        problems.extend(_schema_problems(exc))
    problems.extend(_semantic_problems(data))
    if sc is not None and not problems:
        problems = _lyapunov_problems(sc)
    if problems or sc is None:  # sc is None only with schema problems
        lines = [f"  {_printable(p[2:])}" for p in problems[:MAX_PROBLEMS]]
        if len(problems) > MAX_PROBLEMS:
            lines.append(f"  … and {len(problems) - MAX_PROBLEMS:,} more")
        where = _printable(excerpt(source)) if len(source) > 200 else source
        raise ScenarioError("\n".join([f"{where}: {len(problems):,} problem(s)", *lines]))
    return sc


def _profile_beside(data: dict, path: Path) -> dict:
    """``[road] profile``: a relative path is relative to the scenario file."""
    road = data.get("road")
    if isinstance(road, dict) and isinstance(road.get("profile"), str) and road["profile"]:
        profile = Path(road["profile"]).expanduser()
        if not profile.is_absolute():
            road["profile"] = str(path.parent / profile)
    return data


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file (UTF-8).

    The file must be a regular file of at most :data:`MAX_SCENARIO_BYTES` bytes nesting at
    most :data:`MAX_NESTING` levels (checked before it is parsed: ``/dev/zero`` or a key
    nested 1,000 deep is refused at once).

    Raises
    ------
    ScenarioError
        Naming the file when it cannot be read or decoded, is too large or too deep or is
        not valid TOML, and every problem of its content otherwise.
    """
    path = Path(path)
    text = read_scenario_text(path)
    try:
        data = _profile_beside(tomllib.loads(text), path)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{_printable(excerpt(str(path)))}: not valid TOML: {exc}") from None
    except RecursionError:  # pragma: no cover - nesting_depth refuses it before
        raise ScenarioError(f"{path}: nested too deeply to read") from None
    return parse_scenario(data, source=str(path))
