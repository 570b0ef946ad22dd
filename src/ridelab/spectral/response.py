"""Random response of a linear(ized) vehicle on a spectral road: PEM and Lyapunov.

``random_response`` is the entry point; :class:`~ridelab.results.RandomResponse` is its frozen
result.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from scipy.linalg import blas

from ridelab import validation as V
from ridelab.errors import EquilibriumError, ParameterTypeError, parameter_error
from ridelab.guards import check_cost, frequency_response_bytes
from ridelab.model.assembly import LinearSystem
from ridelab.model.elements.base import Linearization
from ridelab.model.system import AssembledSystem, assemble
from ridelab.model.vehicle import VehicleModel
from ridelab.options import LyapunovOptions, moved_keywords, options_of
from ridelab.results.random import (
    RandomResponse,
    covariance_from_pseudo,
    trapezoid_weights,
)
from ridelab.road.inputs import excitation_factors, input_pseudo_excitations
from ridelab.road.spectral import SpectralRoad
from ridelab.spectral.pem import (
    SOLVERS,
    modal_basis,
    modal_decomposition,
    resolvent_rows,
)
from ridelab.threads import one_blas_thread

__all__ = ["RandomResponse", "random_response", "METHODS", "spectral_outputs", "road_speed",
           "MIN_GRID_POINTS", "check_grid_cost", "warn_grid_resolution"]  # fmt: skip

METHODS = ("pem", "lyapunov")
#: fewest frequencies of a grid an RMS is integrated on (PEM): two points of a band-limited
#: road's PSD are typically both outside its band, so every RMS came out exactly 0
MIN_GRID_POINTS = 16


def road_speed(speed) -> float:
    """A speed for a spectral road, m/s: finite and > 0 (a spectral road needs motion)."""
    return V.real("speed", speed, "m/s: a spectral road needs motion", "positive")


def check_road(road) -> SpectralRoad:
    """Raise :class:`ParameterTypeError` unless ``road`` is a spectral road."""
    if not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {V.short(road)!r} ({type(road).__name__}): expected a spectral road "
            "(rl.road.iso8608(...), rl.road.two_slope(...), rl.road.tabulated(...))"
        )
    return road


def spectral_outputs(system: AssembledSystem, outputs) -> tuple[str, ...]:
    """Validated output names; default every output except absolute contact forces (the
    spectral analyses give deviations)."""
    if outputs is None:
        return tuple(o.name for o in system.model.outputs if o.kind != "contact_force")
    return system.outputs(outputs)


def check_stable(lam: np.ndarray, model_name: str) -> None:
    """Raise :class:`EquilibriumError` unless every eigenvalue ``lam`` has Re λ < 0."""
    if lam.size == 0:
        return
    tol = 1e-9 * max(1.0, float(np.abs(lam).max()))
    worst = lam[np.argmax(lam.real)]
    if worst.real > -tol:
        raise EquilibriumError(
            f"model {model_name!r}: the linear(ized) system about the static equilibrium is not "
            f"asymptotically stable (eigenvalue {worst:.4g} 1/s, Re λ must be < 0); a "
            "stationary random response does not exist — check damping and stiffness signs"
        )


@dataclass(frozen=True)
class PEMSolution:
    """Raw PEM solution: pseudo-responses of the outputs, frequency-major rows of the m
    pseudo-excitations (internal); ``states()`` forms those of the states, shape
    (n_f, m, n_x), when asked for."""

    Y: np.ndarray  # (n_f, m, n_y)
    solver: str
    states: Callable[[], np.ndarray] = field(repr=False)
    #: ``(lo, hi)``: the rows of ``Y`` outside ``lo:hi`` are exactly zero (None: not known)
    rows: tuple[int, int] | None = None


def road_pseudo_excitations(sys: LinearSystem, road: SpectralRoad, f, speed, coherence=None):
    """Pseudo-excitations of the wheel inputs ``u = [r; ṙ]``, shape (n_f, m, 2 n_road): the
    eigen-factors of the input spectral matrix (rank one, ``√G·e^{−iωτ_j}``, for one track;
    :func:`~ridelab.road.inputs.input_pseudo_excitations` for two)."""
    offsets, tracks = _wheels(sys)
    w = 2 * np.pi * f
    if np.all(tracks == tracks[0]):
        # one track: S = G φ φ^H with φ_j = exp(−i2πf τ_j), rank one (seed 000 eq 21)
        g = road.temporal_psd(f, speed)
        tau = offsets / speed
        P = (np.sqrt(g)[:, None] * np.exp(-1j * w[:, None] * tau[None, :]))[:, None, :]
    else:
        # two tracks: the coherence structure factored in closed form, no eigenproblem per
        # frequency (input_pseudo_excitations)
        P = input_pseudo_excitations(road, f, speed, offsets, tracks=tracks, coherence=coherence)
        P = np.swapaxes(P, 1, 2)  # (n_f, m, n_r)
    return np.concatenate([P, 1j * w[:, None, None] * P], axis=2)


def divide_modal(beta: np.ndarray, w: np.ndarray, lam: np.ndarray) -> None:
    """``β[k, f] ← β[k, f] / (iω_f − λ)`` in place: the modal resolvent of every
    pseudo-excitation ``k`` (``beta`` shape (m, n_f, n), ``w`` rad/s, ``lam`` the
    eigenvalues, 1/s) — a division for one pseudo-excitation, one reciprocal shared by
    several.

    ``iω − λ`` is formed here, right before the division, on purpose: numpy's complex
    division and reciprocal loops are not vectorised, and run directly after a BLAS product
    (as ``β`` comes) they were measured 7× slower (50 → 360 µs on 2000 × 8 values) until any
    vectorised numpy operation — this subtraction — has run in between.
    """
    z = np.subtract.outer(1j * w, lam)  # iω − λ, (n_f, n)
    if beta.shape[0] == 1:
        np.divide(beta[0], z, out=beta[0])
    else:
        np.multiply(beta, np.reciprocal(z, out=z)[None], out=beta)


def pem_rows(sys: LinearSystem, U: np.ndarray, f, Cy, Dy, *, solver="auto", modal=None):
    """Pseudo-responses of outputs ``y = Cy x + Dy u`` (and, on demand, of the states) to the
    input pseudo-excitations ``U`` (n_f, m, n_u): every frequency's pseudo-excitations as rows
    of one resolvent solve. On the modal path the outputs come from the modal responses
    through ``Cy V`` directly (the states ``V η`` are formed only when asked for)."""
    A, B = sys.state_space()
    nf, m, nu = U.shape
    rows = U.reshape(nf * m, nu)
    f = np.asarray(f, float)
    Y = np.empty((nf, m, Cy.shape[0]), complex)  # owned: results keep it without a copy
    Yr = Y.reshape(nf * m, -1)
    with one_blas_thread():
        basis = modal_basis(A, solver, modal)
        if basis is not None:
            lam, V, Vinv = basis
            # modal responses η = (iω − λ)⁻¹ V⁻¹ B u (x = V η), one reciprocal per frequency
            eta = (rows @ (Vinv @ B).T).reshape(nf, m, -1).swapaxes(0, 1)  # (m, n_f, n)
            divide_modal(eta, 2 * np.pi * f, lam)
            eta = eta.swapaxes(0, 1).reshape(nf * m, -1)
            np.matmul(eta, (Cy @ V).T, out=Yr)

            def states() -> np.ndarray:
                return (eta @ V.T).reshape(nf, m, -1)

            used = "modal"
        else:
            w = np.repeat(2 * np.pi * f, m)
            X, used = resolvent_rows(A, rows @ B.T, w, solver=solver, modal=modal)
            np.matmul(X, Cy.T, out=Yr)

            def states() -> np.ndarray:
                return X.reshape(nf, m, -1)

        Yr += rows @ Dy.T
    return PEMSolution(Y=Y, solver=used, states=states)


def road_excitation_factors(sys: LinearSystem, road: SpectralRoad, f, speed, coherence=None):
    """The road's pseudo-excitations as :func:`~ridelab.road.inputs.input_excitation_factors`
    ``(g, Φ, X)`` — the root PSD, the phases of the distinct wheel delays and a constant
    mixing matrix — or None (a coherence function of ``n``)."""
    if callable(coherence):
        return None
    offsets, tracks = _wheels(sys)
    g, phase, X, _ = excitation_factors(road, f, speed, offsets / speed, tracks, coherence)
    return g, phase, X


def pem_factored(sys: LinearSystem, factors, f, Cy, Dy, basis) -> PEMSolution | None:
    """:func:`pem_rows` on the modal path (``basis``: :func:`modal_basis`) for pseudo-
    excitations in factored form ``factors = (g, Φ, X)`` (:func:`road_excitation_factors`):
    ``r_k(f) = g(f) Σ_d Φ[d, f] X[k, d]``, ``u_k = [r_k; iω r_k]``. None when ``g`` is not
    finite.

    Per frequency, the ``c = 2 n_d`` columns ``Ei = [gΦ, iωgΦ]`` are shared by the ``m``
    pseudo-excitations: the modal inputs are ``β_k = Ei · G_k`` (``G_k = X_k``-weighted
    ``V⁻¹B``, formed once), the modal responses ``η_k = β_k / (iω − λ)`` (in place, one
    reciprocal per frequency and mode for all ``k``), and the outputs ``η_k (C V)ᵀ`` plus the
    feedthrough ``Ei · (D X)`` accumulated by BLAS into the same array. The wheel-input rows
    ``U`` of :func:`pem_rows`, and the temporaries of a separate feedthrough product, are
    never formed; every elementwise pass runs on contiguous arrays. Outside the road's band
    (``g = 0``: every road here is band-limited) the responses are exactly zero and are not
    computed: only the rows from the first to the last frequency with ``g > 0`` are.
    """
    g, phase, X = factors
    if not np.all(np.isfinite(g)):
        return None
    _, B = sys.state_space()
    lam, V, _ = basis
    nf = phase.shape[1]
    m, n, ny = X.shape[0], lam.size, Cy.shape[0]
    # a band-limited road's √G is exactly 0 outside its band: those rows are exactly 0
    inside = np.flatnonzero(g)
    lo, hi = (int(inside[0]), int(inside[-1]) + 1) if inside.size else (0, 0)
    new = np.empty if (lo, hi) == (0, nf) else np.zeros
    eta = new((m, nf, n), complex)  # pseudo-excitation first: contiguous passes
    Y = new((nf, m, ny), complex)  # owned: results keep it without a copy
    if hi > lo:
        w = 2 * np.pi * np.asarray(f, float)[lo:hi]
        with one_blas_thread():
            _pem_band(g[lo:hi], phase[:, lo:hi], w, X, B, Cy, Dy, basis, eta[:, lo:hi],
                      Y[lo:hi])  # fmt: skip

    def states() -> np.ndarray:
        return np.ascontiguousarray(np.swapaxes(eta @ V.T, 0, 1))

    return PEMSolution(Y=Y, solver="modal", states=states, rows=(lo, hi))


def _pem_band(g, phase, w, X, B, Cy, Dy, basis, eta, Y) -> None:
    """The work of :func:`pem_factored` on a band of frequencies ``w`` (rad/s): fills the
    modal responses ``eta`` (m, n_f, n) and the outputs ``Y`` (n_f, m, n_y) in place."""
    lam, V, Vinv = basis
    nd, nf = phase.shape
    m, _, nw = X.shape
    n, ny, c = lam.size, Cy.shape[0], 2 * nd
    scale = np.empty((2, 1, nf), complex)  # √G for r, iω√G for ṙ = iω r
    scale[0, 0] = g
    np.multiply(g, 1j * w, out=scale[1, 0])
    EiT = (phase[None] * scale).reshape(c, nf)  # Ei transposed: rows contiguous in f
    Ei = EiT.T
    # G[k, (part, d), i] = Σ_j X[k, d, j] (V⁻¹B)[i, part·n_w + j]
    G = np.einsum("kdj,ipj->kpdi", X, (Vinv @ B).reshape(n, 2, nw)).reshape(m, c, n)
    for k in range(m):
        np.matmul(Ei, G[k], out=eta[k])
    divide_modal(eta, w, lam)
    M = (Cy @ V).T
    for k in range(m):
        np.matmul(eta[k], M, out=Y[:, k, :])
    if Dy.any():  # Y[f, k] += Ei[f] · (D X_k): accumulated in place (BLAS β = 1)
        Dk = np.einsum("kdj,ypj->pdky", X, Dy.reshape(ny, 2, nw)).reshape(c, m * ny)
        Yf = Y.reshape(nf, m * ny)
        blas.zgemm(1.0, Dk.T, EiT.T, beta=1.0, c=Yf.T, trans_b=1, overwrite_c=1)


def _trapezoid_weights(f: np.ndarray) -> np.ndarray:
    """:func:`~ridelab.results.random.trapezoid_weights` (the same sums, in fewer passes)."""
    if f.size < 2:
        return trapezoid_weights(f)
    h = np.diff(f)
    h *= 0.5
    w = np.empty(f.size)
    w[0], w[-1] = h[0], h[-1]
    np.add(h[1:], h[:-1], out=w[1:-1])
    return w


def variance_of(Y: np.ndarray, f: np.ndarray, rows: tuple[int, int] | None = None) -> np.ndarray:
    """``∫ Σ_k |ỹ_k|² df`` (trapezoidal on ``f``, Hz) of pseudo-responses ``Y`` (n_f, m, n):
    one product of the weights with the squared real and imaginary parts; ``rows = (lo, hi)``
    when the rows outside ``lo:hi`` are exactly zero (they add nothing)."""
    tw = _trapezoid_weights(f)
    if rows is not None:
        Y, tw = Y[rows[0] : rows[1]], tw[rows[0] : rows[1]]
    nf, m, n = Y.shape
    v = Y.view(float).reshape(nf, 2 * m * n)
    if v.nbytes <= 1 << 19:  # the squares fit in cache: a vectorised square and one gemv
        s = tw @ np.square(v)
    else:  # one pass without the squared copy (measured 18 % less for the 1.3-MB two-track Y)
        s = np.einsum("f,fc,fc->c", tw, v, v)
    return s.reshape(m, n, 2).sum(axis=(0, 2))


class PEMCovariance:
    """Covariances ``∫ Re G df`` (trapezoidal on ``f``) of rows ``y = C x + D u`` of linear
    systems driven by fixed pseudo-excitations ``U`` (n_f, m, n_u): what every iteration of an
    equivalent linearization asks for.

    On the modal path no pseudo-response of a row is formed: with the modal responses ``η``
    and the inputs ``u`` of every frequency row weighted by the square roots of the
    trapezoidal weights, the Gram blocks ``ηᴴη``, ``ηᴴu``, ``uᴴu`` (size ``n_x``, ``n_u``) give
    every covariance as ``Re(M̄ Z^H Z Mᵀ)`` with ``Z = [η, u]``, ``M = [C V, D]``: the cost no
    longer grows with the number of rows, the input blocks are formed once and the
    frequency-row buffers are reused. Otherwise (a solver other than the modal one, or an
    ill-conditioned eigenbasis) the rows come from :func:`pem_rows`.
    """

    def __init__(self, U: np.ndarray, f) -> None:
        nf, m, nu = U.shape
        self.U, self.f = U, np.asarray(f, float)
        self._iw = np.repeat(2j * np.pi * self.f, m)
        sw = np.repeat(np.sqrt(trapezoid_weights(self.f)), m)
        self._uw = U.reshape(nf * m, nu) * sw[:, None]
        self._huu = (self._uw.conj().T @ self._uw).real  # D is real: Re(D uᴴu Dᵀ) = D Re(uᴴu) Dᵀ
        self._eta = self._den = self._eta_c = np.empty((0, 0), complex)

    def __call__(self, sys: LinearSystem, C, D, *, solver="auto", modal=None) -> np.ndarray:
        """Covariance of the rows ``(C, D)`` of ``sys``, shape (n_y, n_y)."""
        A, B = sys.state_space()
        with one_blas_thread():
            basis = modal_basis(A, solver, modal)
            if basis is None:
                Y = pem_rows(sys, self.U, self.f, C, D, solver=solver).Y
                return covariance_from_pseudo(Y, self.f)
            lam, V, Vinv = basis
            if self._eta.shape[1] != lam.size:  # buffers of the frequency rows, reused
                self._eta = np.empty((self._uw.shape[0], lam.size), complex)
                self._den = np.empty_like(self._eta)
                self._eta_c = np.empty_like(self._eta)
            eta, den = self._eta, self._den
            np.subtract(self._iw[:, None], lam[None, :], out=den)
            np.matmul(self._uw, (Vinv @ B).T, out=eta)
            np.divide(eta, den, out=eta)  # weighted modal responses
            eta_h = np.conjugate(eta, out=self._eta_c).T
            Mc = (C @ V).conj()
            states = (Mc @ (eta_h @ eta) @ Mc.conj().T).real
            cross = (Mc @ (eta_h @ self._uw) @ D.T).real  # its transpose is the other cross term
            cov = states + 2.0 * cross + D @ self._huu @ D.T
        return 0.5 * (cov + cov.T)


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
    modal=None,
) -> PEMSolution:
    """Pseudo-responses ``ỹ_k(f)`` and ``x̃_k(f)`` of a linear system on a spectral road."""
    U = road_pseudo_excitations(sys, road, f, speed, coherence)
    return pem_rows(sys, U, f, Cy, Dy, solver=solver, modal=modal)


def output_matrices(sys: LinearSystem, outputs) -> tuple[np.ndarray, np.ndarray]:
    """``sys.output_matrices(outputs)``, kept with the linear system (read-only arrays): an
    assembled system's linear system is cached, and its output matrices are asked for by
    every random response of the model at that speed."""
    key = tuple(outputs)
    cache = sys.__dict__.setdefault("_spectral_output_matrices", {})
    if key not in cache:
        Cy, Dy = sys.output_matrices(list(key))
        Cy.flags.writeable = False
        Dy.flags.writeable = False
        cache[key] = (Cy, Dy)
    return cache[key]


def _wheels(sys: LinearSystem) -> tuple[np.ndarray, np.ndarray]:
    """Wheel offsets (m) and tracks of the system's road inputs."""
    return np.asarray(sys.assembled.offsets), np.asarray(sys.assembled.tracks)


