"""Frozen, labelled results of the periodic-forcing analyses: one steady state, sweeps with
their jumps and hysteresis, regime maps and basins of attraction.

Statistics (``harmonics``, ``equivalent_rms``, ``mean``, ``min``, ``max``) are keyed by output
name *and* by state name (``"body_disp"`` and ``"body.z"``): outputs are deviations from the
static equilibrium, states are in the model's own coordinates (gravity included, as seed 002
writes ``x2``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import ParameterError, UnknownOutputError
from ridelab.results.base import Result, frozen_array, frozen_map
from ridelab.results.timedomain import OutputNames

__all__ = ["PeriodicResult", "SweepBranch", "SweepResult", "Jump", "RegimeMapResult",
           "BasinsResult", "Attractor", "REGIME_COLORS", "REGIME_CODES", "regime_code",
           "regime_name"]  # fmt: skip

#: integer codes of the regimes (maps, NetCDF): period-k is k, the others are negative
REGIME_CODES = {"quasi-periodic": -1, "chaotic": -2, "diverged": -3}


def regime_code(regime: str) -> int:
    """Integer code of a regime: ``k`` for ``"period-k"``, negative for the others."""
    if regime.startswith("period-"):
        return int(regime.split("-", 1)[1])
    return REGIME_CODES[regime]


def regime_name(code: int) -> str:
    """Inverse of :func:`regime_code`."""
    code = int(code)
    if code > 0:
        return f"period-{code}"
    for name, c in REGIME_CODES.items():
        if c == code:
            return name
    raise ValueError(f"regime code {code}: unknown")

#: figure colours of the regimes (period-k cycles through the first entries)
REGIME_COLORS = {"period": ("#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#17becf", "#bcbd22",
                            "#e377c2", "#393b79", "#637939", "#8c6d31"),
                 "quasi-periodic": "#ff7f0e", "chaotic": "#d62728",
                 "diverged": "#7f7f7f"}  # fmt: skip


def _check_quantities(result, names, *, default) -> list[str]:
    """``names`` (or ``default``) after checking each is an output or a state of ``result``."""
    known = (*result.outputs, *result.state_names)
    if names is None:
        return list(default)
    if isinstance(names, str):
        names = [names]
    names = list(names)
    for n in names:
        if n not in known:
            raise UnknownOutputError(
                f"{n!r} is neither an output nor a state of this result (outputs: "
                f"{', '.join(result.outputs)}; states: {', '.join(result.state_names)})"
            )
    return names


def _getstate(self) -> dict:
    """Pickle state of a frozen result: read-only mappings as dicts (a ``MappingProxyType``
    cannot be pickled; process pools and Dask pickle results)."""
    return {k: dict(v) if isinstance(v, MappingProxyType) else v for k, v in vars(self).items()}


def _setstate(self, state: dict) -> None:
    for k, v in state.items():
        object.__setattr__(self, k, v)
    self.__post_init__()


def _floats(m: Mapping) -> dict:
    return {k: (None if v is None or not np.isfinite(v) else float(v)) for k, v in m.items()}


@dataclass(frozen=True, eq=False)
class PeriodicResult(Result):
    """One steady state under harmonic forcing (:func:`ridelab.periodic_response`).

    Attributes
    ----------
    model_name : str
    speed : float
        Vehicle speed, m/s.
    frequency_hz : float
        Forcing frequency f, Hz.
    excitation : str
        The forcing, described.
    state_names, state_units : tuple of str
        Name and SI unit of each state.
    outputs : tuple of str
        Output names (deviations from static equilibrium except absolute contact forces);
        indexing ``outputs`` by a name returns its recorded history.
    units : mapping of str to str
        Unit of every output and state.
    poincare : ndarray, shape (record_periods, n_x)
        Stroboscopic (Poincaré) section: the state at ``t = kT`` of every recorded period.
    regime : str
        ``"period-k"``, ``"quasi-periodic"`` or ``"chaotic"``
        (:mod:`ridelab.nonlinear.classify`).
    period : int
        k of a period-k orbit, 0 otherwise.
    lle : float
        Largest Lyapunov exponent, 1/s (NaN when not computed).
    lle_ci : (float, float)
        Its 95 % confidence interval, 1/s.
    growth : ndarray, shape (record_periods,)
        Log growth of the tangent vector over each recorded period, -.
    harmonic_frequencies_hz : ndarray, shape (n_h + 1,)
        ``i·f/k`` (``i·f`` for non-periodic motion), Hz.
    harmonics : mapping of str to ndarray, shape (n_h + 1,)
        Per output and state: index 0 the mean, index i the amplitude at
        ``harmonic_frequencies_hz[i]`` (unit of the quantity); NaN beyond the sampling.
    harmonic_phases : mapping of str to ndarray
        Phase of each harmonic in ``y ≈ A0 + Σ A_i cos(2π f_i (t − t0) + φ_i)``, ``t0`` the
        start of the window, rad.
    equivalent_rms : mapping of str to float
        Seed 002 eq. (10), ``sqrt(Σ_i A_i²)`` over every line (= √2·std over whole orbits).
    mean, min, max : mapping of str to float
        Statistics over the record.
    final_state : mapping of str to float
        The last state (an ``initial_state`` for a continuation run).
    t : ndarray, shape (n_t,)
        Recorded times, s.
    states : ndarray, shape (n_t, n_x)
        Recorded states.
    output_values : ndarray, shape (n_out, n_t)
        Recorded outputs.
    section_spread : ndarray, shape (max_period,)
        Relative section spread ``D_k``, -.
    line_fraction : float
        Power fraction of the largest spectral lines, -.
    notes : tuple of str
        What the classification found uncertain.
    options : mapping
        The integration and classification settings.
    """

    model_name: str
    speed: float
    frequency_hz: float
    excitation: str
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    poincare: np.ndarray
    regime: str
    period: int
    lle: float
    lle_ci: tuple[float, float]
    growth: np.ndarray
    harmonic_frequencies_hz: np.ndarray
    harmonics: Mapping[str, np.ndarray]
    harmonic_phases: Mapping[str, np.ndarray]
    equivalent_rms: Mapping[str, float]
    mean: Mapping[str, float]
    min: Mapping[str, float]
    max: Mapping[str, float]
    final_state: Mapping[str, float]
    t: np.ndarray
    states: np.ndarray
    output_values: np.ndarray
    section_spread: np.ndarray
    line_fraction: float
    notes: tuple[str, ...] = ()
    options: Mapping[str, float] = field(default_factory=dict)
    analysis: ClassVar[str] = "periodic_response"

    __getstate__ = _getstate
    __setstate__ = _setstate

    def __post_init__(self) -> None:
        for name in ("poincare", "growth", "harmonic_frequencies_hz", "t", "states",
                     "output_values", "section_spread"):  # fmt: skip
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "outputs", OutputNames(tuple(self.outputs), self))
        object.__setattr__(self, "lle_ci", (float(self.lle_ci[0]), float(self.lle_ci[1])))
        for name in ("harmonics", "harmonic_phases"):
            object.__setattr__(self, name, frozen_map(dict(getattr(self, name))))
        for name in ("units", "equivalent_rms", "mean", "min", "max", "final_state", "options"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))
        object.__setattr__(self, "notes", tuple(self.notes))

    @property
    def period_s(self) -> float:
        """Forcing period T, s."""
        return 1.0 / self.frequency_hz

    @property
    def quantities(self) -> tuple[str, ...]:
        """Every name the statistics are keyed by: the outputs, then the states."""
        return (*self.outputs, *self.state_names)

    def __getitem__(self, name: str) -> np.ndarray:
        """Recorded history of an output or a state."""
        if name in self.state_names:
            return self.states[:, self.state_names.index(name)]
        try:
            return self.output_values[tuple.index(self.outputs, name)]
        except ValueError:
            _check_quantities(self, [name], default=())
            raise  # pragma: no cover - _check_quantities raised

    def state(self, name: str) -> np.ndarray:
        """Recorded history of one state."""
        _check_quantities(self, [name], default=())
        return self[name]

    def section(self, name: str) -> np.ndarray:
        """Poincaré points of one state, shape (record_periods,)."""
        if name not in self.state_names:
            raise UnknownOutputError(
                f"state {name!r} not in this result (states: {', '.join(self.state_names)})"
            )
        return self.poincare[:, self.state_names.index(name)]

    def spectrum(self, name: str, *, window: str = "rect"):
        """One-sided amplitude spectrum of an output's or a state's record.

        Parameters
        ----------
        name : str
            Output or state name.
        window : {"rect", "hann"}
            ``"rect"`` (exact amplitudes of lines at multiples of ``f/record_periods``) or
            ``"hann"`` (amplitude-corrected, less leakage for incommensurate lines).

        Returns
        -------
        f : ndarray
            Frequencies, Hz.
        amplitude : ndarray
            Amplitude of each line, unit of the quantity (the mean removed).
        """
        if window not in ("rect", "hann"):
            raise ParameterError(f"window = {window!r}: must be 'rect' or 'hann'")
        y = np.asarray(self[name], float)
        y = y - y.mean()
        n = y.size
        w = np.ones(n) if window == "rect" else np.hanning(n)
        c = np.fft.rfft(y * w) / w.sum()
        amp = 2.0 * np.abs(c)
        amp[0] /= 2.0
        dt = float(self.t[1] - self.t[0]) if self.t.size > 1 else 1.0
        return np.fft.rfftfreq(n, dt), amp

    def to_xarray(self):
        """The recorded histories over ``t`` (s), the section over (``record``, ``state``),
        the harmonics over ``harmonic``; the scalars in the attributes."""
        import xarray as xr

        data: dict[str, tuple[Any, ...]]
        data = {o: ("t", self.output_values[i], {"units": self.units.get(o, "")})
                for i, o in enumerate(self.outputs)}  # fmt: skip
        per_state = {"units": "per state (coordinate state_unit)"}
        data["states"] = (("t", "state"), self.states, per_state)
        data["poincare"] = (("record", "state"), self.poincare, per_state)
        data["lyapunov_growth"] = ("record", self.growth if self.growth.size else
                                   np.full(self.poincare.shape[0], np.nan), {"units": "-"})
        for q in self.quantities:
            data[f"harmonics.{q}"] = ("harmonic", self.harmonics[q], {"units": self.units[q]})
        return xr.Dataset(
            data,
            coords={
                "t": ("t", self.t, {"units": "s"}),
                "state": list(self.state_names),
                "state_unit": ("state", list(self.state_units)),
                "record": np.arange(self.poincare.shape[0]),
                "harmonic": ("harmonic", self.harmonic_frequencies_hz, {"units": "Hz"}),
            },
            attrs={"model": self.model_name, "frequency_hz": self.frequency_hz,
                   "excitation": self.excitation, "regime": self.regime,
                   "period": self.period, "lle_1_s": self.lle, "lle_lo_1_s": self.lle_ci[0],
                   "lle_hi_1_s": self.lle_ci[1], "speed_m_s": self.speed},  # fmt: skip
        )

    def to_dataframe(self):
        """The recorded histories, one row per sample: ``t [s]``, every output and every state
        (``"name [unit]"``); the section and the harmonics are in :meth:`to_xarray`."""
        import pandas as pd

        cols = {"t [s]": self.t}
        for i, o in enumerate(self.outputs):
            cols[f"{o} [{self.units.get(o, '')}]"] = self.output_values[i]
        for i, (n, u) in enumerate(zip(self.state_names, self.state_units, strict=True)):
            cols[f"{n} [{u}]"] = self.states[:, i]
        return pd.DataFrame(cols)

    def summary(self) -> dict:
        """Regime, period, LLE with its interval, and the statistics of every output and
        state."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "method": "rk4-stroboscopic",
            "frequency_hz": self.frequency_hz,
            "excitation": self.excitation,
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "regime": self.regime,
            "period": self.period,
            "lle_1_s": None if not np.isfinite(self.lle) else self.lle,
            "lle_ci_1_s": [None if not np.isfinite(v) else v for v in self.lle_ci],
            "line_fraction": self.line_fraction,
            "notes": list(self.notes),
            "equivalent_rms": _floats(self.equivalent_rms),
            "mean": _floats(self.mean),
            "min": _floats(self.min),
            "max": _floats(self.max),
            "final_state": dict(self.final_state),
            "options": dict(self.options),
        }

    def plot(self, outputs=None, ax=None):
        """Phase portrait with the Poincaré section and the amplitude spectrum of each named
        state or output (default the first DOF); returns the Figure.

        Parameters
        ----------
        outputs : sequence of str, optional
            States (``"body.z"``; portrait against its rate) or outputs (portrait against the
            next one named) to draw; default the first DOF.
        ax : sequence of Axes, optional
            Two axes per quantity (portrait, spectrum).
        """
        from ridelab.plot.periodic import plot_periodic

        names = _check_quantities(self, outputs, default=self.state_names[:1])
        return plot_periodic(self, names, ax=ax)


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

    __getstate__ = _getstate
    __setstate__ = _setstate

    def __post_init__(self) -> None:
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
        ``final_state``, ``restarted`` and per quantity ``equivalent_rms.<q>``, ``mean.<q>``,
        ``min.<q>``, ``max.<q>``, ``harmonics.<q>``; NaN only where a value diverged."""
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
        """Regime counts, jumps, hysteresis intervals and failures per branch."""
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
            }
        return out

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


@dataclass(frozen=True, eq=False)
class RegimeMapResult(Result):
    """The regime over a 2-D grid of two parameters (:func:`ridelab.nonlinear.regime_map`):
    rows are sweeps along ``x`` (the state carried along each row) at fixed ``y``.

    Attributes
    ----------
    x_parameter, y_parameter : str
    x_unit, y_unit : str
    x, y : ndarray
        Values of each parameter.
    directions : tuple of str
        The directions each row was swept in.
    regime_code : ndarray of int, shape (n_dir, n_y, n_x)
        ``k`` for period-k, −1 quasi-periodic, −2 chaotic, −3 diverged
        (:func:`regime_code`).
    lle : ndarray, shape (n_dir, n_y, n_x)
        1/s.
    equivalent_rms, mean : mapping of str to ndarray, shape (n_dir, n_y, n_x)
    outputs, state_names : tuple of str
    units : mapping of str to str
    model_name : str
    excitation : str
    """

    x_parameter: str
    y_parameter: str
    x_unit: str
    y_unit: str
    x: np.ndarray
    y: np.ndarray
    directions: tuple[str, ...]
    regime_code: np.ndarray
    lle: np.ndarray
    equivalent_rms: Mapping[str, np.ndarray]
    mean: Mapping[str, np.ndarray]
    outputs: tuple[str, ...]
    state_names: tuple[str, ...]
    units: Mapping[str, str]
    model_name: str
    excitation: str
    analysis: ClassVar[str] = "regime_map"

    __getstate__ = _getstate
    __setstate__ = _setstate

    def __post_init__(self) -> None:
        for name in ("x", "y", "lle"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "regime_code", frozen_array(self.regime_code, np.int64))
        for name in ("equivalent_rms", "mean"):
            object.__setattr__(self, name, frozen_map(dict(getattr(self, name))))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))
        for name in ("directions", "outputs", "state_names"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    def regime(self, direction: str | None = None) -> np.ndarray:
        """Regime names, shape (n_y, n_x), of one direction (default the first)."""
        d = self.directions.index(direction) if direction is not None else 0
        return np.vectorize(regime_name, otypes=[object])(self.regime_code[d])

    def to_xarray(self):
        """``regime_code``, ``lle`` and ``equivalent_rms.<q>``, ``mean.<q>`` over
        (``direction``, ``y``, ``x``)."""
        import xarray as xr

        dims = ("direction", "y", "x")
        data = {"regime_code": (dims, self.regime_code,
                                {"meaning": "k: period-k, -1 quasi-periodic, -2 chaotic, "
                                            "-3 diverged"}),
                "lle": (dims, self.lle, {"units": "1/s"})}  # fmt: skip
        for q, v in self.equivalent_rms.items():
            data[f"equivalent_rms.{q}"] = (dims, v, {"units": self.units.get(q, "")})
            data[f"mean.{q}"] = (dims, self.mean[q], {"units": self.units.get(q, "")})
        return xr.Dataset(
            data,
            coords={"direction": list(self.directions),
                    "x": ("x", self.x, {"units": self.x_unit, "parameter": self.x_parameter}),
                    "y": ("y", self.y, {"units": self.y_unit, "parameter": self.y_parameter})},
            attrs={"model": self.model_name, "excitation": self.excitation,
                   "x_parameter": self.x_parameter, "y_parameter": self.y_parameter},
        )  # fmt: skip

    def summary(self) -> dict:
        """Counts of each regime per direction and where the directions disagree."""
        out: dict[str, Any]
        out = {"analysis": self.analysis, "model": self.model_name,
               "x_parameter": self.x_parameter, "y_parameter": self.y_parameter,
               "x_range": [float(self.x[0]), float(self.x[-1]), int(self.x.size)],
               "y_range": [float(self.y[0]), float(self.y[-1]), int(self.y.size)],
               "excitation": self.excitation, "outputs": list(self.outputs),
               "units": dict(self.units)}  # fmt: skip
        for d, name in enumerate(self.directions):
            codes, counts = np.unique(self.regime_code[d], return_counts=True)
            out[name] = {regime_name(c): int(n) for c, n in zip(codes, counts, strict=True)}
        if len(self.directions) == 2:
            out["cells_where_directions_disagree"] = int(
                np.count_nonzero(self.regime_code[0] != self.regime_code[1])
            )
        return out

    def plot(self, outputs=None, ax=None):
        """The regime of each cell (colours per regime; one panel per direction), or the
        equivalent RMS of a named quantity; returns the Figure."""
        from ridelab.plot.periodic import plot_regime_map

        names = _check_quantities(self, outputs, default=())
        for n in names:
            if n not in self.equivalent_rms:
                raise UnknownOutputError(
                    f"{n!r}: the map holds {', '.join(self.equivalent_rms)}"
                )
        return plot_regime_map(self, names[0] if names else None, ax=ax)


@dataclass(frozen=True)
class Attractor:
    """One attractor found by :func:`ridelab.basins`.

    Attributes
    ----------
    label : int
        Its label in :attr:`BasinsResult.labels`.
    regime : str
        ``"period-k"``, ``"quasi-periodic"`` or ``"chaotic"``.
    period : int
        k, or 0.
    points : ndarray, shape (n_points, n_x)
        Its section points (the k points of a period-k cycle, the cloud otherwise).
    lle : float
        Largest Lyapunov exponent of a representative trajectory, 1/s.
    fraction : float
        Fraction of the grid in its basin, -.
    """

    label: int
    regime: str
    period: int
    points: np.ndarray
    lle: float
    fraction: float

    def as_dict(self, state_names) -> dict:
        return {"label": self.label, "regime": self.regime, "period": self.period,
                "lle_1_s": None if not np.isfinite(self.lle) else float(self.lle),
                "fraction": self.fraction,
                "first_point": dict(zip(state_names, self.points[0].tolist(),
                                        strict=True))}  # fmt: skip


@dataclass(frozen=True, eq=False)
class BasinsResult(Result):
    """Basins of attraction over a 2-D grid of initial states (:func:`ridelab.basins`).

    Attributes
    ----------
    names : (str, str)
        The two states varied (the others at ``base_state``).
    grid : (ndarray, ndarray)
        Their values (state units).
    labels : ndarray of int, shape (n_0, n_1)
        Attractor reached from each grid point (index into :attr:`attractors`); −1 diverged.
    attractors : tuple of Attractor
    base_state : ndarray, shape (n_x,)
        The other states of every initial state.
    frequency_hz : float
        Forcing frequency, Hz.
    excitation : str
    state_names : tuple of str
    units : mapping of str to str
    model_name : str
    outputs : tuple of str
        Empty (a basin result has no outputs).
    """

    names: tuple[str, str]
    grid: tuple[np.ndarray, np.ndarray]
    labels: np.ndarray
    attractors: tuple[Attractor, ...]
    base_state: np.ndarray
    frequency_hz: float
    excitation: str
    state_names: tuple[str, ...]
    units: Mapping[str, str]
    model_name: str
    outputs: tuple[str, ...] = ()
    analysis: ClassVar[str] = "basins"

    __getstate__ = _getstate
    __setstate__ = _setstate

    def __post_init__(self) -> None:
        object.__setattr__(self, "grid", tuple(frozen_array(g) for g in self.grid))
        object.__setattr__(self, "labels", frozen_array(self.labels, np.int64))
        object.__setattr__(self, "base_state", frozen_array(self.base_state))
        object.__setattr__(self, "attractors", tuple(self.attractors))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    @property
    def diverged_fraction(self) -> float:
        """Fraction of the grid that diverged, -."""
        return float(np.mean(self.labels < 0))

    def to_xarray(self):
        """``labels`` over the two state axes; the attractors in the attributes."""
        import json

        import xarray as xr

        a, b = self.names
        return xr.Dataset(
            {"labels": ((a, b), self.labels,
                        {"units": "-", "meaning": "attractor index, -1 diverged"})},
            coords={a: (a, self.grid[0], {"units": self.units.get(a, "")}),
                    b: (b, self.grid[1], {"units": self.units.get(b, "")})},
            attrs={"model": self.model_name, "frequency_hz": self.frequency_hz,
                   "excitation": self.excitation,
                   "attractors": json.dumps([t.as_dict(self.state_names)
                                             for t in self.attractors])},
        )  # fmt: skip

    def summary(self) -> dict:
        """The attractors and the fraction of the grid in each basin."""
        return {"analysis": self.analysis, "model": self.model_name,
                "frequency_hz": self.frequency_hz, "excitation": self.excitation,
                "grid": {n: [float(g[0]), float(g[-1]), int(g.size)]
                         for n, g in zip(self.names, self.grid, strict=True)},
                "attractors": [t.as_dict(self.state_names) for t in self.attractors],
                "diverged_fraction": self.diverged_fraction, "outputs": [],
                "units": dict(self.units)}  # fmt: skip

    def plot(self, outputs=None, ax=None):
        """The basins (one colour per attractor, grey diverged) with the attractors' section
        points; returns the Figure (``outputs`` must be None)."""
        from ridelab.plot.periodic import plot_basins

        if outputs is not None:
            raise ParameterError("outputs: a basin plot has no outputs; leave it None")
        return plot_basins(self, ax=ax)
