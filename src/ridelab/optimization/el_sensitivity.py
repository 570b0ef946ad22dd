"""Gradients of RMS responses through the equivalent-linearization fixed point.

The Gaussian equivalent linearization (:mod:`ridelab.spectral.linearization`) iterates
``s ← Φ(s, p)`` on the state ``s = (θ, μ_q)``: ``θ`` every nonlinear element's equivalent
coefficients (all coefficient groups, flattened) and ``μ_q`` the mean DOF displacements of
asymmetric elements. One application of ``Φ`` is one unrelaxed step of that iteration: PEM
covariances of the linear system ``A(θ, p)`` (the model at ``p`` assembled, its linear
elements' tangents at ``p``, the nonlinear ones' coefficients ``θ``), each element's
``equivalent_linear`` of them, and the mean-force Newton step ``μ_q + K0⁻¹ r`` (the fixed
points of the relaxed and unrelaxed iterations coincide). Beside ``Φ`` the same evaluation
gives the output variances ``σ²(s, p)`` and means ``m(s, p)`` of the linear system.

At the converged point ``s* = Φ(s*, p)`` the implicit function theorem gives

    ds*/dp = (I − ∂Φ/∂s)⁻¹ ∂Φ/∂p,
    dσ²/dp = ∂σ²/∂p + ∂σ²/∂s · ds*/dp   (the same for ``m``),

and ``RMS = sqrt(m² + σ²)`` (:attr:`RandomResponse.rms <ridelab.results.RandomResponse.rms>`),
``dRMS/dp = (m dm/dp + ½ dσ²/dp)/RMS``.

The partial Jacobians of the EL update, ``∂Φ/∂s`` and ``∂Φ/∂p``, and those of the means
``∂m/∂(s, p)`` are central finite differences of that evaluation at the converged point —
there is no analytic route through every element type's ``equivalent_linear``
(Gauss–Hermite, Wen's closed form …). The map is smooth (quadratures and linear solves), so
the relative step :data:`FD_STEP` gives a truncation error ~``FD_STEP²`` and a rounding error
~``eps/FD_STEP``. The variance partials ``∂σ²/∂(s, p)`` — the RMS through the linear system at
``θ(p)`` — come from the PEM adjoint of :mod:`ridelab.optimization._adjoint` (one adjoint per
output on the converged system, the matrix derivatives ``dA/dθ_j``, ``dA/dp`` … by central
differences of the assembled matrices, no PEM solve each); their finite-difference values
are kept as a check (``info["variance_partials_fd_vs_adjoint"]``, the largest relative
difference: ~3e-8 on the presets tested). A parameter that moves the road inputs (wheelbase)
keeps its finite-difference variance column. The implicit solve replaces differentiating the
iteration itself: its cost is ``2 (n_s + n_p)`` map evaluations (each one PEM covariance),
independent of the number of iterations, and it is exact at the fixed point, where a finite
difference of the converged EL carries the iteration's tolerance.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ridelab.model.elements.base import Linearization
from ridelab.model.system import assemble
from ridelab.model.vehicle import VehicleModel
from ridelab.optimization._adjoint import pem_gradients, quadrature_weights
from ridelab.optimization._matrices import parameter_unit, parameter_values
from ridelab.options import IterationOptions, options_of
from ridelab.results.base import frozen_map
from ridelab.spectral.linearization import (
    _ALL_GROUPS,
    _coefficient,
    _element_blocks,
    _equivalent_coefficients,
    _iterate,
    _iteration_covariances,
    _output_means,
    _Problem,
    _State,
    _update_means,
)
from ridelab.spectral.response import PEMCovariance, road_pseudo_excitations, spectral_outputs

__all__ = ["el_sensitivity", "FD_STEP", "EL_TOL"]

#: relative step of the central differences of the EL update map
FD_STEP = 1e-5
#: default coefficient tolerance of the fixed point the gradient is taken at
EL_TOL = 1e-12
#: groups that are one number in a :class:`Linearization`
_SCALAR_GROUPS = ("k", "c", "f0", "ks", "cs", "ku")


class _Layout:
    """Flattening of the nonlinear elements' coefficients ``θ`` and the means ``μ_q``."""

    def __init__(self, names: Sequence[str], coeffs: Mapping[str, Linearization], n_dof: int):
        self.names = list(names)
        self.slots: list[tuple[str, str, tuple[int, ...], slice]] = []
        pos = 0
        for n in self.names:
            for g in _ALL_GROUPS:
                a = np.asarray(_coefficient(coeffs[n], g), float)
                self.slots.append((n, g, a.shape, slice(pos, pos + a.size)))
                pos += a.size
        self.n_theta = pos
        self.size = pos + n_dof

    def flatten(self, coeffs: Mapping[str, Linearization], mu: np.ndarray) -> np.ndarray:
        out = np.empty(self.size)
        for n, g, _, s in self.slots:
            out[s] = np.ravel(_coefficient(coeffs[n], g))
        out[self.n_theta :] = mu
        return out

    def unflatten(self, s: np.ndarray) -> tuple[dict[str, Linearization], np.ndarray]:
        kw: dict[str, dict[str, Any]] = {n: {} for n in self.names}
        for n, g, shape, sl in self.slots:
            v = np.asarray(s[sl], float).reshape(shape)
            kw[n][g] = float(v) if g in _SCALAR_GROUPS else v
        return {n: Linearization(**kw[n]) for n in self.names}, np.asarray(s[self.n_theta :])

    def steps(self, s: np.ndarray) -> np.ndarray:
        """Central-difference steps: ``FD_STEP`` times the entry or, where larger, the largest
        entry of its coefficient group over all the elements (``k`` of every element, ``c`` …;
        1 where the group is zero everywhere); for ``μ_q`` (m) at least ``FD_STEP·1e-3`` m."""
        scale: dict[str, float] = {}
        for _, g, _, sl in self.slots:
            if sl.stop > sl.start:
                scale[g] = max(scale.get(g, 0.0), float(np.abs(s[sl]).max()))
        h = np.empty(self.size)
        for _, g, _, sl in self.slots:
            h[sl] = FD_STEP * np.maximum(np.abs(s[sl]), scale.get(g) or 1.0)
        h[self.n_theta :] = FD_STEP * np.maximum(np.abs(s[self.n_theta :]), 1e-3)
        return h