def _state_names(sys: LinearSystem) -> tuple[str, ...]:
    return sys.x_names


def _static_loads(sys: LinearSystem, outputs, named) -> dict[str, float]:
    loads: dict[str, float] = {}
    eq = sys.equilibrium
    if eq is None:
        return loads
    for o in outputs:
        out = named[o]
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
    excitations: np.ndarray | None = None,
    modal=None,
) -> RandomResponse:
    """Random response of an assembled linear system (shared by PEM, Lyapunov and EL).

    ``excitations`` are precomputed :func:`road_pseudo_excitations` (an equivalent
    linearization forms them once for all its iterations); ``modal`` a precomputed
    :func:`~ridelab.spectral.pem.modal_decomposition` of the system matrix.
    """
    with one_blas_thread():  # small dense matrices: one BLAS thread is fastest (and safe)
        return _response_from_system(
            sys, road, speed=speed, f=f, outputs=outputs, method=method, solver=solver,
            coherence=coherence, pade_order=pade_order, pade_sections=pade_sections,
            n_cut=n_cut, excitations=excitations, modal=modal,
        )  # fmt: skip


def _pem(sys, road, f, speed, Cy, Dy, solver, coherence, excitations, modal) -> PEMSolution:
    """PEM pseudo-responses: from the factored road excitations on the modal path
    (:func:`pem_factored`), else from the input rows (:func:`pem_rows`)."""
    if excitations is None:
        basis = modal_basis(sys.state_space()[0], solver, modal)
        factors = None if basis is None else road_excitation_factors(sys, road, f, speed,
                                                                     coherence)  # fmt: skip
        sol = None if factors is None else pem_factored(sys, factors, f, Cy, Dy, basis)
        if sol is not None:
            return sol
        excitations = road_pseudo_excitations(sys, road, f, speed, coherence)
    return pem_rows(sys, excitations, f, Cy, Dy, solver=solver, modal=modal)


