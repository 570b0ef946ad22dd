"""Bifurcation curves in two parameters: a fold, a period doubling or a Neimark–Sacker point
of a harmonic-balance :class:`Branch` continued in a second parameter
(:func:`continue_bifurcation`), with the cusps of fold curves and the codimension-2 points
where a second Floquet multiplier becomes critical (fold–Neimark–Sacker and the others).

The fold curve is a one-parameter continuation problem on the public engine
(:class:`~ridelab.nonlinear.engine.Engine`):
:class:`~ridelab.nonlinear.curve_problems.FoldCurveProblem` follows the solutions of the
minimally extended system (Govaerts, *Numerical Methods for Bifurcations of Dynamical
Equilibria*, SIAM 2000, section 4.3; the fold system of MATCONT and BifurcationKit)::

    R(u, p₁; p₂) = 0,      g(u, p₁; p₂) = 0,      [A  b] [v]   [0]
                                                   [cᵀ 0] [g] = [1],   A = R_u·S / ν

in the unknowns ``(u, p₁)`` (the HB coefficients of
:class:`~ridelab.nonlinear.harmonic_balance.HBProblem` and the first parameter) over the
second parameter ``p₂``. ``g`` vanishes exactly where ``R_u`` is singular (the fold), is a
smooth scalar, and costs one bordered solve of the size of ``R_u`` — the ``n + 1`` equations
in ``n + 2`` unknowns keep the engine's pseudo-arclength predictor, Keller's corrector and step
control unchanged. The alternative extended system ``R = 0, R_u φ = 0, |φ| = 1`` doubles the
unknowns and needs the second derivatives in ``2n`` directions; the bordered one needs only
the directional derivative ``g_z = −wᵀ (∂R_u/∂z) S v / ν`` (one pair of Jacobians at
``u ± h S v``, the symmetry of the second derivatives, and ``w`` from the transposed bordered
system). ``S`` is the per-unknown scale (each state's oscillation at the start), ``ν`` the
largest singular value of ``R_u·S`` there, so that ``|g|`` is the relative smallest singular
value; the borders ``b, c`` are the singular vectors at the start, renewed to ``w, v`` at every
accepted point (MATCONT's adaptation: the zero set of ``g`` does not depend on them).

Period doublings (:class:`~ridelab.nonlinear.curve_problems.DoublingCurveProblem`) use the
same system with another test matrix: the odd-harmonic block of the Jacobian of the orbit
written over two periods, singular where a Floquet multiplier is −1 (the block whose null vector
:meth:`~ridelab.nonlinear.harmonic_balance.HBProblem.doubling_direction` follows onto the
period-2 branch); its gradient comes from the sampled tangents (class docstring).
Neimark–Sacker points
(:class:`~ridelab.nonlinear.curve_problems.NeimarkSackerCurveProblem`): Hill's matrix
``R_u + iκI`` singular (a Floquet exponent ``iκ``), with the frequency ``κ`` one more
unknown and the complex border two real equations. Curves of branch points (symmetry
breaking) are not implemented yet.

An extremum of ``p₂`` along the curve is where the parameter component of the engine's
tangent changes sign; it is located by regula falsi (Illinois) on that component along the
chord between the two points, each trial point corrected onto the curve, to ``1e-12`` of the
chord. On a fold curve it is a cusp — where the two fold branches of a hysteresis loop meet and
the loop is born — when ``p₁`` is stationary there too (the tangent's ``p₁`` component below
:data:`CUSP_RATIO` of its largest along the curve); otherwise (an isola born, a period-doubling
curve turning) its kind is ``"extremum"``.

The other codimension-2 points are where a second Floquet multiplier of the curve's orbit
becomes critical. At every point the multipliers ``μ`` of the orbit (the RK4 monodromy of
:func:`ridelab.nonlinear.stability.floquet` from the orbit's state at t = 0, the branch's
``floquet_steps``) are computed and the critical ones removed — the one nearest +1 on a fold
curve, nearest −1 on a period-doubling curve, the pair nearest ``e^{±iθ}`` on a
Neimark–Sacker curve (``θ = κT``, the curve's exponent frequency ``κ`` and orbit period
``T``). Three test functions of the others ``r`` (Kuznetsov, *Elements of Applied
Bifurcation Theory*, 3rd ed., section 10.3; MATCONT's and BifurcationKit's for maps) are
real, smooth along the curve and vanish exactly where::

    ∏ (rᵢ − 1)              a real multiplier reaches +1
    ∏ (rᵢ + 1)              a real multiplier reaches −1
    ∏_{i<j} (rᵢ rⱼ − 1)     a complex pair crosses the unit circle (or a real pair μ, 1/μ:
                            a neutral saddle, no bifurcation, recognized and dropped)

and, on Neimark–Sacker curves, ``sin θ`` (the critical pair meets at +1, θ → 0, or at −1,
θ → π). A sign change between two curve points is located by the regula falsi above on the
test function (every trial point corrected onto the curve) and named from the curve's kind
(:data:`CODIM2`): on a fold curve a pair crossing is a **fold–Neimark–Sacker** point
(multipliers ``1, e^{±iθ}``; the zero-Hopf point of the Poincaré map, where a
Neimark–Sacker curve ends on the fold curve, tangent to it), a second +1 the 1:1 resonance
and −1 a fold–flip point; on a Neimark–Sacker curve a real multiplier at +1 is a
fold–Neimark–Sacker point, −1 a flip–Neimark–Sacker point, θ → 0 or π the 1:1 or 1:2
resonance; on a period-doubling curve +1 is fold–flip, a second −1 the 1:2 resonance and a
pair flip–Neimark–Sacker. The multipliers come from the time domain, not from the HB
Jacobian: Hill's selection of n of its ``(2H+1)·n`` eigenvalues can swap near the
crossings, a test function must not.
"""

