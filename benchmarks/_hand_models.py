"""Hand-written baselines of the kernel benchmark, written outside the generator.

Nothing here imports :mod:`ridelab.kernels` or reads the assembled system's coefficient
matrices: the equations of motion of three presets are written out by hand from the physical
parameters of the preset objects (``model.get("body.a")`` …), integrated by a classical RK4 on
plain numpy arrays compiled with numba, and driven by road samples taken here from the
profile's samples by the documented rule of :meth:`ridelab.road.Profile.elevation_and_slope`
(linear interpolation; on a sample the mean of both adjacent slopes; the end values held).

- ``elantra-quarter-car``: sprung and unsprung mass, linear spring and damper, linear tyre;
- ``seed000-calibrated-half-car`` (Bouc–Wen suspension, α = 0.7): bounce, pitch, two wheels,
  one hysteretic state per axle, tyres that can leave the road;
- ``granada-full-car-seat`` (no 9-DOF half vehicle is a preset; this is the largest linear
  one, 8 DOFs): bounce, pitch, roll, driver, four wheels, lift-off tyres.

Each right-hand side reads the road of node ``i`` from the arrays ``R``, ``RD`` (no row
views). The state is ``[q, q̇, internal states]`` in absolute coordinates (gravity included), as the
library's; the initial state (static equilibrium) is the one thing taken from the assembled
system, with the Bouc–Wen static deflection and force it implies.
"""

from __future__ import annotations

import numpy as np
from numba import njit

import ridelab as rl

GRAVITY = 9.81  # m/s²
_NODE_TOL = 1e-9

# ------------------------------------------------------------------ right-hand sides


@njit(cache=True, error_model="numpy")
def quarter_rhs(x, R, RD, i, p, out):
    """Quarter car: p = (k_s, c_s, k_t, c_t, m_b, m_w)."""
    ks, cs, kt, ct, mb, mw = p[0], p[1], p[2], p[3], p[4], p[5]
    zb, zw, vb, vw = x[0], x[1], x[2], x[3]
    fs = ks * (zb - zw)
    fd = cs * (vb - vw)
    ft = kt * (zw - R[i, 0]) + ct * (vw - RD[i, 0])
    out[0] = vb
    out[1] = vw
    out[2] = (-mb * GRAVITY - fs - fd) / mb
    out[3] = (-mw * GRAVITY + fs + fd - ft) / mw


@njit(cache=True, error_model="numpy")
def _bouc_wen(k, c, alpha, A, beta, gamma, d_s, f_s, d, v, u):
    """Bouc–Wen spring with n = 1 and its parallel damper: (force N, u̇ m/s)."""
    f = f_s + alpha * k * (d - d_s) + (1.0 - alpha) * k * u + c * v
    return f, A * v - beta * abs(v) * u - gamma * v * abs(u)


@njit(cache=True, error_model="numpy")
def _lift_off_tyre(k, c, d, v):
    """Tension-positive tyre force that can only push (0 off the road)."""
    if d >= 0.0:
        return 0.0
    return min(k * d + c * v, 0.0)


@njit(cache=True, error_model="numpy")
def half_rhs(x, R, RD, i, p, out):
    """Bouc–Wen half car. p = (a, b, m, J, m_f, m_r, k_tf, k_tr, then per axle
    k, c, α, A, β, γ, δ_s, f_s)."""
    a, b, m, J, mf, mr, ktf, ktr = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    z, th, zf, zr = x[0], x[1], x[2], x[3]
    vz, vth, vf, vr, uf, ur = x[4], x[5], x[6], x[7], x[8], x[9]
    ff, duf = _bouc_wen(p[8], p[9], p[10], p[11], p[12], p[13], p[14], p[15],
                        z - a * th - zf, vz - a * vth - vf, uf)  # fmt: skip
    fr, dur = _bouc_wen(p[16], p[17], p[18], p[19], p[20], p[21], p[22], p[23],
                        z + b * th - zr, vz + b * vth - vr, ur)  # fmt: skip
    ftf = _lift_off_tyre(ktf, 0.0, zf - R[i, 0], vf - RD[i, 0])
    ftr = _lift_off_tyre(ktr, 0.0, zr - R[i, 1], vr - RD[i, 1])
    out[0], out[1], out[2], out[3] = vz, vth, vf, vr
    out[4] = (-m * GRAVITY - ff - fr) / m
    out[5] = (a * ff - b * fr) / J
    out[6] = (-mf * GRAVITY + ff - ftf) / mf
    out[7] = (-mr * GRAVITY + fr - ftr) / mr
    out[8] = duf
    out[9] = dur


