"""Compiled (numba) kernels over the flat element table.

Everything here works on plain arrays (see :class:`ridelab.simulate._system.SimArrays`):

- ``element_force``: type-code dispatch of every element law (codes 1–9), the compiled twin of
  each element class's ``force``/``state_rate`` (the contract test checks they agree);
- ``evaluate``: the right-hand side ``ẋ = F(x, r, ṙ)`` of the first-order system
  ``x = [q, q̇, z]`` (absolute DOFs from the zero-deflection reference, their rates, element
  internal states) and the element forces;
- ``rk4``: fixed-step classical Runge–Kutta with road samples at the step and half-step nodes;
- ``dopri5`` and ``newmark`` live in :mod:`ridelab.simulate._adaptive`;
- ``signals_at``: the signals ``[q − q_s, q̇, q̈, f − f_s, r, ṙ]`` outputs are linear in;
- ``mc_rk4``: the ensemble loop, ``prange`` over realizations.

All kernels use numba's ``error_model="numpy"`` (a division by zero gives inf/nan, which the
divergence check reports) and inline the element laws: raise-capable calls inside the stage
loops made the generic kernel several times slower.

Status codes returned by the integrators: 0 ok, 1 non-finite state, 2 state beyond the
divergence limit, 3 non-positive mass, 4 too many steps, 5 step size underflow, 6 Newton
failure (Newmark).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

OK, NONFINITE, EXPLODED, BAD_MASS, MAX_STEPS, UNDERFLOW, NEWTON_FAILED = 0, 1, 2, 3, 4, 5, 6

#: width of the parameter rows the kernels read (rows are zero-padded to it)
N_PAR = 16


@njit(cache=True, inline="always", error_model="numpy")
def n_states_of(code):
    """Internal states of an element type code (the kernels' copy of ``Element.n_states``)."""
    if code == 5 or code == 9:
        return 1
    if code == 7:
        return 2
    if code == 10:
        return 3
    return 0


@njit(cache=True, inline="always", error_model="numpy")
def _linear(p0, p1, d, v):
    return p0 * d + p1 * v


@njit(cache=True, inline="always", error_model="numpy")
def _poly_spring(p0, p1, p2, p3, d):
    return p0 + d * (p1 + d * (p2 + d * p3))


@njit(cache=True, inline="always", error_model="numpy")
def _poly_damper(p0, p1, p2, p3, p4, p5, v):
    reb = v > 0.0
    a1 = p0 if reb else p3
    a2 = p1 if reb else p4
    a3 = p2 if reb else p5
    return v * (a1 + v * (a2 + v * a3))


@njit(cache=True, inline="always", error_model="numpy")
def _tyre(p0, p1, p2, p3, d, v):
    f = p0 * d + p1 * d * d * d + p2 * v
    if p3 != 0.0:
        f = min(f, 0.0) if d < 0.0 else 0.0
    return f


@njit(cache=True, inline="always", error_model="numpy")
def _bouc_wen(p0, p1, p2, p3, p4, p5, p6, p7, p8, d, v, u):
    au = abs(u)
    aun1 = 1.0 if p6 == 1.0 else au ** (p6 - 1.0)
    zd = p3 * v - p4 * abs(v) * aun1 * u - p5 * v * aun1 * au
    f = p8 + p2 * p0 * (d - p7) + (1.0 - p2) * p0 * u + p1 * v
    return f, zd


@njit(cache=True, inline="always", error_model="numpy")
def _spencer(p0, p1, p2, p3, p4, p5, p6, p7, p8, p9, d, v, zz, y):
    yd = (p0 * zz + p1 * v + p3 * (d - y)) / (p1 + p2)
    r = v - yd
    az = abs(zz)
    azn1 = 1.0 if p9 == 1.0 else az ** (p9 - 1.0)
    zd = -p7 * abs(r) * zz * azn1 - p6 * r * azn1 * az + p8 * r
    return p2 * yd + p4 * (d - p5), zd, yd


@njit(cache=True, inline="always", error_model="numpy")
def _semi_active(p0, p1, p2, p3, p4, v, vs):
    # vs = absolute velocity of the top port; bottom velocity = vs - v
    fdes = p2 * vs - p3 * (vs - v)
    vv = v if v != 0.0 else 1.0
    if p4 != 0.0:
        c = p1 if fdes * v > 0.0 else p0
    else:
        c = min(max(fdes / vv, p0), p1)
    return c * v if v != 0.0 else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _pid(p0, p1, p2, p3, ys, vs, z0):
    f = p0 * ys + p1 * z0 + p2 * vs
    return min(max(f, -p3), p3)


@njit(cache=True, inline="always", error_model="numpy")
def mr_semi_active(
    p0, p1, p2, p3, p4, p5, p6, p7, p8, p9, p10, p11, p12, p13, p14, p15, d, v, vs, zz, y, u
):
    """Code 10, SemiActiveMRDamper ``[αa, αb, c0a, c0b, c1a, c1b, k0, k1, x0, β, γ, A, n,
    v_max, η, c_sky]`` (force coefficients scaled): returns ``(f, ż, ẏ, u̇)``."""
    al = p0 + p1 * u
    c0 = p2 + p3 * u
    c1 = p4 + p5 * u
    yd = (al * zz + c0 * v + p6 * (d - y)) / (c0 + c1)
    r = v - yd
    az = abs(zz)
    azn1 = 1.0 if p12 == 1.0 else az ** (p12 - 1.0)
    zd = -p10 * abs(r) * zz * azn1 - p9 * r * azn1 * az + p11 * r
    fd = c1 * yd
    vcmd = p13 if (p15 * vs - fd) * fd > 0.0 else 0.0
    return fd + p7 * (d - p8), zd, yd, -p14 * (u - vcmd)


@njit(cache=True, inline="always", error_model="numpy")
def element_force(code, p0, p1, p2, p3, p4, p5, p6, p7, p8, p9, d, v, ys, vs, z0, z1):
    """Force (N, tension positive) of one element and the rates of its (up to two) states.

    Scalars only (no arrays cross the call): the parameter row ``p0…p9``
    (``Element.parameter_row``), deflection ``d`` (m) and rate ``v`` (m/s), sensor
    displacement from equilibrium ``ys`` (m) and velocity ``vs`` (m/s) (control elements),
    internal states ``z0, z1``. Returns ``(f, ż0, ż1)``. Codes: 1 LinearSpringDamper
    ``[k, c]``; 2 PolynomialSpring ``[k0..k3]``; 3 PolynomialDamper ``[c1, c2, c3, c1b, c2b,
    c3b]``; 4 Tyre ``[k(V), k_cubic, c(V), lift_off]``; 5 BoucWenSpring ``[k, c, α, A, β_u,
    γ_u, n, δ_s, f_s]``; 6 CubicSpringDamper ``[k3, c]``; 7 SpencerMRDamper ``[α, c0, c1, k0,
    k1, x0, β, γ, A, n]``; 8 SemiActiveDamper ``[c_min, c_max, c_sky, c_ground, on_off]``;
    9 PIDActuator ``[kp, ki, kd, f_max]``; code 10 (three states) is
    :func:`mr_semi_active`.
    """
    f = np.nan
    r0 = 0.0
    r1 = 0.0
    if code == 1:
        f = _linear(p0, p1, d, v)
    elif code == 2:
        f = _poly_spring(p0, p1, p2, p3, d)
    elif code == 3:
        f = _poly_damper(p0, p1, p2, p3, p4, p5, v)
    elif code == 4:
        f = _tyre(p0, p1, p2, p3, d, v)
    elif code == 5:
        f, r0 = _bouc_wen(p0, p1, p2, p3, p4, p5, p6, p7, p8, d, v, z0)
    elif code == 6:
        f = p0 * d * d * d + p1 * v
    elif code == 7:
        f, r0, r1 = _spencer(p0, p1, p2, p3, p4, p5, p6, p7, p8, p9, d, v, z0, z1)
    elif code == 8:
        f = _semi_active(p0, p1, p2, p3, p4, v, vs)
    elif code == 9:
        f = _pid(p0, p1, p2, p3, ys, vs, z0)
        r0 = ys
    return f, r0, r1


@njit(cache=True, inline="always", error_model="numpy")
def evaluate(
    x,
    xo,
    r,
    rd,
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
    o,
    f,
    sv,
):
    """Right-hand side at the state ``x[xo : xo + nx]``: writes ``ẋ`` into ``xd[o : o + nx]``
    and the element forces into ``f``. Returns False when a mass became non-positive.

    Inlined into each kernel at one call site (stage loops), so no arrays cross a call.
    """
    n = mass.shape[0]
    n_el = code.shape[0]
    n_road = r.shape[0]
    for j in range(n):
        xd[o + n + j] = W[j]
    # sensor signals of the control elements (codes 8+) only, before the element loop
    for t in range(ctl.shape[0]):
        e = ctl[t]
        ys = -ys0[e]
        vs = 0.0
        for j in range(n):
            ys += GS[e, j] * x[xo + j]
            vs += GS[e, j] * x[xo + n + j]
        for j in range(n_road):
            ys += HS[e, j] * r[j]
            vs += HS[e, j] * rd[j]
        sv[2 * e] = ys
        sv[2 * e + 1] = vs
    for e in range(n_el):
        d = 0.0
        v = 0.0
        for t in range(gp[e], gp[e + 1]):
            j = gi[t]
            g = gv[t]
            d += g * x[xo + j]
            v += g * x[xo + n + j]
        for t in range(hp[e], hp[e + 1]):
            j = hi[t]
            d += hv[t] * r[j]
            v += hv[t] * rd[j]
        c = code[e]
        ys = sv[2 * e]
        vs = sv[2 * e + 1]
        ns = n_states_of(c)
        zi = 2 * n + soff[e]
        if c == 10:
            fe, r0, r1, r2 = mr_semi_active(
                P[e, 0], P[e, 1], P[e, 2], P[e, 3], P[e, 4], P[e, 5], P[e, 6], P[e, 7],
                P[e, 8], P[e, 9], P[e, 10], P[e, 11], P[e, 12], P[e, 13], P[e, 14], P[e, 15],
                d, v, vs, x[xo + zi], x[xo + zi + 1], x[xo + zi + 2],
            )  # fmt: skip
            xd[o + zi] = r0
            xd[o + zi + 1] = r1
            xd[o + zi + 2] = r2
            f[e] = fe
            for t in range(gp[e], gp[e + 1]):
                xd[o + n + gi[t]] -= gv[t] * fe
            continue
        z0 = x[xo + zi] if ns >= 1 else 0.0
        z1 = x[xo + zi + 1] if ns >= 2 else 0.0
        fe, r0, r1 = element_force(
            c,
            P[e, 0],
            P[e, 1],
            P[e, 2],
            P[e, 3],
            P[e, 4],
            P[e, 5],
            P[e, 6],
            P[e, 7],
            P[e, 8],
            P[e, 9],
            d,
            v,
            ys,
            vs,
            z0,
            z1,
        )
        if ns >= 1:
            xd[o + zi] = r0
        if ns >= 2:
            xd[o + zi + 1] = r1
        f[e] = fe
        for t in range(gp[e], gp[e + 1]):
            xd[o + n + gi[t]] -= gv[t] * fe
    for j in range(n):
        xd[o + j] = x[xo + n + j]
        xd[o + n + j] /= mass[j]
    # polynomial masses m(r) = m + m1 r + m2 r² (DOFs listed in varm)
    ok = True
    for t in range(varm.shape[0]):
        j = varm[t]
        dq = x[xo + j] - qs[j]
        m = mass[j] + dq * (mpoly[j, 0] + dq * mpoly[j, 1])
        if m <= 0.0:
            ok = False
        xd[o + n + j] *= mass[j] / m
    return ok


@njit(cache=True, error_model="numpy")
def _check(x, limit):
    for i in range(x.shape[0]):
        xi = x[i]
        if not np.isfinite(xi):
            return NONFINITE
        if abs(xi) > limit:
            return EXPLODED
    return OK


# RK4 stages: node offset (in half steps) and the weight of the previous stage
_RK4_NODE = (0, 1, 1, 2)
_RK4_A = (0.0, 0.5, 0.5, 1.0)


@njit(cache=True, error_model="numpy")
def rk4(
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
    X,
):
    """Classical RK4; ``R``/``RD`` hold the road and its rate at nodes ``k·dt/2``.

    Writes the state after each step into ``X`` (row 0 = ``x0``). Returns
    ``(status, failed_step)``.
    """
    nx = x0.shape[0]
    n_el = code.shape[0]
    x = x0.copy()
    xt = np.empty(nx)
    kk = np.empty(4 * nx)
    f = np.empty(n_el)
    sv = np.zeros(2 * n_el + 2)
    X[0] = x
    h6 = dt / 6.0
    for k in range(n_steps):
        ok = True
        for s in range(4):
            if s == 0:
                for j in range(nx):
                    xt[j] = x[j]
            else:
                a = _RK4_A[s] * dt
                for j in range(nx):
                    xt[j] = x[j] + a * kk[(s - 1) * nx + j]
            i = 2 * k + _RK4_NODE[s]
            ok &= evaluate(
                xt,
                0,
                R[i],
                RD[i],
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
                s * nx,
                f,
                sv,
            )
        for j in range(nx):
            x[j] += h6 * (kk[j] + 2.0 * kk[nx + j] + 2.0 * kk[2 * nx + j] + kk[3 * nx + j])
        X[k + 1] = x
        if not ok:
            return BAD_MASS, k
        st = _check(x, limit)
        if st != OK:
            return st, k
    return OK, n_steps


@njit(cache=True, error_model="numpy")
def signals_at(
    X,
    R,
    RD,
    node_step,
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
    fs,
    SIG,
    F,
):
    """Signals ``SIG[i] = [q − q_s, q̇, q̈, f − f_s, r, ṙ]`` and element forces ``F[i]`` of each
    stored state (outputs are ``SIG @ S.T + y0``)."""
    n = mass.shape[0]
    nx = X.shape[1]
    n_el = code.shape[0]
    nr = R.shape[1]
    x = np.empty(nx)
    xd = np.empty(nx)
    f = np.empty(n_el)
    sv = np.zeros(2 * n_el + 2)
    for i in range(X.shape[0]):
        k = i * node_step
        for j in range(nx):
            x[j] = X[i, j]
        evaluate(
            x,
            0,
            R[k],
            RD[k],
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
        for j in range(n):
            SIG[i, j] = x[j] - qs[j]
            SIG[i, n + j] = x[n + j]
            SIG[i, 2 * n + j] = xd[n + j]
        for e in range(n_el):
            SIG[i, 3 * n + e] = f[e] - fs[e]
            F[i, e] = f[e]
        for j in range(nr):
            SIG[i, 3 * n + n_el + j] = R[k, j]
            SIG[i, 3 * n + n_el + nr + j] = RD[k, j]


@njit(cache=True, parallel=True, error_model="numpy")
def mc_rk4(
    x0,
    dt,
    n_steps,
    keep_from,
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
        kk = np.empty(4 * nx)
        f = np.empty(n_el)
        sv = np.zeros(2 * n_el + 2)
        f0 = np.empty(n_el)
        sig = np.empty(3 * n + n_el + 2 * nr)
        st = OK
        h6 = dt / 6.0
        for k in range(n_steps + 1):
            ok = True
            last = k == n_steps
            for s in range(4):
                if s == 0:
                    for j in range(nx):
                        xt[j] = x[j]
                else:
                    if last:
                        break
                    a = _RK4_A[s] * dt
                    for j in range(nx):
                        xt[j] = x[j] + a * kk[(s - 1) * nx + j]
                i = 2 * k + _RK4_NODE[s]
                ok &= evaluate(
                    xt,
                    0,
                    R[m, i],
                    RD[m, i],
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
                    s * nx,
                    f,
                    sv,
                )
                if s == 0:
                    for e in range(n_el):
                        f0[e] = f[e]
            if k >= keep_from:
                i = 2 * k
                for j in range(n):
                    sig[j] = x[j] - qs[j]
                    sig[n + j] = x[n + j]
                    sig[2 * n + j] = kk[n + j]
                for e in range(n_el):
                    sig[3 * n + e] = f0[e] - fs[e]
                for j in range(nr):
                    sig[3 * n + n_el + j] = R[m, i, j]
                    sig[3 * n + n_el + nr + j] = RD[m, i, j]
                for o in range(S.shape[0]):
                    acc = y0[o]
                    for q in range(sig.shape[0]):
                        acc += S[o, q] * sig[q]
                    Y[m, k - keep_from, o] = acc
            if last:
                break
            for j in range(nx):
                x[j] += h6 * (kk[j] + 2.0 * kk[nx + j] + 2.0 * kk[2 * nx + j] + kk[3 * nx + j])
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
