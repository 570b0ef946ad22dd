"""The result of :func:`ridelab.nonlinear.continue_bifurcation`: a :class:`BifurcationCurve`
(both parameters along the curve, the orbits, the codimension-2 :class:`SpecialPoint` s, where
and why it stopped) with its labelled forms and its plot."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ridelab.results.base import Result

__all__ = ["BifurcationCurve", "SpecialPoint"]


# --- the result ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class SpecialPoint:
    """A codimension-2 point on a bifurcation curve.

    Attributes
    ----------
    kind : str
        ``"cusp"`` (two folds meet: both parameters stationary along a fold curve),
        ``"extremum"`` (the second parameter alone stationary: an isola born, or a
        period-doubling or Neimark–Sacker curve turning back), or a point where a second
        Floquet multiplier becomes critical: ``"fold-neimark-sacker"`` (a multiplier +1 and
        a complex pair ``e^{±iθ}`` on the unit circle: a complex pair crossing on a fold
        curve, a real multiplier reaching +1 on a Neimark–Sacker curve), ``"fold-flip"``
        (+1 and −1), ``"flip-neimark-sacker"`` (−1 and a pair), ``"double-neimark-sacker"``
        (two pairs), ``"resonance-1:1"`` (a double +1: the Neimark–Sacker angle θ → 0, or a
        second +1 on a fold curve) and ``"resonance-1:2"`` (a double −1: θ → π).
    values : mapping of str to float
        Both parameters there, each in its unit.
    index : int
        The curve point after which it lies (between ``index`` and ``index + 1``).
    coefficients : ndarray, shape (2H+1, n_x)
        The orbit's state Fourier coefficients.
    state : ndarray, shape (n_x,)
        The orbit's state at t = 0.
    located_by : str
        ``"regula-falsi"`` (Illinois, along the chord between two curve points, on the
        tangent's second-parameter component for cusps and extrema, on the test function of
        the multipliers for the others).
    converged : bool
        Whether the location reached its tolerance.
    residual : float
        Relative residual of the extended system there, -.
    multipliers : ndarray of complex or None
        The Floquet multipliers of the orbit there (RK4 monodromy), -; None for cusps and
        extrema.
    """

    kind: str
    values: dict
    index: int
    coefficients: np.ndarray
    state: np.ndarray
    located_by: str
    converged: bool
    residual: float
    multipliers: np.ndarray | None = None

    def __iter__(self):
        return iter((self.kind, self.values))


@dataclass(frozen=True, eq=False)
class BifurcationCurve(Result):
    """A curve of bifurcations (folds, period doublings or Neimark–Sacker points) of periodic
    orbits in two parameters, ordered by the
    arclength of the continuation (:func:`continue_bifurcation`).

    Attributes
    ----------
    kind : str
        The bifurcation continued (``"fold"``, ``"period-doubling"`` or
        ``"neimark-sacker"``).
    parameters : tuple of str
        ``(first, second)``: the branch's parameter and the one the curve was continued in.
    parameter_units : mapping of str to str
        Unit of each.
    values : mapping of str to ndarray, shape (n_points,)
        Each parameter along the curve, in its unit.
    coefficients : ndarray, shape (n_points, 2H+1, n_x)
        The orbit's state Fourier coefficients at every point (``c₀, a₁, b₁, …``).
    x0 : ndarray, shape (n_points, n_x)
        The orbit's state at t = 0.
    state_names, state_units : tuple of str
    harmonics : int
        H.
    subharmonic : int
        Orbit period in forcing periods.
    residual : ndarray, shape (n_points,)
        Relative residual of the extended system at every point, -.
    iterations : ndarray of int
        Newton iterations per point.
    status : tuple of str
        ``"converged"`` or ``"not-converged"`` per point (only the last can be the latter).
    special_points : tuple of SpecialPoint
        Cusps (``kind`` ``"cusp"``), other extrema of the second parameter
        (``"extremum"``) and the codimension-2 points of the multipliers
        (``"fold-neimark-sacker"`` and the others of :class:`SpecialPoint`), with both
        parameter values, in the order of the curve.
    termination : str
        Why the continuation stopped: ``"reached stop"``, ``"left the range"``, ``"closed
        loop"``, ``"step size underflow"`` or ``"max points"``.
    message : str
        Where and why it stopped, in words.
    model_name : str
    speed : float
        Vehicle speed, m/s.
    stats : mapping
        Work counters (points, Newton steps, rejected steps, times in s).
    exponent_frequency_hz : ndarray or None
        Neimark–Sacker curves: the frequency ``κ/2π`` of the critical Floquet exponent
        ``iκ`` along the curve, Hz (the critical multipliers are ``exp(±iκT)``, T the orbit
        period; the torus's second frequency modulo the orbit frequency); None otherwise.
    multipliers : ndarray of complex, shape (n_points, n_x), or None
        The Floquet multipliers (RK4 monodromy from ``x0``) at every point, NaN where the
        integration failed; None when ``continue_bifurcation(..., codimension_two=False)``.
    outputs : tuple of str
        Empty (a curve has no outputs; the orbits are in ``coefficients``).
    units : mapping of str to str
        The unit of each parameter (as ``parameter_units``).
    """

    analysis = "bifurcation-curve"

    kind: str
    parameters: tuple[str, str]
    parameter_units: dict
    values: dict
    coefficients: np.ndarray
    x0: np.ndarray
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    harmonics: int
    subharmonic: int
    residual: np.ndarray
    iterations: np.ndarray
    status: tuple[str, ...]
    special_points: tuple
    termination: str
    message: str
    model_name: str
    speed: float
    stats: dict = field(default_factory=dict)
    exponent_frequency_hz: np.ndarray | None = None
    multipliers: np.ndarray | None = None
    outputs: tuple[str, ...] = ()
    units: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.residual.size)

    @property
    def amplitudes(self) -> dict:
        """Per state, the harmonic amplitudes along the curve (index 0 the mean, then
        ``sqrt(a_h² + b_h²)``), shape (n_points, H + 1), the state's unit."""
        C = np.asarray(self.coefficients)
        A = np.concatenate([C[:, :1], np.hypot(C[:, 1::2], C[:, 2::2])], axis=1)
        return {n: A[:, :, j] for j, n in enumerate(self.state_names)}

    def to_xarray(self):
        """The curve as an :class:`xarray.Dataset`: dimension ``point``; both parameters and
        the state coefficients, residual and status as variables, units in ``attrs``."""
        import xarray as xr

        p1, p2 = self.parameters
        C = np.asarray(self.coefficients)
        H = self.harmonics
        labels = ["c0"] + [f"{ab}{h}" for h in range(1, H + 1) for ab in ("a", "b")]
        ds = xr.Dataset(
            {
                p1: ("point", np.asarray(self.values[p1]), {"units": self.parameter_units[p1]}),
                p2: ("point", np.asarray(self.values[p2]), {"units": self.parameter_units[p2]}),
                "coefficients": (("point", "coefficient", "state"), C),
                "residual": ("point", np.asarray(self.residual), {"units": "-"}),
                **({} if self.exponent_frequency_hz is None else {
                    "exponent_frequency_hz": ("point", np.asarray(self.exponent_frequency_hz),
                                              {"units": "Hz"})}),  # fmt: skip
                "status": ("point", np.array(self.status, dtype=str), {"units": "-"}),
            },
            coords={"point": np.arange(len(self)), "coefficient": labels,
                    "state": list(self.state_names)},  # fmt: skip
            attrs={"analysis": self.analysis, "kind": self.kind, "model": self.model_name,
                   "termination": self.termination, "message": self.message,
                   "harmonics": H},  # fmt: skip
        )
        ds["coefficients"].attrs["units"] = ", ".join(
            f"{n}: {u}" for n, u in zip(self.state_names, self.state_units, strict=True))
        return ds

    def summary(self) -> dict[str, Any]:
        """The scalar results: parameters, end, cusps (each with both parameter values)."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": float(self.speed),
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "method": "harmonic-balance",
            "kind": self.kind,
            "parameters": list(self.parameters),
            "points": len(self),
            "termination": self.termination,
            "message": self.message,
            "special_points": [{"kind": s.kind, **{k: float(v) for k, v in s.values.items()}}
                               for s in self.special_points],  # fmt: skip
        }

    def plot(self, outputs=None, ax=None):
        """The curve in the plane of the two parameters (first on x, second on y, each
        labelled with its unit), cusps marked; returns the Figure. ``outputs`` is not used
        (the curve has none)."""
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots(figsize=(6.5, 4))
        else:
            fig = ax.figure
        p1, p2 = self.parameters
        ax.plot(self.values[p1], self.values[p2], "-", lw=1.5, label=f"{self.kind} curve")
        for s in self.special_points:
            ax.plot(s.values[p1], s.values[p2], "k^", ms=7, label=s.kind)
        ax.set_xlabel(f"{p1} [{self.parameter_units[p1]}]")
        ax.set_ylabel(f"{p2} [{self.parameter_units[p2]}]")
        ax.set_title(f"{self.model_name}: {self.kind} curve (H = {self.harmonics})",
                     fontsize=10)  # fmt: skip
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        return fig
