"""Compiled (numba) adaptive and implicit integrators over the flat element table.

- ``dopri5``: adaptive Dormand–Prince 5(4) whose steps end on every road node (no step
  straddles a node of the road interpolant);
- ``newmark``: Newmark average acceleration (β = 1/4, γ = 1/2, seed 003's "direct time
  integration") with Newton iterations per step.

They share the right-hand side, the divergence check and the status codes of
:mod:`ridelab.simulate._kernels`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ridelab.simulate._kernels import (
    BAD_MASS,
    MAX_STEPS,
    NEWTON_FAILED,
    OK,
    UNDERFLOW,
    _check,
    evaluate,
)


@njit(cache=True, error_model="numpy")
def newmark(
    x0,
    dt,
    n_steps,
    R,
    RD,
    code,
    P,
    gp,
    gi,
    gv,
    hp,
    hi,
    hv,
    ctl,
    GS,
    HS,
    ys0,
    soff,
    mass,
    varm,
    mpoly,
    W,
    qs,
    limit,
    tol,
    max_iter,
    X,
):
    """Newmark average acceleration (β = 1/4, γ = 1/2; seed 003's "direct time integration")
    with the internal states by the trapezoidal rule, solved by Newton's method each step.

    Unknowns of step k → k+1: the accelerations ``a`` and internal states ``z``:
    ``q = q_k + h v_k + h²/4 (a_k + a)``, ``v = v_k + h/2 (a_k + a)``,
    ``z = z_k + h/2 (ż_k + ż)``, with ``a, ż`` from the equations at ``t_{k+1}``. The Jacobian
    is by forward differences of the right-hand side. Returns ``(status, failed_step)``.
    """
    nx = x0.shape[0]
    n = mass.shape[0]
    nz = nx - 2 * n
    nu = n + nz
    n_el = code.shape[0]
    x = x0.copy()
    xd = np.empty(nx)
    xt = np.empty(nx)
    xdt = np.empty(nx)
    f = np.empty(n_el)
    sv = np.zeros(2 * n_el + 2)
    res = np.empty(nu)
    res2 = np.empty(nu)
    J = np.empty((nu, nu))
    u = np.empty(nu)
    X[0] = x
    h = dt
    for k in range(n_steps + 1):
        i = 2 * k
        if k == 0:
            evaluate(
                x,
                0,
                R[0],
                RD[0],
                code,
                P,
                gp,
                gi,
                gv,
                hp,
                hi,
                hv,
                ctl,
                GS,
                HS,
                ys0,
                soff,
                mass,
                varm,
                mpoly,
                W,
                qs,
                xd,
                0,
                f,
                sv,
            )
        if k == n_steps:
            break
        # predictor: constant acceleration and state rate
        for j in range(n):
            u[j] = xd[n + j]
        for j in range(nz):
            u[n + j] = x[2 * n + j] + h * xd[2 * n + j]
        converged = False
        for _it in range(max_iter):
            for c in range(nu + 1):  # c = 0: residual; c >= 1: perturbed column c - 1
                du = 0.0
                if c >= 1:
                    du = 1e-7 * max(1.0, abs(u[c - 1]))
                    u[c - 1] += du
                for j in range(n):
                    asum = xd[n + j] + u[j]
                    xt[j] = x[j] + h * x[n + j] + 0.25 * h * h * asum
                    xt[n + j] = x[n + j] + 0.5 * h * asum
                for j in range(nz):
                    xt[2 * n + j] = u[n + j]
                evaluate(
                    xt,
                    0,
                    R[i + 2],
                    RD[i + 2],
                    code,
                    P,
                    gp,
                    gi,
                    gv,
                    hp,
                    hi,
                    hv,
                    ctl,
                    GS,
                    HS,
                    ys0,
                    soff,
                    mass,
                    varm,
                    mpoly,
                    W,
                    qs,
                    xdt,
                    0,
                    f,
                    sv,
                )
                rr = res if c == 0 else res2
                for j in range(n):
                    rr[j] = u[j] - xdt[n + j]
                for j in range(nz):
                    rr[n + j] = u[n + j] - x[2 * n + j] - 0.5 * h * (xd[2 * n + j] + xdt[2 * n + j])
                if c >= 1:
                    u[c - 1] -= du
                    for j in range(nu):
                        J[j, c - 1] = (res2[j] - res[j]) / du
            delta = np.linalg.solve(J, res)
            big = 0.0
            for j in range(nu):
                u[j] -= delta[j]
                sc = abs(delta[j]) / (1e-12 + tol * max(1.0, abs(u[j])))
                if sc > big:
                    big = sc
            if not np.isfinite(big):
                break
            if big <= 1.0:
                converged = True
                break
        if not converged:
            return NEWTON_FAILED, k
        for j in range(n):
            asum = xd[n + j] + u[j]
            x[j] = x[j] + h * x[n + j] + 0.25 * h * h * asum
            x[n + j] = x[n + j] + 0.5 * h * asum
        for j in range(nz):
            x[2 * n + j] = u[n + j]
        evaluate(
            x,
            0,
            R[i + 2],
            RD[i + 2],
            code,
            P,
            gp,
            gi,
            gv,
            hp,
            hi,
            hv,
            ctl,
            GS,
            HS,
            ys0,
            soff,
            mass,
            varm,
            mpoly,
            W,
            qs,
            xd,
            0,
            f,
            sv,
        )
        X[k + 1] = x
        st = _check(x, limit)
        if st != OK:
            return st, k
    return OK, n_steps


@njit(cache=True, error_model="numpy")
def _hermite(r0, r1, d0, d1, h, s, out_r, out_rd):
    """Cubic Hermite road and its rate at fraction ``s`` of a node interval of length ``h``."""
    s2 = s * s
    s3 = s2 * s
    h00 = 2.0 * s3 - 3.0 * s2 + 1.0
    h10 = s3 - 2.0 * s2 + s
    h01 = -2.0 * s3 + 3.0 * s2
    h11 = s3 - s2
    g00 = (6.0 * s2 - 6.0 * s) / h
    g10 = 3.0 * s2 - 4.0 * s + 1.0
    g01 = (-6.0 * s2 + 6.0 * s) / h
    g11 = 3.0 * s2 - 2.0 * s
    for j in range(r0.shape[0]):
        out_r[j] = h00 * r0[j] + h10 * h * d0[j] + h01 * r1[j] + h11 * h * d1[j]
        out_rd[j] = g00 * r0[j] + g10 * d0[j] + g01 * r1[j] + g11 * d1[j]


# Dormand–Prince 5(4): nodes, stage matrix (row 6 = the 5th-order weights, FSAL), error weights
_DP_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_DP_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
        [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
    ]
)
_DP_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])


@njit(cache=True, error_model="numpy")
def dopri5(
    x0,
    h_node,
    n_nodes,
    out_every,
    R,
    RD,
    code,
    P,
    gp,
    gi,
    gv,
    hp,
    hi,
    hv,
    ctl,
    GS,
    HS,
    ys0,
    soff,
    mass,
    varm,
    mpoly,
    W,
    qs,
    limit,
    rtol,
    atol,
    max_steps,
    X,
    stats,
):
    """Adaptive Dormand–Prince 5(4) over the road node intervals ``[i·h, (i+1)·h]``.

    The road inside an interval is the cubic Hermite interpolant of the node values and rates.
    Each interval is integrated with as many adaptive steps as needed and ends exactly on its
    node; every ``out_every``-th node is written to ``X``. ``stats`` receives
    ``[accepted, rejected, rhs evaluations]``. Returns ``(status, failed_node)``.
    """
    nx = x0.shape[0]
    n_el = code.shape[0]
    nr = R.shape[1]
    x = x0.copy()
    xt = np.empty(7 * nx)  # stage states; row 6 is the new solution
    kk = np.empty(7 * nx)  # stage derivatives; row 6 = f(new solution) (FSAL)
    f = np.empty(n_el)
    sv = np.zeros(2 * n_el + 2)
    rr = np.empty(nr)
    rrd = np.empty(nr)
    X[0] = x
    h = 0.5 * h_node
    n_acc = 0
    n_rej = 0
    n_f = 0
    need_k1 = True
    for i in range(n_nodes - 1):
        r0 = R[i]
        r1 = R[i + 1]
        d0 = RD[i]
        d1 = RD[i + 1]
        s = 0.0  # local time inside the interval, s
        while s < h_node:
            if n_acc + n_rej >= max_steps:
                stats[0], stats[1], stats[2] = n_acc, n_rej, n_f
                return MAX_STEPS, i
            last = False
            if s + h >= h_node * (1.0 - 1e-12):
                h_try = h_node - s
                last = True
            else:
                h_try = h
            if h_try < 1e-14 * h_node:
                stats[0], stats[1], stats[2] = n_acc, n_rej, n_f
                return UNDERFLOW, i
            ok = True
            for st in range(7):
                if st == 0 and not need_k1:
                    continue
                for j in range(nx):
                    acc = x[j]
                    for m in range(st):
                        acc += h_try * _DP_A[st, m] * kk[m * nx + j]
                    xt[st * nx + j] = acc
                frac = (s + _DP_C[st] * h_try) / h_node
                if st >= 5 or frac > 1.0:
                    frac = min(frac, 1.0)
                    if last:
                        frac = 1.0
                _hermite(r0, r1, d0, d1, h_node, frac, rr, rrd)
                ok &= evaluate(
                    xt,
                    st * nx,
                    rr,
                    rrd,
                    code,
                    P,
                    gp,
                    gi,
                    gv,
                    hp,
                    hi,
                    hv,
                    ctl,
                    GS,
                    HS,
                    ys0,
                    soff,
                    mass,
                    varm,
                    mpoly,
                    W,
                    qs,
                    kk,
                    st * nx,
                    f,
                    sv,
                )
                n_f += 1
            need_k1 = False
            err = 0.0
            finite = True
            for j in range(nx):
                e = 0.0
                for m in range(7):
                    e += _DP_E[m] * kk[m * nx + j]
                e *= h_try
                xn = xt[6 * nx + j]
                sc = atol + rtol * max(abs(x[j]), abs(xn))
                q = e / sc
                err += q * q
                if not np.isfinite(xn):
                    finite = False
            err = np.sqrt(err / nx) if finite else np.inf
            if err <= 1.0:
                n_acc += 1
                s = h_node if last else s + h_try
                for j in range(nx):
                    x[j] = xt[6 * nx + j]
                    kk[j] = kk[6 * nx + j]
                if not ok:
                    stats[0], stats[1], stats[2] = n_acc, n_rej, n_f
                    return BAD_MASS, i
                stc = _check(x, limit)
                if stc != OK:
                    stats[0], stats[1], stats[2] = n_acc, n_rej, n_f
                    return stc, i
                fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err ** (-0.2)))
                h_new = h_try * fac
                if not last or h_new < h:
                    h = h_new
            else:
                n_rej += 1
                if np.isfinite(err):
                    h = h_try * max(0.2, 0.9 * err ** (-0.2))
                else:
                    h = 0.2 * h_try
        if (i + 1) % out_every == 0:
            X[(i + 1) // out_every] = x
    stats[0], stats[1], stats[2] = n_acc, n_rej, n_f
    return OK, n_nodes - 1
