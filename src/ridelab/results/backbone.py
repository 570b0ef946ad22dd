"""The backbone of a nonlinear normal mode (:func:`ridelab.nonlinear.backbone`): the free
periodic orbits of the undamped, unforced model along the amplitude of the mode's leading DOF.

Fourier coefficients are stored as in :mod:`ridelab.results.orbit` (rows ``c₀, a₁, b₁, …`` of
``H`` harmonics of each orbit's own frequency); ``harmonics[name]`` are the amplitudes (index 0
the mean, signed), ``peak[name]`` the largest deviation from the static value over the period.
States are absolute (gravity included), outputs deviations from the static equilibrium except
absolute contact forces.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import UnknownOutputError
from ridelab.results.base import Result, frozen_array

__all__ = ["Backbone", "series_peak"]


def _amplitudes(C: np.ndarray) -> np.ndarray:
    amp = np.sqrt(C[..., 1::2, :] ** 2 + C[..., 2::2, :] ** 2)
    return np.concatenate([C[..., :1, :], amp], axis=-2)


def series_peak(C: np.ndarray, offset: np.ndarray, samples: int = 512) -> np.ndarray:
    """Largest ``|x(θ) − offset|`` over a period of real Fourier series.

    Parameters
    ----------
    C : ndarray, shape (..., 2H+1, k)
        Coefficient rows ``c₀, a₁, b₁, …`` of k series (any unit).
    offset : ndarray, shape (k,)
        The reference each deviation is taken from (the series' unit).
    samples : int
        Phases of the first search; the maximum is then polished by Newton's method on
        ``d/dθ (x − offset)² = 0``.

    Returns
    -------
    ndarray, shape (..., k)
        The peaks, in the series' unit.
    """
    C = np.asarray(C, float)
    H = (C.shape[-2] - 1) // 2
    h = np.arange(1, H + 1)

    th = 2 * np.pi * np.arange(samples) / samples
    G = np.concatenate([np.ones((samples, 1)), np.empty((samples, 2 * H))], axis=1)
    G[:, 1::2], G[:, 2::2] = np.cos(np.outer(th, h)), np.sin(np.outer(th, h))
    X = np.einsum("nm,...mk->...nk", G, C) - offset
    i = np.argmax(np.abs(X), axis=-2)  # (..., k)
    t = th[i]
    a, b = C[..., 1::2, :], C[..., 2::2, :]  # (..., H, k)
    for _ in range(8):
        c, s = np.cos(h[:, None] * t[..., None, :]), np.sin(h[:, None] * t[..., None, :])
        hh = h[:, None]
        x = C[..., 0, :] + np.sum(a * c + b * s, axis=-2) - offset
        x1 = np.sum(hh * (b * c - a * s), axis=-2)
        x2 = -np.sum(hh**2 * (a * c + b * s), axis=-2)
        # Newton on g = x·x' = 0 (an extremum of x², a max of |x|)
        g, g1 = x * x1, x1**2 + x * x2
        t = t - np.where(g1 < 0, g / np.where(g1 == 0, 1.0, g1), 0.0)
    c, s = np.cos(h[:, None] * t[..., None, :]), np.sin(h[:, None] * t[..., None, :])
    x = np.abs(C[..., 0, :] + np.sum(a * c + b * s, axis=-2) - offset)
    return np.maximum(x, np.max(np.abs(X), axis=-2))


@dataclass(frozen=True, eq=False)
class Backbone(Result):
    """The backbone of one nonlinear normal mode, ordered by arclength of the continuation.

    Attributes
    ----------
    mode : int
        Index of the linear mode it starts from (ascending frequency).
    leading_dof : str
        The DOF whose amplitude is the parameter.
    leading_unit : str
        Its unit, m or rad.
    linear_frequency_hz : float
        Undamped linear natural frequency of the mode, Hz.
    amplitude : ndarray, shape (n_points,)
        The leading DOF's deviation from static equilibrium at the turning point ``t = 0``,
        m or rad.
    frequency_hz : ndarray, shape (n_points,)
        Orbit frequency, Hz.
    unfolding : ndarray, shape (n_points,)
        The unfolding damping ξ of the solved equations, 1/s (zero on an exact orbit of the
        conservative system: a check).
    energy : ndarray, shape (n_points,)
        Mechanical energy of the orbit (mean over the period), J, zero at the static
        equilibrium.
    energy_variation : ndarray, shape (n_points,)
        ``(max − min)/mean`` of the energy over the period, - (zero on an exact orbit).
    state_names, state_units : tuple of str
        The states ``[q, q̇]`` and their units.
    x_static : ndarray, shape (n_x,)
        The static equilibrium state (state units).
    outputs : tuple of str
        Output names.
    units : mapping of str to str
        Unit of each output.
    output_static : ndarray, shape (n_out,)
        Each output's value at the static equilibrium (output units).
    coefficients : ndarray, shape (n_points, 2H+1, n_x)
        State Fourier coefficients (state units).
    output_coefficients : ndarray, shape (n_points, 2H+1, n_out)
        Output Fourier coefficients (output units).
    residual : ndarray, shape (n_points,)
        Relative residual of each orbit's equations, -.
    status : tuple of str
        ``"converged"`` or ``"not-converged"`` per point.
    n_harmonics : int
        Harmonics H.
    termination : str
        Why the continuation stopped (``"reached stop"`` …).
    bifurcations : tuple of (str, float)
        Kind and amplitude (m or rad) of the folds and branch points found on the backbone.
    model_name : str
    speed : float
        Vehicle speed, m/s.
    damped : bool
        True for the extended periodic motion concept (the model's damping kept and
        balanced by ``ξ``: :attr:`damping_ratio`), False for the conservative backbone.
    """

    mode: int
    leading_dof: str
    leading_unit: str
    linear_frequency_hz: float
    amplitude: np.ndarray
    frequency_hz: np.ndarray
    unfolding: np.ndarray
    energy: np.ndarray
    energy_variation: np.ndarray
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    x_static: np.ndarray
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    output_static: np.ndarray
    coefficients: np.ndarray
    output_coefficients: np.ndarray
    residual: np.ndarray
    status: tuple[str, ...]
    n_harmonics: int
    termination: str
    bifurcations: tuple = ()
    model_name: str = ""
    speed: float = 0.0
    damped: bool = False
    _peaks: dict = field(default_factory=dict, repr=False)
    analysis: ClassVar[str] = "backbone"
    method: ClassVar[str] = "harmonic-balance"

    def __post_init__(self) -> None:
        for name in ("amplitude", "frequency_hz", "unfolding", "energy", "energy_variation",
                     "x_static", "output_static", "coefficients", "output_coefficients",
                     "residual"):  # fmt: skip
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        for name in ("state_names", "state_units", "outputs", "status", "bifurcations"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    def __len__(self) -> int:
        return int(self.amplitude.size)

    # --- lookups ------------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Every state and output name."""
        return (*self.state_names, *self.outputs)

    def unit_of(self, name: str) -> str:
        """Unit of a state or output."""
        if name in self.state_names:
            return self.state_units[self.state_names.index(name)]
        if name in self.outputs:
            return self.units.get(name, "")
        raise UnknownOutputError(
            f"{name!r} is neither a state nor an output of this backbone (states: "
            f"{', '.join(self.state_names)}; outputs: {', '.join(self.outputs)})"
        )

    @property
    def period(self) -> np.ndarray:
        """Orbit period, s (n_points,)."""
        return 1.0 / self.frequency_hz

    @property
    def damping_ratio(self) -> np.ndarray:
        """Modal damping ratio ``−ξ/(2ω)``, - (n_points,): the amplitude-dependent damping
        of the mode for a ``damped`` backbone (zero, to the residual, on a conservative one).
        """
        return -self.unfolding / (4 * np.pi * self.frequency_hz)

    @property
    def converged(self) -> np.ndarray:
        """Per point: whether the orbit converged, bool."""
        return np.array([s == "converged" for s in self.status])

    @property
    def harmonics(self) -> Mapping[str, np.ndarray]:
        """Per state and output: harmonic amplitudes (n_points, H+1), index 0 the mean."""
        a_s, a_o = _amplitudes(self.coefficients), _amplitudes(self.output_coefficients)
        d = {n: a_s[:, :, i] for i, n in enumerate(self.state_names)}
        d.update({n: a_o[:, :, i] for i, n in enumerate(self.outputs)})
        return MappingProxyType(d)

    @property
    def mean(self) -> Mapping[str, np.ndarray]:
        """Per state and output: the mean over the period (n_points,)."""
        return MappingProxyType({n: v[:, 0] for n, v in self.harmonics.items()})

    @property
    def equivalent_rms(self) -> Mapping[str, np.ndarray]:
        """Per state and output: ``sqrt(Σ_{h≥1} A_h²)`` (n_points,), as on a Branch."""
        return MappingProxyType(
            {n: np.sqrt(np.sum(v[:, 1:] ** 2, axis=1)) for n, v in self.harmonics.items()}
        )

    @property
    def peak(self) -> Mapping[str, np.ndarray]:
        """Per state and output: the largest ``|deviation|`` from the static value over the
        period (n_points,), in its unit."""
        if not self._peaks:
            ps = series_peak(self.coefficients, self.x_static)
            po = series_peak(self.output_coefficients, self.output_static)
            self._peaks.update({n: ps[:, i] for i, n in enumerate(self.state_names)})
            self._peaks.update({n: po[:, i] for i, n in enumerate(self.outputs)})
        return MappingProxyType(self._peaks)

    def evaluate(self, i: int, t, names=None) -> np.ndarray:
        """States and outputs of orbit ``i`` at times ``t`` (s; t = 0 the turning point),
        shape (n_t, n_names), default every state."""
        i = int(range(len(self))[i])
        names = list(self.state_names) if names is None else [names] if isinstance(
            names, str) else list(names)  # fmt: skip
        t = np.atleast_1d(np.asarray(t, float))
        h = np.arange(1, self.n_harmonics + 1)
        ph = 2 * np.pi * self.frequency_hz[i] * np.outer(t, h)
        G = np.concatenate([np.ones((t.size, 1)), np.empty((t.size, 2 * h.size))], axis=1)
        G[:, 1::2], G[:, 2::2] = np.cos(ph), np.sin(ph)
        cols = []
        for n in names:
            self.unit_of(n)
            src = self.coefficients if n in self.state_names else self.output_coefficients
            k = (self.state_names if n in self.state_names else self.outputs).index(n)
            cols.append(G @ src[i, :, k])
        return np.column_stack(cols)

    # --- protocol -----------------------------------------------------------------------------
    def to_xarray(self):
        """Frequency, energy, checks, and every state and output's peak, mean, equivalent
        RMS and harmonic amplitudes over ``point`` (with ``amplitude`` as coordinate)."""
        import xarray as xr

        amp, pk = self.harmonics, self.peak
        data: dict[str, Any] = {
            "frequency_hz": ("point", self.frequency_hz, {"units": "Hz"}),
            "energy": ("point", self.energy, {"units": "J"}),
            "energy_variation": ("point", self.energy_variation, {"units": "-"}),
            "unfolding": ("point", self.unfolding, {"units": "1/s"}),
            "damping_ratio": ("point", self.damping_ratio, {"units": "-"}),
            "residual": ("point", self.residual, {"units": "-"}),
            "converged": ("point", self.converged.astype(np.int8), {"units": "-"}),
        }
        for n in self.names:
            u = self.unit_of(n)
            key = f"state.{n}" if n in self.state_names else n
            data[f"{key}.peak"] = ("point", pk[n], {"units": u})
            data[f"{key}.mean"] = ("point", amp[n][:, 0], {"units": u})
            data[f"{key}.equivalent_rms"] = ("point", self.equivalent_rms[n], {"units": u})
            data[f"{key}.harmonics"] = (("point", "harmonic"), amp[n], {"units": u})
        return xr.Dataset(
            data,
            coords={
                "point": ("point", np.arange(len(self)), {"units": "-"}),
                "amplitude": (
                    "point",
                    self.amplitude,
                    {"units": self.leading_unit, "long_name": self.leading_dof},
                ),
                "harmonic": ("harmonic", np.arange(self.n_harmonics + 1), {"units": "-"}),
            },  # fmt: skip
            attrs={
                "model": self.model_name,
                "mode_index": self.mode,  # not "mode": the scipy netCDF writer owns that name
                "leading_dof": self.leading_dof,
                "linear_frequency_hz": self.linear_frequency_hz,
                "harmonics": self.n_harmonics,
                "termination": self.termination,
                "speed_m_s": self.speed,
            },  # fmt: skip
        )

    def summary(self) -> dict:
        """Scalars: the mode, its linear frequency, the amplitude and frequency ranges, the
        checks (residual, energy variation, unfolding damping) and the bifurcations."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "method": self.method,
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "mode": self.mode,
            "leading_dof": self.leading_dof,
            "linear_frequency_hz": self.linear_frequency_hz,
            "amplitude_range": [float(self.amplitude[0]), float(self.amplitude[-1])],
            "frequency_range_hz": [
                float(self.frequency_hz.min()),
                float(self.frequency_hz.max()),
            ],  # fmt: skip
            "points": len(self),
            "harmonics": self.n_harmonics,
            "termination": self.termination,
            "max_residual": float(self.residual.max()),
            "max_energy_variation": float(self.energy_variation.max()),
            "max_abs_unfolding_1_s": float(np.abs(self.unfolding).max()),
            "damped": self.damped,
            "bifurcations": [{"kind": k, "value": v} for k, v in self.bifurcations],
        }

    def plot(self, outputs=None, ax=None):
        """The backbone: orbit frequency (Hz) against the leading DOF's amplitude, or against
        the peak of each named state or output; the linear frequency dashed. Returns the
        Figure."""
        from ridelab.plot.backbone import plot_backbone

        names = [] if outputs is None else [outputs] if isinstance(outputs, str) else list(
            outputs)  # fmt: skip
        for n in names:
            self.unit_of(n)
        return plot_backbone(self, names, ax=ax)
