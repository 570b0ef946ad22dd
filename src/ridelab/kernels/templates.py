"""The compiled primitives, written once for every structure.

:data:`PRIMITIVES` is appended to each generated module (:mod:`ridelab.kernels.codegen`), after
the structure's ``unpack`` and ``rhs``; numba compiles each primitive on first use and caches it
on disk with the module. Every primitive reads the parameter vector ``pv`` once at entry
(``pars = unpack(pv)``), so the right-hand side works on scalars in registers.

Status codes (:data:`STATUS`): 0 ok, 1 non-finite state, 2 state beyond the divergence limit,
3 non-positive mass, 4 too many steps, 5 step size underflow, 6 Newton failure.

Outputs are computed during integration from the stage that evaluates the right-hand side at
the saved state: the signal vector ``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]`` and ``y = S s + y0``
with ``S`` in compressed rows (``Sp``, ``Si``, ``Sv``).
"""

from __future__ import annotations

__all__ = ["PRIMITIVES", "STATUS"]

#: the RK4 stage loop stamped into each road-driven primitive at ``#RK4_STAGES(r, rd, save)``:
#: ``r``, ``rd`` the road rows (node ``i0`` + 0, 1, 2 of the step), ``save`` the call writing
#: a saved step (made at stage 0, when ``save``); a macro rather than a function because the
#: stage loop must stay in the primitive's own body to be compiled as fast as hand-written
#: code (measured: an inlined step function with an early return ran 3x slower)
_STAGES = """ok = True
for s in range(4):
    if s == 0:
        for i in range(nx):
            xt[i] = x[i]
    else:
        a = _RK4_A[s] * dt
        for i in range(nx):
            xt[i] = x[i] + a * kk[(s - 1) * nx + i]
    node = i0 + _RK4_NODE[s]
    ok &= rhs(xt, 0, {r}[node], {rd}[node], load, pars, kk, s * nx, f)
    if s == 0:
        if save:
            {save}
        if last:
            break
if last:
    break
h6 = dt / 6.0
for i in range(nx):
    x[i] += h6 * (kk[i] + 2.0 * kk[nx + i] + 2.0 * kk[2 * nx + i] + kk[3 * nx + i])"""


def _expand(text: str) -> str:
    """Replace every ``#RK4_STAGES(r, rd, save)`` line by the stage loop at its indentation."""
    import re

    def stamp(m):
        indent, r, rd, save = m.group(1), m.group(2), m.group(3), m.group(4)
        body = _STAGES.format(r=r, rd=rd, save=save)
        return "\n".join(indent + line if line else line for line in body.split("\n"))

    return re.sub(r"^( *)#RK4_STAGES\((\w+), (\w+), (.*)\)$", stamp, text, flags=re.M)

OK, NONFINITE, EXPLODED, BAD_MASS, MAX_STEPS, UNDERFLOW, NEWTON_FAILED = range(7)

STATUS = {
    NONFINITE: "the state became non-finite",
    EXPLODED: "the state exceeded the divergence limit",
    BAD_MASS: "a polynomial body mass became non-positive",
    MAX_STEPS: "the adaptive integrator hit max_steps",
    UNDERFLOW: "the adaptive step size underflowed",
    NEWTON_FAILED: "Newton's method did not converge in a Newmark step",
}

