"""Random response of a linear(ized) vehicle on a spectral road: PEM and Lyapunov.

``random_response`` is the entry point; :class:`RandomResponse` is its frozen result.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ridelab.errors import EquilibriumError, ParameterError, ParameterTypeError, parameter_error
from ridelab.model.assembly import (
    Equilibrium,
    LinearSystem,
    linearize,
    static_equilibrium,
    wheel_offsets,
)
from ridelab.model.elements.base import Linearization
from ridelab.model.vehicle import VehicleModel
from ridelab.results import check_frequencies
from ridelab.road.inputs import input_spectral_matrix
from ridelab.road.spectral import SpectralRoad
from ridelab.spectral.pem import SOLVERS, pseudo_excitations, solve_resolvent

__all__ = ["RandomResponse", "random_response", "METHODS"]

METHODS = ("pem", "lyapunov")
#: the ISO 2631-1 weighting applied by :attr:`RandomResponse.weighted_rms` and its band, Hz
DEFAULT_WEIGHTING = "Wk"
DEFAULT_BAND = (0.5, 80.0)


def _check_speed(speed) -> float:
    if isinstance(speed, bool) or not isinstance(speed, int | float | np.integer | np.floating):
        raise ParameterTypeError(f"speed = {speed!r} ({type(speed).__name__}): expected m/s")
    if not np.isfinite(speed) or speed <= 0:
        raise parameter_error(
            "speed", speed, "must be finite and > 0 (m/s): a spectral road needs motion"
        )
    return float(speed)


def _check_outputs(model: VehicleModel, outputs) -> tuple[str, ...]:
    if outputs is None:
        return tuple(o.name for o in model.outputs if o.kind != "contact_force")
    if isinstance(outputs, str):
        outputs = [outputs]
    outputs = tuple(outputs)
    if not outputs:
        raise ParameterError("outputs = (): give at least one output name (or None for all)")
    for o in outputs:
        model.output(o)  # UnknownOutputError naming the available outputs
    if len(set(outputs)) != len(outputs):
        raise parameter_error("outputs", outputs, "must not repeat a name")
    return outputs


def check_stable(A: np.ndarray, model_name: str) -> None:
    """Raise :class:`EquilibriumError` unless every eigenvalue of ``A`` has Re λ < 0."""
    if A.shape[0] == 0:
        return
    lam = np.linalg.eigvals(A)
    tol = 1e-9 * max(1.0, float(np.abs(lam).max()))
    worst = lam[np.argmax(lam.real)]
    if worst.real > -tol:
        raise EquilibriumError(
            f"model {model_name!r}: the linear(ized) system about the static equilibrium is not "
            f"asymptotically stable (eigenvalue {worst:.4g} 1/s, Re λ must be < 0); a "
            "stationary random response does not exist — check damping and stiffness signs"
        )


def _trapezoid_weights(f: np.ndarray) -> np.ndarray:
    w = np.zeros(f.size)
    if f.size > 1:
        d = np.diff(f)
        w[:-1] += 0.5 * d
        w[1:] += 0.5 * d
    return w


@dataclass(frozen=True)
class PEMSolution:
    """Raw PEM solution: pseudo-responses of outputs and states (internal)."""

    Y: np.ndarray  # (n_f, n_y, m)
    X: np.ndarray  # (n_f, n_x, m)
    solver: str


def pem_solve(
    sys: LinearSystem,
    road: SpectralRoad,
    f: np.ndarray,
    speed: float,
    Cy: np.ndarray,
    Dy: np.ndarray,
    *,
    solver: str = "auto",
    coherence=None,
) -> PEMSolution:
    """Pseudo-responses ``ỹ_k(f)`` and ``x̃_k(f)`` of a linear system on a spectral road."""
    A, B = sys.state_space()
    model = sys.model
    offsets = wheel_offsets(model)
    tracks = np.array([r.track for r in model.road_inputs], int)
    if np.all(tracks == tracks[0]):
        # one track: S = G φ φ^H with φ_j = exp(−i2πf τ_j), rank one (seed 000 eq 21)
        g = road.temporal_psd(f, speed)
        tau = offsets / speed
        P = (np.sqrt(g)[:, None] * np.exp(-2j * np.pi * f[:, None] * tau[None, :]))[:, :, None]
    else:
        S = input_spectral_matrix(road, f, speed, offsets, tracks=tracks, coherence=coherence)
        P = pseudo_excitations(S)  # (n_f, n_r, m)
    w = 2 * np.pi * f
    UP = np.concatenate([P, 1j * w[:, None, None] * P], axis=1)  # u = [r; ṙ]
    E = np.matmul(B, UP)
    X, used = solve_resolvent(A, E, f, solver=solver)
    Y = np.matmul(Cy, X) + np.matmul(Dy, UP)
    return PEMSolution(Y=Y, X=X, solver=used)


def spectra_from_pseudo(Y: np.ndarray) -> np.ndarray:
    """``G[f, i, j] = Σ_k ỹ_ik ỹ_jk*`` (one-sided cross-PSD, per Hz)."""
    return np.matmul(Y, np.conj(np.swapaxes(Y, 1, 2)))


def covariance_from_pseudo(Y: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``∫ Re G df`` by the trapezoidal rule on ``f`` (Hz), one real matrix product."""
    nf, n, m = Y.shape
    w = np.sqrt(_trapezoid_weights(f))
    Z = np.transpose(Y * w[:, None, None], (1, 0, 2)).reshape(n, nf * m)
    R = np.concatenate([Z.real, Z.imag], axis=1)
    C = R @ R.T
    return 0.5 * (C + C.T)


