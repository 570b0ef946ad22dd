"""Harmonic balance on the assembled system: the periodic response of one forcing
(:func:`harmonic_balance`), its convergence in the number of harmonics
(:func:`harmonic_convergence`) and harmonic balance as a continuation problem
(:class:`HBProblem`, followed by :func:`ridelab.continuation`).

The first-order state ``x = [q, q̇, z]`` of :func:`ridelab.assemble` (DOFs with gravity, their
rates, and every element's internal states — Bouc–Wen ``z``, MR damper ``z, y[, u]``) is
approximated over one orbit period ``T = k/f`` (``k`` the subharmonic order, 1 for orbits with
the forcing period) by ``H`` harmonics of ``ω = 2πf/k``::

    x(t) ≈ c₀ + Σ_{h=1..H} [a_h cos(hωt) + b_h sin(hωt)]

and the residual of ``ẋ = f(x, r(t), ṙ(t), load(t))`` is made orthogonal to the same harmonics
(Galerkin), evaluated by the alternating frequency–time method (:mod:`ridelab.nonlinear.aft`:
the basis, the residual ``R(C) = ω D C − P f(Γ C)`` and its Jacobian). ``c₀`` is harmonic 0:
the mean state, the gravity preload included (the unknowns are absolute states, the static
equilibrium is only the first guess). The road input under each wheel carries the wheel's
delay as a phase of every harmonic (it is sampled by
:func:`~ridelab.nonlinear.forcing.time_samples` at the AFT times). Internal states are unknowns
of their own state-rate equations like any other state, so every element type of the registry
enters HB through its one compiled law.

Non-smooth laws (tyre lift-off, asymmetric dampers, Bouc–Wen's ``|δ̇|``) need no special
treatment: the AFT residual is continuous, only its derivative jumps where a sample crosses a
kink. The central-difference tangent at a sample within ``eps`` of a kink straddles it and
returns the average of the two one-sided slopes — a regularized tangent that affects at most
the few samples next to the kink, so Newton's method still converges (the residual, not the
tangent, decides convergence). The Fourier coefficients of such orbits decay algebraically
(a kink in the force gives ``|c_h| ~ h⁻²`` in the force, ``h⁻⁴`` in positions), so the result
reports :attr:`~ridelab.results.PeriodicOrbit.harmonic_tail` and the time-domain return error
to judge convergence in ``H``.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ridelab import validation as V
from ridelab.errors import ConvergenceError
from ridelab.model.system import assemble, check_model
from ridelab.nonlinear.aft import (
    AFTSystem,
    Forcing,
    FourierBasis,
    check_harmonics,
    embed,
    fourier_basis,
    outputs_of,
    resample,
)
from ridelab.nonlinear.forcing import Excitation, excitation_of
from ridelab.nonlinear.hb_options import HBOptions
from ridelab.nonlinear.problem import (
    TRANSIENT_PERIODS,
    PeriodicProblem,
    PointData,
    check_orbit,
    solve_from,
    time_domain_coefficients,
)
from ridelab.options import moved_keywords, options_of
from ridelab.threads import with_one_blas_thread

__all__ = ["harmonic_balance", "harmonic_convergence", "HBProblem", "HBOptions"]


class HBProblem(PeriodicProblem):
    """Harmonic balance as a continuation problem: ``u = C.ravel()``.

    Parameters
    ----------
    at, subharmonic, outputs, floquet_steps
        As :class:`PeriodicProblem`.
    basis : FourierBasis
        Harmonics and samples.
    hill : bool
        Compute Hill's multipliers on every point.
    """

    method = "harmonic-balance"

    def __init__(self, at, basis: FourierBasis, p0: float, subharmonic=1, outputs=None,
                 floquet_steps=None, *, hill=True, floquet=True) -> None:  # fmt: skip
        super().__init__(at, subharmonic, outputs, floquet_steps)
        self.basis = basis
        self.hill_on = hill
        self.floquet_on = floquet
        self._cache: dict[float, AFTSystem] = {}
        #: work of the stability analyses: seconds and calls of Floquet and of Hill
        self.work = {"t_floquet": 0.0, "t_hill": 0.0, "n_floquet": 0, "n_hill": 0}
        first = self.aft(p0)
        self.nx = first.n
        self.n = basis.m * first.n

    def aft(self, p) -> AFTSystem:
        """The AFT system at ``p`` (the last few cached)."""
        key = float(p)
        a = self._cache.get(key)
        if a is None:
            if len(self._cache) > 8:
                self._cache.clear()
            a = AFTSystem(self.at(key), self.basis, self.k)
            self._cache[key] = a
        return a

    def _C(self, u):
        return np.asarray(u).reshape(self.basis.m, self.nx)

    def residual(self, u, p):
        R, ok = self.aft(p).residual(self._C(u))
        return R.ravel(), ok

    def linearize(self, u, p):
        R, J, ok = self.aft(p).linearize(self._C(u))
        return R.ravel(), J, ok

    def relative(self, R, u, p):
        return self.aft(p).relative(R, self._C(u))

    def state_of(self, u, p=None):
        C = self._C(u)
        return np.sqrt(np.sum(C[1:] ** 2, axis=0))

    def direction_scale(self, du):
        return self.state_of(du)

    def expand(self, s):
        return np.tile(s, self.basis.m)

    def guess(self, p) -> np.ndarray:
        """The static equilibrium as harmonic 0 (Newton's first step from it is the linear
        response)."""
        C = np.zeros((self.basis.m, self.nx))
        C[0] = self.aft(p).system.x_static
        return C.ravel()

    def from_coefficients(self, C, p=None) -> np.ndarray:
        """Unknowns from state coefficients of any H (truncated or padded)."""
        return resample(np.asarray(C, float), self.basis.H).ravel()

    def from_orbit(self, orbit) -> np.ndarray:
        """Unknowns from a :class:`~ridelab.results.PeriodicOrbit` (embedded when its period
        divides this problem's)."""
        C = orbit.coefficients
        if orbit.subharmonic != self.k and self.k % orbit.subharmonic == 0:
            C = embed(C, self.k // orbit.subharmonic)
        return self.from_coefficients(C)

    def doubling_direction(self, bifurcation, p):
        """At a period doubling of the half-period orbit: the embedded orbit's unknowns and
        the null vector of the Jacobian restricted to the odd harmonics (the new branch's
        direction)."""
        u = self.from_coefficients(embed(bifurcation.coefficients, 2))
        _, Ju, _ = self.linearize(u, p)
        odd = np.repeat(self.basis.index % 2 == 1, self.nx)
        _, _, Vt = np.linalg.svd(Ju[np.ix_(odd, odd)])
        phi = np.zeros(u.size)
        phi[odd] = Vt[-1]
        return u, phi

    def point(self, u, p, iterations, converged, R_u=None, *, hill=True,
              stability=True, coarse=False) -> PointData:  # fmt: skip
        """The analysed orbit: outputs, Floquet multipliers (``coarse``: by the indicator's
        monodromy, :func:`~ridelab.nonlinear.stability.coarse_steps`) and Hill's (``hill``;
        both unless ``stability`` is False)."""
        from ridelab.nonlinear.stability import coarse_steps, compare, floquet
        from ridelab.nonlinear.stability import hill as hill_multipliers

        a = self.aft(p)
        C = self._C(u).copy()
        if R_u is None:
            R, J, ok = a.linearize(C)
        else:
            R, J = self.residual(u, p)[0].reshape(C.shape), R_u
        res = a.relative(np.asarray(R).reshape(C.shape), C)
        names = a.system.outputs(self.outputs)
        om = a.system.output_map(names)
        _, X, XD, F = a.samples(C)
        Y = outputs_of(a.system, om, X, XD, F, a.R, a.RD)
        x0 = C[0] + C[1::2].sum(axis=0)
        mu_f, st, ret = np.zeros(0, complex), 0, np.nan
        w = self.work
        if stability and self.floquet_on:
            t0 = time.perf_counter()
            steps = (coarse_steps(a.system, a.forcing.frequency_hz, self.floquet_steps)
                     if coarse else self.floquet_steps)  # fmt: skip
            st, mu_f, xT = floquet(a.forcing, x0, self.k, steps)
            w["t_floquet"] += time.perf_counter() - t0
            w["n_floquet"] += 1
            if st == 0:
                ret = _return_error(xT, x0, C)
        mu_h = np.zeros(0, complex)
        if stability and hill and self.hill_on:
            t0 = time.perf_counter()
            mu_h = hill_multipliers(J, a.omega, a.n, self.basis)
            w["t_hill"] += time.perf_counter() - t0
            w["n_hill"] += 1
        return PointData(
            u=np.array(u, float), p=float(p), x0=x0,
            coefficients=C, output_coefficients=self.basis.P @ Y, t=a.t.copy(), states=X,
            output_values=Y, residual=res, iterations=int(iterations),
            converged=bool(converged), floquet=mu_f, floquet_status=int(st), hill=mu_h,
            return_error=ret, disagreement=compare(mu_h, mu_f),
            coarse=bool(coarse and stability and self.floquet_on),
        )  # fmt: skip

    def complete(self, data: PointData) -> PointData:
        """The full stability analysis of a point that the lazy continuation analysed
        cheaply (``ContinuationOptions(stability="changes")``): the Floquet multipliers of
        the reference monodromy where ``data`` has the indicator's, and Hill's multipliers
        with their disagreement where they are switched on."""
        from ridelab.nonlinear.stability import compare, floquet
        from ridelab.nonlinear.stability import hill as hill_multipliers

        a = self.aft(data.p)
        w = self.work
        if data.coarse:
            t0 = time.perf_counter()
            st, mu_f, xT = floquet(a.forcing, data.x0, self.k, self.floquet_steps)
            w["t_floquet"] += time.perf_counter() - t0
            w["n_floquet"] += 1
            ret = _return_error(xT, data.x0, data.coefficients) if st == 0 else np.nan
            data = replace(data, floquet=mu_f, floquet_status=int(st), return_error=ret,
                           coarse=False, disagreement=compare(data.hill, mu_f))  # fmt: skip
        if self.hill_on and not data.hill.size:
            _, J, _ = a.linearize(self._C(data.u))
            t0 = time.perf_counter()
            mu_h = hill_multipliers(J, a.omega, a.n, self.basis)
            w["t_hill"] += time.perf_counter() - t0
            w["n_hill"] += 1
            data = replace(data, hill=mu_h, disagreement=compare(mu_h, data.floquet))
        return data


def _return_error(xT, x0, C) -> float:
    """``‖x(T) − x0‖ / ‖amplitude‖`` per state, the largest (states scaled by their
    oscillation so that positions and rates count alike)."""
    amp = np.sqrt(np.sum(np.asarray(C)[1:] ** 2, axis=0))
    scale = np.maximum(amp, 1e-9 * max(float(amp.max()), 1e-300))
    return float(np.max(np.abs(xT - x0) / scale))


# --- public entry point -----------------------------------------------------------------------
@moved_keywords(HBOptions)
@with_one_blas_thread
def harmonic_balance(
    model,
    frequency_hz: float,
    amplitude: float | None = None,
    *,
    excitation: Excitation | None = None,
    harmonics: int = 16,
    subharmonic: int = 1,
    speed: float = 0.0,
    initial_state=None,
    initial_guess=None,
    outputs=None,
    options: HBOptions | dict | None = None,
    raise_on_failure: bool = True,
):
    """The periodic response of a model to a harmonic excitation by harmonic balance (AFT),
    with Floquet and Hill stability.

    Parameters
    ----------
    model : VehicleModel
        The model (assembled at ``speed`` about its static equilibrium).
    frequency_hz : float
        Forcing frequency f, Hz (> 0).
    amplitude : float, optional
        Road amplitude A, m (``r_j = A·sin(2πf(t − τ_j))`` under every wheel); give it or
        ``excitation``.
    excitation : HarmonicRoad or HarmonicForce, optional
        The excitation (a road with a phase, or a force at a port).
    harmonics : int
        Number of harmonics H of the orbit frequency ``f/subharmonic`` (>= 1).
    subharmonic : int
        Orbit period in forcing periods k (1; 2 for a period-2 orbit, …).
    speed : float
        Vehicle speed, m/s (wheel delays ``x_j/speed``; 0: all wheels in phase).
    initial_state : mapping or array, optional
        Start the Newton iteration from the steady state of an RK4 run of 300 periods from
        this state (selects one of coexisting orbits). Default: the linear response about
        the static equilibrium, then that time-domain run from rest if Newton fails.
    initial_guess : PeriodicOrbit, optional
        Start from this orbit's coefficients (truncated or padded to H).
    outputs : sequence of str, optional
        Outputs to record (default all of the model).
    options : HBOptions or dict, optional
        The numerical settings (:class:`~ridelab.nonlinear.HBOptions`): AFT samples
        ``n_time`` (> 2H; default the smallest power of two > 4H), the Newton tolerance
        ``tol`` (converged when ``‖R‖ / ‖ω D C‖ <= tol``, -, the unbalanced fraction of the
        state rates; 1e-10) and iterations per first guess ``max_iter`` (30), the RK4 steps
        per forcing period of the monodromy integration ``floquet_steps`` (default
        ``|λ|_max·h <= 0.02`` with at least 200).
    raise_on_failure : bool
        Raise :class:`~ridelab.errors.ConvergenceError` when Newton fails (default); else
        return the last iterate with ``converged = False``.

    Returns
    -------
    PeriodicOrbit

    Examples
    --------
    >>> import numpy as np
    >>> import ridelab as rl
    >>> from ridelab.model import at
    >>> from ridelab.model.builders import forced_oscillator
    >>> from ridelab.nonlinear.forcing import HarmonicForce
    >>> duff = forced_oscillator(k1=1.0, k3=0.1, c=0.05)
    >>> force = HarmonicForce(at("mass"), 0.18, np.pi / 2)  # 0.18 cos(ωt)
    >>> orb = rl.harmonic_balance(duff, 1.0 / (2 * np.pi), excitation=force, harmonics=7)
    >>> round(float(orb.harmonics["disp"][1]), 4), orb.stable
    (1.3053, True)
    """
    from ridelab.results.orbit import PeriodicOrbit

    check_model(model)
    f = V.real("frequency_hz", frequency_hz, "Hz", "positive")
    exc = excitation_of(excitation, amplitude)
    opts = options_of(HBOptions, options, name="options")
    H, N = check_harmonics(harmonics, opts.n_time)
    k = V.integer("subharmonic", subharmonic, minimum=1)
    tol, max_iter = opts.tol, opts.max_iter
    system = assemble(model, speed=speed, require_stable=False)
    opts.check_cost(system.n_x, H * k)
    forcing = Forcing(system, exc, f)
    problem = HBProblem(lambda p: forcing, fourier_basis(H, N), f, k, system.outputs(outputs),
                        opts.floquet_steps)  # fmt: skip
    starts = []
    if initial_guess is not None:
        check_orbit("initial_guess", initial_guess)
        starts.append(("initial_guess", lambda: problem.from_orbit(initial_guess)))
    if initial_state is not None:
        x0 = system.initial_state(initial_state)
        starts.append(("initial_state", lambda: _td_start(forcing, x0, k, H)))
    else:
        starts.append(("linear response", lambda: problem.guess(f)))
        starts.append(("time domain from rest", lambda: _td_start(forcing, system.x_static,
                                                                   k, H)))  # fmt: skip
    best, tried = solve_from(problem, starts, f, tol=tol, max_iter=max_iter)
    if best is None or not best[3]:
        if raise_on_failure or best is None:
            raise ConvergenceError(
                f"harmonic_balance at frequency_hz = {f!r}: Newton did not reach the relative "
                f"residual tol = {tol:g} ({'; '.join(tried)}); try initial_state=…, more "
                "harmonics, or rl.continuation from a solved point"
            )
    u, r, it, ok, Ju = best
    pt = problem.point(u, f, it, ok, Ju)
    return PeriodicOrbit.from_point(pt, system=system, forcing=forcing, subharmonic=k,
                                    harmonics=H, method="harmonic-balance",
                                    outputs=problem.outputs)  # fmt: skip


def harmonic_convergence(model, frequency_hz: float, amplitude: float | None = None, *,
                         harmonics=(8, 16, 32, 64), **kwargs):  # fmt: skip
    """The convergence in H of one orbit (non-smooth laws converge algebraically): the orbit
    solved with each H in turn, each from the previous one.

    Parameters
    ----------
    model, frequency_hz, amplitude
        As :func:`harmonic_balance` (Hz, m).
    harmonics : sequence of int
        The H to try, increasing.
    **kwargs
        Passed to :func:`harmonic_balance` (``excitation``, ``speed``, ``initial_state`` …).

    Returns
    -------
    pandas.DataFrame
        One row per H: ``n_time``, ``residual`` (-), ``return_error`` (-, the time-domain
        period map's mismatch), ``harmonic_tail`` (-, the largest over states),
        ``change`` (-, the largest change of a state over the period from the previous H,
        over its peak-to-peak), ``stable``, ``stability_disagreement`` (-).
    """
    import pandas as pd

    rows, prev, guess = [], None, kwargs.pop("initial_guess", None)
    for H in harmonics:
        orb = harmonic_balance(model, frequency_hz, amplitude, harmonics=H,
                               initial_guess=guess, **kwargs)  # fmt: skip
        t = np.linspace(0.0, orb.period, 4 * max(harmonics) + 1)[:-1]
        X = orb.evaluate(t)
        change = np.nan
        if prev is not None:
            span = np.maximum(np.ptp(X, axis=0), 1e-300)
            change = float(np.max(np.abs(X - prev) / span))
        tail = max(orb.harmonic_tail[n] for n in orb.state_names)
        rows.append({"harmonics": H, "n_time": orb.t.size, "residual": orb.residual,
                     "return_error": orb.return_error, "harmonic_tail": tail,
                     "change": change, "stable": orb.stable,
                     "stability_disagreement": orb.stability_disagreement})  # fmt: skip
        prev, guess = X, orb
    return pd.DataFrame(rows).set_index("harmonics")


def _td_start(forcing, x0, k, H):
    C, st = time_domain_coefficients(forcing, x0, k, H, periods=TRANSIENT_PERIODS)
    return None if C is None else C.ravel()
