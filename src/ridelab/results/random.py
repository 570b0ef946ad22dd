"""Results of the random-vibration analyses: random response and equivalent linearization."""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ridelab.results.base import Result, check_output_names, frozen_array

if TYPE_CHECKING:
    from ridelab.model.assembly import LinearSystem
    from ridelab.model.elements.base import GaussianStats, Linearization
    from ridelab.model.vehicle import VehicleModel

__all__ = [
    "RandomResponse",
    "EquivalentLinearization",
    "DEFAULT_WEIGHTING",
    "DEFAULT_BAND",
    "covariance_from_pseudo",
    "variance_from_pseudo",
]

#: the ISO 2631-1 weighting applied by :attr:`RandomResponse.weighted_rms` and its band, Hz
DEFAULT_WEIGHTING = "Wk"
DEFAULT_BAND = (0.5, 80.0)

def trapezoid_weights(f: np.ndarray) -> np.ndarray:
    """Weights of the trapezoidal rule on the grid ``f`` (Hz)."""
    w = np.zeros(f.size)
    if f.size > 1:
        d = np.diff(f)
        w[:-1] += 0.5 * d
        w[1:] += 0.5 * d
    return w


def variance_from_pseudo(Y: np.ndarray, f: np.ndarray) -> np.ndarray:
    """The diagonal of :func:`covariance_from_pseudo`: ``∫ Σ_k |ỹ_k|² df``, shape (n,)."""
    return trapezoid_weights(f) @ (Y.real**2 + Y.imag**2).sum(axis=1)