def _response_from_system(sys, road, *, speed, f, outputs, method, solver, coherence,
                          pade_order, pade_sections, n_cut, excitations, modal):  # fmt: skip
    model = sys.model
    A, _ = sys.state_space()
    if modal is None and A.size:
        modal = modal_decomposition(A)
    check_stable(modal[0] if modal else np.zeros(0), model.name)
    Cy, Dy = output_matrices(sys, outputs)
    info: dict = {"road": repr(road)}
    if method == "pem":
        sol = _pem(sys, road, f, speed, Cy, Dy, solver, coherence, excitations, modal)
        pseudo = sol.Y
        variance = variance_of(pseudo, f, sol.rows)
        # the output and state covariances are integrated on first use
        out_cov, state_cov, state_pseudo = None, None, sol.states
        used = sol.solver
    elif method == "lyapunov":
        from ridelab.spectral.lyapunov import augmented_system

        offsets, tracks = _wheels(sys)
        aug = augmented_system(
            sys,
            road,
            speed=speed,
            offsets=offsets,
            tracks=tracks,
            coherence=coherence,
            pade_order=pade_order,
            pade_sections=pade_sections,
            n_cut=n_cut,
        )
        Ca = aug.output_matrices(Cy, Dy, list(outputs))
        P = aug.covariance()
        out_cov = Ca @ P @ Ca.T
        variance = np.clip(np.diag(out_cov).copy(), 0.0, None)
        nx = aug.n_vehicle
        state_cov, state_pseudo = P[:nx, :nx], None
        # PSDs of the approximated system: the filter and Padé responses as pseudo-excitations
        Pw = np.swapaxes(aug.input_pseudo_excitations(f), 1, 2)  # (n_f, m, n_r)
        w = 2 * np.pi * f
        U = np.concatenate([Pw, 1j * w[:, None, None] * Pw], axis=2)
        pseudo = pem_rows(sys, U, f, Cy, Dy, solver=solver, modal=modal).Y
        used = "lyapunov"
        info.update(
            pade_order=aug.pade_order, pade_sections=aug.pade_sections, filter=aug.description
        )
    else:  # pragma: no cover - validated by the caller
        raise parameter_error("method", method, f"must be one of {', '.join(METHODS)}")
    named = {o.name: o for o in model.outputs}
    res = RandomResponse(
        f=f,
        outputs=tuple(outputs),
        units={o: named[o].unit for o in outputs},
        pseudo=pseudo,
        variance=variance,
        output_covariance=out_cov,
        state_names=_state_names(sys),
        state_covariance=state_cov,
        state_pseudo=state_pseudo,
        method=method,
        solver=used,
        speed=speed,
        static_loads=_static_loads(sys, outputs, named),
        kinds={o: named[o].kind for o in outputs},
        model_name=model.name,
        info=info,
    )
    return res


