"""The compiled primitives, written once for every structure.

This is real Python (linted, type-checked, readable) compiled against each structure's
generated right-hand side: :func:`ridelab.kernels.codegen.generate_source` writes the
structure's head (``N_DOF``, ``N_ROAD``, ``N_EL``, ``N_X``, ``unpack``, ``rhs``) and then the
body of this file — everything below the ``BODY`` marker — into one module, which
:mod:`ridelab.kernels.cache` keeps on disk so that numba caches the compiled primitives beside
it. (A factory closing over the generated functions was measured instead: numba keys the cache
of a closure by its pickled cells, and a compiled function pickles with a fresh identifier per
process, so every new process compiled again — 2.4 s instead of a 20 ms load.)

Every primitive reads the parameter vector ``pv`` once at entry (``pars = unpack(pv)``), so the
right-hand side works on scalars in registers. The arguments come grouped in the named tuples of
:mod:`ridelab.kernels.records`; the status codes are those of that module.

One RK4 stage template (:func:`rk4_stage`) and one update (:func:`rk4_update`) serve the three
road-driven RK4s here (they were one text macro stamped into each). The stage loop and its
right-hand-side calls stay in each primitive's own body (measured: a stage helper that calls the
inlined right-hand side ran 2x slower, an inlined step function with an early return 3x); a
fixed-step run saves a step after its first stage. The periodic primitives keep their stages
written out (:mod:`ridelab.kernels.primitives_periodic` says why).

Outputs are computed during integration from the stage that evaluates the right-hand side at
the saved state: the signal vector ``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]`` and ``y = S s + y0``
(:class:`~ridelab.kernels.records.OutputRows`). The model's complete output map (the default
of ``simulate`` and ``monte_carlo``) is evaluated by the head's generated straight-line
``outputs_all`` (only the non-zero terms, the coefficients read from ``pv``), any other
selection by the compressed rows (:func:`outputs_at`); both give the same sums bitwise.
Measured on the 8-DOF full car (23 outputs, 20 000 steps): storing every output cost 0.65× a
hand RK4's time through the compressed rows and 0.1× through ``outputs_all``. Kept out of it,
also measured: ``outputs_all`` not inlined (2× slower loop), its coefficients unpacked with
the right-hand side's scalars (register pressure: +0.15×), a one-comparison vectorizable
divergence test instead of :func:`check` (+0.15×).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit, prange

from ridelab.kernels.records import (
    BAD_MASS,
    EXPLODED,
    MAX_STEPS,
    NEWTON_FAILED,
    NONFINITE,
    OK,
    UNDERFLOW,
)

if TYPE_CHECKING:  # written by the generated head of each module (codegen.generate_source)
    from ridelab.kernels._generated import (
        N_DOF,
        N_EL,
        N_ROAD,
        N_SIG,
        N_X,
        outputs_all,
        rhs,
        unpack,
    )

# no numba disk cache when this file is imported directly (tests, docs): numba's cache=True
# would unpickle unchecked files; the generated modules set their own _JIT with the verified one
_JIT: dict[str, Any] = dict(cache=False, error_model="numpy", nogil=True)

# ---- BODY: from here on copied into every generated kernel module -------------------------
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
    """Status of a state: OK, NONFINITE or EXPLODED (|x_i| > limit_i; ``limit`` per state)."""
    for i in range(x.shape[0]):
        xi = x[i]
        if not np.isfinite(xi):
            return NONFINITE
        if abs(xi) > limit[i]:
            return EXPLODED
    return OK


@njit(inline="always", **_JIT)
def outputs_into(x, xd, o, f, r, rd, pv, out, sig, Y, row):
    """As :func:`outputs_at`, by the generated straight-line ``outputs_all`` when ``out`` is
    the model's complete output map (``out.full``; the same sums, bitwise)."""
    if out.full:
        outputs_all(x, xd, o, f, r, rd, pv, Y, row)
    else:
        outputs_at(x, xd, o, f, r, rd, out, sig, Y, row)


@njit(inline="always", **_JIT)
def outputs_at(x, xd, o, f, r, rd, out, sig, Y, row):
    """Outputs y = S s + y0 (``out``: OutputRows) of the state x with derivative xd[o:] and
    forces f into Y[:, row] (one contiguous row per output); sig is scratch of N_SIG."""
    for j in range(N_DOF):
        sig[j] = x[j] - out.qs[j]
        sig[N_DOF + j] = x[N_DOF + j]
        sig[2 * N_DOF + j] = xd[o + N_DOF + j]
    for e in range(N_EL):
        sig[3 * N_DOF + e] = f[e] - out.fs[e]
    for j in range(N_ROAD):
        sig[3 * N_DOF + N_EL + j] = r[j]
        sig[3 * N_DOF + N_EL + N_ROAD + j] = rd[j]
    Sp, Si, Sv = out.Sp, out.Si, out.Sv
    for i in range(Y.shape[0]):
        acc = out.y0[i]
        for t in range(Sp[i], Sp[i + 1]):
            acc += Sv[t] * sig[Si[t]]
        Y[i, row] = acc


