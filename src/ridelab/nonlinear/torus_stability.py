"""Stability of a quasi-periodic torus: its transverse Lyapunov exponents from the variational
equation integrated along the torus (:func:`torus_stability`).

On an invariant torus ``x(t) = X(ω₁t, ω₂t)`` of the forced system ``ẋ = F(x, t)`` the
variational equation ``v̇ = J(X(ω₁t, ω₂t), t)·v`` (``J = ∂F/∂x``) has the exact solution
``w(t) = ∂X/∂θ₂``: the direction along the torus, Lyapunov exponent 0. The forcing phase
``θ₁`` is time itself here, not a state (as in :func:`~ridelab.nonlinear.lyapunov_spectrum`),
so of the two zero exponents of the extended flow on ``(x, θ₁)`` that one is excluded by
construction, and the ``θ₂`` one is excluded by working on the quotient space
``ℝⁿ / span(w)``: every forcing period ``p`` the propagator ``Φ_p`` acts on an orthonormal
basis ``[ŵ_p, Q_p]`` (``Q_p ⟂ ŵ_p``), the images of ``Q_p`` are projected off ``ŵ_{p+1}`` (the
exact tangent from the series, so errors along the torus never accumulate) and
re-orthonormalized by a QR factorization (Benettin et al. 1980). The logs of the diagonal of
``R`` averaged over the record are the ``n_x − 1`` transverse exponents (1/s, descending);
the growth of ``ŵ_p`` is the tangent exponent (0 up to the truncation error of the series
and ``1/record length``) and the exponents sum, with it, to the time average of
``trace J`` along the torus (Liouville), both reported as checks.

The trajectory is the Fourier series of the torus, not a time integration of the state: an
unstable torus is followed as exactly as an attracting one. ``J`` is the compiled kernel's
(:meth:`ridelab.kernels.Kernel.jacobian`, central differences of the elements' own laws) at
the RK4 stage times, and the RK4 step matrices are formed for all steps at once and
multiplied into one propagator per period by pairwise products.

Intervals: a Student-t batch-means interval per exponent over the per-period log growths
(:func:`ridelab.nonlinear.exponents.lle_estimate`, the first tenth of the record dropped).
The torus is called stable when the interval of the largest transverse exponent lies below
zero, unstable when it lies above, undecided (``stable = None``) otherwise — lengthen
``periods``.
"""

from __future__ import annotations

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError, ParameterTypeError
from ridelab.model.system import assemble
from ridelab.nonlinear.exponents import lle_estimate
from ridelab.nonlinear.forcing import time_samples
from ridelab.nonlinear.torus import torus_basis
from ridelab.threads import with_one_blas_thread

__all__ = ["torus_stability", "propagators"]

#: forcing periods per batched Jacobian evaluation (memory bound)
_CHUNK = 25


def _rk4_matrices(J0, Jh, J1, h):
    """The RK4 step matrices of ``v̇ = J(t) v`` (shape (k, n, n) each: ``J`` at the start,
    the middle and the end of every step of length ``h``, s)."""
    eye = np.eye(J0.shape[-1])
    K1 = J0
    K2 = Jh @ (eye + 0.5 * h * K1)
    K3 = Jh @ (eye + 0.5 * h * K2)
    K4 = J1 @ (eye + h * K3)
    return eye + (h / 6.0) * (K1 + 2 * K2 + 2 * K3 + K4)


def _period_products(S):
    """``S[:, -1] @ … @ S[:, 0]`` for a stack (P, s, n, n): one propagator per period."""
    while S.shape[1] > 1:
        if S.shape[1] % 2:
            last = S[:, -1:] @ S[:, -2:-1]
            S = np.concatenate([S[:, :-2], last], axis=1)
            continue
        S = S[:, 1::2] @ S[:, 0::2]
    return S[:, 0]


def propagators(orbit, system, excitation, periods: int, steps: int):
    """The propagator of the variational equation along the torus over each forcing period
    (shape (periods, n_x, n_x)) and the time average of ``trace J`` (1/s), by RK4 with
    ``steps`` steps per period (module docstring)."""
    f1 = orbit.frequencies_hz[0]
    T = 1.0 / f1
    h = T / steps
    out = np.empty((periods, system.n_x, system.n_x))
    trace = 0.0
    for p0 in range(0, periods, _CHUNK):
        k = min(_CHUNK, periods - p0)
        t = p0 * T + 0.5 * h * np.arange(2 * k * steps + 1)
        X = orbit.evaluate(t)
        R, RD, L = time_samples(system, excitation, f1, t)
        J = system.kernel.jacobian(X, R, RD, L)
        Sm = _rk4_matrices(J[0:-1:2], J[1::2], J[2::2], h)
        out[p0 : p0 + k] = _period_products(Sm.reshape(k, steps, *Sm.shape[1:]))
        tr = np.trace(J, axis1=1, axis2=2)
        trace += float(np.sum(tr[0:-1:2] + 4 * tr[1::2] + tr[2::2]) * h / 6.0)  # Simpson
    return out, trace / (periods * T)


