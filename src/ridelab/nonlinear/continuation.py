"""Pseudo-arclength continuation of periodic orbits (:func:`continuation`), with the
bifurcations located on the branch and branch switching at period doublings
(:func:`switch_branch`): the public entry points.

The work is done by three parts below these functions: the problem
(:class:`~ridelab.nonlinear.harmonic_balance.HBProblem` or
:class:`~ridelab.nonlinear.shooting.ShootingProblem`, on the recipe of
:class:`~ridelab.nonlinear.problem.ContinuationProblem`) of a one-parameter :class:`Family` of
forced systems; the engine (:mod:`ridelab.nonlinear.engine`: scaling, tangent predictor,
Keller's corrector, step control); and the bifurcation test functions and their location
(:mod:`ridelab.nonlinear.bifurcation`: folds by the minimally extended system, branch points,
period doublings and Neimark–Sacker points by regula falsi on the arclength).

Non-smooth laws (tyre lift-off, bump stops): the engine steps over the corners of the discrete
branch (``StepControl.kinks``, reported in ``Branch.kinks``); where harmonic balance still
stops with a step size underflow (near a grazing fold the discrete HB residual has gaps with no
root) the branch is followed by shooting for ``ContinuationOptions.handover_points`` points and
handed back to HB where its Newton converges on the same orbit (``Branch.handovers``). Pairs of
Neimark–Sacker, period-doubling or fold points closer than ``ContinuationOptions.cancel_pairs``
of the range (a multiplier that crosses and comes straight back at a kink) are removed from the
bifurcations and listed in ``Branch.cancelled``, with a line in ``Branch.warnings``.

:func:`switch_branch` starts the period-2 branch at a period doubling: the orbit is written over
two forcing periods (``2H`` harmonics of ``f/2k``), where the period doubling is a pitchfork
whose new direction is the null vector of the Jacobian restricted to the odd harmonics (HB) or
the multiplier −1 eigenvector (shooting). At a branch point the new direction is the
augmented Jacobian's null vector orthogonal to the old tangent.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from ridelab import validation as V
from ridelab.errors import (
    ConvergenceError,
    ParameterError,
    ParameterTypeError,
    UnknownParameterError,
)
from ridelab.model.params import parameter_fields
from ridelab.model.system import AssembledSystem, assemble, check_model
from ridelab.nonlinear.aft import Forcing, check_harmonics, fourier_basis
from ridelab.nonlinear.bifurcation import cancel_pairs
from ridelab.nonlinear.engine import Engine, Stats
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad, excitation_of
from ridelab.nonlinear.harmonic_balance import HBProblem
from ridelab.nonlinear.hb_options import ContinuationOptions, HBOptions, StepControl
from ridelab.nonlinear.problem import (
    TRANSIENT_PERIODS,
    PeriodicProblem,
    check_orbit,
    newton,
    solve_from,
    time_domain_coefficients,
)
from ridelab.nonlinear.shooting import ShootingProblem
from ridelab.options import moved_keywords, options_of
from ridelab.progress import Progress, reporter
from ridelab.threads import with_one_blas_thread

__all__ = ["continuation", "switch_branch", "StepControl", "ContinuationOptions", "Family",
           "PARAMETER_ALIASES"]  # fmt: skip


#: accepted spellings of the excitation parameters
PARAMETER_ALIASES = {
    "excitation.frequency_hz": "frequency",
    "frequency_hz": "frequency",
    "frequency": "frequency",
    "excitation.amplitude": "amplitude",
    "excitation.amplitude_n": "amplitude",
    "amplitude": "amplitude",
    "speed": "speed",
}


class Family:
    """A one-parameter family of forced systems: ``at(p) -> Forcing``.

    Parameters
    ----------
    model : VehicleModel
    parameter : str
        ``"excitation.frequency_hz"`` (Hz), ``"excitation.amplitude"`` (road m, or force N),
        ``"speed"`` (m/s) or a model parameter path ``"element.parameter"``.
    speed : float
        Vehicle speed, m/s (unless it is the parameter).
    excitation : HarmonicRoad or HarmonicForce or None
        The excitation (its amplitude is replaced when the amplitude is the parameter; None
        only then, for a road).
    frequency_hz : float or None
        Forcing frequency, Hz (unless it is the parameter).
    """

    def __init__(self, model, parameter: str, speed: float, excitation, frequency_hz):
        self.model, self.speed = model, speed
        self.excitation, self.frequency_hz = excitation, frequency_hz
        if not isinstance(parameter, str):
            raise ParameterTypeError(
                f"parameter = {V.short(parameter)!r} ({type(parameter).__name__}): expected a "
                "str such as 'excitation.frequency_hz' or 'suspension.k'"
            )
        self.parameter = parameter
        kind = PARAMETER_ALIASES.get(parameter)
        if kind is None and parameter.startswith("excitation."):
            raise UnknownParameterError(
                f"parameter = {parameter!r}: the excitation has the parameters "
                "'excitation.frequency_hz' (Hz) and 'excitation.amplitude' (m or N)"
            )
        if kind is None:
            model.get(parameter)  # UnknownParameterError naming the path and the known ones
            owner, pname = parameter.split(".", 1)
            part = {p.name: p for p in (*model.bodies, *model.elements)}[owner]
            meta = parameter_fields(part).get(pname)
            if meta is None:
                raise UnknownParameterError(
                    f"parameter = {parameter!r}: {pname!r} of {owner!r} is a switch, not a "
                    "real parameter: continuation needs a real one"
                )
            self.unit = meta.metadata["unit"]
            kind = "model"
        elif kind == "frequency":
            self.unit = "Hz"
        elif kind == "amplitude":
            self.unit = "N" if isinstance(excitation, HarmonicForce) else "m"
        else:
            self.unit = "m/s"
        self.kind = kind
        self._systems: dict[float, AssembledSystem] = {}

    def _system(self, model, speed) -> AssembledSystem:
        return assemble(model, speed=speed, require_stable=False)

    def at(self, p: float) -> Forcing:
        """The forced system at parameter value ``p``."""
        p = float(p)
        if self.kind == "frequency":
            return Forcing(self._system(self.model, self.speed), self.excitation, p)
        if self.kind == "amplitude":
            exc = self.excitation
            if isinstance(exc, HarmonicForce):
                exc = HarmonicForce(exc.port, abs(p), exc.phase + (np.pi if p < 0 else 0.0))
            else:
                phase = exc.phase if exc is not None else 0.0
                exc = HarmonicRoad(abs(p), phase + (np.pi if p < 0 else 0.0))
            return Forcing(self._system(self.model, self.speed), exc, self.frequency_hz)
        if self.kind == "speed":
            return Forcing(self._system(self.model, max(p, 0.0)), self.excitation,
                           self.frequency_hz)  # fmt: skip
        sysm = self._systems.get(p)
        if sysm is None:
            if len(self._systems) > 16:
                self._systems.clear()
            sysm = self._system(self.model.replace({self.parameter: p}), self.speed)
            self._systems[p] = sysm
        return Forcing(sysm, self.excitation, self.frequency_hz)


# --- public entry points ----------------------------------------------------------------------
@dataclass(frozen=True)
class _Context:
    """What :func:`switch_branch` needs to start a new branch from an old one."""

    model: object
    family: Family
    method: str
    harmonics: int
    n_time: int
    subharmonic: int
    outputs: tuple
    options: ContinuationOptions
    step: StepControl
    start: float
    stop: float


def _problem(ctx: _Context, p0) -> PeriodicProblem:
    o = ctx.options
    if ctx.method == "harmonic-balance":
        return HBProblem(ctx.family.at, fourier_basis(ctx.harmonics, ctx.n_time), p0,
                         ctx.subharmonic, ctx.outputs, o.floquet_steps,
                         hill=o.hill)  # fmt: skip
    return ShootingProblem(ctx.family.at, p0, ctx.subharmonic, ctx.outputs, o.floquet_steps,
                           ctx.harmonics, steps=o.shooting_steps)  # fmt: skip


def _start_guess(ctx: _Context, pb, p0, initial_state, initial_guess):
    """First guesses of the start point, in order."""
    forcing = ctx.family.at(p0)
    system = forcing.system
    out = []
    if initial_guess is not None:
        out.append(("initial_guess", lambda: pb.from_orbit(initial_guess)))
    if initial_state is not None:
        x0 = system.initial_state(initial_state)
    else:
        x0 = system.x_static
        out.append(("linear response", lambda: pb.guess(p0)))

    def td():
        C, st = time_domain_coefficients(forcing, x0, pb.k, ctx.harmonics,
                                         periods=TRANSIENT_PERIODS)
        return None if C is None else pb.from_coefficients(C, p0)

    out.append(("time domain", td))
    return out


def _range_and_forcing(parameter, start, stop, excitation, amplitude, frequency_hz):
    """``(start, stop, kind, excitation, frequency_hz)`` of a continuation in ``parameter``
    validated (``kind`` its alias class, None for a model path): a non-empty range, the range
    rules of frequencies and speeds, the excitation and the forcing frequency."""
    start = V.real("start", start)
    stop = V.real("stop", stop)
    if start == stop:
        raise ParameterError(
            f"stop = {stop!r}: must differ from start = {start!r} (the continuation range of "
            f"{parameter!r} is empty)"
        )
    kind = PARAMETER_ALIASES.get(parameter) if isinstance(parameter, str) else None
    if kind == "amplitude":
        exc = excitation
        if exc is not None:
            excitation_of(exc, None)
    else:
        exc = excitation_of(excitation, amplitude)
    if kind != "frequency":
        if frequency_hz is None:
            raise ParameterTypeError(
                f"frequency_hz = None: continuation in {parameter!r} needs the forcing "
                "frequency (Hz)"
            )
        frequency_hz = V.real("frequency_hz", frequency_hz, "Hz", "positive")
    else:
        for name, v in (("start", start), ("stop", stop)):
            if v <= 0:
                raise ParameterError(f"{name} = {v!r}: frequencies must be > 0 Hz")
    if kind == "speed":
        for name, v in (("start", start), ("stop", stop)):
            if v < 0:
                raise ParameterError(f"{name} = {v!r}: speeds must be >= 0 m/s")
    return start, stop, kind, exc, frequency_hz


def _start_point(ctx: _Context, pb: PeriodicProblem, initial_state, initial_guess):
    """The solved start point ``(u, iterations)`` from the first guesses in turn."""
    if initial_guess is not None:
        check_orbit("initial_guess", initial_guess)
    _check_cost(ctx.model, ctx.family.speed, ctx.method, ctx.options,
                ctx.harmonics * ctx.subharmonic)
    starts = _start_guess(ctx, pb, ctx.start, initial_state, initial_guess)
    best, tried = solve_from(pb, starts, ctx.start, tol=ctx.step.tol, max_iter=30)
    if best is None or not best[3]:
        raise ConvergenceError(
            f"continuation: the start point {ctx.family.parameter} = {ctx.start!r} did not "
            f"converge ({'; '.join(tried)}); give initial_state=… or initial_guess=…, or "
            "start elsewhere"
        )
    return best[0], best[2]


def _check_cost(model, speed: float, method: str, opts, harmonics: int) -> None:
    """Refuse a harmonic-balance branch whose orbits (``harmonics`` each) cost more than the
    limits (:meth:`HBOptions.check_cost`), before any point is computed."""
    if method == "harmonic-balance":
        system = assemble(model, speed=speed, require_stable=False)
        options_of(HBOptions, {"n_time": opts.n_time}).check_cost(
            system.n_x, harmonics, what="continuation")


@moved_keywords(ContinuationOptions)
@with_one_blas_thread
def continuation(
    model,
    parameter: str,
    start: float,
    stop: float,
    *,
    amplitude: float | None = None,
    frequency_hz: float | None = None,
    excitation=None,
    method: str = "harmonic-balance",
    harmonics: int = 16,
    subharmonic: int = 1,
    speed: float = 0.0,
    outputs=None,
    step: StepControl | dict | None = None,
    options: ContinuationOptions | dict | None = None,
    initial_state=None,
    initial_guess=None,
    progress: Progress = None,
):
    """Follow a branch of periodic orbits of a harmonically forced model from ``start`` to
    ``stop`` of a parameter, with Floquet stability on every point, Hill's where it can
    change (or on every point: ``options={"stability": "every-point"}``) and the
    bifurcations located (module docstring).

    Parameters
    ----------
    model : VehicleModel
        The model.
    parameter : str
        ``"excitation.frequency_hz"`` (Hz), ``"excitation.amplitude"`` (the road amplitude,
        m, or the force amplitude, N), ``"speed"`` (m/s, wheel delays) or a model parameter
        path such as ``"suspension.k3"`` (its unit).
    start, stop : float
        Parameter range, in the parameter's unit (Hz for the frequency, m for the amplitude,
        SI for a model path); the branch starts at ``start`` and ends when it reaches
        ``stop``.
    amplitude : float, optional
        Road amplitude, m (unless ``excitation`` is given or the amplitude is the parameter).
    frequency_hz : float, optional
        Forcing frequency, Hz (required unless the frequency is the parameter).
    excitation : HarmonicRoad or HarmonicForce, optional
        The excitation.
    method : {"harmonic-balance", "shooting"}
        HB (AFT) or shooting (Newton on ``x(T) − x(0)`` with the kernel's monodromy).
    harmonics : int
        H (>= 1): HB harmonics, or the harmonics kept in the shooting orbits' coefficients.
    subharmonic : int
        Orbit period in forcing periods.
    speed : float
        Vehicle speed, m/s.
    outputs : sequence of str, optional
        Outputs to record (default all).
    step : StepControl or dict, optional
        Step control (:class:`~ridelab.nonlinear.StepControl` defaults); its ``tol`` is also
        the start point's.
    options : ContinuationOptions or dict, optional
        The other numerical settings (:class:`~ridelab.nonlinear.ContinuationOptions`): AFT
        samples ``n_time`` (> 2H), Hill's multipliers ``hill`` and where (``stability``),
        RK4 steps per forcing period ``floquet_steps`` and ``shooting_steps``,
        ``locate_folds``, ``handover`` (to shooting where HB stops, or ``"none"``),
        ``handover_points`` and ``cancel_pairs`` (a fraction of the range).
    initial_state : mapping or array, optional
        Seed the start point from the steady state of a time-domain run from this state.
    initial_guess : PeriodicOrbit, optional
        Seed the start point from this orbit.
    progress : None, bool or callable
        :mod:`ridelab.progress`: ``True`` a bar or plain lines, a callable one
        :class:`~ridelab.progress.ProgressEvent` after every point (``done``: the parameter
        distance from ``start`` in the parameter's unit, ``total`` ``|stop − start|``).

    Returns
    -------
    Branch
        With ``kinks``, ``handovers``, ``cancelled`` and ``warnings`` (module docstring).

    Raises
    ------
    ParameterError
        ``start == stop``, H < 1, N <= 2H, a non-positive frequency, a bad option.
    UnknownParameterError
        An unknown parameter path.
    ConvergenceError
        The start point cannot be solved (later points that fail are reported in the branch).

    Examples
    --------
    >>> import numpy as np
    >>> import ridelab as rl
    >>> from ridelab.model import at
    >>> from ridelab.model.builders import forced_oscillator
    >>> from ridelab.nonlinear.forcing import HarmonicForce
    >>> duff = forced_oscillator(k1=1.0, k3=0.1, c=0.05)
    >>> force = HarmonicForce(at("mass"), 0.18, np.pi / 2)
    >>> br = rl.continuation(duff, "excitation.frequency_hz", 0.8 / (2 * np.pi),
    ...                      1.6 / (2 * np.pi), excitation=force, harmonics=5)
    >>> [(k, round(2 * np.pi * v, 5)) for k, v in br.bifurcations]
    [('fold', 1.2696), ('fold', 1.1157)]
    """
    check_model(model)
    method = V.choice("method", method, ("harmonic-balance", "shooting"))
    opts = options_of(ContinuationOptions, options, name="options")
    H, N = check_harmonics(harmonics, opts.n_time)
    k = V.integer("subharmonic", subharmonic, minimum=1)
    start, stop, kind, exc, frequency_hz = _range_and_forcing(
        parameter, start, stop, excitation, amplitude, frequency_hz)  # fmt: skip
    speed = V.real("speed", speed, "m/s", "nonnegative")
    step = options_of(StepControl, step, name="step")
    family = Family(model, parameter, speed, exc, frequency_hz)
    outs = family.at(start).system.outputs(outputs)
    ctx = _Context(model=model, family=family, method=method, harmonics=H, n_time=N,
                   subharmonic=k, outputs=outs, options=opts, step=step, start=start,
                   stop=stop)  # fmt: skip
    pb = _problem(ctx, start)
    u0, iterations = _start_point(ctx, pb, initial_state, initial_guess)
    eng = Engine(pb, abs(stop - start), step, opts.locate_folds, opts.stability)
    with reporter(progress, "continuation", total=abs(stop - start),
                  unit=family.unit) as report:  # fmt: skip
        fw = _follow(ctx, pb, eng, u0, iterations, report)
    return _branch(ctx, pb, eng, fw.pts, fw.bifs, fw.term, follow=fw)


@with_one_blas_thread
def switch_branch(branch, bifurcation, stop: float | None = None, *,
                  step: StepControl | dict | None = None, amplitude: float | None = None,
                  progress: Progress = None):  # fmt: skip
    """Start the new branch at a period doubling or a branch point of ``branch`` and follow
    it to ``stop`` (default the old branch's stop, or its start if that lies on the side
    where the new branch grows).

    At a period doubling the new branch is the period-2 one (module docstring). At a branch
    point (a symmetry-breaking pitchfork or a transcritical point) it has the old one's
    period; it leaves along the null vector of the augmented Jacobian orthogonal to the old
    tangent (:func:`ridelab.nonlinear.bifurcation.branch_point_start`). Where the model is
    symmetric and the new orbits break the half-period symmetry, ``Branch.warnings`` says so
    (:func:`ridelab.nonlinear.bifurcation.symmetry_breaking`).

    Parameters
    ----------
    branch : Branch
        A branch from :func:`continuation`.
    bifurcation : Bifurcation
        One of ``branch.bifurcations`` with kind ``"period-doubling"`` or ``"branch-point"``.
    stop : float, optional
        Where to stop, in the parameter's unit (Hz for the frequency, m for the amplitude).
    step : StepControl or dict, optional
        Step control (default the old branch's).
    amplitude : float, optional
        Size of the first step onto the new branch in the scaled coordinates, - (default the
        initial step); a negative one leaves the other way (the mirror half of a pitchfork).
    progress : None, bool or callable
        :mod:`ridelab.progress`, as :func:`continuation` (``done``: the parameter distance
        from the bifurcation).

    Returns
    -------
    Branch
        With ``subharmonic`` doubled (and 2H harmonics of ``f/2k`` for HB) at a period
        doubling; at a branch point ``stats["branch_point_<key>"]``: the singular values and
        the old tangent's share of the null space the direction came from.
    """
    from ridelab.nonlinear.bifurcation import branch_point_start, symmetry_breaking
    from ridelab.results.orbit import Bifurcation, Branch

    if not isinstance(branch, Branch) or branch.context is None:
        raise ParameterTypeError(
            f"branch = {V.short(branch)!r} ({type(branch).__name__}): expected a Branch from "
            "rl.continuation"
        )
    kinds = ("period-doubling", "branch-point")
    if not isinstance(bifurcation, Bifurcation) or bifurcation.kind not in kinds:
        raise ParameterError(
            f"bifurcation = {bifurcation!r}: expected a period-doubling or branch-point "
            "Bifurcation of the branch (where branch switching is implemented)"
        )
    ctx: _Context = branch.context
    step = ctx.step if step is None else options_of(StepControl, step, name="step")
    hb, p_bp, pd = ctx.method == "harmonic-balance", bifurcation.value, bifurcation.kind == kinds[0]
    ctx2 = _Context(**{**ctx.__dict__, "subharmonic": (1 + pd) * ctx.subharmonic,
                       "harmonics": (1 + pd) * ctx.harmonics if hb else ctx.harmonics,
                       "n_time": (1 + pd) * ctx.n_time if hb else ctx.n_time,
                       "step": step})  # fmt: skip
    pb = _problem(ctx2, p_bp)
    eng = Engine(pb, abs(ctx.stop - ctx.start), step, ctx.options.locate_folds,
                 ctx.options.stability)  # fmt: skip
    if pd:
        u_pd, phi = pb.doubling_direction(bifurcation, p_bp)
        eng.set_scales(pb.state_of(u_pd, p_bp))
        tau = np.concatenate([phi / eng.su, [0.0]])
        tau /= np.linalg.norm(tau)
    else:
        u_pd, tau, info = branch_point_start(eng, pb, branch, bifurcation)
    eps, z_pd = step.initial if amplitude is None else float(amplitude), eng.scale(u_pd, p_bp)
    z, it, ok, Ru, Rp, r = eng.correct(z_pd + eps * tau, tau)
    if not ok:
        raise ConvergenceError(
            f"switch_branch: no new orbit found next to the {bifurcation.kind} at "
            f"{bifurcation.value:.8g} (residual {r:.3g}); try a smaller amplitude"
        )
    u1, p1 = eng.unscale(z)
    if stop is None:
        side = p1 - p_bp
        stop = ctx.stop if (ctx.stop - p_bp) * side > 0 else ctx.start
    with reporter(progress, "switch_branch", total=abs(stop - p1),
                  unit=ctx.family.unit) as report:  # fmt: skip
        pts, bifs, term = eng.run(u1, p1, stop, t_ref=z - z_pd, first_iterations=it,
                                  lo=min(p_bp, stop), hi=max(p_bp, stop),
                                  positive=ctx.family.kind == "frequency", report=report,
                                  label=ctx.family.parameter, skip_first_bp=True)  # fmt: skip
    new = _branch(ctx2, pb, eng, pts, bifs, term)
    w = symmetry_breaking(new, pb, ctx.family.at(p_bp).system.x_static) if hb else None
    object.__setattr__(new, "warnings", (*new.warnings, *([w] if w else [])))
    bp = {} if pd else {f"branch_point_{k}": v for k, v in info.items()}
    object.__setattr__(new, "stats", MappingProxyType({**new.stats, **bp}))
    return new


# --- kinks: the hand-over to shooting -----------------------------------------------------
@dataclass
class _Followed:
    """The points of one continuation, its segments joined (:func:`_follow`)."""

    pts: list = field(default_factory=list)
    bifs: list = field(default_factory=list)
    kinks: list = field(default_factory=list)  # (global index, engine record, method)
    handovers: list = field(default_factory=list)  # (first, last, reason)
    methods: list = field(default_factory=list)  # per point
    term: str = "max points"

    def add(self, method, pts, bifs, kinks, term) -> None:
        """Append a segment whose first point repeats the last one kept (dropped), its
        indices and arclengths shifted onto the branch."""
        off = max(len(self.pts) - 1, 0)
        s_off = self.pts[-1].s if self.pts else 0.0
        new = pts[1:] if self.pts else pts
        self.pts += [replace(q, s=q.s + s_off) for q in new]
        self.methods += [method] * len(new)
        self.bifs += [replace(b, index=b.index + off, arclength=b.arclength + s_off)
                      for b in bifs]  # fmt: skip
        self.kinks += [(k["index"] + off, k, method) for k in kinks]
        self.term = term

    def drop_failed(self) -> None:
        """Drop the last point where it did not converge (a hand-over replaces it)."""
        if self.pts and self.pts[-1].status != "converged":
            self.pts.pop()
            self.methods.pop()


def _x0_direction(eng: Engine, pts) -> np.ndarray:
    """The direction of travel of ``(x(0), p)`` at the last of the HB points ``pts``, in
    the engine's per-state and parameter scales: the secant from the previous point (the
    tangent at a point next to a kink is the Jacobian's of one side), the tangent when there
    is only one."""
    s = eng._s_state
    if len(pts) < 2:
        du = pts[-1].t[:-1] * eng.su
        dC = du.reshape(-1, s.size)
        return np.concatenate([(dC[0] + dC[1::2].sum(axis=0)) / s, [pts[-1].t[-1]]])
    a, b = pts[-2].data, pts[-1].data
    return np.concatenate([(b.x0 - a.x0) / s, [(b.p - a.p) / eng.sp]])


def _shoot_from(ctx: _Context, spb, d):
    """The shooting orbit of the HB orbit ``d`` (PointData): Newton from its ``x(0)``, else
    from the state after 100 periods from it (a stable orbit that HB truncates coarsely),
    kept when it is the same orbit within HB's truncation (30 % of the amplitude):
    ``(x0, iterations)`` or None."""
    amp = np.sqrt(np.sum(d.coefficients[1:] ** 2, axis=0))
    scale = np.maximum(amp, 1e-3 * amp.max())
    tries = [lambda: d.x0]

    def td():
        C, st = time_domain_coefficients(ctx.family.at(d.p), d.x0, ctx.subharmonic, 1,
                                         periods=100)  # fmt: skip
        return None if C is None else spb.from_coefficients(C)

    tries.append(td)
    for make in tries:
        x = make()
        if x is None:
            continue
        us, _, its, ok, _ = newton(spb, x, d.p, tol=ctx.step.tol, max_iter=30)
        if ok and np.max(np.abs(us - d.x0) / scale) <= 0.3:
            return us, its
    return None


def _hand_back(ctx: _Context, pb, eng: Engine, spts, agree: float = 1e-2):
    """HB orbits at the last two converged shooting points (the same orbits to ``agree`` of
    the amplitude): ``(u, p, iterations, t_ref)`` of the last, or None."""
    good = [q for q in spts if q.status == "converged"]
    # the direction from a point a few steps back (at a stall the last steps are tiny and
    # the secant of two HB solutions there is noise)
    out = []
    for q in (good[max(len(good) - 6, 0)], good[-1]) if len(good) > 1 else ():
        u0 = pb.from_coefficients(q.data.coefficients)
        u, r, it, ok, _ = newton(pb, u0, q.data.p, tol=ctx.step.tol, max_iter=30)
        if not ok:
            return None
        x0 = pb.point(u, q.data.p, it, True, hill=False, stability=False).x0
        amp = np.sqrt(np.sum(q.data.coefficients[1:] ** 2, axis=0))
        if np.max(np.abs(x0 - q.data.x0) / np.maximum(amp, 1e-3 * amp.max())) > agree:
            return None
        out.append((u, q.data.p, it))
    if len(out) < 2:
        return None
    (u1, p1, _), (u2, p2, it2) = out
    eng.set_scales(np.maximum(pb.state_of(u2, p2), eng._s_state))
    t = eng.scale(u2, p2) - eng.scale(u1, p1)
    n = float(np.linalg.norm(t))
    return None if n == 0.0 else (u2, p2, it2, t / n)


def _follow(ctx: _Context, pb, eng: Engine, u0, iterations, report) -> _Followed:
    """The branch from the solved start ``u0``: HB (or shooting) by the engine, and where
    HB stops with a step size underflow (a kink it cannot pass: the discrete residual of a
    non-smooth law jumps where an AFT sample crosses the switching surface, and near a
    fold no root is left on one side) a shooting segment of ``handover_points`` points from
    the last converged HB point, then HB again from the shooting orbit (when its Newton
    converges to the same orbit at the last two shooting points), as often as needed."""
    opts, step = ctx.options, ctx.step
    kw = {"lo": min(ctx.start, ctx.stop), "hi": max(ctx.start, ctx.stop),
          "positive": ctx.family.kind == "frequency", "report": report,
          "label": ctx.family.parameter}  # fmt: skip
    fw = _Followed()
    pts, bifs, term = eng.run(u0, ctx.start, ctx.stop, first_iterations=iterations, **kw)
    fw.add(ctx.method, pts, bifs, eng.kinks, term)
    if ctx.method != "harmonic-balance" or opts.handover == "none":
        return fw
    spb, seng, reason, seg = None, None, "", opts.handover_points
    while fw.term in ("step size underflow", "max points") and len(fw.pts) < step.max_points:
        room = step.max_points - len(fw.pts) + 1
        kw["report"] = _offset_report(report, ctx, fw.pts[-1].data.p)
        if fw.term == "step size underflow" and fw.methods[-1] == "harmonic-balance":
            fw.drop_failed()
            a = fw.pts[-1]
            reason = f"harmonic balance: step size underflow at {pts[-1].data.p:.8g}"
            if spb is None:
                spb = ShootingProblem(ctx.family.at, a.data.p, ctx.subharmonic, ctx.outputs,
                                      opts.floquet_steps, ctx.harmonics,
                                      steps=opts.shooting_steps)  # fmt: skip
            got = _shoot_from(ctx, spb, a.data)
            if got is None:
                break
            us, its = got
            seng = Engine(spb, eng.sp, step, eng.locate)
            t_ref = _x0_direction(eng, fw.pts[-2:])
            first = len(fw.pts) - 1
        elif fw.methods[-1] == "shooting" and seng is not None:
            # the segment is done (max points): HB back where it is the same orbit to 1 %;
            # shooting stalled too (a corner of its RK4 map): HB back where it is the same
            # orbit to 5 % (HB beyond that is its truncation's branch, not the model's)
            stalled = fw.term == "step size underflow"
            back = _hand_back(ctx, pb, eng, pts, 5e-2 if stalled else 1e-2)
            if stalled and back is None:
                break
            if stalled:
                fw.drop_failed()
            if back is not None:
                fw.handovers.append((first, len(fw.pts) - 1, reason))
                ub, pb_, itb, t_ref = back
                n0 = len(eng.kinks)
                eng.step = step.model_copy(update={"max_points": room})
                pts, bifs, term = eng.run(ub, pb_, ctx.stop, t_ref=t_ref,
                                          first_iterations=itb, **kw)  # fmt: skip
                eng.step = step
                fw.add("harmonic-balance", pts, bifs, eng.kinks[n0:], term)
                # HB that fails again at once: longer shooting segments from now on
                seg = 2 * seg if len(pts) < 4 and term == "step size underflow" else seg
                continue
            a = fw.pts[-1]
            us, its, t_ref = a.data.u, a.data.iterations, a.t
        else:
            break
        n0 = len(seng.kinks)
        upd: dict = {"max_points": min(seg + 1, room)}
        if len(fw.pts) > 1 and fw.methods[-1] == "shooting":
            # going on: from the last step's length, not the initial step (a restart with a
            # long step next to a fold of a non-smooth law jumps onto another piece)
            last = float(fw.pts[-1].s - fw.pts[-2].s)
            upd["initial"] = float(np.clip(last, step.minimum, step.maximum))
        seng.step = step.model_copy(update=upd)
        going_on = len(fw.pts) > 1 and fw.methods[-1] == "shooting"
        pts, bifs, term = seng.run(us, a.data.p, ctx.stop, t_ref=t_ref, first_iterations=its,
                                   tangent=a.t if going_on else None, **kw)  # fmt: skip
        fw.add("shooting", pts, bifs, seng.kinks[n0:], term)
        _merge_stats(eng, seng)
    if fw.methods and fw.methods[-1] == "shooting" and seng is not None:
        fw.handovers.append((first, len(fw.pts) - 1, reason))
    return fw


def _offset_report(report, ctx: _Context, p_seg: float):
    """The progress reporter of a segment that starts at ``p_seg`` (the engine reports the
    distance from its own start)."""
    if report is None:
        return None
    base, total = abs(p_seg - ctx.start), abs(ctx.stop - ctx.start)

    def seg_report(done, label=""):
        report(min(base + done, total), label=label)

    return seg_report


def _merge_stats(eng: Engine, other: Engine) -> None:
    """Add the work of ``other`` since the last merge to ``eng``'s counters."""
    done = getattr(other, "_merged", Stats())
    for name in ("newton", "rejected", "t_aft", "t_solve", "t_stability", "t_locate",
                 "t_total"):  # fmt: skip
        setattr(eng.st, name, getattr(eng.st, name) + getattr(other.st, name)
                - getattr(done, name))  # fmt: skip
    other._merged = replace(other.st)  # type: ignore[attr-defined]


def _reports(ctx: _Context, fw: _Followed | None, bifs):
    """``(bifurcations, cancelled, kinks, handovers, warnings)`` of a followed branch."""
    from ridelab.results.orbit import Handover, Kink

    within = ctx.options.cancel_pairs * abs(ctx.stop - ctx.start)
    cancelled: list = []
    warnings = []
    for kind in ("neimark-sacker", "period-doubling", "fold"):
        bifs, gone = cancel_pairs(bifs, within, kind)
        cancelled += gone
        if gone:
            warnings.append(
                f"{len(gone) // 2} {kind} pair(s) cancelled (both within {within:.3g} "
                f"{ctx.family.unit}: " + ", ".join(f"{b.value:.8g}" for b in gone)
                + "); see Branch.cancelled")  # fmt: skip
    cancelled.sort(key=lambda b: b.arclength)
    if fw is None:
        return bifs, cancelled, (), (), tuple(warnings)
    P = [q.data.p for q in fw.pts]
    kinks = tuple(Kink(value=float(k["p"]), index=int(i), reason=k["reason"],
                       angle=float(k["angle"]), residual=float(k["residual"]),
                       step=float(k["step"]), method=m) for i, k, m in fw.kinks)  # fmt: skip
    hos = tuple(Handover(start=float(P[a]), stop=float(P[b]), first=int(a), last=int(b),
                         method="shooting", reason=r) for a, b, r in fw.handovers)  # fmt: skip
    for h in hos:
        warnings.append(f"{ctx.family.parameter} {h.start:.6g} → {h.stop:.6g}: followed by "
                        f"shooting ({h.reason})")  # fmt: skip
    bridges = {k.index for k in kinks if k.reason == "bridge"}
    for b in bifs:
        if b.kind == "fold" and bridges & {b.index - 1, b.index, b.index + 1}:
            warnings.append(f"fold at {b.value:.8g}: next to a gap of the branch that a longer "
                            "step bridged (a kink); confirm it with method='shooting'")  # fmt: skip
    return bifs, cancelled, kinks, hos, tuple(warnings)


def _branch(ctx: _Context, pb, eng: Engine, pts, bifs, term, follow: _Followed | None = None):
    """The Branch result of the engine's points (and of the segments that ``follow`` joined:
    the kinks stepped over and the hand-overs to shooting)."""
    from ridelab.results.orbit import Branch

    bifs, cancelled, kinks, handovers, warnings = _reports(ctx, follow, bifs)

    fam = ctx.family
    system = fam.at(pts[0].data.p).system
    om = system.output_map(ctx.outputs)
    D = [p.data for p in pts]
    freq = np.array([d.p if fam.kind == "frequency" else fam.frequency_hz for d in D])
    n_x = system.n_x

    def stack_mu(attr):
        rows = [getattr(d, attr) for d in D]
        w = max((r.size for r in rows), default=0)
        out = np.full((len(rows), w), np.nan + 0j)
        for i, r in enumerate(rows):
            out[i, : r.size] = r
        return out

    fl = stack_mu("floquet")
    if fl.shape[1] != n_x and fl.shape[1]:
        fl = fl[:, :n_x]
    st = eng.st
    n_newton = max(st.newton, 1)
    work = getattr(pb, "work", {"t_floquet": 0.0, "t_hill": 0.0, "n_floquet": 0, "n_hill": 0})
    stats = {
        "points": len(pts),
        "kinks": len(kinks),
        "shooting_points": sum(h.last - h.first for h in handovers),
        "rejected_steps": st.rejected,
        "newton_steps": st.newton,
        "time_total_s": st.t_total,
        "time_linear_solve_s": st.t_solve,
        "time_aft_s": st.t_aft,
        "time_stability_s": work["t_floquet"] + work["t_hill"],
        "time_floquet_s": work["t_floquet"],
        "time_hill_s": work["t_hill"],
        "time_point_analysis_s": st.t_stability,
        "floquet_evaluations": work["n_floquet"],
        "hill_evaluations": work["n_hill"],
        "hill_points": int(sum(d.hill.size > 0 for d in D)),
        "coarse_floquet_points": int(sum(getattr(d, "coarse", False) for d in D)),
        "time_location_s": st.t_locate,
        "solve_share_of_newton_step": st.t_solve / max(st.t_solve + st.t_aft, 1e-300),
        "aft_share_of_newton_step": st.t_aft / max(st.t_solve + st.t_aft, 1e-300),
        "time_per_newton_step_s": (st.t_solve + st.t_aft) / n_newton,
    }
    branch = Branch(
        parameter=fam.parameter, parameter_unit=fam.unit,
        values=np.array([d.p for d in D]), arclength=np.array([p.s for p in pts]),
        method=ctx.method, subharmonic=ctx.subharmonic, n_harmonics=ctx.harmonics,
        state_names=system.state_names, state_units=system.state_units, outputs=om.names,
        units=dict(om.units), frequency_hz=freq,
        coefficients=np.stack([d.coefficients for d in D]),
        output_coefficients=np.stack([d.output_coefficients for d in D]),
        x0=np.stack([d.x0 for d in D]), residual=np.array([d.residual for d in D]),
        iterations=np.array([d.iterations for d in D]), status=tuple(p.status for p in pts),
        floquet_multipliers=fl, hill_multipliers=stack_mu("hill"),
        stability_disagreement=np.array([d.disagreement for d in D]),
        return_error=np.array([d.return_error for d in D]),
        bifurcations=tuple(sorted(bifs, key=lambda b: b.arclength)), termination=term, stats=stats,
        kinks=kinks, handovers=handovers, cancelled=tuple(cancelled), warnings=warnings,
        model_name=fam.model.name, speed=system.speed,
        excitation=fam.at(pts[0].data.p).excitation.describe(),
        context=ctx,
    )  # fmt: skip
    for b in branch.bifurcations:  # each point knows its branch (continue_bifurcation)
        object.__setattr__(b, "branch", branch)
    return branch
