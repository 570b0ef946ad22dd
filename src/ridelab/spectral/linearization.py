"""Gaussian equivalent (statistical) linearization on a spectral road — seed 000's iteration.

Start from the system linearized at the static equilibrium; then repeat

1. PEM on the current linear system → covariances of every nonlinear element's
   ``(δ, δ̇, z…)`` (from the state covariance through the element's port vectors
   ``δ = g·q + h·r``);
2. each element's Gaussian equivalent-linear coefficients from the element contract
   (``Element.equivalent_linear``: Wen's closed form for Bouc–Wen n = 1, Gauss–Hermite / Stein
   otherwise, with the element's mean deflection);
3. relaxation ``p ← λ·G(p) + (1 − λ)·p`` (seed 000 eq 27) and a new linear system,

until the relative change of the coefficients (seed 000 eq 26, every coefficient group
separately: ``‖G(p)_g − p_g‖ / ‖G(p)_g‖ < tol`` for g ∈ {k, c, f0, kz, rate_d, rate_v, rate_z})
is below ``tol``. Mean deflections of asymmetric elements are updated with the mean-force
balance ``Σ g_e (E[f_e] − f_e,static) = 0`` (quasi-Newton with the static tangent stiffness).
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal

import numpy as np

from ridelab import validation as V
from ridelab.errors import ConvergenceError, EquilibriumError, ParameterTypeError
from ridelab.model.assembly import LinearSystem
from ridelab.model.elements.base import GaussianStats, Linearization, standard_gauss_hermite
from ridelab.model.system import AssembledSystem, assemble
from ridelab.model.vehicle import VehicleModel
from ridelab.options import IterationOptions, moved_keywords, options_of
from ridelab.progress import Progress, reporter
from ridelab.results.random import GROUPS as _GROUPS
from ridelab.results.random import EquivalentLinearization
from ridelab.road.spectral import SpectralRoad
from ridelab.spectral.pem import SOLVERS, modal_decomposition
from ridelab.spectral.response import (
    PEMCovariance,
    _method_grid,
    check_grid_cost,
    check_road,
    check_stable,
    response_from_system,
    road_pseudo_excitations,
    road_speed,
    spectral_outputs,
    warn_grid_coverage,
    warn_grid_resolution,
)
from ridelab.threads import with_one_blas_thread

__all__ = ["EquivalentLinearization", "equivalent_linearization", "coefficient_change"]


#: a control element's sensor and command coefficients, iterated beside ``_GROUPS``
_SENSOR_GROUPS = ("ks", "cs", "ku", "rate_ys", "rate_vs", "rate_u")
_ALL_GROUPS = (*_GROUPS, *_SENSOR_GROUPS)


def _coefficient(lin: Linearization, group: str):
    """One coefficient group of ``lin`` (the sensor-rate groups with None as zeros)."""
    if group in ("rate_ys", "rate_vs", "rate_u"):
        return lin.sensor_rates()[("rate_ys", "rate_vs", "rate_u").index(group)]
    return getattr(lin, group)


def coefficient_change(
    new: dict[str, Linearization], old: dict[str, Linearization], names: Sequence[str]
) -> float:
    """Largest relative change of a coefficient group, ``max_g ‖new_g − old_g‖/‖new_g‖`` (-)."""
    eps = 0.0
    for g in _ALL_GROUPS:
        sq_new = sq_diff = 0.0
        for n in names:
            a, b = _coefficient(new[n], g), _coefficient(old[n], g)
            if isinstance(a, float) and isinstance(b, float):  # k, c, f0: no array overhead
                sq_new += a * a
                sq_diff += (a - b) * (a - b)
                continue
            if np.shape(a) != np.shape(b):
                return np.inf
            if np.size(a) == 0:
                continue
            a, b = np.asarray(a, float), np.asarray(b, float)
            sq_new += float(np.vdot(a, a))
            sq_diff += float(np.vdot(a - b, a - b))
        if sq_new > 0:
            eps = max(eps, float(np.sqrt(sq_diff / sq_new)))
        elif sq_diff > 0:
            eps = np.inf
    return float(eps)


#: the non-Gaussianity index above which the equivalent linearization warns
NON_GAUSSIAN_WARNING = 0.1


def nonlinearity_index(element, stats: GaussianStats, speed: float, static: float) -> float:
    """How far an element's law is from linear in its Gaussian inputs: the share of the
    variance of its force and internal-state rates that the best linear fit in
    ``(δ, δ̇, z…)`` leaves unexplained, ``1 − R²`` (0 for a linear law, -), by Gauss–Hermite
    quadrature (order 9 per variable, up to four variables)."""
    mean = np.asarray(stats.mean, float)
    cov = np.asarray(stats.cov, float)
    size = mean.size
    n = min(size, 4)
    # the quadrature's variables: the first four, or for an element reading its sensors
    # (last two rows y_s, v_s) the last four (an actuator's law does not read δ)
    first = size - n if element.sensor_statistics else 0
    sel = slice(first, first + n)
    u, w = standard_gauss_hermite(9, n)
    lam, vec = np.linalg.eigh(0.5 * (cov[sel, sel] + cov[sel, sel].T))
    x = mean[sel, None] + (vec * np.sqrt(np.clip(lam, 0.0, None))) @ u
    full = np.repeat(mean[:, None], x.shape[1], axis=1)  # the others kept at their mean
    full[sel] = x
    ns = element.n_states
    d, v, z = full[0], full[1], (full[2 : 2 + ns].T if ns else None)
    sensors = {}
    if element.sensor_statistics:
        sensors = {"y": full[2 + ns], "ydot": full[3 + ns]}
    values = [np.asarray(element.force(d, v, z, speed=speed, static=static, **sensors), float)]
    if ns:
        values.extend(np.asarray(element.state_rate(d, v, z, **sensors), float).T)
    X = np.column_stack([np.ones(x.shape[1]), x.T])
    worst = 0.0
    for y in values:
        var = float(w @ (y - w @ y) ** 2)
        if var <= 1e-300:
            continue
        coef, *_ = np.linalg.lstsq(X * np.sqrt(w)[:, None], y * np.sqrt(w), rcond=None)
        worst = max(worst, float(w @ (y - X @ coef) ** 2) / var)
    return worst


def _output_means(system, outputs, coeffs, nonlinear, mu_q) -> np.ndarray:
    """Output means ``S·E[s] + y0`` with the mean signals ``E[q − q_s] = μ_q`` and
    ``E[f − f_s]`` (the equivalent laws' mean forces for the nonlinear elements, the tangent
    force change ``k g·μ_q`` for the linear ones)."""
    names = system.element_names
    nl = {e.name for e in nonlinear}
    df = np.array([
        coeffs[e].f0 - system.static_force[i] if e in nl else coeffs[e].k * (system.G[i] @ mu_q)
        for i, e in enumerate(names)
    ])  # fmt: skip
    sig = system.signals(dq=mu_q, df=df)
    om = system.output_map(outputs)
    return om.S @ sig + om.y0


def _blend(new: Linearization, old: Linearization, lam: float) -> Linearization:
    if lam == 1.0:
        return new
    kw: dict[str, Any] = {}
    for g in _ALL_GROUPS:
        a, b = _coefficient(new, g), _coefficient(old, g)
        if np.shape(a) != np.shape(b):
            return new
        kw[g] = lam * np.asarray(a) + (1.0 - lam) * np.asarray(b)
        if g in ("k", "c", "f0", "ks", "cs", "ku"):
            kw[g] = float(kw[g])
    return Linearization(**kw)


def _element_rows(sys: LinearSystem, name: str, lin: Linearization, g, h, sensors=None):
    """Rows ``(C, D)`` giving ``(δ, δ̇, z…)`` deviations of an element from ``x`` and ``u``,
    then ``(y_s, v_s)`` where ``sensors = (GS, HS, GSv, HSv)`` rows are given."""
    n, nz, nr = sys.n_dof, len(sys.state_names), sys.n_inputs
    nx = 2 * n + nz
    ns = lin.n_states
    extra = 0 if sensors is None else 2
    C = np.zeros((2 + ns + extra, nx))
    D = np.zeros((2 + ns + extra, 2 * nr))
    if sensors is not None:
        gs, hs, gsv, hsv = sensors
        C[2 + ns, :n], D[2 + ns, :nr] = gs, hs
        C[3 + ns, n : 2 * n], D[3 + ns, nr:] = gsv, hsv
    C[0, :n], D[0, :nr] = g, h
    C[1, n : 2 * n], D[1, nr:] = g, h
    if ns:
        # full states z = T a + t δ, with a the states the linear system kept
        T, t = sys.state_maps[name]
        cols = sys.state_columns(name)
        for j in range(ns):
            C[2 + j] = t[j] * C[0]
            D[2 + j] = t[j] * D[0]
            for k, col in enumerate(cols):
                C[2 + j, 2 * n + col] += T[j, k]
    return C, D


def _iteration_covariances(sys: LinearSystem, covariance, outputs, rows, solver):
    """``(variance of the outputs, covariance of the element rows)`` of one iteration: one
    :class:`~ridelab.spectral.response.PEMCovariance` of the outputs and every nonlinear
    element's ``(δ, δ̇, z…)`` rows, no PSD formed. Raises :class:`EquilibriumError` when the
    linear system is unstable."""
    A, _ = sys.state_space()
    modal = modal_decomposition(A) if A.size else None
    check_stable(modal[0] if modal else np.zeros(0), sys.model.name)
    Cy, Dy = sys.output_matrices(list(outputs))
    C = np.vstack([Cy, *(r[0] for r in rows)])
    D = np.vstack([Dy, *(r[1] for r in rows)])
    cov = covariance(sys, C, D, solver=solver, modal=modal)
    ny = len(outputs)
    return np.clip(np.diag(cov)[:ny], 0.0, None), cov[ny:, ny:]


def _reporting(report, tol: float, callback):
    """The iteration callback: one progress event per iteration, then the user's callback."""

    def step(entry: dict) -> None:
        report(entry["iteration"], label=f"ε = {entry['epsilon']:.3g} (tol {tol:g})")
        if callback is not None:
            callback(entry)

    return step