@dataclass(frozen=True)
class RandomResponse:
    """Stationary random response of a linear(ized) vehicle on a spectral road.

    Attributes
    ----------
    f : ndarray, shape (n_f,)
        Frequencies, Hz.
    outputs : tuple of str
        Output names (DESIGN §5), deviations from static equilibrium.
    units : dict of str to str
        SI unit of each output.
    psd_matrix : ndarray, complex, shape (n_f, n_out, n_out)
        One-sided cross-PSD ``G_ij(f) = E[Y_i Y_j*]`` per Hz (unit_i·unit_j/Hz), frequency first;
        the auto-PSDs are its real diagonal.
    variance : ndarray, shape (n_out,)
        Output variances (unit²): trapezoidal ``∫ G df`` over ``f`` for ``method="pem"``, the
        Lyapunov solution (the whole frequency axis) for ``method="lyapunov"``.
    output_cov : ndarray, shape (n_out, n_out)
        Output covariance matrix, same source as ``variance``.
    state_names : tuple of str
        ``q`` (m, rad), ``q̇`` (``d/dt <dof>``) and internal states of the linear system.
    state_cov : ndarray, shape (n_x, n_x)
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
    """

    f: np.ndarray
    outputs: tuple[str, ...]
    units: dict[str, str]
    psd_matrix: np.ndarray
    variance: np.ndarray
    output_cov: np.ndarray
    state_names: tuple[str, ...]
    state_cov: np.ndarray
    method: str
    solver: str
    speed: float
    static_loads: dict[str, float] = field(default_factory=dict)
    kinds: dict[str, str] = field(default_factory=dict)
    model_name: str = ""
    info: dict = field(default_factory=dict)

    def _index(self, name: str) -> int:
        if name not in self.outputs:
            from ridelab.errors import UnknownOutputError

            raise UnknownOutputError(
                f"output {name!r} not in this result (outputs: {', '.join(self.outputs)})"
            )
        return self.outputs.index(name)

    @property
    def psd(self) -> dict[str, np.ndarray]:
        """One-sided auto-PSD per Hz of every output, unit²/Hz."""
        d = np.einsum("fii->fi", self.psd_matrix).real
        return {o: np.clip(d[:, i], 0.0, None) for i, o in enumerate(self.outputs)}

    def cross_psd(self, a: str, b: str) -> np.ndarray:
        """One-sided cross-PSD ``G_ab(f) = E[Y_a Y_b*]`` per Hz (complex)."""
        return self.psd_matrix[:, self._index(a), self._index(b)]

    @property
    def rms(self) -> dict[str, float]:
        """RMS of every output (square root of :attr:`variance`), output unit."""
        pairs = zip(self.outputs, self.variance, strict=True)
        return {o: float(np.sqrt(max(v, 0.0))) for o, v in pairs}

    @property
    def std(self) -> dict[str, float]:
        """Same as :attr:`rms` (the responses are zero-mean deviations)."""
        return self.rms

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
        """
        return self.weighted(DEFAULT_WEIGHTING, DEFAULT_BAND)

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
        """RMS dynamic tyre load over static load for each dynamic-tyre-load output, -."""
        rms = self.rms
        return {o: rms[o] / load for o, load in self.static_loads.items() if load > 0}

    @property
    def liftoff_probability(self) -> dict[str, float]:
        """Gaussian probability that each tyre's dynamic load falls below −static load, -."""
        from ridelab.comfort import liftoff_probability

        rms = self.rms
        return {
            o: float(liftoff_probability(rms[o], load))
            for o, load in self.static_loads.items()
            if load > 0
        }

    def state_std(self) -> dict[str, float]:
        """Standard deviation of every state, state unit."""
        d = np.sqrt(np.clip(np.diag(self.state_cov), 0.0, None))
        return dict(zip(self.state_names, d.tolist(), strict=True))

    def to_dataframe(self):
        """Auto-PSDs, one row per frequency (pandas); columns ``"<output> [unit^2/Hz]"``."""
        import pandas as pd

        cols = {"f [Hz]": self.f}
        for o, g in self.psd.items():
            cols[f"{o} [({self.units.get(o, '')})^2/Hz]"] = g
        return pd.DataFrame(cols)

    def to_xarray(self):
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
            "model": self.model_name,
            "method": self.method,
            "solver": self.solver,
            "speed_m_s": self.speed,
            "f_range_hz": [float(self.f[0]), float(self.f[-1])],
            "n_frequencies": int(self.f.size),
            "units": dict(self.units),
            "rms": self.rms,
            "weighted_rms_Wk_m_s2": self.weighted_rms,
            "peak_frequency_hz": self.peak_frequency,
            "dtl_ratio": self.dtl_ratio,
            "liftoff_probability": self.liftoff_probability,
            "info": {
                k: (v if isinstance(v, int | float | str) else repr(v))
                for k, v in self.info.items()
            },
        }

    def plot(self, outputs: Sequence[str] | None = None, ax=None):
        """Log–log plot of the auto-PSDs (matplotlib); returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        for o in outputs or self.outputs:
            ax.loglog(self.f, self.psd[o], label=f"{o} [({self.units.get(o, '')})²/Hz]")
        ax.set_xlabel("frequency f [Hz]")
        ax.set_ylabel("one-sided PSD [unit²/Hz]")
        ax.legend(fontsize=7)
        return ax


def _state_names(sys: LinearSystem) -> tuple[str, ...]:
    return (*sys.dof_names, *(f"d/dt {d}" for d in sys.dof_names), *sys.state_names)


def _static_loads(sys: LinearSystem, eq: Equilibrium | None, outputs) -> dict[str, float]:
    loads = {}
    if eq is None:
        return loads
    for o in outputs:
        out = sys.model.output(o)
        if out.kind == "dynamic_tyre_load" and out.element in eq.tyre_loads:
            loads[o] = float(eq.tyre_loads[out.element])
    return loads


def response_from_system(
    sys: LinearSystem,
    road: SpectralRoad,
    *,
    speed: float,
    f: np.ndarray,
    outputs: tuple[str, ...],
    method: str = "pem",
    solver: str = "auto",
    coherence=None,
    pade_order: int | None = None,
    pade_sections: int | None = None,
    n_cut: float | None = None,
    extra_rows: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[RandomResponse, np.ndarray | None]:
    """Random response of an assembled linear system (shared by PEM, Lyapunov and EL).

    Returns the result and, when ``extra_rows = (Ce, De)`` is given, the covariance of those
    extra output rows (used by the equivalent linearization).
    """
    model = sys.model
    A, _ = sys.state_space()
    check_stable(A, model.name)
    Cy, Dy = sys.output_matrices(list(outputs))
    ny = len(outputs)
    if extra_rows is not None:
        Cy = np.vstack([Cy, extra_rows[0]])
        Dy = np.vstack([Dy, extra_rows[1]])
    info: dict = {"road": repr(road)}
    if method == "pem":
        sol = pem_solve(sys, road, f, speed, Cy, Dy, solver=solver, coherence=coherence)
        cov_all = covariance_from_pseudo(sol.Y, f)
        G = spectra_from_pseudo(sol.Y[:, :ny])
        state_cov = covariance_from_pseudo(sol.X, f)
        used = sol.solver
    elif method == "lyapunov":
        from ridelab.spectral.lyapunov import augmented_system

        aug = augmented_system(
            sys,
            road,
            speed=speed,
            offsets=wheel_offsets(model),
            tracks=np.array([r.track for r in model.road_inputs], int),
            coherence=coherence,
            pade_order=pade_order,
            pade_sections=pade_sections,
            n_cut=n_cut,
        )
        names = list(outputs) + [f"element row {i}" for i in range(Cy.shape[0] - ny)]
        Ca = aug.output_matrices(Cy, Dy, names)
        P = aug.covariance()
        cov_all = Ca @ P @ Ca.T
        nx = aug.n_vehicle
        state_cov = P[:nx, :nx]
        # PSDs of the approximated system: the filter and Padé responses as pseudo-excitations
        Pw = aug.input_pseudo_excitations(f)
        w = 2 * np.pi * f
        UP = np.concatenate([Pw, 1j * w[:, None, None] * Pw], axis=1)
        A_v, B_v = sys.state_space()
        Xv, _ = solve_resolvent(A_v, np.matmul(B_v, UP), f, solver=solver)
        G = spectra_from_pseudo(np.matmul(Cy[:ny], Xv) + np.matmul(Dy[:ny], UP))
        used = "lyapunov"
        info.update(
            pade_order=aug.pade_order, pade_sections=aug.pade_sections, filter=aug.description
        )
    else:  # pragma: no cover - validated by the caller
        raise parameter_error("method", method, f"must be one of {', '.join(METHODS)}")
    out_cov = cov_all[:ny, :ny]
    res = RandomResponse(
        f=f,
        outputs=tuple(outputs),
        units={o: model.output(o).unit for o in outputs},
        psd_matrix=G,
        variance=np.clip(np.diag(out_cov).copy(), 0.0, None),
        output_cov=out_cov,
        state_names=_state_names(sys),
        state_cov=state_cov,
        method=method,
        solver=used,
        speed=speed,
        static_loads=_static_loads(sys, sys.equilibrium, outputs),
        kinds={o: model.output(o).kind for o in outputs},
        model_name=model.name,
        info=info,
    )
    extra_cov = cov_all[ny:, ny:] if extra_rows is not None else None
    return res, extra_cov


def random_response(
    model: VehicleModel,
    road: SpectralRoad,
    *,
    speed: float,
    f,
    outputs: Sequence[str] | None = None,
    method: Literal["pem", "lyapunov"] = "pem",
    solver: Literal["auto", "modal", "solve", "loop"] = "auto",
    coherence=None,
    pade_order: int | None = None,
    pade_sections: int | None = None,
    n_cut: float | None = None,
    coefficients: dict[str, Linearization] | None = None,
    equilibrium: Equilibrium | None = None,
) -> RandomResponse:
    """Stationary random response of a vehicle on a spectral road (linearized about its static
    equilibrium).

    Parameters
    ----------
    model : VehicleModel
        The vehicle. Nonlinear elements enter with their tangent at the static equilibrium
        (or ``coefficients``); use :func:`equivalent_linearization` for the Gaussian
        equivalent-linear response.
    road : SpectralRoad
        One-sided spatial PSD ``Gd(n)`` (m³) of each track (``rl.road.iso8608("C")``, …).
    speed : float
        Vehicle speed, m/s (> 0). Wheel ``j`` sees the track delayed by ``x_j / speed``.
    f : array_like
        Frequency grid, Hz: 1-D, non-empty, strictly increasing, >= 0. RMS values are the
        trapezoidal integral over this grid (``method="pem"``).
    outputs : sequence of str, optional
        Output names (DESIGN §5); default every output except absolute contact forces.
    method : {"pem", "lyapunov"}
        ``"pem"``: pseudo-excitation method, exact for the road's PSD on the grid;
        ``"lyapunov"``: covariance of the vehicle + shaping filter + Padé delay system (ISO
        8608 with w = 2 — approximated by a first-order filter with roll-off at ``n_cut`` and
        no upper band limit — or an exact :func:`filtered_iso8608` road). Its PSDs are those of
        the approximated system on ``f``; its RMS covers the whole frequency axis.
    solver : {"auto", "modal", "solve", "loop"}
        PEM linear solver (see :mod:`ridelab.spectral.pem`).
    coherence : float or callable, optional
        Coherence of left and right tracks (full cars); None = independent.
    pade_order, pade_sections : int, optional
        Each wheelbase delay is a cascade of ``pade_sections`` Padé ``[pade_order/pade_order]``
        sections (``method="lyapunov"``); defaults 4 and enough sections to cover twice the
        highest natural frequency.
    n_cut : float, optional
        Roll-off of the ISO shaping filter, cycles/m (``method="lyapunov"``; default the road's
        ``n_min``).
    coefficients : dict of str to Linearization, optional
        Per-element coefficients overriding the tangent (equivalent linearization).
    equilibrium : Equilibrium, optional
        Precomputed static equilibrium.

    Returns
    -------
    RandomResponse
        PSDs (one-sided, per Hz), cross-PSDs, RMS, ISO-weighted RMS, peaks, dynamic-tyre-load
        ratio, lift-off probability, state covariance.

    Raises
    ------
    ParameterError
        Bad speed, frequency grid, method or road.
    UnknownOutputError
        An output name the model does not define.
    EquilibriumError
        No stable static equilibrium, or an unstable linearized system.

    Notes
    -----
    PEM (Lin): with the input spectral matrix ``S(f) = Σ_k p_k p_k^H`` of the wheels
    (``S_jk = G(f)·e^{−i2πf(τ_j − τ_k)}``, ``G(f) = Gd(f/v)/v``), each pseudo-excitation gives
    ``ỹ_k = H(f) p_k`` and ``G_yy = Σ_k ỹ_k ỹ_k^H`` (seed 000 eqs 20–25, per Hz instead of per
    rad/s). Variance ``σ² = ∫ G df`` by the trapezoidal rule on ``f``: a band-limited road's
    PSD jumps at ``n_min·v`` and ``n_max·v``, so outputs that follow the road at low frequency
    (absolute body displacement) need a fine grid there; accelerations, SWS and tyre loads
    converge quickly (0.1 % with 300 points over 0–60 Hz on the seed-000 half car).

    Examples
    --------
    >>> import numpy as np, ridelab as rl
    >>> car = rl.preset("seed000-calibrated-half-car")
    >>> road = rl.road.iso8608(gd_n0=5.07e-4, n_min=1e-4, n_max=100.0)
    >>> res = rl.random_response(car, road, speed=20.0, f=np.linspace(0.05, 80, 8000))
    >>> round(res.rms["body_acc_front"], 2)
    1.63
    """
    speed = _check_speed(speed)
    f = check_frequencies(f)
    if method not in METHODS:
        hint = "; for time-domain ensembles use rl.monte_carlo" if "monte" in str(method) else ""
        raise parameter_error("method", method, f"must be one of {', '.join(METHODS)}{hint}")
    if solver not in SOLVERS:
        raise parameter_error("solver", solver, f"must be one of {', '.join(SOLVERS)}")
    if not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {road!r} ({type(road).__name__}): expected a spectral road "
            "(rl.road.iso8608(...), rl.road.two_slope(...), ...)"
        )
    outputs = _check_outputs(model, outputs)
    eq = equilibrium or static_equilibrium(model, speed=speed)
    sys = linearize(model, speed=speed, coefficients=coefficients, equilibrium=eq)
    res, _ = response_from_system(
        sys,
        road,
        speed=speed,
        f=f,
        outputs=outputs,
        method=method,
        solver=solver,
        coherence=coherence,
        pade_order=pade_order,
        pade_sections=pade_sections,
        n_cut=n_cut,
    )
    return res
