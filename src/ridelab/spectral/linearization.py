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

from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np

from ridelab import validation as V
from ridelab.errors import ConvergenceError, EquilibriumError
from ridelab.model.assembly import LinearSystem
from ridelab.model.elements.base import GaussianStats, Linearization
from ridelab.model.system import assemble
from ridelab.model.vehicle import VehicleModel
from ridelab.results.random import GROUPS as _GROUPS
from ridelab.results.random import EquivalentLinearization
from ridelab.road.spectral import SpectralRoad
from ridelab.spectral.pem import SOLVERS
from ridelab.spectral.response import (
    check_road,
    response_from_system,
    road_pseudo_excitations,
    road_speed,
    spectral_outputs,
)

__all__ = ["EquivalentLinearization", "equivalent_linearization", "coefficient_change"]


def coefficient_change(
    new: dict[str, Linearization], old: dict[str, Linearization], names: Sequence[str]
) -> float:
    """Largest relative change of a coefficient group, ``max_g ‖new_g − old_g‖/‖new_g‖`` (-)."""
    eps = 0.0
    for g in _GROUPS:
        sq_new = sq_diff = 0.0
        for n in names:
            a, b = getattr(new[n], g), getattr(old[n], g)
            if np.shape(a) != np.shape(b):
                return np.inf
            a, b = np.asarray(a, float), np.asarray(b, float)
            sq_new += float(np.vdot(a, a))
            sq_diff += float(np.vdot(a - b, a - b))
        if sq_new > 0:
            eps = max(eps, float(np.sqrt(sq_diff / sq_new)))
        elif sq_diff > 0:
            eps = np.inf
    return float(eps)


def _blend(new: Linearization, old: Linearization, lam: float) -> Linearization:
    if lam == 1.0:
        return new
    kw = {}
    for g in _GROUPS:
        a, b = getattr(new, g), getattr(old, g)
        if np.shape(a) != np.shape(b):
            return new
        kw[g] = lam * np.asarray(a) + (1.0 - lam) * np.asarray(b)
        if g in ("k", "c", "f0"):
            kw[g] = float(kw[g])
    return Linearization(**kw)


def _element_rows(sys: LinearSystem, name: str, lin: Linearization, g, h):
    """Rows ``(C, D)`` giving ``(δ, δ̇, z…)`` deviations of an element from ``x`` and ``u``."""
    n, nz, nr = sys.n_dof, len(sys.state_names), sys.n_inputs
    nx = 2 * n + nz
    ns = lin.n_states
    C = np.zeros((2 + ns, nx))
    D = np.zeros((2 + ns, 2 * nr))
    C[0, :n], D[0, :nr] = g, h
    C[1, n : 2 * n], D[1, nr:] = g, h
    if ns:
        # full states z = T a + t δ, with a the states the linear system kept
        T, t = sys.state_maps[name]
        cols = [i for i, s in enumerate(sys.state_names) if s.split("[")[0] == name]
        for j in range(ns):
            C[2 + j] = t[j] * C[0]
            D[2 + j] = t[j] * D[0]
            for k, col in enumerate(cols):
                C[2 + j, 2 * n + col] += T[j, k]
    return C, D


