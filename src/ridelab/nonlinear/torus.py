"""The two-frequency Fourier basis of an invariant torus and its alternating frequency–time
(AFT) equations: the numerical core of quasi-periodic harmonic balance
(:mod:`ridelab.nonlinear.quasi_periodic`).

A quasi-periodic state ``x(t) = X(ω₁t, ω₂t)`` is a function on the torus
``(θ₁, θ₂) ∈ [0, 2π)²``, written with the wave vectors ``k = (k₁, k₂)`` of a truncation set
``K`` as coefficient rows ``C = [c₀, a_1, b_1, a_2, b_2, …]`` (shape (m, n_x))::

    X(θ) = c₀ + Σ_{j≥1} a_j cos(k_j·θ) + b_j sin(k_j·θ)

``K`` holds one of each pair ``±k`` (``k₁ > 0``, or ``k₁ = 0`` and ``k₂ > 0``), ``(0, 0)``
first. Two truncations:

``"box"``
    ``|k₁| <= H₁`` and ``|k₂| <= H₂``: ``m = (2H₁+1)(2H₂+1)`` coefficients per state;
``"diamond"``
    ``|k₁|/H₁ + |k₂|/H₂ <= 1`` (the combination tones of total order up to ``H``), about half
    as many.

AFT on the ``N₁ × N₂`` grid ``θ = (2πi/N₁, 2πl/N₂)`` (sample ``s = i·N₂ + l``): the
coefficients go to the grid ``X = G C``, the compiled kernel evaluates the right-hand side at
every sample in one batched call (:meth:`ridelab.kernels.Kernel.evaluate`, the road input a
function of ``θ₁ = ω₁t`` only) and the projection ``P = G⁺`` brings it back::

    R(C, ω₂) = (ω₁ D₁ + ω₂ D₂) C − P f(G C)

with ``D₁``, ``D₂`` the derivatives with respect to ``θ₁`` and ``θ₂``. ``P G = I`` needs
``N₁ > 2H₁`` and ``N₂ > 2H₂``; the defaults are :func:`~ridelab.nonlinear.aft.default_n_time`
of each ``H`` (alias-free for cubic laws, as in one dimension).
"""

from __future__ import annotations

import functools

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError
from ridelab.nonlinear.aft import Forcing, default_n_time, outputs_of
from ridelab.nonlinear.forcing import time_samples

__all__ = ["TorusBasis", "torus_basis", "check_torus_harmonics", "TorusAFT", "TRUNCATIONS"]

TRUNCATIONS = ("box", "diamond")


def check_torus_harmonics(harmonics, n_time) -> tuple[tuple[int, int], tuple[int, int]]:
    """Validated ``((H₁, H₂), (N₁, N₂))``: two ints ``>= 1`` and, if given, two sample counts
    ``N_i > 2H_i`` (default :func:`~ridelab.nonlinear.aft.default_n_time`)."""
    hs = _pair("harmonics", harmonics, "(H1, H2): harmonics of the forcing and of the "
               "self-excited frequency")  # fmt: skip
    what = ("the forcing frequency", "the self-excited frequency")
    H = []
    for i in range(2):
        h = V.integer(f"harmonics[{i}]", hs[i])
        if h < 1:
            raise ParameterError(
                f"harmonics = {V.short(harmonics)!r}: H{i + 1} = {h} must be an int >= 1 (the "
                f"harmonics of {what[i]})"
            )
        H.append(h)
    if n_time is None:
        return (H[0], H[1]), (default_n_time(H[0]), default_n_time(H[1]))
    ns = _pair("n_time", n_time, "(N1, N2): the torus grid")
    N = []
    for i in range(2):
        n = V.integer(f"n_time[{i}]", ns[i])
        if n <= 2 * H[i]:
            raise ParameterError(
                f"n_time = {V.short(n_time)!r}: N{i + 1} = {n} must be > 2·H{i + 1} = "
                f"{2 * H[i]} (the grid cannot represent the harmonics); the default is "
                f"{default_n_time(H[i])} (> 4H, alias-free for cubic laws)"
            )
        N.append(n)
    return (H[0], H[1]), (N[0], N[1])


def _pair(name, value, what):
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != 2:
        raise ParameterError(f"{name} = {V.short(value)!r}: must be a pair {what}")
    return tuple(value)


def wave_vectors(H1: int, H2: int, truncation: str) -> np.ndarray:
    """The wave vectors ``K`` (shape (n_k, 2), ``(0, 0)`` first, then one of each ``±k``
    ordered by ``|k₁| + |k₂|``, then ``k₁``, then ``k₂``)."""
    ks = []
    for k1 in range(0, H1 + 1):
        for k2 in range(-H2, H2 + 1):
            if k1 == 0 and k2 <= 0:
                continue
            if truncation == "diamond" and k1 / H1 + abs(k2) / H2 > 1 + 1e-12:
                continue
            ks.append((k1, k2))
    ks.sort(key=lambda k: (abs(k[0]) + abs(k[1]), k[0], k[1]))
    return np.array([(0, 0), *ks], dtype=int)


