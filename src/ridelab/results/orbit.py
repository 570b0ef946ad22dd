"""Results of harmonic balance, shooting and continuation: a periodic orbit, a branch of
them, and the bifurcations found on a branch.

Fourier coefficients are stored per state and output in rows ``c₀, a₁, b₁, a₂, b₂, …`` of
``x(t) = c₀ + Σ_h a_h cos(hωt) + b_h sin(hωt)`` with ``ω = 2πf/k`` the orbit frequency
(``k`` the subharmonic order). ``harmonics[name]`` are the amplitudes: index 0 the mean
``c₀`` (signed), index h ``sqrt(a_h² + b_h²)``. ``equivalent_rms[name]`` is seed 002's eq. 10,
``sqrt(Σ_{h≥1} A_h²)`` (the mean excluded; √2 × the standard deviation). States are absolute
(gravity included, as :attr:`~ridelab.model.system.AssembledSystem.state_names`); outputs are
deviations from the static equilibrium except absolute contact forces.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import UnknownOutputError
from ridelab.results.base import Result, frozen_array

__all__ = ["PeriodicOrbit", "Branch", "Bifurcation", "BIFURCATION_KINDS", "Kink", "Handover"]

BIFURCATION_KINDS = ("fold", "period-doubling", "neimark-sacker", "branch-point")


def _amplitudes(C: np.ndarray) -> np.ndarray:
    """(..., m, k) coefficients -> (..., H+1, k) amplitudes (index 0 the mean)."""
    amp = np.sqrt(C[..., 1::2, :] ** 2 + C[..., 2::2, :] ** 2)
    return np.concatenate([C[..., :1, :], amp], axis=-2)


def _complex_split(name: str, mu: np.ndarray, dims) -> dict:
    return {
        f"{name}_real": (dims, np.real(mu), {"units": "-"}),
        f"{name}_imag": (dims, np.imag(mu), {"units": "-"}),
    }


class _Named:
    """Shared lookups of orbit-like results by state or output name."""

    def _summary_head(self) -> dict:
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "method": self.method,
            "outputs": list(self.outputs),
            "units": dict(self.units),
        }

    analysis: ClassVar[str]
    model_name: str
    speed: float
    method: str
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    outputs: tuple[str, ...]
    units: Mapping[str, str]

    def _column(self, name: str) -> tuple[str, int]:
        if name in self.state_names:
            return "state", self.state_names.index(name)
        if name in self.outputs:
            return "output", self.outputs.index(name)
        raise UnknownOutputError(
            f"{name!r} is neither a state nor an output of this result (states: "
            f"{', '.join(self.state_names)}; outputs: {', '.join(self.outputs)})"
        )

    @property
    def names(self) -> tuple[str, ...]:
        """Every state and output name."""
        return (*self.state_names, *self.outputs)

    def unit_of(self, name: str) -> str:
        """SI unit of a state or output."""
        kind, i = self._column(name)
        return self.state_units[i] if kind == "state" else self.units.get(name, "")


@dataclass(frozen=True, eq=False)
class PeriodicOrbit(_Named, Result):
    """One periodic orbit of a harmonically forced model (harmonic balance or shooting).

    Attributes
    ----------
    frequency_hz : float
        Forcing frequency f, Hz.
    subharmonic : int
        Orbit period in forcing periods k (period ``k/f``).
    n_harmonics : int
        Harmonics H of the orbit frequency ``f/k`` kept in the coefficients.
    state_names, state_units : tuple of str
        The states ``[q, q̇, z]`` and their SI units.
    coefficients : ndarray, shape (2H+1, n_x)
        State Fourier coefficients (module docstring), state units.
    outputs : tuple of str
        Output names.
    units : mapping of str to str
        SI unit of each output.
    output_coefficients : ndarray, shape (2H+1, n_out)
        Output Fourier coefficients, output units.
    t : ndarray, shape (N,)
        Time samples over one orbit period, s.
    states, output_values : ndarray, shapes (N, n_x), (N, n_out)
        States and outputs at ``t``.
    residual : float
        Relative residual of the method's equations (HB: ``‖R‖/‖ωDC‖``; shooting:
        ``‖x(T) − x(0)‖`` over the oscillation amplitude), -.
    converged : bool
    iterations : int
        Newton iterations.
    floquet_multipliers : ndarray of complex, shape (n_x,)
        From the kernel's monodromy matrix started at the orbit's ``x(0)`` (decreasing
        modulus).
    hill_multipliers : ndarray of complex
        From Hill's method (harmonic balance only; empty for shooting).
    stability_disagreement : float
        Largest distance between the matched Hill and Floquet multipliers, - (NaN without
        Hill).
    return_error : float
        ``max_i |x_i(T) − x_i(0)| / amplitude_i`` of the time-domain integration over one
        orbit period from the orbit's ``x(0)``, -: HB's truncation error seen by the ODE.
    floquet_status : int
        Kernel status of the monodromy integration (0 ok).
    method : str
        ``"harmonic-balance"`` or ``"shooting"``.
    model_name : str
    speed : float
        Vehicle speed, m/s.
    excitation : str
        Description of the excitation.
    x0 : ndarray, shape (n_x,)
        The state at t = 0 (an ``initial_state`` for a time-domain run on this orbit): the
        Fourier series at t = 0 for HB, the converged initial state for shooting (exact,
        where the truncated series of a non-smooth orbit is not).
    """

    frequency_hz: float
    subharmonic: int
    n_harmonics: int
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    coefficients: np.ndarray
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    output_coefficients: np.ndarray
    t: np.ndarray
    states: np.ndarray
    output_values: np.ndarray
    residual: float
    converged: bool
    iterations: int
    floquet_multipliers: np.ndarray
    hill_multipliers: np.ndarray
    stability_disagreement: float
    return_error: float
    floquet_status: int = 0
    method: str = "harmonic-balance"
    model_name: str = ""
    speed: float = 0.0
    excitation: str = ""
    x0: np.ndarray | None = None
    analysis: ClassVar[str] = "periodic_orbit"

    def __post_init__(self) -> None:
        if self.x0 is None:
            C = np.asarray(self.coefficients, float)
            object.__setattr__(self, "x0", C[0] + C[1::2].sum(axis=0))
        for name in ("coefficients", "output_coefficients", "t", "states", "output_values",
                     "x0"):  # fmt: skip
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        for name in ("floquet_multipliers", "hill_multipliers"):
            object.__setattr__(self, name, frozen_array(getattr(self, name), complex))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    @classmethod
    def from_point(cls, pt, *, system, forcing, subharmonic, harmonics, method, outputs):
        """Build from a solved :class:`~ridelab.nonlinear.problem.PointData`."""
        om = system.output_map(outputs)
        om_names = om.names
        return cls(
            frequency_hz=forcing.frequency_hz, subharmonic=subharmonic, n_harmonics=harmonics,
            state_names=system.state_names, state_units=system.state_units,
            coefficients=pt.coefficients, outputs=om_names,
            units={o: om.units[o] for o in om_names},
            output_coefficients=pt.output_coefficients, t=pt.t, states=pt.states,
            output_values=pt.output_values, residual=pt.residual, converged=pt.converged,
            iterations=pt.iterations, floquet_multipliers=pt.floquet,
            hill_multipliers=pt.hill, stability_disagreement=pt.disagreement,
            return_error=pt.return_error, floquet_status=pt.floquet_status, method=method,
            model_name=system.model.name, speed=system.speed,
            excitation=forcing.excitation.describe(), x0=pt.x0,
        )  # fmt: skip

    # --- derived quantities -----------------------------------------------------------------
    @property
    def period(self) -> float:
        """Orbit period ``k/f``, s."""
        return self.subharmonic / self.frequency_hz

    @property
    def omega(self) -> float:
        """Orbit angular frequency ``2πf/k``, rad/s."""
        return 2 * np.pi * self.frequency_hz / self.subharmonic

    def _coeffs(self, name: str) -> np.ndarray:
        kind, i = self._column(name)
        return (self.coefficients if kind == "state" else self.output_coefficients)[:, i]

    @property
    def harmonics(self) -> Mapping[str, np.ndarray]:
        """Per state and output: harmonic amplitudes (H+1,), index 0 the mean."""
        a_s = _amplitudes(self.coefficients)
        a_o = _amplitudes(self.output_coefficients)
        d = {n: a_s[:, i] for i, n in enumerate(self.state_names)}
        d.update({n: a_o[:, i] for i, n in enumerate(self.outputs)})
        return MappingProxyType(d)

    @property
    def mean(self) -> Mapping[str, float]:
        """Per state and output: the mean over the period (harmonic 0)."""
        return MappingProxyType({n: float(v[0]) for n, v in self.harmonics.items()})

    @property
    def equivalent_rms(self) -> Mapping[str, float]:
        """Per state and output: ``sqrt(Σ_{h≥1} A_h²)`` (seed 002 eq. 10)."""
        return MappingProxyType(
            {n: float(np.sqrt(np.sum(v[1:] ** 2))) for n, v in self.harmonics.items()}
        )

    @property
    def harmonic_tail(self) -> Mapping[str, float]:
        """Per state and output: the largest amplitude among the top quarter of the harmonics
        (``h >= 3H/4``, at least the highest) over the largest one — the truncation
        indicator of HB (small when H suffices; a quarter, not the last harmonic, because
        symmetric orbits have only odd harmonics), -."""
        out = {}
        lo = max(1, min(self.n_harmonics, int(np.ceil(0.75 * self.n_harmonics))))
        for n, v in self.harmonics.items():
            top = float(np.max(v[1:])) if v.size > 1 else 0.0
            out[n] = float(np.max(v[lo:]) / top) if top > 0 else 0.0
        return MappingProxyType(out)

    @property
    def stable(self) -> bool:
        """Every Floquet multiplier (Hill's where Floquet is unavailable) inside the unit
        circle."""
        mu = self.floquet_multipliers if self.floquet_multipliers.size else self.hill_multipliers
        return bool(mu.size) and bool(np.all(np.abs(mu) < 1.0))

    def phasors(self, name: str) -> np.ndarray:
        """Complex coefficients ``c_h = a_h − i·b_h`` (h = 0 … H) of a state or output, so that
        ``x(t) = Re Σ_h c_h e^{ihωt}``."""
        C = self._coeffs(name)
        return np.concatenate([[C[0] + 0j], C[1::2] - 1j * C[2::2]])

    def evaluate(self, t, names=None) -> np.ndarray:
        """The Fourier series at times ``t`` (s): shape (len(t), len(names)); default every
        state."""
        t = np.atleast_1d(np.asarray(t, float))
        names = list(self.state_names) if names is None else [names] if isinstance(
            names, str) else list(names)  # fmt: skip
        h = np.arange(1, self.n_harmonics + 1)
        ph = self.omega * np.outer(t, h)
        G = np.concatenate([np.ones((t.size, 1)), np.empty((t.size, 2 * h.size))], axis=1)
        G[:, 1::2], G[:, 2::2] = np.cos(ph), np.sin(ph)
        return G @ np.stack([self._coeffs(n) for n in names], axis=1)

    # --- protocol -----------------------------------------------------------------------------
    def to_xarray(self):
        """Harmonic amplitudes over ``harmonic`` and one period of samples over ``t`` of every
        state (``state.<name>``, ``state.<name>.t``) and output, the multipliers."""
        import xarray as xr

        amp = self.harmonics
        data: dict[str, Any] = {}
        for i, n in enumerate(self.state_names):
            u = self.state_units[i]
            data[f"state.{n}"] = ("harmonic", amp[n], {"units": u})
            data[f"state.{n}.t"] = ("t", self.states[:, i], {"units": u})
        for i, n in enumerate(self.outputs):
            u = self.units.get(n, "")
            data[n] = ("harmonic", amp[n], {"units": u})
            data[f"{n}.t"] = ("t", self.output_values[:, i], {"units": u})
        data.update(_complex_split("floquet_multipliers", self.floquet_multipliers,
                                   "floquet_index"))  # fmt: skip
        if self.hill_multipliers.size:
            data.update(_complex_split("hill_multipliers", self.hill_multipliers, "hill_index"))
        return xr.Dataset(
            data,
            coords={
                "harmonic": ("harmonic", np.arange(self.n_harmonics + 1),
                             {"units": "-", "long_name": f"multiple of f/{self.subharmonic}"}),
                "t": ("t", self.t, {"units": "s"}),
            },  # fmt: skip
            attrs={"model": self.model_name, "method": self.method, "speed_m_s": self.speed,
                   "frequency_hz": self.frequency_hz, "subharmonic": self.subharmonic,
                   "residual": self.residual, "stable": int(self.stable),
                   "excitation": self.excitation},  # fmt: skip
        )

    def to_dataframe(self):
        """Harmonic amplitudes: one row per harmonic, one column ``"name [unit]"`` per state
        and output."""
        import pandas as pd

        amp = self.harmonics
        df = pd.DataFrame({f"{n} [{self.unit_of(n)}]": amp[n] for n in self.names})
        df.index.name = "harmonic"
        return df

    def summary(self) -> dict:
        """Scalars: mean and equivalent RMS of every output and state, residual, stability."""
        mf = self.floquet_multipliers
        return {
            **self._summary_head(),
            "frequency_hz": self.frequency_hz,
            "subharmonic": self.subharmonic,
            "harmonics": self.n_harmonics,
            "mean": dict(self.mean),
            "equivalent_rms": dict(self.equivalent_rms),
            "residual": self.residual,
            "converged": self.converged,
            "stable": self.stable,
            "floquet_max_modulus": float(np.abs(mf).max()) if mf.size else None,
            "stability_disagreement": None if not np.isfinite(self.stability_disagreement)
            else self.stability_disagreement,
            "return_error": None if not np.isfinite(self.return_error) else self.return_error,
        }

    def plot(self, outputs=None, ax=None):
        """One period of each output (default every output) and its harmonic amplitudes;
        returns the Figure."""
        from ridelab.plot.branch import plot_orbit

        names = list(self.outputs) if outputs is None else [outputs] if isinstance(
            outputs, str) else list(outputs)  # fmt: skip
        for n in names:
            self._column(n)
        return plot_orbit(self, names, ax=ax)


@dataclass(frozen=True)
class Bifurcation:
    """A bifurcation located on a branch.

    Iterating gives ``(kind, value)`` (``for kind, value in branch.bifurcations``).

    Attributes
    ----------
    kind : str
        ``"fold"``, ``"period-doubling"``, ``"neimark-sacker"`` or ``"branch-point"``.
    value : float
        Parameter value, in the parameter's unit.
    index : int
        The branch point after which it lies (between ``index`` and ``index + 1``).
    arclength : float
        Scaled arclength along the branch, -.
    state : ndarray, shape (n_x,)
        The orbit's state at t = 0.
    coefficients : ndarray, shape (2H+1, n_x)
        The orbit's state coefficients.
    multipliers : ndarray of complex
        Floquet multipliers of the orbit at the bifurcation.
    hill_multipliers : ndarray of complex
        Hill's multipliers there (HB only).
    critical : complex
        The critical multiplier (nearest +1, −1 or the unit circle).
    located_by : str
        ``"minimally-extended-system"`` (folds) or ``"bisection"`` (Illinois regula falsi on
        the test function along the arclength).
    converged : bool
        Whether the location converged.
    residual : float
        Residual of the located orbit (and of the extended system for folds), -.
    branch : Branch or None
        The branch it lies on (set by :func:`ridelab.continuation`).
    """

    kind: str
    value: float
    index: int
    arclength: float
    state: np.ndarray
    coefficients: np.ndarray
    multipliers: np.ndarray
    hill_multipliers: np.ndarray
    critical: complex
    located_by: str
    converged: bool
    residual: float
    branch: Any = field(default=None, repr=False, compare=False)

    def __iter__(self) -> Iterator:
        return iter((self.kind, self.value))

    def __repr__(self) -> str:
        return (f"Bifurcation({self.kind!r}, value={self.value:.8g}, critical="
                f"{self.critical:.6g}, located_by={self.located_by!r}, "
                f"converged={self.converged})")  # fmt: skip


@dataclass(frozen=True)
class Kink:
    """A corner of the discrete branch that the continuation stepped over
    (:class:`~ridelab.nonlinear.StepControl` ``kinks="accept"``): the Jacobian of a
    non-smooth law jumps there, so the tangent turned by more than ``max_angle`` however
    short the step (``reason="tangent"``), the corrector stalled at a small residual
    (``reason="residual"``), or it found no root next to the last point and a longer step
    landed beyond the gap (``reason="bridge"``); the point was accepted and the secant
    through it replaced the tangent.

    Attributes
    ----------
    value : float
        Parameter at the corner, in the parameter's unit.
    index : int
        The branch point accepted there.
    reason : str
        ``"tangent"``, ``"residual"`` or ``"bridge"``.
    angle : float
        Turn of the Jacobian's tangent there, rad.
    residual : float
        Relative residual of the accepted point, -.
    step : float
        Step size at acceptance (scaled arclength), -.
    method : str
        The method of the segment (``"harmonic-balance"`` or ``"shooting"``).
    """

    value: float
    index: int
    reason: str
    angle: float
    residual: float
    step: float
    method: str


@dataclass(frozen=True)
class Handover:
    """A stretch of a harmonic-balance branch that was followed by shooting
    (:class:`~ridelab.nonlinear.ContinuationOptions` ``handover="shooting"``): HB stopped
    with a step size underflow at a kink it could not pass; shooting took over from the last
    converged HB point and HB took the branch back once its Newton converged on the shooting
    orbits.

    Attributes
    ----------
    start, stop : float
        Parameter at the first and the last shooting point, in the parameter's unit
        (``stop < start`` where the stretch runs backwards, beyond a fold).
    first, last : int
        Indices of those points on the branch.
    method : str
        ``"shooting"``.
    reason : str
        Why HB handed over.
    """

    start: float
    stop: float
    first: int
    last: int
    method: str
    reason: str


@dataclass(frozen=True, eq=False)
class Branch(_Named, Result):
    """A branch of periodic orbits followed by pseudo-arclength continuation, ordered by
    arclength (``values`` reverse at folds).

    Attributes
    ----------
    parameter : str
        The continuation parameter (``"excitation.frequency_hz"``, ``"excitation.amplitude"``,
        ``"speed"`` or a model path).
    parameter_unit : str
    values : ndarray, shape (n_points,)
        The parameter at each point.
    arclength : ndarray, shape (n_points,)
        Scaled arclength (parameter range = 1, states by their oscillation amplitude).
    method : str
        ``"harmonic-balance"`` or ``"shooting"``.
    subharmonic, n_harmonics : int
    state_names, state_units, outputs, units
        As :class:`PeriodicOrbit`.
    frequency_hz : ndarray, shape (n_points,)
        Forcing frequency at each point, Hz.
    coefficients : ndarray, shape (n_points, 2H+1, n_x)
    output_coefficients : ndarray, shape (n_points, 2H+1, n_out)
    x0 : ndarray, shape (n_points, n_x)
        State at t = 0 of each orbit.
    residual : ndarray, shape (n_points,)
    iterations : ndarray of int, shape (n_points,)
    status : tuple of str
        ``"converged"`` or ``"not-converged"`` per point (a point that failed is kept, last,
        with its residual).
    floquet_multipliers : ndarray of complex, shape (n_points, n_x)
    hill_multipliers : ndarray of complex, shape (n_points, n_x) or (n_points, 0)
    stability_disagreement, return_error : ndarray, shape (n_points,)
    bifurcations : tuple of Bifurcation
    termination : str
        Why the continuation stopped: ``"reached stop"``, ``"step size underflow"``,
        ``"max points"``, ``"left the range"``, ``"closed loop"`` (back on an earlier point:
        an isola).
    stats : mapping
        Work counters: points, rejected steps, Newton steps, time in the linear solves and in
        AFT (s).
    model_name, excitation : str
        As :class:`PeriodicOrbit`.
    speed : float
        Vehicle speed, m/s.
    context : object
        What :func:`~ridelab.nonlinear.switch_branch` needs to continue from this branch
        (the forced system and step control; not part of the result's data).
    kinks : tuple of Kink
        Corners of a non-smooth law's branch that the step accepted (lift-off, bump stops).
    handovers : tuple of Handover
        Stretches followed by shooting where harmonic balance could not go on (their
        points have Floquet multipliers but no Hill multipliers: NaN).
    cancelled : tuple of Bifurcation
        Neimark–Sacker pairs removed from ``bifurcations``: the two crossings of one pair
        within the location tolerance of each other (a complex pair that grazes the unit
        circle at a kink: the time domain is period-1 there).
    warnings : tuple of str
        What the continuation wants the user to know (hand-overs, cancelled pairs).
    """

    parameter: str
    parameter_unit: str
    values: np.ndarray
    arclength: np.ndarray
    method: str
    subharmonic: int
    n_harmonics: int
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    frequency_hz: np.ndarray
    coefficients: np.ndarray
    output_coefficients: np.ndarray
    x0: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    status: tuple[str, ...]
    floquet_multipliers: np.ndarray
    hill_multipliers: np.ndarray
    stability_disagreement: np.ndarray
    return_error: np.ndarray
    bifurcations: tuple[Bifurcation, ...]
    termination: str
    stats: Mapping[str, float] = field(default_factory=dict)
    model_name: str = ""
    speed: float = 0.0
    excitation: str = ""
    context: Any = field(default=None, repr=False)
    kinks: tuple[Kink, ...] = ()
    handovers: tuple[Handover, ...] = ()
    cancelled: tuple[Bifurcation, ...] = ()
    warnings: tuple[str, ...] = ()
    analysis: ClassVar[str] = "continuation"

    def __post_init__(self) -> None:
        for name in ("values", "arclength", "frequency_hz", "coefficients",
                     "output_coefficients", "x0", "residual", "stability_disagreement",
                     "return_error"):  # fmt: skip
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "iterations", frozen_array(self.iterations, np.int64))
        for name in ("floquet_multipliers", "hill_multipliers"):
            object.__setattr__(self, name, frozen_array(getattr(self, name), complex))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "status", tuple(self.status))
        object.__setattr__(self, "bifurcations", tuple(self.bifurcations))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))
        object.__setattr__(self, "stats", MappingProxyType(dict(self.stats)))
        for name in ("kinks", "handovers", "cancelled", "warnings"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    def __len__(self) -> int:
        return int(self.values.size)

    # --- derived -----------------------------------------------------------------------------
    @property
    def harmonics(self) -> Mapping[str, np.ndarray]:
        """Per state and output: amplitudes (n_points, H+1), index 0 the mean."""
        a_s = _amplitudes(self.coefficients)
        a_o = _amplitudes(self.output_coefficients)
        d = {n: a_s[:, :, i] for i, n in enumerate(self.state_names)}
        d.update({n: a_o[:, :, i] for i, n in enumerate(self.outputs)})
        return MappingProxyType(d)

    @property
    def mean(self) -> Mapping[str, np.ndarray]:
        """Per state and output: the mean (n_points,)."""
        return MappingProxyType({n: v[:, 0] for n, v in self.harmonics.items()})

    @property
    def equivalent_rms(self) -> Mapping[str, np.ndarray]:
        """Per state and output: ``sqrt(Σ_{h≥1} A_h²)`` (n_points,) (seed 002 eq. 10)."""
        return MappingProxyType(
            {n: np.sqrt(np.sum(v[:, 1:] ** 2, axis=1)) for n, v in self.harmonics.items()}
        )

    @property
    def stable(self) -> np.ndarray:
        """Per point: every Floquet multiplier (Hill's for a branch without Floquet) inside
        the unit circle and the point converged, bool (n_points,)."""
        mu = self.floquet_multipliers if self.floquet_multipliers.shape[1] else (
            self.hill_multipliers)  # fmt: skip
        ok = np.array([s == "converged" for s in self.status])
        if mu.shape[1] == 0:
            return np.zeros(len(self), bool)
        return ok & np.all(np.abs(mu) < 1.0, axis=1)

    @property
    def converged(self) -> np.ndarray:
        """Per point: whether Newton converged, bool."""
        return np.array([s == "converged" for s in self.status])

    def folds(self) -> list[float]:
        """Parameter values of the folds."""
        return [b.value for b in self.bifurcations if b.kind == "fold"]

    def orbit(self, i: int) -> PeriodicOrbit:
        """The orbit at point ``i`` (time samples from its Fourier series, 4H+1 per period)."""
        i = int(range(len(self))[i])
        f = float(self.frequency_hz[i])
        T = self.subharmonic / f
        N = 4 * self.n_harmonics + 1
        t = np.arange(N) * T / N
        h = np.arange(1, self.n_harmonics + 1)
        ph = 2 * np.pi / T * np.outer(t, h)
        G = np.concatenate([np.ones((N, 1)), np.empty((N, 2 * h.size))], axis=1)
        G[:, 1::2], G[:, 2::2] = np.cos(ph), np.sin(ph)
        mh = self.hill_multipliers[i] if self.hill_multipliers.shape[1] else np.zeros(0)
        return PeriodicOrbit(
            frequency_hz=f, subharmonic=self.subharmonic, n_harmonics=self.n_harmonics,
            state_names=self.state_names, state_units=self.state_units,
            coefficients=self.coefficients[i], outputs=self.outputs, units=self.units,
            output_coefficients=self.output_coefficients[i], t=t,
            states=G @ self.coefficients[i], output_values=G @ self.output_coefficients[i],
            residual=float(self.residual[i]), converged=self.status[i] == "converged",
            iterations=int(self.iterations[i]),
            floquet_multipliers=self.floquet_multipliers[i], hill_multipliers=mh,
            stability_disagreement=float(self.stability_disagreement[i]),
            return_error=float(self.return_error[i]), method=self.method,
            model_name=self.model_name, speed=self.speed, excitation=self.excitation,
            x0=self.x0[i],
        )  # fmt: skip

    # --- protocol -----------------------------------------------------------------------------
    def to_xarray(self):
        """Every state and output's mean, equivalent RMS and harmonic amplitudes over
        ``point`` (with the parameter ``values`` and ``arclength`` as coordinates), the
        stability and the multipliers; the bifurcations in the attributes."""
        import xarray as xr

        amp = self.harmonics
        data: dict[str, Any] = {}
        for n in self.names:
            u = self.unit_of(n)
            key = f"state.{n}" if n in self.state_names else n
            data[f"{key}.mean"] = ("point", amp[n][:, 0], {"units": u})
            data[f"{key}.equivalent_rms"] = ("point", self.equivalent_rms[n], {"units": u})
            data[f"{key}.harmonics"] = (("point", "harmonic"), amp[n], {"units": u})
        data["stable"] = ("point", self.stable.astype(np.int8), {"units": "-"})
        data["residual"] = ("point", self.residual, {"units": "-"})
        data["converged"] = ("point", self.converged.astype(np.int8), {"units": "-"})
        data["frequency_hz"] = ("point", self.frequency_hz, {"units": "Hz"})
        data["stability_disagreement"] = ("point", self.stability_disagreement, {"units": "-"})
        data["return_error"] = ("point", self.return_error, {"units": "-"})
        data.update(_complex_split("floquet_multipliers", self.floquet_multipliers,
                                   ("point", "floquet_index")))  # fmt: skip
        if self.hill_multipliers.shape[1]:
            data.update(_complex_split("hill_multipliers", self.hill_multipliers,
                                       ("point", "hill_index")))  # fmt: skip
        attrs = {
            "model": self.model_name, "method": self.method, "speed_m_s": self.speed,
            "parameter": self.parameter, "subharmonic": self.subharmonic,
            "harmonics": self.n_harmonics, "termination": self.termination,
            "excitation": self.excitation,
            "bifurcations": "; ".join(f"{b.kind} at {b.value:.10g}" for b in
                                      self.bifurcations),
            "handovers": "; ".join(f"{h.method} {h.start:.10g} to {h.stop:.10g}"
                                   for h in self.handovers),
            "kinks": len(self.kinks),
            "cancelled": "; ".join(f"{b.kind} at {b.value:.10g}" for b in self.cancelled),
        }  # fmt: skip
        return xr.Dataset(
            data,
            coords={
                "point": ("point", np.arange(len(self)), {"units": "-"}),
                "values": ("point", self.values, {"units": self.parameter_unit,
                                                  "long_name": self.parameter}),
                "arclength": ("point", self.arclength, {"units": "-"}),
                "harmonic": ("harmonic", np.arange(self.n_harmonics + 1), {"units": "-"}),
            },  # fmt: skip
            attrs=attrs,
        )

    def to_dataframe(self):
        """One row per point: the parameter, stability, residual, and the mean and equivalent
        RMS of every state and output, columns ``"name [unit]"``."""
        import pandas as pd

        cols: dict[str, Any] = {
            f"{self.parameter} [{self.parameter_unit}]": self.values,
            "arclength [-]": self.arclength,
            "stable": self.stable,
            "status": list(self.status),
            "residual [-]": self.residual,
            "max |floquet multiplier| [-]": np.abs(self.floquet_multipliers).max(axis=1)
            if self.floquet_multipliers.shape[1] else np.full(len(self), np.nan),
        }
        for n in self.names:
            u = self.unit_of(n)
            cols[f"{n}.mean [{u}]"] = self.mean[n]
            cols[f"{n}.equivalent_rms [{u}]"] = self.equivalent_rms[n]
        df = pd.DataFrame(cols)
        df.index.name = "point"
        return df

    def summary(self) -> dict:
        """Scalars: the range, point counts, stability share, bifurcations, work counters."""
        return {
            **self._summary_head(),
            "parameter": self.parameter,
            "parameter_unit": self.parameter_unit,
            "start": float(self.values[0]),
            "end": float(self.values[-1]),
            "points": len(self),
            "harmonics": self.n_harmonics,
            "subharmonic": self.subharmonic,
            "stable_points": int(self.stable.sum()),
            "not_converged_points": int((~self.converged).sum()),
            "termination": self.termination,
            "kinks": len(self.kinks),
            "handovers": [{"start": h.start, "stop": h.stop, "method": h.method}
                          for h in self.handovers],
            "cancelled": [{"kind": b.kind, "value": b.value} for b in self.cancelled],
            "warnings": list(self.warnings),
            "bifurcations": [
                {"kind": b.kind, "value": b.value, "critical_multiplier": [
                    float(np.real(b.critical)), float(np.imag(b.critical))],
                 "located_by": b.located_by, "converged": b.converged}
                for b in self.bifurcations
            ],  # fmt: skip
            "max_residual": float(self.residual.max()),
            "max_stability_disagreement": float(np.nanmax(self.stability_disagreement))
            if np.isfinite(self.stability_disagreement).any() else None,
            "stats": {k: float(v) for k, v in self.stats.items()},
        }

    def plot(self, outputs=None, ax=None, *, overlay=None, quantity: str = "equivalent_rms"):
        """Each output's (or state's) equivalent RMS (or ``quantity="mean"``, or
        ``"harmonic:h"`` for the amplitude of harmonic h) along the branch over the parameter:
        stable solid, unstable dashed, bifurcations marked; ``overlay`` a time-domain sweep
        (an object with ``.forward`` / ``.backward``, each None or with ``.values`` and
        ``.equivalent_rms`` / ``.harmonics`` mappings, e.g. ``rl.sweep_response(...)``)
        drawn over it as markers, or a backbone (``rl.nonlinear.backbone(...)``, over a
        branch in the frequency) drawn over it as a dash-dotted line of the same quantity
        against its orbit frequency. Default outputs: the first state. Returns the Figure."""
        from ridelab.plot.branch import plot_branch

        names = [self.state_names[0]] if outputs is None else [outputs] if isinstance(
            outputs, str) else list(outputs)  # fmt: skip
        for n in names:
            self._column(n)
        return plot_branch(self, names, ax=ax, overlay=overlay, quantity=quantity)
