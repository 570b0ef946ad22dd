"""Results of torus continuation and torus stability: a branch of quasi-periodic tori over a
parameter (:class:`TorusBranch`, from :func:`ridelab.nonlinear.continue_torus`), its folds
(:class:`TorusFold`) and the transverse Lyapunov exponents of one torus
(:class:`TorusStability`, from :func:`ridelab.nonlinear.torus_stability`).

Amplitudes along the branch are per output: ``equivalent_rms`` (``sqrt(Σ_{k≠0} A_k²)`` over
every line of the torus, seed 002 eq. 10) and ``peak`` (the largest ``|value|`` on the AFT
torus grid); outputs are deviations from the static equilibrium except absolute contact
forces.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ridelab.results._shared import _getstate, _setstate
from ridelab.results.base import Result, frozen_array

__all__ = ["TorusBranch", "TorusFold", "TorusStability"]


@dataclass(frozen=True)
class TorusStability:
    """The transverse Lyapunov exponents of a quasi-periodic torus
    (:func:`ridelab.nonlinear.torus_stability`).

    Attributes
    ----------
    exponents : ndarray, shape (n_x − 1,)
        Transverse exponents, descending, 1/s (the zero exponents along the torus excluded).
    ci : ndarray, shape (n_x − 1, 2)
        Batch-means interval of each, 1/s.
    tangent_exponent : float
        The exponent along ``∂X/∂θ₂``, 1/s: 0 up to the series' truncation error and the
        record length (a check).
    tangent_ci : ndarray, shape (2,)
        Its interval, 1/s.
    trace_mean : float
        Time average of ``trace J`` along the torus, 1/s: equals ``sum(exponents) +
        tangent_exponent`` (Liouville; a check).
    stable : bool or None
        True when the interval of the largest exponent lies below 0, False above, None
        (undecided) when it straddles 0.
    periods, steps_per_period : int
        Record length (forcing periods) and RK4 steps per period, -.
    frequencies_hz : tuple of float
        ``(f₁, f₂)`` of the torus, Hz.
    state_names : tuple of str
    """

    exponents: np.ndarray
    ci: np.ndarray
    tangent_exponent: float
    tangent_ci: np.ndarray
    trace_mean: float
    stable: bool | None
    periods: int
    steps_per_period: int
    frequencies_hz: tuple[float, float]
    state_names: tuple[str, ...]

    def __post_init__(self) -> None:
        for name in ("exponents", "ci", "tangent_ci"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))

    @property
    def largest(self) -> float:
        """The largest transverse exponent, 1/s (< 0: attracting)."""
        return float(self.exponents[0])

    @property
    def liouville_error(self) -> float:
        """``|sum(exponents) + tangent_exponent − trace_mean|``, 1/s (a check)."""
        return float(abs(self.exponents.sum() + self.tangent_exponent - self.trace_mean))

    def summary(self) -> dict:
        """JSON-friendly scalars."""
        return {
            "analysis": "torus_stability",
            "frequencies_hz": list(self.frequencies_hz),
            "exponents_1_s": self.exponents.tolist(),
            "ci_1_s": self.ci.tolist(),
            "largest_1_s": self.largest,
            "stable": self.stable,
            "tangent_exponent_1_s": self.tangent_exponent,
            "trace_mean_1_s": self.trace_mean,
            "periods": self.periods,
            "steps_per_period": self.steps_per_period,
        }


@dataclass(frozen=True)
class TorusFold:
    """A bifurcation located on a torus branch: ``kind`` ``"fold"`` (a fold of tori) or
    ``"branch-point"``, or ``"neimark-sacker"`` (where the torus shrinks onto the periodic
    orbit: the branch ends there); ``value`` in the branch's parameter unit, ``index`` the
    point after which it lies, ``second_frequency_hz`` (Hz) there, ``converged`` whether its
    location converged."""

    kind: str
    value: float
    index: int
    second_frequency_hz: float
    converged: bool


@dataclass(frozen=True, eq=False)
class TorusBranch(Result):
    """A branch of quasi-periodic tori over one parameter
    (:func:`ridelab.nonlinear.continue_torus`).

    Attributes
    ----------
    parameter, parameter_unit : str
        The continued parameter path and its unit.
    values : ndarray, shape (n,)
        Parameter values along the branch (arclength order).
    frequency_hz, second_frequency_hz : ndarray, shape (n,)
        The forcing frequency f₁ and the self-excited base frequency f₂ of each torus, Hz.
    self_excited_fraction : ndarray, shape (n,)
        RMS of the ``k₂ ≠ 0`` lines over the RMS of every line (the largest over the
        states), -: 0 on a periodic orbit.
    equivalent_rms, peak : mapping of str to ndarray (n,)
        Per output: ``sqrt(Σ A_k²)`` over the torus lines and the largest ``|value|`` on the
        torus grid, output units.
    residual, defect : ndarray, shape (n,)
        Newton's relative residual and the ODE defect of the truncated series (NaN only at
        an unconverged last point, flagged by ``converged``), -.
    converged : ndarray of bool, shape (n,)
    outputs : tuple of str
    units : mapping of str to str
    state_names : tuple of str
    coefficients : ndarray, shape (n, 2·n_k − 1, n_x)
        Torus coefficients of every point, state units.
    harmonics, n_time : tuple of int
    truncation : str
    wave_numbers : ndarray of int, shape (n_k, 2)
    phase_state : int
    folds : tuple of TorusFold
    termination : str
        ``"reached stop"``, ``"neimark-sacker"`` (the torus shrank onto the periodic orbit,
        the point in ``folds``), ``"collapsed"`` (onto the periodic orbit: a Neimark–Sacker
        point), ``"step size underflow"``, ``"left the range"``, ``"closed loop"`` or
        ``"max points"``.
    message : str
        Where and why the branch stopped.
    stability : tuple of TorusStability or None, optional
        Per point (None where not computed).
    model_name, excitation : str
    speed : float
        Vehicle speed, m/s.
    context : object
        What the continuation keeps to rebuild the tori (:meth:`orbit`); None when absent
        (a pickled copy).
    """

    parameter: str
    parameter_unit: str
    values: np.ndarray
    frequency_hz: np.ndarray
    second_frequency_hz: np.ndarray
    self_excited_fraction: np.ndarray
    equivalent_rms: Mapping[str, np.ndarray]
    peak: Mapping[str, np.ndarray]
    residual: np.ndarray
    defect: np.ndarray
    converged: np.ndarray
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    state_names: tuple[str, ...]
    coefficients: np.ndarray
    harmonics: tuple[int, int]
    n_time: tuple[int, int]
    truncation: str
    wave_numbers: np.ndarray
    phase_state: int
    folds: tuple[TorusFold, ...]
    termination: str
    message: str
    stability: tuple[TorusStability | None, ...] | None = None
    model_name: str = ""
    speed: float = 0.0
    excitation: str = ""
    method: str = "harmonic-balance-2d"
    context: Any = field(default=None, repr=False, compare=False)
    analysis: ClassVar[str] = "continue_torus"

    def __post_init__(self) -> None:
        for name in ("values", "frequency_hz", "second_frequency_hz", "self_excited_fraction",
                     "residual", "defect", "coefficients"):  # fmt: skip
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "converged", frozen_array(self.converged, bool))
        object.__setattr__(self, "wave_numbers", frozen_array(self.wave_numbers, int))
        for name in ("equivalent_rms", "peak"):
            m = {k: frozen_array(v) for k, v in getattr(self, name).items()}
            object.__setattr__(self, name, MappingProxyType(m))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "folds", tuple(self.folds))

    def __getstate__(self) -> dict:
        state = _getstate(self)
        state["context"] = None  # compiled kernels do not pickle: a copy cannot rebuild tori
        return state

    def __setstate__(self, state: dict) -> None:
        _setstate(self, state)

    def __len__(self) -> int:
        return int(self.values.size)

    def orbit(self, i: int):
        """The torus of point ``i`` as a :class:`~ridelab.results.QuasiPeriodicOrbit` (for
        ``evaluate``, ``stability`` …).

        Raises
        ------
        ParameterError
            ``i`` out of range.
        ParameterTypeError
            The branch keeps no context (rebuilt from a file).
        """
        from ridelab.errors import ParameterError, ParameterTypeError

        if not -len(self) <= int(i) < len(self):
            raise ParameterError(f"i = {i!r}: the branch has {len(self)} points")
        if self.context is None:
            raise ParameterTypeError("TorusBranch.orbit: this branch keeps no context")
        return self.context.orbit(self, int(i) % len(self))

    @property
    def largest_exponent(self) -> np.ndarray:
        """The largest transverse Lyapunov exponent per point, 1/s (NaN where the stability
        was not computed: ``stability=False``, or an unconverged point)."""
        if self.stability is None:
            return np.full(len(self), np.nan)
        return np.array([np.nan if s is None else s.largest for s in self.stability])

    @property
    def stable(self) -> tuple[bool | None, ...]:
        """Per point: True (attracting), False, or None (undecided or not computed)."""
        if self.stability is None:
            return (None,) * len(self)
        return tuple(None if s is None else s.stable for s in self.stability)

    def to_xarray(self):
        """Per point (dimension ``point``): the parameter, f₁, f₂, the self-excited fraction,
        residual, defect, converged (0/1), the largest exponent, and the equivalent RMS and
        peak of every output (``<output>.rms``, ``<output>.peak``). Attributes are
        NetCDF-safe (str and numbers only)."""
        import xarray as xr

        pt = ("point",)
        data: dict[str, Any] = {
            "parameter_value": (pt, self.values, {"units": self.parameter_unit,
                                                  "long_name": self.parameter}),
            "frequency_hz": (pt, self.frequency_hz, {"units": "Hz"}),
            "second_frequency_hz": (pt, self.second_frequency_hz, {"units": "Hz"}),
            "self_excited_fraction": (pt, self.self_excited_fraction, {"units": "-"}),
            "residual": (pt, self.residual, {"units": "-"}),
            "defect": (pt, self.defect, {"units": "-"}),
            "converged": (pt, self.converged.astype(np.int8), {"units": "-"}),
            "largest_exponent": (pt, self.largest_exponent, {"units": "1/s"}),
        }  # fmt: skip
        for n in self.outputs:
            u = self.units.get(n, "")
            data[f"{n}.rms"] = (pt, self.equivalent_rms[n], {"units": u})
            data[f"{n}.peak"] = (pt, self.peak[n], {"units": u})
        attrs = {"model": self.model_name, "method": self.method, "parameter": self.parameter,
                 "speed_m_s": float(self.speed), "excitation": self.excitation,
                 "termination": self.termination, "message": self.message,
                 "harmonics": np.array(self.harmonics, dtype=np.int32),
                 "truncation": self.truncation,
                 "fold_values": np.array([f.value for f in self.folds], float),
                 "fold_kinds": ",".join(f.kind for f in self.folds)}  # fmt: skip
        return xr.Dataset(data, coords={"point": np.arange(len(self))}, attrs=attrs)

    def summary(self) -> dict:
        """Scalars: range, termination and message, the folds, f₂ at both ends."""
        f2 = self.second_frequency_hz
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": float(self.speed),
            "parameter": self.parameter,
            "points": len(self),
            "start": float(self.values[0]) if len(self) else None,
            "end": float(self.values[-1]) if len(self) else None,
            "second_frequency_hz_start": float(f2[0]) if len(self) else None,
            "second_frequency_hz_end": float(f2[-1]) if len(self) else None,
            "termination": self.termination,
            "message": self.message,
            "folds": [{"kind": f.kind, "value": f.value, "second_frequency_hz":
                       f.second_frequency_hz, "converged": f.converged}
                      for f in self.folds],
            "harmonics": list(self.harmonics),
            "max_residual": float(np.max(self.residual[self.converged]))
            if self.converged.any() else None,
            "max_defect": float(np.nanmax(self.defect)) if np.isfinite(self.defect).any()
            else None,
        }  # fmt: skip

    def plot(self, outputs=None, ax=None):
        """f₂ (top) and the equivalent RMS of each output (default the first) against the
        parameter; points with a computed stability drawn filled (stable) or open
        (unstable), folds marked; returns the Figure."""
        from ridelab.plot._axes import panels
        from ridelab.results.base import check_output_names

        names = check_output_names(self, [self.outputs[0]] if outputs is None else outputs)
        fig, axes = panels(1 + len(names), ax, ncol=1, width=5.5, height=2.4)
        ys = [(self.second_frequency_hz, "second frequency f2 [Hz]")]
        ys += [(self.equivalent_rms[n], f"{n} equivalent rms [{self.units.get(n, '')}]")
               for n in names]  # fmt: skip
        st = np.array([s is True for s in self.stable])
        un = np.array([s is False for s in self.stable])
        for a, (y, label) in zip(axes, ys, strict=False):
            a.plot(self.values, y, "-", lw=1.0)
            if st.any():
                a.plot(self.values[st], y[st], "o", ms=3, label="stable")
            if un.any():
                a.plot(self.values[un], y[un], "o", ms=3, mfc="none", label="unstable")
            for f in self.folds:
                a.axvline(f.value, color="0.5", lw=0.6, ls="--")
            a.set_ylabel(label, fontsize=8)
            a.grid(True, alpha=0.3)
            if st.any() or un.any():
                a.legend(fontsize=7)
        axes[len(ys) - 1].set_xlabel(f"{self.parameter} [{self.parameter_unit}]")
        fig.suptitle(f"{self.model_name}: torus branch, H = {self.harmonics} "
                     f"({self.termination})", fontsize=9)  # fmt: skip
        return fig
