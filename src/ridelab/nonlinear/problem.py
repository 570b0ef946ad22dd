"""The continuation problem: a one-parameter family of equations ``R(u, p) = 0`` whose
solutions are periodic orbits, the interface that the continuation engine
(:mod:`ridelab.nonlinear.engine`) follows and that :func:`~ridelab.harmonic_balance`,
:func:`~ridelab.nonlinear.shooting` and :func:`~ridelab.continuation` solve with the same damped
Newton method (:func:`newton`, :func:`solve_from`).

Two implementations: :class:`~ridelab.nonlinear.harmonic_balance.HBProblem` (the AFT
coefficients) and :class:`~ridelab.nonlinear.shooting.ShootingProblem` (the initial state).
The recipe for a new one is the docstring of :class:`ContinuationProblem` (and of
:class:`PeriodicProblem` for periodic orbits that can be seeded and switched at period
doublings).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import scipy.linalg as sla

from ridelab import validation as V
from ridelab.nonlinear.aft import Forcing, fourier_basis
from ridelab.nonlinear.forcing import period_samples

__all__ = [
    "ContinuationProblem",
    "PeriodicProblem",
    "NewtonProblem",
    "PointData",
    "newton",
    "solve_from",
    "check_orbit",
    "time_domain_coefficients",
    "DEFAULT_TOL",
    "TRANSIENT_PERIODS",
]

#: relative residual of a converged HB solution (‖R‖ / ‖ω D C‖)
DEFAULT_TOL = 1e-10
#: transient periods of a time-domain first guess
TRANSIENT_PERIODS = 300


@dataclass(frozen=True)
class PointData:
    """One solved periodic orbit (a continuation point or a single solve).

    Attributes
    ----------
    u : ndarray
        The method's unknowns (HB coefficients ravelled, or the shooting initial state).
    p : float
        Parameter value.
    x0 : ndarray, shape (n_x,)
        State at t = 0.
    coefficients : ndarray, shape (2H+1, n_x)
        State Fourier coefficients (``c₀, a₁, b₁, …``).
    output_coefficients : ndarray, shape (2H+1, n_out)
    t, states, output_values : ndarray
        Time samples over one orbit period.
    residual : float
        Relative residual of the method's equations.
    iterations : int
        Newton iterations.
    converged : bool
    floquet : ndarray of complex, shape (n_x,)
        Floquet multipliers from the kernel's monodromy matrix started at ``x0`` (empty when
        not computed).
    floquet_status : int
        Kernel status of that integration (0 ok).
    hill : ndarray of complex
        Multipliers of Hill's method (HB only, else empty).
    return_error : float
        ``‖x(T) − x0‖ / ‖x amplitude‖`` of the time-domain integration from ``x0``.
    disagreement : float
        Largest distance between matched Hill and Floquet multipliers (NaN if either is
        missing).
    coarse : bool
        ``floquet`` (and ``return_error``) come from the indicator's coarse monodromy
        (:func:`ridelab.nonlinear.stability.coarse_steps`, multipliers to ~1e-5): a point of
        ``ContinuationOptions(stability="changes")`` far from any change of stability.
    """

    u: np.ndarray
    p: float
    x0: np.ndarray
    coefficients: np.ndarray
    output_coefficients: np.ndarray
    t: np.ndarray
    states: np.ndarray
    output_values: np.ndarray
    residual: float
    iterations: int
    converged: bool
    floquet: np.ndarray
    floquet_status: int
    hill: np.ndarray
    return_error: float
    disagreement: float
    coarse: bool = False


class ContinuationProblem(ABC):
    """A one-parameter family of equations ``R(u, p) = 0`` in ``n`` unknowns ``u``: what the
    pseudo-arclength engine (:class:`ridelab.nonlinear.engine.Engine`) and the damped Newton
    method (:func:`newton`) need.

    The engine follows the solutions in scaled variables (every state by its oscillation
    amplitude, the parameter by the range), predicts along the tangent of
    ``[R_u R_p]``, corrects with Keller's bordered Newton method and analyses every accepted
    point through :meth:`point` (stability, the test functions of its bifurcations).

    Recipe for a new problem (a two-parameter curve, a quasi-periodic torus, a collocation
    discretization): subclass and provide

    ``n`` : int attribute
        The number of unknowns (set in ``__init__``).
    :meth:`residual` ``(u, p) -> (R, ok)``
        ``R`` flat, shape (n,); ``ok`` False when the right-hand side could not be evaluated
        (the engine then shortens the step; never return NaN silently).
    :meth:`linearize` ``(u, p) -> (R, R_u, ok)``
        The residual and its Jacobian, shape (n, n).
    :meth:`relative` ``(R, u, p) -> float``
        The convergence measure compared with the tolerance (dimensionless: the unbalanced
        fraction of the equations).
    :meth:`state_of` ``(u, p) -> ndarray (n_x,)``, :meth:`direction_scale` ``(du) -> ndarray
    (n_x,)``, :meth:`expand` ``(s) -> ndarray (n,)``
        The scaling: per-state oscillation amplitudes of a solution, per-state sizes of a
        change ``du``, and the per-unknown scale of per-state scales ``s``.
    :meth:`point` ``(u, p, iterations, converged, R_u=None, *, hill, stability) ->
    PointData``
        The analysed solution that the branch stores; its multipliers (``floquet``, else
        ``hill``) feed the bifurcation test functions
        (:mod:`ridelab.nonlinear.bifurcation`).

    and optionally :meth:`parameter_derivative` (default: central differences of
    :meth:`residual`). Everything else — predictor, corrector, step control, fold and branch
    point location, closed-loop detection — is the engine's and works for every problem.
    """

    #: the number of unknowns
    n: int

    @abstractmethod
    def residual(self, u, p) -> tuple[np.ndarray, bool]:
        """``(R, ok)``: the residual, flat, and whether it could be evaluated."""

    @abstractmethod
    def linearize(self, u, p) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(R, R_u, ok)``: the residual, its Jacobian (n, n) and whether both could be
        evaluated."""

    @abstractmethod
    def relative(self, R, u, p) -> float:
        """Relative residual, - (compared with the tolerance)."""

    @abstractmethod
    def state_of(self, u, p) -> np.ndarray:
        """Per-state oscillation amplitudes (n_x,) of the orbit, for scaling."""

    @abstractmethod
    def direction_scale(self, du) -> np.ndarray:
        """Per-state magnitudes (n_x,) of a change ``du`` of the unknowns."""

    @abstractmethod
    def expand(self, s) -> np.ndarray:
        """Per-unknown scale from per-state scales ``s`` (n_x,)."""

    @abstractmethod
    def point(self, u, p, iterations, converged, R_u=None, *, hill=True,
              stability=True) -> PointData:  # fmt: skip
        """The analysed orbit at a solution (Floquet and, for HB, Hill unless switched
        off)."""

    def parameter_derivative(self, u, p, R0=None) -> np.ndarray:
        """``∂R/∂p`` by central differences (step ``1e-6·max(|p|, 1e-3)``)."""
        h = 1e-6 * max(abs(p), 1e-3)
        rp, _ = self.residual(u, p + h)
        rm, _ = self.residual(u, p - h)
        return (rp - rm) / (2 * h)


