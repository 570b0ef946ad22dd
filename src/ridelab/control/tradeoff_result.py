"""The result of :func:`ridelab.control.tradeoff`: criteria per design point, Pareto flags,
tables and the trade-off figure."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ridelab.control.designs import DESIGN_KINDS
from ridelab.errors import ParameterError
from ridelab.results.base import Result, frozen_array

__all__ = ["Tradeoff", "pareto_mask", "CRITERIA"]

#: the three criteria: (name, meaning, unit)
CRITERIA = (
    ("comfort", "ISO 2631-1 Wk-weighted RMS body acceleration a_w", "m/s^2"),
    ("working_space", "RMS suspension working space", "m"),
    ("dtl", "RMS dynamic tyre load", "N"),
)
_NAMES = tuple(c[0] for c in CRITERIA)


def pareto_mask(objectives) -> np.ndarray:
    """Non-dominated rows of ``objectives`` (shape (n_points, n_objectives), all minimized).

    Row ``i`` is dominated when another row is <= in every objective and < in one.

    Parameters
    ----------
    objectives : array_like, shape (n, k)
        Objective values (any units; NaN rows count as dominated and dominate nothing).

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    J = np.asarray(objectives, float)
    if J.ndim != 2:
        raise ParameterError(f"objectives of shape {J.shape}: expected (n_points, n_objectives)")
    ok = np.all(np.isfinite(J), axis=1)
    dominated = np.zeros(J.shape[0], dtype=bool)
    for s in range(0, J.shape[0], 512):  # blocks of rows: memory O(512 n k)
        Ji = J[s : s + 512, None, :]
        le = np.all(J[None, :, :] <= Ji, axis=2)  # le[i, j]: j <= i everywhere
        lt = np.any(J[None, :, :] < Ji, axis=2)
        dominated[s : s + 512] = np.any(le & lt & ok[None, :], axis=1)
    return ok & ~dominated