# one BLAS-thread limit over all the iterations: their small dense products are fastest
# single-threaded, and one limit costs less than one per iteration
@moved_keywords(IterationOptions)
@with_one_blas_thread
def equivalent_linearization(
    model: VehicleModel,
    road: SpectralRoad,
    *,
    speed: float,
    f,
    outputs: Sequence[str] | None = None,
    options: IterationOptions | Mapping[str, Any] | None = None,
    solver: Literal["auto", "modal", "solve", "loop"] = "auto",
    coherence=None,
    update_means: bool = True,
    raise_on_failure: bool = True,
    callback: Callable[[dict], None] | None = None,
    check: Callable[..., Mapping[str, Any]] | None = None,
    progress: Progress = None,
) -> EquivalentLinearization:
    """Gaussian equivalent linearization of a nonlinear vehicle on a spectral road (seed 000).

    Parameters
    ----------
    model : VehicleModel
        The nonlinear vehicle (Bouc–Wen, polynomial, asymmetric, cubic-tyre, lift-off …
        elements: every element type's ``equivalent_linear`` is used).
    road : SpectralRoad
        Spatial PSD ``Gd(n)`` of each track, m³.
    speed : float
        Vehicle speed, m/s (> 0).
    f : array_like
        Frequency grid, Hz (1-D, increasing, >= 0); covariances are trapezoidal integrals
        over it, so it must cover the response band.
    outputs : sequence of str, optional
        Outputs of the final response (default all but absolute contact forces).
    options : IterationOptions or dict, optional
        Convergence control (:class:`ridelab.options.IterationOptions`, or a dict of the
        fields that change): ``tol``, the tolerance on the relative coefficient change (seed
        000 eq 26, default 1e-4); ``relaxation``, the under-relaxation λ of eq 27 in (0, 1] or
        ``"auto"`` (λ = 1, halved down to 1/16 whenever the change grows from one iteration to
        the next); ``max_iter`` (default 200).
    solver : {"auto", "modal", "solve", "loop"}
        PEM solver.
    coherence : float or callable, optional
        Left/right track coherence (full cars).
    update_means : bool
        Update the mean deflections of asymmetric elements (mean-force balance).
    raise_on_failure : bool
        Raise :class:`ConvergenceError` when not converged (default); with False, return
        the last iterate with ``converged=False`` and the reason in ``message``.
    callback : callable, optional
        Called with each history entry (progress reporting).
    check : callable, optional
        A verification by a second method, e.g. a Monte Carlo ensemble of the nonlinear model
        on the same road: ``check=rl.crosscheck.monte_carlo_check(n=8)``. It is called with the
        keywords ``model``, ``road``, ``speed``, ``response`` (the final
        :class:`RandomResponse`), ``coherence`` and ``system`` (the assembled system) and its
        dict is kept in ``result.check``.
    progress : None, bool or callable
        One event per iteration, the change ε in its label (:mod:`ridelab.progress`).

    Returns
    -------
    EquivalentLinearization

    Raises
    ------
    ConvergenceError
        Not converged in ``options.max_iter`` iterations, or the equivalent system became
        unstable.
    ParameterError, UnknownOutputError, EquilibriumError
        Bad input, as for :func:`random_response`.

    Notes
    -----
    Bouc–Wen (n = 1, zero means) uses Wen's coefficients
    ``c_e = √(2/π)(β E[δ̇z]/σ_δ̇ + γ σ_z) − A``, ``k_e = √(2/π)(β σ_δ̇ + γ E[δ̇z]/σ_z)``,
    ``ż ≈ −c_e δ̇ − k_e z`` (seed 000 eqs 4–5, 13–14). Memoryless elements use
    ``k = E[∂f/∂δ]``, ``c = E[∂f/∂δ̇]`` and ``f0 = E[f]`` by Gauss–Hermite quadrature.

    Examples
    --------
    >>> import numpy as np, ridelab as rl
    >>> car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    >>> road = rl.road.iso8608(gd_n0=5.07e-4, n_min=1e-4, n_max=100.0)
    >>> el = rl.equivalent_linearization(car, road, speed=20.0, f=np.linspace(0.05, 80, 4000))
    >>> el.converged
    True
    """
    speed, f, opts = _arguments(road, speed, f, options, solver, check)
    system = assemble(model, speed=speed)
    outputs = spectral_outputs(system, outputs)
    check_grid_cost("equivalent_linearization", f, system, len(outputs))
    problem = _Problem.of(system, speed)
    sys0 = system.linear()
    warn_grid_resolution(sys0, f, stacklevel=5)
    excitations = road_pseudo_excitations(sys0, road, f, speed, coherence)
    covariance = PEMCovariance(excitations, f)
    with reporter(progress, "equivalent_linearization", total=opts.max_iter,
                  unit="iterations") as report:
        state = _iterate(problem, sys0, covariance, outputs, solver=solver, options=opts,
                         update_means=update_means, raise_on_failure=raise_on_failure,
                         callback=_reporting(report, opts.tol, callback))  # fmt: skip
    # the full response (PSDs) once, of the last iterate that was solved
    res = response_from_system(state.solved, road, speed=speed, f=f, outputs=outputs,
                               solver=solver, coherence=coherence,
                               excitations=excitations)  # fmt: skip
    means = _output_means(system, outputs, state.coeffs, problem.nonlinear, state.mu_q)
    res = dataclasses.replace(res, output_mean=means)
    warn_grid_coverage(res, road, speed, stacklevel=5)  # past the two decorators
    nonlinearity = _warn_non_gaussian(problem, state.stats)
    checked = None if check is None else dict(check(
        model=model, road=road, speed=speed, response=res, coherence=coherence, system=system))
    return EquivalentLinearization(
        converged=state.converged, iterations=len(state.history), epsilon=float(state.eps),
        tol=float(opts.tol), history=tuple(state.history), response=res,
        coefficients=dict(state.coeffs), system=state.sys, element_stats=state.stats,
        model=model, message=state.message, nonlinearity=nonlinearity, check=checked,
    )  # fmt: skip


