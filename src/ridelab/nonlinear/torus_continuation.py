"""Continuation of quasi-periodic tori over a parameter (:func:`continue_torus`): the invariant
torus of two-frequency harmonic balance (:mod:`ridelab.nonlinear.quasi_periodic`) followed by
the public pseudo-arclength engine (:class:`ridelab.nonlinear.engine.Engine`).

The torus equations of :class:`~ridelab.nonlinear.quasi_periodic.TorusProblem` — the
Galerkin residual of the AFT on the ``N₁ × N₂`` torus grid and the phase condition
``b_{(0,1), phase state} = 0`` in the unknowns ``u = [C.ravel(), ω₂]`` — are a
:class:`~ridelab.nonlinear.problem.ContinuationProblem` in the parameter ``p``
(:class:`TorusContinuationProblem`): the forcing frequency, the road amplitude, the speed or
any model parameter path (``at(p)`` of :class:`ridelab.nonlinear.continuation.Family`). The
engine's tangent predictor, Keller corrector, step control and fold location work unchanged;
a torus has no Floquet multipliers, so of its bifurcations only folds of tori (the parameter
component of the tangent changes sign) and branch points (the determinant of the augmented
Jacobian changes sign) are detected.

Where the torus ends
--------------------
At a Neimark–Sacker point of the periodic branch the torus shrinks onto the periodic orbit:
its self-excited lines (``k₂ ≠ 0``) vanish like ``sqrt(|p − p_NS|)``, ``∂R/∂ω₂ = D₂C`` goes to
zero with them and the Jacobian becomes singular (the periodic orbit solves the equations
for every ``ω₂``). The branch is cut at the first point whose self-excited fraction (the RMS
of the ``k₂ ≠ 0`` lines over the RMS of every line, the largest over the states) falls below
``collapse`` and the termination says so (``"collapsed"``, with the parameter value); there
``f₂ → θ·f₁/(2π)`` modulo ``f₁``, ``θ`` the angle of the critical Floquet multiplier. Every
other stop of the engine (``"step size underflow"`` with the unconverged last iterate kept and
flagged, ``"left the range"``, ``"closed loop"``, ``"max points"``) is reported the same way in
:attr:`~ridelab.results.torus_branch.TorusBranch.message`.

Starts
------
From a :class:`~ridelab.results.quasi_periodic.QuasiPeriodicOrbit` (its model, excitation,
harmonics and grid), or from a Neimark–Sacker :class:`~ridelab.results.orbit.Bifurcation` of a
period-1 harmonic-balance branch, in two ways:

- by default a branch switch at the point itself: the periodic orbit solves the torus
  equations there for every ``ω₂``; linearized about it the lines ``|k₂| = 1`` decouple into
  Hill's eigenproblem ``(ω₁D₁ − P J G) v = −ω₂ D₂ v``, whose real eigenvalue is the torus's
  ``ω₂`` at birth and whose eigenvector its direction; the engine starts there with that
  tangent (works for supercritical and subcritical points; the branch goes to the side where
  the torus exists, and says so when that is not towards ``stop``);
- with ``offset``: :func:`~ridelab.nonlinear.quasi_periodic` solved at ``p_NS ± offset``
  towards ``stop`` from a time-domain first guess started at the bifurcation's state (the
  torus must be attracting there: a supercritical point).

Stability along the branch (``stability=True``):
:func:`ridelab.nonlinear.torus_stability.torus_stability` at every point.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ridelab import validation as V
from ridelab.errors import ConvergenceError, ParameterError, ParameterTypeError
from ridelab.nonlinear.continuation import Family
from ridelab.nonlinear.engine import Engine
from ridelab.nonlinear.hb_options import StepControl
from ridelab.nonlinear.problem import ContinuationProblem, PointData
from ridelab.nonlinear.quasi_periodic import TorusProblem, _self_excited_fraction
from ridelab.nonlinear.torus import TorusAFT, TorusBasis, torus_basis
from ridelab.options import options_of
from ridelab.progress import Progress, reporter
from ridelab.threads import with_one_blas_thread

__all__ = ["continue_torus", "TorusContinuationProblem", "BranchContext", "orbit_at",
           "DEFAULT_COLLAPSE"]

#: self-excited fraction below which a torus has collapsed onto the periodic orbit
DEFAULT_COLLAPSE = 1e-3

_EMPTY = np.empty(0)
_EMPTY_C = np.empty(0, complex)


class TorusContinuationProblem(ContinuationProblem):
    """The torus equations of :class:`~ridelab.nonlinear.quasi_periodic.TorusProblem` as a
    one-parameter family ``R(u, p) = 0`` for the continuation engine (module docstring).

    Parameters
    ----------
    at : callable
        ``p -> Forcing``: the forced system at a parameter value.
    basis : TorusBasis
        Wave vectors and torus grid.
    phase_state : int
        The state whose ``(0, 1)`` sine coefficient is held at zero.
    p0 : float
        A parameter value (the start), for the number of states.
    omega2_scale : float
        Scale of the unknown ``ω₂`` in the engine's variables, rad/s (> 0).
    """

    def __init__(self, at, basis: TorusBasis, phase_state: int, p0: float,
                 omega2_scale: float) -> None:  # fmt: skip
        self.at = at
        self.basis = basis
        self.phase_state = int(phase_state)
        self.nx = at(p0).system.n_x
        self.n = basis.m * self.nx + 1
        self.omega2_scale = float(omega2_scale)
        self._cache: OrderedDict[float, TorusProblem] = OrderedDict()

    def problem(self, p) -> TorusProblem:
        """The fixed-parameter :class:`TorusProblem` at ``p`` (the last 8 cached)."""
        p = float(p)
        tp = self._cache.get(p)
        if tp is None:
            tp = TorusProblem(TorusAFT(self.at(p), self.basis), self.phase_state)
            self._cache[p] = tp
            if len(self._cache) > 8:
                self._cache.popitem(last=False)
        return tp

    def residual(self, u, p):
        return self.problem(p).residual(u)

    def linearize(self, u, p):
        return self.problem(p).linearize(u)

    def relative(self, R, u, p) -> float:
        return self.problem(p).relative(R, u)

    def split(self, u) -> tuple[np.ndarray, float]:
        """``(C, ω₂)`` of the unknowns (C shape (m, n_x), ω₂ rad/s)."""
        u = np.asarray(u, float)
        return u[:-1].reshape(self.basis.m, self.nx), float(u[-1])

    def state_of(self, u, p) -> np.ndarray:
        C, _ = self.split(u)
        return np.sqrt(np.sum(C[1:] ** 2, axis=0))

    def direction_scale(self, du) -> np.ndarray:
        return self.state_of(du, None)

    def expand(self, s) -> np.ndarray:
        return np.concatenate([np.tile(np.asarray(s, float), self.basis.m),
                               [self.omega2_scale]])  # fmt: skip

    def point(self, u, p, iterations, converged, R_u=None, *, hill=True,
              stability=True) -> PointData:  # fmt: skip
        """The point the engine stores: the coefficients and the state at ``θ = (0, 0)``; no
        multipliers (the torus has none; :func:`torus_stability` is separate)."""
        C, _ = self.split(u)
        R, ok = self.residual(u, p)
        r = self.relative(R, u, p) if ok else float("inf")
        x0 = self.basis.synthesis(np.zeros(1), np.zeros(1))[0] @ C
        return PointData(u=np.asarray(u, float).copy(), p=float(p), x0=x0, coefficients=C.copy(),
                         output_coefficients=_EMPTY, t=_EMPTY, states=_EMPTY,
                         output_values=_EMPTY, residual=float(r), iterations=int(iterations),
                         converged=bool(converged), floquet=_EMPTY_C, floquet_status=0,
                         hill=_EMPTY_C, return_error=float("nan"),
                         disagreement=float("nan"))  # fmt: skip


# --- starts -----------------------------------------------------------------------------------
def _orbit_start(orbit, parameter, model):
    """``(context, family, p0)`` of a start from a QuasiPeriodicOrbit."""
    ctx = getattr(orbit, "context", None)
    if model is None:
        if ctx is None:
            raise ParameterTypeError(
                "continue_torus: the QuasiPeriodicOrbit carries no model (it was not made by "
                "rl.nonlinear.quasi_periodic in this session); pass model=…"
            )
        model = ctx.model
    if ctx is None:
        raise ParameterTypeError(
            "continue_torus: the QuasiPeriodicOrbit carries no excitation context; solve it "
            "with rl.nonlinear.quasi_periodic"
        )
    fam = Family(model, parameter, ctx.speed, ctx.excitation, orbit.frequencies_hz[0])
    if fam.kind == "frequency":
        p0 = orbit.frequencies_hz[0]
    elif fam.kind == "amplitude":
        p0 = float(ctx.excitation.amplitude)
    elif fam.kind == "speed":
        p0 = float(ctx.speed)
    else:
        p0 = float(model.get(parameter))
    return ctx, fam, float(p0)


def _ns_start(point, stop, offset, harmonics, options):
    """The torus solved at ``p_NS ± offset`` (towards ``stop``) from a Neimark–Sacker point
    of a harmonic-balance branch: ``(orbit, family, p_start)``."""
    from ridelab.nonlinear.quasi_periodic import quasi_periodic

    if point.kind != "neimark-sacker":
        raise ParameterError(
            f"point = {point!r}: a torus is born at a Neimark–Sacker point, not at a "
            f"{point.kind!r} point (pick one of branch.bifurcations with kind "
            "'neimark-sacker')"
        )
    branch = getattr(point, "branch", None)
    ctx = getattr(branch, "context", None)
    if ctx is None:
        raise ParameterError(
            f"point = {point!r}: it knows no branch (it was not located by rl.continuation)"
        )
    fam: Family = ctx.family
    sgn = 1.0 if stop > point.value else -1.0
    p_s = float(point.value + sgn * offset)
    f = fam.at(p_s)
    try:
        qp = quasi_periodic(fam.model, f.frequency_hz, excitation=f.excitation,
                            speed=f.system.speed, harmonics=harmonics,
                            initial_state=np.asarray(point.state, float), options=options)
    except ConvergenceError as err:  # fmt: skip
        raise ConvergenceError(
            f"continue_torus: no torus was found at {fam.parameter} = {p_s!r} (the "
            f"Neimark–Sacker point {point.value!r} {'+' if sgn > 0 else '-'} offset "
            f"{offset!r}): {err}. A subcritical point's torus is unstable and lies on the "
            "other side; try the other direction, another offset, or start from a "
            "rl.nonlinear.quasi_periodic orbit"
        ) from None
    return qp, fam, p_s


def _ns_switch(point, harmonics, n_time, truncation):
    """The branch switch at a Neimark–Sacker point: ``(u0, tangent, family, phase_state)``.

    At the point the periodic orbit ``C₀`` (its lines ``(k₁, 0)``) solves the torus
    equations for every ``ω₂``; linearized there, the lines with ``|k₂| = 1`` decouple and
    ``(ω₁D₁ − P J G) v = −ω₂ D₂ v`` is Hill's eigenproblem of the orbit on that subspace (``J``
    depends on ``θ₁`` only). Its real eigenvalue ``ω₂`` (the neutral pair: ``e^{2πiω₂/ω₁}``
    the critical multiplier; of the copies ``ω₂ + k ω₁`` the one whose eigenvector is most in
    the ``(0, ±1)`` lines) and eigenvector
    ``v`` are the torus born there: ``u0 = [C₀, ω₂]`` and the engine's first tangent along
    ``v`` (turned in ``θ₂`` to satisfy the phase condition)."""
    branch = getattr(point, "branch", None)
    ctx = getattr(branch, "context", None)
    if ctx is None:
        raise ParameterError(
            f"point = {point!r}: it knows no branch (it was not located by rl.continuation)"
        )
    if ctx.subharmonic != 1:
        raise ParameterError(
            f"point = {point!r}: the torus of a period-{ctx.subharmonic} orbit is not "
            "supported (only period-1 branches)"
        )
    fam: Family = ctx.family
    from ridelab.nonlinear.torus import check_torus_harmonics

    H, N = check_torus_harmonics(harmonics, n_time)
    basis = torus_basis(H, N, truncation)
    Cp = np.asarray(point.coefficients, float)
    nx = Cp.shape[1]
    C0 = np.zeros((basis.m, nx))
    C0[0] = Cp[0]
    for h in range(1, min(H[0], (Cp.shape[0] - 1) // 2) + 1):
        j = basis.index_of(h, 0)
        C0[2 * j - 1], C0[2 * j] = Cp[2 * h - 1], Cp[2 * h]
    aft = TorusAFT(fam.at(point.value), basis)
    C0, Ju = _periodic_in(aft, C0)
    rows = np.flatnonzero(np.abs(basis.k[:, 1]) == 1)
    sub = np.concatenate([[2 * j - 1, 2 * j] for j in rows])
    idx = (sub[:, None] * nx + np.arange(nx)).ravel()
    A = Ju[np.ix_(idx, idx)]
    Bm = np.kron(basis.D2, np.eye(nx))[np.ix_(idx, idx)]
    lam, vec = np.linalg.eig(-np.linalg.solve(Bm, A))
    j01 = basis.index_of(0, 1)
    at01 = np.isin(sub, [2 * j01 - 1, 2 * j01]).repeat(nx)
    # copies of the critical pair: e^{2πi ω₂/ω₁} is the multiplier (or its conjugate)
    crit = complex(point.critical)
    rot = np.exp(2j * np.pi * lam.real / aft.omega1)
    miss = np.minimum(np.abs(np.angle(rot / crit)), np.abs(np.angle(rot * crit)))
    pos = (lam.real > 0) & (np.abs(lam.imag) < 0.05 * aft.omega1)
    best = miss[pos].min() if pos.any() else np.inf
    cand = np.flatnonzero(pos & (miss <= max(2 * best, 1e-3)))
    if cand.size == 0:  # pragma: no cover - the point has a neutral pair by construction
        raise ConvergenceError(f"continue_torus: no neutral pair at the point {point!r}")
    # spurious eigenvalues of the truncated problem live at the edge |k₁| = H₁: skip those
    kk = np.abs(basis.k[sub // 2 + sub % 2, 0]).repeat(nx)
    edge = kk == H[0]
    norm = np.linalg.norm(vec, axis=0)
    fine = [i for i in cand if np.linalg.norm(vec[edge, i]) <= 0.1 * norm[i]]
    cand = np.array(fine if fine else cand)
    share = [np.linalg.norm(vec[at01, i]) / norm[i] for i in cand]
    i = int(cand[int(np.argmax(share))])
    v = vec[:, i]
    v = (v * np.exp(-1j * np.angle(v[np.argmax(np.abs(v))]))).real
    dC = np.zeros((basis.m, nx))
    dC.ravel()[idx] = v
    ps = int(np.argmax(np.hypot(dC[2 * j01 - 1], dC[2 * j01])))
    dC = basis.shift_theta2(dC, -np.angle(dC[2 * j01 - 1, ps] - 1j * dC[2 * j01, ps]))
    u0 = np.append(C0.ravel(), float(lam[i].real))
    return u0, np.append(dC.ravel(), 0.0), fam, ps, basis


def _periodic_in(aft: TorusAFT, C0, tol: float = 1e-11, max_iter: int = 20):
    """The periodic orbit solved in the torus basis (its ``(k₁, 0)`` lines, Newton on that
    decoupled block): ``(C₀, Ju)`` with ``Ju`` the full Jacobian there (at ``ω₂ = 0``)."""
    nx = C0.shape[1]
    rows = np.flatnonzero(aft.basis.k[:, 1] == 0)
    sub = np.unique(np.concatenate([[0], *[[2 * j - 1, 2 * j] for j in rows[1:]]]))
    idx = (sub[:, None] * nx + np.arange(nx)).ravel()
    C = C0.copy()
    for _ in range(max_iter):
        R, Ju, _, ok = aft.linearize(C, 0.0)
        r = float(np.linalg.norm(R)) / aft.scale(C, 0.0)
        if not ok or r <= tol:
            break
        C.ravel()[idx] -= np.linalg.solve(Ju[np.ix_(idx, idx)], R.ravel()[idx])
    if not ok or r > tol:
        raise ConvergenceError(
            f"continue_torus: the periodic orbit at the Neimark–Sacker point did not solve in "
            f"the torus basis H = {aft.basis.H} (relative residual {r:.3g}); try more "
            "harmonics"
        )
    return C, Ju


def _check_range(start, stop, family: Family):
    stop = V.real("stop", stop, family.unit)
    if start == stop:
        raise ParameterError(
            f"stop = {stop!r}: must differ from start = {start!r} (the continuation range of "
            f"{family.parameter!r} is empty)"
        )
    if family.kind == "frequency" and stop <= 0:
        raise ParameterError(f"stop = {stop!r}: frequencies must be > 0 Hz")
    if family.kind == "speed" and stop < 0:
        raise ParameterError(f"stop = {stop!r}: speeds must be >= 0 m/s")
    return stop


# --- the entry point --------------------------------------------------------------------------
@with_one_blas_thread
def continue_torus(start, stop: float, *, parameter: str = "excitation.frequency_hz",
                   model=None, harmonics=None, offset: float | None = None,
                   step: StepControl | dict | None = None, collapse: float = DEFAULT_COLLAPSE,
                   stability: bool = False, stability_options=None, options=None,
                   progress: Progress = None):  # fmt: skip
    """Continue a quasi-periodic torus over a parameter (module docstring).

    Parameters
    ----------
    start : QuasiPeriodicOrbit or Bifurcation
        A solved torus (:func:`~ridelab.nonlinear.quasi_periodic`; the branch starts at its
        parameter value), or a Neimark–Sacker point of a harmonic-balance branch
        (:func:`~ridelab.continuation`, period 1; the branch starts at the point by a branch
        switch, or ``offset`` from it towards ``stop``, in the branch's parameter).
    stop : float
        Where to stop, in the parameter's unit (Hz, m or N, m/s, or the model parameter's).
    parameter : str
        ``"excitation.frequency_hz"`` (Hz, default), ``"excitation.amplitude"`` (m or N),
        ``"speed"`` (m/s) or a model path ``"element.parameter"``; from a bifurcation it is
        the branch's own parameter (this argument is then ignored).
    model : VehicleModel, optional
        The model of a ``QuasiPeriodicOrbit`` start (default the one it was solved for).
    harmonics : pair of int, optional
        ``(H₁, H₂)`` of a bifurcation start (default ``(4, 4)``; ``H₁`` at most the branch's
        harmonics).
    offset : float, optional
        Start a bifurcation start this far from the point (the parameter's unit: Hz, m or
        N, m/s; > 0) by a time-domain first guess instead of the branch switch at the point
        (default).
    step : StepControl or dict, optional
        Step control of the engine (its ``tol`` the torus residual).
    collapse : float
        Self-excited fraction below which the torus has collapsed onto the periodic orbit
        (the branch is cut there), - (0 < collapse < 1).
    stability : bool
        Compute :func:`~ridelab.nonlinear.torus_stability` at every point.
    stability_options : dict, optional
        Keywords of :func:`~ridelab.nonlinear.torus_stability` (``periods``, …).
    options : QuasiPeriodicOptions or dict, optional
        Torus settings of a bifurcation start (grid, truncation, first-guess run).
    progress : None, bool or callable
        :mod:`ridelab.progress` (``done``: the parameter distance from the start).

    Returns
    -------
    TorusBranch
        Parameter values, ``f₂`` and the amplitudes along the branch, residual and defect per
        point, folds of tori, ``termination`` and ``message`` (where and why it stopped).

    Raises
    ------
    ParameterTypeError
        ``start`` neither a QuasiPeriodicOrbit nor a Bifurcation.
    ParameterError
        A bifurcation that is not a Neimark–Sacker point, ``stop`` equal to the start, bad
        harmonics or ``collapse``.
    ConvergenceError
        No torus found next to the Neimark–Sacker point.
    """
    from ridelab.results.orbit import Bifurcation
    from ridelab.results.quasi_periodic import QuasiPeriodicOrbit

    collapse = V.real("collapse", collapse)
    if not 0 < collapse < 1:
        raise ParameterError(f"collapse = {collapse!r}: must lie in (0, 1) (a fraction, -)")
    if isinstance(start, Bifurcation):
        stop = V.real("stop", stop)
        if stop == start.value:
            raise ParameterError(
                f"stop = {stop!r}: must differ from the Neimark–Sacker point's value "
                f"{start.value!r} (the continuation range is empty)"
            )
        hh = (4, 4) if harmonics is None else harmonics
        if offset is None:
            return _from_switch(start, stop, hh, options, step, collapse,
                                stability_options if stability else None, progress)
        off = V.real("offset", offset, rule="positive")
        qp, fam, p0 = _ns_start(start, stop, off, hh, options)
    elif isinstance(start, QuasiPeriodicOrbit):
        qp = start
        _, fam, p0 = _orbit_start(start, parameter, model)
    else:
        raise ParameterTypeError(
            f"start = {V.short(start)!r} ({type(start).__name__}): expected a "
            "QuasiPeriodicOrbit (rl.nonlinear.quasi_periodic) or a Neimark–Sacker Bifurcation "
            "of a branch (rl.continuation)"
        )
    stop = _check_range(p0, stop, fam)
    step = options_of(StepControl, step, name="step")
    basis = torus_basis(qp.harmonics, qp.n_time, qp.truncation)
    w2 = 2 * np.pi * qp.frequencies_hz[1]
    pb = TorusContinuationProblem(fam.at, basis, qp.phase_state, p0,
                                  omega2_scale=2 * np.pi * abs(stop - p0))  # fmt: skip
    u0 = np.append(np.asarray(qp.coefficients, float).ravel(), w2)
    eng = Engine(pb, abs(stop - p0), step, "extended")
    lo, hi = min(p0, stop), max(p0, stop)
    with reporter(progress, "continue_torus", total=hi - lo, unit=fam.unit) as report:
        pts, bifs, term = eng.run(u0, p0, stop, first_iterations=qp.iterations, lo=lo, hi=hi,
                                  positive=fam.kind == "frequency", report=report,
                                  label=fam.parameter)  # fmt: skip
    return _branch(pb, fam, qp, pts, bifs, term, collapse, stop,
                   stability_options if stability else None)  # fmt: skip


def _from_switch(point, stop, harmonics, options, step, collapse, stab_opts, progress):
    """:func:`continue_torus` from a Neimark–Sacker point by the branch switch of
    :func:`_ns_switch`."""
    from ridelab.nonlinear.quasi_periodic import QuasiPeriodicOptions

    if point.kind != "neimark-sacker":
        _ns_start(point, stop, 0.0, harmonics, options)  # raises the kind error
    opts = options_of(QuasiPeriodicOptions, options, name="options")
    u0, tan, fam, ps, basis = _ns_switch(point, harmonics, opts.n_time, opts.truncation)
    p0 = float(point.value)
    stop = _check_range(p0, stop, fam)
    step = options_of(StepControl, step, name="step")
    pb = TorusContinuationProblem(fam.at, basis, ps, p0, omega2_scale=2 * np.pi * abs(stop - p0))
    eng = Engine(pb, abs(stop - p0), step, "extended")
    eng.set_scales(pb.state_of(u0, p0))
    t = tan / eng.su
    t = np.append(t[:-1], [0.0, 0.0])  # no ω₂ or parameter component: along the amplitude
    t = t / np.linalg.norm(t)
    lo, hi = min(p0, stop), max(p0, stop)
    with reporter(progress, "continue_torus", total=hi - lo, unit=fam.unit) as report, \
            warnings.catch_warnings():  # fmt: skip
        # the start is on the periodic orbit, where the torus Jacobian is singular (ω₂ free)
        warnings.simplefilter("ignore", sla.LinAlgWarning)
        pts, bifs, term = eng.run(u0, p0, stop, lo=lo, hi=hi, positive=fam.kind == "frequency",
                                  report=report, label=fam.parameter, skip_first_bp=True,
                                  tangent=t)  # fmt: skip
    qp = _Seed(harmonics=basis.H, n_time=basis.N, truncation=basis.truncation,
               outputs=tuple(fam.at(p0).system.outputs(None)),
               excitation=fam.at(p0).excitation.describe())  # fmt: skip
    tb = _branch(pb, fam, qp, pts, bifs, term, collapse, stop, stab_opts)
    if tb.termination == "left the range" and (tb.values[-1] - p0) * (stop - p0) < 0:
        side = "below" if tb.values[-1] < p0 else "above"
        tb = dataclasses.replace(tb, message=(
            f"stopped at {fam.parameter} = {tb.values[-1]:.8g}: the torus born at the "
            f"Neimark–Sacker point {p0:.10g} exists {side} it, not towards stop = {stop!r} "
            "(continue towards the other side)"))  # fmt: skip
    return tb


@dataclass(frozen=True)
class _Seed:
    """What :func:`_branch` reads of the start torus when the branch starts at a point."""

    harmonics: tuple[int, int]
    n_time: tuple[int, int]
    truncation: str
    outputs: tuple[str, ...]
    excitation: str
    frequencies_hz: tuple[float, float] = (float("nan"), float("nan"))


def _branch(pb: TorusContinuationProblem, fam: Family, qp, pts, bifs, term, collapse, stop,
            stab_opts):  # fmt: skip
    """The :class:`~ridelab.results.torus_branch.TorusBranch` of the engine's points: cut at
    a collapse, each point's defect, amplitudes and (optionally) stability."""
    from ridelab.results.torus_branch import TorusBranch

    data = [p.data for p in pts]
    frac = np.array([_self_excited_fraction(pb.basis, d.coefficients) for d in data])
    data, frac, bifs, term, where = _cut(pb, data, frac, bifs, term, collapse)
    names = tuple(qp.outputs)
    P = np.array([d.p for d in data])
    rows = [_analyse(pb, d, names) for d in data]
    stab = None
    if stab_opts is not None:
        stab = [_stability_at(pb, fam, qp, d, stab_opts) if d.converged else None
                for d in data]  # fmt: skip
    folds = tuple(_fold(pb, b) for b in bifs)
    system = fam.at(P[0] if P.size else qp.frequencies_hz[0]).system
    om = system.output_map(names)
    return TorusBranch(
        parameter=fam.parameter, parameter_unit=fam.unit, values=P,
        frequency_hz=np.array([pb.at(p).frequency_hz for p in P]),
        second_frequency_hz=np.array([r["f2"] for r in rows]),
        self_excited_fraction=frac,
        equivalent_rms={n: np.array([r["rms"][i] for r in rows]) for i, n in enumerate(names)},
        peak={n: np.array([r["peak"][i] for r in rows]) for i, n in enumerate(names)},
        residual=np.array([d.residual for d in data]),
        defect=np.array([r["defect"] for r in rows]),
        converged=np.array([d.converged for d in data]), outputs=names,
        units={o: om.units[o] for o in names}, state_names=system.state_names,
        coefficients=np.stack([d.coefficients for d in data]) if data else np.empty((0,)),
        harmonics=qp.harmonics, n_time=qp.n_time, truncation=qp.truncation,
        wave_numbers=pb.basis.k, phase_state=pb.phase_state, folds=folds,
        termination=term, message=_message(fam, data, term, where, stop),
        stability=None if stab is None else tuple(stab),
        model_name=fam.model.name, speed=float(system.speed), excitation=qp.excitation,
        context=BranchContext(pb, fam, names),
    )  # fmt: skip