def equivalent_linearization(
    model: VehicleModel,
    road: SpectralRoad,
    *,
    speed: float,
    f,
    outputs: Sequence[str] | None = None,
    tol: float = 1e-4,
    relaxation: float | Literal["auto"] = "auto",
    max_iter: int = 200,
    solver: Literal["auto", "modal", "solve", "loop"] = "auto",
    coherence=None,
    update_means: bool = True,
    raise_on_failure: bool = True,
    callback: Callable[[dict], None] | None = None,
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
    tol : float
        Convergence tolerance on the relative coefficient change (seed 000 eq 26), -.
    relaxation : float in (0, 1] or "auto"
        Under-relaxation λ of eq 27. ``"auto"``: λ = 1, halved (down to 1/16) whenever the
        change grows from one iteration to the next (oscillation).
    max_iter : int
        Maximum number of iterations.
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

    Returns
    -------
    EquivalentLinearization

    Raises
    ------
    ConvergenceError
        Not converged in ``max_iter`` iterations, or the equivalent system became unstable.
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
    speed = road_speed(speed)
    f = V.frequency_grid("f", f)
    check_road(road)
    V.real("tol", tol, "relative change", "positive")
    auto = relaxation == "auto"
    if not auto:
        V.real("relaxation", relaxation, "or 'auto'", "unit_interval")
    V.integer("max_iter", max_iter, 1)
    V.choice("solver", solver, SOLVERS)

    system = assemble(model, speed=speed)
    outputs = spectral_outputs(system, outputs)
    eq = system.equilibrium
    elements = system.model.elements
    ports = {e.name: (system.G[i], system.H[i]) for i, e in enumerate(elements)}
    static = dict(zip(system.element_names, system.static_deflection.tolist(), strict=True))
    nonlinear = [e for e in elements if not e.is_linear]
    names = [e.name for e in nonlinear]
    sys0 = system.linear()
    coeffs: dict[str, Linearization] = dict(sys0.element_coefficients)
    # the full (unreduced) tangents of the elements with internal states
    for e in elements:
        if e.n_states:
            d0 = eq.deflections[e.name]
            coeffs[e.name] = e.tangent(d0, 0.0, e.rest_states(d0), speed=speed, static=d0)
    K0 = sys0.K
    excitations = road_pseudo_excitations(sys0, road, f, speed, coherence)
    mu_q = np.zeros(len(model.dof_names))
    lam = 1.0 if auto else float(relaxation)
    history: list[dict] = []
    eps_prev = np.inf
    eps = np.inf
    converged = False
    message = ""
    stats: dict[str, GaussianStats] = {}
    res = None
    sys = sys0
    for it in range(1, max_iter + 1):
        try:
            sys = system.linear(coeffs)
            rows, spans, pos = [], {}, 0
            for e in nonlinear:
                g, h = ports[e.name]
                C, D = _element_rows(sys, e.name, coeffs[e.name], g, h)
                rows.append((C, D))
                spans[e.name] = slice(pos, pos + C.shape[0])
                pos += C.shape[0]
            extra = (
                (np.vstack([r[0] for r in rows]), np.vstack([r[1] for r in rows])) if rows else None
            )
            res, cov = response_from_system(
                sys,
                road,
                speed=speed,
                f=f,
                outputs=outputs,
                solver=solver,
                coherence=coherence,
                extra_rows=extra,
                excitations=excitations,
            )
        except EquilibriumError as exc:
            message = f"iteration {it}: the equivalent linear system is unstable ({exc})"
            if it == 1 or raise_on_failure:
                raise ConvergenceError(
                    f"equivalent linearization of model {model.name!r} failed: {message}; "
                    "try relaxation=0.3"
                ) from exc
            break
        if not nonlinear:
            converged, eps = True, 0.0
            history.append({"iteration": it, "epsilon": 0.0, "relaxation": lam})
            break
        new: dict[str, Linearization] = dict(coeffs)
        entry: dict = {"iteration": it}
        for e in nonlinear:
            s = spans[e.name]
            c_e = cov[s, s]
            mean = np.zeros(c_e.shape[0])
            g, _ = ports[e.name]
            mean[0] = eq.deflections[e.name] + float(g @ mu_q)
            st = GaussianStats(mean=mean, cov=c_e)
            stats[e.name] = st
            new[e.name] = e.equivalent_linear(st, speed=speed, static=static[e.name])
            entry[f"{e.name}.sigma_d"] = float(np.sqrt(max(c_e[0, 0], 0.0)))
        eps = coefficient_change(new, coeffs, names)
        if auto and eps > eps_prev and it > 2:
            lam = max(lam / 2.0, 1.0 / 16.0)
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
        for o, r in res.rms.items():
            entry[f"rms.{o}"] = r
        history.append(entry)
        if callback is not None:
            callback(entry)
        if eps < tol:
            converged = True
            break
        eps_prev = eps
        # relaxation (eq 27) and the mean-force balance
        coeffs = {n: _blend(new[n], coeffs[n], lam) if n in names else coeffs[n] for n in coeffs}
        if update_means:
            resid = np.zeros(len(model.dof_names))
            for e in nonlinear:
                g, _ = ports[e.name]
                resid += g * (eq.forces[e.name] - new[e.name].f0)
            if np.any(resid):
                try:
                    mu_q = mu_q + lam * np.linalg.solve(K0, resid)
                except np.linalg.LinAlgError:  # pragma: no cover - K0 is checked by eq
                    pass
    if not converged and not message:
        message = (
            f"not converged after {len(history)} iterations: relative coefficient change "
            f"{eps:.3g} > tol = {tol:g}"
        )
    if converged:
        message = f"converged in {len(history)} iterations (change {eps:.3g} < tol = {tol:g})"
    if not converged and raise_on_failure:
        raise ConvergenceError(
            f"equivalent linearization of model {model.name!r} at {speed:g} m/s: {message}; "
            "try relaxation=0.3, a larger max_iter, or check the road level "
            "(raise_on_failure=False returns the last iterate)"
        )
    assert res is not None
    return EquivalentLinearization(
        converged=converged,
        iterations=len(history),
        epsilon=float(eps),
        tol=float(tol),
        history=tuple(history),
        response=res,
        coefficients=dict(coeffs),
        system=sys,
        element_stats=stats,
        model=model,
        message=message,
    )

