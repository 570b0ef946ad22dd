"""Pseudo-arclength continuation of periodic orbits, with bifurcation detection, location and
branch switching at period doublings.

The unknowns ``u`` of a method (the HB coefficients, or the shooting initial state) and the
parameter ``p`` are scaled, ``û = u / s_u`` and ``p̂ = p / |stop − start|``, with ``s_u`` the
oscillation amplitude of each state (the largest met so far, at least its linear growth over
the range and 1e-3 of the largest state). In these variables the branch is followed by a
tangent predictor ``ẑ + ds·t`` and Keller's corrector (Newton on ``R(u, p) = 0`` with
``t·(ẑ − ẑ_pred) = 0``). The step adapts to the Newton iterations (``target_iterations``) and
is halved when the tangent turns by more than ``max_angle``, the corrector fails or moves
further than the step; a point that cannot be reached with the smallest step is kept in the
branch with its residual and the status ``"not-converged"`` and the continuation stops there.

Bifurcations, detected between consecutive points and located on the branch:

fold
    the parameter component of the tangent changes sign; located by the minimally extended
    system (Govaerts): ``R(u, p) = 0`` with ``g(u, p) = 0``, ``g`` the border of
    ``[R_u b; cᵀ 0][v; g] = [0; 1]``, solved by Newton with ``g_z = −wᵀ R_zu v`` from two
    Jacobians ``(J(z + hv)ᵀ w − J(z − hv)ᵀ w)/2h``;
branch point
    the determinant of the augmented Jacobian ``[R_u R_p; tᵀ]`` changes sign without a fold
    (a symmetry-breaking pitchfork or a transcritical point; multiplier +1);
period doubling
    a real Floquet multiplier crosses −1 (``Re Π(1 + μ)`` changes sign);
Neimark–Sacker
    a complex pair crosses the unit circle (the count of unstable complex multipliers
    changes);

the last three are located by regula falsi (Illinois) on the test function along the
arclength, every evaluation a corrected orbit. :func:`switch_branch` starts the period-2 branch
at a period doubling: the orbit is written over two forcing periods (``2H`` harmonics of
``f/2k``), where the period doubling is a pitchfork whose new direction is the null vector of
the Jacobian restricted to the odd harmonics (HB) or the multiplier −1 eigenvector (shooting).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ridelab import validation as V
from ridelab.errors import (
    ConvergenceError,
    ParameterError,
    ParameterTypeError,
    UnknownParameterError,
)
from ridelab.model.params import parameter_fields
from ridelab.model.system import AssembledSystem, assemble, check_model
from ridelab.nonlinear import stability as S
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad, excitation_of
from ridelab.nonlinear.harmonic_balance import (
    DEFAULT_TOL,
    Forcing,
    HBProblem,
    PeriodicProblem,
    check_harmonics,
    check_orbit,
    fourier_basis,
    newton,
    solve_from,
    time_domain_coefficients,
)
from ridelab.threads import with_one_blas_thread

__all__ = ["continuation", "switch_branch", "StepControl", "Family", "PARAMETER_ALIASES"]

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


@dataclass(frozen=True)
class StepControl:
    """Step control of the pseudo-arclength continuation (scaled arclength: the parameter
    range counts 1, every state its oscillation amplitude).

    Parameters
    ----------
    initial : float
        First step, - (> 0).
    minimum : float
        Smallest step before the continuation gives up, - (> 0).
    maximum : float
        Largest step, - (>= initial).
    max_points : int
        Most points on the branch.
    target_iterations : int
        Newton iterations per point the step aims at (fewer: the step grows, up to ×2).
    max_angle : float
        Largest turn of the tangent between two points, rad (a larger one halves the step).
    tol : float
        Relative residual of a converged point, -.
    max_iter : int
        Newton iterations per corrector.
    """

    initial: float = 0.02
    minimum: float = 1e-7
    maximum: float = 0.08
    max_points: int = 2000
    target_iterations: int = 4
    max_angle: float = 0.25
    tol: float = DEFAULT_TOL
    max_iter: int = 12

    def __post_init__(self) -> None:
        for name in ("initial", "minimum", "maximum", "max_angle", "tol"):
            object.__setattr__(self, name, V.real(f"step.{name}", getattr(self, name), "-",
                                                  "positive"))  # fmt: skip
        for name, lo in (("max_points", 2), ("target_iterations", 1), ("max_iter", 2)):
            object.__setattr__(self, name, V.integer(f"step.{name}", getattr(self, name), lo))
        if not self.minimum <= self.initial <= self.maximum:
            raise ParameterError(
                f"step = StepControl(minimum={self.minimum!r}, initial={self.initial!r}, "
                f"maximum={self.maximum!r}): must satisfy minimum <= initial <= maximum"
            )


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


@dataclass
class _Point:
    """A point of the branch being followed (scaled variables of the engine)."""

    z: np.ndarray  # scaled (û, p̂)
    t: np.ndarray  # unit tangent (scaled)
    s: float  # arclength
    data: object  # PointData
    det_sign: float
    logdet: float
    status: str = "converged"


@dataclass
class _Stats:
    """Work counters (times in s)."""

    newton: int = 0
    rejected: int = 0
    t_aft: float = 0.0
    t_solve: float = 0.0
    t_stability: float = 0.0
    t_locate: float = 0.0
    t_total: float = 0.0


class _Engine:
    """The continuation of one problem in scaled variables (module docstring)."""

    def __init__(self, problem: PeriodicProblem, sp: float, step: StepControl,
                 locate: str) -> None:  # fmt: skip
        self.pb, self.sp, self.step, self.locate = problem, sp, step, locate
        self.st = _Stats()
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

    def rescale(self, pt: _Point) -> None:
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

    def make_point(self, z, t_ref, it, Ru, Rp, s, hill=True):
        t, sign, logdet = self.tangent(Ru, Rp, t_ref)
        u, p = self.unscale(z)
        t0 = time.perf_counter()
        data = self.pb.point(u, p, it, True, Ru, hill=hill)
        self.st.t_stability += time.perf_counter() - t0
        return _Point(z=z, t=t, s=s, data=data, det_sign=sign, logdet=logdet)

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

    # --- the loop ------------------------------------------------------------------------
    def run(self, u0, p0, p_stop, *, t_ref=None, first_iterations=0, lo=None, hi=None,
            positive=False, progress=None, skip_first_bp=False):  # fmt: skip
        """Follow the branch from the solved ``(u0, p0)`` towards ``p_stop``."""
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
        self.set_scales(np.maximum(self.pb.state_of(u0, p0), growth))
        z0 = self.scale(u0, p0)
        if t_ref is None:
            t_ref = np.zeros(z0.size)
            t_ref[-1] = sgn
        pts = [self.make_point(z0, t_ref, first_iterations, Ru, Rp, 0.0)]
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
            t_new = None
            # a corrector that moves further than the step, or needs many iterations, may
            # have jumped to another branch: retry with a shorter step
            small = ds <= 4 * step.minimum
            okc = okc and (moved <= ds or small) and (it <= 2 * step.target_iterations or small)
            if okc:
                t_new, sign, logdet = self.tangent(Ru, Rp, a.t)
                angle = float(np.arccos(np.clip(t_new @ a.t, -1.0, 1.0)))
                if angle > step.max_angle and ds > 2 * step.minimum:
                    okc = False
            if not okc:
                self.st.rejected += 1
                ds *= 0.5
                if ds < step.minimum:
                    # report the last iterate (the predictor if it diverged), not converged
                    u, p = self.unscale(z if np.all(np.isfinite(z)) else z_pred)
                    data = self.pb.point(u, p, it, False, None, hill=False, stability=False)
                    pts.append(_Point(z=z, t=a.t, s=a.s + ds, data=data, det_sign=a.det_sign,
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
            b = self.make_point(z, a.t, it, Ru, Rp, a.s + float(np.linalg.norm(z - a.z)))
            t0 = time.perf_counter()
            bifs += S.detect(self, a, b, len(pts) - 1,
                             skip_bp=skip_first_bp and len(pts) == 1)
            self.st.t_locate += time.perf_counter() - t0
            pts.append(b)
            self.rescale(b)
            if progress is not None:
                progress(float(b.data.p))
            pb_ = float(b.data.p)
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
    floquet_steps: int | None
    shooting_steps: int | None
    hill: bool
    step: StepControl
    locate: str
    start: float
    stop: float


def _problem(ctx: _Context, p0, *, subharmonic=None, harmonics=None, n_time=None):
    k = ctx.subharmonic if subharmonic is None else subharmonic
    H = ctx.harmonics if harmonics is None else harmonics
    N = ctx.n_time if n_time is None else n_time
    if ctx.method == "harmonic-balance":
        return HBProblem(ctx.family.at, fourier_basis(H, N), p0, k, ctx.outputs,
                         ctx.floquet_steps, hill=ctx.hill)  # fmt: skip
    from ridelab.nonlinear.shooting import ShootingProblem

    return ShootingProblem(ctx.family.at, p0, k, ctx.outputs, ctx.floquet_steps, H,
                           steps=ctx.shooting_steps)  # fmt: skip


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
        C, st = time_domain_coefficients(forcing, x0, pb.k, ctx.harmonics, periods=300)
        return None if C is None else pb.from_coefficients(C, p0)

    out.append(("time domain", td))
    return out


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
    n_time: int | None = None,
    subharmonic: int = 1,
    speed: float = 0.0,
    outputs=None,
    step: StepControl | None = None,
    initial_state=None,
    initial_guess=None,
    hill: bool = True,
    floquet_steps: int | None = None,
    shooting_steps: int | None = None,
    locate_folds: str = "extended",
    progress: Callable[[float], None] | None = None,
):
    """Follow a branch of periodic orbits of a harmonically forced model from ``start`` to
    ``stop`` of a parameter, with Floquet and Hill stability on every point and the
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
    n_time : int, optional
        AFT samples (> 2H; default the smallest power of two > 4H).
    subharmonic : int
        Orbit period in forcing periods.
    speed : float
        Vehicle speed, m/s.
    outputs : sequence of str, optional
        Outputs to record (default all).
    step : StepControl, optional
        Step control (:class:`StepControl` defaults).
    initial_state : mapping or array, optional
        Seed the start point from the steady state of a time-domain run from this state.
    initial_guess : PeriodicOrbit, optional
        Seed the start point from this orbit.
    hill : bool
        Hill's multipliers on every HB point (Floquet is always computed).
    floquet_steps : int, optional
        RK4 steps per forcing period of the monodromy (default ``|λ|_max·h <= 0.02``, >= 200).
    shooting_steps : int, optional
        RK4 steps per forcing period of shooting (default as ``floquet_steps``).
    locate_folds : {"extended", "bisection"}
        Fold location: the minimally extended system (default) or regula falsi on the
        tangent's parameter component.
    progress : callable, optional
        Called with the parameter value after every point.

    Returns
    -------
    Branch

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
    locate_folds = V.choice("locate_folds", locate_folds, ("extended", "bisection"))
    H, N = check_harmonics(harmonics, n_time)
    k = V.integer("subharmonic", subharmonic, minimum=1)
    start = V.real("start", start)
    stop = V.real("stop", stop)
    if start == stop:
        raise ParameterError(
            f"stop = {stop!r}: must differ from start = {start!r} (the continuation range of "
            f"{parameter!r} is empty)"
        )
    speed = V.real("speed", speed, "m/s", "nonnegative")
    step = StepControl() if step is None else step
    if not isinstance(step, StepControl):
        raise ParameterTypeError(
            f"step = {V.short(step)!r} ({type(step).__name__}): expected "
            "rl.nonlinear.StepControl(...)"
        )
    for name, steps in (("floquet_steps", floquet_steps), ("shooting_steps", shooting_steps)):
        if steps is not None:
            V.integer(name, steps, minimum=4)
    kind = PARAMETER_ALIASES.get(parameter) if isinstance(parameter, str) else None
    if kind == "amplitude":
        exc = excitation if excitation is not None else None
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
    family = Family(model, parameter, speed, exc, frequency_hz)
    system = family.at(start).system
    outs = system.outputs(outputs)
    ctx = _Context(model=model, family=family, method=method, harmonics=H, n_time=N,
                   subharmonic=k, outputs=outs, floquet_steps=floquet_steps,
                   shooting_steps=shooting_steps, hill=hill, step=step,
                   locate=locate_folds, start=start, stop=stop)  # fmt: skip
    pb = _problem(ctx, start)
    if initial_guess is not None:
        check_orbit("initial_guess", initial_guess)
    best, tried = solve_from(pb, _start_guess(ctx, pb, start, initial_state, initial_guess),
                             start, tol=step.tol, max_iter=30)  # fmt: skip
    sol = (best[0], best[2]) if best is not None and best[3] else None
    if sol is None:
        raise ConvergenceError(
            f"continuation: the start point {parameter} = {start!r} did not converge "
            f"({'; '.join(tried)}); give initial_state=… or initial_guess=…, or start "
            "elsewhere"
        )
    eng = _Engine(pb, abs(stop - start), step, locate_folds)
    pts, bifs, term = eng.run(sol[0], start, stop, first_iterations=sol[1],
                              positive=kind == "frequency", progress=progress)  # fmt: skip
    return _branch(ctx, pb, eng, pts, bifs, term, subharmonic=k, harmonics=H)