def _cut(pb: TorusContinuationProblem, data, frac, bifs, term, collapse):
    """The branch up to where the torus ends on the periodic orbit: ``(data, frac, bifs,
    term, where)``.

    Through a Neimark–Sacker point the engine goes on onto the mirror torus (the
    self-excited amplitude ``a`` of the phase state's ``(0, 1)`` line changes sign; ``a`` and
    ``−a`` are one torus turned by π in ``θ₂``, and the branch ``p(a)`` is even in ``a``, so
    its tangent's parameter component changes sign there: the engine locates that "fold",
    which is the Neimark–Sacker point, by the minimally extended system). The branch is cut
    after the last point before the sign change and that point is relabelled; else it is cut
    at the first point whose self-excited fraction falls below ``collapse`` after having
    been above it (a branch started at the point begins at fraction 0)."""
    j = pb.basis.index_of(0, 1)
    a = np.array([d.coefficients[2 * j - 1, pb.phase_state] for d in data])
    flip = np.flatnonzero((np.sign(a[:-1]) * np.sign(a[1:]) < 0) & np.array(
        [d.converged for d in data[1:]]))  # fmt: skip
    if flip.size:
        k = int(flip[0])
        ns = [b for b in bifs if b.index == k and b.kind == "fold"]
        bifs = [b for b in bifs if b.index < k]
        where = None
        if ns:
            bifs.append(dataclasses.replace(ns[0], kind="neimark-sacker"))
            where = float(ns[0].value)
        return data[: k + 1], frac[: k + 1], bifs, "neimark-sacker", where
    grown = np.maximum.accumulate(frac) >= collapse  # a start at the point grows first
    cut = np.flatnonzero((frac < collapse) & np.concatenate([[False], grown[:-1]]))
    if cut.size:
        k = int(cut[0])
        return data[:k], frac[:k], [b for b in bifs if b.index < k - 1], "collapsed", data[k].p
    return data, frac, bifs, term, None


