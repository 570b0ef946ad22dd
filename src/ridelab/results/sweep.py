"""Frozen, labelled results of a parameter sweep with the state carried
(:func:`ridelab.sweep_response`): the branches of each direction and their jumps.

Statistics (``harmonics``, ``equivalent_rms``, ``mean``, ``min``, ``max``) are keyed by output
name *and* by state name (``"body_disp"`` and ``"body.z"``): outputs are deviations from the
static equilibrium, states are in the model's own coordinates (gravity included, as seed 002
writes ``x2``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import ClassVar

import numpy as np

from ridelab.errors import ParameterError, UnknownOutputError
from ridelab.results._shared import _check_quantities, _getstate, _setstate
from ridelab.results.base import Result, _rounded, frozen_array, frozen_map

__all__ = ["SweepResult", "SweepBranch", "Jump"]


@dataclass(frozen=True)
class Jump:
    """A jump of a sweep branch between two adjacent values.

    Attributes
    ----------
    direction : str
        ``"forward"`` or ``"backward"``.
    quantity : str
        The output or state that jumps.
    measure : str
        ``"equivalent_rms"`` or ``"mean"``.
    value_before, value_after : float
        Parameter values either side, in sweep order, in the parameter's unit (Hz for the
        frequency, m for the amplitude).
    before, after : float
        The measure either side, in the quantity's unit (m, m/s, m/s^2, N …).
    relative_size : float
        ``|after − before|`` over the measure's range on the branch, -.
    """

    direction: str
    quantity: str
    measure: str
    value_before: float
    value_after: float
    before: float
    after: float
    relative_size: float

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True, eq=False)
class SweepBranch:
    """One direction of a sweep: the fields of :class:`PeriodicResult` stacked over
    ``values`` (in the order given, whichever way the branch ran).

    Attributes
    ----------
    direction : str
        ``"forward"`` (run in the order of ``values``) or ``"backward"`` (reversed).
    parameter : str
        Swept parameter path.
    values : ndarray, shape (n_v,)
        Parameter values, its unit.
    regime : tuple of str, length n_v
        Regime at each value (``"diverged"`` where the motion escaped).
    period : ndarray of int, shape (n_v,)
    poincare : ndarray, shape (n_v, record_periods, n_x)
        Sections; NaN where diverged.
    lle : ndarray, shape (n_v,)
        Largest Lyapunov exponent, 1/s.
    lle_ci : ndarray, shape (n_v, 2)
    harmonic_frequencies_hz : ndarray, shape (n_v, n_h + 1)
    harmonics : mapping of str to ndarray, shape (n_v, n_h + 1)
    equivalent_rms, mean, min, max : mapping of str to ndarray, shape (n_v,)
    final_state : ndarray, shape (n_v, n_x)
        State at the end of each value (the start of the next); NaN where diverged.
    restarted : ndarray of bool, shape (n_v,)
        The value started from the static equilibrium because the previous one diverged.
    failures : tuple of str
        One line per diverged value: when and where it escaped.
    notes : tuple of str, length n_v
        Classification notes per value ("" when none).
    line_fraction : ndarray, shape (n_v,)
    jumps : tuple of Jump
    state_names : tuple of str
    quantities : tuple of str
        The outputs then the states.
    second_frequency_hz : tuple of (float or None), length n_v
        The self-excited (second) base frequency of each quasi-periodic value, Hz, named as
        :attr:`ridelab.results.PeriodicResult.second_frequency_hz` names it (the largest
        off-harmonic Hann-windowed peak of the recorded states, parabola-refined:
        :func:`ridelab.results.quasi_periodic.second_frequency`); None at every value whose
        regime is not ``"quasi-periodic"`` (never NaN). :attr:`second_frequency_mask` says
        where it is set.
    """

    direction: str
    parameter: str
    values: np.ndarray
    regime: tuple[str, ...]
    period: np.ndarray
    poincare: np.ndarray
    lle: np.ndarray
    lle_ci: np.ndarray
    harmonic_frequencies_hz: np.ndarray
    harmonics: Mapping[str, np.ndarray]
    equivalent_rms: Mapping[str, np.ndarray]
    mean: Mapping[str, np.ndarray]
    min: Mapping[str, np.ndarray]
    max: Mapping[str, np.ndarray]
    final_state: np.ndarray
    restarted: np.ndarray
    failures: tuple[str, ...]
    notes: tuple[str, ...]
    line_fraction: np.ndarray
    jumps: tuple[Jump, ...]
    state_names: tuple[str, ...]
    quantities: tuple[str, ...]
    second_frequency_hz: tuple[float | None, ...] = ()

    __getstate__ = _getstate
    __setstate__ = _setstate

    def __post_init__(self) -> None:
        f2 = tuple(self.second_frequency_hz) or (None,) * len(self.regime)
        if len(f2) != len(self.regime):
            raise ParameterError(
                f"second_frequency_hz has {len(f2)} entries: expected one per value "
                f"({len(self.regime)})"
            )
        f2 = tuple(None if v is None or not np.isfinite(v) else float(v) for v in f2)
        object.__setattr__(self, "second_frequency_hz", f2)
        for name in ("values", "poincare", "lle", "lle_ci", "harmonic_frequencies_hz",
                     "final_state", "line_fraction"):  # fmt: skip
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "period", frozen_array(self.period, np.int64))
        object.__setattr__(self, "restarted", frozen_array(self.restarted, bool))
        for name in ("harmonics", "equivalent_rms", "mean", "min", "max"):
            object.__setattr__(self, name, frozen_map(dict(getattr(self, name))))
        for name in ("regime", "failures", "notes", "jumps", "state_names", "quantities"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    @property
    def second_frequency_mask(self) -> np.ndarray:
        """Where :attr:`second_frequency_hz` is set (the quasi-periodic values), bool (n_v,)."""
        return np.array([v is not None for v in self.second_frequency_hz], bool)

    def second_frequency_array(self, fill: float = 0.0) -> np.ndarray:
        """:attr:`second_frequency_hz` as floats, Hz (n_v,), ``fill`` where it is None."""
        return np.array([fill if v is None else v for v in self.second_frequency_hz], float)

    @property
    def diverged(self) -> np.ndarray:
        """Where the motion diverged, bool (n_v,)."""
        return np.array([r == "diverged" for r in self.regime])

    def section(self, name: str) -> np.ndarray:
        """Poincaré points of one state, shape (n_v, record_periods)."""
        if name not in self.state_names:
            raise UnknownOutputError(
                f"state {name!r} not in this sweep (states: {', '.join(self.state_names)})"
            )
        return self.poincare[:, :, self.state_names.index(name)]


@dataclass(frozen=True, eq=False)
class SweepResult(Result):
    """A sweep of the periodic steady state over one parameter, in one or both directions
    (:func:`ridelab.sweep_response`).

    Attributes
    ----------
    parameter : str
        Swept parameter (``"excitation.frequency_hz"``, ``"excitation.amplitude"`` or a model
        path such as ``"tyre.c"``).
    parameter_unit : str
    values : ndarray, shape (n_v,)
    forward, backward : SweepBranch or None
        The branches run (None when not run).
    jumps : tuple of Jump
        Every jump of both branches.
    hysteresis : tuple of (float, float)
        Value intervals where the two directions disagree (a different period, one diverged,
        or an equivalent RMS or mean apart by more than ``hysteresis_tol`` of its range).
    outputs : tuple of str
    state_names : tuple of str
    units : mapping of str to str
        Unit of each output and state.
    model_name : str
    speed : float
        m/s.
    excitation : str
        The forcing at the first value, described.
    fixed : mapping of str to float
        The excitation settings held fixed (``frequency_hz``, ``amplitude``).
    options : mapping
        Integration and classification settings.
    """

    parameter: str
    parameter_unit: str
    values: np.ndarray
    forward: SweepBranch | None
    backward: SweepBranch | None
    jumps: tuple[Jump, ...]
    hysteresis: tuple[tuple[float, float], ...]
    outputs: tuple[str, ...]
    state_names: tuple[str, ...]
    units: Mapping[str, str]
    model_name: str
    speed: float
    excitation: str
    fixed: Mapping[str, float] = field(default_factory=dict)
    options: Mapping[str, float] = field(default_factory=dict)
    analysis: ClassVar[str] = "sweep_response"

    __getstate__ = _getstate
    __setstate__ = _setstate

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", frozen_array(self.values))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "jumps", tuple(self.jumps))
        object.__setattr__(self, "hysteresis", tuple(map(tuple, self.hysteresis)))
        for name in ("units", "fixed", "options"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    @property
    def branches(self) -> tuple[SweepBranch, ...]:
        """The branches run, forward first."""
        return tuple(b for b in (self.forward, self.backward) if b is not None)

    @property
    def quantities(self) -> tuple[str, ...]:
        return (*self.outputs, *self.state_names)

    def to_xarray(self):
        """One Dataset over (``direction``, ``value``, ``record``, ``state``, ``harmonic``):
        ``poincare``, ``regime``, ``period``, ``lle``, ``lle_lo``, ``lle_hi``,
        ``final_state``, ``restarted``, ``second_frequency`` (Hz; 0 where the value is not
        quasi-periodic, which ``second_frequency_valid`` marks False) and per quantity
        ``equivalent_rms.<q>``, ``mean.<q>``, ``min.<q>``, ``max.<q>``, ``harmonics.<q>``;
        NaN only where a value diverged."""
        import xarray as xr

        br = self.branches
        stack = lambda get: np.stack([get(b) for b in br])  # noqa: E731
        dims2 = ("direction", "value")
        unit = {"units": self.parameter_unit}
        per_state, none = {"units": "per state (coordinate state_unit)"}, {"units": "-"}
        data = {
            "poincare": (("direction", "value", "record", "state"), stack(lambda b: b.poincare),
                         per_state),
            "regime": (dims2, stack(lambda b: np.array(b.regime, dtype=str)), none),
            "period": (dims2, stack(lambda b: b.period), none),
            "lle": (dims2, stack(lambda b: b.lle), {"units": "1/s"}),
            "lle_lo": (dims2, stack(lambda b: b.lle_ci[:, 0]), {"units": "1/s"}),
            "lle_hi": (dims2, stack(lambda b: b.lle_ci[:, 1]), {"units": "1/s"}),
            "final_state": (("direction", "value", "state"), stack(lambda b: b.final_state),
                            per_state),
            "restarted": (dims2, stack(lambda b: b.restarted), none),
            "line_fraction": (dims2, stack(lambda b: b.line_fraction), {"units": "-"}),
            "second_frequency": (dims2, stack(lambda b: b.second_frequency_array()),
                                 {"units": "Hz", "valid_where": "second_frequency_valid"}),
            "second_frequency_valid": (dims2, stack(lambda b: b.second_frequency_mask), none),
            "harmonic_frequency": (("direction", "value", "harmonic"),
                                   stack(lambda b: b.harmonic_frequencies_hz),
                                   {"units": "Hz"}),  # fmt: skip
        }
        for q in self.quantities:
            u = {"units": self.units.get(q, "")}
            for m in ("equivalent_rms", "mean", "min", "max"):
                data[f"{m}.{q}"] = (dims2, stack(lambda b, m=m, q=q: getattr(b, m)[q]), u)
            data[f"harmonics.{q}"] = (("direction", "value", "harmonic"),
                                      stack(lambda b, q=q: b.harmonics[q]), u)  # fmt: skip
        n_h = br[0].harmonic_frequencies_hz.shape[1]
        return xr.Dataset(
            data,
            coords={
                "direction": [b.direction for b in br],
                "value": ("value", self.values, unit),
                "record": np.arange(br[0].poincare.shape[1]),
                "state": list(self.state_names),
                "state_unit": ("state", [self.units.get(n, "") for n in self.state_names]),
                "harmonic": np.arange(n_h),
            },
            attrs={"model": self.model_name, "parameter": self.parameter,
                   "excitation": self.excitation, "speed_m_s": self.speed,
                   **{f"fixed.{k}": v for k, v in self.fixed.items()},
                   **{f"option.{k}": v for k, v in self.options.items()}},  # fmt: skip
        )

    def to_dataframe(self):
        """The scalar fields, one row per (direction, value): regime, period, LLE, restarted
        and the equivalent RMS, mean, min and max of every quantity (``"name [unit]"``)."""
        import pandas as pd

        rows = []
        for b in self.branches:
            for i, v in enumerate(b.values):
                row = {"direction": b.direction, f"{self.parameter} [{self.parameter_unit}]": v,
                       "regime": b.regime[i], "period": int(b.period[i]),
                       "lle [1/s]": b.lle[i], "lle_lo [1/s]": b.lle_ci[i, 0],
                       "lle_hi [1/s]": b.lle_ci[i, 1],
                       "restarted": bool(b.restarted[i])}  # fmt: skip
                for q in self.quantities:
                    u = self.units.get(q, "")
                    for m in ("equivalent_rms", "mean", "min", "max"):
                        row[f"{m}.{q} [{u}]"] = getattr(b, m)[q][i]
                rows.append(row)
        return pd.DataFrame(rows)

    def summary(self) -> dict:
        """Regime counts, jumps, hysteresis intervals and failures per branch, with the
        second frequency of each quasi-periodic value (``second_frequency_hz``: a list of
        ``[value, f₂ (Hz)]``, the parameter in its unit)."""
        out = {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "method": "rk4-stroboscopic",
            "parameter": self.parameter,
            "parameter_unit": self.parameter_unit,
            "values": [float(self.values[0]), float(self.values[-1]), int(self.values.size)],
            "excitation": self.excitation,
            "fixed": dict(self.fixed),
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "jumps": [j.as_dict() for j in self.jumps],
            "hysteresis": [list(h) for h in self.hysteresis],
            "options": dict(self.options),
        }
        for b in self.branches:
            regimes, counts = np.unique(np.array(b.regime, dtype=str), return_counts=True)
            out[b.direction] = {
                "regimes": dict(zip(regimes.tolist(), counts.tolist(), strict=True)),
                "diverged_values": b.values[b.diverged].tolist(),
                "restarted_values": b.values[b.restarted].tolist(),
                "failures": list(b.failures),
                "second_frequency_hz": [[float(v), f2] for v, f2 in
                                        zip(b.values, b.second_frequency_hz, strict=True)
                                        if f2 is not None],
            }
        return out

    def _html_table(self) -> tuple[list[str], list[list[str]]]:
        """Per branch and output: the regimes met, the largest equivalent RMS and the value
        where it is reached, the jumps of that output."""
        rows = []
        for b in self.branches:
            regimes, counts = np.unique(np.array(b.regime, dtype=str), return_counts=True)
            met = ", ".join(f"{r} ×{c}" for r, c in zip(regimes, counts, strict=True))
            for o in self.outputs:
                rms = np.asarray(b.equivalent_rms[o], dtype=float)
                ok = np.isfinite(rms)
                i = int(np.argmax(np.where(ok, rms, -np.inf))) if ok.any() else None
                jumps = sum(j.direction == b.direction and j.quantity == o for j in self.jumps)
                rows.append([b.direction, o, self.units.get(o, ""), met,
                             _rounded(rms[i]) if i is not None else "–",
                             _rounded(float(b.values[i])) if i is not None else "–",
                             str(jumps)])  # fmt: skip
        head = ["branch", "output", "unit", "regimes", "largest equivalent RMS",
                f"at {self.parameter} [{self.parameter_unit}]", "jumps"]  # fmt: skip
        return head, rows

    def plot(self, outputs=None, ax=None, *, kind: str | None = None):
        """``kind="bifurcation"``: the Poincaré points of each named state over the values
        (default the first DOF), forward and backward side by side; ``kind="amplitude"``:
        the equivalent RMS and mean of each named quantity (default the first DOF) over the
        values, both directions, jumps marked. Without ``kind``: the bifurcation diagram when
        every name is a state, else the amplitudes. Returns the Figure."""
        from ridelab.plot.periodic import plot_sweep

        if kind not in (None, "bifurcation", "amplitude"):
            raise ParameterError(f"kind = {kind!r}: must be 'bifurcation' or 'amplitude'")
        names = _check_quantities(self, outputs, default=self.state_names[:1])
        if kind is None:
            states = all(n in self.state_names for n in names)
            kind = "bifurcation" if states else "amplitude"
        if kind == "bifurcation":
            bad = [n for n in names if n not in self.state_names]
            if bad:
                raise UnknownOutputError(
                    f"kind='bifurcation' draws sections of states; {bad[0]!r} is not a state "
                    f"(states: {', '.join(self.state_names)})"
                )
        return plot_sweep(self, names, kind=kind, ax=ax)
