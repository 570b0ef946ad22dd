"""Stability of periodic orbits two ways, and the test functions of their bifurcations.

Floquet (the reference)
    The monodromy matrix ``Φ = ∂x(T)/∂x(0)`` of the compiled kernel's tangent dynamics
    (:meth:`ridelab.kernels.Kernel.monodromy`: RK4 with the variational equation, every
    column by central differences of the compiled right-hand side in the RK4 stages), started
    at the orbit's state at t = 0 and integrated over the orbit period (``k`` forcing periods:
    ``Φ = Φ_k ⋯ Φ_1``). Its eigenvalues are the Floquet multipliers; an orbit is stable when
    every ``|μ| < 1`` (a forced system has no trivial multiplier).

Hill
    The HB Jacobian gives Hill's matrix for free: a perturbation ``e^{λt} p(t)`` of the orbit
    with ``p`` T-periodic satisfies ``(G − ω D⊗I) p̂ = λ p̂``, i.e. ``λ`` are the eigenvalues
    of ``−∂R/∂C``. Of the ``(2H+1)·n`` eigenvalues only ``n`` are Floquet exponents; the others
    are copies shifted by ``i·hω`` (and, far from the centre, truncation artefacts). The
    selection follows Lazarus & Thomas (2010): the physically meaningful eigenvalues have the
    eigenvectors concentrated on the lowest harmonics, so the candidates are ranked by the
    energy-weighted mean harmonic index of their eigenvectors and taken in that order,
    skipping a candidate that is a shifted copy of one already taken (same multiplier,
    imaginary parts an integer multiple of ω apart). The multipliers are ``exp(λT)``.

The two sets are matched by an optimal assignment and their largest distance is reported
(``stability_disagreement``): it measures the truncation of HB (Hill converges with H), or an
integration that is too coarse (Floquet converges with the RK4 steps).

Non-smooth elements
    Every law of the registry is continuous in the state (lift-off: the contact force goes to
    zero continuously; asymmetric dampers: the same force at ``δ̇ = 0`` from both sides; bump
    stops, Bouc–Wen's ``|δ̇|``), so the vector field is continuous and piecewise smooth and the
    saltation matrix at a switching surface is the identity: the variational equation with the
    one-sided tangents is the exact monodromy. The kernel's central differences straddle a
    switch only in the RK4 stages within ``eps`` of it, where they use the average of the two
    one-sided tangents (a regularized tangent); the error that introduces is O(eps·h) per
    crossing and it vanishes as the steps are refined. No saltation correction is applied
    (none is needed for continuous fields; impacts are not modelled by any element).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment

from ridelab.nonlinear.forcing import period_samples

__all__ = [
    "default_steps",
    "coarse_steps",
    "near_unit",
    "monodromy",
    "floquet",
    "hill",
    "compare",
    "indicators",
    "crossings",
    "is_stable",
]

#: RK4 step rule of the monodromy integration: |λ|_max · h <= this (multipliers to ~3e-9)
STEP_RATE = 0.02
MIN_STEPS = 200
#: a multiplier with |Im μ| <= this · |μ| is real
REAL_TOL = 1e-7
#: the indicator's monodromy (``ContinuationOptions(stability="changes")``): this many times
#: fewer RK4 steps (|λ|_max·h <= 0.08, multipliers to ~3e-5), at least COARSE_MIN_STEPS
COARSE_FACTOR = 4
COARSE_MIN_STEPS = 50
#: a multiplier whose modulus is within this of 1 (or an indicator's monodromy that failed)
#: makes a lazy point a full one: far beyond the coarse integration's error, so its test
#: functions and stable label are those of the reference integration
NEAR_UNIT = 2e-3


def default_steps(system, frequency_hz: float) -> int:
    """RK4 steps per forcing period: ``|λ|_max·h <= 0.02`` (``|λ|_max`` the fastest rate of
    the system linearized about its equilibrium), at least 200."""
    rate = system.highest_rate()
    return int(max(MIN_STEPS, np.ceil(rate / frequency_hz / STEP_RATE)))


def coarse_steps(system, frequency_hz: float, steps: int | None = None) -> int:
    """RK4 steps per forcing period of the indicator's monodromy: :data:`COARSE_FACTOR`
    times fewer than ``steps`` (default :func:`default_steps`), at least
    :data:`COARSE_MIN_STEPS`."""
    full = default_steps(system, frequency_hz) if steps is None else int(steps)
    return int(max(COARSE_MIN_STEPS, np.ceil(full / COARSE_FACTOR)))


def near_unit(mu: np.ndarray) -> bool:
    """Some multiplier within :data:`NEAR_UNIT` of the unit circle (or none computed)."""
    return not mu.size or bool(np.min(np.abs(np.abs(mu) - 1.0)) < NEAR_UNIT)


def monodromy(forcing, x0, subharmonic: int = 1, steps: int | None = None):
    """The monodromy matrix over ``subharmonic`` forcing periods from ``x0``:
    ``(status, x(T), Φ)`` (status 0 ok, else the kernel status of the failed period)."""
    s = forcing.system
    f = forcing.frequency_hz
    steps = default_steps(s, f) if steps is None else int(steps)
    R, RD, L = period_samples(s, forcing.excitation, f, steps)
    x = np.asarray(x0, float)
    Phi = np.eye(s.n_x)
    for _ in range(subharmonic):
        st, xT, P = s.kernel.monodromy(x, steps, 1.0 / f, R, RD, L)
        if st != 0:
            return st, xT, Phi
        Phi = P @ Phi
        x = xT
    return 0, x, Phi


def _sorted(mu: np.ndarray) -> np.ndarray:
    mu = np.asarray(mu, complex)
    return mu[np.lexsort((-mu.imag, -np.abs(mu)))]


def floquet(forcing, x0, subharmonic: int = 1, steps: int | None = None):
    """Floquet multipliers of the orbit through ``x0`` (by decreasing modulus):
    ``(status, multipliers, x(T))``."""
    st, xT, Phi = monodromy(forcing, x0, subharmonic, steps)
    if st != 0:
        return st, np.zeros(0, complex), xT
    return 0, _sorted(np.linalg.eigvals(Phi)), xT


def hill(Ju: np.ndarray, omega: float, n: int, basis) -> np.ndarray:
    """Floquet multipliers by Hill's method from the HB Jacobian ``Ju`` (module docstring),
    by decreasing modulus.

    Parameters
    ----------
    Ju : ndarray, shape (m·n, m·n)
        ``∂R/∂C`` of the HB equations (``C.ravel()``, harmonic-major).
    omega : float
        Orbit angular frequency, rad/s.
    n : int
        States per harmonic.
    basis : FourierBasis
    """
    lam, vec = sla.eig(-Ju, check_finite=False)
    w = np.abs(vec.reshape(basis.m, n, -1)) ** 2
    w = w.sum(axis=1)  # (m, n_eig) energy per coefficient row
    mean_index = (basis.index @ w) / np.maximum(w.sum(axis=0), 1e-300)
    order = np.argsort(mean_index, kind="stable")
    period = 2 * np.pi / omega
    chosen: list[complex] = []
    for i in order:
        li = lam[i]
        mi = np.exp(li * period)
        dup = False
        for lj in chosen:
            # a copy shifted by i·hω (h != 0): the same multiplier, to the truncation error
            # (copies deviate by < 1e-4 of ω in the cases measured; a conjugate partner of a
            # nearly real multiplier sits at 2·Im λ/ω, which must not be taken for a copy)
            shift = (li.imag - lj.imag) / omega
            mj = np.exp(lj * period)
            if (round(shift) != 0 and abs(shift - round(shift)) < 5e-4
                    and abs(mi - mj) <= 2e-3 * abs(mj) + 1e-300):  # fmt: skip
                dup = True
                break
        if not dup:
            chosen.append(li)
        if len(chosen) == n:
            break
    return _sorted(np.exp(np.array(chosen) * period))


def compare(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance between two multiplier sets matched by an optimal assignment (NaN
    when either is empty)."""
    if a.size == 0 or b.size == 0 or a.size != b.size:
        return float("nan")
    cost = np.abs(a[:, None] - b[None, :])
    r, c = linear_sum_assignment(cost)
    return float(cost[r, c].max())