PRIMITIVES = '''
# ------------------------------------------------------------------------------------ primitives
OK, NONFINITE, EXPLODED, BAD_MASS, MAX_STEPS, UNDERFLOW, NEWTON_FAILED = 0, 1, 2, 3, 4, 5, 6
N_SIG = 3 * N_DOF + N_EL + 2 * N_ROAD

#: a distance within NODE_TOL·dx of a profile sample counts as on it (Profile.elevation_and_slope)
NODE_TOL = 1e-9

# RK4 stages: node offset (in half steps) and the weight of the previous stage
_RK4_NODE = (0, 1, 1, 2)
_RK4_A = (0.0, 0.5, 0.5, 1.0)


@njit(inline="always", **_JIT)
def copy_into(dst, src):
    """dst[i] = src[i] (an explicit loop: slice assignment compiles a helper per process)."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(inline="always", **_JIT)
def copied(src):
    """A fresh copy of a 1-D array."""
    dst = np.empty(src.shape[0])
    copy_into(dst, src)
    return dst


@njit(inline="always", **_JIT)
def check(x, limit):
    """Status of a state: OK, NONFINITE or EXPLODED (|x_i| > limit)."""
    for i in range(x.shape[0]):
        xi = x[i]
        if not np.isfinite(xi):
            return NONFINITE
        if abs(xi) > limit:
            return EXPLODED
    return OK


@njit(inline="always", **_JIT)
def outputs_at(x, xd, o, f, r, rd, qs, fs, Sp, Si, Sv, y0, sig, Y, row):
    """Outputs y = S s + y0 of the state x with derivative xd[o:] and forces f into
    Y[:, row] (one contiguous row per output)."""
    for j in range(N_DOF):
        sig[j] = x[j] - qs[j]
        sig[N_DOF + j] = x[N_DOF + j]
        sig[2 * N_DOF + j] = xd[o + N_DOF + j]
    for e in range(N_EL):
        sig[3 * N_DOF + e] = f[e] - fs[e]
    for j in range(N_ROAD):
        sig[3 * N_DOF + N_EL + j] = r[j]
        sig[3 * N_DOF + N_EL + N_ROAD + j] = rd[j]
    for i in range(Y.shape[0]):
        acc = y0[i]
        for t in range(Sp[i], Sp[i + 1]):
            acc += Sv[t] * sig[Si[t]]
        Y[i, row] = acc


@njit(inline="always", **_JIT)
def profile_sample(Z, t, x0, dx, s):
    """Value and slope of the linear interpolant of track t of the uniform profiles Z (first
    sample at x0, spacing dx) at distance s: the slope of the segment containing s, on a
    sample (within NODE_TOL·dx) the mean of both adjacent slopes, 0 outside (the end values
    held) — as Profile.elevation_and_slope."""
    n = Z.shape[1]
    u = (s - x0) * (1.0 / dx)
    if u <= 0.0:
        return Z[t, 0], 0.0
    if u >= n - 1:
        return Z[t, n - 1], 0.0
    j = int(u)
    fr = u - j
    dz = Z[t, j + 1] - Z[t, j]
    slope = dz / dx
    if fr < NODE_TOL and j > 0:  # on sample j: the mean of both adjacent slopes
        slope = 0.5 * (slope + (Z[t, j] - Z[t, j - 1]) / dx)
    elif fr > 1.0 - NODE_TOL and j + 2 < n:  # on sample j + 1
        slope = 0.5 * (slope + (Z[t, j + 2] - Z[t, j + 1]) / dx)
    return Z[t, j] + dz * fr, slope


@njit(inline="always", **_JIT)
def profile_nodes(Z, px0, pdx, start, speed, off, trk, h, k, r3, rd3):
    """The road of step k (nodes 2k, 2k+1, 2k+2 of spacing h) from the profiles into r3, rd3,
    the first node carried over from the previous step's last one."""
    if k > 0:
        for j in range(N_ROAD):
            r3[0, j] = r3[2, j]
            rd3[0, j] = rd3[2, j]
    for q in range(0 if k == 0 else 1, 3):
        pos = start + speed * (h * (2 * k + q))
        for j in range(N_ROAD):
            value, slope = profile_sample(Z, trk[j], px0, pdx, pos - off[j])
            r3[q, j] = value
            rd3[q, j] = speed * slope


@njit(inline="always", **_JIT)
def save_step(x, kk, f, r, rd, row, qs, fs, Sp, Si, Sv, y0, sig, X, Y, F, RO):
    """Row `row` of X, F and RO (skipped when they have no rows) and of the outputs Y (one row
    per output) at the state x, its derivative kk[0:N_X], forces f and road r, rd."""
    if X.shape[0]:
        for i in range(N_X):
            X[row, i] = x[i]
    if F.shape[0]:
        for e in range(N_EL):
            F[row, e] = f[e]
    if RO.shape[0]:
        for j in range(N_ROAD):
            RO[row, j] = r[j]
    outputs_at(x, kk, 0, f, r, rd, qs, fs, Sp, Si, Sv, y0, sig, Y, row)


@njit(**_JIT)
def rk4(x0, dt, n_steps, save_every, R, RD, pv, load, limit, qs, fs, Sp, Si, Sv, y0, X, Y, F,
        RO, xlast):
    """Classical RK4 with road samples R, RD at the nodes k·dt/2 (rows of R).

    Every save_every-th step (and the start) writes the state into X, the outputs into Y
    (shape (n_out, n_save)), the element forces into F and the road into RO (row
    k // save_every); xlast receives the last state (the failing one on failure). Returns
    (status, failed_step).
    """
    pars = unpack(pv)
    nx = N_X
    x = copied(x0)
    xt = np.empty(nx)
    kk = np.empty(4 * nx)
    f = np.empty(N_EL)
    sig = np.empty(N_SIG)
    for k in range(n_steps + 1):
        last = k == n_steps
        save = k % save_every == 0
        i0 = 2 * k
        #RK4_STAGES(R, RD, save_step(x, kk, f, R[i0], RD[i0], k // save_every, qs, fs, Sp, Si, Sv, y0, sig, X, Y, F, RO))
        st = BAD_MASS if not ok else check(x, limit)
        if st != OK:
            copy_into(xlast, x)
            return st, k
    copy_into(xlast, x)
    return OK, n_steps


@njit(**_JIT)
def rk4_profile(x0, dt, n_steps, save_every, Z, px0, pdx, start, speed, off, trk, pv, load,
                limit, qs, fs, Sp, Si, Sv, y0, X, Y, F, RO, xlast):
    """RK4 driven by road profiles read inside the kernel: the first wheel is at distance
    start + speed·t; wheel j reads track trk[j] of Z (uniform grid from px0, spacing pdx) at
    offset off[j] behind it (profile_sample). Outputs as rk4; RO the road under each wheel."""
    pars = unpack(pv)
    nx = N_X
    x = copied(x0)
    xt = np.empty(nx)
    kk = np.empty(4 * nx)
    f = np.empty(N_EL)
    sig = np.empty(N_SIG)
    r3 = np.empty((3, N_ROAD))
    rd3 = np.empty((3, N_ROAD))
    h = 0.5 * dt
    for k in range(n_steps + 1):
        profile_nodes(Z, px0, pdx, start, speed, off, trk, h, k, r3, rd3)
        last = k == n_steps
        save = k % save_every == 0
        i0 = 0
        #RK4_STAGES(r3, rd3, save_step(x, kk, f, r3[0], rd3[0], k // save_every, qs, fs, Sp, Si, Sv, y0, sig, X, Y, F, RO))
        st = BAD_MASS if not ok else check(x, limit)
        if st != OK:
            copy_into(xlast, x)
            return st, k
    copy_into(xlast, x)
    return OK, n_steps


@njit(inline="always", **_JIT)
def save_stats(x, kk, f, r, rd, row, qs, fs, Sp, Si, Sv, y0, sig, YV, Ym, keep, W_sos, w_out, ZI,
               ACC):
    """Outputs of a kept step into YV[:, 0] (all of them) and Ym[:, row] (the outputs keep),
    and the running sums ACC[o] = (Σy, Σy², Σy_w²) with y_w the output filtered by the ISO
    weighting W_sos (second-order sections, transposed direct form II as
    scipy.signal.sosfilt, states ZI[i]) for the outputs w_out."""
    outputs_at(x, kk, 0, f, r, rd, qs, fs, Sp, Si, Sv, y0, sig, YV, 0)
    for o in range(YV.shape[0]):
        y = YV[o, 0]
        ACC[o, 0] += y
        ACC[o, 1] += y * y
    for s in range(keep.shape[0]):
        Ym[s, row] = YV[keep[s], 0]
    for i in range(w_out.shape[0]):
        v = YV[w_out[i], 0]
        for q in range(W_sos.shape[0]):
            yq = W_sos[q, 0] * v + ZI[i, q, 0]
            ZI[i, q, 0] = W_sos[q, 1] * v - W_sos[q, 4] * yq + ZI[i, q, 1]
            ZI[i, q, 1] = W_sos[q, 2] * v - W_sos[q, 5] * yq
            v = yq
        ACC[w_out[i], 2] += v * v


@njit(parallel=True, **_JIT)
def ensemble(x0, dt, n_steps, keep_from, Z, px0, pdx, start, speed, off, trk, pv, load, limit,
             qs, fs, Sp, Si, Sv, y0, W_sos, w_out, keep, Y, STATS, status, failed):
    """RK4 for many road-profile realizations in parallel (prange), everything per realization
    inside the loop: the road read from its profiles (Z: (n_real, n_tracks, n_x)), the
    outputs keep of steps keep_from … n_steps into Y[real] (n_keep_out, n_keep), the mean,
    mean square and ISO-weighted mean square of every output (w_out weighted; NaN for the
    others) into STATS[real] (save_stats, accumulated during the integration). status[real],
    failed[real] as rk4."""
    n_real = Z.shape[0]
    nx = N_X
    n_out = Sp.shape[0] - 1
    n_keep = n_steps + 1 - keep_from
    for m in prange(n_real):
        pars = unpack(pv)
        x = copied(x0)
        xt = np.empty(nx)
        kk = np.empty(4 * nx)
        f = np.empty(N_EL)
        sig = np.empty(N_SIG)
        r3 = np.empty((3, N_ROAD))
        rd3 = np.empty((3, N_ROAD))
        ZI = np.zeros((w_out.shape[0], W_sos.shape[0], 2))
        ACC = np.zeros((n_out, 3))
        YV = np.empty((n_out, 1))
        Zm = Z[m]
        Ym = Y[m]
        h = 0.5 * dt
        st = OK
        fail = n_steps
        for k in range(n_steps + 1):
            profile_nodes(Zm, px0, pdx, start, speed, off, trk, h, k, r3, rd3)
            last = k == n_steps
            save = k >= keep_from
            i0 = 0
            #RK4_STAGES(r3, rd3, save_stats(x, kk, f, r3[0], rd3[0], k - keep_from, qs, fs, Sp, Si, Sv, y0, sig, YV, Ym, keep, W_sos, w_out, ZI, ACC))
            st = BAD_MASS if not ok else check(x, limit)
            if st != OK:
                fail = k
                break
        status[m] = st
        failed[m] = fail
        for o in range(n_out):
            STATS[m, o, 0] = ACC[o, 0] / n_keep
            STATS[m, o, 1] = ACC[o, 1] / n_keep
            STATS[m, o, 2] = np.nan
        for i in range(w_out.shape[0]):
            STATS[m, w_out[i], 2] = ACC[w_out[i], 2] / n_keep


@njit(**_JIT)
def signals(X, R, RD, node_step, pv, load, qs, fs, Sp, Si, Sv, y0, Y, F):
    """Outputs Y and element forces F of stored states X (row i at road node i·node_step)."""
    pars = unpack(pv)
    xd = np.empty(N_X)
    f = np.empty(N_EL)
    sig = np.empty(N_SIG)
    for i in range(X.shape[0]):
        k = i * node_step
        x = X[i]
        rhs(x, 0, R[k], RD[k], load, pars, xd, 0, f)
        for e in range(N_EL):
            F[i, e] = f[e]
        outputs_at(x, xd, 0, f, R[k], RD[k], qs, fs, Sp, Si, Sv, y0, sig, Y, i)


@njit(inline="always", **_JIT)
def hermite(r0, r1, d0, d1, h, s, out_r, out_rd):
    """Cubic Hermite road and its rate at fraction s of a node interval of length h."""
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


@njit(**_JIT)
def dopri5(x0, h_node, n_nodes, out_every, R, RD, pv, load, limit, rtol, atol, max_steps, X,
           stats):
    """Adaptive Dormand–Prince 5(4) over the road node intervals [i·h, (i+1)·h].

    The road inside an interval is the cubic Hermite interpolant of the node values and rates.
    Each interval is integrated with as many adaptive steps as needed and ends exactly on its
    node; every out_every-th node is written to X. stats receives [accepted, rejected, rhs
    evaluations]. Returns (status, failed_node).
    """
    pars = unpack(pv)
    nx = N_X
    x = copied(x0)
    xt = np.empty(7 * nx)  # stage states; row 6 is the new solution
    kk = np.empty(7 * nx)  # stage derivatives; row 6 = f(new solution) (FSAL)
    f = np.empty(N_EL)
    rr = np.empty(N_ROAD)
    rrd = np.empty(N_ROAD)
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
                hermite(r0, r1, d0, d1, h_node, frac, rr, rrd)
                ok &= rhs(xt, st * nx, rr, rrd, load, pars, kk, st * nx, f)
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
                stc = check(x, limit)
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


@njit(**_JIT)
def newmark(x0, dt, n_steps, save_every, R, RD, pv, load, limit, tol, max_iter, X):
    """Newmark average acceleration (β = 1/4, γ = 1/2) with the internal states by the
    trapezoidal rule, solved by Newton's method each step (forward-difference Jacobian).

    Unknowns of step k → k+1: the accelerations a and internal states z:
    q = q_k + h v_k + h²/4 (a_k + a), v = v_k + h/2 (a_k + a), z = z_k + h/2 (ż_k + ż).
    Every save_every-th state goes to X. Returns (status, failed_step).
    """
    pars = unpack(pv)
    nx = N_X
    n = N_DOF
    nz = nx - 2 * n
    nu = n + nz
    x = copied(x0)
    xd = np.empty(nx)
    xt = np.empty(nx)
    xdt = np.empty(nx)
    f = np.empty(N_EL)
    res = np.empty(nu)
    res2 = np.empty(nu)
    J = np.empty((nu, nu))
    u = np.empty(nu)
    X[0] = x
    h = dt
    rhs(x, 0, R[0], RD[0], load, pars, xd, 0, f)
    for k in range(n_steps):
        i = 2 * k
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
                rhs(xt, 0, R[i + 2], RD[i + 2], load, pars, xdt, 0, f)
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
        rhs(x, 0, R[i + 2], RD[i + 2], load, pars, xd, 0, f)
        if (k + 1) % save_every == 0:
            X[(k + 1) // save_every] = x
        st = check(x, limit)
        if st != OK:
            return st, k
    return OK, n_steps


# ---------------------------------------------------------------------- periodic forcing
# A periodic forcing is sampled once at the RK4 nodes of one period (rows 0 … 2·steps of R, RD
# and LOAD: road elevation, rate and generalized load at t = j·T/(2·steps)); every period
# reuses the same samples, so the forcing clock restarts exactly at t = kT.


@njit(inline="always", **_JIT)
def rk4_step(x, h, j, R, RD, LOAD, pars, xt, kk, f):
    """One RK4 step of length h from x (in place) over the nodes 2j, 2j+1, 2j+2 of the period
    samples. Returns False when a body mass became non-positive. (The four stages are written
    out: a loop over the stages with tuple-indexed weights runs about twice as slow.)"""
    nx = N_X
    n0 = 2 * j
    ok = rhs(x, 0, R[n0], RD[n0], LOAD[n0], pars, kk, 0, f)
    a = 0.5 * h
    for i in range(nx):
        xt[i] = x[i] + a * kk[i]
    ok &= rhs(xt, 0, R[n0 + 1], RD[n0 + 1], LOAD[n0 + 1], pars, kk, nx, f)
    for i in range(nx):
        xt[i] = x[i] + a * kk[nx + i]
    ok &= rhs(xt, 0, R[n0 + 1], RD[n0 + 1], LOAD[n0 + 1], pars, kk, 2 * nx, f)
    for i in range(nx):
        xt[i] = x[i] + h * kk[2 * nx + i]
    ok &= rhs(xt, 0, R[n0 + 2], RD[n0 + 2], LOAD[n0 + 2], pars, kk, 3 * nx, f)
    h6 = h / 6.0
    for i in range(nx):
        x[i] += h6 * (kk[i] + 2.0 * kk[nx + i] + 2.0 * kk[2 * nx + i] + kk[3 * nx + i])
    return ok


@njit(inline="always", **_JIT)
def tangent_stage(xt, vt, node, s, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq, eps):
    """RK4 stage s of the state and of the tangent vector at (xt, vt): the right-hand side
    into kk[s·nx:], its directional finite difference along vt (step eps) into kv[s·nx:]."""
    nx = N_X
    ok = rhs(xt, 0, R[node], RD[node], LOAD[node], pars, kk, s * nx, f)
    for i in range(nx):
        xp[i] = xt[i] + eps * vt[i]
    rhs(xp, 0, R[node], RD[node], LOAD[node], pars, fp, s * nx, fq)
    for i in range(nx):
        kv[s * nx + i] = (fp[s * nx + i] - kk[s * nx + i]) / eps
    return ok


@njit(**_JIT)
def periodic(x0, n_periods, steps, h, R, RD, LOAD, pv, limit, qs, fs, Sp, Si, Sv, y0,
             record_from, out_every, lyapunov, eps, P_out, X_out, Y_out, lle_out, xlast):
    """RK4 over n_periods periods (steps per period, step h = T/steps) of a periodic forcing.

    For the recorded periods k = record_from … n_periods − 1: P_out[k − record_from] is the
    stroboscopic (Poincaré) state at t = kT; every out_every-th step the state and the outputs
    go to X_out and Y_out; with lyapunov, lle_out[k − record_from] is the log growth of a
    tangent vector over period k — the variational equation integrated with the RK4 stages,
    each stage's tangent derivative by a directional finite difference of the right-hand side
    (step eps), the vector renormalized after every step (Benettin). xlast receives the final
    (or failing) state. Returns (status, failed_period).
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
                rhs(x, 0, R[node], RD[node], LOAD[node], pars, kk, 0, f)
                for i in range(nx):
                    X_out[row, i] = x[i]
                outputs_at(x, kk, 0, f, R[node], RD[node], qs, fs, Sp, Si, Sv, y0, sig,
                           Y_out, row)
                row += 1
            if lyapunov and rec:
                n0 = 2 * j
                a = 0.5 * h
                ok = tangent_stage(x, v, n0, 0, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq, eps)
                for i in range(nx):
                    xt[i] = x[i] + a * kk[i]
                    vt[i] = v[i] + a * kv[i]
                ok &= tangent_stage(xt, vt, n0 + 1, 1, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq,
                                    eps)
                for i in range(nx):
                    xt[i] = x[i] + a * kk[nx + i]
                    vt[i] = v[i] + a * kv[nx + i]
                ok &= tangent_stage(xt, vt, n0 + 1, 2, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq,
                                    eps)
                for i in range(nx):
                    xt[i] = x[i] + h * kk[2 * nx + i]
                    vt[i] = v[i] + h * kv[2 * nx + i]
                ok &= tangent_stage(xt, vt, n0 + 2, 3, R, RD, LOAD, pars, kk, kv, xp, fp, f, fq,
                                    eps)
                h6 = h / 6.0
                norm = 0.0
                for i in range(nx):
                    x[i] += h6 * (kk[i] + 2.0 * kk[nx + i] + 2.0 * kk[2 * nx + i]
                                  + kk[3 * nx + i])
                    v[i] += h6 * (kv[i] + 2.0 * kv[nx + i] + 2.0 * kv[2 * nx + i]
                                  + kv[3 * nx + i])
                    norm += v[i] * v[i]
                norm = np.sqrt(norm)
                growth += np.log(norm)
                for i in range(nx):
                    v[i] /= norm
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
def periodic_batch(X0, n_periods, steps, h, R, RD, LOAD, pv, limit, record_from, P_out,
                   status):
    """periodic() for many initial states in parallel (prange), sections only:
    P_out[m, k − record_from] the state of trajectory m at t = kT; status[m] its status."""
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
def monodromy(x0, steps, h, R, RD, LOAD, pv, limit, eps, xT, PHI):
    """One period from x0 with the variational equation ∂x(T)/∂x0 (the monodromy matrix) in
    PHI, every column by central finite differences of the right-hand side in the RK4 stages
    (step eps). xT receives x(T). Returns the status."""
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
    for j in range(steps):
        ok = True
        for s in range(4):
            a = _RK4_A[s] * h
            for i in range(nx):
                xt[i] = x[i] + (a * kk[(s - 1) * nx + i] if s > 0 else 0.0)
            node = 2 * j + _RK4_NODE[s]
            ok &= rhs(xt, 0, R[node], RD[node], LOAD[node], pars, kk, s * nx, f)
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
        h6 = h / 6.0
        for i in range(nx):
            x[i] += h6 * (kk[i] + 2.0 * kk[nx + i] + 2.0 * kk[2 * nx + i] + kk[3 * nx + i])
            for c in range(nx):
                V[i, c] += h6 * (kv[0, i, c] + 2.0 * kv[1, i, c] + 2.0 * kv[2, i, c]
                                 + kv[3, i, c])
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
'''
PRIMITIVES = _expand(PRIMITIVES)
