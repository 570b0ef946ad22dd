"""The real Fourier basis and the alternating frequency–time (AFT) equations of one forcing:
the numerical core of harmonic balance (:mod:`ridelab.nonlinear.harmonic_balance`).

A state ``x(t)`` of one orbit period ``T = k/f`` is written with ``H`` harmonics of
``ω = 2πf/k`` as coefficient rows ``C = [c₀, a₁, b₁, a₂, …]`` (shape (2H+1, n_x)). AFT: the
coefficients go to ``N`` uniform time samples ``x(t_j) = Γ C``, the compiled kernel evaluates
the right-hand side at all of them in one batched call (:meth:`ridelab.kernels.Kernel.evaluate`)
and the projection ``P = Γ⁺`` (the exact discrete Fourier transform) brings ``f`` back::

    R(C) = ω D C − P f(Γ C)        ∂R/∂C = ω D ⊗ I − Σ_j P_{·j} J(t_j) Γ_{j·}

with ``D`` the derivative of the real Fourier basis and ``J(t_j) = ∂f/∂x`` the elements'
tangents at the samples (:meth:`ridelab.kernels.Kernel.jacobian`, central differences of the
compiled right-hand side). ``N`` defaults to the smallest power of two greater than ``4H``,
which is alias-free for cubic laws (a cubic of ``H`` harmonics reaches ``3H``; aliases of
harmonics up to ``3H`` land above ``H`` when ``N > 4H``). ``N ≤ 2H`` cannot represent the
unknowns and is refused.

Cost per Newton step (n states, m = 2H + 1 coefficients per state, N ≈ 8H samples): the
residual's AFT is two dense products of O(N·m·n) = O(H²·n) and one batched kernel call of
O(N); an FFT would make the products O(H log H · n), but at the H of practice (4 … 64) numpy's
FFT is 1.3–11× slower than the dense products (measured by
``benchmarks/test_harmonic_balance.py``), so the products stay. The Jacobian has (m·n)²
entries, so its assembly (:meth:`FourierBasis.galerkin`) is O(H²·n²) at best, and the dense
LU solve of that (m·n)² system is O(H³·n³) whatever the AFT does: above H ≈ 16 a Newton step
grows faster than H log H.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError
from ridelab.model.system import AssembledSystem
from ridelab.nonlinear.forcing import Excitation, time_samples

__all__ = [
    "FourierBasis",
    "fourier_basis",
    "default_n_time",
    "check_harmonics",
    "resample",
    "embed",
    "Forcing",
    "AFTSystem",
    "outputs_of",
]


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

    @functools.cache  # noqa: B019 - bases are cached and never collected
    def _gather(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Flat indices, in the layout of the Galerkin matrix of ``n`` states, into the
        signed table ``[K, −K, 2K, 0]`` (:meth:`galerkin`) of the product rules' two terms:
        entry ``(p·n+i, q·n+j)`` is ``s₁ K[i₁, i·n+j] + s₂ K[i₂, i·n+j]`` with the signs
        ``s₁ ∈ {1, 2}`` and ``s₂ ∈ {−1, 0, 1}`` of :attr:`_product_rule` chosen by the table's
        part (``s₂ = 0``: the zero at the table's end)."""
        m, nn = self.m, n * n
        _, i1, i2, s1, s2 = self._product_rule
        size = (2 * self.H + 1) * 2 * nn  # one part of the table: K of shape (2(2H+1), n²)
        ij = (np.arange(n)[:, None] * n + np.arange(n)[None, :])[None, :, None, :]
        part1 = np.where(s1[:, :, 0] == 2.0, 2, 0)
        part2 = np.where(s2[:, :, 0] < 0.0, 1, 0)
        f1 = (part1 * size + i1 * nn)[:, None, :, None] + ij
        f2 = (part2 * size + i2 * nn)[:, None, :, None] + ij
        f2 = np.where((s2[:, :, 0] == 0.0)[:, None, :, None], 3 * size, f2)
        out = (f1.reshape(m * n, m * n), f2.reshape(m * n, m * n))
        for a in out:
            a.flags.writeable = False
        return out

    def galerkin(self, J: np.ndarray) -> np.ndarray:
        """The Galerkin matrix ``Σ_j P_{·j} J_j Γ_{j·}`` of sampled tangents ``J`` (shape
        (N, n, n)), shape (m·n, m·n) acting on ``C.ravel()``: one product for the tangents'
        Fourier sums ``K`` up to harmonic 2H, then the product rules (:attr:`_product_rule`)
        as two gathers from the signed table ``[K, −K, 2K, 0]`` straight into the matrix's
        layout (:meth:`_gather`; the same numbers as ``s₁ K[i₁] + s₂ K[i₂]``, without the
        broadcast products and the block transpose)."""
        n = J.shape[1]
        W = self._product_rule[0]
        Kx = (W @ J.reshape(self.N, n * n)).ravel()
        table = np.concatenate([Kx, -Kx, 2.0 * Kx, [0.0]])
        f1, f2 = self._gather(n)
        out = table.take(f1)
        out += table.take(f2)
        return out

    @functools.cache  # noqa: B019 - bases are cached and never collected
    def _d_entries(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The non-zero entries of ``D ⊗ I_n``: ``(flat index, value)``."""
        d = self.kron_d(n).ravel()
        idx = np.flatnonzero(d)
        return idx, d[idx]

    def rate_jacobian(self, J: np.ndarray, omega: float) -> np.ndarray:
        """``ω D ⊗ I − Σ_j P_{·j} J_j Γ_{j·}``: the HB Jacobian ``∂R/∂C`` of sampled tangents
        ``J`` (N, n, n) at the orbit frequency ``omega`` (rad/s), shape (m·n, m·n); the
        Galerkin matrix (:meth:`galerkin`) negated in place and the derivative's ``2H·n``
        non-zeros added."""
        n = J.shape[1]
        out = self.galerkin(J)
        np.negative(out, out=out)
        idx, val = self._d_entries(n)
        flat = out.reshape(-1)
        flat[idx] += omega * val
        return out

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
        return R, self.basis.rate_jacobian(J, self.omega), ok

    def relative(self, R, C) -> float:
        """Relative residual ``‖R‖ / max(‖ω D C‖, ‖P f‖)``: the unbalanced fraction of the
        state rates, scaled by the larger of the two terms that balance (``ω D C`` and
        ``P f = ω D C − R``; they agree at a solution, so the measure is ``‖R‖ / ‖ω D C‖``
        there, and a first guess without oscillation, ``D C = 0``, has the scaled residual 1
        instead of ``‖R‖ / 0``)."""
        dc = self.omega * (self.basis.D @ C)
        den = max(float(np.linalg.norm(dc)), float(np.linalg.norm(dc - np.reshape(R, dc.shape))),
                  1e-300)  # fmt: skip
        return float(np.linalg.norm(R)) / den

    def signals(self, C, names):
        """Outputs at the AFT samples (N, n_out) from the output map of the named outputs."""
        om = self.system.output_map(names)
        ok, X, XD, F = self.samples(C)
        return outputs_of(self.system, om, X, XD, F, self.R, self.RD)


def outputs_of(system, om, X, XD, F, R, RD) -> np.ndarray:
    """Outputs ``y = S s + y0`` of sampled states, rates, forces and road inputs."""
    n = system.n_dof
    s = system.signals(dq=X[:, :n] - system.equilibrium.q, qd=X[:, n : 2 * n],
                       qdd=XD[:, n : 2 * n], df=F - system.static_force, r=R, rd=RD)  # fmt: skip
    return s @ om.S.T + om.y0