def _fold(pb, bif):
    """The :class:`~ridelab.results.torus_branch.TorusFold` of a located bifurcation, with
    ``f₂`` (Hz): the :class:`Bifurcation` keeps the coefficients, not ``ω₂``, which the
    residual fixes (it is affine in ``ω₂``: least squares of ``R(C, 0) + ω₂ D₂C = 0``)."""
    from ridelab.results.torus_branch import TorusFold

    C = np.asarray(bif.coefficients, float)
    R0, _ = pb.problem(bif.value).aft.residual(C, 0.0)
    d2 = (pb.basis.D2 @ C).ravel()
    w2 = -float(d2 @ R0.ravel()) / max(float(d2 @ d2), 1e-300)
    return TorusFold(kind=bif.kind, value=float(bif.value), index=int(bif.index),
                     second_frequency_hz=w2 / (2 * np.pi), converged=bool(bif.converged))


def _analyse(pb: TorusContinuationProblem, d: PointData, names):
    """``f₂`` (Hz), defect, equivalent RMS and peak of each output at one point."""
    C, w2 = pb.split(d.u)
    aft = pb.problem(d.p).aft
    Y = aft.signals(C, names)
    Yc = aft.basis.P @ Y
    rms = np.sqrt(np.sum(aft.basis.amplitudes(Yc)[1:] ** 2, axis=0))
    defect = aft.defect(C, w2) if d.converged else float("nan")
    return {"f2": w2 / (2 * np.pi), "defect": defect, "rms": rms,
            "peak": np.max(np.abs(Y), axis=0)}  # fmt: skip


