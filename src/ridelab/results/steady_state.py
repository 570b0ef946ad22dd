"""The frozen, labelled result of one steady state under harmonic forcing
(:func:`ridelab.periodic_response`).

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
from ridelab.results._shared import _check_quantities, _floats, _getstate, _setstate
from ridelab.results.base import Result, frozen_array, frozen_map
from ridelab.results.timedomain import OutputNames

__all__ = ["PeriodicResult"]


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
    poincare : ndarray, shape (n_rec, n_x)
        Stroboscopic (Poincaré) section: the state at ``t = kT`` of every recorded period
        (``n_rec`` is ``record_periods``, or more where the record was lengthened for the
        Lyapunov exponent: ``options["record_periods_used"]``).
    regime : str
        ``"period-k"``, ``"quasi-periodic"``, ``"chaotic"`` or ``"undecided"`` (the LLE
        interval straddles an edge of the zero band at the longest record allowed)
        (:mod:`ridelab.nonlinear.classify`).
    period : int
        k of a period-k orbit, 0 otherwise.
    lle : float
        Largest Lyapunov exponent, 1/s (NaN when not computed).
    lle_ci : (float, float)
        Its 95 % confidence interval, 1/s.
    growth : ndarray, shape (n_rec,) or fewer
        Log growth of the tangent vector over each recorded period, -, the segments of a
        lengthened record joined (each later one without its first tenth).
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

    @property
    def second_frequency_hz(self) -> float | None:
        """The self-excited (second) base frequency of a quasi-periodic response, Hz; None
        unless :attr:`regime` is ``"quasi-periodic"``.

        The largest Hann-windowed spectral peak of the recorded states away from the
        multiples of the forcing frequency (the state whose peak is the largest relative to
        its standard deviation; :func:`ridelab.results.quasi_periodic.second_frequency`),
        refined by a parabola through the log magnitudes: good to a fraction of the bin
        ``f/record_periods``. :func:`ridelab.nonlinear.quasi_periodic` solves it exactly.
        """
        if self.regime != "quasi-periodic" or self.t.size < 8:
            return None
        from ridelab.results.quasi_periodic import second_frequency

        f2 = second_frequency(self.t, self.states, self.frequency_hz)[0]
        return float(f2) if np.isfinite(f2) else None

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