@dataclass(frozen=True, eq=False)
class Tradeoff(Result):
    """Comfort, working space and tyre load of a set of suspension designs on one road.

    Attributes
    ----------
    labels, kinds, methods : tuple of str
        Each point's name, kind (``"passive"``, ``"active"``, ``"semi-active"``) and how it
        was evaluated (``"pem"``: exact on the grid; ``"monte-carlo n=… seed=…"``).
    parameters : tuple of dict
        Each point's swept parameters (passive, SI units) or LQR output weights (1/unit²).
    comfort : ndarray, shape (n_points,)
        ISO 2631-1 Wk-weighted RMS body acceleration a_w (0.5–80 Hz), m/s² (the largest over
        the comfort outputs).
    working_space : ndarray, shape (n_points,)
        RMS suspension working space, m (the largest over the stroke outputs).
    dtl : ndarray, shape (n_points,)
        RMS dynamic tyre load, N (the largest over the tyre-load outputs).
    interval : ndarray, shape (n_points, 3, 2)
        Confidence interval of each criterion (Monte Carlo points; NaN for exact points and
        for the Monte Carlo a_w, whose interval :func:`ridelab.monte_carlo` does not give).
    output_rms : ndarray, shape (n_points, n_outputs)
        RMS of every output in :attr:`outputs`, output unit (the comfort outputs' a_w, m/s²).
    criteria_outputs : dict of str to tuple of str
        The outputs behind each criterion (:data:`CRITERIA`).
    outputs : tuple of str
        The outputs evaluated; ``units`` their units (and the criteria's).
    speed : float
        m/s.
    confidence : float
        Level of the Monte Carlo intervals (NaN without Monte Carlo points).
    notes : tuple of str
        How each design family was evaluated.
    """

    labels: tuple[str, ...]
    kinds: tuple[str, ...]
    methods: tuple[str, ...]
    parameters: tuple[dict, ...]
    comfort: np.ndarray
    working_space: np.ndarray
    dtl: np.ndarray
    interval: np.ndarray
    output_rms: np.ndarray
    criteria_outputs: dict[str, tuple[str, ...]]
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    speed: float
    model_name: str = ""
    road: str = ""
    confidence: float = math.nan
    notes: tuple[str, ...] = ()
    analysis: ClassVar[str] = "tradeoff"

    def __post_init__(self) -> None:
        for name in ("comfort", "working_space", "dtl", "interval", "output_rms"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))

    def __len__(self) -> int:
        return len(self.labels)

    def criterion(self, name: str) -> np.ndarray:
        """The values of one criterion (``"comfort"``, ``"working_space"`` or ``"dtl"``)."""
        if name not in _NAMES:
            raise ParameterError(f"criterion {name!r}: expected one of {_NAMES}")
        return np.asarray(getattr(self, name))

    def objectives(self, criteria: Sequence[str] = _NAMES) -> np.ndarray:
        """The chosen criteria as columns, shape (n_points, len(criteria))."""
        return np.column_stack([self.criterion(c) for c in criteria])

    def pareto(self, criteria: Sequence[str] = _NAMES) -> np.ndarray:
        """Boolean mask of the non-dominated points in ``criteria`` (default all three;
        e.g. ``("comfort", "working_space")``), all minimized (:func:`pareto_mask`)."""
        if isinstance(criteria, str) or len(criteria) < 1:
            raise ParameterError(f"criteria = {criteria!r}: expected a sequence of criterion "
                                 f"names from {_NAMES}")  # fmt: skip
        return pareto_mask(self.objectives(criteria))

    @property
    def pareto_optimal(self) -> np.ndarray:
        """Non-dominated points in all three criteria (bool mask)."""
        return self.pareto()

    def front(self, criteria: Sequence[str] = ("comfort", "working_space")) -> np.ndarray:
        """Indices of the Pareto points in ``criteria``, sorted by the second criterion."""
        idx = np.flatnonzero(self.pareto(criteria))
        key = self.criterion(criteria[-1])[idx]
        return idx[np.argsort(key, kind="stable")]

    def to_xarray(self):
        """A Dataset over the dimension ``design`` (coordinates label, kind, method)."""
        import xarray as xr

        units = dict(self.units)
        data = {c: ("design", getattr(self, c), {"units": u, "long_name": m})
                for c, m, u in CRITERIA}  # fmt: skip
        for k, (c, _, u) in enumerate(CRITERIA):
            data[f"{c}_lo"] = ("design", self.interval[:, k, 0], {"units": u})
            data[f"{c}_hi"] = ("design", self.interval[:, k, 1], {"units": u})
        data["pareto"] = ("design", self.pareto_optimal, {})
        data["pareto_comfort_working_space"] = ("design", self.pareto(_NAMES[:2]), {})
        for j, o in enumerate(self.outputs):
            data[f"rms_{o}"] = ("design", self.output_rms[:, j], {"units": units.get(o, "")})
        coords = {"design": np.arange(len(self)), "label": ("design", list(self.labels)),
                  "kind": ("design", list(self.kinds)),
                  "method": ("design", list(self.methods))}  # fmt: skip
        return xr.Dataset(data, coords=coords, attrs={
            "analysis": self.analysis, "model": self.model_name, "speed_m_s": self.speed,
            "road": self.road, "notes": "; ".join(self.notes)})  # fmt: skip

    def summary(self) -> dict[str, Any]:
        """Every point's criteria and Pareto flags, JSON-friendly."""
        pareto, pair = self.pareto_optimal, self.pareto(_NAMES[:2])
        points = []
        for i, label in enumerate(self.labels):
            row = {
                "label": label,
                "kind": self.kinds[i],
                "method": self.methods[i],
                "parameters": dict(self.parameters[i]),
                "comfort_m_s2": float(self.comfort[i]),
                "working_space_m": float(self.working_space[i]),
                "dtl_N": float(self.dtl[i]),
                "pareto": bool(pareto[i]),
                "pareto_comfort_working_space": bool(pair[i]),
            }
            if np.isfinite(self.interval[i]).any():
                row["interval"] = {c: [float(v) for v in self.interval[i, k]]
                                   for k, (c, _, _) in enumerate(CRITERIA)}  # fmt: skip
            points.append(row)  # fmt: skip
        return {"analysis": self.analysis, "model": self.model_name, "speed_m_s": self.speed,
                "outputs": list(self.outputs), "units": dict(self.units),
                "method": sorted(set(self.methods)),
                "criteria": {c: list(self.criteria_outputs[c]) for c in _NAMES},
                "n_designs": len(self), "n_pareto": int(pareto.sum()), "designs": points,
                "notes": list(self.notes)}  # fmt: skip

    def plot(self, outputs=None, ax=None, *, criteria: Sequence[str] = ("working_space",
                                                                          "comfort")):  # fmt: skip
        """Comfort against working space, coloured by the dynamic tyre load, one marker per
        design kind, the Pareto front of the plotted pair as a line.

        Parameters
        ----------
        outputs : None
            Unused (the result protocol's signature).
        ax : matplotlib Axes, optional
            Draw into it (default a new Figure; the backend is never switched).
        criteria : (str, str)
            The x and y criteria (default working space, comfort).

        Returns
        -------
        matplotlib.figure.Figure
        """
        if ax is None:
            from matplotlib.figure import Figure

            fig = Figure(figsize=(7.0, 5.0))
            ax = fig.add_subplot()
        else:
            fig = ax.figure
        x, y = self.criterion(criteria[0]), self.criterion(criteria[1])
        meaning = {c: (m, u) for c, m, u in CRITERIA}
        markers = dict(zip(DESIGN_KINDS, ("o", "s", "^"), strict=True))
        lo, hi = float(np.nanmin(self.dtl)), float(np.nanmax(self.dtl))
        sc = None
        kinds = np.array(self.kinds)
        for kind in DESIGN_KINDS:
            sel = kinds == kind
            if sel.any():
                sc = ax.scatter(x[sel], y[sel], c=self.dtl[sel], vmin=lo, vmax=hi,
                                marker=markers[kind], cmap="viridis", edgecolors="k",
                                linewidths=0.5, label=kind, zorder=3)  # fmt: skip
        front = self.front(tuple(reversed(criteria)))
        ax.plot(x[front], y[front], "-", color="0.3", lw=1.2, label="Pareto front", zorder=2)
        if sc is not None:
            cb = fig.colorbar(sc, ax=ax)
            cb.set_label(f"{meaning['dtl'][0]} [{meaning['dtl'][1]}]")
        for axis, c in ((ax.set_xlabel, criteria[0]), (ax.set_ylabel, criteria[1])):
            axis(f"{meaning[c][0]} [{meaning[c][1]}]")
        ax.set_title(f"{self.model_name} at {self.speed:g} m/s")
        ax.legend(loc="best")
        ax.grid(True, alpha=0.3)
        return fig