def _method_grid(method, f) -> np.ndarray:
    """The checked method and frequency grid (Hz) of :func:`random_response`: at least
    :data:`MIN_GRID_POINTS` frequencies for PEM, which integrates its RMS on the grid."""
    if not isinstance(method, str) or method not in METHODS:
        hint = "; for time-domain ensembles use rl.monte_carlo" if "monte" in str(method) else ""
        raise parameter_error("method", method, f"must be one of {', '.join(METHODS)}{hint}")
    f = V.frequency_grid("f", f)
    if method == "pem" and f.size < MIN_GRID_POINTS:
        raise parameter_error("f", V.short(f.tolist()), (
            f"{f.size} frequencies: PEM integrates the RMS on the grid, give at least "
            f"{MIN_GRID_POINTS} frequencies (Hz) covering the road's band (two points of a "
            "band-limited road are typically both outside it: every RMS would be 0)"))
    return f


@moved_keywords(LyapunovOptions)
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
    options: LyapunovOptions | Mapping[str, Any] | None = None,
    coefficients: dict[str, Linearization] | None = None,
    force: bool = False,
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
        Frequency grid, Hz: 1-D, strictly increasing, >= 0; at least 16 points for PEM, whose
        RMS is the trapezoidal integral over it (:func:`warn_grid_resolution` warns when it does
        not resolve the lightest-damped mode), two for ``"lyapunov"``.
    outputs : sequence of str, optional
        Output names; default every output except absolute contact forces.
    method : {"pem", "lyapunov"}
        ``"pem"``: pseudo-excitation method, exact for the road's PSD on the grid;
        ``"lyapunov"``: covariance of the vehicle + shaping filter + Padé delay system (ISO
        8608 with w = 2 — approximated by a first-order filter with roll-off at
        ``options.n_cut`` and no upper band limit — or an exact :func:`filtered_iso8608` road).
        Its PSDs are those of the approximated system on ``f``; its RMS covers the whole
        frequency axis.
    solver : {"auto", "modal", "solve", "loop"}
        PEM linear solver (see :mod:`ridelab.spectral.pem`).
    coherence : float or callable, optional
        Coherence of left and right tracks (full cars); None = independent.
    options : LyapunovOptions or dict, optional
        The rational approximations of ``method="lyapunov"``
        (:class:`ridelab.options.LyapunovOptions`, or a dict of its fields): each wheelbase
        delay is a cascade of ``pade_sections`` Padé ``[pade_order/pade_order]`` sections
        (defaults 4 and enough sections to cover twice the highest natural frequency);
        ``n_cut`` is the roll-off of the ISO shaping filter, cycles/m (default the road's
        ``n_min``). Refused with ``method="pem"``, which approximates nothing.
    coefficients : dict of str to Linearization, optional
        Per-element coefficients overriding the tangent (equivalent linearization).
    force : bool
        Run even when the memory estimated by :func:`check_grid_cost` exceeds the limit.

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
    speed = road_speed(speed)
    f = _method_grid(method, f)
    V.choice("solver", solver, SOLVERS)
    if options is not None and method != "lyapunov":
        raise parameter_error("options", options, "applies to method='lyapunov' only (the "
                              "Padé and shaping-filter approximations)")  # fmt: skip
    opts = options_of(LyapunovOptions, options)
    check_road(road)
    system = assemble(model, speed=speed)
    outputs = spectral_outputs(system, outputs)
    check_grid_cost("random_response", f, system, len(outputs), force=force)
    sys = system.linear(coefficients)
    res = _linear_response(sys, road, speed=speed, f=f, outputs=outputs, method=method,
                           solver=solver, coherence=coherence, opts=opts)  # fmt: skip
    if method == "pem":
        warn_grid_coverage(res, road, speed, stacklevel=4)  # past moved_keywords
    return res


