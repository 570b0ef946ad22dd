"""The compiled primitives of periodic forcing, and the right-hand side at given states.

Real Python compiled against each structure's generated right-hand side as
:mod:`ridelab.kernels.primitives` is: its body (below the ``BODY`` marker) follows that
module's body in every generated kernel module, and uses its stage helpers.

A periodic forcing is sampled once at the RK4 nodes of one period (rows 0 … 2·steps of
:class:`~ridelab.kernels.records.Forcing`: road elevation, rate and generalized load at
t = j·T/(2·steps)); every period reuses the same samples, so the forcing clock restarts exactly
at t = kT.

These primitives keep their RK4 stages written out (:func:`rk4_step`, the tangent stages of the
Lyapunov vector, the monodromy's matrix stages) instead of the stage template of
:mod:`ridelab.kernels.primitives`: measured on the 2-DOF quarter car, the template made
``periodic`` 25 %, the Lyapunov run 15 % and ``monodromy`` 30 % slower (LLVM compiles these
small, tightly nested loops differently), while it costs nothing in the road-driven primitives.

The right-hand side is compiled once per module (:func:`rhs_once`) and called, not inlined, by
every primitive here, and the Lyapunov tangent step is a function of its own: measured on the
seed-002 quarter car from an empty cache, the first ``shooting`` takes 4.1–4.3 s instead of
10.1–11.5 s, HB 2.7–2.9 s instead of 4.0–4.1 s, a first sweep with exponents 5.8 s instead of
11.4 s; warm, ``periodic``, ``periodic_batch``, ``monodromy`` and ``jacobian`` cost the same
(±3 %), the Lyapunov run 6–10 % more (the tangent step called, not inlined; inlining the
right-hand side back into its stages recovered nothing and compiled 2.5 s longer). Results are
bitwise the same (``evaluate``, ``jacobian``, ``monodromy`` of two presets, shooting and HB).
``periodic`` and ``periodic_lyapunov`` inline one body (:func:`periodic_run`) with the
Lyapunov flag a constant, so numba prunes the tangent step from ``periodic`` and a shooting or
a sweep without exponents does not compile it (``periodic`` 1.8–2.2 s instead of 3.1 s).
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
    )

# no numba disk cache when this file is imported directly (tests, docs): numba's cache=True
# would unpickle unchecked files; the generated modules set their own _JIT with the verified one
_JIT: dict[str, Any] = dict(cache=False, error_model="numpy", nogil=True)

# ---- BODY: from here on copied into every generated kernel module -------------------------


@njit(**_JIT)
def rhs_once(x, r, rd, load, pars, xd, o, f):
    """:func:`rhs`, compiled once per module and called (not inlined by numba) from the
    periodic primitives."""
    return rhs(x, 0, r, rd, load, pars, xd, o, f)


# the output offset 0 as an int64 value: numba types a literal argument (0, nx) as its own
# specialization, which would compile rhs_once a second time (hence also ``1 * nx`` below)
_AT0 = np.int64(0)


@njit(inline="always", **_JIT)
def rk4_step(x, h, j, R, RD, LOAD, pars, xt, kk, f):
    """One RK4 step of length h from x (in place) over the nodes 2j, 2j+1, 2j+2 of the period
    samples. Returns False when a body mass became non-positive. (The four stages are written
    out: a loop over the stages with tuple-indexed weights runs about twice as slow.)"""
    nx = N_X
    n0 = 2 * j
    ok = rhs_once(x, R[n0], RD[n0], LOAD[n0], pars, kk, _AT0, f)
    a = 0.5 * h
    for i in range(nx):
        xt[i] = x[i] + a * kk[i]
    ok &= rhs_once(xt, R[n0 + 1], RD[n0 + 1], LOAD[n0 + 1], pars, kk, 1 * nx, f)
    for i in range(nx):
        xt[i] = x[i] + a * kk[nx + i]
    ok &= rhs_once(xt, R[n0 + 1], RD[n0 + 1], LOAD[n0 + 1], pars, kk, 2 * nx, f)
    for i in range(nx):
        xt[i] = x[i] + h * kk[2 * nx + i]
    ok &= rhs_once(xt, R[n0 + 2], RD[n0 + 2], LOAD[n0 + 2], pars, kk, 3 * nx, f)
    h6 = h / 6.0
    for i in range(nx):
        x[i] += h6 * (kk[i] + 2.0 * kk[nx + i] + 2.0 * kk[2 * nx + i] + kk[3 * nx + i])
    return ok


@njit(inline="always", **_JIT)
def tangent_stage(xt, vt, node, s, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq, eps):
    """RK4 stage s of the state and of the tangent vector at (xt, vt): the right-hand side
    into kk[s·nx:], its directional finite difference along vt (step eps) into kv[s·nx:]."""
    nx = N_X
    ok = rhs_once(xt, R[node], RD[node], LOAD[node], pars, kk, s * nx, f)
    for i in range(nx):
        xp[i] = xt[i] + eps * vt[i]
    rhs_once(xp, R[node], RD[node], LOAD[node], pars, fp, s * nx, fq)
    for i in range(nx):
        kv[s * nx + i] = (fp[s * nx + i] - kk[s * nx + i]) / eps
    return ok


@njit(**_JIT)
def tangent_step(x, v, h, j, R, RD, LOAD, pars, xt, vt, kk, kv, xp, fp, f, fq, eps):
    """One RK4 step of length h of the state x and of the tangent vector v (both in place)
    over the nodes 2j, 2j+1, 2j+2, the tangent stages by :func:`tangent_stage`; v is
    renormalized. Returns (ok, the norm of v before renormalizing). Compiled once and called
    (not inlined by numba): inlined, its four stages made ``periodic`` compile twice as long."""
    nx = N_X
    n0 = 2 * j
    a = 0.5 * h
    ok = tangent_stage(x, v, n0, 0, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq, eps)
    for i in range(nx):
        xt[i] = x[i] + a * kk[i]
        vt[i] = v[i] + a * kv[i]
    ok &= tangent_stage(xt, vt, n0 + 1, 1, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq, eps)
    for i in range(nx):
        xt[i] = x[i] + a * kk[nx + i]
        vt[i] = v[i] + a * kv[nx + i]
    ok &= tangent_stage(xt, vt, n0 + 1, 2, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq, eps)
    for i in range(nx):
        xt[i] = x[i] + h * kk[2 * nx + i]
        vt[i] = v[i] + h * kv[2 * nx + i]
    ok &= tangent_stage(xt, vt, n0 + 2, 3, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq, eps)
    h6 = h / 6.0
    norm = 0.0
    for i in range(nx):
        x[i] += h6 * (kk[i] + 2.0 * kk[nx + i] + 2.0 * kk[2 * nx + i] + kk[3 * nx + i])
        v[i] += h6 * (kv[i] + 2.0 * kv[nx + i] + 2.0 * kv[2 * nx + i] + kv[3 * nx + i])
        norm += v[i] * v[i]
    norm = np.sqrt(norm)
    for i in range(nx):
        v[i] /= norm
    return ok, norm


@njit(**_JIT)
def periodic(x0, n_periods, steps, h, forcing, pv, limit, out, record_from, out_every, rec):
    """:func:`periodic_run` without the Lyapunov growth (lle_out stays as given)."""
    return periodic_run(x0, n_periods, steps, h, forcing, pv, limit, out, record_from,
                        out_every, False, 0.0, rec)  # fmt: skip


@njit(**_JIT)
def periodic_lyapunov(x0, n_periods, steps, h, forcing, pv, limit, out, record_from,
                      out_every, eps, rec):  # fmt: skip
    """:func:`periodic_run` with the Lyapunov growth of the recorded periods."""
    return periodic_run(x0, n_periods, steps, h, forcing, pv, limit, out, record_from,
                        out_every, True, eps, rec)  # fmt: skip


@njit(inline="always", **_JIT)
def periodic_run(x0, n_periods, steps, h, forcing, pv, limit, out, record_from, out_every,
                 lyapunov, eps, rec):  # fmt: skip
    """RK4 over n_periods periods (steps per period, step h = T/steps) of a periodic forcing.

    For the recorded periods k = record_from … n_periods − 1: P_out[k − record_from] is the
    stroboscopic (Poincaré) state at t = kT; every out_every-th step the state and the outputs
    go to X_out and Y_out; with lyapunov, lle_out[k − record_from] is the log growth of a
    tangent vector over period k — the variational equation integrated with the RK4 stages,
    each stage's tangent derivative by a directional finite difference of the right-hand side
    (step eps), the vector renormalized after every step (Benettin). xlast receives the final
    (or failing) state. Returns (status, failed_period). (``forcing``: Forcing, ``out``:
    OutputRows, ``rec``: PeriodicOut = (P_out, X_out, Y_out, lle_out, xlast).)
    """
    R, RD, LOAD = forcing
    P_out, X_out, Y_out, lle_out, xlast = rec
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
    for i in range(nx):
        v[i] = 1.0 / np.sqrt(nx)
    row = 0
    for k in range(n_periods):
        rec = k >= record_from
        if rec:
            for i in range(nx):
                P_out[k - record_from, i] = x[i]
        growth = 0.0
        for j in range(steps):
            if rec and j % out_every == 0:
                node = 2 * j
                rhs_once(x, R[node], RD[node], LOAD[node], pars, kk, _AT0, f)
                for i in range(nx):
                    X_out[row, i] = x[i]
                outputs_at(x, kk, 0, f, R[node], RD[node], out, sig, Y_out, row)
                row += 1
            if lyapunov and rec:
                ok, norm = tangent_step(x, v, h, j, R, RD, LOAD, pars, xt, vt, kk, kv, xp, fp, f,
                                        fq, eps)  # fmt: skip
                growth += np.log(norm)
            else:
                ok = rk4_step(x, h, j, R, RD, LOAD, pars, xt, kk, f)
            st = BAD_MASS if not ok else check(x, limit)
            if st != OK:
                copy_into(xlast, x)
                return st, k
        if lyapunov and rec:
            lle_out[k - record_from] = growth
    copy_into(xlast, x)
    return OK, n_periods


@njit(parallel=True, **_JIT)
def periodic_batch(X0, n_periods, steps, h, forcing, pv, limit, record_from, P_out, status):
    """periodic() for many initial states in parallel (prange), sections only:
    P_out[m, k − record_from] the state of trajectory m at t = kT; status[m] its status."""
    R, RD, LOAD = forcing  # locals: see ensemble
    nx = N_X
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
                ok = rk4_step(x, h, j, R, RD, LOAD, pars, xt, kk, f)
                st = BAD_MASS if not ok else check(x, limit)
                if st != OK:
                    break
            if st != OK:
                break
        status[m] = st


@njit(**_JIT)
def monodromy(x0, steps, h, forcing, pv, limit, eps, xT, PHI):
    """One period from x0 with the variational equation ∂x(T)/∂x0 (the monodromy matrix) in
    PHI, every column by central finite differences of the right-hand side in the RK4 stages
    (step eps). xT receives x(T). Returns the status."""
    R, RD, LOAD = forcing
    pars = unpack(pv)
    nx = N_X
    x = copied(x0)
    xt = np.empty(nx)
    kk = np.empty(4 * nx)
    f = np.empty(N_EL)
    V = np.empty((nx, nx))  # the identity, by loops (np.eye compiles four helpers more)
    for i in range(nx):
        for c in range(nx):
            V[i, c] = 1.0 if i == c else 0.0
    vt = np.empty(nx)
    kv = np.empty((4, nx, nx))
    xp = np.empty(nx)
    fp = np.empty(nx)
    fm = np.empty(nx)
    fq = np.empty(N_EL)
    for j in range(steps):
        ok = True
        for s in range(4):
            a = _RK4_A[s] * h
            for i in range(nx):
                xt[i] = x[i] + (a * kk[(s - 1) * nx + i] if s > 0 else 0.0)
            node = 2 * j + _RK4_NODE[s]
            ok &= rhs_once(xt, R[node], RD[node], LOAD[node], pars, kk, s * nx, f)
            for c in range(nx):
                for i in range(nx):
                    vt[i] = V[i, c] + (a * kv[s - 1, i, c] if s > 0 else 0.0)
                for i in range(nx):
                    xp[i] = xt[i] + eps * vt[i]
                rhs_once(xp, R[node], RD[node], LOAD[node], pars, fp, _AT0, fq)
                for i in range(nx):
                    xp[i] = xt[i] - eps * vt[i]
                rhs_once(xp, R[node], RD[node], LOAD[node], pars, fm, _AT0, fq)
                for i in range(nx):
                    kv[s, i, c] = (fp[i] - fm[i]) / (2.0 * eps)
        h6 = h / 6.0
        for i in range(nx):
            x[i] += h6 * (kk[i] + 2.0 * kk[nx + i] + 2.0 * kk[2 * nx + i] + kk[3 * nx + i])
            for c in range(nx):
                V[i, c] += h6 * (kv[0, i, c] + 2.0 * kv[1, i, c] + 2.0 * kv[2, i, c] + kv[3, i, c])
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
        ok &= rhs_once(X[i], R[i], RD[i], LOAD[i], pars, XD[i], _AT0, F[i])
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
            rhs_once(xp, R[i], RD[i], LOAD[i], pars, fp, _AT0, f)
            xp[c] = X[i, c] - hc
            rhs_once(xp, R[i], RD[i], LOAD[i], pars, fm, _AT0, f)
            for k in range(nx):
                J[i, k, c] = (fp[k] - fm[k]) / (2.0 * hc)