from __future__ import annotations

import numpy as np

from ridelab import validation as V
from ridelab.errors import (
    ConvergenceError,
    ParameterError,
    ParameterTypeError,
)
from ridelab.nonlinear.curve_problems import PROBLEMS, CurveProblem, TwoParameterFamily
from ridelab.nonlinear.curve_results import BifurcationCurve, SpecialPoint
from ridelab.nonlinear.engine import Engine
from ridelab.nonlinear.hb_options import StepControl
from ridelab.nonlinear.stability import floquet
from ridelab.options import options_of
from ridelab.progress import Progress, reporter
from ridelab.results.base import frozen_array
from ridelab.threads import with_one_blas_thread

__all__ = ["continue_bifurcation", "BifurcationCurve", "SpecialPoint", "TwoParameterFamily"]

#: a p₂-extremum of a fold curve is a cusp when the tangent's p₁ component there is below
#: this fraction of its largest along the curve (both parameters stationary; measured
#: 1e-5 at the Duffing and quarter-car cusps, where the tangent's noise is ~1e-5)
CUSP_RATIO = 1e-3
#: the kinds whose curves are not implemented yet
_NOT_YET = ("branch-point",)


# --- cusps and extrema -----------------------------------------------------------------------
def _locate(eng: Engine, a, b, value, max_iter: int = 60):
    """The zero of the scalar ``value(z, t)`` between curve points ``a`` and ``b``: Illinois
    regula falsi along the chord, every trial point corrected onto the curve in the
    hyperplane normal to the chord (``t`` the tangent there). ``(z, converged, residual,
    tangent)`` in the engine's scaled variables (None when a correction or ``value``
    fails)."""
    za, zb = eng.scale(a.data.u, a.data.p), eng.scale(b.data.u, b.data.p)
    L = float(np.linalg.norm(zb - za))
    e = (zb - za) / L

    def trial(sig):
        z, it, ok, Ru, Rp, r = eng.correct(za + sig * e, e)
        if not ok:
            return None
        t, _, _ = eng.tangent(Ru, Rp, e)
        g = value(z, t)
        return None if g is None or not np.isfinite(g) else (z, float(g), r, t)

    lo_, hi_ = trial(0.0), trial(L)
    if lo_ is None or hi_ is None:
        return None
    lo, hi, glo, ghi = 0.0, L, lo_[1], hi_[1]
    best, side, conv, prev = (lo_ if abs(glo) < abs(ghi) else hi_), 0, False, None
    for _ in range(max_iter):
        if np.sign(glo) == np.sign(ghi):
            break
        sig = (lo * ghi - hi * glo) / (ghi - glo)
        res = trial(sig)
        if res is None:
            break
        best = res
        gs = res[1]
        if gs == 0.0 or (prev is not None and abs(sig - prev) <= 1e-12 * L):
            conv = True
            break
        prev = sig
        if np.sign(gs) == np.sign(ghi):
            hi, ghi = sig, gs
            if side == 1:
                glo *= 0.5
            side = 1
        else:
            lo, glo = sig, gs
            if side == -1:
                ghi *= 0.5
            side = -1
        if hi - lo <= 1e-12 * L:
            conv = True
            break
    return best[0], conv, best[2], best[3]