def _stability_at(pb, fam: Family, qp, d: PointData, opts):
    """:func:`torus_stability` of one branch point (its torus as a QuasiPeriodicOrbit)."""
    from ridelab.nonlinear.torus_stability import torus_stability

    C, w2 = pb.split(d.u)
    orbit = orbit_at(pb, fam, tuple(qp.outputs), C, w2, d.p, d.residual, d.converged,
                     d.iterations)  # fmt: skip
    return torus_stability(orbit, **dict(opts or {}))


@dataclass(frozen=True)
class BranchContext:
    """What a :class:`~ridelab.results.torus_branch.TorusBranch` keeps to rebuild its tori
    (:meth:`~ridelab.results.torus_branch.TorusBranch.orbit`)."""

    problem: TorusContinuationProblem
    family: Family
    outputs: tuple[str, ...]

    def orbit(self, branch, i: int):
        """The :class:`~ridelab.results.quasi_periodic.QuasiPeriodicOrbit` of point ``i``."""
        return orbit_at(self.problem, self.family, self.outputs,
                        np.asarray(branch.coefficients[i], float),
                        2 * np.pi * float(branch.second_frequency_hz[i]),
                        float(branch.values[i]), float(branch.residual[i]),
                        bool(branch.converged[i]), 0)  # fmt: skip