def _arguments(road, speed, f, options, solver, check):
    """The checked ``(speed, f, options)`` of :func:`equivalent_linearization`."""
    speed = road_speed(speed)
    f = _method_grid("pem", f)  # the iteration's covariances are PEM integrals on f
    check_road(road)
    opts = options_of(IterationOptions, options)
    V.choice("solver", solver, SOLVERS)
    if check is not None and not callable(check):
        raise ParameterTypeError(
            f"check = {V.short(check)!r} ({type(check).__name__}): expected a callable, e.g. "
            "check=rl.crosscheck.monte_carlo_check(n=8)"
        )
    return speed, f, opts


@dataclasses.dataclass(frozen=True)
class _Problem:
    """What the iteration needs of the assembled nonlinear system: its nonlinear elements,
    their port vectors, static deflections and forces, and the starting coefficients (the
    tangents at the static equilibrium, unreduced for elements with internal states)."""

    system: AssembledSystem
    speed: float
    nonlinear: list
    ports: dict[str, tuple[np.ndarray, np.ndarray]]
    static: dict[str, float]
    start: dict[str, Linearization]

    @property
    def names(self) -> list[str]:
        return [e.name for e in self.nonlinear]

    @classmethod
    def of(cls, system: AssembledSystem, speed: float) -> _Problem:
        elements = system.model.elements
        eq = system.equilibrium
        start: dict[str, Linearization] = dict(system.linear().element_coefficients)
        for e in elements:
            if e.n_states:
                d0 = eq.deflections[e.name]
                start[e.name] = e.tangent(d0, 0.0, e.rest_states(d0), speed=speed, static=d0)
        return cls(
            system=system,
            speed=speed,
            nonlinear=[e for e in elements if not e.is_linear],
            ports={e.name: (system.G[i], system.H[i]) for i, e in enumerate(elements)},
            static=dict(zip(system.element_names, system.static_deflection.tolist(),
                            strict=True)),  # fmt: skip
            start=start,
        )