def _locate_extremum(eng: Engine, a, b, max_iter: int = 60):
    """The extremum of the second parameter between curve points ``a`` and ``b``: the zero
    of the tangent's parameter component (:func:`_locate`)."""
    return _locate(eng, a, b, lambda z, t: float(t[-1]), max_iter)


# --- codimension-2 points from the Floquet multipliers -------------------------------------
#: per curve kind, the codimension-2 point where each test function of the non-critical
#: Floquet multipliers vanishes (module docstring): ``"plus"`` ∏(μ − 1) (a real multiplier
#: at +1), ``"minus"`` ∏(μ + 1) (at −1), ``"pairs"`` ∏_{i<j}(μᵢμⱼ − 1) (a complex pair on
#: the unit circle) and, on Neimark–Sacker curves, ``"angle"`` sin θ (the critical pair
#: ``e^{±iθ}`` at +1 or −1)
CODIM2 = {
    "fold": {"plus": "resonance-1:1", "minus": "fold-flip", "pairs": "fold-neimark-sacker"},
    "period-doubling": {"plus": "fold-flip", "minus": "resonance-1:2",
                        "pairs": "flip-neimark-sacker"},  # fmt: skip
    "neimark-sacker": {"plus": "fold-neimark-sacker", "minus": "flip-neimark-sacker",
                       "pairs": "double-neimark-sacker", "angle": "resonance-1:k"},  # fmt: skip
}
#: a multiplier with ``|Im μ|`` at most this fraction of ``|μ|`` is real: a real pair
#: ``μ, 1/μ`` (a neutral saddle, no bifurcation) zeroes the ``"pairs"`` test too and is
#: not reported
REAL_PAIR = 1e-6
#: a point whose time-domain multipliers miss the curve's own critical one (+1, −1 or the
#: unit circle) by more than this has too few harmonics for its orbit (HB and the time
#: domain disagree): its test functions are not used (no codimension-2 point is read there)
CRITICAL_TOL = 1e-2