def orbit_at(pb: TorusContinuationProblem, fam: Family, names, C, w2, p, residual, converged,
             iterations):  # fmt: skip
    """The :class:`~ridelab.results.quasi_periodic.QuasiPeriodicOrbit` of the torus ``(C,
    ω₂)`` (state units, rad/s) at parameter ``p``."""
    from ridelab.nonlinear.quasi_periodic import TorusContext
    from ridelab.results.quasi_periodic import QuasiPeriodicOrbit

    f = pb.at(p)
    aft = pb.problem(p).aft
    b = pb.basis
    om = f.system.output_map(names)
    model = fam.model.replace({fam.parameter: p}) if fam.kind == "model" else fam.model
    return QuasiPeriodicOrbit(
        frequencies_hz=(f.frequency_hz, w2 / (2 * np.pi)), harmonics=b.H,
        truncation=b.truncation, n_time=b.N, wave_numbers=b.k,
        state_names=f.system.state_names, state_units=f.system.state_units, coefficients=C,
        outputs=om.names, units={o: om.units[o] for o in om.names},
        output_coefficients=b.P @ aft.signals(C, names), residual=residual,
        defect=aft.defect(C, w2), converged=converged, iterations=iterations,
        phase_state=pb.phase_state, model_name=fam.model.name, speed=f.system.speed,
        excitation=f.excitation.describe(),
        context=TorusContext(model, f.excitation, float(f.system.speed)),
    )  # fmt: skip