def covariance_from_pseudo(Y: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``∫ Re G df`` by the trapezoidal rule on ``f`` (Hz) of the pseudo-responses ``Y``
    (shape (n_f, m, n); ``G = Σ_k ỹ_k ỹ_kᴴ``): two real matrix products."""
    nf, m, n = Y.shape
    Z = (Y * np.sqrt(trapezoid_weights(f))[:, None, None]).reshape(nf * m, n)
    re, im = Z.real, Z.imag
    C = re.T @ re + im.T @ im
    return 0.5 * (C + C.T)


#: coefficient groups of a Linearization (convergence checks and summaries)
GROUPS = ("k", "c", "f0", "kz", "rate_d", "rate_v", "rate_z")


@dataclass(frozen=True, eq=False)
class RandomResponse(Result):
    """Stationary random response of a linear(ized) vehicle on a spectral road.

    Attributes
    ----------
    f : ndarray, shape (n_f,)
        Frequencies, Hz.
    outputs : tuple of str
        Output names, deviations from static equilibrium.
    units : dict of str to str
        SI unit of each output.
    pseudo : ndarray, complex, shape (n_f, m, n_out)
        Pseudo-responses ``ỹ_k(f)`` of the outputs to the ``m`` pseudo-excitations (unit/√Hz):
        the one-sided cross-PSD is ``G(f) = Σ_k ỹ_k ỹ_kᴴ`` (:attr:`psd_matrix`).
    variance : ndarray, shape (n_out,)
        Output variances about the mean (unit²): trapezoidal ``∫ G df`` over ``f`` for
        ``method="pem"``, the Lyapunov solution (the whole frequency axis) for
        ``method="lyapunov"``.
    output_covariance : ndarray, shape (n_out, n_out), or None
        Output covariance when the method gives it directly (Lyapunov); otherwise
        :attr:`output_cov` integrates :attr:`pseudo` on first use.
    state_names : tuple of str
        ``q`` (m, rad), ``q̇`` (``<dof>_dot``) and internal states of the linear system, named
        as the assembled system names them (:attr:`ridelab.model.LinearSystem.x_names`).
    state_covariance : ndarray, shape (n_x, n_x), or None
        Stationary covariance of the states when the method gives it directly (Lyapunov);
        otherwise :attr:`state_cov` integrates ``state_pseudo`` on first use.
        Stationary covariance of the states.
    method : str
        ``"pem"`` or ``"lyapunov"``.
    solver : str
        PEM solver used (``"modal"``, ``"solve"``, ``"loop"``) or ``"lyapunov"``.
    speed : float
        Vehicle speed, m/s.
    static_loads : dict of str to float
        Static tyre load of each dynamic-tyre-load output, N.
    kinds : dict of str to str
        Output kind of each output.
    model_name : str
        Model name.
    info : dict
        Method details (Padé order, filter description, road repr).
    state_pseudo : ndarray, complex, shape (n_f, m, n_x), callable, or None
        Pseudo-responses of the states (PEM), from which :attr:`state_cov` is integrated, or
        a function returning them (formed on first use: most results never need them).
    output_mean : ndarray, shape (n_out,)
        Mean of each output (deviation from static equilibrium), output unit: zero for a
        linear system on a zero-mean road; the mean response of asymmetric elements for an
        equivalent linearization.
    """

    f: np.ndarray
    outputs: tuple[str, ...]
    units: dict[str, str]
    pseudo: np.ndarray
    variance: np.ndarray
    output_covariance: np.ndarray | None
    state_names: tuple[str, ...]
    state_covariance: np.ndarray | None
    method: str
    solver: str
    speed: float
    static_loads: dict[str, float] = field(default_factory=dict)
    kinds: dict[str, str] = field(default_factory=dict)
    model_name: str = ""
    info: dict = field(default_factory=dict)
    output_mean: np.ndarray | None = None
    state_pseudo: np.ndarray | Callable[[], np.ndarray] | None = field(default=None, repr=False)
    analysis: ClassVar[str] = "random_response"

    def __post_init__(self) -> None:
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "f", frozen_array(self.f))
        object.__setattr__(self, "pseudo", frozen_array(self.pseudo, complex))
        object.__setattr__(self, "variance", frozen_array(self.variance))
        mean = np.zeros(len(self.outputs)) if self.output_mean is None else self.output_mean
        object.__setattr__(self, "output_mean", frozen_array(mean))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    def _index(self, name: str) -> int:
        if name not in self.outputs:
            from ridelab.errors import UnknownOutputError

            raise UnknownOutputError(
                f"output {name!r} not in this result (outputs: {', '.join(self.outputs)})"
            )
        return self.outputs.index(name)

    @functools.cached_property
    def psd(self) -> dict[str, np.ndarray]:
        """One-sided auto-PSD per Hz of every output, unit²/Hz (read-only arrays)."""
        y = self.pseudo
        d = np.ascontiguousarray((y.real**2 + y.imag**2).sum(axis=1).T)
        d.flags.writeable = False
        return {o: d[i] for i, o in enumerate(self.outputs)}

    @functools.cached_property
    def output_cov(self) -> np.ndarray:
        """Output covariance matrix (unit_i·unit_j), from the same source as
        :attr:`variance`."""
        if self.output_covariance is not None:
            C = np.array(self.output_covariance, dtype=float)
        else:
            C = covariance_from_pseudo(self.pseudo, self.f)
        C.flags.writeable = False
        return C

    @functools.cached_property
    def state_cov(self) -> np.ndarray:
        """Stationary covariance of the states (:attr:`state_names`), state units²."""
        if self.state_covariance is not None:
            C = np.array(self.state_covariance, dtype=float)
        elif self.state_pseudo is not None:
            sp = self.state_pseudo() if callable(self.state_pseudo) else self.state_pseudo
            C = covariance_from_pseudo(sp, self.f)
        else:  # an AttributeError (None has no shape) before, now one that says why
            raise AttributeError("state_cov: the result has neither state_covariance nor "
                                 "state_pseudo")
        C.flags.writeable = False
        return C

    @functools.cached_property
    def psd_matrix(self) -> np.ndarray:
        """One-sided cross-PSD ``G_ij(f) = E[Y_i Y_j*]`` per Hz (unit_i·unit_j/Hz), shape
        (n_f, n_out, n_out), frequency first; the auto-PSDs are its real diagonal (computed
        on first use from :attr:`pseudo`)."""
        G = np.einsum("fmi,fmj->fij", self.pseudo, np.conj(self.pseudo))
        G.flags.writeable = False
        return G

    def cross_psd(self, a: str, b: str) -> np.ndarray:
        """One-sided cross-PSD ``G_ab(f) = E[Y_a Y_b*]`` per Hz (complex)."""
        y = self.pseudo
        return (y[:, :, self._index(a)] * np.conj(y[:, :, self._index(b)])).sum(axis=1)

    @property
    def std(self) -> dict[str, float]:
        """Standard deviation of every output (square root of :attr:`variance`), output unit."""
        pairs = zip(self.outputs, self.variance, strict=True)
        return {o: float(np.sqrt(max(v, 0.0))) for o, v in pairs}

    @property
    def mean(self) -> dict[str, float]:
        """Mean of every output, output unit (:attr:`output_mean`)."""
        assert self.output_mean is not None  # __post_init__ fills it in
        return dict(zip(self.outputs, self.output_mean.tolist(), strict=True))

    @property
    def rms(self) -> dict[str, float]:
        """RMS of every output, ``sqrt(mean² + std²)``, output unit (the standard deviation
        for zero-mean responses)."""
        std = self.std
        return {o: float(np.hypot(m, std[o])) for o, m in self.mean.items()}

    def weighted(
        self, weighting="Wk", band: tuple[float, float] | None = DEFAULT_BAND
    ) -> dict[str, float]:
        """Frequency-weighted RMS of the translational accelerations (m/s² outputs).

        Parameters
        ----------
        weighting : str, Weighting or None
            As in :func:`ridelab.comfort.weighted_rms_from_psd`: ``"Wk"`` (ISO 2631-1
            vertical), ``"asymptotic"`` (seed 000 eq. 29), ``None`` (unweighted band RMS) …
        band : (float, float) or None
            Integration band, Hz (default 0.5–80 Hz; only the part covered by ``f`` counts).

        Returns
        -------
        dict of str to float
            a_w in m/s², ``[∫ |W(f)|² G(f) df]^{1/2}`` on the grid ``f``.
        """
        from ridelab.comfort import weighted_rms_from_psd

        out = {}
        psd = self.psd
        for o in self.outputs:
            if self.kinds.get(o) == "acceleration" and self.units.get(o) == "m/s^2":
                out[o] = float(weighted_rms_from_psd(self.f, psd[o], weighting, band=band))
        return out

    @property
    def weighted_rms(self) -> dict[str, float]:
        """ISO 2631-1 Wk-weighted RMS a_w (0.5–80 Hz) of every m/s² acceleration output, m/s².

        Vertical accelerations only (pitch acceleration, rad/s², has no Wk weighting); use
        :meth:`weighted` for another weighting or band (seed 000 uses ``"asymptotic"``).
        Empty, with a warning, when the frequency grid does not overlap the band (no a_w can
        be computed from it).
        """
        lo, hi = DEFAULT_BAND
        f = np.asarray(self.f, float)
        if f.size == 0 or f[-1] <= lo or f[0] >= hi:
            if any(self.kinds.get(o) == "acceleration" for o in self.outputs):
                warnings.warn(
                    f"weighted_rms: the frequency grid [{f[0]:g}, {f[-1]:g}] Hz does not "
                    f"overlap the ISO 2631-1 band {lo:g}–{hi:g} Hz; no a_w is reported",
                    RuntimeWarning,
                    stacklevel=2,
                )
            return {}
        return self.weighted(DEFAULT_WEIGHTING, DEFAULT_BAND)

    @property
    def weighted_rms_rotational(self) -> dict[str, float]:
        """ISO 2631-1 We-weighted RMS (0.5–80 Hz) of every rad/s² acceleration output (roll
        and pitch accelerations), rad/s², without the axis multiplying factors
        (:meth:`seat_comfort` applies them)."""
        from ridelab.comfort import weighted_rms_from_psd

        lo, hi = DEFAULT_BAND
        f = np.asarray(self.f, float)
        if f.size == 0 or f[-1] <= lo or f[0] >= hi:
            return {}
        psd = self.psd
        return {
            o: float(weighted_rms_from_psd(self.f, psd[o], "We", band=DEFAULT_BAND))
            for o in self.outputs
            if self.kinds.get(o) == "acceleration" and self.units.get(o) == "rad/s^2"
        }

    def seat_comfort(self, axes=None, *, band: tuple[float, float] | None = DEFAULT_BAND):
        """ISO 2631-1 seat comfort over the axes the response has (vertical Wk, roll and
        pitch We with their multiplying factors, the vibration total value):
        :func:`ridelab.comfort.seat_comfort`, which documents ``axes`` and the result.

        Parameters
        ----------
        axes : mapping of str to str, optional
            Output of each axis (``{"z": "body_acc_seat", "rx": "roll_acc", …}``).
        band : (float, float) or None
            Integration band, Hz.
        """
        from ridelab.comfort import seat_comfort

        return seat_comfort(self, axes, band=band)

    def peak_frequencies(
        self, name: str, *, prominence: float = 1e-3, band: tuple[float, float] | None = None
    ) -> np.ndarray:
        """Frequencies of the local maxima of an auto-PSD, Hz, ascending.

        Each maximum is refined by a parabola through the three grid points around it (in
        log PSD). Maxima whose prominence is below ``prominence`` × the largest PSD value are
        dropped; ``band`` (Hz) restricts the search.
        """
        from scipy.signal import find_peaks

        g = self.psd[name]
        f = self.f
        sel = np.ones(f.size, bool) if band is None else (f >= band[0]) & (f <= band[1])
        idx_all = np.flatnonzero(sel)
        if idx_all.size < 3:
            return np.zeros(0)
        gs = g[idx_all]
        peaks, _ = find_peaks(gs, prominence=prominence * float(gs.max()))
        out = []
        for p in peaks:
            i = idx_all[p]
            if 0 < i < f.size - 1 and np.all(g[i - 1 : i + 2] > 0):
                y = np.log(g[i - 1 : i + 2])
                x = f[i - 1 : i + 2] - f[i]
                a, b, _ = np.polyfit(x, y, 2)
                out.append(f[i] - b / (2 * a) if a < 0 else f[i])
            else:
                out.append(f[i])
        return np.asarray(out, float)

    @property
    def peak_frequency(self) -> dict[str, float]:
        """Frequency of the global maximum of every auto-PSD, Hz."""
        res = {}
        for o, g in self.psd.items():
            pk = self.peak_frequencies(o, prominence=0.0)
            if pk.size:
                vals = np.interp(pk, self.f, g)
                res[o] = float(pk[np.argmax(vals)])
            else:
                res[o] = float(self.f[np.argmax(g)])
        return res

    @property
    def dtl_ratio(self) -> dict[str, float]:
        """Standard deviation of the dynamic tyre load over the static load for each
        dynamic-tyre-load output, -."""
        std = self.std
        return {o: std[o] / load for o, load in self.static_loads.items() if load > 0}

    @property
    def liftoff_probability(self) -> dict[str, float]:
        """Gaussian probability that each tyre's load falls below zero (dynamic load below
        −(static load + mean dynamic load)), -."""
        from ridelab.comfort import liftoff_probability

        std, mean = self.std, self.mean
        return {
            o: float(liftoff_probability(std[o], load + mean[o]))
            for o, load in self.static_loads.items()
            if load > 0
        }

    def state_std(self) -> dict[str, float]:
        """Standard deviation of every state, state unit."""
        d = np.sqrt(np.clip(np.diag(self.state_cov), 0.0, None))
        return dict(zip(self.state_names, d.tolist(), strict=True))

    def to_xarray(self):
        """Auto-PSDs over ``f`` (Hz), one variable per output (unit²/Hz); the cross-PSD matrix
        is :attr:`psd_matrix`, the scalars are in :meth:`summary`."""
        import xarray as xr

        psd = self.psd
        return xr.Dataset(
            {o: ("f", psd[o], {"units": f"({self.units.get(o, '')})^2/Hz"}) for o in self.outputs},
            coords={"f": ("f", self.f, {"units": "Hz"})},
            attrs={"model": self.model_name, "method": self.method, "speed_m_s": self.speed},
        )

    def cross_psd_xarray(self):
        """The cross-PSD matrix as an ``xarray.DataArray`` with dims (f, output, output2)."""
        import xarray as xr

        return xr.DataArray(
            self.psd_matrix,
            dims=("f", "output", "output2"),
            coords={"f": self.f, "output": list(self.outputs), "output2": list(self.outputs)},
            attrs={
                "units": "output_unit*output2_unit/Hz (one-sided)",
                "method": self.method,
                "speed_m_s": self.speed,
                "model": self.model_name,
            },
            name="psd",
        )

    def summary(self) -> dict:
        """Every scalar result, JSON-friendly."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "method": self.method,
            "solver": self.solver,
            "speed_m_s": self.speed,
            "outputs": list(self.outputs),
            "f_range_hz": [float(self.f[0]), float(self.f[-1])],
            "n_frequencies": int(self.f.size),
            "units": dict(self.units),
            "mean": self.mean,
            "std": self.std,
            "rms": self.rms,
            "weighted_rms_m_s2": self.weighted_rms,
            "peak_frequency_hz": self.peak_frequency,
            "dtl_ratio": self.dtl_ratio,
            "liftoff_probability": self.liftoff_probability,
            "info": {
                k: (v if isinstance(v, int | float | str) else repr(v))
                for k, v in self.info.items()
            },
        }

    def plot(self, outputs: Sequence[str] | None = None, ax=None):
        """Auto-PSDs, one panel per output; returns the Figure."""
        from ridelab.plot.psd import plot_psd

        return plot_psd(self, check_output_names(self, outputs), ax=ax)


