"""Frozen, labelled results of time simulations and Monte Carlo ensembles."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import UnknownOutputError
from ridelab.results.base import Result, check_output_names, frozen_array, frozen_map

__all__ = ["SimulationResult", "MonteCarloResult", "OutputNames"]


class OutputNames(tuple):
    """The output names of a simulation (a tuple of str); indexing it by a name returns that
    output's history (``sim.outputs["body_acc_front"]`` is the same as
    ``sim["body_acc_front"]``)."""

    _result: Any  # the result it belongs to (indexed by output name)

    def __new__(cls, names, result):
        obj = super().__new__(cls, names)
        obj._result = result
        return obj

    def __getitem__(self, key):
        if isinstance(key, str):
            return self._result[key]
        return tuple.__getitem__(self, key)

    def items(self):
        """``(name, history)`` pairs."""
        return ((n, self._result[n]) for n in self)

    def values(self):
        """The histories, in output order."""
        return (self._result[n] for n in self)

    def keys(self):
        """The names (as a tuple)."""
        return tuple(self)

    def __reduce__(self):
        return (tuple, (tuple(self),))


@dataclass(frozen=True, eq=False)
class SimulationResult(Result):
    """Time histories of one simulation.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Time, s (0 … duration, every ``dt``).
    output_values : ndarray, shape (n_out, n_t)
        Output histories, one contiguous row per output (``result[name]``).
    outputs : tuple of str
        Output names; deviations from static equilibrium except absolute tyre contact
        forces. Indexing ``outputs`` by a name returns that history.
    states : ndarray, shape (n_t, n_x)
        The integrated state ``[q, q̇, z]``: DOFs from the zero-deflection reference (m, rad),
        their rates (m/s, rad/s) and element internal states.
    state_names, state_units : tuple of str
        Name and SI unit of each state column (``body.z``, ``body.z_dot`` …).
    road : ndarray, shape (n_t, n_road)
        Road elevation under each wheel, m.
    road_names : tuple of str
        Road-input names.
    forces : ndarray, shape (n_t, n_el)
        Element forces (absolute, tension positive), N.
    element_names : tuple of str
        Labels of :attr:`forces`.
    units : mapping of str to str
        SI unit of each output.
    static_loads : mapping of str to float
        Static contact force of each tyre, N.
    method : str
        Integrator used.
    stats : mapping
        Integrator statistics (steps, rejected steps, right-hand-side evaluations).
    model_name : str
    speed : float
        Vehicle speed, m/s.
    dt : float
        Output interval, s.
    output_elements, output_kinds : mapping of str to str
        Element behind each force output; kind of each output (``ridelab.model.OUTPUT_KINDS``).
    """

    t: np.ndarray
    output_values: np.ndarray
    outputs: tuple[str, ...]
    states: np.ndarray
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    road: np.ndarray
    road_names: tuple[str, ...]
    forces: np.ndarray
    element_names: tuple[str, ...]
    units: Mapping[str, str]
    static_loads: Mapping[str, float]
    method: str
    stats: Mapping[str, float] = field(default_factory=dict)
    model_name: str = ""
    speed: float = 0.0
    dt: float = 0.0
    output_elements: Mapping[str, str] = field(default_factory=dict)
    output_kinds: Mapping[str, str] = field(default_factory=dict)
    analysis: ClassVar[str] = "simulation"

    def __post_init__(self) -> None:
        for name in ("t", "output_values", "states", "road", "forces"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "outputs", OutputNames(tuple(self.outputs), self))
        for name in ("units", "static_loads", "stats", "output_elements", "output_kinds"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(self.outputs)

    @property
    def fs(self) -> float:
        """Sampling rate of the histories, Hz."""
        return 1.0 / self.dt

    def __getitem__(self, name: str) -> np.ndarray:
        """Time history of one output."""
        try:
            return self.output_values[tuple.index(self.outputs, name)]
        except ValueError:
            raise UnknownOutputError(
                f"output {name!r} not in this result (outputs: {', '.join(self.outputs)})"
            ) from None

    def state(self, name: str) -> np.ndarray:
        """History of one state by name (e.g. ``"body.z"``), in its unit."""
        if name not in self.state_names:
            raise UnknownOutputError(
                f"state {name!r} not in this result (states: {', '.join(self.state_names)})"
            )
        return self.states[:, self.state_names.index(name)]

    @property
    def final_state(self) -> dict[str, float]:
        """The last state by name (an ``initial_state`` for a continuation run)."""
        return dict(zip(self.state_names, self.states[-1].tolist(), strict=True))

    def to_xarray(self, *, states: bool = False):
        """Outputs (and optionally states and element forces) over ``t`` (s).

        Parameters
        ----------
        states : bool
            Also add every state (``state.<name>``) and element force (``force.<name>``, N).
        """
        import xarray as xr

        data = {
            n: ("t", self.output_values[i], {"units": self.units.get(n, "")})
            for i, n in enumerate(self.outputs)
        }
        if states:
            for i, (n, u) in enumerate(zip(self.state_names, self.state_units, strict=True)):
                data[f"state.{n}"] = ("t", self.states[:, i], {"units": u})
            for i, n in enumerate(self.element_names):
                data[f"force.{n}"] = ("t", self.forces[:, i], {"units": "N"})
        return xr.Dataset(
            data,
            coords={"t": ("t", self.t, {"units": "s"})},
            attrs={"model": self.model_name, "method": self.method, "speed_m_s": self.speed},
        )

    def to_dataframe(self, *, states: bool = False):
        """:meth:`to_xarray` as a DataFrame indexed by ``t [s]``, columns ``"name [unit]"``."""
        ds = self.to_xarray(states=states)
        df = ds.to_dataframe()
        df.columns = [f"{c} [{ds[c].attrs.get('units', '')}]" for c in df.columns]
        df.index.name = "t [s]"
        return df

    def metrics(self, *, discard: float = 0.0) -> dict:
        """Time-domain metrics of every output (:func:`ridelab.comfort.time_metrics`)."""
        from ridelab.comfort.simulation import time_metrics

        return time_metrics(self, discard=discard)

    def summary(self) -> dict:
        """Scalars: RMS, mean, std, min, max, peak to peak of every output (whole record)."""
        y = self.output_values
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "method": self.method,
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "duration_s": float(self.t[-1]),
            "dt_s": self.dt,
            "rms": dict(zip(self.outputs, np.sqrt(np.mean(y * y, axis=1)).tolist(), strict=True)),
            "mean": dict(zip(self.outputs, y.mean(axis=1).tolist(), strict=True)),
            "std": dict(zip(self.outputs, y.std(axis=1).tolist(), strict=True)),
            "min": dict(zip(self.outputs, y.min(axis=1).tolist(), strict=True)),
            "max": dict(zip(self.outputs, y.max(axis=1).tolist(), strict=True)),
            "peak_to_peak": dict(zip(self.outputs, np.ptp(y, axis=1).tolist(), strict=True)),
            "stats": {k: float(v) for k, v in self.stats.items()},
        }

    def plot(self, outputs=None, ax=None):
        """Time histories, one labelled panel per output; returns the Figure.

        Parameters
        ----------
        outputs : sequence of str, optional
            Outputs to draw (default all).
        ax : sequence of matplotlib Axes, optional
            One axes per output to draw into (default a new figure).
        """
        from ridelab.plot.timedomain import plot_histories

        return plot_histories(self, check_output_names(self, outputs), ax=ax)


@dataclass(frozen=True, eq=False)
class MonteCarloResult(Result):
    """Statistics of an ensemble of seeded road realizations.

    Attributes
    ----------
    n : int
        Realizations used (diverged ones excluded).
    outputs : tuple of str
        Output names.
    mean : mapping of str to float
        Ensemble mean of each output (over realizations and time), output unit.
    std : mapping of str to float
        Standard deviation about that mean, output unit (``rms² = mean² + std²``).
    rms : mapping of str to float
        Ensemble RMS ``sqrt(mean over realizations of the time mean square)``, output unit.
    rms_ci : mapping of str to (float, float)
        Confidence interval of the RMS at level :attr:`confidence`.
    rms_samples : mapping of str to ndarray, shape (n,)
        RMS of each realization.
    mean_samples : mapping of str to ndarray, shape (n,)
        Time mean of each realization (kept record), output unit.
    weighted_rms : mapping of str to float
        ISO 2631-1 Wk-weighted RMS of acceleration outputs (m/s², ensemble RMS).
    f : ndarray, shape (n_f,)
        Frequencies of the PSDs, Hz.
    psd : mapping of str to ndarray, shape (n_f,)
        Ensemble-mean one-sided Welch PSD of each output asked for (``psd_outputs``; all by
        default), unit²/Hz.
    psd_ci : mapping of str to ndarray, shape (n_f, 2)
        Lower and upper confidence bounds of the PSD, unit²/Hz.
    units : mapping of str to str
    confidence : float
        Confidence level, e.g. 0.99.
    discard : float
        Initial transient removed from every realization, s.
    duration, dt, speed : float
        s, s, m/s.
    seed : object
        The seed given.
    failed : int
        Realizations that diverged (excluded when ``raise_on_failure=False``).
    model_name : str
    band_hz : (float, float) or None
        The road's temporal band ``[n_min·v, n_max·v]``, Hz (the PSD figure's x range).
    """

    n: int
    outputs: tuple[str, ...]
    mean: Mapping[str, float]
    std: Mapping[str, float]
    rms: Mapping[str, float]
    rms_ci: Mapping[str, tuple[float, float]]
    rms_samples: Mapping[str, np.ndarray]
    weighted_rms: Mapping[str, float]
    f: np.ndarray
    psd: Mapping[str, np.ndarray]
    psd_ci: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    confidence: float
    discard: float
    duration: float
    dt: float
    speed: float
    seed: object = None
    failed: int = 0
    model_name: str = ""
    band_hz: tuple[float, float] | None = None
    mean_samples: Mapping[str, np.ndarray] = field(default_factory=dict)
    analysis: ClassVar[str] = "monte_carlo"

    def __post_init__(self) -> None:
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "f", frozen_array(self.f))
        for name in ("rms_samples", "mean_samples", "psd", "psd_ci"):
            object.__setattr__(self, name, frozen_map(getattr(self, name)))
        for name in ("mean", "std", "rms", "rms_ci", "weighted_rms", "units"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    @property
    def output_names(self) -> tuple[str, ...]:
        return self.outputs

    def to_xarray(self):
        """Ensemble PSDs over ``f`` (Hz) with their confidence bounds (``<name>.lo``,
        ``<name>.hi``); the scalar statistics are in the attributes and :meth:`summary`."""
        import xarray as xr

        data = {}
        for o in self.psd:
            u = f"({self.units.get(o, '')})^2/Hz"
            data[o] = ("f", self.psd[o], {"units": u, "long_name": f"PSD of {o}"})
            data[f"{o}.lo"] = ("f", self.psd_ci[o][:, 0], {"units": u})
            data[f"{o}.hi"] = ("f", self.psd_ci[o][:, 1], {"units": u})
        return xr.Dataset(
            data,
            coords={"f": ("f", self.f, {"units": "Hz"})},
            attrs={"model": self.model_name, "n": self.n, "confidence": self.confidence,
                   "speed_m_s": self.speed},  # fmt: skip
        )

    def statistics_dataframe(self):
        """One row per output: unit, mean, std, RMS with its confidence bounds and the
        Wk-weighted RMS (pandas)."""
        import pandas as pd

        rows = [
            {
                "output": k,
                "unit": self.units.get(k, ""),
                "mean": self.mean[k],
                "std": self.std[k],
                "rms": self.rms[k],
                "rms_lo": self.rms_ci[k][0],
                "rms_hi": self.rms_ci[k][1],
                "weighted_rms": self.weighted_rms.get(k, np.nan),
            }
            for k in self.outputs
        ]
        return pd.DataFrame(rows).set_index("output")

    def summary(self) -> dict:
        """JSON-friendly scalars."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "method": "rk4",
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "n": self.n,
            "failed": self.failed,
            "confidence": self.confidence,
            "discard_s": self.discard,
            "duration_s": self.duration,
            "dt_s": self.dt,
            "mean": {k: float(v) for k, v in self.mean.items()},
            "std": {k: float(v) for k, v in self.std.items()},
            "rms": {k: float(v) for k, v in self.rms.items()},
            "rms_ci": {k: [float(a), float(b)] for k, (a, b) in self.rms_ci.items()},
            "weighted_rms_m_s2": {k: float(v) for k, v in self.weighted_rms.items()},
        }

    def plot(self, outputs=None, ax=None):
        """Ensemble PSDs with confidence bands (log-log; default every output with a PSD);
        returns the Figure."""
        from ridelab.plot.psd import plot_ensemble_psd

        names = list(self.psd) if outputs is None else check_output_names(self, outputs)
        no_psd = [o for o in names if o not in self.psd]
        if no_psd or not names:
            raise UnknownOutputError(
                f"no ensemble PSD of {', '.join(no_psd) or 'any output'} in this result (PSDs: "
                f"{', '.join(self.psd) or 'none'}); run monte_carlo with psd_outputs naming it"
            )
        return plot_ensemble_psd(self, names, ax=ax)
