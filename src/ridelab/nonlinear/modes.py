"""Nonlinear normal modes: the backbone of a mode — the periodic orbits of the undamped,
unforced model continued from a linear mode in amplitude by harmonic balance
(:func:`backbone`).

The conservative model (:func:`conservative_model`) keeps the model's springs, masses and
gravity and removes everything that dissipates: the damping parameters of each element type
are set to zero (:data:`DAMPING_PARAMETERS`) and the road is held at rest. Element types
without a conservative part (hysteretic Bouc–Wen springs, MR dampers, actuators: anything
with internal states) and bodies with a state-dependent mass are refused with a
:class:`~ridelab.errors.ModelError` naming them.

The orbit ``x(t) = [q, q̇]`` is the harmonic-balance series of :mod:`ridelab.nonlinear.aft`
(``H`` harmonics of the unknown orbit frequency ``ω``), solved on the AFT residual of the
conservative system. A free oscillation has two more unknowns than a forced one — the
frequency ``ω`` and the time origin — and, being one of a family, a degenerate residual: the
family is unfolded by a mass-proportional damping term ``−ξ q̇`` with ``ξ`` (1/s) an unknown
(Muñoz-Almaraz et al., *Physica D* 181, 2003; the "extended periodic motion concept" of
Krack, 2015), which the energy balance ``ξ ∮ q̇ᵀ M q̇ dt = 0`` makes zero on every orbit of the
conservative system (it is reported as :attr:`~ridelab.results.backbone.Backbone.unfolding`,
a check). With ``damped=True`` the model keeps its damping and ``ξ`` balances it: the extended
periodic motion concept, whose ``−ξ/(2ω)`` is the amplitude-dependent modal damping ratio.
The unknowns ``u = [C, ω, ξ]`` are closed by

- the phase condition: the leading DOF's velocity is zero at ``t = 0`` (a turning point),
- the amplitude condition: the leading DOF's deviation from static equilibrium at ``t = 0``
  equals the continuation parameter ``a`` (m or rad),

so that :class:`BackboneProblem` is a square
:class:`~ridelab.nonlinear.problem.ContinuationProblem` that the pseudo-arclength engine
(:mod:`ridelab.nonlinear.engine`) follows in ``a``, folds and branch points (internal
resonances) included.

The energy (J) of each orbit is ``½ q̇ᵀ M q̇`` plus the elements' potential
``Σ_e ∫_{δ_s}^{δ} f_e(s) ds`` (adaptive Gauss–Kronrod quadrature of the element laws,
:func:`scipy.integrate.quad_vec`) less the work of gravity ``F_gᵀ (q − q_s)``, zero at the
static equilibrium; its relative variation over the orbit is reported too.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ridelab import validation as V
from ridelab.errors import ConvergenceError, ModelError, ParameterError, ParameterTypeError
from ridelab.model.elements.registry import kind_of
from ridelab.model.system import AssembledSystem, assemble, check_model
from ridelab.nonlinear.aft import AFTSystem, Forcing, check_harmonics, fourier_basis, outputs_of
from ridelab.nonlinear.engine import Engine
from ridelab.nonlinear.forcing import HarmonicRoad
from ridelab.nonlinear.hb_options import ContinuationOptions, HBOptions, StepControl
from ridelab.nonlinear.problem import ContinuationProblem, PointData, newton
from ridelab.options import options_of
from ridelab.progress import Progress, reporter
from ridelab.threads import with_one_blas_thread

__all__ = ["backbone", "conservative_model", "linear_mode", "orbit_energy", "BackboneProblem",
           "DAMPING_PARAMETERS"]  # fmt: skip

#: per registered element type: the parameters that dissipate (set to 0 in the conservative
#: model); a type not listed has no conservative part and is refused
DAMPING_PARAMETERS: dict[str, tuple[str, ...]] = {
    "LinearSpringDamper": ("c",),
    "PolynomialSpring": (),
    "PolynomialDamper": ("c1", "c2", "c3", "c1_bump", "c2_bump", "c3_bump"),
    "CubicSpringDamper": ("c",),
    "Tyre": ("c", "c_v1", "c_v2", "c_v3"),
    "SemiActiveDamper": ("c_min", "c_max", "c_sky", "c_ground"),
}


def conservative_model(model):
    """The undamped model: every element's damping parameters set to zero
    (:data:`DAMPING_PARAMETERS`), springs, masses and gravity kept.

    Parameters
    ----------
    model : VehicleModel
        The model.

    Returns
    -------
    VehicleModel
        ``model.replace(...)`` with the damping parameters at 0 (the name gets the suffix
        ``"-undamped"``).

    Raises
    ------
    ModelError
        An element type with no conservative part (internal states: Bouc–Wen hysteresis, MR
        dampers, actuators), or whose force still depends on the rate without its damping
        parameters, or a body with a state-dependent mass.
    """
    check_model(model)
    changes = {}
    for el in model.elements:
        kind = kind_of(el).name
        params = DAMPING_PARAMETERS.get(kind)
        if params is None or el.n_states:
            raise ModelError(
                f"element {el.name!r} ({kind}): has no undamped (conservative) part — its "
                "force is hysteretic or controlled; the backbone is defined for springs, "
                f"dampers and tyres ({', '.join(DAMPING_PARAMETERS)}); replace it by its "
                "elastic part to compute one"
            )
        for p in params:
            if getattr(el, p) is not None:
                changes[f"{el.name}.{p}"] = 0.0
    out = model.replace(changes, name=f"{model.name}-undamped")
    d = np.array([-0.3, -0.01, 0.0, 0.02, 0.4])
    for el in out.elements:  # the rate must have gone out of every law
        f_v = el.force(d[:, None], np.array([-2.0, 0.5, 3.0])[None, :])
        if not np.allclose(f_v, el.force(d[:, None], 0.0), rtol=1e-12, atol=0.0):
            raise ModelError(
                f"element {el.name!r} ({kind_of(el).name}): its force still depends on the "
                "deflection rate with the damping parameters at zero; no conservative part"
            )
    for b in out.bodies:
        if any(any(mp) for mp in b.mass_polynomials()):
            raise ModelError(
                f"body {b.name!r}: has a state-dependent mass; the equations m(r) q̈ = … of "
                "such a body are not those of a conservative system (no backbone)"
            )
    return out


def linear_mode(system: AssembledSystem, mode: int):
    """Linear mode ``mode`` of the conservative system about its equilibrium: ``(ω₀ in rad/s,
    shape over the DOFs)`` of ``K φ = ω₀² M φ`` (ascending ``ω₀``)."""
    lin = system.linear()
    w2, phi = sla.eigh(lin.K, lin.M)
    n = w2.size
    if not 0 <= mode < n:
        raise ParameterError(f"mode = {mode!r}: must be in 0 … {n - 1} (the model has {n} "
                             "DOFs, modes ascending in frequency)")  # fmt: skip
    if w2[mode] <= 0:
        raise ModelError(
            f"mode {mode}: ω² = {w2[mode]:.6g} rad²/s² <= 0 — the static equilibrium is not "
            "stable in this mode (a rigid-body or unstable mode); no backbone starts from it"
        )
    return float(np.sqrt(w2[mode])), phi[:, mode]


class BackboneProblem(ContinuationProblem):
    """The backbone as a continuation problem in the leading DOF's amplitude ``a``
    (module docstring): ``u = [C.ravel(), ω, ξ]``.

    Parameters
    ----------
    system : AssembledSystem
        The conservative system (no internal states).
    basis : FourierBasis
        Harmonics and AFT samples.
    lead : int
        Index of the leading DOF.
    omega0 : float
        Linear frequency of the mode, rad/s (the scale of ``ω`` and ``ξ``).
    outputs : tuple of str
        Outputs to record.
    """

    def __init__(self, system: AssembledSystem, basis, lead: int, omega0: float,
                 outputs) -> None:  # fmt: skip
        self.system, self.basis, self.lead, self.w0 = system, basis, lead, omega0
        self.outputs = outputs
        self.aft = AFTSystem(Forcing(system, HarmonicRoad(0.0), omega0 / (2 * np.pi)), basis)
        self.nx = system.n_x
        self.nd = system.n_dof
        self.n = basis.m * self.nx + 2
        self.vel = np.zeros(self.nx)
        self.vel[self.nd : 2 * self.nd] = 1.0
        self.g0 = basis.G[0]  # the series at t = 0
        self.dg0 = basis.G[0] @ basis.D  # its phase derivative at t = 0
        self.q_s = float(system.x_static[lead])

    def split(self, u):
        """``(C (m, n_x), ω rad/s, ξ 1/s)`` of the unknowns."""
        u = np.asarray(u, float)
        return u[:-2].reshape(self.basis.m, self.nx), float(u[-2]), float(u[-1])

    def _rows(self, C, w, xi, p, R_aft):
        R = R_aft + (w - self.aft.omega) * (self.basis.D @ C) + xi * C * self.vel
        j = self.lead
        phase = self.w0 * (self.dg0 @ C[:, j])
        amp = self.w0 * (self.g0 @ C[:, j] - self.q_s - p)
        return np.concatenate([R.ravel(), [phase, amp]])

    def residual(self, u, p):
        C, w, xi = self.split(u)
        R, ok = self.aft.residual(C)
        return self._rows(C, w, xi, p, R), ok

    def linearize(self, u, p):
        C, w, xi = self.split(u)
        R, Ju, ok = self.aft.linearize(C)
        m, nx, j = self.basis.m, self.nx, self.lead
        J = np.zeros((self.n, self.n))
        J[:-2, :-2] = Ju + (w - self.aft.omega) * self.basis.kron_d(nx)
        J[np.arange(m * nx), np.arange(m * nx)] += xi * np.tile(self.vel, m)
        J[:-2, -2] = (self.basis.D @ C).ravel()
        J[:-2, -1] = (C * self.vel).ravel()
        J[-2, j : m * nx : nx] = self.w0 * self.dg0
        J[-1, j : m * nx : nx] = self.w0 * self.g0
        return self._rows(C, w, xi, p, R), J, ok

    def parameter_derivative(self, u, p, R0=None):
        """``∂R/∂a``: only the amplitude condition depends on ``a``."""
        out = np.zeros(self.n)
        out[-1] = -self.w0
        return out

    def relative(self, R, u, p):
        """``‖R‖ / ‖ω D C‖`` over all rows (the constraints in the units of the rates)."""
        C, w, _ = self.split(u)
        den = max(float(np.linalg.norm(w * (self.basis.D @ C))), 1e-300)
        return float(np.linalg.norm(R)) / den

    def state_of(self, u, p=None):
        C = np.asarray(u, float)[:-2].reshape(self.basis.m, self.nx)
        return np.sqrt(np.sum(C[1:] ** 2, axis=0))

    def direction_scale(self, du):
        return self.state_of(du)

    def expand(self, s):
        return np.concatenate([np.tile(s, self.basis.m), [self.w0, self.w0]])

    def guess(self, a, shape) -> np.ndarray:
        """The linear mode of shape ``shape`` (over the DOFs) at amplitude ``a``."""
        C = np.zeros((self.basis.m, self.nx))
        C[0] = self.system.x_static
        phi = shape / shape[self.lead]
        C[1, : self.nd] = a * phi
        C[2, self.nd : 2 * self.nd] = -self.w0 * a * phi
        return np.concatenate([C.ravel(), [self.w0, 0.0]])

    def point(self, u, p, iterations, converged, R_u=None, *, hill=True,
              stability=True) -> PointData:  # fmt: skip
        C, w, _ = self.split(u)
        R, _ = self.residual(u, p)
        _, X, XD, F = self.aft.samples(C)
        Y = np.zeros((X.shape[0], 0))
        if self.outputs:  # a model may define none
            om = self.system.output_map(self.outputs)
            Y = outputs_of(self.system, om, X, XD, F, self.aft.R, self.aft.RD)
        empty = np.zeros(0, complex)
        return PointData(
            u=np.array(u, float), p=float(p), x0=C[0] + C[1::2].sum(axis=0),
            coefficients=C.copy(), output_coefficients=self.basis.P @ Y,
            t=self.basis.theta / w, states=X, output_values=Y,
            residual=self.relative(R, u, p), iterations=int(iterations),
            converged=bool(converged), floquet=empty, floquet_status=0, hill=empty,
            return_error=np.nan, disagreement=np.nan,
        )  # fmt: skip


def orbit_energy(system: AssembledSystem, X: np.ndarray) -> np.ndarray:
    """Energy (J) of the conservative system at sampled states ``X`` (N, n_x), zero at the
    static equilibrium (module docstring)."""
    from scipy.integrate import quad_vec

    nd = system.n_dof
    q, qd = X[:, :nd], X[:, nd : 2 * nd]
    kinetic = 0.5 * np.sum(system.mass * qd**2, axis=1)
    q_s = system.equilibrium.q
    d_s = system.static_deflection
    delta = (q - q_s) @ system.G.T  # deflection changes (road at rest)
    els = system.model.elements
    speed = system.speed

    def integrand(s):
        f = np.column_stack([
            el.force(d_s[e] + s * delta[:, e], 0.0, speed=speed, static=d_s[e])
            for e, el in enumerate(els)
        ])  # fmt: skip
        return (f * delta).ravel()

    scale = float(np.max(np.abs(delta), initial=0.0)) * float(
        np.max(np.abs(system.static_force), initial=1.0)) + 1e-300  # fmt: skip
    elastic, _ = quad_vec(integrand, 0.0, 1.0, epsabs=1e-15 * scale, epsrel=1e-13)
    potential = elastic.reshape(delta.shape).sum(axis=1) - (q - q_s) @ system.gravity_force
    return kinetic + potential


def _leading_dof(system, shape, dof) -> int:
    if dof is None:
        share = shape * (system.mass * shape)  # kinetic-energy share of each DOF
        return int(np.argmax(share))
    if not isinstance(dof, str) or dof not in system.dof_names:
        raise ParameterError(f"dof = {dof!r}: must be one of the model's DOFs "
                             f"({', '.join(system.dof_names)})")  # fmt: skip
    j = system.dof_names.index(dof)
    if abs(shape[j]) < 1e-8 * float(np.max(np.abs(shape))):
        raise ParameterError(f"dof = {dof!r}: does not move in this mode (its shape "
                             "component is zero); choose a DOF that does")  # fmt: skip
    return j


def _range(start, stop):
    if stop is None:
        raise ParameterTypeError("stop = None: give the amplitude of the leading DOF where the "
                                 "backbone ends (m or rad)")  # fmt: skip
    stop = V.real("stop", stop, "m or rad", "positive")
    start = 1e-3 * stop if start is None else V.real("start", start, "m or rad", "positive")
    if start == stop:
        raise ParameterError(f"stop = {stop!r}: must differ from start = {start!r} (the "
                             "amplitude range is empty)")  # fmt: skip
    return start, stop


@with_one_blas_thread
def backbone(
    model,
    mode: int = 0,
    start: float | None = None,
    stop: float | None = None,
    harmonics: int = 16,
    *,
    dof: str | None = None,
    speed: float = 0.0,
    outputs=None,
    damped: bool = False,
    step: StepControl | dict | None = None,
    options: ContinuationOptions | dict | None = None,
    progress: Progress = None,
):
    """The backbone of a mode: the free periodic orbits of the undamped, unforced model
    continued in amplitude from the linear mode by harmonic balance (module docstring).

    Parameters
    ----------
    model : VehicleModel
        The model; its damping is removed (:func:`conservative_model`) and the road held at
        rest; the orbits oscillate about its static equilibrium (gravity included).
    mode : int
        Index of the linear mode of the undamped system about the static equilibrium,
        ascending in frequency (0: the lowest).
    start, stop : float
        Amplitude range of the leading DOF, m (or rad for a rotation DOF): its deviation
        from the static equilibrium at the turning point ``t = 0`` of the orbit (where its
        velocity is zero; for an orbit symmetric about the equilibrium, its largest
        deviation). Both > 0; the backbone starts at ``start`` from the linear mode shape
        (keep it small against the nonlinearity: default ``1e-3·stop``) and ends at ``stop``.
    harmonics : int
        Harmonics H of the orbit frequency (>= 1).
    dof : str, optional
        The leading DOF (``"body.z"`` …); default the DOF with the largest share of the
        mode's kinetic energy.
    speed : float
        Vehicle speed, m/s (speed-dependent tyre stiffness; the road stays at rest).
    outputs : sequence of str, optional
        Outputs to record (default all of the model).
    damped : bool
        False (default): the backbone of the conservative model. True: the extended periodic
        motion concept (Krack, *Comput. Struct.* 154, 2015): the model's damping is kept and
        balanced by the unfolding term ``−ξ q̇``, whose value gives the amplitude-dependent
        modal damping ratio :attr:`~ridelab.results.backbone.Backbone.damping_ratio`
        ``= −ξ/(2ω)`` (exact for a linear mode with mass-proportional damping, an
        energy-balance approximation otherwise); the energy is then that of the conservative
        part along the orbit.
    step : StepControl or dict, optional
        Step control of the continuation (:class:`~ridelab.nonlinear.StepControl`); its
        ``tol`` is the relative residual of a converged orbit, -.
    options : ContinuationOptions or dict, optional
        Its ``n_time`` (AFT samples, > 2H) and ``locate_folds`` apply (no stability is
        computed: the orbits of a conservative system are never asymptotically stable).
    progress : None, bool or callable
        :mod:`ridelab.progress` (``done``: the amplitude distance from ``start``, m or rad).

    Returns
    -------
    Backbone
        Frequency (Hz), energy (J), harmonics and peaks of every state and output along the
        amplitude (:class:`~ridelab.results.backbone.Backbone`).

    Raises
    ------
    ModelError
        An element with no conservative part, an unstable or rigid-body mode.
    ParameterError
        A bad mode, range, DOF, H or option.
    ConvergenceError
        The first orbit (at ``start``) does not converge.

    Examples
    --------
    >>> import numpy as np
    >>> import ridelab as rl
    >>> from ridelab.model.builders import forced_oscillator
    >>> duff = forced_oscillator(k1=1.0, k3=0.5, c=0.05)
    >>> bb = rl.nonlinear.backbone(duff, start=0.01, stop=1.0, harmonics=8)
    >>> round(float(2 * np.pi * bb.frequency_hz[-1]), 6)  # ω at a = 1 m, rad/s
    1.170781
    """
    check_model(model)
    mode = V.integer("mode", mode, minimum=0)
    start, stop = _range(start, stop)
    opts = options_of(ContinuationOptions, options, name="options")
    H, N = check_harmonics(harmonics, opts.n_time)
    speed = V.real("speed", speed, "m/s", "nonnegative")
    step = options_of(StepControl, step, name="step")
    cons = conservative_model(model)  # also refuses what has no conservative part
    damped = V.boolean("damped", damped)
    system = assemble(model if damped else cons, speed=speed, require_stable=False)
    options_of(HBOptions, {"n_time": opts.n_time}).check_cost(system.n_x, H, what="backbone")
    w0, shape = linear_mode(system, mode)
    lead = _leading_dof(system, shape, dof)
    pb = BackboneProblem(system, fourier_basis(H, N), lead, w0, system.outputs(outputs))
    u0, r, it, ok, _ = newton(pb, pb.guess(start, shape), start, tol=step.tol, max_iter=30)
    if not ok:
        raise ConvergenceError(
            f"backbone: the orbit at start = {start!r} did not converge from the linear mode "
            f"(residual {r:.3g} after {it} iterations); start at a smaller amplitude"
        )
    eng = Engine(pb, abs(stop - start), step, opts.locate_folds)
    with reporter(progress, "backbone", total=abs(stop - start),
                  unit=system.state_units[lead]) as report:  # fmt: skip
        pts, bifs, term = eng.run(u0, start, stop, first_iterations=it, positive=True,
                                  report=report, label="amplitude")  # fmt: skip
    return _result(model, system, pb, mode, w0, pts, bifs, term, speed, damped)


def _result(model, system, pb: BackboneProblem, mode, w0, pts, bifs, term, speed, damped):
    """The Backbone result of the engine's points."""
    from ridelab.results.backbone import Backbone

    lead, H = pb.lead, pb.basis.H
    data = [p.data for p in pts]
    energy, spread = [], []
    for d in data:
        E = orbit_energy(system, d.states)
        energy.append(float(np.mean(E)))
        spread.append(float(np.ptp(E)) / max(abs(float(np.mean(E))), 1e-300))
    U = np.stack([d.u for d in data])
    names, units, y0 = (), {}, np.zeros(0)
    if pb.outputs:
        om = system.output_map(pb.outputs)
        names, units, y0 = om.names, dict(om.units), np.asarray(om.y0, float)
    return Backbone(
        mode=mode, leading_dof=system.dof_names[lead], leading_unit=system.state_units[lead],
        linear_frequency_hz=w0 / (2 * np.pi), amplitude=np.array([d.p for d in data]),
        frequency_hz=U[:, -2] / (2 * np.pi), unfolding=U[:, -1],
        energy=np.array(energy), energy_variation=np.array(spread),
        state_names=system.state_names, state_units=system.state_units,
        x_static=system.x_static, outputs=names, units=units, output_static=y0,
        coefficients=np.stack([d.coefficients for d in data]),
        output_coefficients=np.stack([d.output_coefficients for d in data]),
        residual=np.array([d.residual for d in data]),
        status=tuple(p.status for p in pts), n_harmonics=H, termination=term,
        bifurcations=tuple((b.kind, float(b.value)) for b in bifs),
        model_name=model.name, speed=speed, damped=damped,
    )  # fmt: skip