@with_one_blas_thread
def switch_branch(branch, bifurcation, stop: float | None = None, *, step=None,
                  amplitude: float | None = None, progress=None):  # fmt: skip
    """Start the period-2 branch at a period doubling of ``branch`` and follow it to ``stop``
    (default the old branch's stop, or its start if that lies on the side where the new
    branch grows).

    Parameters
    ----------
    branch : Branch
        A branch from :func:`continuation`.
    bifurcation : Bifurcation
        One of ``branch.bifurcations`` with kind ``"period-doubling"``.
    stop : float, optional
        Where to stop, in the parameter's unit (Hz for the frequency, m for the amplitude).
    step : StepControl, optional
        Step control (default the old branch's).
    amplitude : float, optional
        Size of the first step onto the new branch in the scaled coordinates, - (default the
        initial step).
    progress : callable, optional
        Called with the parameter value after every point.

    Returns
    -------
    Branch
        With ``subharmonic`` doubled (and 2H harmonics of ``f/2k`` for HB).
    """
    from ridelab.results.orbit import Bifurcation, Branch

    if not isinstance(branch, Branch) or branch.context is None:
        raise ParameterTypeError(
            f"branch = {V.short(branch)!r} ({type(branch).__name__}): expected a Branch from "
            "rl.continuation"
        )
    if not isinstance(bifurcation, Bifurcation) or bifurcation.kind != "period-doubling":
        raise ParameterError(
            f"bifurcation = {bifurcation!r}: expected a period-doubling Bifurcation of the "
            "branch (branch switching is implemented at period doublings)"
        )
    ctx: _Context = branch.context
    step = ctx.step if step is None else step
    k2 = 2 * ctx.subharmonic
    H2 = 2 * ctx.harmonics if ctx.method == "harmonic-balance" else ctx.harmonics
    N2 = 2 * ctx.n_time if ctx.method == "harmonic-balance" else ctx.n_time
    ctx2 = _Context(**{**ctx.__dict__, "subharmonic": k2, "harmonics": H2, "n_time": N2,
                       "step": step})  # fmt: skip
    p_pd = bifurcation.value
    pb = _problem(ctx2, p_pd)
    u_pd, phi = pb.doubling_direction(bifurcation, p_pd)
    sp = abs(ctx.stop - ctx.start)
    eng = _Engine(pb, sp, step, ctx.locate)
    eng.set_scales(pb.state_of(u_pd, p_pd))
    tau = np.concatenate([phi / eng.su, [0.0]])
    tau /= np.linalg.norm(tau)
    eps = step.initial if amplitude is None else float(amplitude)
    z_pd = eng.scale(u_pd, p_pd)
    z, it, ok, Ru, Rp, r = eng.correct(z_pd + eps * tau, tau)
    if not ok:
        raise ConvergenceError(
            f"switch_branch: no period-{k2} orbit found next to the period doubling at "
            f"{bifurcation.value:.8g} (residual {r:.3g}); try a smaller amplitude"
        )
    u1, p1 = eng.unscale(z)
    if stop is None:
        side = p1 - p_pd
        stop = ctx.stop if (ctx.stop - p_pd) * side > 0 else ctx.start
    pts, bifs, term = eng.run(u1, p1, stop, t_ref=z - z_pd, first_iterations=it,
                              lo=min(p_pd, stop), hi=max(p_pd, stop),
                              positive=ctx.family.kind == "frequency", progress=progress,
                              skip_first_bp=True)  # fmt: skip
    return _branch(ctx2, pb, eng, pts, bifs, term, subharmonic=k2, harmonics=H2)


def _branch(ctx, pb, eng, pts, bifs, term, *, subharmonic, harmonics):
    from ridelab.results.orbit import Branch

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
    stats = {
        "points": len(pts),
        "rejected_steps": st.rejected,
        "newton_steps": st.newton,
        "time_total_s": st.t_total,
        "time_linear_solve_s": st.t_solve,
        "time_aft_s": st.t_aft,
        "time_stability_s": st.t_stability,
        "time_location_s": st.t_locate,
        "solve_share_of_newton_step": st.t_solve / max(st.t_solve + st.t_aft, 1e-300),
        "aft_share_of_newton_step": st.t_aft / max(st.t_solve + st.t_aft, 1e-300),
        "time_per_newton_step_s": (st.t_solve + st.t_aft) / n_newton,
    }
    return Branch(
        parameter=fam.parameter, parameter_unit=fam.unit,
        values=np.array([d.p for d in D]), arclength=np.array([p.s for p in pts]),
        method=ctx.method, subharmonic=subharmonic, n_harmonics=harmonics,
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
        model_name=ctx.model.name, speed=system.speed,
        excitation=fam.at(pts[0].data.p).excitation.describe(),
        context=ctx,
    )  # fmt: skip

