"""Frozen, labelled results of time simulations and Monte Carlo ensembles (DESIGN §5)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ridelab.errors import UnknownOutputError

__all__ = ["SimulationResult", "MonteCarloResult"]


def _frozen(a) -> np.ndarray:
    """Read-only float array: arrays that own their data are frozen in place (the analyses
    hand over fresh arrays), views and foreign data are copied first."""
    a = np.asarray(a, dtype=float)
    if a.base is not None or not a.flags.owndata:
        a = a.copy()
    a.flags.writeable = False
    return a


def _frozen_map(m: Mapping) -> Mapping:
    return MappingProxyType(
        {k: _frozen(v) if isinstance(v, np.ndarray) else v for k, v in m.items()}
    )


@dataclass(frozen=True)
class SimulationResult:
    """Time histories of one simulation.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Time, s (0 … duration, step dt).
    outputs : mapping of str to ndarray, shape (n_t,)
        Named outputs (DESIGN §5): deviations from static equilibrium, except absolute tyre
        contact forces; units in :attr:`units`.
    states : ndarray, shape (n_t, n_states)
        The integrated state ``[q, q̇, z]``: DOFs from the zero-deflection reference (m, rad),
        their rates (m/s, rad/s) and element internal states; labels in :attr:`state_names`.
    state_names : tuple of str
        Label and unit of each state column.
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
    output_elements : mapping of str to str
        Element behind each force output (element force, dynamic tyre load, contact force).
    output_kinds : mapping of str to str
        Kind of each output (``ridelab.model.OUTPUT_KINDS``).
    model_name : str
    speed : float
        Vehicle speed, m/s.
    dt : float
        Output (and RK4 step) interval, s.
    """

    t: np.ndarray
    outputs: Mapping[str, np.ndarray]
    states: np.ndarray
    state_names: tuple[str, ...]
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

    def __post_init__(self) -> None:
        object.__setattr__(self, "output_elements", MappingProxyType(dict(self.output_elements)))
        object.__setattr__(self, "output_kinds", MappingProxyType(dict(self.output_kinds)))
        for name in ("t", "states", "road", "forces"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "outputs", _frozen_map(self.outputs))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))
        object.__setattr__(self, "static_loads", MappingProxyType(dict(self.static_loads)))
        object.__setattr__(self, "stats", MappingProxyType(dict(self.stats)))

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(self.outputs)

    @property
    def fs(self) -> float:
        """Sampling rate of the histories, Hz."""
        return 1.0 / self.dt

    def __getitem__(self, name: str) -> np.ndarray:
        """Time history of one output (same as ``outputs[name]``)."""
        if name not in self.outputs:
            raise UnknownOutputError(
                f"output {name!r} not in this result (outputs: {', '.join(self.outputs)})"
            )
        return self.outputs[name]

    def to_dataframe(self, *, states: bool = False):
        """Outputs (and optionally states) as a pandas DataFrame indexed by ``t [s]``.

        Parameters
        ----------
        states : bool
            Also add the state columns (labels of :attr:`state_names`).

        Returns
        -------
        pandas.DataFrame
            One row per time; column names carry the units, e.g.
            ``"body_acc_front [m/s^2]"``.
        """
        import pandas as pd

        cols = {f"{k} [{self.units.get(k, '')}]": v for k, v in self.outputs.items()}
        if states:
            cols.update({n: self.states[:, i] for i, n in enumerate(self.state_names)})
        df = pd.DataFrame(cols, index=pd.Index(self.t, name="t [s]"))
        return df

    def to_xarray(self):
        """Outputs as an ``xarray.Dataset`` over ``t`` (s), units in the attributes."""
        import xarray as xr

        return xr.Dataset(
            {k: ("t", v, {"units": self.units.get(k, "")}) for k, v in self.outputs.items()},
            coords={"t": ("t", self.t, {"units": "s"})},
            attrs={"model": self.model_name, "method": self.method, "speed_m_s": self.speed},
        )

    def metrics(self, *, discard: float = 0.0) -> dict:
        """Time-domain metrics of every output (:func:`ridelab.simulate.time_metrics`)."""
        from ridelab.simulate.metrics import time_metrics

        return time_metrics(self, discard=discard)

    def plot(self, outputs=None, *, fig=None):
        """Time histories, one labelled panel per output (matplotlib).

        Parameters
        ----------
        outputs : sequence of str, optional
            Outputs to draw (default all).
        fig : matplotlib.figure.Figure, optional
            Figure to draw into (default a new one).

        Returns
        -------
        matplotlib.figure.Figure
            Axes labelled with name and unit; time in s on the x axis.
        """
        import matplotlib.pyplot as plt

        names = list(self.outputs) if outputs is None else list(outputs)
        for n in names:
            self[n]
        if fig is None:
            fig = plt.figure(figsize=(8.0, max(2.0, 1.6 * len(names))))
        axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
        for ax, n in zip(axes, names, strict=True):
            ax.plot(self.t, self.outputs[n], lw=0.8)
            ax.set_ylabel(f"{n}\n[{self.units.get(n, '')}]", fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("time t [s]")
        fig.suptitle(f"{self.model_name}: {self.method}, v = {self.speed:g} m/s", fontsize=9)
        return fig


@dataclass(frozen=True)
class MonteCarloResult:
    """Statistics of an ensemble of seeded road realizations.

    Attributes
    ----------
    n : int
        Realizations.
    rms : mapping of str to float
        Ensemble RMS ``sqrt(mean over realizations of the time mean square)`` of each output,
        in its unit.
    rms_ci : mapping of str to (float, float)
        Confidence interval of the RMS at level :attr:`confidence` (see Notes of
        :func:`ridelab.monte_carlo`).
    rms_samples : mapping of str to ndarray, shape (n,)
        RMS of each realization.
    weighted_rms : mapping of str to float
        ISO 2631-1 Wk-weighted RMS of acceleration outputs (m/s², ensemble RMS).
    f : ndarray, shape (n_f,)
        Frequencies of the PSDs, Hz.
    psd : mapping of str to ndarray, shape (n_f,)
        Ensemble-mean one-sided Welch PSD of each output, unit²/Hz.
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
    """

    n: int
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

    def __post_init__(self) -> None:
        object.__setattr__(self, "f", _frozen(self.f))
        for name in ("rms_samples", "psd", "psd_ci"):
            object.__setattr__(self, name, _frozen_map(getattr(self, name)))
        for name in ("rms", "rms_ci", "weighted_rms", "units"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(self.rms)

    def to_dataframe(self):
        """One row per output: RMS, its confidence bounds and unit (pandas)."""
        import pandas as pd

        rows = [
            {
                "output": k,
                "unit": self.units.get(k, ""),
                "rms": self.rms[k],
                "rms_lo": self.rms_ci[k][0],
                "rms_hi": self.rms_ci[k][1],
                "weighted_rms": self.weighted_rms.get(k, np.nan),
            }
            for k in self.rms
        ]
        return pd.DataFrame(rows).set_index("output")

    def summary(self) -> dict:
        """JSON-friendly scalars."""
        return {
            "model": self.model_name,
            "n": self.n,
            "failed": self.failed,
            "confidence": self.confidence,
            "discard_s": self.discard,
            "duration_s": self.duration,
            "dt_s": self.dt,
            "speed_m_s": self.speed,
            "rms": {k: float(v) for k, v in self.rms.items()},
            "rms_ci": {k: [float(a), float(b)] for k, (a, b) in self.rms_ci.items()},
            "weighted_rms": {k: float(v) for k, v in self.weighted_rms.items()},
            "units": dict(self.units),
        }

    def plot(self, outputs=None, *, fig=None):
        """Ensemble PSDs with confidence bands (log-log, matplotlib).

        Parameters
        ----------
        outputs : sequence of str, optional
            Outputs to draw (default all).
        fig : matplotlib.figure.Figure, optional
            Figure to draw into.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        names = list(self.psd) if outputs is None else list(outputs)
        if fig is None:
            fig = plt.figure(figsize=(8.0, max(2.0, 1.8 * len(names))))
        axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
        sel = self.f > 0
        for ax, n in zip(axes, names, strict=True):
            ax.loglog(self.f[sel], self.psd[n][sel], lw=0.8)
            ax.fill_between(self.f[sel], self.psd_ci[n][sel, 0], self.psd_ci[n][sel, 1], alpha=0.3)
            ax.set_ylabel(f"{n}\n[({self.units.get(n, '')})²/Hz]", fontsize=8)
            ax.grid(True, which="both", alpha=0.3)
        axes[-1].set_xlabel("frequency f [Hz]")
        return fig
