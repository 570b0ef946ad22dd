"""``simulate``: time integration of any assembled model driven by a road input."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ridelab.errors import DivergenceError, IntegrationError, ParameterError, parameter_error
from ridelab.model.vehicle import VehicleModel
from ridelab.simulate import _adaptive as KA
from ridelab.simulate import _kernels as K
from ridelab.simulate._system import (
    SimArrays,
    build_arrays,
    check_time_grid,
    default_start,
    highest_rate,
    output_map,
    sample_road,
)
from ridelab.simulate.result import SimulationResult

__all__ = ["simulate", "METHODS", "RK4_STABILITY"]

#: integrators: compiled ones and the scipy ``solve_ivp`` methods (independent path)
METHODS = (
    "rk4",
    "dopri5",
    "newmark",
    "scipy-RK45",
    "scipy-DOP853",
    "scipy-RK23",
    "scipy-LSODA",
    "scipy-Radau",
    "scipy-BDF",
)

#: largest ``dt·|λ|max`` accepted for the fixed-step RK4 (its stability boundary is 2.78 on
#: the negative real axis and 2.83 on the imaginary axis)
RK4_STABILITY = 2.5

_STATUS = {
    K.NONFINITE: "the state became non-finite",
    K.EXPLODED: "the state exceeded the divergence limit",
    K.BAD_MASS: "a polynomial body mass became non-positive",
    K.MAX_STEPS: "the adaptive integrator hit max_steps",
    K.UNDERFLOW: "the adaptive step size underflowed",
    K.NEWTON_FAILED: "Newton's method did not converge in a Newmark step",
}


def _speed(speed) -> float:
    if isinstance(speed, bool) or not isinstance(speed, int | float | np.integer | np.floating):
        raise parameter_error("speed", speed, "must be a real number >= 0 (m/s)")
    v = float(speed)
    if not math.isfinite(v) or v < 0:
        raise parameter_error("speed", speed, "must be finite and >= 0 (m/s)")
    return v


def check_dt(model: VehicleModel, dt: float, method: str, speed: float, equilibrium=None) -> float:
    """Raise when ``dt`` cannot resolve the model's fastest linearized mode; returns |λ|max."""
    lam = highest_rate(model, speed, equilibrium)
    if lam <= 0:
        return lam
    f_max = lam / (2 * math.pi)
    if method == "rk4":
        dt_max = RK4_STABILITY / lam
        why = f"fixed-step RK4 is unstable above dt = {RK4_STABILITY}/|λ|max = {dt_max:.4g} s"
    else:
        dt_max = math.pi / lam
        why = f"the output/road grid must sample it (dt <= 1/(2 f_max) = {dt_max:.4g} s)"
    if dt > dt_max:
        raise parameter_error(
            "dt",
            dt,
            f"too large for model {model.name!r}: its fastest linearized mode has "
            f"|λ| = {lam:.4g} 1/s (f = {f_max:.4g} Hz) and {why}; use dt <= "
            f"{dt_max:.3g} s (about 1/(20 f_max) = {1 / (20 * f_max):.2g} s for accuracy)",
        )
    return lam


def _diverged(arrays: SimArrays, status: int, t: float, x: np.ndarray, method: str, limit):
    pairs = ", ".join(f"{n} = {v:.4g}" for n, v in zip(arrays.state_names, x, strict=False))
    if status in (K.MAX_STEPS, K.UNDERFLOW, K.NEWTON_FAILED):
        err = IntegrationError(
            f"{method}: {_STATUS.get(status, 'failure')} at t = {t:.6g} s; state: {pairs}; "
            "the right-hand side is stiff or switches very often (a chattering on-off control "
            "law?): use rk4 with a smaller dt, or scipy-Radau / scipy-BDF"
        )
        err.t = t
        err.state = dict(zip(arrays.state_names, map(float, x), strict=False))
        return err
    hint = "the parameters may be unstable; otherwise reduce dt" + (
        " or use method='dopri5' (adaptive)" if method == "rk4" else ""
    )
    err = DivergenceError(
        f"{method}: {_STATUS.get(status, 'failure')} at t = {t:.6g} s "
        f"(divergence limit {limit:g}); state: {pairs}; {hint}"
    )
    err.t = t
    err.state = dict(zip(arrays.state_names, map(float, x), strict=False))
    return err