class _Codim2:
    """The test functions of the codimension-2 points along a curve of the problem ``pb``:
    the Floquet multipliers of the orbit (RK4 monodromy, ``steps`` per forcing period), the
    critical ones of the curve's kind removed."""

    def __init__(self, pb: CurveProblem, eng: Engine, steps) -> None:
        self.pb, self.eng, self.steps = pb, eng, steps
        self.names = CODIM2[pb.kind]

    def multipliers(self, U, p2):
        """``(μ, θ)`` at the unknowns ``U`` and second parameter ``p2`` (θ the critical
        angle of a Neimark–Sacker curve, rad, else None); None when the integration fails."""
        pb = self.pb
        uh, p1 = pb.split(U)
        C = np.asarray(uh, float).reshape(pb.basis.m, -1)
        x0 = C[0] + C[1::2].sum(axis=0)
        st, mu, _ = floquet(pb.family.at(p1, p2), x0, pb.k, self.steps)
        if st != 0 or mu.size == 0 or not np.all(np.isfinite(mu)):
            return None
        theta = None
        if pb.n_aux:
            omega = pb.hb(p2, p1).aft(p1).omega
            theta = 2 * np.pi * float(pb.aux(U)[0]) / omega
        return mu, theta

    def rest(self, mu, theta) -> np.ndarray:
        """The multipliers other than the critical ones (the one nearest +1 on a fold curve,
        −1 on a period-doubling curve, the pair nearest ``e^{±iθ}`` on a Neimark–Sacker
        curve)."""
        if self.pb.kind == "fold":
            return np.delete(mu, np.argmin(np.abs(mu - 1.0)))
        if self.pb.kind == "period-doubling":
            return np.delete(mu, np.argmin(np.abs(mu + 1.0)))
        i = int(np.argmin(np.abs(mu - np.exp(1j * theta))))
        d = np.abs(mu - np.exp(-1j * theta))
        d[i] = np.inf
        return np.delete(mu, [i, int(np.argmin(d))])

    def tests(self, U, p2):
        """The test functions at ``(U, p2)`` (a dict by name) and ``(μ, θ)``; None when
        the multipliers cannot be computed; the dict is None where they miss the critical
        one (:data:`CRITICAL_TOL`)."""
        got = self.multipliers(U, p2)
        if got is None:
            return None
        mu, theta = got
        kind = self.pb.kind
        if kind == "neimark-sacker":
            miss = float(np.min(np.abs(mu - np.exp(1j * theta))))
        else:
            miss = float(np.min(np.abs(mu - (1.0 if kind == "fold" else -1.0))))
        if miss > CRITICAL_TOL:
            return None, got
        r = self.rest(mu, theta)
        iu = np.triu_indices(r.size, 1)
        out = {"plus": float(np.prod(r - 1.0).real), "minus": float(np.prod(r + 1.0).real),
               "pairs": float(np.prod(r[iu[0]] * r[iu[1]] - 1.0).real)}  # fmt: skip
        if theta is not None:
            out["angle"] = float(np.sin(theta))
        return out, got

    def value(self, name):
        """The test function ``name`` as a function of the engine's scaled point."""

        def f(z, t):
            U, p2 = self.eng.unscale(z)
            got = self.tests(U, p2)
            return None if got is None or got[0] is None else got[0][name]

        return f

    def kind_at(self, name, mu, theta) -> str | None:
        """The codimension-2 kind of a zero of test ``name`` with the multipliers ``(μ, θ)``
        there, or None where it is no bifurcation (a real pair ``μ, 1/μ``)."""
        if name == "angle":
            return "resonance-1:1" if np.cos(theta) > 0 else "resonance-1:2"
        if name == "pairs":
            r = self.rest(mu, theta)
            iu = np.triu_indices(r.size, 1)
            k = int(np.argmin(np.abs(r[iu[0]] * r[iu[1]] - 1.0)))
            a, b = r[iu[0][k]], r[iu[1][k]]
            if min(abs(a.imag) / abs(a), abs(b.imag) / abs(b)) <= REAL_PAIR:
                return None
        return self.names[name]

    def locate(self, pts) -> tuple[list, np.ndarray]:
        """``(i, kind, z, converged, residual, μ)`` of every zero of a test function between
        consecutive converged points ``pts[i]``, ``pts[i + 1]``, and the multipliers at every
        point (NaN where they could not be computed), shape (n_points, n_x)."""
        vals, mus = [], np.full((len(pts), self.pb.nx), np.nan + 0j)
        for j, p in enumerate(pts):
            got = None if p.status == "not-converged" else self.tests(p.data.u, p.data.p)
            vals.append(None if got is None else got[0])
            if got is not None:
                mus[j] = got[1][0]
        found = []
        for i in range(len(pts) - 1):
            va, vb = vals[i], vals[i + 1]
            if va is None or vb is None:
                continue
            for name in self.names:
                if np.sign(va[name]) == np.sign(vb[name]) or 0.0 in (va[name], vb[name]):
                    continue
                loc = _locate(self.eng, pts[i], pts[i + 1], self.value(name))
                if loc is None:
                    continue
                z, conv, res, _ = loc
                U, p2 = self.eng.unscale(z)
                checked = self.tests(U, p2)
                got = None if checked is None or checked[0] is None else checked[1]
                kind = None if got is None else self.kind_at(name, *got)
                if kind is not None and got is not None:
                    found.append((i, kind, z, conv, res, got[0]))
        return found, mus