@dataclasses.dataclass
class _State:
    """The iteration's current point and its record."""

    coeffs: dict[str, Linearization]
    mu_q: np.ndarray
    sys: LinearSystem
    solved: LinearSystem
    history: list[dict] = dataclasses.field(default_factory=list)
    stats: dict[str, GaussianStats] = dataclasses.field(default_factory=dict)
    eps: float = np.inf
    converged: bool = False
    message: str = ""


def _iterate(problem: _Problem, sys0: LinearSystem, covariance, outputs, *, solver,
             options: IterationOptions, update_means, raise_on_failure,
             callback) -> _State:  # fmt: skip
    """Seed 000's fixed-point iteration (eqs 26–27) from the tangent system ``sys0``."""
    model = problem.system.model
    tol, max_iter = options.tol, options.max_iter
    auto = options.relaxation == "auto"
    lam = 1.0 if auto else float(options.relaxation)
    state = _State(coeffs=dict(problem.start), mu_q=np.zeros(len(model.dof_names)),
                   sys=sys0, solved=sys0)  # fmt: skip
    eps_prev = np.inf
    for it in range(1, max_iter + 1):
        try:
            state.sys = problem.system.linear(state.coeffs)
            rows, spans = _element_blocks(problem, state)
            variance, cov = _iteration_covariances(state.sys, covariance, outputs, rows, solver)
            state.solved = state.sys
        except EquilibriumError as exc:
            state.message = f"iteration {it}: the equivalent linear system is unstable ({exc})"
            if it == 1 or raise_on_failure:
                raise ConvergenceError(
                    f"equivalent linearization of model {model.name!r} failed: "
                    f"{state.message}; try options={{'relaxation': 0.3}}"
                ) from exc
            break
        if not problem.nonlinear:
            state.converged, state.eps = True, 0.0
            state.history.append({"iteration": it, "epsilon": 0.0, "relaxation": lam})
            break
        new, sigma = _equivalent_coefficients(problem, state, cov, spans)
        state.eps = coefficient_change(new, state.coeffs, problem.names)
        if auto and state.eps > eps_prev and it > 2:
            lam = max(lam / 2.0, 1.0 / 16.0)
        entry = _history_entry(it, state.eps, lam, sigma, new, problem.names, outputs, variance)
        state.history.append(entry)
        if callback is not None:
            callback(entry)
        if state.eps < tol:
            state.converged = True
            break
        eps_prev = state.eps
        # relaxation (eq 27) and the mean-force balance
        names = set(problem.names)
        state.coeffs = {n: _blend(new[n], c, lam) if n in names else c
                        for n, c in state.coeffs.items()}  # fmt: skip
        if update_means:
            state.mu_q = _update_means(problem, new, state.mu_q, lam, sys0.K)
    _conclude(state, model, problem.speed, tol, raise_on_failure)
    return state


