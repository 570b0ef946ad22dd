"""The compiled primitives of periodic forcing, and the right-hand side at given states.

Real Python compiled against each structure's generated right-hand side as
:mod:`ridelab.kernels.primitives` is: its body (below the ``BODY`` marker) follows that
module's body in every generated kernel module, and uses its stage helpers.

A periodic forcing is sampled once at the RK4 nodes of one period (rows 0 … 2·steps of
:class:`~ridelab.kernels.records.Forcing`: road elevation, rate and generalized load at
t = j·T/(2·steps)); every period reuses the same samples, so the forcing clock restarts exactly
at t = kT.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit, prange

from ridelab.kernels.records import BAD_MASS, OK

if TYPE_CHECKING:  # the generated head and the body of ridelab.kernels.primitives precede this
    from ridelab.kernels._generated import N_EL, N_SIG, N_X, rhs, unpack
    from ridelab.kernels.primitives import (
        _RK4_A,
        _RK4_NODE,
        check,
        copied,
        copy_into,
        outputs_at,
        rk4_stage,
        rk4_update,
    )

_JIT: dict[str, Any] = dict(cache=True, error_model="numpy", nogil=True)

# ---- BODY: from here on copied into every generated kernel module -------------------------


@njit(inline="always", **_JIT)
def renormalize(v):
    """v /= |v|; returns log |v| (the growth of a tangent vector over a step, Benettin)."""
    norm = 0.0
    for i in range(N_X):
        norm += v[i] * v[i]
    norm = np.sqrt(norm)
    for i in range(N_X):
        v[i] /= norm
    return np.log(norm)


@njit(**_JIT)
def periodic(x0, n_periods, steps, h, forcing, pv, limit, out, record_from, out_every,
             lyapunov, eps, rec):  # fmt: skip
    """RK4 over n_periods periods (steps per period, step h = T/steps) of a periodic forcing.

    For the recorded periods k = record_from … n_periods − 1 (``rec``: PeriodicOut):
    rec.P[k − record_from] is the stroboscopic (Poincaré) state at t = kT; every out_every-th
    step the state and the outputs ``out`` go to rec.X and rec.Y; with lyapunov,
    rec.growth[k − record_from] is the log growth of a tangent vector over period k — the
    variational equation integrated with the RK4 stages (the stage template applied to the
    tangent), each stage's tangent derivative by a directional finite difference of the
    right-hand side (step eps), the vector renormalized after every step (Benettin).
    rec.xlast receives the final (or failing) state. Returns (status, failed_period).
    """
    pars = unpack(pv)
    nx = N_X
    x = copied(x0)
    xt = np.empty(nx)
    kk = np.empty(4 * nx)
    f = np.empty(N_EL)
    sig = np.empty(N_SIG)
    v = np.empty(nx)
    vt = np.empty(nx)
    kv = np.empty(4 * nx)
    xp = np.empty(nx)
    fp = np.empty(4 * nx)
    fq = np.empty(N_EL)
    R, RD, LOAD = forcing.R, forcing.RD, forcing.LOAD
    for i in range(nx):
        v[i] = 1.0 / np.sqrt(nx)
    row = 0
    for k in range(n_periods):
        recorded = k >= record_from
        tangent = lyapunov and recorded
        if recorded:
            for i in range(nx):
                rec.P[k - record_from, i] = x[i]
        growth = 0.0
        for j in range(steps):
            if recorded and j % out_every == 0:
                node = 2 * j
                rhs(x, 0, R[node], RD[node], LOAD[node], pars, kk, 0, f)
                for i in range(nx):
                    rec.X[row, i] = x[i]
                outputs_at(x, kk, 0, f, R[node], RD[node], out, sig, rec.Y, row)
                row += 1
            ok = True
            for s in range(4):
                node = 2 * j + _RK4_NODE[s]
                rk4_stage(s, x, h, kk, xt)
                ok &= rhs(xt, 0, R[node], RD[node], LOAD[node], pars, kk, s * nx, f)
                if tangent:
                    rk4_stage(s, v, h, kv, vt)
                    for i in range(nx):
                        xp[i] = xt[i] + eps * vt[i]
                    rhs(xp, 0, R[node], RD[node], LOAD[node], pars, fp, s * nx, fq)
                    for i in range(nx):
                        kv[s * nx + i] = (fp[s * nx + i] - kk[s * nx + i]) / eps
            rk4_update(x, h, kk)
            if tangent:
                rk4_update(v, h, kv)
                growth += renormalize(v)
            st = BAD_MASS if not ok else check(x, limit)
            if st != OK:
                copy_into(rec.xlast, x)
                return st, k
        if tangent:
            rec.growth[k - record_from] = growth
    copy_into(rec.xlast, x)
    return OK, n_periods


@njit(parallel=True, **_JIT)
def periodic_batch(X0, n_periods, steps, h, forcing, pv, limit, record_from, P_out, status):
    """periodic() for many initial states in parallel (prange), sections only:
    P_out[m, k − record_from] the state of trajectory m at t = kT; status[m] its status."""
    nx = N_X
    R, RD, LOAD = forcing.R, forcing.RD, forcing.LOAD  # locals: see ensemble
    for m in prange(X0.shape[0]):
        pars = unpack(pv)
        x = copied(X0[m])
        xt = np.empty(nx)
        kk = np.empty(4 * nx)
        f = np.empty(N_EL)
        st = OK
        for k in range(n_periods):
            if k >= record_from:
                for i in range(nx):
                    P_out[m, k - record_from, i] = x[i]
            for j in range(steps):
                ok = True
                for s in range(4):
                    node = 2 * j + _RK4_NODE[s]
                    rk4_stage(s, x, h, kk, xt)
                    ok &= rhs(xt, 0, R[node], RD[node], LOAD[node], pars, kk, s * nx, f)
                rk4_update(x, h, kk)
                st = BAD_MASS if not ok else check(x, limit)
                if st != OK:
                    break
            if st != OK:
                break
        status[m] = st


@njit(**_JIT)
def monodromy(x0, steps, h, forcing, pv, limit, eps, xT, PHI):
    """One period from x0 with the variational equation ∂x(T)/∂x0 (the monodromy matrix) in
    PHI: the stage template applied to every column of the matrix, each column's stage
    derivative by central finite differences of the right-hand side (step eps). xT receives
    x(T). Returns the status."""
    pars = unpack(pv)
    nx = N_X
    x = copied(x0)
    xt = np.empty(nx)
    kk = np.empty(4 * nx)
    f = np.empty(N_EL)
    V = np.eye(nx)
    vt = np.empty(nx)
    kv = np.empty((4, nx, nx))
    xp = np.empty(nx)
    fp = np.empty(nx)
    fm = np.empty(nx)
    fq = np.empty(N_EL)
    R, RD, LOAD = forcing.R, forcing.RD, forcing.LOAD
    for j in range(steps):
        ok = True
        for s in range(4):
            node = 2 * j + _RK4_NODE[s]
            rk4_stage(s, x, h, kk, xt)
            ok &= rhs(xt, 0, R[node], RD[node], LOAD[node], pars, kk, s * nx, f)
            a = _RK4_A[s] * h
            for c in range(nx):
                for i in range(nx):
                    vt[i] = V[i, c] + (a * kv[s - 1, i, c] if s > 0 else 0.0)
                for i in range(nx):
                    xp[i] = xt[i] + eps * vt[i]
                rhs(xp, 0, R[node], RD[node], LOAD[node], pars, fp, 0, fq)
                for i in range(nx):
                    xp[i] = xt[i] - eps * vt[i]
                rhs(xp, 0, R[node], RD[node], LOAD[node], pars, fm, 0, fq)
                for i in range(nx):
                    kv[s, i, c] = (fp[i] - fm[i]) / (2.0 * eps)
        rk4_update(x, h, kk)
        h6 = h / 6.0
        for i in range(nx):
            for c in range(nx):
                V[i, c] += h6 * (kv[0, i, c] + 2.0 * kv[1, i, c] + 2.0 * kv[2, i, c]
                                 + kv[3, i, c])  # fmt: skip
        st = BAD_MASS if not ok else check(x, limit)
        if st != OK:
            copy_into(xT, x)
            return st
    copy_into(xT, x)
    for i in range(nx):
        copy_into(PHI[i], V[i])
    return OK


@njit(**_JIT)
def evaluate(X, R, RD, LOAD, pv, XD, F):
    """The right-hand side at many states: XD[i] = ẋ(X[i]; R[i], RD[i], LOAD[i]), F[i] the
    element forces. Returns False when a body mass became non-positive somewhere."""
    pars = unpack(pv)
    ok = True
    for i in range(X.shape[0]):
        ok &= rhs(X[i], 0, R[i], RD[i], LOAD[i], pars, XD[i], 0, F[i])
    return ok


@njit(**_JIT)
def jacobian(X, R, RD, LOAD, pv, eps, J):
    """J[i] = ∂ẋ/∂x at X[i] by central differences (step eps·max(1, |x_c|) per column)."""
    pars = unpack(pv)
    nx = N_X
    xp = np.empty(nx)
    fp = np.empty(nx)
    fm = np.empty(nx)
    f = np.empty(N_EL)
    for i in range(X.shape[0]):
        for c in range(nx):
            for k in range(nx):
                xp[k] = X[i, k]
            hc = eps * max(1.0, abs(X[i, c]))
            xp[c] = X[i, c] + hc
            rhs(xp, 0, R[i], RD[i], LOAD[i], pars, fp, 0, f)
            xp[c] = X[i, c] - hc
            rhs(xp, 0, R[i], RD[i], LOAD[i], pars, fm, 0, f)
            for k in range(nx):
                J[i, k, c] = (fp[k] - fm[k]) / (2.0 * hc)