@njit(cache=True, error_model="numpy")
def full_rhs(x, R, RD, i, p, out):
    """Full car with a driver seat. A body point at (x, y) (x forward, y left) moves
    z − x·θ + y·φ. p = (m, J_θ, J_φ, a, b, t_f/2, t_r/2, x_s, y_s, m_d, m_wf, m_wr,
    k_f, c_f, k_r, c_r, k_t, c_t, k_seat, c_seat)."""
    m, Jt, Jp, a, b, yf, yr, xs, ys = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]
    md, mwf, mwr, kf, cf, kr, cr, kt, ct, kss, css = (
        p[9], p[10], p[11], p[12], p[13], p[14], p[15], p[16], p[17], p[18], p[19]
    )  # fmt: skip
    z, th, ph, zd = x[0], x[1], x[2], x[3]
    vz, vth, vph, vd = x[8], x[9], x[10], x[11]
    # suspension corners fl, fr, rl, rr: body point minus wheel
    f_fl = kf * (z - a * th + yf * ph - x[4]) + cf * (vz - a * vth + yf * vph - x[12])
    f_fr = kf * (z - a * th - yf * ph - x[5]) + cf * (vz - a * vth - yf * vph - x[13])
    f_rl = kr * (z + b * th + yr * ph - x[6]) + cr * (vz + b * vth + yr * vph - x[14])
    f_rr = kr * (z + b * th - yr * ph - x[7]) + cr * (vz + b * vth - yr * vph - x[15])
    # seat: driver minus the body's seat point
    fs = kss * (zd - (z - xs * th + ys * ph)) + css * (vd - (vz - xs * vth + ys * vph))
    t_fl = _lift_off_tyre(kt, ct, x[4] - R[i, 0], x[12] - RD[i, 0])
    t_fr = _lift_off_tyre(kt, ct, x[5] - R[i, 1], x[13] - RD[i, 1])
    t_rl = _lift_off_tyre(kt, ct, x[6] - R[i, 2], x[14] - RD[i, 2])
    t_rr = _lift_off_tyre(kt, ct, x[7] - R[i, 3], x[15] - RD[i, 3])
    for i in range(8):
        out[i] = x[8 + i]
    out[8] = (-m * GRAVITY - f_fl - f_fr - f_rl - f_rr + fs) / m
    out[9] = (a * (f_fl + f_fr) - b * (f_rl + f_rr) - xs * fs) / Jt
    out[10] = (-yf * (f_fl - f_fr) - yr * (f_rl - f_rr) + ys * fs) / Jp
    out[11] = (-md * GRAVITY - fs) / md
    out[12] = (-mwf * GRAVITY + f_fl - t_fl) / mwf
    out[13] = (-mwf * GRAVITY + f_fr - t_fr) / mwf
    out[14] = (-mwr * GRAVITY + f_rl - t_rl) / mwr
    out[15] = (-mwr * GRAVITY + f_rr - t_rr) / mwr


# ------------------------------------------------------------------ the integrator


def _rk4_for(rhs):
    @njit(cache=True, error_model="numpy")
    def rk4(x0, dt, n_steps, R, RD, p, X):
        """Classical RK4, road rows at the half steps; every state into X."""
        nx = x0.shape[0]
        x = x0.copy()
        k1, k2, k3, k4, xt = (np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx),
                              np.empty(nx))  # fmt: skip
        for j in range(nx):
            X[0, j] = x[j]
        half = 0.5 * dt
        for k in range(n_steps):
            i = 2 * k
            rhs(x, R, RD, i, p, k1)
            for j in range(nx):
                xt[j] = x[j] + half * k1[j]
            rhs(xt, R, RD, i + 1, p, k2)
            for j in range(nx):
                xt[j] = x[j] + half * k2[j]
            rhs(xt, R, RD, i + 1, p, k3)
            for j in range(nx):
                xt[j] = x[j] + dt * k3[j]
            rhs(xt, R, RD, i + 2, p, k4)
            for j in range(nx):
                x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
                X[k + 1, j] = x[j]
        return X

    return rk4


quarter_rk4 = _rk4_for(quarter_rhs)
half_rk4 = _rk4_for(half_rhs)
full_rk4 = _rk4_for(full_rhs)


# ------------------------------------------------------------------ parameters and road


def quarter_parameters(model) -> np.ndarray:
    g = model.get
    return np.array([g("suspension.k1"), g("suspension_damper.c1"), g("tyre.k"), g("tyre.c"),
                     g("body.mass"), g("wheel.mass")])  # fmt: skip