def _linear_response(sys, road, *, speed, f, outputs, method, solver, coherence, opts):
    """:func:`random_response` of its linear system: one eigendecomposition for the grid
    check and the solve, all under one BLAS thread (small dense matrices)."""
    with one_blas_thread():
        A, _ = sys.state_space()
        modal = modal_decomposition(A) if A.size else None
        if method == "pem":
            lam = modal[0] if modal is not None else None
            # past this function, random_response and moved_keywords
            warn_grid_resolution(sys, f, stacklevel=5, eigenvalues=lam)
        return response_from_system(
            sys,
            road,
            speed=speed,
            f=f,
            outputs=outputs,
            method=method,
            solver=solver,
            coherence=coherence,
            pade_order=opts.pade_order,
            pade_sections=opts.pade_sections,
            n_cut=opts.n_cut,
            modal=modal,
        )


def check_grid_cost(what: str, f: np.ndarray, system: AssembledSystem, n_outputs: int, *,
                    force: bool = False) -> None:
    """Refuse (unless ``force``) a frequency grid whose pseudo-excitations and responses
    exceed the memory limit (:func:`ridelab.guards.frequency_response_bytes`).

    Parameters
    ----------
    what : str
        The analysis, for the message.
    f : ndarray
        The frequency grid, Hz.
    system : AssembledSystem
        The assembled model (its states and road inputs set the size per frequency).
    n_outputs : int
        Outputs asked for.
    force : bool
        Run whatever the estimate.
    """
    n_in = int(np.asarray(system.offsets).size)
    m = 1 if len(set(np.asarray(system.tracks).tolist())) <= 1 else n_in  # rank of the inputs
    check_cost(f"{what}: {f.size} frequencies", frequency_response_bytes(
        f.size, system.n_x, n_outputs, n_in, m), force=force,
        detail="a coarser frequency grid")  # fmt: skip