class _UpdateMap:
    """``s ↦ (Φ(s, p), σ²(s, p), m(s, p))`` for the model at one parameter point."""

    def __init__(self, model: VehicleModel, road, speed: float, f, outputs, update_means: bool,
                 coherence=None):  # fmt: skip
        self.system = assemble(model, speed=speed)
        self.problem = _Problem.of(self.system, speed)
        self.sys0 = self.system.linear()
        self.covariance = PEMCovariance(
            road_pseudo_excitations(self.sys0, road, f, speed, coherence), f
        )
        self.outputs, self.update_means = list(outputs), update_means

    def __call__(self, layout: _Layout, s: np.ndarray):
        theta, mu = layout.unflatten(s)
        coeffs = dict(self.problem.start)  # the linear elements' tangents at this p
        coeffs.update(theta)
        sys = self.system.linear(coeffs)
        state = _State(coeffs=coeffs, mu_q=np.array(mu, float), sys=sys, solved=sys)
        rows, spans = _element_blocks(self.problem, state)
        variance, cov = _iteration_covariances(sys, self.covariance, self.outputs, rows, "auto")
        new, _ = _equivalent_coefficients(self.problem, state, cov, spans)
        mu_new = (_update_means(self.problem, new, state.mu_q, 1.0, self.sys0.K)
                  if self.update_means else state.mu_q)  # fmt: skip
        means = _output_means(self.system, self.outputs, coeffs, self.problem.nonlinear,
                              state.mu_q)  # fmt: skip
        return layout.flatten(new, mu_new), np.asarray(variance, float), np.asarray(means, float)

    def matrices(self, layout: _Layout, s: np.ndarray):
        """``(A, B, Cy, Dy)`` of the linear system at ``s`` (it does not depend on ``μ_q``)."""
        theta, _ = layout.unflatten(s)
        coeffs = dict(self.problem.start)
        coeffs.update(theta)
        sys = self.system.linear(coeffs)
        A, B = sys.state_space()
        Cy, Dy = sys.output_matrices(self.outputs)
        return A, B, Cy, Dy


def _adjoint_partials(umap, maps_p, layout, s0, h, hp, f, fd_vs, fd_vp):
    """``∂σ²/∂s`` and ``∂σ²/∂p`` by the PEM adjoint (:func:`pem_gradients`) at the converged
    linear system, the matrix derivatives by central differences of the assembled matrices
    (steps ``h``, ``hp``); a parameter that moves the inputs keeps its finite-difference
    column ``fd_vp``. Returns the two and the largest relative difference to ``fd_vs``,
    ``fd_vp`` (a check of both)."""
    A, B, Cy, Dy = umap.matrices(layout, s0)
    ny = Cy.shape[0]
    g = pem_gradients(A, B, Cy, Dy, umap.covariance.U, f,
                      [(quadrature_weights(f), np.arange(ny))])[0]  # fmt: skip
    Vs = np.zeros_like(fd_vs)
    for j in range(layout.n_theta):
        e = np.zeros(layout.size)
        e[j] = h[j]
        plus, minus = umap.matrices(layout, s0 + e), umap.matrices(layout, s0 - e)
        Vs[:, j] = g.dvariance(*((a - b) / (2 * h[j]) for a, b in zip(plus, minus, strict=True)))
    Vp = np.array(fd_vp, float)
    for k, (up, um) in enumerate(maps_p):
        if not (np.array_equal(up.covariance.U, umap.covariance.U)
                and np.array_equal(um.covariance.U, umap.covariance.U)):  # fmt: skip
            continue
        plus, minus = up.matrices(layout, s0), um.matrices(layout, s0)
        Vp[:, k] = g.dvariance(*((a - b) / (2 * hp[k]) for a, b in zip(plus, minus, strict=True)))
    scale = max(float(np.abs(Vs).max(initial=0.0)), float(np.abs(Vp).max(initial=0.0)), 1e-300)
    diff = max(float(np.abs(Vs - fd_vs).max(initial=0.0)),
               float(np.abs(Vp - fd_vp).max(initial=0.0))) / scale  # fmt: skip
    return Vs, Vp, diff