def _element_blocks(problem: _Problem, state: _State):
    """The ``(C, D)`` rows of every nonlinear element's ``(δ, δ̇, z…)`` and their spans."""
    rows, spans, pos = [], {}, 0
    a = problem.system
    for i, e in enumerate(problem.system.model.elements):
        if e not in problem.nonlinear:
            continue
        g, h = problem.ports[e.name]
        sensors = (a.GS[i], a.HS[i], a.GSv[i], a.HSv[i]) if e.sensor_statistics else None
        C, D = _element_rows(state.sys, e.name, state.coeffs[e.name], g, h, sensors)
        rows.append((C, D))
        spans[e.name] = slice(pos, pos + C.shape[0])
        pos += C.shape[0]
    return rows, spans


def _equivalent_coefficients(problem: _Problem, state: _State, cov, spans):
    """Each nonlinear element's Gaussian equivalent-linear coefficients from the covariance
    of its ``(δ, δ̇, z…)`` (and its mean deflection); the deflection standard deviations."""
    eq = problem.system.equilibrium
    new: dict[str, Linearization] = dict(state.coeffs)
    sigma: dict[str, float] = {}
    for e in problem.nonlinear:
        s = spans[e.name]
        c_e = cov[s, s]
        mean = np.zeros(c_e.shape[0])
        g, _ = problem.ports[e.name]
        mean[0] = eq.deflections[e.name] + float(g @ state.mu_q)
        if e.sensor_statistics:  # the sensor's mean displacement from equilibrium
            i = problem.system.element_names.index(e.name)
            mean[-2] = float(problem.system.GS[i] @ state.mu_q)
        st = GaussianStats(mean=mean, cov=c_e)
        state.stats[e.name] = st
        new[e.name] = e.equivalent_linear(st, speed=problem.speed, static=problem.static[e.name])
        sigma[e.name] = float(np.sqrt(max(c_e[0, 0], 0.0)))
    return new, sigma