class PeriodicProblem(ContinuationProblem):
    """A :class:`ContinuationProblem` whose solutions are periodic orbits of a forced system:
    what :func:`~ridelab.continuation`, :func:`~ridelab.nonlinear.switch_branch` and the
    single-orbit solvers add to the engine's needs.

    Recipe: the :class:`ContinuationProblem` methods, ``method`` (the name the results carry,
    e.g. ``"harmonic-balance"``), and

    :meth:`guess` ``(p) -> u``
        A first guess without any information (the static equilibrium).
    :meth:`from_coefficients` ``(C, p=None) -> u``, :meth:`from_orbit` ``(orbit) -> u``
        Unknowns from state Fourier coefficients of any number of harmonics (a time-domain
        run's DFT) and from a :class:`~ridelab.results.PeriodicOrbit` (a user's seed).
    :meth:`doubling_direction` ``(bifurcation, p) -> (u, φ)``
        At a period doubling of the half-period orbit: the orbit written over the doubled
        period and the direction of the new branch.

    Parameters
    ----------
    at : callable
        ``p -> Forcing``: the forced system at a parameter value.
    subharmonic : int
        Orbit period in forcing periods.
    outputs : tuple of str
        Outputs to record.
    floquet_steps : int or None
        RK4 steps per forcing period of the monodromy integration (None: automatic).
    """

    method: str

    def __init__(self, at: Callable[[float], Forcing], subharmonic: int, outputs,
                 floquet_steps: int | None) -> None:  # fmt: skip
        self.at = at
        self.k = subharmonic
        self.outputs = outputs
        self.floquet_steps = floquet_steps

    @abstractmethod
    def guess(self, p) -> np.ndarray:
        """A first guess at ``p`` (the static equilibrium)."""

    @abstractmethod
    def from_coefficients(self, C, p=None) -> np.ndarray:
        """Unknowns from state Fourier coefficients."""

    @abstractmethod
    def from_orbit(self, orbit) -> np.ndarray:
        """Unknowns from a PeriodicOrbit."""

    @abstractmethod
    def doubling_direction(self, bifurcation, p):
        """``(u, φ)`` at a period doubling of the half-period orbit."""


# --- Newton ---------------------------------------------------------------------------------
class NewtonProblem(Protocol):
    """What :func:`newton` reads of a problem (a :class:`ContinuationProblem` has it): the
    residual, its Jacobian and the scaled residual norm."""

    def residual(self, u, p) -> tuple[np.ndarray, bool]: ...

    def linearize(self, u, p) -> tuple[np.ndarray, np.ndarray, bool]: ...

    def relative(self, R, u, p) -> float: ...


