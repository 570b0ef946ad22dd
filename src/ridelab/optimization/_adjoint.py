"""Adjoint gradients of random-response variances: Lyapunov and PEM.

Both routes reduce the derivative of an output variance ``σ_i²`` in any parameter ``p`` to
four fixed *gradient matrices* ``(GA_i, GB_i, GC_i, GD_i)`` of that output, formed once:

    dσ_i²/dp = Σ GA_i ∘ dA + Σ GB_i ∘ dB + GC_i · dCy[i] + GD_i · dDy[i]

(``∘`` the element-wise product), with ``dA, dB, dCy, dDy`` the derivatives of the vehicle's
``ẋ = A x + B u``, ``y = Cy x + Dy u`` (:mod:`ridelab.optimization._matrices`). The cost per
parameter is then a few sums over matrices of the size of ``A``; the expensive solves are one
per output whatever the number of parameters.

Lyapunov
    The augmented system (vehicle + shaping filter + Padé delays, :mod:`ridelab.spectral.lyapunov`)
    ``ẋ_a = A_a x_a + B_w w`` has ``A_a = [[A, B U_s], [0, A_s]]``, ``B_w = [B U_w; B_s]`` and
    the output row ``c_i = [Cy_i, Dy_i U_s]``. With ``A_a P + P A_aᵀ + Q = 0`` (``Q = B_w W
    B_wᵀ``) and the adjoint ``A_aᵀ Λ_i + Λ_i A_a + c_iᵀ c_i = 0``, differentiating
    ``σ_i² = c_i P c_iᵀ`` gives

        dσ_i² = 2 c_i P dc_iᵀ + tr(Λ_i (dA_a P + P dA_aᵀ + dQ))
              = 2 (P c_iᵀ)·dc_i + 2 Σ (Λ_i P) ∘ dA_a + 2 Σ (Λ_i B_w W) ∘ dB_w,

    and the blocks of ``dA_a``, ``dB_w``, ``dc_i`` in ``dA, dB, dCy, dDy`` give the four
    matrices.

PEM
    On the frequency rows ``r`` (frequency × pseudo-excitation) ``x_r = R_r B u_r`` with
    ``R_r = (iω_r I − A)⁻¹``, ``ỹ_r = Cy x_r + Dy u_r`` and ``σ_i² = Σ_r q_r |ỹ_ir|²`` (``q_r``
    the quadrature weights: trapezoidal, or those of the ISO 2631-1 weighted integral).
    With ``dR = R dA R``, ``g_r = q_r ỹ_ir*`` and the adjoint rows ``μ_r = g_r Cy_i R_r``,

        dσ_i² = 2 Re Σ_r [ μ_r (dA x_r + dB u_r) + g_r (dCy_i x_r + dDy_i u_r) ],

    so ``GA = 2 Re μᵀX``, ``GB = 2 Re μᵀU``, ``GC = 2 Re Xᵀg``, ``GD = 2 Re Uᵀg``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridelab.spectral.lyapunov import AugmentedSystem
from ridelab.spectral.pem import modal_basis, modal_decomposition
from ridelab.threads import one_blas_thread

__all__ = ["Gradients", "lyapunov_gradients", "pem_gradients", "quadrature_weights"]


@dataclass(frozen=True)
class Gradients:
    """Variances of outputs and their gradient matrices (module docstring).

    Attributes
    ----------
    variance : ndarray, shape (n_y,)
        Output variances, output unit².
    GA, GB : ndarray, shapes (n_y, n_x, n_x), (n_y, n_x, n_u)
    GC, GD : ndarray, shapes (n_y, n_x), (n_y, n_u)
    GU : ndarray or None, shape (n_y, n_rows, n_u)
        PEM only: the gradient with respect to the input pseudo-excitations (wheels that move).
    extra : dict
        Route-specific data (the Lyapunov route keeps ``P`` and ``Λ`` for moving wheels).
    """

    variance: np.ndarray
    GA: np.ndarray
    GB: np.ndarray
    GC: np.ndarray
    GD: np.ndarray
    GU: np.ndarray | None = None
    extra: dict | None = None

    def dvariance(self, dA, dB, dCy, dDy) -> np.ndarray:
        """``dσ²/dp`` of every output from the matrix derivatives of one parameter."""
        return (
            np.einsum("ijk,jk->i", self.GA, dA)
            + np.einsum("ijk,jk->i", self.GB, dB)
            + np.einsum("ij,ij->i", self.GC, dCy)
            + np.einsum("ij,ij->i", self.GD, dDy)
        )


#: relative size of an iterative-refinement correction below which it stops
REFINE_TOL = 1e-13
#: most refinement steps of a Lyapunov solve
REFINE_STEPS = 3


class LyapunovSolver:
    """Solves ``A X + X Aᵀ + Q = 0`` and ``Aᵀ X + X A + Q = 0`` for many ``Q`` with one real
    Schur decomposition ``A = U T Uᵀ`` (LAPACK ``dtrsyl`` on the quasi-triangular ``T``: the
    Bartels–Stewart algorithm of :func:`scipy.linalg.solve_continuous_lyapunov`, its
    factorization shared), each solution iteratively refined.

    A single Bartels–Stewart solve leaves a solution error that a residual correction removes:
    on the 112-state full car with Padé delays the adjoint ``Λ`` of an acceleration is off by
    ~1e-6 relative after one solve, and a gradient with it by ~5e-7. Each step solves the
    equation for the residual and adds the correction, until it is below ``1e-13·|X|`` (at most
    3 steps).
    """

    def __init__(self, A: np.ndarray) -> None:
        from scipy.linalg import schur

        self.A = np.asarray(A, float)
        self.T, self.U = schur(self.A, output="real")

    def _solve(self, Q: np.ndarray, transpose: bool) -> np.ndarray:
        from scipy.linalg.lapack import dtrsyl

        U, T = self.U, self.T
        F = -(U.T @ Q @ U)
        # A X + X Aᵀ = −Q  <=>  T Y + Y Tᵀ = −Uᵀ Q U;  Aᵀ X + X A = −Q  <=>  Tᵀ Y + Y T = …
        trana, tranb = ("T", "N") if transpose else ("N", "T")
        Y, scale, info = dtrsyl(T, T, F, trana=trana, tranb=tranb)
        if info < 0:  # pragma: no cover - an argument error
            raise RuntimeError(f"dtrsyl: argument {-info} is illegal")
        return U @ (Y / scale) @ U.T

    def solve(self, Q: np.ndarray, *, transpose: bool = False) -> np.ndarray:
        """``X`` with ``A X + X Aᵀ + Q = 0`` (``transpose``: ``Aᵀ X + X A + Q = 0``)."""
        A = self.A.T if transpose else self.A
        X = self._solve(Q, transpose)
        for _ in range(REFINE_STEPS):
            E = self._solve(A @ X + X @ A.T + Q, transpose)
            X = X + E
            if np.abs(E).max() <= REFINE_TOL * np.abs(X).max():
                break
        return 0.5 * (X + X.T)


def lyapunov_gradients(aug: AugmentedSystem, Cy: np.ndarray, Dy: np.ndarray, names) -> Gradients:
    """Variances and gradient matrices on the Lyapunov route: the covariance and one adjoint
    per output (one Schur decomposition, each solve refined: :class:`LyapunovSolver`)."""
    nx = aug.n_vehicle
    Ca = aug.output_matrices(Cy, Dy, list(names))  # raises on white-noise feedthrough
    with one_blas_thread():
        solver = LyapunovSolver(aug.A)
        P = solver.solve(aug.Bw @ aug.W @ aug.Bw.T)
        variance = np.clip(np.einsum("ij,jk,ik->i", Ca, P, Ca), 0.0, None)
        ny, nu = Cy.shape[0], Dy.shape[1]
        GA = np.empty((ny, nx, nx))
        GB = np.empty((ny, nx, nu))
        GC = np.empty((ny, nx))
        GD = np.empty((ny, nu))
        lams = []
        BwW = aug.Bw @ aug.W
        for i in range(ny):
            c = Ca[i]
            lam = solver.solve(np.outer(c, c), transpose=True)
            lams.append(lam)
            LP = 2.0 * (lam @ P)
            LB = 2.0 * (lam @ BwW)
            Pc = 2.0 * (P @ c)
            GA[i] = LP[:nx, :nx]
            # dA_a[:nx, nx:] = dB U_s and dB_w[:nx] = dB U_w
            GB[i] = LP[:nx, nx:] @ aug.Us.T + LB[:nx] @ aug.Uw.T
            GC[i] = Pc[:nx]
            GD[i] = aug.Us @ Pc[nx:]  # dc_i[nx:] = dDy_i U_s
    return Gradients(variance, GA, GB, GC, GD, extra={"P": P, "lam": lams, "Ca": Ca})


def lyapunov_moved(grad: Gradients, plus: AugmentedSystem, minus: AugmentedSystem,
                   Ca_plus: np.ndarray, Ca_minus: np.ndarray, h: float) -> np.ndarray:  # fmt: skip
    """``dσ²/dp`` from the augmented systems at ``p ± h`` (a parameter that moves the wheels:
    the delays' Padé states change too), with the nominal ``P`` and ``Λ`` of ``grad``."""
    assert grad.extra is not None
    P, lams, Ca = grad.extra["P"], grad.extra["lam"], grad.extra["Ca"]
    dAa = (plus.A - minus.A) / (2.0 * h)
    dBw = (plus.Bw - minus.Bw) / (2.0 * h)
    dCa = (Ca_plus - Ca_minus) / (2.0 * h)
    W = plus.W
    Bw = 0.5 * (plus.Bw + minus.Bw)
    dQ = dBw @ W @ Bw.T + Bw @ W @ dBw.T
    out = np.empty(len(lams))
    for i, lam in enumerate(lams):
        out[i] = 2.0 * (P @ Ca[i]) @ dCa[i] + 2.0 * np.sum((lam @ P) * dAa) + np.sum(lam * dQ)
    return out


def quadrature_weights(f: np.ndarray, magnitude=None, band=None) -> np.ndarray:
    """Weights ``q`` with ``∫ |W|² G df ≈ q·G(f)`` on the grid ``f`` (Hz).

    Without ``magnitude`` and ``band``: the trapezoidal rule on ``f``. With them: the rule of
    :func:`ridelab.comfort.weighted_rms_from_psd` — the trapezoidal rule on the grid restricted
    to ``band`` (Hz), where a band edge between grid points joins the grid with ``G``
    interpolated linearly and ``|W|`` evaluated exactly — written as weights on ``G(f)``
    (the integral is linear in ``G``).
    """
    f = np.asarray(f, float)
    if band is None:
        lo, hi = float(f[0]), float(f[-1])
    else:
        lo, hi = max(float(band[0]), float(f[0])), min(float(band[1]), float(f[-1]))
    inside = np.flatnonzero((f > lo) & (f < hi))
    ff = np.concatenate(([lo], f[inside], [hi]))
    d = np.diff(ff)
    tw = np.zeros(ff.size)
    tw[:-1] += 0.5 * d
    tw[1:] += 0.5 * d
    if magnitude is not None:
        tw = tw * np.asarray(magnitude(ff), float) ** 2
    q = np.zeros(f.size)
    q[inside] += tw[1:-1]
    for x, wgt in ((lo, tw[0]), (hi, tw[-1])):
        j = int(np.clip(np.searchsorted(f, x, side="right") - 1, 0, f.size - 2))
        t = (x - f[j]) / (f[j + 1] - f[j])
        q[j] += (1.0 - t) * wgt
        q[j + 1] += t * wgt
    return q


def pem_gradients(A, B, Cy, Dy, U, f, quadratures, *, moving: bool = False):
    """Variances and gradient matrices on the PEM route, one set per quadrature.

    Parameters
    ----------
    A, B, Cy, Dy : ndarray
        The vehicle's linear system.
    U : ndarray, shape (n_f, m, n_u)
        Input pseudo-excitations (:func:`ridelab.spectral.response.road_pseudo_excitations`).
    f : ndarray, shape (n_f,)
        Hz.
    quadratures : sequence of (ndarray (n_f,), ndarray of int)
        Per metric: the frequency weights and the output rows it applies to.
    moving : bool
        Also form ``GU`` (for parameters that move the wheels).

    Returns
    -------
    list of Gradients
    """
    nf, m, nu = U.shape
    rows = U.reshape(nf * m, nu)
    w = np.repeat(2 * np.pi * np.asarray(f, float), m)
    out = []
    with one_blas_thread():
        basis = modal_basis(A, "auto", modal_decomposition(A))
        if basis is not None:
            lam, V, Vinv = basis
            den = 1j * w[:, None] - lam[None, :]
            eta = (rows @ (Vinv @ B).T) / den
            X = eta @ V.T
        else:  # an ill-conditioned eigenbasis: batched solves
            lhs = 1j * w[:, None, None] * np.eye(A.shape[0]) - A[None]
            X = np.linalg.solve(lhs, (rows @ B.T)[:, :, None])[:, :, 0]
        Y = X @ Cy.T + rows @ Dy.T
        for qf, idx in quadratures:
            q = np.repeat(np.asarray(qf, float), m)
            idx = np.asarray(idx, dtype=np.int64)
            ny = idx.size
            variance = q @ (Y[:, idx].real ** 2 + Y[:, idx].imag ** 2)
            GA = np.empty((ny, A.shape[0], A.shape[0]))
            GB = np.empty((ny, A.shape[0], nu))
            GC = np.empty((ny, A.shape[0]))
            GD = np.empty((ny, nu))
            GU = np.empty((ny, rows.shape[0], nu), complex) if moving else None
            for k, i in enumerate(idx):
                g = q * np.conj(Y[:, i])
                if basis is not None:
                    mu = ((g[:, None] * (Cy[i] @ V)[None, :]) / den) @ Vinv
                else:
                    rhs = (g[:, None] * Cy[i][None, :])[:, :, None]
                    mu = np.linalg.solve(np.swapaxes(lhs, 1, 2), rhs)[:, :, 0]
                GA[k] = 2.0 * (mu.T @ X).real
                GB[k] = 2.0 * (mu.T @ rows).real
                GC[k] = 2.0 * (X.T @ g).real
                GD[k] = 2.0 * (rows.T @ g).real
                if GU is not None:
                    GU[k] = 2.0 * (mu @ B + g[:, None] * Dy[i][None, :])
            out.append(Gradients(variance, GA, GB, GC, GD, GU))
    return out