def _message(fam: Family, data, term, where, stop) -> str:
    """Where and why the branch stopped."""
    par = fam.parameter
    last = data[-1].p if data else float("nan")
    if term == "neimark-sacker":
        at = f" at {par} = {where:.10g}" if where is not None else f" after {par} = {last:.8g}"
        return (f"stopped{at}: the torus shrank onto the periodic orbit (its self-excited "
                "amplitude changes sign: a Neimark–Sacker point of the periodic branch, "
                "located by the minimally extended system)")  # fmt: skip
    if term == "collapsed":
        return (f"stopped at {par} = {where:.8g}: the torus collapsed onto the periodic orbit "
                "(its self-excited lines vanish: a Neimark–Sacker point of the periodic branch "
                f"lies between {last:.8g} and {where:.8g})")  # fmt: skip
    why = {
        "reached stop": f"reached stop = {stop!r}",
        "step size underflow": "the corrector failed down to the smallest step (the last "
                               "point is the unconverged iterate: a torus that breaks up, a "
                               "resonance the truncation cannot follow, or a collapse onto "
                               "the periodic orbit)",
        "left the range": "the branch turned back and left the range (a fold of tori)",
        "closed loop": "the branch closed on itself",
        "max points": "the most points allowed (StepControl.max_points) were computed",
    }[term]
    return f"stopped at {par} = {last:.8g}: {why}"