# --- the entry point ----------------------------------------------------------------------------
def _check_start(point, branch):
    """The branch's context after checking ``point`` is a supported bifurcation of a
    harmonic-balance ``branch``."""
    from ridelab.results.orbit import Bifurcation, Branch

    if not isinstance(branch, Branch) or branch.context is None:
        raise ParameterTypeError(
            f"branch = {V.short(branch)!r} ({type(branch).__name__}): expected the Branch from "
            "rl.continuation that holds the point"
        )
    if not isinstance(point, Bifurcation):
        raise ParameterTypeError(
            f"point = {V.short(point)!r} ({type(point).__name__}): expected a Bifurcation of "
            "branch.bifurcations"
        )
    if point.kind in _NOT_YET:
        raise ParameterError(
            f"point.kind = {point.kind!r}: continuing a {point.kind} point in a second "
            "parameter is not supported yet (only 'fold', 'period-doubling' and "
            "'neimark-sacker')"
        )
    if point.kind not in PROBLEMS:
        raise ParameterError(f"point.kind = {point.kind!r}: expected a 'fold', "
                             "'period-doubling' or 'neimark-sacker' point")  # fmt: skip
    if not any(b is point for b in branch.bifurcations):
        raise ParameterError(
            f"point = {point!r}: not one of branch.bifurcations (pass the branch it was "
            "located on)"
        )
    ctx = branch.context
    if ctx.method != "harmonic-balance":
        raise ParameterError(
            f"branch.method = {ctx.method!r}: bifurcation curves of {ctx.method} branches are not "
            "supported yet (continue the branch with method='harmonic-balance')"
        )
    return ctx


def _range(fam2: TwoParameterFamily, start, stop) -> tuple[float, float]:
    start = V.real("start", start, fam2.unit)
    stop = V.real("stop", stop, fam2.unit)
    if start == stop:
        raise ParameterError(
            f"stop = {stop!r}: must differ from start = {start!r} (the range of "
            f"{fam2.parameter!r} is empty)"
        )
    rule = {"frequency": ("positive", "> 0 Hz"), "speed": ("nonnegative", ">= 0 m/s")}
    if fam2.kind in rule:
        for name, v in (("start", start), ("stop", stop)):
            if (v <= 0) if fam2.kind == "frequency" else (v < 0):
                raise ParameterError(f"{name} = {v!r}: {fam2.parameter} must be "
                                     f"{rule[fam2.kind][1]}")  # fmt: skip
    return start, stop


def _message(fam2: TwoParameterFamily, pts, term, lo, hi, stop) -> str:
    """Where (both parameters at the last point) and why the curve stopped."""
    d, fam1 = pts[-1].data, fam2.first
    where = (f"{fam1.parameter} = {d.u[-1]:.10g} {fam1.unit}, "
             f"{fam2.parameter} = {d.p:.10g} {fam2.unit}")  # fmt: skip
    why = {
        "reached stop": f"reached stop = {stop:.10g} {fam2.unit}",
        "left the range": f"left the range [{lo:.6g}, {hi:.6g}] {fam2.unit} of "
                          f"{fam2.parameter} (beyond a 5 % margin)",
        "closed loop": "came back onto an earlier point going the same way (a closed curve)",
        "step size underflow": "the corrector failed with the smallest step (the last point "
                               "is not converged: a kink of the law, or the curve ends)",
        "max points": "the most points allowed (StepControl.max_points) were computed",
    }[term]
    return f"stopped at {where}: {why}"