@njit(inline="always", **_JIT)
def rk4_stage(s, x, dt, kk, xt):
    """The state of stage s of an RK4 step of length dt from x into xt: x itself for s = 0,
    else x + a_s·dt·k_{s−1} (k_{s−1} = kk[(s−1)·N_X:]). The primitive then evaluates
    the right-hand side there into kk[s·N_X:] — in its own body: measured, a stage helper that
    also called the inlined right-hand side ran 2x slower."""
    n = N_X
    if s == 0:
        for i in range(n):
            xt[i] = x[i]
    else:
        a = _RK4_A[s] * dt
        for i in range(n):
            xt[i] = x[i] + a * kk[(s - 1) * n + i]


@njit(inline="always", **_JIT)
def rk4_update(x, dt, kk):
    """x += dt/6 (k_0 + 2 k_1 + 2 k_2 + k_3) from the stage derivatives in kk."""
    n = N_X
    h6 = dt / 6.0
    for i in range(n):
        x[i] += h6 * (kk[i] + 2.0 * kk[n + i] + 2.0 * kk[2 * n + i] + kk[3 * n + i])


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
def profile_nodes(Z, grid, h, k, r3, rd3):
    """The road of step k (nodes 2k, 2k+1, 2k+2 of spacing h) from the profiles Z read as
    ``grid`` (RoadGrid) says into r3, rd3, the first node carried over from the previous
    step's last one."""
    if k > 0:
        for j in range(N_ROAD):
            r3[0, j] = r3[2, j]
            rd3[0, j] = rd3[2, j]
    for q in range(0 if k == 0 else 1, 3):
        pos = grid.start + grid.speed * (h * (2 * k + q))
        for j in range(N_ROAD):
            value, slope = profile_sample(
                Z, grid.tracks[j], grid.x0, grid.dx, pos - grid.offsets[j]
            )
            r3[q, j] = value
            rd3[q, j] = grid.speed * slope


@njit(inline="always", **_JIT)
def save_step(x, kk, f, r, rd, row, pv, out, sig, saved):
    """Row `row` of saved.X, .F and .RO (skipped when they have no rows) and of the outputs
    saved.Y (one row per output) at the state x, its derivative kk[0:N_X], forces f and road
    r, rd."""
    if saved.X.shape[0]:
        for i in range(N_X):
            saved.X[row, i] = x[i]
    if saved.F.shape[0]:
        for e in range(N_EL):
            saved.F[row, e] = f[e]
    if saved.RO.shape[0]:
        for j in range(N_ROAD):
            saved.RO[row, j] = r[j]
    outputs_into(x, kk, 0, f, r, rd, pv, out, sig, saved.Y, row)


