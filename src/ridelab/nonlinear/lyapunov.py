"""Lyapunov exponents of a periodically forced system.

A forced system ``ẋ = F(x, t)``, ``F(x, t + T) = F(x, t)``, is autonomous once the forcing
phase ``θ = 2πt/T`` is a state; that extra direction carries the exponent 0 exactly and is left
out here, which is the same as working on the stroboscopic map ``P: x(kT) ↦ x((k+1)T)``: the
exponents reported are ``(1/T)·`` those of ``P`` (1/s), the ``n_x`` non-trivial exponents of the
extended flow.

Tangent dynamics
----------------
The variational equation ``v̇ = J(x, t)·v`` is integrated by the same RK4 steps as the state,
with each stage's ``J·v`` a directional finite difference of the compiled right-hand side (the
elements' own laws, no second model) — :meth:`ridelab.kernels.Kernel.periodic` for the largest
exponent (one vector, renormalized every step: Benettin et al. 1980), and the monodromy matrix
of every period (:meth:`ridelab.kernels.Kernel.monodromy`, central differences) re-orthonormalized
by a QR factorization each period for the whole spectrum (Shimada & Nagashima 1979;
Benettin et al. 1980).

Non-smooth points. A tyre that lifts off (``lift_off=True``), a bump stop or an asymmetric
damper has a force that is continuous with a kink: the vector field is continuous and only its
Jacobian jumps. The tangent flow then needs no saltation (the saltation matrix of a continuous
vector field is the identity), so the exponents are those of the piecewise-smooth flow; the
finite difference across the kink takes the one-sided slope of the side ``x + ε·v`` lands on,
an ``O(ε)`` error on the steps that straddle it. Discontinuous forces (dry friction) would
need saltation matrices and are not modelled.

Confidence intervals
--------------------
Per-period log growths ``g_k`` are averaged after discarding the first tenth (the tangent
vector's alignment); the interval is a Student-t batch-means interval over ``n_batches``
contiguous blocks (95 % by default). For a periodic orbit the finite-time estimate converges
like ``1/(total time)`` (the tangent turns within the slowest mode's plane), so the interval
says nothing of that bias: allow ``~log(condition number)/record time``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from ridelab import validation as V
from ridelab.errors import IntegrationError

__all__ = ["lle_estimate", "lyapunov_spectrum", "LyapunovSpectrum"]


def lle_estimate(
    growth: np.ndarray, period_s: float, *, n_batches: int = 10, confidence: float = 0.95
) -> tuple[float, tuple[float, float]]:
    """Largest Lyapunov exponent (1/s) and its confidence interval from per-period log growths.

    Parameters
    ----------
    growth : ndarray, shape (n,)
        Log growth of the tangent vector over each recorded period, -.
    period_s : float
        Forcing period, s.
    n_batches : int
        Blocks of the batch-means interval.
    confidence : float
        Level of the interval.

    Returns
    -------
    lle : float
        ``mean(g)/T``, 1/s.
    ci : (float, float)
        Its interval, 1/s.
    """
    g = np.asarray(growth, float)
    g = g[len(g) // 10 :]
    if g.size == 0:
        return float("nan"), (float("nan"), float("nan"))
    lam = float(g.mean()) / period_s
    b = int(min(n_batches, g.size))
    if b < 2:
        return lam, (lam, lam)
    m = g.size // b
    blocks = g[g.size - b * m :].reshape(b, m).mean(axis=1) / period_s
    half = float(stats.t.ppf(0.5 + confidence / 2, b - 1) * blocks.std(ddof=1) / np.sqrt(b))
    return lam, (lam - half, lam + half)


@dataclass(frozen=True)
class LyapunovSpectrum:
    """The Lyapunov spectrum of a forced steady state (the stroboscopic map's exponents / T).

    Attributes
    ----------
    exponents : ndarray, shape (n_x,)
        Exponents in descending order, 1/s.
    ci : ndarray, shape (n_x, 2)
        Batch-means confidence interval of each, 1/s.
    total : float
        Their sum, 1/s: the time average of ``trace J`` along the orbit (``−c/m`` for a
        linearly damped single-DOF oscillator).
    kaplan_yorke_dimension : float
        ``j + Σ_{i≤j} λ_i / |λ_{j+1}|`` of the map plus one for the forcing phase, -.
    frequency_hz : float
        Forcing frequency, Hz.
    periods : int
        Periods averaged.
    state_names : tuple of str
    """

    exponents: np.ndarray
    ci: np.ndarray
    total: float
    kaplan_yorke_dimension: float
    frequency_hz: float
    periods: int
    state_names: tuple[str, ...]

    def summary(self) -> dict:
        """JSON-friendly scalars."""
        return {
            "analysis": "lyapunov_spectrum",
            "frequency_hz": self.frequency_hz,
            "periods": self.periods,
            "exponents_1_s": self.exponents.tolist(),
            "ci_1_s": self.ci.tolist(),
            "sum_1_s": self.total,
            "kaplan_yorke_dimension": self.kaplan_yorke_dimension,
        }


def _kaplan_yorke(lam: np.ndarray) -> float:
    c = np.cumsum(lam)
    if c[0] < 0:
        return 1.0  # a stable periodic orbit: the curve in the extended phase space
    j = int(np.flatnonzero(c >= 0)[-1])
    if j == lam.size - 1:
        return float(lam.size + 1)
    return float(j + 1 + c[j] / abs(lam[j + 1]) + 1)


def lyapunov_spectrum(
    model,
    frequency_hz: float,
    amplitude: float | None = None,
    *,
    excitation=None,
    speed: float = 0.0,
    initial_state: Mapping[str, float] | Sequence[float] | None = None,
    transient_periods: int = 300,
    periods: int = 2000,
    steps_per_period: int = 200,
    n_batches: int = 10,
    divergence_limit: float = 1e3,
) -> LyapunovSpectrum:
    """The whole Lyapunov spectrum of a forced steady state by QR re-orthonormalization of the
    monodromy matrix of every period (module docstring).

    Parameters
    ----------
    model : VehicleModel
        The model.
    frequency_hz : float
        Forcing frequency f, Hz (> 0).
    amplitude : float, optional
        Harmonic road amplitude, m (>= 0), unless ``excitation`` is given.
    excitation : HarmonicRoad or HarmonicForce, optional
        The forcing (:mod:`ridelab.nonlinear.forcing`).
    speed : float
        Vehicle speed, m/s (wheel delays).
    initial_state : mapping or array_like, optional
        Start (default the static equilibrium), as in :func:`~ridelab.periodic_response`.
    transient_periods : int
        Periods integrated before the averaging starts (>= 0).
    periods : int
        Periods averaged (>= 10).
    steps_per_period : int
        RK4 steps per period (>= 16).
    n_batches : int
        Blocks of the confidence interval (>= 2).
    divergence_limit : float
        Largest accepted state modulus (state units).

    Returns
    -------
    LyapunovSpectrum

    Raises
    ------
    IntegrationError
        The trajectory diverged.

    Examples
    --------
    Duffing–Holmes ``x'' + 0.2x' − x + x³ = 0.3 cos t``: one positive exponent, and the two
    sum to the trace ``−c/m``:

    >>> import numpy as np, ridelab as rl
    >>> from ridelab.model import at
    >>> from ridelab.model.builders import forced_oscillator
    >>> osc = forced_oscillator("duffing-holmes", k1=-1.0, k3=1.0, c=0.2)
    >>> ls = lyapunov_spectrum(osc, 1 / (2 * np.pi), excitation=rl.HarmonicForce(at("mass"),
    ...     0.3, np.pi / 2), initial_state={"mass.z": 1.0}, transient_periods=50, periods=200)
    >>> bool(ls.exponents[0] > 0), round(ls.total, 6)
    (True, -0.2)
    """
    from ridelab.nonlinear.periodic import options_from, prepare

    opt = options_from(locals(), record_periods=periods, lyapunov=False)
    n_batches = V.integer("n_batches", n_batches, 2)
    if periods < 10:
        V.integer("periods", periods, 10)
    prob = prepare(model, frequency_hz, amplitude, excitation=excitation, speed=speed,
                   initial_state=initial_state, options=opt)  # fmt: skip
    k = prob.system.kernel
    T = 1.0 / prob.frequency_hz
    R, RD, LOAD = prob.samples
    x = prob.x0
    if opt.transient_periods:
        st, kf, _, _, _, _, x = k.periodic(x, opt.transient_periods, opt.steps_per_period, T,
                                           R, RD, LOAD, record_from=opt.transient_periods,
                                           limit=opt.divergence_limit)  # fmt: skip
        if st:
            raise prob.failure(st, kf, x)
    nx = prob.system.n_x
    Q = np.eye(nx)
    logs = np.empty((periods, nx))
    for p in range(periods):
        st, xT, phi = k.monodromy(x, opt.steps_per_period, T, R, RD, LOAD,
                                  limit=opt.divergence_limit)  # fmt: skip
        if st:
            raise prob.failure(st, opt.transient_periods + p, xT)
        Q, Rm = np.linalg.qr(phi @ Q)
        d = np.diag(Rm)
        sign = np.sign(d)
        sign[sign == 0] = 1.0
        Q = Q * sign
        logs[p] = np.log(np.abs(d))
        x = xT
    if not np.all(np.isfinite(logs)):
        raise IntegrationError("lyapunov_spectrum: a tangent vector collapsed (log of 0)")
    lam = np.empty(nx)
    ci = np.empty((nx, 2))
    for i in range(nx):
        lam[i], (ci[i, 0], ci[i, 1]) = lle_estimate(logs[:, i], T, n_batches=n_batches)
    order = np.argsort(lam)[::-1]
    lam, ci = lam[order], ci[order]
    return LyapunovSpectrum(
        exponents=lam,
        ci=ci,
        total=float(lam.sum()),
        kaplan_yorke_dimension=_kaplan_yorke(lam),
        frequency_hz=prob.frequency_hz,
        periods=int(periods),
        state_names=prob.system.state_names,
    )