def newton(problem: NewtonProblem, u0, p, *, tol=DEFAULT_TOL, max_iter=30, history=None):
    """Damped Newton on ``R(u, p) = 0`` at fixed ``p``: ``(u, residual, iterations,
    converged, R_u)``.

    The step is the Newton step ``Δu = −R_u⁻¹ R`` with the problem's exact Jacobian (HB: the
    AFT Galerkin matrix of the elements' tangents). A damping ``λ`` (1, ½, …, ten halvings)
    is accepted when the scaled residual (:meth:`ContinuationProblem.relative`) falls, or
    when the natural monotonicity test holds (Deuflhard's NLEQ: the simplified correction
    ``Δū = −R_u⁻¹ R(u + λΔu)``, from the same factorization, satisfies
    ``‖Δū‖ <= (1 − λ/4)‖Δu‖``). The second test lets the full step through where the
    residual first grows on the way to the root (a neighbouring orbit of a strongly
    nonlinear branch: a residual-only test cut those steps to a quarter and Newton crawled
    for 25 iterations instead of converging in 5). Near the root the full step is taken,
    so the convergence is quadratic. ``history`` (a list, optional) receives the scaled
    residual of every iterate, the first guess's included."""
    u = np.array(u0, float)
    R, Ju, ok = problem.linearize(u, p)
    r = problem.relative(R, u, p) if ok else np.inf
    if history is not None:
        history.append(float(r))
    for it in range(max_iter + 1):
        if r <= tol:
            return u, r, it, True, Ju
        if it == max_iter or not np.isfinite(r):
            break
        try:
            lu = sla.lu_factor(Ju, check_finite=True)
            du = -sla.lu_solve(lu, R)
        except (np.linalg.LinAlgError, ValueError):
            break
        if not np.all(np.isfinite(du)):
            break
        ndu = float(np.linalg.norm(du))
        lam, accepted = 1.0, False
        for _ in range(10):
            un = u + lam * du
            Rn, okn = problem.residual(un, p)
            rn = problem.relative(Rn, un, p) if okn else np.inf
            if np.isfinite(rn) and (rn < r or rn <= tol):
                accepted = True
                break
            if np.isfinite(rn):
                nbar = float(np.linalg.norm(sla.lu_solve(lu, Rn)))
                if nbar <= (1.0 - 0.25 * lam) * ndu:
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            break
        u = un
        R, Ju, ok = problem.linearize(u, p)
        r = problem.relative(R, u, p) if ok else np.inf
        if history is not None:
            history.append(float(r))
    return u, r, it, False, Ju


def solve_from(problem: ContinuationProblem, starts, p, *, tol, max_iter):
    """Newton from each labelled first guess ``(label, make)`` in turn (``make()`` returns the
    unknowns, or None when its time-domain run diverged) until one converges: ``(best,
    tried)`` with ``best = (u, residual, iterations, converged, R_u)`` the converged or the
    least-residual result (None if no guess could be made) and ``tried`` the failures."""
    tried, best = [], None
    for label, make in starts:
        u0 = make()
        if u0 is None:
            tried.append(f"{label}: the time-domain run diverged")
            continue
        res = newton(problem, u0, p, tol=tol, max_iter=max_iter)
        if best is None or res[3] or res[1] < best[1]:
            best = res
        if res[3]:
            break
        tried.append(f"{label}: residual {res[1]:.3g} after {res[2]} iterations")
    return best, tried


def check_orbit(name: str, orbit):
    """``orbit`` if it is a :class:`~ridelab.results.PeriodicOrbit` (a first guess)."""
    from ridelab.errors import ParameterTypeError
    from ridelab.results.orbit import PeriodicOrbit

    if not isinstance(orbit, PeriodicOrbit):
        raise ParameterTypeError(
            f"{name} = {V.short(orbit)!r} ({type(orbit).__name__}): expected a PeriodicOrbit "
            "(e.g. branch.orbit(i) or an rl.harmonic_balance result)"
        )
    return orbit


def time_domain_coefficients(forcing: Forcing, x0, subharmonic, H, *, periods, steps=None):
    """Fourier coefficients (2H+1, n_x) of the last ``subharmonic`` forcing periods of an RK4
    run of ``periods`` transient periods from ``x0`` (a first guess), and the kernel status."""
    from ridelab.nonlinear.stability import default_steps

    s = forcing.system
    steps = default_steps(s, forcing.frequency_hz) if steps is None else steps
    R, RD, L = period_samples(s, forcing.excitation, forcing.frequency_hz, steps)
    st, _, _, X, _, _, _ = s.kernel.periodic(
        x0, periods + subharmonic, steps, 1.0 / forcing.frequency_hz, R, RD, L,
        record_from=periods,
    )  # fmt: skip
    if st != 0:
        return None, st
    b = fourier_basis(H, X.shape[0])
    return b.P @ X, 0