@dataclass(frozen=True, eq=False)
class EquivalentLinearization(Result):
    """Result of :func:`equivalent_linearization`.

    Attributes
    ----------
    converged : bool
        Whether the coefficient change fell below ``tol``.
    iterations : int
        Number of PEM solves.
    epsilon : float
        Final relative coefficient change (seed 000 eq 26), -.
    tol : float
        Requested tolerance, -.
    history : tuple of dict
        One entry per iteration: ``iteration``, ``epsilon``, ``relaxation`` and every
        nonlinear element's coefficients (``<element>.k`` N/m, ``.c`` N·s/m, ``.f0`` N,
        ``.rate_v`` -, ``.rate_z`` 1/s …), its deflection std ``<element>.sigma_d`` (m) and the
        RMS of the outputs (``rms.<output>``).
    response : RandomResponse
        Random response of the equivalent linear system (the last iterate).
    coefficients : dict of str to Linearization
        Equivalent-linear coefficients of every element used by ``response``.
    system : LinearSystem
        The equivalent linear system (the "linearized model").
    element_stats : dict of str to GaussianStats
        Means and covariances of each nonlinear element's ``(δ, δ̇, z…)`` (δ absolute, m).
    model : VehicleModel
        The nonlinear model.
    message : str
        Human-readable status.
    nonlinearity : mapping of str to float
        Per nonlinear element, the share of its force and state-rate variance the equivalent
        linear law leaves unexplained (``1 − R²``, -): large values (> 0.1 warns) mean the
        Gaussian closure may be inaccurate.
    check : mapping or None
        The verification asked for with ``check=`` (e.g.
        :func:`ridelab.crosscheck.monte_carlo_check`: ensemble size, duration, step, and per
        output the equivalent-linear and ensemble mean, std, RMS, the RMS interval, the relative
        RMS difference and whether the interval holds the equivalent-linear RMS).
    """

    converged: bool
    iterations: int
    epsilon: float
    tol: float
    history: tuple[dict, ...]
    response: RandomResponse
    coefficients: dict[str, Linearization]
    system: LinearSystem
    element_stats: dict[str, GaussianStats]
    model: VehicleModel
    message: str = ""
    nonlinearity: Mapping[str, float] = field(default_factory=dict)
    check: Mapping | None = None
    analysis: ClassVar[str] = "equivalent_linearization"

    @property
    def outputs(self) -> tuple[str, ...]:  # type: ignore[override]
        """Output names of :attr:`response`."""
        return self.response.outputs

    @property
    def units(self) -> Mapping[str, str]:  # type: ignore[override]
        """Units of the outputs."""
        return self.response.units

    @property
    def rms(self) -> dict[str, float]:
        """RMS of the outputs of the equivalent linear system (``response.rms``)."""
        return self.response.rms

    @property
    def mean(self) -> dict[str, float]:
        """Mean of every output (``response.mean``), output unit."""
        return self.response.mean

    @property
    def std(self) -> dict[str, float]:
        """Standard deviation of every output (``response.std``), output unit."""
        return self.response.std

    def to_xarray(self):
        """The response PSDs (:meth:`RandomResponse.to_xarray`); the convergence history is
        :meth:`history_dataframe`."""
        ds = self.response.to_xarray()
        ds.attrs.update(converged=int(self.converged), iterations=self.iterations)
        return ds

    def history_dataframe(self):
        """The convergence history, one row per iteration (pandas)."""
        import pandas as pd

        return pd.DataFrame(list(self.history)).set_index("iteration")

    def plot(self, outputs=None, ax=None):
        """PSDs of the equivalent linear response; returns the Figure."""
        return self.response.plot(outputs, ax=ax)

    def summary(self) -> dict:
        """JSON-friendly summary: status, iterations and the response summary."""
        return {
            **self.response.summary(),
            "analysis": self.analysis,
            "converged": self.converged,
            "iterations": self.iterations,
            "epsilon": self.epsilon,
            "tol": self.tol,
            "message": self.message,
            "nonlinearity": dict(self.nonlinearity),
            "check": self.check,
            "coefficients": {
                n: {g: np.asarray(getattr(lin, g)).tolist() for g in GROUPS}
                for n, lin in self.coefficients.items()
                if not self.model.element(n).is_linear
            },
        }