def half_parameters(model, system) -> np.ndarray:
    """The static deflection and force of each Bouc–Wen spring come from the equilibrium the
    assembled system found (their element rows: entries 7 and 8)."""
    g = model.get
    rows = dict(zip(system.element_names, system.params, strict=True))
    out = [g("body.a"), g("body.b"), g("body.mass"), g("body.inertia"), g("front_wheel.mass"),
           g("rear_wheel.mass"), g("front_tyre.k"), g("rear_tyre.k")]  # fmt: skip
    for axle in ("front", "rear"):
        e = f"{axle}_suspension"
        out += [g(f"{e}.{n}") for n in ("k", "c", "alpha", "A", "beta", "gamma")]
        assert g(f"{e}.n") == 1.0 and g(f"{e}.D") is None
        out += [rows[e][7], rows[e][8]]
    return np.array(out, float)


def full_parameters(model) -> np.ndarray:
    g = model.get
    return np.array(
        [g("body.mass"), g("body.inertia"), g("body.roll_inertia"), g("body.a"), g("body.b"),
         0.5 * g("body.track_front"), 0.5 * g("body.track_rear"), g("body.seat_x"),
         g("body.seat_y"), g("driver.mass"), g("wheel_fl.mass"), g("wheel_rl.mass"),
         g("suspension_fl.k"), g("suspension_fl.c"), g("suspension_rl.k"), g("suspension_rl.c"),
         g("tyre_fl.k"), g("tyre_fl.c"), g("seat.k"), g("seat.c")]
    )  # fmt: skip


def road_samples(tracks, wheel_x, speed, start, dt, n_steps):
    """Road R (m) and rate RD (m/s) at the RK4 nodes t = i·dt/2, i = 0 … 2·n_steps, under
    wheels at distances ``wheel_x`` behind the first, reading profile ``tracks[j]`` (x, z)."""
    h = 0.5 * dt
    nodes = np.arange(2 * n_steps + 1)
    R = np.empty((nodes.size, len(tracks)))
    RD = np.empty_like(R)
    for j, (xs, zs) in enumerate(tracks):
        dx = xs[1] - xs[0]
        n = zs.size
        s = start + speed * (h * nodes) - wheel_x[j]
        u = (s - xs[0]) * (1.0 / dx)
        inside = (u > 0.0) & (u < n - 1)
        i = np.where(inside, u, 0.0).astype(int)
        fr = u - i
        dz = zs[i + 1] - zs[i]
        slope = dz / dx
        left = (fr < _NODE_TOL) & (i > 0)
        right = ~left & (fr > 1.0 - _NODE_TOL) & (i + 2 < n)
        slope[left] = 0.5 * (slope[left] + (zs[i[left]] - zs[i[left] - 1]) / dx)
        slope[right] = 0.5 * (slope[right] + (zs[i[right] + 2] - zs[i[right] + 1]) / dx)
        R[:, j] = np.where(inside, zs[i] + dz * fr, np.where(u <= 0.0, zs[0], zs[-1]))
        RD[:, j] = np.where(inside, speed * slope, 0.0)
    return R, RD


class Case:
    """One preset: its model, hand RK4, hand parameters, the wheels' tracks and offsets."""

    def __init__(self, name, model, rk4, rhs, params, tracks, wheel_x):
        self.name, self.model, self.rk4, self.rhs = name, model, rk4, rhs
        self.p, self.tracks, self.wheel_x = params, tracks, np.asarray(wheel_x, float)


def cases(single, pair):
    """The three cases on a single-track profile ``single`` and a TrackPair ``pair``."""
    q = rl.preset("elantra-quarter-car")
    h = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    f = rl.preset("granada-full-car-seat")
    one = (single.x, single.z)
    lr = [(pair.left.x, pair.left.z), (pair.right.x, pair.right.z)]
    wb_h = h.get("body.a") + h.get("body.b")
    wb_f = f.get("body.a") + f.get("body.b")
    return {
        "quarter car": Case("quarter car", q, quarter_rk4, quarter_rhs, quarter_parameters(q),
                            [one], [0.0]),
        "half car": Case("half car", h, half_rk4, half_rhs,
                         half_parameters(h, rl.assemble(h, speed=20.0)), [one, one], [0.0, wb_h]),
        "full car 8-DOF": Case("full car 8-DOF", f, full_rk4, full_rhs, full_parameters(f),
                               [lr[0], lr[1], lr[0], lr[1]], [0.0, 0.0, wb_f, wb_f]),
    }  # fmt: skip
