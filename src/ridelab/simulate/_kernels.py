"""Compiled (numba) kernels over the flat element table.

Everything here works on plain arrays (see :class:`ridelab.simulate._system.SimArrays`):

- ``element_force``: type-code dispatch of every element law (codes 1–9), the compiled twin of
  each element class's ``force``/``state_rate`` (the contract test checks they agree);
- ``evaluate``: the right-hand side ``ẋ = F(x, r, ṙ)`` of the first-order system
  ``x = [q, q̇, z]`` (absolute DOFs from the zero-deflection reference, their rates, element
  internal states) and the element forces;
- ``rk4``: fixed-step classical Runge–Kutta with road samples at the step and half-step nodes;
- ``dopri5``: adaptive Dormand–Prince 5(4) whose steps end on every road node (no step
  straddles a node of the road interpolant);
- ``outputs_at``: outputs as a linear map of ``[q − q_s, q̇, q̈, f − f_s, r, ṙ]``;
- ``mc_rk4``: the ensemble loop, ``prange`` over realizations.

Status codes returned by the integrators: 0 ok, 1 non-finite state, 2 state beyond the
divergence limit, 3 non-positive mass, 4 too many steps, 5 step size underflow.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

OK, NONFINITE, EXPLODED, BAD_MASS, MAX_STEPS, UNDERFLOW = 0, 1, 2, 3, 4, 5


@njit(cache=True)
def element_force(code, p, d, v, ys, vs, z, off, zd):
    """Force (N, tension positive) of one element; writes its state rates into ``zd[off:]``.

    ``d``, ``v``: deflection (m) and rate (m/s) of the element's port; ``ys``, ``vs``: sensor
    displacement from static equilibrium (m) and sensor velocity (m/s) (control elements only).
    """
    if code == 1:  # LinearSpringDamper [k, c]
        return p[0] * d + p[1] * v
    elif code == 2:  # PolynomialSpring [k0, k1, k2, k3]
        return p[0] + d * (p[1] + d * (p[2] + d * p[3]))
    elif code == 3:  # PolynomialDamper [c1, c2, c3, c1b, c2b, c3b]
        if v > 0.0:
            return v * (p[0] + v * (p[1] + v * p[2]))
        return v * (p[3] + v * (p[4] + v * p[5]))
    elif code == 4:  # Tyre [k(V), k_cubic, c(V), lift_off]
        f = p[0] * d + p[1] * d * d * d + p[2] * v
        if p[3] != 0.0:
            if d < 0.0:
                if f > 0.0:
                    f = 0.0
            else:
                f = 0.0
        return f
    elif code == 5:  # BoucWen [k, c, alpha, A, beta_u, gamma_u, n, d_static, f_static]
        u = z[off]
        au = abs(u)
        n = p[6]
        if n == 1.0:
            zd[off] = p[3] * v - p[4] * abs(v) * u - p[5] * v * au
        else:
            aun1 = au ** (n - 1.0)
            zd[off] = p[3] * v - p[4] * abs(v) * aun1 * u - p[5] * v * aun1 * au
        return p[8] + p[2] * p[0] * (d - p[7]) + (1.0 - p[2]) * p[0] * u + p[1] * v
    elif code == 6:  # CubicSpringDamper [k3, c]
        return p[0] * d * d * d + p[1] * v
    elif code == 7:  # SpencerMRDamper [alpha, c0, c1, k0, k1, x0, beta, gamma, A, n]
        zz = z[off]
        y = z[off + 1]
        yd = (p[0] * zz + p[1] * v + p[3] * (d - y)) / (p[1] + p[2])
        r = v - yd
        az = abs(zz)
        azn = az ** p[9]
        azn1 = az ** (p[9] - 1.0) if p[9] != 1.0 else 1.0
        zd[off] = -p[7] * abs(r) * zz * azn1 - p[6] * r * azn + p[8] * r
        zd[off + 1] = yd
        return p[2] * yd + p[4] * (d - p[5])
    elif code == 8:  # SemiActiveDamper [c_min, c_max, c_sky, c_ground, on_off]
        # vs = absolute velocity of the top port; bottom velocity = vs - v
        fdes = p[2] * vs - p[3] * (vs - v)
        if v == 0.0:
            return 0.0
        if p[4] != 0.0:
            c = p[1] if fdes * v > 0.0 else p[0]
        else:
            c = fdes / v
            if c < p[0]:
                c = p[0]
            elif c > p[1]:
                c = p[1]
        return c * v
    elif code == 9:  # PIDActuator [kp, ki, kd, f_max]
        zd[off] = ys
        f = p[0] * ys + p[1] * z[off] + p[2] * vs
        if f > p[3]:
            f = p[3]
        elif f < -p[3]:
            f = -p[3]
        return f
    return np.nan


@njit(cache=True)
def evaluate(x, r, rd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, xd, f):
    """Right-hand side: writes ``ẋ`` into ``xd`` and element forces into ``f``.

    Returns False when a mass became non-positive.
    """
    n = mass.shape[0]
    n_el = code.shape[0]
    n_road = r.shape[0]
    for j in range(n):
        xd[n + j] = W[j]
    z = x[2 * n :]
    zd = xd[2 * n :]
    for e in range(n_el):
        d = 0.0
        v = 0.0
        for j in range(n):
            g = G[e, j]
            if g != 0.0:
                d += g * x[j]
                v += g * x[n + j]
        for j in range(n_road):
            h = H[e, j]
            if h != 0.0:
                d += h * r[j]
                v += h * rd[j]
        ys = 0.0
        vs = 0.0
        if code[e] >= 8:
            ys = -ys0[e]
            for j in range(n):
                ys += GS[e, j] * x[j]
                vs += GS[e, j] * x[n + j]
            for j in range(n_road):
                ys += HS[e, j] * r[j]
                vs += HS[e, j] * rd[j]
        fe = element_force(code[e], P[e], d, v, ys, vs, z, soff[e], zd)
        f[e] = fe
        for j in range(n):
            g = G[e, j]
            if g != 0.0:
                xd[n + j] -= g * fe
    ok = True
    for j in range(n):
        xd[j] = x[n + j]
        m = mass[j]
        if mpoly[j, 0] != 0.0 or mpoly[j, 1] != 0.0:
            dq = x[j] - qs[j]
            m = m + dq * (mpoly[j, 0] + dq * mpoly[j, 1])
            if m <= 0.0:
                ok = False
        xd[n + j] /= m
    return ok


@njit(cache=True)
def _check(x, limit):
    for i in range(x.shape[0]):
        xi = x[i]
        if not np.isfinite(xi):
            return NONFINITE
        if abs(xi) > limit:
            return EXPLODED
    return OK


@njit(cache=True)
def rk4(x0, dt, n_steps, R, RD, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, limit, X):
    """Classical RK4; ``R``/``RD`` hold the road and its rate at nodes ``k·dt/2``.

    Writes the state after each step into ``X`` (row 0 = ``x0``). Returns
    ``(status, failed_step)``.
    """
    nx = x0.shape[0]
    n_el = code.shape[0]
    x = x0.copy()
    xt = np.empty(nx)
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    f = np.empty(n_el)
    X[0] = x
    h2 = 0.5 * dt
    h6 = dt / 6.0
    for k in range(n_steps):
        i = 2 * k
        ok = evaluate(x, R[i], RD[i], code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k1, f)
        for j in range(nx):
            xt[j] = x[j] + h2 * k1[j]
        ok &= evaluate(
            xt, R[i + 1], RD[i + 1], code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k2, f
        )
        for j in range(nx):
            xt[j] = x[j] + h2 * k2[j]
        ok &= evaluate(
            xt, R[i + 1], RD[i + 1], code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k3, f
        )
        for j in range(nx):
            xt[j] = x[j] + dt * k3[j]
        ok &= evaluate(
            xt, R[i + 2], RD[i + 2], code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k4, f
        )
        for j in range(nx):
            x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        X[k + 1] = x
        if not ok:
            return BAD_MASS, k
        s = _check(x, limit)
        if s != OK:
            return s, k
    return OK, n_steps


@njit(cache=True)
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


# Dormand–Prince 5(4) tableau
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = (
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
)
_B1, _B3, _B4, _B5, _B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
_E1, _E3, _E4, _E5, _E6, _E7 = (
    71.0 / 57600.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
)


@njit(cache=True)
def dopri5(
    x0,
    h_node,
    n_nodes,
    out_every,
    R,
    RD,
    code,
    P,
    G,
    H,
    GS,
    HS,
    ys0,
    soff,
    mass,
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
    xn = np.empty(nx)
    xt = np.empty(nx)
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    k5 = np.empty(nx)
    k6 = np.empty(nx)
    k7 = np.empty(nx)
    f = np.empty(n_el)
    rr = np.empty(nr)
    rrd = np.empty(nr)
    X[0] = x
    h = 0.5 * h_node
    n_acc = 0
    n_rej = 0
    n_f = 0
    for i in range(n_nodes - 1):
        r0 = R[i]
        r1 = R[i + 1]
        d0 = RD[i]
        d1 = RD[i + 1]
        s = 0.0  # local time inside the interval, s
        _hermite(r0, r1, d0, d1, h_node, 0.0, rr, rrd)
        ok = evaluate(x, rr, rrd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k1, f)
        n_f += 1
        if not ok:
            return BAD_MASS, i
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
            for j in range(nx):
                xt[j] = x[j] + h_try * _A21 * k1[j]
            _hermite(r0, r1, d0, d1, h_node, (s + _C2 * h_try) / h_node, rr, rrd)
            evaluate(xt, rr, rrd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k2, f)
            for j in range(nx):
                xt[j] = x[j] + h_try * (_A31 * k1[j] + _A32 * k2[j])
            _hermite(r0, r1, d0, d1, h_node, (s + _C3 * h_try) / h_node, rr, rrd)
            evaluate(xt, rr, rrd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k3, f)
            for j in range(nx):
                xt[j] = x[j] + h_try * (_A41 * k1[j] + _A42 * k2[j] + _A43 * k3[j])
            _hermite(r0, r1, d0, d1, h_node, (s + _C4 * h_try) / h_node, rr, rrd)
            evaluate(xt, rr, rrd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k4, f)
            for j in range(nx):
                xt[j] = x[j] + h_try * (_A51 * k1[j] + _A52 * k2[j] + _A53 * k3[j] + _A54 * k4[j])
            _hermite(r0, r1, d0, d1, h_node, (s + _C5 * h_try) / h_node, rr, rrd)
            evaluate(xt, rr, rrd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k5, f)
            for j in range(nx):
                xt[j] = x[j] + h_try * (
                    _A61 * k1[j] + _A62 * k2[j] + _A63 * k3[j] + _A64 * k4[j] + _A65 * k5[j]
                )
            _hermite(r0, r1, d0, d1, h_node, min((s + h_try) / h_node, 1.0), rr, rrd)
            evaluate(xt, rr, rrd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k6, f)
            for j in range(nx):
                xn[j] = x[j] + h_try * (
                    _B1 * k1[j] + _B3 * k3[j] + _B4 * k4[j] + _B5 * k5[j] + _B6 * k6[j]
                )
            ok = evaluate(xn, rr, rrd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k7, f)
            n_f += 6
            err = 0.0
            finite = True
            for j in range(nx):
                e = h_try * (
                    _E1 * k1[j]
                    + _E3 * k3[j]
                    + _E4 * k4[j]
                    + _E5 * k5[j]
                    + _E6 * k6[j]
                    + _E7 * k7[j]
                )
                sc = atol + rtol * max(abs(x[j]), abs(xn[j]))
                q = e / sc
                err += q * q
                if not np.isfinite(xn[j]):
                    finite = False
            err = np.sqrt(err / nx) if finite else np.inf
            if err <= 1.0:
                n_acc += 1
                s = h_node if last else s + h_try
                for j in range(nx):
                    x[j] = xn[j]
                    k1[j] = k7[j]
                if not ok:
                    return BAD_MASS, i
                st = _check(x, limit)
                if st != OK:
                    stats[0], stats[1], stats[2] = n_acc, n_rej, n_f
                    return st, i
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


@njit(cache=True)
def signals(x, r, rd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, fs, sig, xd, f):
    """Fill ``sig = [q − q_s, q̇, q̈, f − f_s, r, ṙ]`` for one state."""
    n = mass.shape[0]
    n_el = code.shape[0]
    nr = r.shape[0]
    evaluate(x, r, rd, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, xd, f)
    for j in range(n):
        sig[j] = x[j] - qs[j]
        sig[n + j] = x[n + j]
        sig[2 * n + j] = xd[n + j]
    for e in range(n_el):
        sig[3 * n + e] = f[e] - fs[e]
    for j in range(nr):
        sig[3 * n + n_el + j] = r[j]
        sig[3 * n + n_el + nr + j] = rd[j]


@njit(cache=True)
def outputs_at(
    X, R, RD, node_step, code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, fs, S, y0, Y, F
):
    """Outputs ``Y[i] = S·sig_i + y0`` and element forces ``F[i]`` for each stored state."""
    n = mass.shape[0]
    nx = X.shape[1]
    n_el = code.shape[0]
    nr = R.shape[1]
    sig = np.empty(3 * n + n_el + 2 * nr)
    xd = np.empty(nx)
    f = np.empty(n_el)
    for i in range(X.shape[0]):
        k = i * node_step
        signals(
            X[i], R[k], RD[k], code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, fs, sig, xd, f
        )
        for e in range(n_el):
            F[i, e] = f[e]
        for o in range(S.shape[0]):
            acc = y0[o]
            for m in range(sig.shape[0]):
                acc += S[o, m] * sig[m]
            Y[i, o] = acc


@njit(cache=True, parallel=True)
def mc_rk4(
    x0,
    dt,
    n_steps,
    keep_from,
    R,
    RD,
    code,
    P,
    G,
    H,
    GS,
    HS,
    ys0,
    soff,
    mass,
    mpoly,
    W,
    qs,
    fs,
    S,
    y0,
    limit,
    Y,
    status,
    failed,
):
    """RK4 for many road realizations in parallel (``prange``), outputs computed on the fly.

    ``R``/``RD``: (n_real, 2·n_steps + 1, n_road). Outputs of steps ``keep_from … n_steps`` go
    to ``Y[real, step − keep_from]``. ``status[real]``/``failed[real]`` as :func:`rk4`.
    """
    n_real = R.shape[0]
    nx = x0.shape[0]
    n = mass.shape[0]
    n_el = code.shape[0]
    nr = R.shape[2]
    for m in prange(n_real):
        x = x0.copy()
        xt = np.empty(nx)
        k1 = np.empty(nx)
        k2 = np.empty(nx)
        k3 = np.empty(nx)
        k4 = np.empty(nx)
        f = np.empty(n_el)
        sig = np.empty(3 * n + n_el + 2 * nr)
        Rm = R[m]
        RDm = RD[m]
        st = OK
        h2 = 0.5 * dt
        h6 = dt / 6.0
        for k in range(n_steps + 1):
            i = 2 * k
            ok = evaluate(
                x, Rm[i], RDm[i], code, P, G, H, GS, HS, ys0, soff, mass, mpoly, W, qs, k1, f
            )
            if k >= keep_from:
                for j in range(n):
                    sig[j] = x[j] - qs[j]
                    sig[n + j] = x[n + j]
                    sig[2 * n + j] = k1[n + j]
                for e in range(n_el):
                    sig[3 * n + e] = f[e] - fs[e]
                for j in range(nr):
                    sig[3 * n + n_el + j] = Rm[i, j]
                    sig[3 * n + n_el + nr + j] = RDm[i, j]
                for o in range(S.shape[0]):
                    acc = y0[o]
                    for q in range(sig.shape[0]):
                        acc += S[o, q] * sig[q]
                    Y[m, k - keep_from, o] = acc
            if k == n_steps:
                break
            for j in range(nx):
                xt[j] = x[j] + h2 * k1[j]
            ok &= evaluate(
                xt,
                Rm[i + 1],
                RDm[i + 1],
                code,
                P,
                G,
                H,
                GS,
                HS,
                ys0,
                soff,
                mass,
                mpoly,
                W,
                qs,
                k2,
                f,
            )
            for j in range(nx):
                xt[j] = x[j] + h2 * k2[j]
            ok &= evaluate(
                xt,
                Rm[i + 1],
                RDm[i + 1],
                code,
                P,
                G,
                H,
                GS,
                HS,
                ys0,
                soff,
                mass,
                mpoly,
                W,
                qs,
                k3,
                f,
            )
            for j in range(nx):
                xt[j] = x[j] + dt * k3[j]
            ok &= evaluate(
                xt,
                Rm[i + 2],
                RDm[i + 2],
                code,
                P,
                G,
                H,
                GS,
                HS,
                ys0,
                soff,
                mass,
                mpoly,
                W,
                qs,
                k4,
                f,
            )
            for j in range(nx):
                x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            if not ok:
                st = BAD_MASS
            else:
                st = _check(x, limit)
            if st != OK:
                status[m] = st
                failed[m] = k
                break
        if st == OK:
            status[m] = OK
            failed[m] = n_steps