def is_stable(mu: np.ndarray) -> bool:
    """Every multiplier strictly inside the unit circle."""
    return bool(mu.size) and bool(np.all(np.abs(mu) < 1.0))


def _root(x: complex | np.number, k: int) -> float:
    """``sign(Re x)·|x|^(1/k)``: a sign-preserving, moderately scaled test value."""
    v = float(np.real(x))
    return float(np.sign(v) * abs(v) ** (1.0 / max(k, 1)))


def indicators(mu: np.ndarray) -> dict:
    """The bifurcation test functions of a multiplier set (symmetric functions of the
    multipliers, hence smooth along a branch whatever the eigenvalue order).

    Returns
    -------
    dict
        ``plus``: ``Π(1 − μ) = det(I − Φ)`` (changes sign when a real multiplier crosses +1:
        fold or branch point); ``minus``: ``Π(1 + μ) = det(I + Φ)`` (crosses −1: period
        doubling); ``ns``: ``Π_{i<j}(μ_i μ_j − 1)`` (the bialternate product: a complex pair
        crossing the unit circle, or a neutral saddle) — each as ``sign·|·|^(1/K)`` over its
        K factors; ``unstable``: the number of multipliers with ``|μ| > 1``;
        ``unstable_complex``: those with a non-zero imaginary part.
    """
    mu = np.asarray(mu, complex)
    n = mu.size
    a = np.abs(mu)
    cplx = np.abs(mu.imag) > REAL_TOL * np.maximum(a, 1e-300)
    iu = np.triu_indices(n, 1)
    pair = mu[iu[0]] * mu[iu[1]] - 1.0
    return {
        "plus": _root(np.prod(1.0 - mu), n),
        "minus": _root(np.prod(1.0 + mu), n),
        "ns": _root(np.prod(pair), pair.size),
        "unstable": int(np.sum(a > 1.0)),
        "unstable_complex": int(np.sum(cplx & (a > 1.0))),
    }


def crossings(mu_a: np.ndarray, mu_b: np.ndarray) -> list[str]:
    """Kinds of multiplier crossings between two consecutive orbits: ``"plus"`` (a real
    multiplier through +1), ``"minus"`` (through −1), ``"ns"`` (a complex pair through the
    unit circle: the bialternate product changes sign and so does the number of unstable
    complex multipliers, which excludes neutral saddles)."""
    if mu_a.size == 0 or mu_b.size == 0:
        return []
    ta, tb = indicators(mu_a), indicators(mu_b)
    out = []
    for key in ("plus", "minus"):
        if np.sign(ta[key]) != np.sign(tb[key]):
            out.append(key)
    if (np.sign(ta["ns"]) != np.sign(tb["ns"])
            and ta["unstable_complex"] != tb["unstable_complex"]):  # fmt: skip
        out.append("ns")
    return out