def _tangent(orbit, t) -> np.ndarray:
    """``∂X/∂θ₂`` on the torus at times ``t`` (s): shape (len(t), n_x)."""
    b = torus_basis(orbit.harmonics, orbit.n_time, orbit.truncation)
    if not np.array_equal(b.k, orbit.wave_numbers):  # pragma: no cover - a foreign orbit
        raise ParameterError("torus_stability: the orbit's wave vectors are not its truncation's")
    f1, f2 = orbit.frequencies_hz
    G = b.synthesis(2 * np.pi * f1 * np.asarray(t), 2 * np.pi * f2 * np.asarray(t))
    return G @ (b.D2 @ np.asarray(orbit.coefficients, float))


def _quotient_logs(Phi, W):
    """Per-period log growths: transverse (P, n−1) on ``ℝⁿ/span(w)`` and tangent (P,)."""
    P, n, _ = Phi.shape
    w = W[0] / np.linalg.norm(W[0])
    Q, _ = np.linalg.qr(np.column_stack([w, np.eye(n)])[:, :n])
    Q = Q[:, 1:]
    logs = np.empty((P, n - 1))
    tan = np.empty(P)
    for p in range(P):
        wn = W[p + 1] / np.linalg.norm(W[p + 1])
        tan[p] = np.log(np.linalg.norm(Phi[p] @ w))
        B = Phi[p] @ Q
        B -= np.outer(wn, wn @ B)
        Q, Rm = np.linalg.qr(B)
        d = np.diag(Rm)
        s = np.where(d < 0, -1.0, 1.0)
        Q = Q * s
        logs[p] = np.log(np.abs(d) + 1e-300)
        w = wn
    return logs, tan


@with_one_blas_thread
def torus_stability(orbit, *, periods: int = 200, steps_per_period: int | None = None,
                    batches: int = 10, model=None):  # fmt: skip
    """The transverse Lyapunov exponents of a quasi-periodic torus (module docstring).

    Parameters
    ----------
    orbit : QuasiPeriodicOrbit
        The torus (:func:`~ridelab.nonlinear.quasi_periodic`, or a point of a
        :class:`~ridelab.results.torus_branch.TorusBranch`).
    periods : int
        Forcing periods of the record, - (>= 20): on a torus the per-period growths are a
        bounded quasi-periodic sequence, so the interval narrows like ``1/periods``.
    steps_per_period : int, optional
        RK4 steps per forcing period, - (>= 16; default
        :func:`~ridelab.nonlinear.stability.default_steps`, ``|λ|_max·h <= 0.02``).
    batches : int
        Blocks of the batch-means interval, - (>= 2).
    model : VehicleModel, optional
        The model (default the one the orbit was solved for).

    Returns
    -------
    TorusStability
        ``exponents`` (transverse, descending, 1/s) with ``ci``, ``largest``, ``stable``
        (True, False, or None when undecided), ``tangent_exponent`` and ``trace_mean`` (the
        checks).

    Raises
    ------
    ParameterTypeError
        ``orbit`` not a QuasiPeriodicOrbit, or one without a model.
    ParameterError
        ``periods``, ``steps_per_period`` or ``batches`` out of range.

    Examples
    --------
    >>> import ridelab as rl
    >>> qc = rl.preset("bifurcation-quarter-car")
    >>> qp = rl.nonlinear.quasi_periodic(qc, 3.5, 0.01, harmonics=(4, 4))
    >>> st = rl.nonlinear.torus_stability(qp, periods=100)
    >>> st.stable, bool(st.largest < 0)
    (True, True)
    """
    from ridelab.nonlinear.stability import default_steps
    from ridelab.results.quasi_periodic import QuasiPeriodicOrbit
    from ridelab.results.torus_branch import TorusStability

    if not isinstance(orbit, QuasiPeriodicOrbit):
        raise ParameterTypeError(
            f"orbit = {V.short(orbit)!r} ({type(orbit).__name__}): expected a "
            "QuasiPeriodicOrbit (rl.nonlinear.quasi_periodic)"
        )
    ctx = orbit.context
    if ctx is None:
        raise ParameterTypeError(
            "torus_stability: the orbit carries no excitation (context = None): solve it with "
            "rl.nonlinear.quasi_periodic"
        )
    periods = V.integer("periods", periods, 20)
    batches = V.integer("batches", batches, 2)
    system = assemble(model if model is not None else ctx.model, speed=ctx.speed,
                      require_stable=False)  # fmt: skip
    f1 = orbit.frequencies_hz[0]
    steps = default_steps(system, f1) if steps_per_period is None else V.integer(
        "steps_per_period", steps_per_period, 16)  # fmt: skip
    Phi, trace = propagators(orbit, system, ctx.excitation, periods, steps)
    T = 1.0 / f1
    W = _tangent(orbit, T * np.arange(periods + 1))
    logs, tan = _quotient_logs(Phi, W)
    n = logs.shape[1]
    lam, ci = np.empty(n), np.empty((n, 2))
    for i in range(n):
        lam[i], (ci[i, 0], ci[i, 1]) = lle_estimate(logs[:, i], T, n_batches=batches)
    order = np.argsort(lam)[::-1]
    lam, ci = lam[order], ci[order]
    lt, ci_t = lle_estimate(tan, T, n_batches=batches)
    stable = True if ci[0, 1] < 0 else (False if ci[0, 0] > 0 else None)
    return TorusStability(
        exponents=lam, ci=ci, tangent_exponent=lt, tangent_ci=np.array(ci_t),
        trace_mean=trace, stable=stable, periods=periods, steps_per_period=steps,
        frequencies_hz=orbit.frequencies_hz, state_names=orbit.state_names,
    )  # fmt: skip
