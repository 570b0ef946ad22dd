"""Pseudo-excitation method (Lin's PEM), batched over frequency.

For a linear system ``ẋ = A x + B u``, ``y = C x + D u`` driven by a stationary random input
with one-sided cross-spectral matrix ``S(f)`` (n_in × n_in, Hermitian), PEM writes
``S(f) = Σ_k p_k(f) p_k(f)^H`` (its eigendecomposition, ``p_k = √λ_k ψ_k``) and solves the
system once per *pseudo-excitation* ``p_k e^{iωt}``:

    ỹ_k(f) = [C (iωI − A)⁻¹ B + D] p_k(f),      G_yy(f) = Σ_k ỹ_k ỹ_k^H.

``G_yy[i, j] = E[Y_i Y_j*]`` is one-sided per Hz, so ``∫ Re G_yy df`` is the covariance.

Three interchangeable solvers, selected by ``solver``:

``"modal"``
    one eigendecomposition ``A = V Λ V⁻¹``, then ``(iωI − A)⁻¹ = V (iωI − Λ)⁻¹ V⁻¹``: O(n²)
    work per frequency, all frequencies in a few batched matrix products;
``"solve"``
    batched ``numpy.linalg.solve`` of ``(iωI − A) X = E`` over frequency (O(n³) per frequency,
    robust for defective or ill-conditioned eigenvectors);
``"loop"``
    a Python loop of ``numpy.linalg.solve`` per frequency (the baseline of the benchmarks).

``"auto"`` (default) takes the modal path unless the eigenvector matrix is ill-conditioned
(``cond(V) > 1e8``), then falls back to ``"solve"``. BLAS runs on one thread inside these
solvers (threadpoolctl): for these small matrices threaded BLAS is slower.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ridelab.errors import parameter_error
from ridelab.threads import one_blas_thread

__all__ = [
    "pseudo_excitations",
    "solve_resolvent",
    "resolvent_rows",
    "modal_decomposition",
    "modal_basis",
    "SOLVERS",
    "MODAL_COND_LIMIT",
]

SOLVERS = ("auto", "modal", "solve", "loop")
#: eigenvector condition number above which ``"auto"`` leaves the modal path
MODAL_COND_LIMIT = 1e8

Solver = Literal["auto", "modal", "solve", "loop"]


def pseudo_excitations(S: np.ndarray, *, rtol: float = 1e-12) -> np.ndarray:
    """Pseudo-excitation vectors of a batch of Hermitian spectral matrices.

    Parameters
    ----------
    S : ndarray, shape (n_f, n, n)
        One-sided cross-spectral matrices (input unit² per Hz), Hermitian, positive
        semi-definite.
    rtol : float
        Eigenvalues below ``rtol·max λ`` are dropped (rank reduction).

    Returns
    -------
    ndarray, shape (n_f, n, m)
        ``P`` with ``S = P P^H`` at every frequency, ``m`` the largest numerical rank over the
        grid (1 for one track seen by every wheel with delays).
    """
    S = np.asarray(S)
    nf, n, _ = S.shape
    if n == 1:
        return np.sqrt(np.clip(S.real, 0.0, None)).astype(complex)
    lam, vec = np.linalg.eigh(0.5 * (S + np.conj(np.swapaxes(S, 1, 2))))
    lam = np.clip(lam, 0.0, None)
    top = lam.max(initial=0.0)
    keep = lam > rtol * top if top > 0 else np.zeros_like(lam, dtype=bool)
    m = max(1, int(keep.sum(axis=1).max(initial=0)))
    lam, vec = lam[:, -m:], vec[:, :, -m:]  # eigh sorts ascending
    return vec * np.sqrt(lam)[:, None, :]


def modal_decomposition(A: np.ndarray):
    """``(λ, V, V⁻¹, cond(V))`` of ``A = V Λ V⁻¹`` (V⁻¹ None when V is singular)."""
    lam, V = np.linalg.eig(A)
    try:
        Vinv = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        return lam, V, None, np.inf
    # the 1-norm condition number (within a factor n of the 2-norm one, without an SVD): the
    # largest column sums, as numpy.linalg.norm(·, 1) forms them
    cond = float(np.abs(V).sum(axis=0).max() * np.abs(Vinv).sum(axis=0).max())
    if not np.isfinite(cond):
        return lam, V, None, np.inf
    return lam, V, Vinv, cond


def modal_basis(A: np.ndarray, solver: Solver, modal=None):
    """``(λ, V, V⁻¹)`` of ``A`` when the modal path applies (``solver`` ``"modal"``, or
    ``"auto"`` with ``cond(V) <= MODAL_COND_LIMIT``; ``V`` invertible), else None (then the
    resolvent is solved directly). ``modal`` is a precomputed :func:`modal_decomposition`."""
    if solver not in ("auto", "modal") or A.shape[0] == 0:
        return None
    lam, V, Vinv, cond = modal if modal is not None else modal_decomposition(A)
    if Vinv is None or (solver == "auto" and cond > MODAL_COND_LIMIT):
        return None
    return lam, V, Vinv


def resolvent_rows(A: np.ndarray, E: np.ndarray, w: np.ndarray, *, solver: Solver = "auto",
                   modal=None):  # fmt: skip
    """``X[r] = (i w[r] I − A)⁻¹ E[r]`` for every row r of ``E`` (shape (n_rows, n)): the
    pseudo-excitations of every frequency as rows, so that the modal path is two matrix
    products. ``modal`` is a precomputed :func:`modal_decomposition` of ``A``.

    Returns ``(X, used)`` with ``used`` the solver actually used.
    """
    if solver not in SOLVERS:
        raise parameter_error("solver", solver, f"must be one of {', '.join(SOLVERS)}")
    n = A.shape[0]
    if n == 0:
        return np.zeros(E.shape, complex), "modal"
    with one_blas_thread():
        basis = modal_basis(A, solver, modal)
        if basis is not None:
            lam, V, Vinv = basis
            eta = (E @ Vinv.T) / (1j * w[:, None] - lam[None, :])
            return eta @ V.T, "modal"
        if solver == "loop":
            X = np.empty(E.shape, complex)
            eye = np.eye(n)
            for i, wi in enumerate(w):
                X[i] = np.linalg.solve(1j * wi * eye - A, E[i])
            return X, "loop"
        lhs = 1j * w[:, None, None] * np.eye(n) - A[None]
        return np.linalg.solve(lhs, E[:, :, None])[:, :, 0], "solve"


def solve_resolvent(
    A: np.ndarray,
    E: np.ndarray,
    f: np.ndarray,
    *,
    solver: Solver = "auto",
) -> tuple[np.ndarray, str]:
    """``X(f) = (i2πf I − A)⁻¹ E(f)`` for every frequency.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        System matrix, 1/s.
    E : ndarray, shape (n_f, n, m)
        Right-hand sides, one block per frequency.
    f : ndarray, shape (n_f,)
        Frequencies, Hz.
    solver : {"auto", "modal", "solve", "loop"}
        See the module docstring.

    Returns
    -------
    X : ndarray, shape (n_f, n, m)
    used : str
        The solver actually used (``"modal"``, ``"solve"`` or ``"loop"``).
    """
    nf, n, m = E.shape
    rows = np.swapaxes(E, 1, 2).reshape(nf * m, n)
    w = np.repeat(2 * np.pi * np.asarray(f, float), m)
    X, used = resolvent_rows(A, rows, w, solver=solver)
    return np.swapaxes(X.reshape(nf, m, n), 1, 2), used
