"""Harmonic balance by the alternating frequency–time method (AFT) on the assembled system.

The first-order state ``x = [q, q̇, z]`` of :func:`ridelab.assemble` (DOFs with gravity, their
rates, and every element's internal states — Bouc–Wen ``z``, MR damper ``z, y[, u]``) is
approximated over one orbit period ``T = k/f`` (``k`` the subharmonic order, 1 for orbits with
the forcing period) by ``H`` harmonics of ``ω = 2πf/k``::

    x(t) ≈ c₀ + Σ_{h=1..H} [a_h cos(hωt) + b_h sin(hωt)]

and the residual of ``ẋ = f(x, r(t), ṙ(t), load(t))`` is made orthogonal to the same harmonics
(Galerkin). ``c₀`` is harmonic 0: the mean state, the gravity preload included (the unknowns are
absolute states, the static equilibrium is only the first guess). The road input under each
wheel carries the wheel's delay as a phase of every harmonic (it is sampled by
:func:`~ridelab.nonlinear.forcing.time_samples` at the AFT times). Internal states are unknowns
of their own state-rate equations like any other state, so every element type of the registry
enters HB through its one compiled law.

AFT: the coefficients go to ``N`` uniform time samples ``x(t_j) = Γ C``, the compiled kernel
evaluates the right-hand side at all of them in one batched call
(:meth:`ridelab.kernels.Kernel.evaluate`) and the projection ``P = Γ⁺`` (the exact discrete
Fourier transform) brings ``f`` back::

    R(C) = ω D C − P f(Γ C)        ∂R/∂C = ω D ⊗ I − Σ_j P_{·j} J(t_j) Γ_{j·}

with ``D`` the derivative of the real Fourier basis and ``J(t_j) = ∂f/∂x`` the elements'
tangents at the samples (:meth:`ridelab.kernels.Kernel.jacobian`, central differences of the
compiled right-hand side). ``N`` defaults to the smallest power of two greater than ``4H``,
which is alias-free for cubic laws (a cubic of ``H`` harmonics reaches ``3H``; aliases of
harmonics up to ``3H`` land above ``H`` when ``N > 4H``). ``N ≤ 2H`` cannot represent the
unknowns and is refused.

Non-smooth laws (tyre lift-off, asymmetric dampers, Bouc–Wen's ``|δ̇|``) need no special
treatment: the AFT residual is continuous, only its derivative jumps where a sample crosses a
kink. The central-difference tangent at a sample within ``eps`` of a kink straddles it and
returns the average of the two one-sided slopes — a regularized tangent that affects at most
the few samples next to the kink, so Newton's method still converges (the residual, not the
tangent, decides convergence). The Fourier coefficients of such orbits decay algebraically
(a kink in the force gives ``|c_h| ~ h⁻²`` in the force, ``h⁻⁴`` in positions), so the result
reports :attr:`~ridelab.results.PeriodicOrbit.harmonic_tail` and the time-domain return error
to judge convergence in ``H``.
"""

from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ridelab import validation as V
from ridelab.errors import ConvergenceError, ParameterError
from ridelab.model.system import AssembledSystem, assemble, check_model
from ridelab.nonlinear.forcing import (
    Excitation,
    excitation_of,
    period_samples,
    time_samples,
)
from ridelab.threads import with_one_blas_thread

__all__ = [
    "harmonic_balance",
    "FourierBasis",
    "fourier_basis",
    "default_n_time",
    "AFTSystem",
    "PeriodicProblem",
    "HBProblem",
    "PointData",
    "Forcing",
    "check_harmonics",
    "harmonic_convergence",
]

#: relative residual of a converged HB solution (‖R‖ / ‖ω D C‖)
DEFAULT_TOL = 1e-10
#: transient periods of a time-domain first guess
TRANSIENT_PERIODS = 300


def default_n_time(harmonics: int) -> int:
    """The default number of AFT time samples: the smallest power of two greater than
    ``4·harmonics`` (alias-free for cubic laws)."""
    return 1 << int(4 * harmonics).bit_length()


def check_harmonics(harmonics, n_time) -> tuple[int, int]:
    """Validated ``(H, N)``: ``H >= 1``, ``N > 2H`` (default :func:`default_n_time`)."""
    H = V.integer("harmonics", harmonics)
    if H < 1:
        raise ParameterError(
            f"harmonics = {harmonics!r}: must be an int >= 1 (the number of harmonics H of the "
            "orbit frequency)"
        )
    if n_time is None:
        return H, default_n_time(H)
    N = V.integer("n_time", n_time)
    if N <= 2 * H:
        raise ParameterError(
            f"n_time = {n_time!r}: must be > 2·harmonics = {2 * H} (N time samples cannot "
            f"represent {2 * H + 1} Fourier coefficients); the default is "
            f"{default_n_time(H)} (> 4H, alias-free for cubic laws)"
        )
    return H, N