def _fixed_point(model, road, speed, f, outputs, opts, update_means, coherence):
    umap = _UpdateMap(model, road, speed, f, outputs, update_means, coherence)
    state = _iterate(umap.problem, umap.sys0, umap.covariance, outputs, solver="auto",
                     options=opts, update_means=update_means, raise_on_failure=True,
                     callback=None)  # fmt: skip
    layout = _Layout(umap.problem.names, state.coeffs, len(state.mu_q))
    return umap, layout, layout.flatten(state.coeffs, state.mu_q), state


def el_sensitivity(model: VehicleModel, road, *, speed: float, outputs: Sequence[str],
                   parameters: Sequence[str], f, options=None, update_means: bool = True,
                   coherence=None) -> dict[str, Any]:  # fmt: skip
    """RMS of outputs under the equivalent linearization and their gradients by implicit
    differentiation of its fixed point (module docstring); called by
    :func:`ridelab.optimization.sensitivity` with ``method="el"``, whose arguments it takes
    (checked there). ``options``: :class:`ridelab.options.IterationOptions` of the fixed point
    (default ``tol = EL_TOL``). Returns the fields of a
    :class:`~ridelab.optimization.Sensitivity` (a dict; the caller builds it)."""
    opts = options_of(IterationOptions, {"tol": EL_TOL, **dict(options or {})}
                      if not isinstance(options, IterationOptions) else options)  # fmt: skip
    values = parameter_values(model, parameters)
    outputs = spectral_outputs(assemble(model, speed=speed), list(outputs))
    umap, layout, s0, state = _fixed_point(model, road, speed, f, outputs, opts, update_means,
                                           coherence)  # fmt: skip
    phi0, var0, mean0 = umap(layout, s0)
    h = layout.steps(s0)
    ns, npar, ny = layout.size, len(values), len(outputs)
    Js, Vs, Ms = np.empty((ns, ns)), np.empty((ny, ns)), np.empty((ny, ns))
    for j in range(ns):
        e = np.zeros(ns)
        e[j] = h[j]
        (pp, vp, mp), (pm, vm, mm) = umap(layout, s0 + e), umap(layout, s0 - e)
        Js[:, j], Vs[:, j], Ms[:, j] = (pp - pm) / (2 * h[j]), (vp - vm) / (2 * h[j]), \
            (mp - mm) / (2 * h[j])  # fmt: skip
    Jp, Vp, Mp = np.empty((ns, npar)), np.empty((ny, npar)), np.empty((ny, npar))
    steps, maps_p = {}, []
    for k, (p, v) in enumerate(values.items()):
        hp = FD_STEP * (abs(v) if v != 0.0 else 1.0)
        steps[p] = hp
        maps = tuple(_UpdateMap(model.replace({p: v + d}), road, speed, f, outputs, update_means,
                                coherence) for d in (hp, -hp))  # fmt: skip
        maps_p.append(maps)
        up, um = (m(layout, s0) for m in maps)
        Jp[:, k], Vp[:, k], Mp[:, k] = [(a - b) / (2 * hp) for a, b in zip(up, um, strict=True)]
    Vs, Vp, fd_adjoint = _adjoint_partials(umap, maps_p, layout, s0, h, list(steps.values()),
                                           f, Vs, Vp)  # fmt: skip
    ds = np.linalg.solve(np.eye(ns) - Js, Jp)
    dvar, dmean = Vp + Vs @ ds, Mp + Ms @ ds
    rms = np.hypot(mean0, np.sqrt(np.clip(var0, 0.0, None)))
    grad = {}
    for i, o in enumerate(outputs):
        grad[o] = frozen_map({p: (float((mean0[i] * dmean[i, k] + 0.5 * dvar[i, k]) / rms[i])
                                  if rms[i] > 0 else 0.0)
                              for k, p in enumerate(values)})  # fmt: skip
    units = {o: model.output(o).unit for o in outputs}
    units.update({p: parameter_unit(model, p) for p in values})
    residual = float(np.max(np.abs(phi0 - s0) / np.maximum(np.abs(s0), h / FD_STEP)))
    return dict(
        outputs=tuple(outputs),
        units=frozen_map(units),
        parameters=frozen_map(dict(values)),
        rms=frozen_map({o: float(r) for o, r in zip(outputs, rms, strict=True)}),
        gradient=frozen_map(grad),
        weighted_rms=frozen_map({}),
        weighted_gradient=frozen_map({}),
        method="el",
        routes=frozen_map({p: "el-implicit" for p in values}),
        steps=frozen_map(steps),
        model_name=model.name,
        speed=float(speed),
        info=frozen_map(
            {
                "iterations": len(state.history),
                "fixed_point_residual": residual,
                "n_state": ns,
                "state_derivative": ds,
                "variance_partials_fd_vs_adjoint": fd_adjoint,
            }
        ),  # fmt: skip
    )
