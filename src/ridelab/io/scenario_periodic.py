"""The periodic nonlinear analyses as scenario tables: ``[periodic]`` (``ridelab periodic``,
:func:`ridelab.periodic_response`), ``[frequency_sweep]`` (``ridelab sweep``,
:func:`ridelab.sweep_response`: the steady state carried from value to value, jumps and
hysteresis) and ``[hbm]`` (``ridelab hbm``, :func:`ridelab.continuation`: harmonic balance
with stability and bifurcations). ``ridelab run`` runs each as one task per speed and sweep
point (:mod:`ridelab.io.run_periodic`). The defaults are the CLI's. Example::

    [periodic]                           # sine road A·sin(2πft) under every wheel
    frequency = 4.0                      # Hz
    amplitude = 0.05                     # m
    transient_periods = 300              # the CLI's --transient, --record, --steps
    record_periods = 100
    steps_per_period = 200
    initial = { "body.z" = -0.47 }       # state = value (SI), the rest at equilibrium
    [frequency_sweep]                    # `[sweep]` is the parameter sweep
    start = 2.0                          # Hz (the CLI's --from/--to)
    stop = 5.0
    n_values = 31
    amplitude = 0.05                     # m
    direction = "both"                   # forward, backward or both
    [hbm]                                # harmonic-balance continuation
    start = 1.0                          # Hz
    stop = 20.0
    amplitude = 0.01                     # m
    harmonics = 16
    sweep_points = 0                     # time-domain sweep drawn over it (CLI --sweep 141)

Checks that need the vehicle (output and state names, parameter paths) are
:func:`periodic_problems`, called by :func:`ridelab.io.scenario.parse_scenario`; those that
need the assembled system at each speed (RK4 steps, the cost guards) are
:func:`ridelab.io.run_periodic.start_problems`, run by ``ridelab validate`` and before a run.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PlainValidator, model_validator

from ridelab.errors import excerpt

__all__ = [
    "PeriodicSpec",
    "FrequencySweepSpec",
    "HbmSpec",
    "PERIODIC_TABLES",
    "FREQUENCY",
    "AMPLITUDE",
    "periodic_problems",
]

#: the forcing parameters a sweep or a continuation may run over (or a model parameter path)
FREQUENCY, AMPLITUDE = "excitation.frequency_hz", "excitation.amplitude"


def _finite(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"expected a finite number (SI units), got {excerpt(value)}")
    return float(value)


#: a state's initial value (its SI unit)
StateValue = Annotated[float, PlainValidator(_finite, json_schema_input_type=float)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _distinct(spec):
    outputs = spec.outputs or []
    for j, name in enumerate(outputs):
        if name in outputs[:j]:
            raise ValueError(f"{excerpt(name)} at outputs.{j} repeats outputs."
                             f"{outputs.index(name)}: give each output once")  # fmt: skip
    return spec


class _Integration(_Strict):
    """The numerical settings of a periodic steady state (the CLI's ``--transient``,
    ``--record``, ``--steps``; :class:`ridelab.options.PeriodicOptions`)."""

    transient_periods: int = Field(300, ge=0, description="periods discarded first, -")
    record_periods: int = Field(100, ge=2, description="periods recorded, -")
    steps_per_period: int = Field(200, ge=16, description="RK4 steps per forcing period, -")
    initial: dict[str, StateValue] | None = Field(
        None, description="initial state: name (`body.z`, `body.z_dot`) to value, SI units; "
        "the other states at the static equilibrium",
    )  # fmt: skip
    outputs: list[str] | None = Field(None, description="outputs analysed (default all)")
    force: bool = Field(False, description="run even above the memory or time limit")

    def options(self) -> dict[str, int]:
        """The ``options=`` of the library call."""
        return {"transient_periods": self.transient_periods,
                "record_periods": self.record_periods,
                "steps_per_period": self.steps_per_period}  # fmt: skip

    @model_validator(mode="after")
    def _distinct_outputs(self):
        return _distinct(self)


class PeriodicSpec(_Integration):
    """``ridelab periodic``: the harmonic steady state under a sine road ``A·sin(2πft)``
    (:func:`ridelab.periodic_response`): regime, Poincaré section, LLE, harmonics."""

    frequency: float = Field(gt=0, description="forcing frequency, Hz")
    amplitude: float = Field(ge=0, description="road amplitude, m")


def _range(spec, what: str):
    """A sweep's or branch's range: distinct ends, positive for a frequency, >= 0 for an
    amplitude; the fixed forcing given."""
    if spec.start == spec.stop and what == "continuation":
        raise ValueError(f"start = stop = {spec.start}: a continuation needs a range")
    if spec.parameter == FREQUENCY and min(spec.start, spec.stop) <= 0:
        raise ValueError(f"start = {spec.start}, stop = {spec.stop}: frequencies must be > 0 Hz")
    if spec.parameter == AMPLITUDE and min(spec.start, spec.stop) < 0:
        raise ValueError(f"start = {spec.start}, stop = {spec.stop}: amplitudes must be >= 0 m")
    if spec.parameter != FREQUENCY and spec.frequency is None:
        raise ValueError(f"parameter = {spec.parameter!r} needs frequency = <Hz> (the fixed "
                         "forcing frequency)")  # fmt: skip
    if spec.parameter == FREQUENCY and spec.frequency is not None:
        raise ValueError("frequency is the swept parameter: leave frequency out")
    if spec.parameter == AMPLITUDE and spec.amplitude is not None:
        raise ValueError("amplitude is the swept parameter: leave amplitude out")
    return spec


class FrequencySweepSpec(_Integration):
    """``ridelab sweep``: the steady state swept with the state carried from value to value
    (:func:`ridelab.sweep_response`), forward, backward or both; jumps and hysteresis."""

    parameter: str = Field(
        FREQUENCY, min_length=1, description="excitation.frequency_hz (Hz), "
        "excitation.amplitude (m), excitation.phase (rad) or a model parameter path (SI)",
    )  # fmt: skip
    start: float = Field(description="first value, the parameter's unit (CLI --from)")
    stop: float = Field(description="last value, the parameter's unit (CLI --to)")
    n_values: int = Field(141, ge=1, le=100_000, description="values, evenly spaced")
    amplitude: float | None = Field(None, ge=0, description="road amplitude, m")
    frequency: float | None = Field(None, gt=0, description="forcing frequency, Hz")
    direction: Literal["forward", "backward", "both"] = "forward"
    jump_threshold: float = Field(0.1, gt=0, description="smallest jump, of the range, -")
    hysteresis_tol: float = Field(0.02, gt=0, description="hysteresis disagreement, -")

    @model_validator(mode="after")
    def _forcing(self):
        if self.parameter != AMPLITUDE and self.amplitude is None:
            raise ValueError(f"parameter = {self.parameter!r} needs amplitude = <m> (the road "
                             "amplitude)")  # fmt: skip
        return _range(self, "sweep")

    def values(self):
        """The swept values (``numpy.linspace(start, stop, n_values)``, as the CLI)."""
        import numpy as np

        return np.linspace(self.start, self.stop, self.n_values)


class HbmSpec(_Strict):
    """``ridelab hbm``: the harmonic-balance (or shooting) branch over a parameter range
    (:func:`ridelab.continuation`): Floquet/Hill stability, folds, period doublings,
    Neimark–Sacker points; optionally the time-domain sweep drawn over it."""

    parameter: str = Field(
        FREQUENCY, min_length=1, description="excitation.frequency_hz (Hz), "
        "excitation.amplitude (m), speed (m/s) or a model parameter path (SI units)",
    )  # fmt: skip
    start: float = Field(1.0, description="start of the range, the parameter's unit")
    stop: float = Field(20.0, description="end of the range, the parameter's unit")
    amplitude: float | None = Field(0.01, ge=0, description="road amplitude, m")
    frequency: float | None = Field(None, gt=0, description="forcing frequency, Hz")
    harmonics: int = Field(16, ge=1, le=1000, description="harmonics H of the orbit")
    solver: Literal["harmonic-balance", "shooting"] = "harmonic-balance"
    sweep_points: int = Field(141, ge=0, le=100_000,
                              description="points of the time-domain sweep overlay (0: none)")
    outputs: list[str] | None = Field(None, description="outputs recorded (default all)")
    force: bool = Field(False, description="run even above the memory or time limit")

    @model_validator(mode="after")
    def _forcing(self):
        if self.parameter == "speed" and min(self.start, self.stop) < 0:
            raise ValueError(f"start = {self.start}, stop = {self.stop}: speeds must be >= 0")
        if self.parameter != AMPLITUDE and self.amplitude is None:
            raise ValueError(f"parameter = {self.parameter!r} needs amplitude = <m>")
        return _range(_distinct(self), "continuation")


#: the periodic analysis tables, in run order
PERIODIC_TABLES = ("periodic", "frequency_sweep", "hbm")


def _raw(data: Any, name: str) -> dict:
    table = data.get(name) if isinstance(data, dict) else None
    return table if isinstance(table, dict) else {}


def _names(model, table: str, raw: dict, key_path: Callable[..., str]) -> Iterator[str]:
    outputs = raw.get("outputs")
    known = model.output_names
    for j, out in enumerate(outputs if isinstance(outputs, list) else []):
        if isinstance(out, str) and out not in known:
            yield (f"  {key_path(table, 'outputs', j)}: output {excerpt(out)} is not defined "
                   f"for preset {model.name!r} (available: {', '.join(known)})")  # fmt: skip
    initial = raw.get("initial")
    if isinstance(initial, dict) and initial:
        from ridelab.model import assemble

        try:
            states = assemble(model, speed=0.0, require_stable=False).state_names
        except Exception:  # noqa: BLE001 - the assembly's problem is reported by the run checks
            return
        for name in initial:
            if name not in states:
                yield (f"  {key_path(table, 'initial', name)}: no state {excerpt(name)} in "
                       f"preset {model.name!r} (states: {', '.join(states)})")  # fmt: skip


def _parameter(model, table: str, raw: dict, key_path: Callable[..., str]) -> Iterator[str]:
    path = raw.get("parameter")
    own = (FREQUENCY, AMPLITUDE, "speed") if table == "hbm" else (
        FREQUENCY, AMPLITUDE, "excitation.phase")  # fmt: skip
    if not isinstance(path, str) or not path or path in own:
        return
    if path.startswith("excitation."):
        yield (f"  {key_path(table, 'parameter')}: {excerpt(path)} is not a forcing parameter "
               f"(use {' or '.join(own)}, or a model parameter path)")  # fmt: skip
        return
    try:
        model.get(path)
    except Exception as exc:  # noqa: BLE001 - the model's own message names the rule
        yield f"  {key_path(table, 'parameter')}: {exc}"


def periodic_problems(model, data: Any, key_path: Callable[..., str]) -> Iterator[str]:
    """Problems of the periodic tables beyond their schema that the vehicle shows: output
    names (``periodic.outputs.0``), initial state names (``periodic.initial."body.zz"``)
    and the swept or continued parameter path (``frequency_sweep.parameter``).

    Parameters
    ----------
    model : VehicleModel or None
        The scenario's vehicle (None: it is invalid, nothing is checked).
    data : dict
        The raw scenario mapping.
    key_path : callable
        :func:`ridelab.io.scenario.key_path` (passed in: that module imports this one).
    """
    if model is None:
        return
    for table in PERIODIC_TABLES:
        raw = _raw(data, table)
        if not raw and not (isinstance(data, dict) and table in data):
            continue
        yield from _names(model, table, raw, key_path)
        if table != "periodic":
            yield from _parameter(model, table, raw, key_path)