def _hermite_np(R, RD, h, t):
    """Cubic Hermite interpolant of node values/rates at time t (s) — numpy twin of the kernel."""
    n = R.shape[0] - 1
    i = min(max(int(t / h), 0), n - 1)
    s = t / h - i
    s2, s3 = s * s, s * s * s
    r = (
        (2 * s3 - 3 * s2 + 1) * R[i]
        + (s3 - 2 * s2 + s) * h * RD[i]
        + (-2 * s3 + 3 * s2) * R[i + 1]
        + (s3 - s2) * h * RD[i + 1]
    )
    rd = (
        (6 * s2 - 6 * s) / h * R[i]
        + (3 * s2 - 4 * s + 1) * RD[i]
        + (-6 * s2 + 6 * s) / h * R[i + 1]
        + (3 * s2 - 2 * s) * RD[i + 1]
    )
    return r, rd


def reference_rhs(model: VehicleModel, arrays: SimArrays, speed: float):
    """Right-hand side built from the elements' python ``force``/``state_rate`` (the
    reference implementation, independent of the compiled kernels): ``rhs(x, r, ṙ) -> ẋ``."""
    from ridelab.model.assembly import static_equilibrium

    settled = arrays.table
    els = static_equilibrium(model, speed=speed).model.elements
    n = arrays.n_dof
    G, H, GS, HS = arrays.G, arrays.H, arrays.GS, arrays.HS
    soff, ns = settled.state_offset, settled.n_states

    # masses straight from the bodies (not from the element table)
    from ridelab.model.bodies import PointMass

    m0 = np.array([m for b in model.bodies for m in b.inertias()])
    m1 = np.array(
        [b.mass_r1 if isinstance(b, PointMass) else 0.0 for b in model.bodies for _ in b.dofs]
    )
    m2 = np.array(
        [b.mass_r2 if isinstance(b, PointMass) else 0.0 for b in model.bodies for _ in b.dofs]
    )

    def rhs(x, r, rd):
        q, qd, z = x[:n], x[n : 2 * n], x[2 * n :]
        d = G @ q + H @ r
        v = G @ qd + H @ rd
        xd = np.empty_like(x)
        gen = arrays.W.copy()
        for e, el in enumerate(els):
            ze = z[soff[e] : soff[e] + ns[e]] if ns[e] else None
            if el.type_code >= 8:
                ys = GS[e] @ q + HS[e] @ r - arrays.ys0[e]
                vs = GS[e] @ qd + HS[e] @ rd
                fe = float(el.force(d[e], v[e], ze, speed=speed, y=ys, ydot=vs))
                if ns[e]:
                    xd[2 * n + soff[e] : 2 * n + soff[e] + ns[e]] = el.state_rate(
                        d[e], v[e], ze, y=ys, ydot=vs
                    )
            else:
                fe = float(el.force(d[e], v[e], ze, speed=speed))
                if ns[e]:
                    xd[2 * n + soff[e] : 2 * n + soff[e] + ns[e]] = el.state_rate(d[e], v[e], ze)
            gen -= G[e] * fe
        dq = q - arrays.qs
        m = m0 + dq * (m1 + dq * m2)
        xd[:n] = qd
        xd[n : 2 * n] = gen / m
        return xd

    return rhs


def _run_scipy(model, arrays, speed, R, RD, h_node, n_steps, dt, method, rtol, atol, limit):
    from scipy.integrate import solve_ivp

    rhs0 = reference_rhs(model, arrays, speed)
    t_end = n_steps * dt

    def fun(t, x):
        r, rd = _hermite_np(R, RD, h_node, t)
        return rhs0(x, r, rd)

    def blowup(t, x):
        ok = np.all(np.isfinite(x))
        return (limit - np.max(np.abs(x))) if ok else -1.0

    blowup.terminal = True
    t_eval = dt * np.arange(n_steps + 1)
    t_eval[-1] = t_end
    sol = solve_ivp(
        fun,
        (0.0, t_end),
        arrays.x0,
        method=method.split("-", 1)[1],
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
        events=blowup,
    )
    if sol.status == 1 or (sol.y.size and not np.all(np.isfinite(sol.y))):
        te = float(sol.t_events[0][0]) if sol.t_events[0].size else float(sol.t[-1])
        xe = sol.y_events[0][0] if sol.t_events[0].size else sol.y[:, -1]
        status = K.NONFINITE if not np.all(np.isfinite(xe)) else K.EXPLODED
        raise _diverged(arrays, status, te, xe, method, limit)
    if not sol.success:
        raise IntegrationError(f"{method}: solve_ivp failed: {sol.message}")
    stats = {"rhs_evaluations": int(sol.nfev), "jacobian_evaluations": int(sol.njev)}
    return sol.y.T.copy(), stats


