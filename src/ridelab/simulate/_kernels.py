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

OK, NONFINITE, EXPLODED, BAD_MASS, MAX_STEPS, UNDERFLOW = 0, 1, 2, 3, 4, 5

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


NEWTON_FAILED = 6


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