def warn_grid_resolution(sys: LinearSystem, f: np.ndarray, *, stacklevel: int = 3,
                         eigenvalues: np.ndarray | None = None) -> None:  # fmt: skip
    """Warn when the grid does not resolve the lightest-damped mode inside it: the spacing
    ``Δf`` at its frequency ``f_d`` is larger than its half-power bandwidth ``2ζ·f_n`` (a
    trapezoidal RMS then misses or overstates the resonance peak — e.g. by +46 % to +113 % on
    the seed-000 half car with a 300-point geometric grid from 1e-300 Hz).

    Parameters
    ----------
    sys : LinearSystem
        The linear(ized) system.
    f : ndarray
        The frequency grid, Hz.
    stacklevel : int
        Passed to :func:`warnings.warn`.
    eigenvalues : ndarray, optional
        The eigenvalues of the system matrix (1/s) when already known.
    """
    A, _ = sys.state_space()
    if A.size == 0 or f.size < 2:
        return
    lam = np.linalg.eigvals(A) if eigenvalues is None else np.asarray(eigenvalues)
    # the lightest-damped oscillatory mode inside the grid (a few eigenvalues: plain floats)
    lo, hi, best = float(f[0]), float(f[-1]), None
    for z in lam.tolist():
        fz = z.imag / (2 * math.pi)
        if z.imag > 0 and z.real < 0 and lo <= fz <= hi:
            zeta_z = -z.real / abs(z)
            if best is None or zeta_z < best[0]:  # the first of equals, as argmin
                best = (zeta_z, fz, abs(z))
    if best is None:
        return
    zeta, fd, mag = best
    band = 2.0 * zeta * mag / (2 * math.pi)
    j = min(max(int(np.searchsorted(f, fd)), 1), f.size - 1)
    df = float(f[j] - f[j - 1])
    if df > band:
        warnings.warn(
            f"random response of model {sys.model.name!r}: the frequency grid does not resolve "
            f"its lightest-damped mode ({fd:.4g} Hz, damping ratio {zeta:.3g}): the "
            f"spacing there is {df:.3g} Hz, wider than the half-power bandwidth {band:.3g} Hz, "
            "so the RMS values may be wrong by tens of per cent; give a finer grid there "
            "(more points, or a higher fmin of a geometric grid)",
            RuntimeWarning,
            stacklevel=stacklevel,
        )