@njit(**_JIT)
def rk4(x0, dt, n_steps, save_every, R, RD, pv, load, limit, out, saved):
    """Classical RK4 with road samples R, RD at the nodes k·dt/2 (rows of R).

    Every save_every-th step (and the start) fills row k // save_every of ``saved`` (Saved):
    the state, the outputs ``out`` (OutputRows), the element forces and the road; saved.xlast
    receives the last state (the failing one on failure). Returns (status, failed_step).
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
        ok = True
        for s in range(4):
            rk4_stage(s, x, dt, kk, xt)
            node = i0 + _RK4_NODE[s]
            ok &= rhs(xt, 0, R[node], RD[node], load, pars, kk, s * nx, f)
            if s == 0:
                if save:
                    save_step(x, kk, f, R[i0], RD[i0], k // save_every, pv, out, sig, saved)
                if last:
                    break
        if last:
            break
        rk4_update(x, dt, kk)
        st = BAD_MASS if not ok else check(x, limit)
        if st != OK:
            copy_into(saved.xlast, x)
            return st, k
    copy_into(saved.xlast, x)
    return OK, n_steps


@njit(**_JIT)
def rk4_profile(x0, dt, n_steps, save_every, Z, grid, pv, load, limit, out, saved):
    """RK4 driven by road profiles read inside the kernel: the first wheel is at distance
    grid.start + grid.speed·t; wheel j reads track grid.tracks[j] of Z (uniform grid from
    grid.x0, spacing grid.dx) at grid.offsets[j] behind it (profile_sample). Saves as rk4;
    saved.RO receives the road under each wheel."""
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
        profile_nodes(Z, grid, h, k, r3, rd3)
        last = k == n_steps
        save = k % save_every == 0
        ok = True
        for s in range(4):
            rk4_stage(s, x, dt, kk, xt)
            node = _RK4_NODE[s]
            ok &= rhs(xt, 0, r3[node], rd3[node], load, pars, kk, s * nx, f)
            if s == 0:
                if save:
                    save_step(x, kk, f, r3[0], rd3[0], k // save_every, pv, out, sig,
                              saved)  # fmt: skip
                if last:
                    break
        if last:
            break
        rk4_update(x, dt, kk)
        st = BAD_MASS if not ok else check(x, limit)
        if st != OK:
            copy_into(saved.xlast, x)
            return st, k
    copy_into(saved.xlast, x)
    return OK, n_steps


@njit(inline="always", **_JIT)
def save_stats(x, kk, f, r, rd, row, pv, out, sig, YV, Ym, ens, ZI, ACC):
    """Outputs of a kept step into YV[:, 0] (all of them) and Ym[:, row] (the outputs
    ens.keep), and the running sums ACC[o] = (Σy, Σy², Σy_w²) with y_w the output filtered by
    the ISO weighting ens.W_sos (second-order sections, transposed direct form II as
    scipy.signal.sosfilt, states ZI[i]) for the outputs ens.w_out."""
    outputs_into(x, kk, 0, f, r, rd, pv, out, sig, YV, 0)
    for o in range(YV.shape[0]):
        y = YV[o, 0]
        ACC[o, 0] += y
        ACC[o, 1] += y * y
    keep, w_out, W_sos = ens.keep, ens.w_out, ens.W_sos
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
def ensemble(x0, dt, n_steps, keep_from, Z, grid, pv, load, limit, out, ens):
    """RK4 for many road-profile realizations in parallel (prange), everything per realization
    inside the loop: the road read from its profiles (Z: (n_real, n_tracks, n_x), as grid
    says), the outputs ens.keep of steps keep_from … n_steps into ens.Y[real], the mean, mean
    square and ISO-weighted mean square of every output (ens.w_out weighted; NaN for the
    others) into ens.STATS[real] (save_stats, accumulated during the integration);
    ens.status[real], ens.failed[real] as rk4."""
    n_real = Z.shape[0]
    n_out = out.Sp.shape[0] - 1
    n_keep = n_steps + 1 - keep_from
    # the arrays written inside the parallel loop as locals: a write through the record's
    # attribute there is lost (numba's parfor lowering; measured)
    Y, STATS, status, failed, w_out = ens.Y, ens.STATS, ens.status, ens.failed, ens.w_out
    for m in prange(n_real):
        pars = unpack(pv)
        nx = N_X
        x = copied(x0)
        xt = np.empty(nx)
        kk = np.empty(4 * nx)
        f = np.empty(N_EL)
        sig = np.empty(N_SIG)
        r3 = np.empty((3, N_ROAD))
        rd3 = np.empty((3, N_ROAD))
        ZI = np.zeros((w_out.shape[0], ens.W_sos.shape[0], 2))
        ACC = np.zeros((n_out, 3))
        YV = np.empty((n_out, 1))
        Zm = Z[m]
        Ym = Y[m]
        h = 0.5 * dt
        st = OK
        fail = n_steps
        for k in range(n_steps + 1):
            profile_nodes(Zm, grid, h, k, r3, rd3)
            last = k == n_steps
            save = k >= keep_from
            ok = True
            for s in range(4):
                rk4_stage(s, x, dt, kk, xt)
                node = _RK4_NODE[s]
                ok &= rhs(xt, 0, r3[node], rd3[node], load, pars, kk, s * nx, f)
                if s == 0:
                    if save:
                        save_stats(x, kk, f, r3[0], rd3[0], k - keep_from, pv, out, sig,
                                   YV, Ym, ens, ZI, ACC)  # fmt: skip
                    if last:
                        break
            if last:
                break
            rk4_update(x, dt, kk)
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
def signals(X, R, RD, node_step, pv, load, out, Y, F):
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
        outputs_into(x, xd, 0, f, R[k], RD[k], pv, out, sig, Y, i)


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
def dopri5(x0, h_node, n_nodes, out_every, R, RD, pv, load, limit, rtol, atol, max_steps, X, stats):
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
