"""Result of two-frequency harmonic balance: a quasi-periodic orbit (an invariant torus), and
the spectral peak finder that seeds it.

The state on the torus is ``X(θ₁, θ₂) = c₀ + Σ_j a_j cos(k_j·θ) + b_j sin(k_j·θ)`` with wave
vectors ``k_j = (k₁, k₂)`` (:attr:`QuasiPeriodicOrbit.wave_numbers`, one of each ``±k``,
``(0, 0)`` first); the time response is ``x(t) = X(ω₁t, ω₂t)``: the line ``k`` sits at the
combination frequency ``|k₁f₁ + k₂f₂|``. Coefficient rows are ``c₀, a_1, b_1, a_2, b_2, …``
as in :class:`~ridelab.results.PeriodicOrbit`. States are absolute (gravity included);
outputs are deviations from the static equilibrium except absolute contact forces.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ridelab.results.base import Result, frozen_array
from ridelab.results.orbit import _Named

__all__ = ["QuasiPeriodicOrbit", "off_harmonic_peak", "second_frequency"]


def off_harmonic_peak(t, x, frequency_hz: float, *, guard: int = 3):
    """The largest spectral peak of a record away from the multiples of a forcing frequency.

    Hann window, :func:`numpy.fft.rfft`; the bins within ``guard`` bins of ``h·f`` (h = 0, 1,
    …) are masked; the peak is refined by a parabola through the log magnitudes of its three
    bins.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniform sample times, s.
    x : array_like, shape (n,)
        The record, any unit.
    frequency_hz : float
        Forcing frequency f, Hz.
    guard : int
        Masked bins each side of a harmonic of f, -.

    Returns
    -------
    (float, float, float)
        The peak frequency (Hz), its amplitude (the record's unit; the windowed line
        amplitude) and the bin width ``1/(n·Δt)`` (Hz). The amplitude is 0 and the frequency
        NaN when nothing lies off the harmonics.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    dt = float(t[1] - t[0])
    w = np.hanning(x.size)
    S = np.abs(np.fft.rfft((x - x.mean()) * w)) * 2.0 / w.sum()
    fr = np.fft.rfftfreq(x.size, dt)
    df = float(fr[1])
    h = np.round(fr / frequency_hz)
    mask = np.abs(fr - h * frequency_hz) > guard * df
    mask[:2] = False
    if not np.any(mask) or not np.any(S[mask] > 0):
        return float("nan"), 0.0, df
    i = int(np.flatnonzero(mask)[np.argmax(S[mask])])
    f_peak = float(fr[i])
    if 0 < i < S.size - 1 and np.all(S[i - 1 : i + 2] > 0):
        a, b, c = np.log(S[i - 1 : i + 2])
        den = a - 2 * b + c
        if den < 0:
            f_peak += df * 0.5 * (a - c) / den
    return f_peak, float(S[i]), df


def second_frequency(t, X, frequency_hz: float) -> tuple[float, float, float, int]:
    """The second base frequency of a quasi-periodic record: :func:`off_harmonic_peak` of
    every column of ``X``, the one whose peak is the largest relative to its standard
    deviation.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniform sample times, s.
    X : array_like, shape (n, k)
        The record (states in their units).
    frequency_hz : float
        Forcing frequency f, Hz.

    Returns
    -------
    (float, float, float, int)
        The peak frequency (Hz; NaN if no column has a line off the harmonics), its amplitude
        over that column's standard deviation (-), the bin width (Hz) and the column.
    """
    X = np.asarray(X, float)
    scale = np.maximum(X.std(axis=0), 1e-300)
    peaks = [off_harmonic_peak(t, X[:, i], frequency_hz) for i in range(X.shape[1])]
    best = int(np.argmax([p[1] / scale[i] for i, p in enumerate(peaks)]))
    f, a, df = peaks[best]
    return f, a / scale[best], df, best