#: share of an output's variance left outside the frequency grid above which PEM warns
COVERAGE_WARNING = 0.01


def _tail(f: np.ndarray, g: np.ndarray, hi: float) -> float:
    """``∫_{f[-1]}^{hi} G df`` with G continued as the power law of the grid's last octave."""
    fe, ge = f[-1], g[-1]
    if hi <= fe or ge <= 0:
        return 0.0
    i = int(np.searchsorted(f, 0.5 * fe))
    slope = 0.0
    if i < f.size - 1 and f[i] > 0 and g[i] > 0:
        slope = float(np.log(ge / g[i]) / np.log(fe / f[i]))
    a = slope + 1.0
    if abs(a) < 1e-9:
        return float(ge * fe * np.log(hi / fe))
    return float(ge * fe / a * ((hi / fe) ** a - 1.0))


def _head(f: np.ndarray, g: np.ndarray, lo: float) -> float:
    """``∫_{lo}^{f[0]} G df`` with G continued as the power law of the grid's first octave."""
    if lo >= f[0] or g[0] <= 0:
        return 0.0
    if f[0] <= 0:
        return 0.0
    i = min(int(np.searchsorted(f, 2.0 * f[0])), f.size - 1)
    slope = float(np.log(g[i] / g[0]) / np.log(f[i] / f[0])) if g[i] > 0 and i > 0 else 0.0
    a = slope + 1.0
    if abs(a) < 1e-9:
        return float(g[0] * f[0] * np.log(f[0] / lo))
    return float(g[0] * f[0] / a * (1.0 - (lo / f[0]) ** a))