class TorusBasis:
    """The real two-frequency Fourier basis sampled on the ``N₁ × N₂`` torus grid (build it
    with :func:`torus_basis`, cached).

    Attributes
    ----------
    H, N : tuple of int
        Harmonics ``(H₁, H₂)`` and samples ``(N₁, N₂)``.
    truncation : str
        ``"box"`` or ``"diamond"`` (module docstring).
    k : ndarray of int, shape (n_k, 2)
        Wave vectors, ``(0, 0)`` first.
    m : int
        Coefficients per state, ``2·n_k − 1``.
    theta1, theta2 : ndarray, shape (N₁·N₂,)
        Grid phases of every sample, rad.
    G : ndarray, shape (N₁·N₂, m)
        Synthesis ``X = G C``.
    P : ndarray, shape (m, N₁·N₂)
        Analysis (``P G = I``).
    D1, D2 : ndarray, shape (m, m)
        Derivatives with respect to ``θ₁`` and ``θ₂`` acting on coefficient rows.
    """

    def __init__(self, H: tuple[int, int], N: tuple[int, int], truncation: str = "box") -> None:
        self.H, self.N, self.truncation = H, N, truncation
        self.k = wave_vectors(H[0], H[1], truncation)
        self.m = 2 * len(self.k) - 1
        t1 = 2 * np.pi * np.arange(N[0]) / N[0]
        t2 = 2 * np.pi * np.arange(N[1]) / N[1]
        self.theta1 = np.repeat(t1, N[1])
        self.theta2 = np.tile(t2, N[0])
        self.G = self.synthesis(self.theta1, self.theta2)
        n_s = self.G.shape[0]
        P = self.G.T * (2.0 / n_s)
        P[0] = 1.0 / n_s
        self.P = P
        self.D1 = self._derivative(self.k[:, 0])
        self.D2 = self._derivative(self.k[:, 1])
        for a in (self.k, self.theta1, self.theta2, self.G, self.P, self.D1, self.D2):
            a.flags.writeable = False

    def _derivative(self, kk) -> np.ndarray:
        D = np.zeros((self.m, self.m))
        j = np.arange(1, len(self.k))
        D[2 * j - 1, 2 * j] = kk[1:]
        D[2 * j, 2 * j - 1] = -kk[1:]
        return D

    def synthesis(self, theta1, theta2) -> np.ndarray:
        """The basis at phases ``(θ₁, θ₂)`` (rad, equal shapes (s,)): shape (s, m)."""
        phase = np.outer(theta1, self.k[1:, 0]) + np.outer(theta2, self.k[1:, 1])
        G = np.empty((phase.shape[0], self.m))
        G[:, 0] = 1.0
        G[:, 1::2] = np.cos(phase)
        G[:, 2::2] = np.sin(phase)
        return G

    def galerkin(self, J: np.ndarray) -> np.ndarray:
        """``Σ_s P_{·s} J_s G_{s·}`` of sampled tangents ``J`` (shape (N₁N₂, n, n)), shape
        (m·n, m·n) acting on ``C.ravel()``."""
        n = J.shape[1]
        B = np.empty((self.m, n, self.m, n))
        for i in range(n):
            for c in range(n):
                B[:, i, :, c] = self.P @ (J[:, i, c, None] * self.G)
        return B.reshape(self.m * n, self.m * n)

    def amplitudes(self, C: np.ndarray) -> np.ndarray:
        """Amplitudes per wave vector of coefficient rows ``C`` (m, n): index 0 the mean
        ``c₀`` (signed), index ``j`` ``sqrt(a_j² + b_j²)``; shape (n_k, n)."""
        C = np.asarray(C)
        amp = np.sqrt(C[1::2] ** 2 + C[2::2] ** 2)
        return np.concatenate([C[:1], amp], axis=0)

    def index_of(self, k1: int, k2: int) -> int:
        """Row of ``k = (k₁, k₂)`` in :attr:`k` (``-k`` is the same pair)."""
        if k1 < 0 or (k1 == 0 and k2 < 0):
            k1, k2 = -k1, -k2
        hit = np.flatnonzero((self.k[:, 0] == k1) & (self.k[:, 1] == k2))
        if hit.size == 0:
            raise ParameterError(f"wave vector ({k1}, {k2}) is not in the truncation set")
        return int(hit[0])

    def shift_theta2(self, C: np.ndarray, phi: float) -> np.ndarray:
        """Coefficients of ``X(θ₁, θ₂ + φ)`` (φ in rad)."""
        C = np.asarray(C, float)
        z = C[1::2] - 1j * C[2::2]
        z = z * np.exp(1j * self.k[1:, 1] * phi)[:, None]
        out = C.copy()
        out[1::2], out[2::2] = z.real, -z.imag
        return out

    def resample(self, C: np.ndarray, k_other) -> np.ndarray:
        """Coefficients ``C`` of the wave vectors ``k_other`` (shape (n_k', 2), ``(0, 0)``
        first) written in this basis (shared wave vectors copied, the others zero)."""
        out = np.zeros((self.m,) + np.shape(C)[1:])
        out[0] = C[0]
        pos = {tuple(k): j for j, k in enumerate(self.k)}
        for j, k in enumerate(np.asarray(k_other)[1:], start=1):
            i = pos.get(tuple(k))
            if i is not None:
                out[2 * i - 1], out[2 * i] = C[2 * j - 1], C[2 * j]
        return out