def _history_entry(it, eps, lam, sigma, new, names, outputs, variance) -> dict:
    """One row of the convergence history: the change, the relaxation, each element's
    deflection σ (m) and coefficients, each output's RMS of the zero-mean iterate."""
    entry: dict = {"iteration": it}
    for n, value in sigma.items():
        entry[f"{n}.sigma_d"] = value
    entry["epsilon"] = eps
    entry["relaxation"] = lam
    for n in names:
        lin = new[n]
        for gname in _GROUPS:
            val = np.ravel(getattr(lin, gname))
            if val.size == 1:
                entry[f"{n}.{gname}"] = float(val[0])
            else:
                for j, v in enumerate(val):
                    entry[f"{n}.{gname}[{j}]"] = float(v)
    for o, v in zip(outputs, variance.tolist(), strict=True):
        entry[f"rms.{o}"] = float(np.sqrt(v))  # zero-mean iterate: RMS = std
    return entry


def _update_means(problem: _Problem, new, mu_q, lam, K0) -> np.ndarray:
    """The mean-force balance ``Σ g_e (E[f_e] − f_e,static) = 0``: a relaxed quasi-Newton step
    of the mean DOF displacements with the static tangent stiffness ``K0``."""
    eq = problem.system.equilibrium
    resid = np.zeros(len(mu_q))
    for e in problem.nonlinear:
        g, _ = problem.ports[e.name]
        resid += g * (eq.forces[e.name] - new[e.name].f0)
    if np.any(resid):
        try:
            return mu_q + lam * np.linalg.solve(K0, resid)
        except np.linalg.LinAlgError:  # pragma: no cover - K0 is checked by eq
            pass
    return mu_q


def _conclude(state: _State, model, speed: float, tol: float, raise_on_failure: bool) -> None:
    """The status message; raise when not converged unless asked not to."""
    n = len(state.history)
    if not state.converged and not state.message:
        state.message = (
            f"not converged after {n} iterations: relative coefficient change "
            f"{state.eps:.3g} > tol = {tol:g}"
        )
    if state.converged:
        state.message = f"converged in {n} iterations (change {state.eps:.3g} < tol = {tol:g})"
    if not state.converged and raise_on_failure:
        raise ConvergenceError(
            f"equivalent linearization of model {model.name!r} at {speed:g} m/s: "
            f"{state.message}; try options={{'relaxation': 0.3}}, a larger max_iter, or check "
            "the road level "
            "(raise_on_failure=False returns the last iterate)"
        )


def _warn_non_gaussian(problem: _Problem, stats) -> dict[str, float]:
    """Each nonlinear element's non-Gaussianity index; a warning above
    :data:`NON_GAUSSIAN_WARNING`."""
    nonlinearity = {e.name: nonlinearity_index(e, stats[e.name], problem.speed,
                                               problem.static[e.name])
                    for e in problem.nonlinear if e.name in stats}  # fmt: skip
    for name, value in nonlinearity.items():
        if value > NON_GAUSSIAN_WARNING:
            warnings.warn(
                f"equivalent linearization of model {problem.system.model.name!r}: element "
                f"{name!r} is far from linear in its Gaussian inputs ({100 * value:.0f} % of "
                "its force and state-rate variance is not explained by the equivalent linear "
                "law); the Gaussian closure may be inaccurate — verify with "
                "check=rl.crosscheck.monte_carlo_check()",
                RuntimeWarning,
                stacklevel=5,  # the caller of equivalent_linearization, past its decorators
            )
    return nonlinearity

