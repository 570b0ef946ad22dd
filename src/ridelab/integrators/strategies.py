"""Integrators as strategy objects: one abstract :meth:`Integrator.run`, four implementations.

This module sits below the analyses (it reads only the seam: an assembled system, its compiled
kernel and road inputs), so every time-domain entry point — ``simulate``, ``monte_carlo``, the
periodic-response steady states — takes the same objects and the same step rules.

- :class:`RK4` — compiled fixed-step classical Runge–Kutta, outputs computed during the
  integration (the fast default; the only one ensembles use: realizations stay in lock-step);
- :class:`Dopri5` — compiled adaptive Dormand–Prince 5(4), every step ending on a road node
  (the convergence reference);
- :class:`Newmark` — compiled implicit average acceleration (seed 003's "direct time
  integration"), Newton iterations per step;
- :class:`ScipyIVP` — ``scipy.integrate.solve_ivp`` on the elements' Python laws (the
  independent check; slow).

The problem (an assembled system and an excitation), the step control (the integrator) and the
output grid (``t_out``, uniform from 0) are separate: the step of :class:`RK4` may be finer
than the output interval.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ridelab import validation as V
from ridelab.errors import (
    DivergenceError,
    IntegrationError,
    ParameterError,
    ParameterTypeError,
    parameter_error,
)
from ridelab.integrators.excitation import profile_road, sample_road
from ridelab.kernels import STATUS

__all__ = ["Integrator", "RK4", "Dopri5", "Newmark", "ScipyIVP", "Trajectory", "RK4_STABILITY",
           "METHODS", "by_name", "as_integrator", "reject_retired"]  # fmt: skip

_MAX_STEPS, _UNDERFLOW, _NEWTON = 4, 5, 6


@dataclass(frozen=True)
class Trajectory:
    """What an integrator returns on the output grid.

    Attributes
    ----------
    X : ndarray, shape (n_t, n_x)
        States.
    Y : ndarray, shape (n_out, n_t)
        Outputs, one contiguous row per output.
    F : ndarray, shape (n_t, n_el)
        Element forces, N.
    road : ndarray, shape (n_t, n_road)
        Road elevation under each wheel, m.
    stats : dict
        Steps, rejected steps, right-hand-side evaluations.
    """

    X: np.ndarray
    Y: np.ndarray
    F: np.ndarray
    road: np.ndarray
    stats: dict


def failure(system, status: int, t: float, x, method: str, limit: float) -> IntegrationError:
    """The exception for a failed integration, with the time and the state (attributes ``t``
    and ``state`` too)."""
    pairs = ", ".join(
        f"{n} = {v:.4g}" for n, v in zip(system.state_names, np.asarray(x), strict=False)
    )
    what = STATUS.get(status, "failure")
    if status in (_MAX_STEPS, _UNDERFLOW, _NEWTON):
        err: IntegrationError = IntegrationError(
            f"{method}: {what} at t = {t:.6g} s; state: {pairs}; the right-hand side is stiff "
            "or switches very often (a chattering on-off control law?): use rl.RK4 with a "
            "smaller dt, or rl.ScipyIVP('Radau') / rl.ScipyIVP('BDF')"
        )
    else:
        hint = "the parameters may be unstable; otherwise reduce dt" + (
            " or use integrator=rl.Dopri5() (adaptive)" if method == "rk4" else ""
        )
        err = DivergenceError(
            f"{method}: {what} at t = {t:.6g} s (divergence limit {limit:g}); state: {pairs}; "
            f"{hint}"
        )
    err.t = t
    err.state = dict(zip(system.state_names, map(float, np.asarray(x)), strict=False))
    return err


def _output_interval(t_out: np.ndarray) -> tuple[float, int]:
    """``(dt, n)`` of a uniform output grid ``t_out = dt·arange(n + 1)`` (checked at its ends
    and midpoint: O(1))."""
    n = t_out.size - 1
    if n < 1 or t_out[0] != 0.0:
        raise ParameterError("t_out: expected a uniform grid starting at 0 s with >= 2 points")
    dt = float(t_out[1] - t_out[0])
    for i in (n // 2, n):
        if abs(t_out[i] - i * dt) > 1e-9 * max(i * dt, dt):
            raise ParameterError(f"t_out: the output grid must be uniform (t_out[{i}])")
    return dt, n


class Integrator(ABC):
    """Abstract integrator: ``run(system, excitation, t_out, initial_state)``.

    Recipe for a new one (copy :class:`Dopri5`): a frozen dataclass whose fields are its
    options, checked in ``__post_init__`` with :mod:`ridelab.validation`; a ``name`` (add it
    to :data:`METHODS` and :func:`by_name`); ``step(dt_out)``, its step for an output interval
    (fixed-step methods set ``fixed_step = True``); ``check_step`` when its stability bound
    differs from sampling the fastest mode; ``run`` sampling the road with
    :meth:`road_samples`, integrating ``system.rhs`` or a compiled kernel, raising
    :func:`failure` on divergence and returning a :class:`Trajectory` on ``t_out``. Every
    entry point (``simulate``, ``monte_carlo``) then takes it as ``integrator=``.
    """

    #: the integrator's name (:data:`METHODS`; ``result.method`` of :func:`ridelab.simulate`)
    name: ClassVar[str]
    #: fixed-step integrators keep realizations in lock-step (ensembles)
    fixed_step: ClassVar[bool] = False

    @abstractmethod
    def step(self, dt_out: float) -> float:
        """The step the integrator takes for outputs every ``dt_out`` s (adaptive: the road
        node spacing times two)."""

    def check_step(self, system, dt_out: float) -> None:
        """Raise when the road/output grid cannot resolve the fastest linearized mode."""
        lam = system.highest_rate()
        if lam <= 0:
            return
        f_max = lam / (2 * math.pi)
        dt_max = math.pi / lam
        if dt_out > dt_max:
            raise parameter_error(
                "dt",
                dt_out,
                f"too large for model {system.model.name!r}: its fastest linearized mode has "
                f"|λ| = {lam:.4g} 1/s (f = {f_max:.4g} Hz) and the output/road grid must sample "
                f"it (dt <= 1/(2 f_max) = {dt_max:.4g} s); use dt <= {dt_max:.3g} s (about "
                f"1/(20 f_max) = {1 / (20 * f_max):.2g} s for accuracy)",
            )

    def road_samples(self, system, excitation, dt_out: float, n_out: int, *, start: float):
        """Road elevation and rate on the node grid ``k·h``, ``h = step/2``."""
        h = 0.5 * self.step(dt_out)
        n_nodes = int(round(n_out * dt_out / h)) + 1
        t_nodes = h * np.arange(n_nodes)
        R, RD = sample_road(excitation, system, t_nodes, speed=system.speed, start=start)
        return h, R, RD

    @abstractmethod
    def run(
        self, system, excitation, t_out, initial_state=None, *, outputs=None, limit=1e3, start=0.0
    ) -> Trajectory:
        """Integrate ``system`` driven by ``excitation`` from ``initial_state`` (a state vector,
        a mapping by state name, or None for the static equilibrium) and return the
        :class:`Trajectory` on the uniform output grid ``t_out`` (s, from 0)."""


@dataclass(frozen=True)
class RK4(Integrator):
    """Compiled fixed-step classical RK4.

    Parameters
    ----------
    dt : float or None
        Step, s; None = the output interval. The output interval must be a whole number of
        steps.
    """

    dt: float | None = None
    name: ClassVar[str] = "rk4"
    fixed_step: ClassVar[bool] = True
    #: largest ``h·|λ|max`` accepted for the fixed-step RK4 (its stability boundary is 2.78
    #: on the negative real axis and 2.83 on the imaginary axis); every fixed-step RK4 of
    #: ridelab (simulate, monte_carlo, the periodic steady states) checks its step against it
    STABILITY: ClassVar[float] = 2.5

    def __post_init__(self) -> None:
        if self.dt is not None:
            V.real("RK4.dt", self.dt, "s", "positive")

    @classmethod
    def max_stable_step(cls, rate: float) -> float:
        """The largest stable RK4 step for a system whose fastest linearized mode has
        ``|λ|max = rate`` (1/s): ``STABILITY / rate`` s (infinite for ``rate <= 0``)."""
        return math.inf if rate <= 0 else cls.STABILITY / rate

    def step(self, dt_out: float) -> float:
        return dt_out if self.dt is None else float(self.dt)

    def save_every(self, dt_out: float) -> int:
        """Steps per output interval."""
        k = int(round(dt_out / self.step(dt_out)))
        if k < 1 or abs(k * self.step(dt_out) - dt_out) > 1e-9 * dt_out:
            raise parameter_error(
                "dt", dt_out, f"must be a whole number of RK4 steps of {self.dt!r} s"
            )
        return k

    def check_step(self, system, dt_out: float) -> None:
        lam = system.highest_rate()
        h = self.step(dt_out)
        dt_max = self.max_stable_step(lam)
        if h > dt_max:
            f_max = lam / (2 * math.pi)
            raise parameter_error(
                "dt",
                h,
                f"too large for model {system.model.name!r}: its fastest linearized mode has "
                f"|λ| = {lam:.4g} 1/s (f = {f_max:.4g} Hz) and fixed-step RK4 is unstable above "
                f"dt = {self.STABILITY}/|λ|max = {dt_max:.4g} s; use dt <= {dt_max:.3g} s "
                f"(about 1/(20 f_max) = {1 / (20 * f_max):.2g} s for accuracy)",
            )

    def run(self, system, excitation, t_out, initial_state=None, *, outputs=None, limit=1e3,
            start=0.0) -> Trajectory:  # fmt: skip
        dt_out, n_out = _output_interval(np.asarray(t_out, float))
        every = self.save_every(dt_out)
        x0 = system.initial_state(initial_state)
        n_steps = n_out * every
        h = 0.5 * self.step(dt_out)
        kw = dict(save_every=every, outputs=outputs, limit=limit)
        road = profile_road(excitation, system, n_steps * 2 * h, h, speed=system.speed,
                            start=start)  # fmt: skip
        if road is not None:  # the kernel reads the profiles itself
            status, k, X, Y, F, RO, xlast = system.kernel.rk4_profile(
                x0, 2 * h, n_steps, road, **kw
            )
        else:
            h, R, RD = self.road_samples(system, excitation, dt_out, n_out, start=start)
            status, k, X, Y, F, RO, xlast = system.kernel.rk4(x0, 2 * h, n_steps, R, RD, **kw)
        if status != 0:
            raise failure(system, status, (k + 1) * 2 * h, xlast, self.name, limit)
        return Trajectory(X, Y, F, RO, {"steps": n_steps, "rhs_evaluations": 4 * n_steps})


@dataclass(frozen=True)
class Dopri5(Integrator):
    """Compiled adaptive Dormand–Prince 5(4) whose steps end on every road node (the road is
    the cubic Hermite interpolant of node values and rates in between).

    Parameters
    ----------
    rtol, atol : float
        Relative (-) and absolute (state units) tolerances.
    max_steps : int
        Step budget; exceeding it raises :class:`~ridelab.errors.IntegrationError`.
    """

    rtol: float = 1e-8
    atol: float = 1e-10
    max_steps: int = 5_000_000
    name: ClassVar[str] = "dopri5"

    def __post_init__(self) -> None:
        V.real("Dopri5.rtol", self.rtol, "-", "positive")
        V.real("Dopri5.atol", self.atol, "state units", "positive")
        V.integer("Dopri5.max_steps", self.max_steps, 1)

    def step(self, dt_out: float) -> float:
        return dt_out

    def run(self, system, excitation, t_out, initial_state=None, *, outputs=None, limit=1e3,
            start=0.0) -> Trajectory:  # fmt: skip
        dt_out, n_out = _output_interval(np.asarray(t_out, float))
        h, R, RD = self.road_samples(system, excitation, dt_out, n_out, start=start)
        x0 = system.initial_state(initial_state)
        status, i, X, st = system.kernel.dopri5(
            x0, h, R.shape[0], 2, R, RD, rtol=self.rtol, atol=self.atol,
            max_steps=self.max_steps, limit=limit,
        )  # fmt: skip
        if status != 0:
            raise failure(system, status, i * h, X[min(i // 2, n_out)], self.name, limit)
        Y, F = system.kernel.signals(X, R, RD, 2, outputs=outputs)
        stats = {"steps": int(st[0]), "rejected": int(st[1]), "rhs_evaluations": int(st[2])}
        return Trajectory(X, Y, F, R[::2], stats)


@dataclass(frozen=True)
class Newmark(Integrator):
    """Compiled Newmark average acceleration (β = 1/4, γ = 1/2): second order, unconditionally
    stable, energy-conserving on linear undamped models; Newton iterations to ``tol``.

    Parameters
    ----------
    dt : float or None
        Step, s; None = the output interval.
    tol : float
        Relative Newton tolerance, -.
    max_iter : int
        Newton iterations per step.
    """

    dt: float | None = None
    tol: float = 1e-8
    max_iter: int = 50
    name: ClassVar[str] = "newmark"
    fixed_step: ClassVar[bool] = True

    def __post_init__(self) -> None:
        if self.dt is not None:
            V.real("Newmark.dt", self.dt, "s", "positive")
        V.real("Newmark.tol", self.tol, "-", "positive")
        V.integer("Newmark.max_iter", self.max_iter, 1)

    def step(self, dt_out: float) -> float:
        return dt_out if self.dt is None else float(self.dt)

    def run(self, system, excitation, t_out, initial_state=None, *, outputs=None, limit=1e3,
            start=0.0) -> Trajectory:  # fmt: skip
        dt_out, n_out = _output_interval(np.asarray(t_out, float))
        every = RK4(self.dt).save_every(dt_out)
        h, R, RD = self.road_samples(system, excitation, dt_out, n_out, start=start)
        x0 = system.initial_state(initial_state)
        n_steps = n_out * every
        status, k, X = system.kernel.newmark(
            x0, 2 * h, n_steps, R, RD, save_every=every, tol=self.tol,
            max_iter=self.max_iter, limit=limit,
        )  # fmt: skip
        if status != 0:
            raise failure(system, status, (k + 1) * 2 * h, X[min(k // every, n_out)],
                          self.name, limit)  # fmt: skip
        Y, F = system.kernel.signals(X, R, RD, 2 * every, outputs=outputs)
        return Trajectory(X, Y, F, R[:: 2 * every], {"steps": n_steps})


#: methods of ``scipy.integrate.solve_ivp``
SCIPY_METHODS = ("RK45", "DOP853", "RK23", "LSODA", "Radau", "BDF")


def hermite(R, RD, h, t):
    """Cubic Hermite interpolant of node values ``R`` and rates ``RD`` (spacing ``h``) at time
    ``t`` (s): ``(r, ṙ)``."""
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


def python_outputs(system, X, R, RD, outputs=None):
    """Outputs and element forces of states ``X`` from the elements' Python laws (no compiled
    code): ``(Y, F)``."""
    om = system.output_map(outputs)
    n = system.n_dof
    F, _ = system.forces(X, R, RD)
    xd = system.rhs(0.0, X, R, RD)
    sig = system.signals(dq=X[:, :n] - system.equilibrium.q, qd=X[:, n : 2 * n],
                         qdd=xd[:, n : 2 * n], df=F - system.static_force, r=R, rd=RD)  # fmt: skip
    return sig @ om.S.T + om.y0, F


@dataclass(frozen=True)
class ScipyIVP(Integrator):
    """``scipy.integrate.solve_ivp`` on the elements' Python force laws — the independent
    cross-check of the compiled integrators (slow).

    Parameters
    ----------
    method : {"RK45", "DOP853", "RK23", "LSODA", "Radau", "BDF"}
        solve_ivp method.
    rtol, atol : float
        Tolerances (-, state units).
    """

    method: str = "RK45"
    rtol: float = 1e-8
    atol: float = 1e-10

    def __post_init__(self) -> None:
        V.choice("ScipyIVP.method", self.method, SCIPY_METHODS)
        V.real("ScipyIVP.rtol", self.rtol, "-", "positive")
        V.real("ScipyIVP.atol", self.atol, "state units", "positive")

    @property
    def name(self) -> str:  # type: ignore[override]
        return f"scipy-{self.method}"

    def step(self, dt_out: float) -> float:
        return dt_out

    def run(self, system, excitation, t_out, initial_state=None, *, outputs=None, limit=1e3,
            start=0.0) -> Trajectory:  # fmt: skip
        from scipy.integrate import solve_ivp

        t_out = np.asarray(t_out, float)
        dt_out, n_out = _output_interval(t_out)
        h, R, RD = self.road_samples(system, excitation, dt_out, n_out, start=start)
        x0 = system.initial_state(initial_state)

        def fun(t, x):
            r, rd = hermite(R, RD, h, t)
            return system.rhs(t, x, r, rd)

        scale = system.state_scale

        def blowup(t, x):
            return (limit - np.max(np.abs(x) / scale)) if np.all(np.isfinite(x)) else -1.0

        blowup.terminal = True  # type: ignore[attr-defined]  # solve_ivp's event attribute
        sol = solve_ivp(
            fun, (0.0, float(t_out[-1])), x0, method=self.method, t_eval=t_out,
            rtol=self.rtol, atol=self.atol, events=blowup,
        )  # fmt: skip
        if sol.status == 1 or (sol.y.size and not np.all(np.isfinite(sol.y))):
            hit = sol.t_events[0].size > 0
            te = float(sol.t_events[0][0]) if hit else float(sol.t[-1])
            xe = sol.y_events[0][0] if hit else sol.y[:, -1]
            status = 1 if not np.all(np.isfinite(xe)) else 2
            raise failure(system, status, te, xe, self.name, limit)
        if not sol.success:
            raise IntegrationError(f"{self.name}: solve_ivp failed: {sol.message}")
        X = sol.y.T.copy()
        Rn, RDn = R[::2], RD[::2]
        Y, F = python_outputs(system, X, Rn, RDn, outputs)
        Y = np.ascontiguousarray(Y.T)
        stats = {"rhs_evaluations": int(sol.nfev), "jacobian_evaluations": int(sol.njev)}
        return Trajectory(X, Y, F, Rn, stats)


#: the names of the integrators (scenario files' ``method`` key, ``ridelab simulate --method``)
METHODS = ("rk4", "dopri5", "newmark", *(f"scipy-{m}" for m in SCIPY_METHODS))


def by_name(name: str, **options) -> Integrator:
    """The integrator that a scenario file or the command line names.

    Parameters
    ----------
    name : str
        One of :data:`METHODS`: ``"rk4"``, ``"dopri5"``, ``"newmark"`` or ``"scipy-<method>"``
        (a ``solve_ivp`` method).
    **options
        Fields of that class (``dt``, ``rtol``, ``atol``, ``max_steps``, ``tol``, ...).

    Examples
    --------
    >>> by_name("dopri5", rtol=1e-6)
    Dopri5(rtol=1e-06, atol=1e-10, max_steps=5000000)
    """
    V.choice("method", name, METHODS)
    if name.startswith("scipy-"):
        return ScipyIVP(name.split("-", 1)[1], **options)
    cls = {"rk4": RK4, "dopri5": Dopri5, "newmark": Newmark}[name]
    return cls(**options)


#: largest ``dt·|λ|max`` of the fixed-step RK4 (the bound :class:`RK4` owns)
RK4_STABILITY = RK4.STABILITY


#: the keywords that ``simulate``/``monte_carlo`` took beside ``integrator=`` (now its fields)
RETIRED = ("method", "rtol", "atol", "max_steps")


def _suggestion(kwargs: dict) -> str:
    """The ``integrator=rl.X(...)`` that replaces retired ``method``/``rtol``/``atol``/
    ``max_steps`` keywords."""
    method = kwargs.get("method", "dopri5" if "max_steps" in kwargs else None)
    tol = {k: kwargs[k] for k in ("rtol", "atol") if k in kwargs}
    if method is None:
        args = ", ".join(f"{k}={v!r}" for k, v in tol.items()) or "rtol=..., atol=..."
        return (f"integrator=rl.Dopri5({args}) or rl.ScipyIVP('RK45', {args}); "
                "rl.Newmark(tol=...)")  # fmt: skip
    if not isinstance(method, str) or method not in METHODS:
        return "one of rl.RK4(), rl.Dopri5(), rl.Newmark(), rl.ScipyIVP(...) as integrator="
    if method == "rk4":
        return "integrator=rl.RK4() (the default; rl.RK4(dt) for a step finer than dt)"
    if method == "newmark":
        return "integrator=rl.Newmark(" + (f"tol={kwargs['rtol']!r}" if "rtol" in kwargs
                                            else "dt=..., tol=...") + ")"  # fmt: skip
    if method.startswith("scipy-"):
        args = ", ".join([repr(method.split("-", 1)[1])] + [f"{k}={v!r}" for k, v in tol.items()])
        return f"integrator=rl.ScipyIVP({args})"
    fields = {**tol, **({"max_steps": kwargs["max_steps"]} if "max_steps" in kwargs else {})}
    args = ", ".join(f"{k}={v!r}" for k, v in fields.items()) or "rtol=..., atol=..."
    return f"integrator=rl.Dopri5({args})"


def reject_retired(function: str, kwargs: dict) -> None:
    """Raise for keywords an entry point no longer takes: the retired ``method=``, ``rtol=``,
    ``atol=``, ``max_steps=`` with the ``integrator=`` that replaces them
    (:class:`~ridelab.errors.ParameterTypeError`), and any other unknown keyword as Python
    would (``TypeError``)."""
    if not kwargs:
        return
    unknown = [k for k in kwargs if k not in RETIRED]
    if unknown:
        raise TypeError(f"{function}() got an unexpected keyword argument {unknown[0]!r}")
    given = ", ".join(f"{k}={v!r}" for k, v in kwargs.items())
    raise ParameterTypeError(
        f"{function}: {given} was removed: pass {_suggestion(kwargs)} (the integrator "
        "objects carry their own step and tolerances)"
    )


def as_integrator(integrator) -> Integrator:
    """``integrator`` checked (None: the default :class:`RK4`)."""
    if integrator is None:
        return RK4()
    if not isinstance(integrator, Integrator):
        hint = (f"; for the name {integrator!r} use ridelab.integrators.by_name({integrator!r})"
                if isinstance(integrator, str) else "")  # fmt: skip
        raise ParameterTypeError(
            f"integrator = {V.short(integrator)!r} ({type(integrator).__name__}): expected "
            f"rl.RK4, rl.Dopri5, rl.Newmark or rl.ScipyIVP{hint}"
        )
    return integrator