@with_one_blas_thread
def continue_bifurcation(point, parameter: str, start: float, stop: float, *, branch=None,
                         step: StepControl | dict | None = None, codimension_two: bool = True,
                         progress: Progress = None) -> BifurcationCurve:  # fmt: skip
    """Continue a fold, a period doubling or a Neimark–Sacker point of a harmonic-balance
    branch in a second parameter: the bifurcation curve in the plane of the two parameters,
    with the cusps of fold curves (module docstring).

    Parameters
    ----------
    point : Bifurcation
        A bifurcation of ``branch`` (``kind`` ``"fold"``, ``"period-doubling"`` or
        ``"neimark-sacker"``, one of ``branch.bifurcations``).
    parameter : str
        The second parameter: ``"excitation.amplitude"`` (road m, or force N),
        ``"excitation.frequency_hz"`` (Hz), ``"speed"`` (m/s) or a model path
        ``"element.parameter"`` (its unit); not the branch's own parameter.
    start, stop : float
        The range of the second parameter, in its unit (m or N for the amplitude, Hz, m/s, or
        the model parameter's SI unit). The curve starts at ``start`` (when
        it differs from the value on the branch, the point is first carried there) and goes
        towards ``stop``; past a cusp it turns back and ends where it leaves the range.
    branch : Branch, optional
        The branch from :func:`ridelab.continuation` (``method="harmonic-balance"``) that
        holds ``point``: its model, excitation, harmonics and samples are the curve's.
        Default: the branch the point was located on (``point.branch``).
    step : StepControl or dict, optional
        Step control of the curve (default the branch's); its ``tol`` bounds the HB residual
        and ``1e-2·|g|`` (``g`` the relative smallest singular value of the test matrix).
    codimension_two : bool
        Compute the Floquet multipliers at every point (one RK4 monodromy each) and locate
        where a second one becomes critical (``"fold-neimark-sacker"``, …; module
        docstring). False: cusps and extrema only.
    progress : None, bool or callable
        :mod:`ridelab.progress` (``done``: the distance of the second parameter from
        ``start``, in its unit).

    Returns
    -------
    BifurcationCurve
        ``values[first]`` and ``values[second]`` along the curve, the orbits, cusps, extrema
        and other codimension-2 points in ``special_points``, the multipliers,
        ``termination`` and ``message`` (where and why it stopped).

    Raises
    ------
    ParameterTypeError
        ``point`` not a Bifurcation, ``branch`` not a Branch, ``parameter`` not a str.
    ParameterError
        A point of another kind (branch points are not supported yet),
        a point of another branch, a shooting branch, the branch's own parameter,
        ``start == stop``, a non-positive frequency or a negative speed.
    UnknownParameterError
        An unknown parameter path.
    ConvergenceError
        The extended system cannot be solved at the point, or the point cannot be carried
        to ``start``.

    Examples
    --------
    >>> import numpy as np
    >>> import ridelab as rl
    >>> from ridelab.model import at
    >>> from ridelab.model.builders import forced_oscillator
    >>> duff = forced_oscillator(k1=1.0, k3=0.1, c=0.05)
    >>> force = rl.HarmonicForce(at("mass"), 0.18, np.pi / 2)
    >>> br = rl.continuation(duff, "excitation.frequency_hz", 0.8 / (2 * np.pi),
    ...                      1.6 / (2 * np.pi), excitation=force, harmonics=1)
    >>> curve = rl.nonlinear.continue_bifurcation(br.bifurcations[0], "excitation.amplitude",
    ...                                           0.18, 0.01, branch=br)
    >>> [(s.kind, round(s.values["excitation.amplitude"], 6)) for s in curve.special_points]
    [('cusp', 0.054054)]
    """
    if branch is None:  # the branch the point was located on
        branch = getattr(point, "branch", None)
    ctx = _check_start(point, branch)
    fam2 = TwoParameterFamily(ctx.family, parameter)
    start, stop = _range(fam2, start, stop)
    step = ctx.step if step is None else options_of(StepControl, step, name="step")
    p2b = fam2.value_of_branch()
    pb = PROBLEMS[point.kind](fam2, ctx.harmonics, ctx.n_time, ctx.subharmonic, ctx.outputs,
                          np.asarray(point.coefficients, float).ravel(), point.value, p2b,
                          abs(ctx.stop - ctx.start), point.critical)  # fmt: skip
    U0 = np.concatenate([np.asarray(point.coefficients, float).ravel(), pb.aux0,
                         [point.value]])
    # Keller's corrector at fixed p₂ (undamped: a monotone line search on max(HB residual,
    # |g|) stalls when the HB part starts converged and the first step trades it for g)
    eng0 = Engine(pb, abs(stop - start), step, "bisection")
    eng0.set_scales(pb.state_of(U0, p2b))
    z0 = eng0.scale(U0, p2b)
    e2 = np.zeros(z0.size)
    e2[-1] = 1.0
    z, it, ok, _, _, r = eng0.correct(z0, e2)
    U = eng0.unscale(z)[0]
    if not ok:
        raise ConvergenceError(
            f"continue_bifurcation: the {point.kind} at {ctx.family.parameter} = "
            f"{point.value!r} did "
            f"not solve the extended system (relative residual {r:.3g} after {it} Newton "
            "iterations); locate it again with rl.continuation and a smaller step"
        )
    if p2b != start:
        default_points = StepControl.model_fields["max_points"].default
        lead_step = step.model_copy(update={"max_points": default_points})
        lead = Engine(pb, abs(start - p2b), lead_step, "bisection")
        pts, _, term = lead.run(U, p2b, start, first_iterations=it)
        if term != "reached stop":
            raise ConvergenceError(
                f"continue_bifurcation: the {point.kind} could not be carried from {parameter} = "
                f"{p2b!r} (the branch's) to start = {start!r}: "
                f"{_message(fam2, pts, term, min(p2b, start), max(p2b, start), start)}"
            )
        U, it = pts[-1].data.u, pts[-1].data.iterations
    eng = Engine(pb, abs(stop - start), step, "bisection")
    lo, hi = min(start, stop), max(start, stop)
    with reporter(progress, "continue_bifurcation", total=hi - lo, unit=fam2.unit) as report:
        pts, _, term = eng.run(U, start, stop, first_iterations=it, lo=lo, hi=hi,
                               positive=fam2.kind == "frequency", report=report,
                               label=parameter)  # fmt: skip
    codim2 = _Codim2(pb, eng, ctx.options.floquet_steps) if codimension_two else None
    return _curve(pb, eng, pts, term, _message(fam2, pts, term, lo, hi, stop), codim2)