@dataclass(frozen=True, eq=False)
class QuasiPeriodicOrbit(_Named, Result):
    """A quasi-periodic response: the invariant torus of two-frequency harmonic balance
    (:func:`ridelab.nonlinear.quasi_periodic`).

    Attributes
    ----------
    frequencies_hz : tuple of float
        The base frequencies ``(f₁, f₂)``, Hz: the forcing one and the self-excited one
        (solved for).
    harmonics : tuple of int
        ``(H₁, H₂)``.
    truncation : str
        ``"box"`` (``|k₁| <= H₁, |k₂| <= H₂``) or ``"diamond"``
        (``|k₁|/H₁ + |k₂|/H₂ <= 1``).
    n_time : tuple of int
        The AFT torus grid ``(N₁, N₂)``.
    wave_numbers : ndarray of int, shape (n_k, 2)
        ``(k₁, k₂)`` of each coefficient pair (module docstring).
    state_names, state_units : tuple of str
    coefficients : ndarray, shape (2·n_k − 1, n_x)
        State coefficients, state units.
    outputs : tuple of str
    units : mapping of str to str
    output_coefficients : ndarray, shape (2·n_k − 1, n_out)
        Output coefficients, output units.
    residual : float
        Newton's relative residual ``‖R‖ / ‖(ω₁D₁ + ω₂D₂)C‖``, -.
    defect : float
        The ODE defect of the truncated series on a finer grid (RMS of ``Ẋ − f(X)`` over the
        RMS of ``Ẋ``, the largest over the states), -: the truncation error; it falls as the
        harmonics grow.
    converged : bool
    iterations : int
    phase_state : int
        The state whose ``(0, 1)`` sine coefficient is zero (the phase condition).
    spectral_estimate_hz : float
        The first guess of ``f₂``: the off-harmonic spectral peak of the time-domain run, Hz.
    method : str
    model_name : str
    speed : float
        Vehicle speed, m/s.
    excitation : str
    context : object
        What the solver keeps for further analyses (the model, the excitation, the speed:
        :class:`ridelab.nonlinear.quasi_periodic.TorusContext`); None for a hand-made orbit.
    """

    frequencies_hz: tuple[float, float]
    harmonics: tuple[int, int]
    truncation: str
    n_time: tuple[int, int]
    wave_numbers: np.ndarray
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    coefficients: np.ndarray
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    output_coefficients: np.ndarray
    residual: float
    defect: float
    converged: bool
    iterations: int
    phase_state: int = 0
    spectral_estimate_hz: float = float("nan")
    method: str = "harmonic-balance-2d"
    model_name: str = ""
    speed: float = 0.0
    excitation: str = ""
    context: Any = field(default=None, repr=False, compare=False)
    analysis: ClassVar[str] = "quasi_periodic"

    def __post_init__(self) -> None:
        object.__setattr__(self, "frequencies_hz", tuple(float(v) for v in self.frequencies_hz))
        object.__setattr__(self, "harmonics", tuple(int(v) for v in self.harmonics))
        object.__setattr__(self, "n_time", tuple(int(v) for v in self.n_time))
        object.__setattr__(self, "wave_numbers", frozen_array(self.wave_numbers, int))
        for name in ("coefficients", "output_coefficients"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    # --- derived quantities -----------------------------------------------------------------
    @property
    def frequency_hz(self) -> float:
        """The forcing frequency f₁, Hz."""
        return self.frequencies_hz[0]

    @property
    def second_frequency_hz(self) -> float:
        """The self-excited frequency f₂, Hz."""
        return self.frequencies_hz[1]

    @property
    def line_frequencies_hz(self) -> np.ndarray:
        """The combination frequency ``|k₁f₁ + k₂f₂|`` of each wave vector, Hz (n_k,)."""
        f1, f2 = self.frequencies_hz
        return np.abs(self.wave_numbers[:, 0] * f1 + self.wave_numbers[:, 1] * f2)

    def _coeffs(self, name: str) -> np.ndarray:
        kind, i = self._column(name)
        return (self.coefficients if kind == "state" else self.output_coefficients)[:, i]

    def line_amplitudes(self, name: str) -> np.ndarray:
        """Amplitude of each wave vector's line (n_k,): index 0 the mean (signed), then
        ``sqrt(a_j² + b_j²)``, the unit of ``name``."""
        C = self._coeffs(name)
        return np.concatenate([C[:1], np.hypot(C[1::2], C[2::2])])

    @property
    def amplitudes(self) -> Mapping[str, np.ndarray]:
        """Per state and output: the line amplitudes on the ``(k₁, k₂)`` grid, shape
        (2H₁+1, 2H₂+1), entry ``[k₁ + H₁, k₂ + H₂]``; the mean at the centre; each line is
        stored once, at its ``k`` of :attr:`wave_numbers` (``k₁ >= 0``), its mirror ``−k``
        (the same real line) holds 0."""
        H1, H2 = self.harmonics
        k = self.wave_numbers
        out = {}
        for n in self.names:
            grid = np.zeros((2 * H1 + 1, 2 * H2 + 1))
            grid[k[:, 0] + H1, k[:, 1] + H2] = self.line_amplitudes(n)
            out[n] = grid
        return MappingProxyType(out)

    @property
    def mean(self) -> Mapping[str, float]:
        """Per state and output: the mean on the torus (the ``(0, 0)`` coefficient)."""
        return MappingProxyType({n: float(self._coeffs(n)[0]) for n in self.names})

    @property
    def equivalent_rms(self) -> Mapping[str, float]:
        """Per state and output: ``sqrt(Σ_{k≠0} A_k²)`` (seed 002 eq. 10 over every line)."""
        return MappingProxyType(
            {n: float(np.sqrt(np.sum(self.line_amplitudes(n)[1:] ** 2))) for n in self.names}
        )

    def phasors(self, name: str) -> np.ndarray:
        """Complex coefficients ``c_k = a_k − i·b_k`` (n_k,): ``x(t) = Re Σ c_k e^{i k·θ}``."""
        C = self._coeffs(name)
        return np.concatenate([[C[0] + 0j], C[1::2] - 1j * C[2::2]])

    def on_torus(self, theta1, theta2, names=None) -> np.ndarray:
        """The series at torus phases ``(θ₁, θ₂)`` (rad, broadcast to one shape (s,)): shape
        (s, len(names)); default every state."""
        names = self._names(names)
        t1, t2 = np.broadcast_arrays(np.atleast_1d(np.asarray(theta1, float)),
                                     np.atleast_1d(np.asarray(theta2, float)))  # fmt: skip
        t1, t2 = t1.ravel(), t2.ravel()
        k = self.wave_numbers[1:]
        ph = np.outer(t1, k[:, 0]) + np.outer(t2, k[:, 1])
        G = np.empty((t1.size, 2 * k.shape[0] + 1))
        G[:, 0], G[:, 1::2], G[:, 2::2] = 1.0, np.cos(ph), np.sin(ph)
        return G @ np.stack([self._coeffs(n) for n in names], axis=1)

    def evaluate(self, t, names=None) -> np.ndarray:
        """The time response ``x(t) = X(ω₁t, ω₂t)`` at times ``t`` (s): shape (len(t),
        len(names)); default every state (t = 0 is :attr:`x0`)."""
        t = np.atleast_1d(np.asarray(t, float))
        f1, f2 = self.frequencies_hz
        return self.on_torus(2 * np.pi * f1 * t, 2 * np.pi * f2 * t, names)

    @property
    def x0(self) -> np.ndarray:
        """The state at t = 0 (an ``initial_state`` for a time-domain run on the torus)."""
        return self.evaluate([0.0])[0]

    def distance(self, t, states, scale=None) -> np.ndarray:
        """Distance of states to the torus: at each time ``t_i`` (s) the smallest scaled
        distance ``min_θ₂ ‖(x_i − X(ω₁t_i, θ₂)) / scale‖`` over the torus curve of that
        forcing phase (a 720-point grid in ``θ₂`` refined by
        :func:`scipy.optimize.minimize_scalar`), -.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s (the forcing phase ``ω₁t`` of each state).
        states : array_like, shape (n, n_x)
            States in :attr:`state_names` order, state units.
        scale : array_like, shape (n_x,), optional
            Per-state scale (default 1 in each state's unit).

        Returns
        -------
        ndarray, shape (n,)
        """
        from scipy.optimize import minimize_scalar

        t = np.atleast_1d(np.asarray(t, float))
        X = np.atleast_2d(np.asarray(states, float))
        sc = np.ones(X.shape[1]) if scale is None else np.asarray(scale, float)
        w1 = 2 * np.pi * self.frequencies_hz[0]
        th = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
        out = np.empty(t.size)
        for i, (ti, xi) in enumerate(zip(t, X, strict=True)):
            Y = self.on_torus(np.full_like(th, w1 * ti), th)
            j = int(np.argmin(np.linalg.norm((Y - xi) / sc, axis=1)))

            def f(s, ti=ti, xi=xi):
                return float(np.linalg.norm((self.on_torus(w1 * ti, s)[0] - xi) / sc))

            r = minimize_scalar(f, bracket=(th[j] - 0.01, th[j], th[j] + 0.01))
            out[i] = min(float(r.fun), f(th[j]))
        return out

    def stability(self, **kwargs):
        """The transverse Lyapunov exponents of the torus
        (:func:`ridelab.nonlinear.torus_stability`; keywords passed on).

        Returns
        -------
        TorusStability

        Raises
        ------
        ParameterTypeError
            The orbit carries no model (``context`` is None: not made by
            :func:`ridelab.nonlinear.quasi_periodic`).
        """
        if self.context is None:
            from ridelab.errors import ParameterTypeError

            raise ParameterTypeError(
                "QuasiPeriodicOrbit.stability: this orbit carries no model (context = None); "
                "call rl.nonlinear.torus_stability(orbit, model=…)"
            )
        return self.context.stability(self, **kwargs)

    def _names(self, names) -> list[str]:
        if names is None:
            return list(self.state_names)
        names = [names] if isinstance(names, str) else list(names)
        for n in names:
            self._column(n)
        return names

    # --- protocol -----------------------------------------------------------------------------
    def to_xarray(self):
        """Line amplitudes on the ``(k1, k2)`` grid of every state (``state.<name>``) and
        output, the line frequencies."""
        import xarray as xr

        H1, H2 = self.harmonics
        amp = self.amplitudes
        k = self.wave_numbers
        lf = np.full((2 * H1 + 1, 2 * H2 + 1), np.nan)
        lf[k[:, 0] + H1, k[:, 1] + H2] = self.line_frequencies_hz
        data: dict[str, Any] = {"line_frequency_hz": (("k1", "k2"), lf, {"units": "Hz"})}
        for i, n in enumerate(self.state_names):
            data[f"state.{n}"] = (("k1", "k2"), amp[n], {"units": self.state_units[i]})
        for n in self.outputs:
            data[n] = (("k1", "k2"), amp[n], {"units": self.units.get(n, "")})
        return xr.Dataset(
            data,
            coords={"k1": ("k1", np.arange(-H1, H1 + 1), {"units": "-",
                                                          "long_name": "multiple of f1"}),
                    "k2": ("k2", np.arange(-H2, H2 + 1), {"units": "-",
                                                          "long_name": "multiple of f2"})},
            attrs={"model": self.model_name, "method": self.method, "speed_m_s": self.speed,
                   "frequency_hz": self.frequencies_hz[0],
                   "second_frequency_hz": self.frequencies_hz[1], "residual": self.residual,
                   "defect": self.defect, "truncation": self.truncation,
                   "excitation": self.excitation},
        )  # fmt: skip

    def summary(self) -> dict:
        """Scalars: the two frequencies, mean and equivalent RMS of every state and output,
        residual, defect."""
        return {
            **self._summary_head(),
            "regime": "quasi-periodic",
            "frequency_hz": self.frequencies_hz[0],
            "second_frequency_hz": self.frequencies_hz[1],
            "harmonics": list(self.harmonics),
            "truncation": self.truncation,
            "mean": dict(self.mean),
            "equivalent_rms": dict(self.equivalent_rms),
            "residual": self.residual,
            "defect": self.defect,
            "converged": self.converged,
            "iterations": self.iterations,
        }

    def plot(self, outputs=None, ax=None):
        """Per output (default every output): 20 forcing periods of the time response (left)
        and its line spectrum over the combination frequencies (right); returns the Figure."""
        from ridelab.plot._axes import panels

        names = self._names(list(self.outputs) if outputs is None else outputs)
        fig, axes = panels(2 * len(names), ax, ncol=2, width=4.5, height=2.4)
        f1, f2 = self.frequencies_hz
        t = np.linspace(0.0, 20.0 / f1, 2000)
        lf = self.line_frequencies_hz[1:]
        for i, name in enumerate(names):
            a_t, a_f = axes[2 * i], axes[2 * i + 1]
            unit = self.unit_of(name)
            a_t.plot(t, self.evaluate(t, [name])[:, 0], lw=0.8)
            a_t.set_xlabel("time t [s]")
            a_t.set_ylabel(f"{name}\n[{unit}]", fontsize=8)
            a_t.grid(True, alpha=0.3)
            amp = self.line_amplitudes(name)[1:]
            floor = 1e-8 * float(amp.max()) if amp.size and amp.max() > 0 else 1e-300
            keep = amp > floor
            a_f.vlines(lf[keep], floor, amp[keep], lw=1.2)
            a_f.plot(lf[keep], amp[keep], "o", ms=3)
            a_f.set_yscale("log")
            a_f.set_ylim(bottom=floor)
            a_f.set_xlabel("frequency |k1 f1 + k2 f2| [Hz]")
            a_f.set_ylabel(f"amplitude [{unit}]", fontsize=8)
            a_f.grid(True, alpha=0.3)
        fig.suptitle(
            f"{self.model_name}: quasi-periodic, f1 = {f1:.6g} Hz, f2 = {f2:.6g} Hz, "
            f"H = {self.harmonics}",
            fontsize=9,
        )
        return fig