class FourierBasis:
    """The real Fourier basis of ``H`` harmonics sampled at ``N`` uniform phases
    ``θ_j = 2πj/N`` (build it with :func:`fourier_basis`, cached).

    Attributes
    ----------
    H, N, m : int
        Harmonics, samples and coefficients per state (``m = 2H + 1``).
    theta : ndarray, shape (N,)
        Phases, rad.
    G : ndarray, shape (N, m)
        Synthesis: ``x(θ_j) = G @ C`` for coefficients ``C`` (rows ``c₀, a₁, b₁, a₂, …``).
    P : ndarray, shape (m, N)
        Analysis (the DFT, ``P @ G = I``).
    D : ndarray, shape (m, m)
        Derivative with respect to the phase: ``d/dθ`` of the series is ``D @ C``.
    index : ndarray of int, shape (m,)
        Harmonic index of each coefficient row.
    """

    def __init__(self, H: int, N: int) -> None:
        self.H, self.N, self.m = H, N, 2 * H + 1
        self.theta = 2 * np.pi * np.arange(N) / N
        h = np.arange(1, H + 1)
        G = np.empty((N, self.m))
        G[:, 0] = 1.0
        G[:, 1::2] = np.cos(np.outer(self.theta, h))
        G[:, 2::2] = np.sin(np.outer(self.theta, h))
        P = G.T * (2.0 / N)
        P[0] = 1.0 / N
        D = np.zeros((self.m, self.m))
        D[2 * h - 1, 2 * h] = h
        D[2 * h, 2 * h - 1] = -h
        self.G, self.P, self.D = G, P, D
        self.index = np.concatenate([[0], np.repeat(h, 2)])
        for a in (self.theta, self.G, self.P, self.D, self.index):
            a.flags.writeable = False

    @functools.cache  # noqa: B019 - bases are cached and never collected
    def kron_d(self, n: int) -> np.ndarray:
        """``D ⊗ I_n``: the derivative acting on ``C.ravel()`` of ``n`` states."""
        out = np.kron(self.D, np.eye(n))
        out.flags.writeable = False
        return out

    @functools.cached_property
    def _product_rule(self):
        """The Galerkin blocks as sums of the tangents' Fourier sums ``C_k = Σ J cos kθ / N``
        and ``S_k = Σ J sin kθ / N`` (k = 0 … 2H): the trigonometric product rules
        (``2 cos aθ cos bθ = cos (a−b)θ + cos (a+b)θ`` …) give each block ``(p, q)`` as
        ``s₁ K[i₁] + s₂ K[i₂]`` with ``K = [C_0 … C_2H, S_0 … S_2H]``."""
        H, m = self.H, self.m
        K = 2 * H + 1
        k = np.arange(K)
        W = np.concatenate([np.cos(np.outer(k, self.theta)), np.sin(np.outer(k, self.theta))])
        W /= self.N
        i1, i2 = np.zeros((m, m), int), np.zeros((m, m), int)
        s1, s2 = np.zeros((m, m)), np.zeros((m, m))

        def kind(p):  # (0: constant / 1: cos / 2: sin, harmonic)
            return (0, 0) if p == 0 else ((1, (p + 1) // 2) if p % 2 else (2, p // 2))

        def S(j):  # index and sign of S_j for a signed j
            return K + abs(j), float(np.sign(j))

        for p in range(m):
            rp, a = kind(p)
            for q in range(m):
                rq, b = kind(q)
                w = 1.0 if rp == 0 else 2.0  # the projection's weight
                if rp == 0 or rq == 0:
                    c = a + b  # one of them is 0
                    cos_like = (rp in (0, 1)) and (rq in (0, 1))
                    i1[p, q], s1[p, q] = (c, w) if cos_like else (K + c, w)
                elif rp == 1 and rq == 1:
                    i1[p, q], s1[p, q], i2[p, q], s2[p, q] = abs(a - b), 1.0, a + b, 1.0
                elif rp == 1 and rq == 2:
                    j, sg = S(a - b)
                    i1[p, q], s1[p, q], i2[p, q], s2[p, q] = K + a + b, 1.0, j, -sg
                elif rp == 2 and rq == 1:
                    j, sg = S(a - b)
                    i1[p, q], s1[p, q], i2[p, q], s2[p, q] = K + a + b, 1.0, j, sg
                else:
                    i1[p, q], s1[p, q], i2[p, q], s2[p, q] = abs(a - b), 1.0, a + b, -1.0
        return W, i1, i2, s1[:, :, None], s2[:, :, None]

    def galerkin(self, J: np.ndarray) -> np.ndarray:
        """The Galerkin matrix ``Σ_j P_{·j} J_j Γ_{j·}`` of sampled tangents ``J`` (shape
        (N, n, n)), shape (m·n, m·n) acting on ``C.ravel()``: one product for the tangents'
        Fourier sums up to harmonic 2H, then the product rules (:attr:`_product_rule`)."""
        n = J.shape[1]
        m = self.m
        W, i1, i2, s1, s2 = self._product_rule
        Kx = W @ J.reshape(self.N, n * n)
        B = s1 * Kx[i1] + s2 * Kx[i2]
        return B.reshape(m, m, n, n).transpose(0, 2, 1, 3).reshape(m * n, m * n)

    def amplitudes(self, C: np.ndarray) -> np.ndarray:
        """Harmonic amplitudes of coefficient rows ``C`` (..., m, k): index 0 the mean, then
        ``sqrt(a_h² + b_h²)``, shape (..., H + 1, k)."""
        C = np.asarray(C)
        amp = np.sqrt(C[..., 1::2, :] ** 2 + C[..., 2::2, :] ** 2)
        return np.concatenate([C[..., :1, :], amp], axis=-2)


@functools.lru_cache(maxsize=64)
def fourier_basis(H: int, N: int) -> FourierBasis:
    """The cached :class:`FourierBasis` of ``H`` harmonics on ``N`` samples."""
    return FourierBasis(H, N)


def resample(C: np.ndarray, H: int) -> np.ndarray:
    """Coefficients ``C`` (m', n) truncated or zero-padded to ``H`` harmonics."""
    m = 2 * H + 1
    out = np.zeros((m,) + C.shape[1:])
    k = min(m, C.shape[0])
    out[:k] = C[:k]
    return out


def embed(C: np.ndarray, factor: int) -> np.ndarray:
    """Coefficients of a period-``T`` series written over ``factor·T`` (harmonic ``h`` becomes
    harmonic ``factor·h``)."""
    H = (C.shape[0] - 1) // 2
    out = np.zeros((2 * H * factor + 1,) + C.shape[1:])
    out[0] = C[0]
    for h in range(1, H + 1):
        out[2 * h * factor - 1] = C[2 * h - 1]
        out[2 * h * factor] = C[2 * h]
    return out


@dataclass(frozen=True)
class Forcing:
    """One forced system: the assembled system, its excitation and the forcing frequency (Hz).
    """

    system: AssembledSystem
    excitation: Excitation
    frequency_hz: float


class AFTSystem:
    """The HB equations of one forcing: residual and Jacobian by AFT (module docstring).

    Parameters
    ----------
    forcing : Forcing
        System, excitation and forcing frequency f (Hz).
    basis : FourierBasis
        Harmonics of the orbit frequency ``ω = 2πf/k``.
    subharmonic : int
        Orbit period in forcing periods, k.
    """

    def __init__(self, forcing: Forcing, basis: FourierBasis, subharmonic: int = 1) -> None:
        self.forcing, self.basis, self.k = forcing, basis, subharmonic
        self.system = forcing.system
        self.kernel = forcing.system.kernel
        self.n = forcing.system.n_x
        self.omega = 2 * np.pi * forcing.frequency_hz / subharmonic
        self.period = subharmonic / forcing.frequency_hz
        self.t = basis.theta / self.omega
        self.R, self.RD, self.LOAD = time_samples(
            forcing.system, forcing.excitation, forcing.frequency_hz, self.t
        )

    def samples(self, C):
        """States, state rates and element forces at the AFT samples: ``(ok, X, Ẋ, F)``."""
        X = self.basis.G @ C
        ok, XD, F = self.kernel.evaluate(X, self.R, self.RD, self.LOAD)
        return ok, X, XD, F

    def residual(self, C) -> tuple[np.ndarray, bool]:
        """``R(C)`` (shape (m, n)) and whether the right-hand side could be evaluated."""
        ok, _, XD, _ = self.samples(C)
        return self.omega * (self.basis.D @ C) - self.basis.P @ XD, ok

    def linearize(self, C, eps: float = 1e-7):
        """``(R, ∂R/∂C, ok)``: the residual (m, n) and its Jacobian (m·n, m·n)."""
        ok, X, XD, _ = self.samples(C)
        R = self.omega * (self.basis.D @ C) - self.basis.P @ XD
        J = self.kernel.jacobian(X, self.R, self.RD, self.LOAD, eps=eps)
        Ju = self.omega * self.basis.kron_d(self.n) - self.basis.galerkin(J)
        return R, Ju, ok

    def relative(self, R, C) -> float:
        """Relative residual ``‖R‖ / ‖ω D C‖`` (the unbalanced fraction of the state rates)."""
        den = max(float(np.linalg.norm(self.omega * (self.basis.D @ C))), 1e-300)
        return float(np.linalg.norm(R)) / den

    def signals(self, C, names):
        """Outputs at the AFT samples (N, n_out) from the output map of the named outputs."""
        om = self.system.output_map(names)
        ok, X, XD, F = self.samples(C)
        return outputs_of(self.system, om, X, XD, F, self.R, self.RD)


def outputs_of(system, om, X, XD, F, R, RD) -> np.ndarray:
    """Outputs ``y = S s + y0`` of sampled states, rates, forces and road inputs."""
    n = system.n_dof
    s = np.concatenate(
        [X[:, :n] - system.equilibrium.q, X[:, n : 2 * n], XD[:, n : 2 * n],
         F - system.static_force, R, RD],
        axis=1,
    )  # fmt: skip
    return s @ om.S.T + om.y0


# --- the continuation interface -----------------------------------------------------------
@dataclass(frozen=True)
class PointData:
    """One solved periodic orbit (a continuation point or a single solve).

    Attributes
    ----------
    u : ndarray
        The method's unknowns (HB coefficients ravelled, or the shooting initial state).
    p : float
        Parameter value.
    x0 : ndarray, shape (n_x,)
        State at t = 0.
    coefficients : ndarray, shape (2H+1, n_x)
        State Fourier coefficients (``c₀, a₁, b₁, …``).
    output_coefficients : ndarray, shape (2H+1, n_out)
    t, states, output_values : ndarray
        Time samples over one orbit period.
    residual : float
        Relative residual of the method's equations.
    iterations : int
        Newton iterations.
    converged : bool
    floquet : ndarray of complex, shape (n_x,)
        Floquet multipliers from the kernel's monodromy matrix started at ``x0`` (empty when
        not computed).
    floquet_status : int
        Kernel status of that integration (0 ok).
    hill : ndarray of complex
        Multipliers of Hill's method (HB only, else empty).
    return_error : float
        ``‖x(T) − x0‖ / ‖x amplitude‖`` of the time-domain integration from ``x0``.
    disagreement : float
        Largest distance between matched Hill and Floquet multipliers (NaN if either is
        missing).
    """

    u: np.ndarray
    p: float
    x0: np.ndarray
    coefficients: np.ndarray
    output_coefficients: np.ndarray
    t: np.ndarray
    states: np.ndarray
    output_values: np.ndarray
    residual: float
    iterations: int
    converged: bool
    floquet: np.ndarray
    floquet_status: int
    hill: np.ndarray
    return_error: float
    disagreement: float


class PeriodicProblem(ABC):
    """A one-parameter family of periodic-orbit equations ``R(u, p) = 0`` that the
    continuation engine (:mod:`ridelab.nonlinear.continuation`) follows.

    Parameters
    ----------
    at : callable
        ``p -> Forcing``: the forced system at a parameter value.
    subharmonic : int
        Orbit period in forcing periods.
    outputs : tuple of str
        Outputs to record.
    floquet_steps : int or None
        RK4 steps per forcing period of the monodromy integration (None: automatic).
    """

    method: str

    def __init__(self, at: Callable[[float], Forcing], subharmonic: int, outputs,
                 floquet_steps: int | None) -> None:  # fmt: skip
        self.at = at
        self.k = subharmonic
        self.outputs = outputs
        self.floquet_steps = floquet_steps

    n: int

    @abstractmethod
    def residual(self, u, p) -> tuple[np.ndarray, bool]:
        """``(R, ok)`` flat."""

    @abstractmethod
    def linearize(self, u, p) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(R, R_u, ok)``."""

    @abstractmethod
    def relative(self, R, u, p) -> float:
        """Relative residual."""

    @abstractmethod
    def state_of(self, u, p) -> np.ndarray:
        """Per-state oscillation amplitudes (n_x,) of the orbit, for scaling."""

    @abstractmethod
    def direction_scale(self, du) -> np.ndarray:
        """Per-state magnitudes (n_x,) of a change ``du`` of the unknowns."""

    @abstractmethod
    def expand(self, s) -> np.ndarray:
        """Per-unknown scale from per-state scales ``s`` (n_x,)."""

    @abstractmethod
    def point(self, u, p, iterations, converged, R_u=None, *, hill=True,
              stability=True) -> PointData:  # fmt: skip
        """The analysed orbit at a solution (Floquet and, for HB, Hill unless switched
        off)."""

    @abstractmethod
    def guess(self, p) -> np.ndarray:
        """A first guess at ``p`` (the static equilibrium)."""

    @abstractmethod
    def from_coefficients(self, C, p=None) -> np.ndarray:
        """Unknowns from state Fourier coefficients."""

    @abstractmethod
    def from_orbit(self, orbit) -> np.ndarray:
        """Unknowns from a PeriodicOrbit."""

    @abstractmethod
    def doubling_direction(self, bifurcation, p):
        """``(u, φ)`` at a period doubling of the half-period orbit."""

    def parameter_derivative(self, u, p, R0=None) -> np.ndarray:
        """``∂R/∂p`` by central differences (step ``1e-6·max(|p|, 1e-3)``)."""
        h = 1e-6 * max(abs(p), 1e-3)
        rp, _ = self.residual(u, p + h)
        rm, _ = self.residual(u, p - h)
        return (rp - rm) / (2 * h)


class HBProblem(PeriodicProblem):
    """Harmonic balance as a continuation problem: ``u = C.ravel()``.

    Parameters
    ----------
    at, subharmonic, outputs, floquet_steps
        As :class:`PeriodicProblem`.
    basis : FourierBasis
        Harmonics and samples.
    hill : bool
        Compute Hill's multipliers on every point.
    """

    method = "harmonic-balance"

    def __init__(self, at, basis: FourierBasis, p0: float, subharmonic=1, outputs=None,
                 floquet_steps=None, *, hill=True, floquet=True) -> None:  # fmt: skip
        super().__init__(at, subharmonic, outputs, floquet_steps)
        self.basis = basis
        self.hill_on = hill
        self.floquet_on = floquet
        self._cache: dict[float, AFTSystem] = {}
        first = self.aft(p0)
        self.nx = first.n
        self.n = basis.m * first.n

    def aft(self, p) -> AFTSystem:
        """The AFT system at ``p`` (the last few cached)."""
        key = float(p)
        a = self._cache.get(key)
        if a is None:
            if len(self._cache) > 8:
                self._cache.clear()
            a = AFTSystem(self.at(key), self.basis, self.k)
            self._cache[key] = a
        return a

    def _C(self, u):
        return np.asarray(u).reshape(self.basis.m, self.nx)

    def residual(self, u, p):
        R, ok = self.aft(p).residual(self._C(u))
        return R.ravel(), ok

    def linearize(self, u, p):
        R, J, ok = self.aft(p).linearize(self._C(u))
        return R.ravel(), J, ok

    def relative(self, R, u, p):
        return self.aft(p).relative(R, self._C(u))

    def state_of(self, u, p=None):
        C = self._C(u)
        return np.sqrt(np.sum(C[1:] ** 2, axis=0))

    def direction_scale(self, du):
        return self.state_of(du)

    def expand(self, s):
        return np.tile(s, self.basis.m)

    def guess(self, p) -> np.ndarray:
        """The static equilibrium as harmonic 0 (Newton's first step from it is the linear
        response)."""
        C = np.zeros((self.basis.m, self.nx))
        C[0] = self.aft(p).system.x_static
        return C.ravel()

    def from_coefficients(self, C, p=None) -> np.ndarray:
        """Unknowns from state coefficients of any H (truncated or padded)."""
        return resample(np.asarray(C, float), self.basis.H).ravel()

    def from_orbit(self, orbit) -> np.ndarray:
        """Unknowns from a :class:`~ridelab.results.PeriodicOrbit` (embedded when its period
        divides this problem's)."""
        C = orbit.coefficients
        if orbit.subharmonic != self.k and self.k % orbit.subharmonic == 0:
            C = embed(C, self.k // orbit.subharmonic)
        return self.from_coefficients(C)

    def doubling_direction(self, bifurcation, p):
        """At a period doubling of the half-period orbit: the embedded orbit's unknowns and
        the null vector of the Jacobian restricted to the odd harmonics (the new branch's
        direction)."""
        u = self.from_coefficients(embed(bifurcation.coefficients, 2))
        _, Ju, _ = self.linearize(u, p)
        odd = np.repeat(self.basis.index % 2 == 1, self.nx)
        _, _, Vt = np.linalg.svd(Ju[np.ix_(odd, odd)])
        phi = np.zeros(u.size)
        phi[odd] = Vt[-1]
        return u, phi

    def point(self, u, p, iterations, converged, R_u=None, *, hill=True,
              stability=True) -> PointData:  # fmt: skip
        from ridelab.nonlinear.stability import compare, floquet
        from ridelab.nonlinear.stability import hill as hill_multipliers

        a = self.aft(p)
        C = self._C(u).copy()
        if R_u is None:
            R, J, ok = a.linearize(C)
        else:
            R, J = self.residual(u, p)[0].reshape(C.shape), R_u
        res = a.relative(np.asarray(R).reshape(C.shape), C)
        names = a.system.outputs(self.outputs)
        om = a.system.output_map(names)
        _, X, XD, F = a.samples(C)
        Y = outputs_of(a.system, om, X, XD, F, a.R, a.RD)
        x0 = C[0] + C[1::2].sum(axis=0)
        mu_f, st, ret = np.zeros(0, complex), 0, np.nan
        if stability and self.floquet_on:
            st, mu_f, xT = floquet(a.forcing, x0, self.k, self.floquet_steps)
            if st == 0:
                ret = _return_error(xT, x0, C)
        mu_h = np.zeros(0, complex)
        if stability and hill and self.hill_on:
            mu_h = hill_multipliers(J, a.omega, a.n, self.basis)
        return PointData(
            u=np.array(u, float), p=float(p), x0=x0,
            coefficients=C, output_coefficients=self.basis.P @ Y, t=a.t.copy(), states=X,
            output_values=Y, residual=res, iterations=int(iterations),
            converged=bool(converged), floquet=mu_f, floquet_status=int(st), hill=mu_h,
            return_error=ret, disagreement=compare(mu_h, mu_f),
        )  # fmt: skip


def _return_error(xT, x0, C) -> float:
    """``‖x(T) − x0‖ / ‖amplitude‖`` per state, the largest (states scaled by their
    oscillation so that positions and rates count alike)."""
    amp = np.sqrt(np.sum(np.asarray(C)[1:] ** 2, axis=0))
    scale = np.maximum(amp, 1e-9 * max(float(amp.max()), 1e-300))
    return float(np.max(np.abs(xT - x0) / scale))


# --- Newton ---------------------------------------------------------------------------------
def newton(problem: PeriodicProblem, u0, p, *, tol=DEFAULT_TOL, max_iter=30):
    """Damped Newton on ``R(u, p) = 0`` at fixed ``p``: ``(u, residual, iterations,
    converged, R_u)``."""
    u = np.array(u0, float)
    R, Ju, ok = problem.linearize(u, p)
    r = problem.relative(R, u, p) if ok else np.inf
    for it in range(max_iter + 1):
        if r <= tol:
            return u, r, it, True, Ju
        if it == max_iter or not np.isfinite(r):
            break
        try:
            du = -np.linalg.solve(Ju, R)
        except np.linalg.LinAlgError:
            break
        lam, accepted = 1.0, False
        for _ in range(10):
            un = u + lam * du
            Rn, okn = problem.residual(un, p)
            rn = problem.relative(Rn, un, p) if okn else np.inf
            if np.isfinite(rn) and (rn < r or rn <= tol):
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            break
        u = un
        R, Ju, ok = problem.linearize(u, p)
        r = problem.relative(R, u, p) if ok else np.inf
    return u, r, it, False, Ju


def solve_from(problem: PeriodicProblem, starts, p, *, tol, max_iter):
    """Newton from each labelled first guess ``(label, make)`` in turn (``make()`` returns the
    unknowns, or None when its time-domain run diverged) until one converges: ``(best,
    tried)`` with ``best = (u, residual, iterations, converged, R_u)`` the converged or the
    least-residual result (None if no guess could be made) and ``tried`` the failures."""
    tried, best = [], None
    for label, make in starts:
        u0 = make()
        if u0 is None:
            tried.append(f"{label}: the time-domain run diverged")
            continue
        res = newton(problem, u0, p, tol=tol, max_iter=max_iter)
        if best is None or res[3] or res[1] < best[1]:
            best = res
        if res[3]:
            break
        tried.append(f"{label}: residual {res[1]:.3g} after {res[2]} iterations")
    return best, tried


def check_orbit(name: str, orbit):
    """``orbit`` if it is a :class:`~ridelab.results.PeriodicOrbit` (a first guess)."""
    from ridelab.errors import ParameterTypeError
    from ridelab.results.orbit import PeriodicOrbit

    if not isinstance(orbit, PeriodicOrbit):
        raise ParameterTypeError(
            f"{name} = {V.short(orbit)!r} ({type(orbit).__name__}): expected a PeriodicOrbit "
            "(e.g. branch.orbit(i) or an rl.harmonic_balance result)"
        )
    return orbit


def time_domain_coefficients(forcing: Forcing, x0, subharmonic, H, *, periods, steps=None):
    """Fourier coefficients (2H+1, n_x) of the last ``subharmonic`` forcing periods of an RK4
    run of ``periods`` transient periods from ``x0`` (a first guess), and the kernel status."""
    from ridelab.nonlinear.stability import default_steps

    s = forcing.system
    steps = default_steps(s, forcing.frequency_hz) if steps is None else steps
    R, RD, L = period_samples(s, forcing.excitation, forcing.frequency_hz, steps)
    st, _, _, X, _, _, _ = s.kernel.periodic(
        x0, periods + subharmonic, steps, 1.0 / forcing.frequency_hz, R, RD, L,
        record_from=periods,
    )  # fmt: skip
    if st != 0:
        return None, st
    b = fourier_basis(H, X.shape[0])
    return b.P @ X, 0


# --- public entry point -----------------------------------------------------------------------
@with_one_blas_thread
def harmonic_balance(
    model,
    frequency_hz: float,
    amplitude: float | None = None,
    *,
    excitation: Excitation | None = None,
    harmonics: int = 16,
    n_time: int | None = None,
    subharmonic: int = 1,
    speed: float = 0.0,
    initial_state=None,
    initial_guess=None,
    outputs=None,
    tol: float = DEFAULT_TOL,
    max_iter: int = 30,
    floquet_steps: int | None = None,
    raise_on_failure: bool = True,
):
    """The periodic response of a model to a harmonic excitation by harmonic balance (AFT),
    with Floquet and Hill stability.

    Parameters
    ----------
    model : VehicleModel
        The model (assembled at ``speed`` about its static equilibrium).
    frequency_hz : float
        Forcing frequency f, Hz (> 0).
    amplitude : float, optional
        Road amplitude A, m (``r_j = A·sin(2πf(t − τ_j))`` under every wheel); give it or
        ``excitation``.
    excitation : HarmonicRoad or HarmonicForce, optional
        The excitation (a road with a phase, or a force at a port).
    harmonics : int
        Number of harmonics H of the orbit frequency ``f/subharmonic`` (>= 1).
    n_time : int, optional
        AFT time samples N (> 2H; default the smallest power of two > 4H).
    subharmonic : int
        Orbit period in forcing periods k (1; 2 for a period-2 orbit, …).
    speed : float
        Vehicle speed, m/s (wheel delays ``x_j/speed``; 0: all wheels in phase).
    initial_state : mapping or array, optional
        Start the Newton iteration from the steady state of an RK4 run of 300 periods from
        this state (selects one of coexisting orbits). Default: the linear response about
        the static equilibrium, then that time-domain run from rest if Newton fails.
    initial_guess : PeriodicOrbit, optional
        Start from this orbit's coefficients (truncated or padded to H).
    outputs : sequence of str, optional
        Outputs to record (default all of the model).
    tol : float
        Converged when ``‖R‖ / ‖ω D C‖ <= tol``, - (the unbalanced fraction of the state
        rates).
    max_iter : int
        Newton iterations per start.
    floquet_steps : int, optional
        RK4 steps per forcing period of the monodromy integration (default: ``|λ|_max·h <=
        0.02`` with at least 200).
    raise_on_failure : bool
        Raise :class:`~ridelab.errors.ConvergenceError` when Newton fails (default); else
        return the last iterate with ``converged = False``.

    Returns
    -------
    PeriodicOrbit

    Examples
    --------
    >>> import numpy as np
    >>> import ridelab as rl
    >>> from ridelab.model import at
    >>> from ridelab.model.builders import forced_oscillator
    >>> from ridelab.nonlinear.forcing import HarmonicForce
    >>> duff = forced_oscillator(k1=1.0, k3=0.1, c=0.05)
    >>> force = HarmonicForce(at("mass"), 0.18, np.pi / 2)  # 0.18 cos(ωt)
    >>> orb = rl.harmonic_balance(duff, 1.0 / (2 * np.pi), excitation=force, harmonics=7)
    >>> round(float(orb.harmonics["disp"][1]), 4), orb.stable
    (1.3053, True)
    """
    from ridelab.results.orbit import PeriodicOrbit

    check_model(model)
    f = V.real("frequency_hz", frequency_hz, "Hz", "positive")
    exc = excitation_of(excitation, amplitude)
    H, N = check_harmonics(harmonics, n_time)
    k = V.integer("subharmonic", subharmonic, minimum=1)
    tol = V.real("tol", tol, "", "positive")
    max_iter = V.integer("max_iter", max_iter, minimum=1)
    if floquet_steps is not None:
        floquet_steps = V.integer("floquet_steps", floquet_steps, minimum=4)
    system = assemble(model, speed=speed, require_stable=False)
    forcing = Forcing(system, exc, f)
    problem = HBProblem(lambda p: forcing, fourier_basis(H, N), f, k, system.outputs(outputs),
                        floquet_steps)  # fmt: skip
    starts = []
    if initial_guess is not None:
        check_orbit("initial_guess", initial_guess)
        starts.append(("initial_guess", lambda: problem.from_orbit(initial_guess)))
    if initial_state is not None:
        x0 = system.initial_state(initial_state)
        starts.append(("initial_state", lambda: _td_start(forcing, x0, k, H)))
    else:
        starts.append(("linear response", lambda: problem.guess(f)))
        starts.append(("time domain from rest", lambda: _td_start(forcing, system.x_static,
                                                                   k, H)))  # fmt: skip
    best, tried = solve_from(problem, starts, f, tol=tol, max_iter=max_iter)
    if best is None or not best[3]:
        if raise_on_failure or best is None:
            raise ConvergenceError(
                f"harmonic_balance at frequency_hz = {f!r}: Newton did not reach the relative "
                f"residual tol = {tol:g} ({'; '.join(tried)}); try initial_state=…, more "
                "harmonics, or rl.continuation from a solved point"
            )
    u, r, it, ok, Ju = best
    pt = problem.point(u, f, it, ok, Ju)
    return PeriodicOrbit.from_point(pt, system=system, forcing=forcing, subharmonic=k,
                                    harmonics=H, method="harmonic-balance",
                                    outputs=problem.outputs)  # fmt: skip


def harmonic_convergence(model, frequency_hz: float, amplitude: float | None = None, *,
                         harmonics=(8, 16, 32, 64), **kwargs):  # fmt: skip
    """The convergence in H of one orbit (non-smooth laws converge algebraically): the orbit
    solved with each H in turn, each from the previous one.

    Parameters
    ----------
    model, frequency_hz, amplitude
        As :func:`harmonic_balance` (Hz, m).
    harmonics : sequence of int
        The H to try, increasing.
    **kwargs
        Passed to :func:`harmonic_balance` (``excitation``, ``speed``, ``initial_state`` …).

    Returns
    -------
    pandas.DataFrame
        One row per H: ``n_time``, ``residual`` (-), ``return_error`` (-, the time-domain
        period map's mismatch), ``harmonic_tail`` (-, the largest over states),
        ``change`` (-, the largest change of a state over the period from the previous H,
        over its peak-to-peak), ``stable``, ``stability_disagreement`` (-).
    """
    import pandas as pd

    rows, prev, guess = [], None, kwargs.pop("initial_guess", None)
    for H in harmonics:
        orb = harmonic_balance(model, frequency_hz, amplitude, harmonics=H,
                               initial_guess=guess, **kwargs)  # fmt: skip
        t = np.linspace(0.0, orb.period, 4 * max(harmonics) + 1)[:-1]
        X = orb.evaluate(t)
        change = np.nan
        if prev is not None:
            span = np.maximum(np.ptp(X, axis=0), 1e-300)
            change = float(np.max(np.abs(X - prev) / span))
        tail = max(orb.harmonic_tail[n] for n in orb.state_names)
        rows.append({"harmonics": H, "n_time": orb.t.size, "residual": orb.residual,
                     "return_error": orb.return_error, "harmonic_tail": tail,
                     "change": change, "stable": orb.stable,
                     "stability_disagreement": orb.stability_disagreement})  # fmt: skip
        prev, guess = X, orb
    return pd.DataFrame(rows).set_index("harmonics")


def _td_start(forcing, x0, k, H):
    C, st = time_domain_coefficients(forcing, x0, k, H, periods=TRANSIENT_PERIODS)
    return None if C is None else C.ravel()