def _edge_psds(pseudo: np.ndarray, f: np.ndarray) -> np.ndarray:
    """The auto-PSDs (rows: outputs) where :func:`_tail` and :func:`_head` read them — the
    grid's first and last points and an octave inside each — and zero elsewhere: what
    :attr:`RandomResponse.psd` holds there, without forming it at every frequency."""
    n = f.size
    idx = np.unique([0, min(int(np.searchsorted(f, 2.0 * f[0])), n - 1),
                     int(np.searchsorted(f, 0.5 * f[-1])), n - 1])  # fmt: skip
    y = pseudo[idx]
    psd = np.zeros((pseudo.shape[2], n))
    psd[:, idx] = (y.real**2 + y.imag**2).sum(axis=1).T
    return psd


def warn_grid_coverage(res, road: SpectralRoad, speed: float, *, stacklevel: int = 3) -> None:
    """Warn when the frequency grid misses a part of the response band: the road's temporal
    band ``[n_min·v, n_max·v]`` Hz reaching beyond the grid while an output's PSD, continued
    from the grid's edges as the power laws of its first and last octaves, would add more
    than 1 % to its
    variance (a PEM RMS is the integral over the grid only), or no overlap at all (all-zero
    RMS)."""
    lo, hi = road.n_min * speed, road.n_max * speed
    f = res.f
    if hi <= f[0] or lo >= f[-1]:
        warnings.warn(
            f"random response of model {res.model_name!r}: the road's temporal band "
            f"{lo:.4g}–{hi:.4g} Hz at {speed:g} m/s lies outside the frequency grid "
            f"{f[0]:g}–{f[-1]:g} Hz: every RMS is 0; give f covering the band",
            RuntimeWarning,
            stacklevel=stacklevel,
        )
        return
    if hi <= f[-1] and (lo >= f[0] or f[0] <= 0):
        return  # the band ends inside the grid at both edges: no tail (_tail, _head are 0)
    psd = _edge_psds(res.pseudo, f)
    missing = []
    for i, o in enumerate(res.outputs):
        var = res.variance[i]
        tail = _tail(f, psd[i], hi) + _head(f, psd[i], lo)
        if var > 0 and tail > COVERAGE_WARNING * var:
            missing.append(f"{o} (~{100 * tail / var:.0f} %)")
    if missing:
        warnings.warn(
            f"random response of model {res.model_name!r}: the frequency grid "
            f"{f[0]:g}–{f[-1]:g} Hz does not cover the road's band {lo:.4g}–{hi:.4g} Hz and the "
            f"PSDs of {', '.join(missing)} are still significant at its edge, so their RMS "
            f"misses that share; extend f to {hi:.4g} Hz",
            RuntimeWarning,
            stacklevel=stacklevel,
        )