def _special(pb: CurveProblem, eng: Engine, z, kind, index, conv, res, mu=None):
    """The :class:`SpecialPoint` at the engine's scaled point ``z``."""
    fam2 = pb.family
    U, p2 = eng.unscale(z)
    uh, p1 = pb.split(U)
    C = uh.reshape(pb.basis.m, -1)
    mults = None if mu is None else frozen_array(np.asarray(mu, complex), complex)
    return SpecialPoint(
        kind=kind, values={fam2.first.parameter: float(p1), fam2.parameter: float(p2)},
        index=index, coefficients=frozen_array(C), state=frozen_array(C[0] + C[1::2].sum(axis=0)),
        located_by="regula-falsi", converged=bool(conv), residual=float(res),
        multipliers=mults)  # fmt: skip


def _curve(pb: CurveProblem, eng: Engine, pts, term, message,
           codim2: _Codim2 | None = None) -> BifurcationCurve:  # fmt: skip
    """The result of the engine's points, cusps and the codimension-2 points of ``codim2``
    located between them."""
    fam2 = pb.family
    fam1 = fam2.first
    p1n, p2n = fam1.parameter, fam2.parameter
    D = [p.data for p in pts]
    special = []
    t1_ref = max(abs(float(p.t[-2])) for p in pts)
    for i in range(len(pts) - 1):
        a, b = pts[i], pts[i + 1]
        if "not-converged" in (a.status, b.status) or np.sign(a.t[-1]) == np.sign(b.t[-1]):
            continue
        found = _locate_extremum(eng, a, b)
        if found is None:
            continue
        z, conv, res, t = found
        # both parameters stationary: a cusp; the second alone: a turning point of the curve
        cusp = pb.kind == "fold" and abs(float(t[-2])) <= CUSP_RATIO * t1_ref
        special.append(_special(pb, eng, z, "cusp" if cusp else "extremum", i, conv, res))
    mus = None
    if codim2 is not None:
        found2, mus = codim2.locate(pts)
        special += [_special(pb, eng, z, kind, i, conv, res, mu)
                    for i, kind, z, conv, res, mu in found2]  # fmt: skip
        special.sort(key=lambda sp: sp.index)
    system = fam2.at(D[0].u[-1], D[0].p).system
    st = eng.st
    stats = {"points": len(pts), "rejected_steps": st.rejected, "newton_steps": st.newton,
             "time_total_s": st.t_total}  # fmt: skip
    units = {p1n: fam1.unit, p2n: fam2.unit}
    return BifurcationCurve(
        kind=pb.kind, parameters=(p1n, p2n), parameter_units=units,
        values={p1n: frozen_array([d.u[-1] for d in D]), p2n: frozen_array([d.p for d in D])},
        coefficients=frozen_array(np.stack([d.coefficients for d in D])),
        x0=frozen_array(np.stack([d.x0 for d in D])), state_names=system.state_names,
        state_units=system.state_units, harmonics=pb.basis.H, subharmonic=pb.k,
        residual=frozen_array([d.residual for d in D]),
        iterations=frozen_array([d.iterations for d in D], int),
        status=tuple(p.status for p in pts), special_points=tuple(special), termination=term,
        message=message, model_name=fam1.model.name, speed=float(system.speed), stats=stats,
        exponent_frequency_hz=frozen_array([d.u[pb.n_hb] / (2 * np.pi) for d in D])
        if pb.n_aux else None,
        multipliers=None if mus is None else frozen_array(mus, complex),
        units=units,
    )  # fmt: skip
