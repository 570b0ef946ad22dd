"""The pseudo-arclength engine: predictor, corrector, step control and the loop that follows
one :class:`~ridelab.nonlinear.problem.ContinuationProblem`, with the bifurcations between
consecutive points detected and located by :mod:`ridelab.nonlinear.bifurcation`.

The unknowns ``u`` of a method (the HB coefficients, or the shooting initial state) and the
parameter ``p`` are scaled, ``û = u / s_u`` and ``p̂ = p / |stop − start|``, with ``s_u`` the
oscillation amplitude of each state (the largest met so far, at least its linear growth over
the range and 1e-3 of the largest state). In these variables the branch is followed by a
tangent predictor ``ẑ + ds·t`` and Keller's corrector (Newton on ``R(u, p) = 0`` with
``t·(ẑ − ẑ_pred) = 0``). The step adapts to the Newton iterations (``target_iterations``) and
is halved when the tangent turns by more than ``max_angle``, the corrector fails or moves
further than the step; a point that cannot be reached with the smallest step is kept in the
branch with its residual and the status ``"not-converged"`` and the continuation stops there.

Kinks. A non-smooth law (tyre lift-off, a bump stop, an asymmetric damper) makes the residual
piecewise smooth: its Jacobian jumps where an AFT sample (or an RK4 stage) crosses a switching
surface, and so does the tangent computed from it — near a fold, where the Jacobian is nearly
singular, by up to 80°, however short the step. Halving the step cannot cure that. With
``StepControl.kinks = "accept"`` (the default) a step that is down to ``kink_step`` and whose
corrected point lies along the predictor (the secant turns by less than ``max_angle``) is
accepted although the new tangent turns more: the point is a corner of the discrete branch,
the secant through it replaces the tangent for the next predictor, and no branch point is
sought across it (the determinant's sign flips with the one-sided Jacobians). A corrector that
stalls at such a corner (linear convergence: the Jacobian is one side's) is accepted with a
relative residual up to ``kink_tol``; where no root is left next to the last point (the
residual of a discontinuous law jumps, and near a fold the branch has a gap) steps of 4 to 256
``kink_step`` along the tangent bridge the gap. Every accepted corner is recorded in
``Engine.kinks``.
The loop also stops at ``stop`` (the last point solved there exactly), when the branch leaves
the range, or when it comes back onto an earlier point going the same way (a closed loop).

The engine knows nothing of harmonic balance or shooting: everything method-specific is the
problem's (the recipe in :class:`~ridelab.nonlinear.problem.ContinuationProblem`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import cast

import numpy as np
import scipy.linalg as sla

from ridelab.nonlinear.bifurcation import detect
from ridelab.nonlinear.hb_options import StepControl
from ridelab.nonlinear.problem import ContinuationProblem, PointData, newton
from ridelab.nonlinear.stability import crossings, indicators, near_unit

__all__ = ["Engine", "Point", "Stats"]


@dataclass
class Point:
    """A point of the branch being followed (scaled variables of the engine)."""

    z: np.ndarray  # scaled (û, p̂)
    t: np.ndarray  # unit tangent (scaled)
    s: float  # arclength
    data: object  # PointData
    det_sign: float
    logdet: float
    status: str = "converged"
    kink: bool = False  # a corner of the discrete branch, accepted along the secant


@dataclass
class Stats:
    """Work counters (times in s)."""

    newton: int = 0
    rejected: int = 0
    t_aft: float = 0.0
    t_solve: float = 0.0
    t_stability: float = 0.0
    t_locate: float = 0.0
    t_total: float = 0.0
    #: points whose Hill multipliers were added after the fact (``stability="changes"``)
    completed: int = 0


class Engine:
    """The pseudo-arclength continuation of one problem in scaled variables (module
    docstring).

    Parameters
    ----------
    problem : ContinuationProblem
        The equations followed.
    sp : float
        Parameter scale (the continuation range), in the parameter's unit.
    step : StepControl
        Step control.
    locate : {"extended", "bisection"}
        Fold location (:func:`ridelab.nonlinear.bifurcation.locate_fold`).
    stability : {"every-point", "changes"}
        Where a problem with a cheap and a full stability analysis
        (:class:`~ridelab.nonlinear.harmonic_balance.HBProblem`: Floquet multipliers from a
        coarse monodromy, or from the reference one and Hill's; its ``complete``) runs the
        full one: on every point, or (``"changes"``) at the first point, where a multiplier
        of the cheap one lies within
        :data:`~ridelab.nonlinear.stability.NEAR_UNIT` of the unit circle, and at both ends
        of a step across which a test function changes (:meth:`may_change`). The
        bifurcations are detected and located on full points only, so both give the same.
    """

    def __init__(self, problem: ContinuationProblem, sp: float, step: StepControl,
                 locate: str, stability: str = "every-point") -> None:  # fmt: skip
        self.pb, self.sp, self.step, self.locate = problem, sp, step, locate
        self.lazy = stability == "changes" and hasattr(problem, "complete")
        self.st = Stats()
        #: accepted corners: ``{"index", "p", "reason", "angle", "residual", "step"}`` each
        self.kinks: list[dict] = []
        self.su: np.ndarray | None = None
        self._s_state: np.ndarray  # set with su by set_scales

    # --- scaled helpers ------------------------------------------------------------------
    def set_scales(self, states_amp: np.ndarray) -> None:
        s = np.asarray(states_amp, float)
        if self.su is not None:
            s = np.maximum(s, self._s_state)
        floor = max(1e-3 * float(s.max(initial=0.0)), 1e-12)
        self._s_state = np.maximum(s, floor)
        self.su = self.pb.expand(self._s_state)

    def rescale(self, pt: Point) -> None:
        """Grow the scales to the oscillation at ``pt`` and express ``pt`` in them (the next
        predictor starts from it)."""
        old = self.su
        self.set_scales(self.pb.state_of(*self.unscale(pt.z)))
        new = self.su
        assert old is not None and new is not None  # set_scales ran before (unscale needs it)
        if np.array_equal(old, new):
            return
        f = np.concatenate([old / new, [1.0]])
        pt.z = pt.z * f
        t = pt.t * f
        pt.t = t / np.linalg.norm(t)

    def unscale(self, z):
        return z[:-1] * self.su, float(z[-1] * self.sp)

    def scale(self, u, p):
        return np.concatenate([np.asarray(u) / self.su, [p / self.sp]])

    def _lin(self, u, p):
        t0 = time.perf_counter()
        R, Ru, ok = self.pb.linearize(u, p)
        Rp = self.pb.parameter_derivative(u, p)
        self.st.t_aft += time.perf_counter() - t0
        return R, Ru, Rp, ok

    def _rel(self, R, u, p, ok):
        return self.pb.relative(R, u, p) if ok and np.all(np.isfinite(R)) else np.inf

    def _solve(self, A, b, lu=None):
        t0 = time.perf_counter()
        if lu is None:
            lu = sla.lu_factor(A, check_finite=False)
        x = sla.lu_solve(lu, b, check_finite=False)
        self.st.t_solve += time.perf_counter() - t0
        return x, lu

    def augmented(self, Ru, Rp, t):
        A = np.empty((Ru.shape[0] + 1, Ru.shape[1] + 1))
        A[:-1, :-1] = Ru * self.su
        A[:-1, -1] = Rp * self.sp
        A[-1] = t
        return A

    # --- corrector and tangent -----------------------------------------------------------
    def correct(self, z_pred, t, z_start=None):
        """Keller's corrector from ``z_start`` (default the predictor): ``(z, iterations, ok,
        Ru, Rp, residual)``."""
        z = np.array(z_pred if z_start is None else z_start, float)
        r0 = None
        for it in range(self.step.max_iter + 1):
            u, p = self.unscale(z)
            R, Ru, Rp, ok = self._lin(u, p)
            r = self._rel(R, u, p, ok)
            if not np.isfinite(r):
                return z, it, False, Ru, Rp, r
            if r0 is None:
                r0 = r
            if r <= self.step.tol:
                return z, it, True, Ru, Rp, r
            if it == self.step.max_iter or r > 1e4 * max(r0, 1e-8):
                return z, it, False, Ru, Rp, r
            A = self.augmented(Ru, Rp, t)
            b = np.concatenate([-R, [-(t @ (z - z_pred))]])
            try:
                dz, _ = self._solve(A, b)
            except (np.linalg.LinAlgError, ValueError):
                return z, it, False, Ru, Rp, r
            z = z + dz
            self.st.newton += 1
        return z, it, False, Ru, Rp, r  # pragma: no cover

    def tangent(self, Ru, Rp, t_ref):
        """Unit tangent oriented along ``t_ref`` and ``(sign, log|det|)`` of the augmented
        Jacobian."""
        A = self.augmented(Ru, Rp, t_ref)
        e = np.zeros(A.shape[0])
        e[-1] = 1.0
        x, lu = self._solve(A, e)
        d = np.diag(lu[0])
        perm = np.sum(lu[1] != np.arange(lu[1].size)) % 2
        sign = float(np.prod(np.sign(d)) * (-1.0 if perm else 1.0))
        logdet = float(np.sum(np.log(np.abs(d) + 1e-300)))
        t = x / np.linalg.norm(x)
        return t, sign, logdet

    def make_point(self, z, t_ref, it, Ru, Rp, s, hill=True, tangent=None, lazy=False):
        """The analysed point at ``z`` (its tangent from the Jacobian oriented along
        ``t_ref``, or ``tangent`` where given: the secant through a kink); ``lazy``: the
        cheap stability analysis, completed where a multiplier is near the unit circle."""
        t, sign, logdet = self.tangent(Ru, Rp, t_ref)
        if tangent is not None:
            t = np.asarray(tangent, float)
        u, p = self.unscale(z)
        t0 = time.perf_counter()
        kw = {"coarse": True} if lazy else {}
        data = self.pb.point(u, p, it, True, Ru, hill=hill and not lazy, **kw)
        self.st.t_stability += time.perf_counter() - t0
        pt = Point(z=z, t=t, s=s, data=data, det_sign=sign, logdet=logdet,
                   kink=tangent is not None)  # fmt: skip
        if lazy and near_unit(data.floquet):
            self.complete(pt)
        return pt

    @staticmethod
    def may_change(a: Point, b: Point) -> bool:
        """Whether the stability can change between consecutive points ``a`` and ``b``:
        a monodromy integration failed at either (the test functions fall back on Hill's
        multipliers there), a Floquet test function changes sign (a real multiplier through
        +1 or −1, a complex pair through the unit circle:
        :func:`~ridelab.nonlinear.stability.crossings`), the number of unstable multipliers
        changes, or the tangent's parameter component or the augmented Jacobian's
        determinant changes sign (a fold or a branch point)."""
        fa, fb = cast(PointData, a.data).floquet, cast(PointData, b.data).floquet
        if fa.size == 0 or fb.size == 0:
            return True
        if crossings(fa, fb) or indicators(fa)["unstable"] != indicators(fb)["unstable"]:
            return True
        return bool(np.sign(a.t[-1]) != np.sign(b.t[-1]) or a.det_sign != b.det_sign)

    def _lazy_ends(self, a: Point, b: Point) -> None:
        """Both ends of the step completed where the stability can change (lazy only)."""
        if self.lazy and self.may_change(a, b):
            self.complete(a)
            self.complete(b)

    def complete(self, pt: Point) -> None:
        """The full stability analysis of a point analysed cheaply (the reference Floquet
        multipliers, Hill's where switched on)."""
        d = cast(PointData, pt.data)
        if not d.coarse and (d.hill.size or not getattr(self.pb, "hill_on", False)):
            return
        t0 = time.perf_counter()
        pt.data = self.pb.complete(d)  # type: ignore[attr-defined]
        self.st.t_stability += time.perf_counter() - t0
        self.st.completed += 1

    def closed(self, pts, ds) -> bool:
        """The newest point is back on an earlier one, going the same way (an isola or a
        closed branch: the continuation would go round again). Compared in the current
        scales (points are stored unscaled), directions from consecutive points."""
        b = pts[-1].data
        P = np.array([p.data.p for p in pts])
        near = np.flatnonzero(np.abs(P[:-3] - b.p) < 0.5 * ds * self.sp)
        if near.size == 0:
            return False
        zb, zb0 = self.scale(b.u, b.p), self.scale(pts[-2].data.u, pts[-2].data.p)
        tb = (zb - zb0) / max(np.linalg.norm(zb - zb0), 1e-300)
        for i in near:
            zi = self.scale(pts[i].data.u, pts[i].data.p)
            zn = self.scale(pts[i + 1].data.u, pts[i + 1].data.p)
            ti = (zn - zi) / max(np.linalg.norm(zn - zi), 1e-300)
            if np.linalg.norm(zi - zb) < 0.5 * ds and ti @ tb > 0.9:
                return True
        return False

    def _kink(self, a, z, ds, r):
        """The secant through ``z`` when the step from ``a`` may be accepted at a kink (the
        step is down to ``kink_step``, the residual below ``kink_tol``, and the point lies
        along the predictor), else None."""
        step = self.step
        if step.kinks != "accept" or ds > step.kink_step or not np.all(np.isfinite(z)):
            return None
        if not r <= max(step.kink_tol, step.tol):
            return None
        d = z - a.z
        n = float(np.linalg.norm(d))
        if n == 0.0 or n > 2.0 * ds:
            return None
        sec = d / n
        if float(np.arccos(np.clip(sec @ a.t, -1.0, 1.0))) > step.max_angle:
            return None
        return sec

    def _bridge(self, a):
        """Across a gap of the discrete branch (the residual of a discontinuous law jumps
        where a sample crosses the switching surface; next to a fold no root is left on one
        side): predictor steps of 4, 16, 64 and 256 ``kink_step`` from ``a`` along its
        tangent, the first that converges to ``tol`` within its step: ``(z, iterations,
        R_u, R_p, residual, step, secant)``."""
        step = self.step
        for fac in (4.0, 16.0, 64.0, 256.0):
            h = min(fac * step.kink_step, step.maximum)
            z_pred = a.z + h * a.t
            z, it, ok, Ru, Rp, r = self.correct(z_pred, a.t)
            if ok and np.linalg.norm(z - z_pred) <= h:
                d = z - a.z
                return z, it, Ru, Rp, r, h, d / np.linalg.norm(d)
        return None

    def _rescaled(self, t, old_su):
        """A unit tangent of the scales ``old_su`` in the current ones (None if none)."""
        if t is None or old_su is None:
            return None
        d = np.concatenate([np.asarray(t[:-1]) * old_su / self.su, [t[-1]]])
        return d / np.linalg.norm(d)

    # --- the loop ------------------------------------------------------------------------
    def run(self, u0, p0, p_stop, *, t_ref=None, first_iterations=0, lo=None, hi=None,
            positive=False, report=None, label="p", skip_first_bp=False,
            tangent=None):  # fmt: skip
        """Follow the branch from the solved ``(u0, p0)`` towards ``p_stop``: ``(points,
        bifurcations, termination)``.

        ``report`` (a :class:`ridelab.progress.Reporter`, optional) receives the parameter
        distance from ``p0`` after every point, labelled ``"<label> = <value>"``.
        ``tangent`` (optional, in this engine's current scales) is the first point's tangent
        instead of the Jacobian's: going on from a point of an earlier run of this engine
        (the secant through a kink, where the Jacobian's tangent is one side's)."""
        T0 = time.perf_counter()
        step = self.step
        sgn = 1.0 if p_stop > p0 else -1.0
        lo = min(p0, p_stop) if lo is None else lo
        hi = max(p0, p_stop) if hi is None else hi
        margin = 0.05 * (hi - lo)
        # scales: the oscillation now, and its linear growth over the range
        R, Ru, Rp, ok = self._lin(u0, p0)
        growth: np.ndarray | float
        try:
            dudp = -np.linalg.solve(Ru, Rp)
            growth = self.pb.direction_scale(dudp) * self.sp
        except np.linalg.LinAlgError:
            growth = 0.0
        old_su = self.su
        self.set_scales(np.maximum(self.pb.state_of(u0, p0), growth))
        z0 = self.scale(u0, p0)
        if t_ref is None:
            t_ref = np.zeros(z0.size)
            t_ref[-1] = sgn
        t_start = self._rescaled(tangent, old_su)
        pts = [self.make_point(z0, t_ref, first_iterations, Ru, Rp, 0.0, tangent=t_start)]
        if pts[0].t @ t_ref < 0:  # pragma: no cover - the solve orients along t_ref
            pts[0].t = -pts[0].t
        bifs: list = []
        ds = step.initial
        termination = "max points"
        while len(pts) < step.max_points:
            a = pts[-1]
            z_pred = a.z + ds * a.t
            z, it, okc, Ru, Rp, r = self.correct(z_pred, a.t)
            moved = np.linalg.norm(z - z_pred) if okc else np.inf
            t_new, secant, reason, angle = None, None, "", 0.0
            # a corrector that moves further than the step, or needs many iterations, may
            # have jumped to another branch: retry with a shorter step
            small = ds <= 4 * step.minimum
            stalled = not okc
            okc = okc and (moved <= ds or small) and (it <= 2 * step.target_iterations or small)
            if okc:
                t_new, sign, logdet = self.tangent(Ru, Rp, a.t)
                angle = float(np.arccos(np.clip(t_new @ a.t, -1.0, 1.0)))
                if angle > step.max_angle and ds > 2 * step.minimum:
                    secant, reason = self._kink(a, z, ds, r), "tangent"
                    okc = secant is not None
            elif stalled:  # the corrector did not reach tol: a corner it cannot settle on?
                secant, reason = self._kink(a, z, ds, r), "residual"
                okc = secant is not None
                if not okc and step.kinks == "accept" and ds <= step.kink_step:
                    got = self._bridge(a)
                    if got is not None:
                        z, it, Ru, Rp, r, ds, secant = got
                        okc, reason = True, "bridge"
            if not okc:
                self.st.rejected += 1
                ds *= 0.5
                if ds < step.minimum:
                    # report the last iterate (the predictor if it diverged), not converged
                    u, p = self.unscale(z if np.all(np.isfinite(z)) else z_pred)
                    data = self.pb.point(u, p, it, False, None, hill=False, stability=False)
                    pts.append(Point(z=z, t=a.t, s=a.s + ds, data=data, det_sign=a.det_sign,
                                      logdet=a.logdet, status="not-converged"))  # fmt: skip
                    termination = "step size underflow"
                    break
                continue
            u, p = self.unscale(z)
            done = False
            if (p - p_stop) * sgn >= 0:
                ua, pa = self.unscale(a.z)
                frac = (p_stop - pa) / (p - pa) if p != pa else 1.0
                ug = ua + frac * (u - ua)
                uf, rf, itf, okf, _ = newton(self.pb, ug, p_stop, tol=step.tol,
                                             max_iter=step.max_iter)  # fmt: skip
                if okf:
                    z = self.scale(uf, p_stop)
                    R, Ru, Rp, _ = self._lin(uf, p_stop)
                    it = itf
                done = True
            b = self.make_point(z, a.t, it, Ru, Rp, a.s + float(np.linalg.norm(z - a.z)),
                                tangent=None if done else secant, lazy=self.lazy)
            self._lazy_ends(a, b)
            if b.kink:
                self.kinks.append({"index": len(pts), "p": p, "reason": reason,
                                   "angle": angle, "residual": r, "step": ds})  # fmt: skip
            t0 = time.perf_counter()
            no_bp = (skip_first_bp and len(pts) == 1) or a.kink or b.kink
            bifs += detect(self, a, b, len(pts) - 1, skip_bp=no_bp)
            self.st.t_locate += time.perf_counter() - t0
            pts.append(b)
            self.rescale(b)
            pb_ = float(b.data.p)
            if report is not None:
                report(min(abs(pb_ - p0), abs(p_stop - p0)), label=f"{label} = {pb_:.6g}")
            if done:
                termination = "reached stop"
                break
            if pb_ < lo - margin or pb_ > hi + margin or (positive and pb_ <= 0):
                termination = "left the range"
                break
            if len(pts) > 4 and self.closed(pts, ds):
                termination = "closed loop"
                break
            fac = float(np.clip(step.target_iterations / max(it, 1), 0.5, 2.0))
            if t_new is not None and np.arccos(np.clip(b.t @ a.t, -1, 1)) > 0.5 * step.max_angle:
                fac = min(fac, 1.0)
            ds = float(np.clip(ds * fac, step.minimum, step.maximum))
        self.st.t_total += time.perf_counter() - T0
        return pts, bifs, termination