@functools.lru_cache(maxsize=32)
def torus_basis(H: tuple[int, int], N: tuple[int, int], truncation: str = "box") -> TorusBasis:
    """The cached :class:`TorusBasis` of harmonics ``H``, samples ``N`` and a truncation."""
    return TorusBasis((int(H[0]), int(H[1])), (int(N[0]), int(N[1])), truncation)


class TorusAFT:
    """The quasi-periodic HB equations of one forcing on the torus grid (module docstring).

    Parameters
    ----------
    forcing : Forcing
        System, excitation and forcing frequency ``f₁`` (Hz); ``ω₁ = 2πf₁``.
    basis : TorusBasis
        Wave vectors and grid.
    """

    def __init__(self, forcing: Forcing, basis: TorusBasis) -> None:
        self.forcing, self.basis = forcing, basis
        self.system = forcing.system
        self.kernel = forcing.system.kernel
        self.n = forcing.system.n_x
        self.omega1 = 2 * np.pi * forcing.frequency_hz
        self.R, self.RD, self.LOAD = self.forcing_at(basis.theta1)

    def forcing_at(self, theta1):
        """Road input, rate and load at forcing phases ``θ₁`` (rad): ``(R, RD, LOAD)``."""
        t = np.asarray(theta1, float) / self.omega1
        return time_samples(self.system, self.forcing.excitation, self.forcing.frequency_hz, t)

    def rate_operator(self, omega2: float) -> np.ndarray:
        """``ω₁ D₁ + ω₂ D₂`` (rad/s): the time derivative acting on coefficient rows."""
        return self.omega1 * self.basis.D1 + omega2 * self.basis.D2

    def samples(self, C):
        """``(ok, X, Ẋ, F)``: states, state rates and element forces on the grid."""
        X = self.basis.G @ C
        ok, XD, F = self.kernel.evaluate(X, self.R, self.RD, self.LOAD)
        return ok, X, XD, F

    def residual(self, C, omega2) -> tuple[np.ndarray, bool]:
        """``R(C, ω₂)`` (shape (m, n)) and whether the right-hand side could be evaluated."""
        ok, _, XD, _ = self.samples(C)
        return self.rate_operator(omega2) @ C - self.basis.P @ XD, ok

    def linearize(self, C, omega2, eps: float = 1e-7):
        """``(R, ∂R/∂C, ∂R/∂ω₂, ok)``: shapes (m, n), (m·n, m·n), (m·n,)."""
        ok, X, XD, _ = self.samples(C)
        R = self.rate_operator(omega2) @ C - self.basis.P @ XD
        J = self.kernel.jacobian(X, self.R, self.RD, self.LOAD, eps=eps)
        eye = np.eye(self.n)
        Ju = np.kron(self.rate_operator(omega2), eye) - self.basis.galerkin(J)
        return R, Ju, (self.basis.D2 @ C).ravel(), ok

    def scale(self, C, omega2) -> float:
        """``‖(ω₁D₁ + ω₂D₂) C‖``: the size of the state rates, for relative residuals."""
        return max(float(np.linalg.norm(self.rate_operator(omega2) @ C)), 1e-300)

    def defect(self, C, omega2, refine: int = 2) -> float:
        """The ODE defect of the truncated series: on a grid ``refine`` times finer in each
        direction, the RMS of ``Ẋ_series − f(X_series)`` per state over the RMS of the state's
        rate, the largest over the states, -. Unlike the Galerkin residual (zero at a converged
        solution) it measures the truncation error and falls as ``(H₁, H₂)`` grow."""
        b = self.basis
        fine = torus_basis(b.H, (refine * b.N[0], refine * b.N[1]), b.truncation)
        X = fine.G @ C
        XDs = fine.G @ (self.rate_operator(omega2) @ C)
        R, RD, L = self.forcing_at(fine.theta1)
        ok, XD, _ = self.kernel.evaluate(X, R, RD, L)
        if not ok:
            return float("inf")
        rms = np.sqrt(np.mean((XDs - XD) ** 2, axis=0))
        ref = np.sqrt(np.mean((XDs - XDs.mean(axis=0)) ** 2, axis=0))
        ref = np.maximum(ref, 1e-12 * max(float(ref.max()), 1e-300))
        return float(np.max(rms / ref))

    def signals(self, C, names) -> np.ndarray:
        """Outputs on the grid (N₁N₂, n_out) of the named outputs."""
        om = self.system.output_map(names)
        _, X, XD, F = self.samples(C)
        return outputs_of(self.system, om, X, XD, F, self.R, self.RD)