def simulate(
    model: VehicleModel,
    excitation,
    *,
    speed: float,
    duration: float,
    dt: float,
    method: str = "rk4",
    outputs: Sequence[str] | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    start: float | None = None,
    divergence_limit: float = 1e3,
    max_steps: int = 5_000_000,
) -> SimulationResult:
    """Integrate a vehicle model driven by a road input.

    Parameters
    ----------
    model : VehicleModel
        Any assembled model (``rl.preset(...)`` or built from elements); it starts at rest in
        its static equilibrium on a flat road.
    excitation : RoadInput or TrackPair
        A road profile (``rl.road.synthesize``, ``rl.road.measured``/``read_profile_csv``),
        a deterministic input (``rl.road.bump``, ``harmonic``, ``step``, ``pothole``,
        ``from_arrays``) or a :class:`~ridelab.road.TrackPair` (wheels pick their ``track``).
        Every wheel reads it at its own delay ``x_j / speed``.
    speed : float
        Vehicle speed, m/s (> 0 for distance-domain inputs or several wheels).
    duration : float
        Simulated time, s (> 0, a whole number of steps).
    dt : float
        Step (``rk4``) and output interval, s. The road is sampled every ``dt/2``.
    method : str
        ``"rk4"`` (compiled fixed-step, default), ``"dopri5"`` (compiled adaptive
        Dormand–Prince 5(4) whose steps end on every road node), ``"newmark"`` (compiled
        implicit average acceleration, seed 003's scheme: second order, unconditionally
        stable, energy-conserving on linear undamped models; Newton to ``rtol``), or
        ``"scipy-RK45"``,
        ``"scipy-DOP853"``, ``"scipy-LSODA"``, ``"scipy-Radau"``, ``"scipy-BDF"``,
        ``"scipy-RK23"`` (``scipy.integrate.solve_ivp`` on the elements' python force laws —
        the independent cross-check, slow).
    outputs : sequence of str, optional
        Output names (default: all outputs of the model).
    rtol, atol : float
        Tolerances of the adaptive methods (-, state units).
    start : float, optional
        Distance of the first wheel at t = 0 for distance-domain inputs, m (default: for a
        profile, its start plus the largest wheel offset, so every wheel starts on it; 0
        otherwise).
    divergence_limit : float
        Largest accepted modulus of any state (m, rad, m/s, …); beyond it the run stops with
        :class:`~ridelab.errors.DivergenceError`.
    max_steps : int
        Step budget of the adaptive compiled integrator.

    Returns
    -------
    SimulationResult
        ``.t`` (s), ``.outputs[name]``, ``.states``, ``.road``, ``.forces``,
        ``.to_dataframe()``, ``.plot()``, ``.metrics()``.

    Raises
    ------
    ParameterError
        Non-positive ``duration`` or ``dt``, ``dt`` too large for the model's fastest mode,
        unknown method, a profile shorter than the run.
    DivergenceError
        The state became non-finite or exceeded ``divergence_limit`` (message and the
        attributes ``t`` and ``state`` say when and where).

    Notes
    -----
    Equations: ``M(q) q̈ = −Σ_e g_e f_e(δ_e, δ̇_e, z_e) + F_g``, ``ż_e = φ_e(δ_e, δ̇_e, z_e)``,
    ``δ_e = g_e·q + h_e·r(t)`` (DESIGN §2). Road samples are taken on the grid ``k·dt/2`` at
    each wheel's delay (RK4 reads its half steps there); between samples the adaptive methods
    use the cubic Hermite interpolant of the samples and their rates, so all methods integrate
    the same input. The start is the static equilibrium of the flat road; a road that does not
    start at zero under the wheels gives a start transient (discard it in statistics).

    Examples
    --------
    >>> import ridelab as rl
    >>> car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    >>> bump = rl.road.bump(0.05, start=0.1, duration=0.1)
    >>> sim = rl.simulate(car, bump, speed=20.0, duration=1.0, dt=1e-3)
    >>> sim.t.shape, round(float(abs(sim.outputs["body_acc_front"]).max()), 1) > 0
    ((1001,), True)
    """
    if method not in METHODS:
        raise ParameterError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    duration, dt, n_steps = check_time_grid(duration, dt)
    speed = _speed(speed)
    for name, val in (("rtol", rtol), ("atol", atol), ("divergence_limit", divergence_limit)):
        if not (isinstance(val, int | float) and math.isfinite(val) and val > 0):
            raise parameter_error(name, val, "must be a finite number > 0")
    from ridelab.model.assembly import static_equilibrium

    if not isinstance(model, VehicleModel):
        build_arrays(model, speed=speed)  # raises the clear type error
    eq = static_equilibrium(model, speed=speed)
    arrays = build_arrays(model, speed=speed, equilibrium=eq)
    check_dt(model, dt, method, speed, eq)
    outputs = list(model.output_names if outputs is None else outputs)
    S, y0, units = output_map(model, arrays, outputs)
    if start is None:
        start = default_start(excitation, arrays)
    h_node = 0.5 * dt
    t_nodes = h_node * np.arange(2 * n_steps + 1)
    R, RD = sample_road(excitation, arrays, t_nodes, speed=speed, start=float(start))
    args = arrays.kernel_args()
    nx = arrays.x0.size
    limit = float(divergence_limit)
    if method == "rk4":
        X = np.empty((n_steps + 1, nx))
        status, k = K.rk4(arrays.x0, dt, n_steps, R, RD, *args, limit, X)
        if status != K.OK:
            raise _diverged(arrays, status, (k + 1) * dt, X[k + 1], method, limit)
        stats = {"steps": n_steps, "rhs_evaluations": 4 * n_steps}
    elif method == "newmark":
        X = np.empty((n_steps + 1, nx))
        status, k = KA.newmark(arrays.x0, dt, n_steps, R, RD, *args, limit, float(rtol), 50, X)
        if status != K.OK:
            raise _diverged(arrays, status, (k + 1) * dt, X[k], method, limit)
        stats = {"steps": n_steps}
    elif method == "dopri5":
        X = np.empty((n_steps + 1, nx))
        st = np.zeros(3, dtype=np.int64)
        status, i = KA.dopri5(
            arrays.x0,
            h_node,
            2 * n_steps + 1,
            2,
            R,
            RD,
            *args,
            limit,
            float(rtol),
            float(atol),
            int(max_steps),
            X,
            st,
        )
        if status != K.OK:
            last = X[min(i // 2, n_steps)]
            raise _diverged(arrays, status, i * h_node, last, method, limit)
        stats = {"steps": int(st[0]), "rejected": int(st[1]), "rhs_evaluations": int(st[2])}
    else:
        X, stats = _run_scipy(
            model,
            arrays,
            speed,
            R,
            RD,
            h_node,
            n_steps,
            dt,
            method,
            float(rtol),
            float(atol),
            limit,
        )
    SIG = np.empty((n_steps + 1, S.shape[1]))
    F = np.empty((n_steps + 1, arrays.code.size))
    K.signals_at(X, R, RD, 2, *args, arrays.fs, SIG, F)
    Yc = S @ SIG.T + y0[:, None]  # (n_out, n_t): each output's history is contiguous
    Yc = [row.copy() for row in Yc]
    loads = eq.tyre_loads
    return SimulationResult(
        t=dt * np.arange(n_steps + 1),
        outputs={name: Yc[i] for i, name in enumerate(outputs)},
        states=X,
        state_names=arrays.state_names,
        road=R[::2],
        road_names=arrays.road_names,
        forces=F,
        element_names=arrays.table.names,
        units=units,
        static_loads=loads,
        method=method,
        stats=stats,
        model_name=model.name,
        speed=speed,
        dt=dt,
        output_elements={
            o: model.output(o).element for o in outputs if model.output(o).element is not None
        },
        output_kinds={o: model.output(o).kind for o in outputs},
    )
