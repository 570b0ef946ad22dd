"""Bifurcation curves in two parameters: a fold or a period doubling of a harmonic-balance
:class:`Branch` continued in a second parameter (:func:`continue_bifurcation`), with the
cusps of fold curves.

The fold curve is a one-parameter continuation problem on the public engine
(:class:`~ridelab.nonlinear.engine.Engine`): :class:`FoldCurveProblem` follows the solutions
of the minimally extended system (Govaerts, *Numerical Methods for Bifurcations of Dynamical
Equilibria*, SIAM 2000, §4.3; the fold system of MATCONT and BifurcationKit)::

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

Period doublings (:class:`DoublingCurveProblem`) use the same system with another test
matrix: the odd-harmonic block of the Jacobian of the orbit written over two periods, singular
where a Floquet multiplier is −1 (the block whose null vector
:meth:`~ridelab.nonlinear.harmonic_balance.HBProblem.doubling_direction` follows onto the
period-2 branch); its gradient comes from the sampled tangents (class docstring).
Neimark–Sacker curves (a complex pair on the unit circle: a bialternate-product or a
doubled-frequency test matrix) are not implemented yet.

An extremum of ``p₂`` along the curve is where the parameter component of the engine's
tangent changes sign; it is located by regula falsi (Illinois) on that component along the
chord between the two points, each trial point corrected onto the curve, to ``1e-12`` of the
chord. On a fold curve it is a cusp — where the two fold branches of a hysteresis loop meet and
the loop is born — when ``p₁`` is stationary there too (the tangent's ``p₁`` component below
:data:`CUSP_RATIO` of its largest along the curve); otherwise (an isola born, a period-doubling
curve turning) its kind is ``"extremum"``.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from typing import Any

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
from ridelab.model.system import assemble
from ridelab.nonlinear.aft import Forcing, embed, fourier_basis
from ridelab.nonlinear.continuation import PARAMETER_ALIASES
from ridelab.nonlinear.curve_results import BifurcationCurve, SpecialPoint
from ridelab.nonlinear.engine import Engine
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad
from ridelab.nonlinear.harmonic_balance import HBProblem
from ridelab.nonlinear.hb_options import StepControl
from ridelab.nonlinear.problem import ContinuationProblem, PointData
from ridelab.options import options_of
from ridelab.progress import Progress, reporter
from ridelab.results.base import frozen_array
from ridelab.threads import with_one_blas_thread

__all__ = ["continue_bifurcation", "BifurcationCurve", "SpecialPoint", "CurveProblem",
           "FoldCurveProblem", "DoublingCurveProblem", "TwoParameterFamily"]  # fmt: skip

#: relative step of the directional derivatives of the Jacobian and of g (scaled units): the
#: Jacobian is itself a central difference (noise ~1e-9), so a smaller step amplifies noise
_H_SECOND = 1e-4
#: weight of |g| (the relative smallest singular value, computed from a central-difference
#: Jacobian) in the convergence measure: the Jacobian's rounding noise (~1e-9 relative) is
#: a floor of |g| that the HB tolerance (1e-10) must not be asked to pass
G_WEIGHT = 1e-2
#: a p₂-extremum of a fold curve is a cusp when the tangent's p₁ component there is below
#: this fraction of its largest along the curve (both parameters stationary; measured
#: 1e-5 at the Duffing and quarter-car cusps, where the tangent's noise is ~1e-5)
CUSP_RATIO = 1e-3
#: the kinds whose curves are not implemented yet
_NOT_YET = ("branch-point",)
#: the problem of each supported kind (filled below the classes)
_PROBLEMS: dict[str, type] = {}


# --- the two-parameter family -----------------------------------------------------------------
class TwoParameterFamily:
    """The forced systems of a branch's context with two parameters set: ``at(p1, p2)``.

    Parameters
    ----------
    family : ridelab.nonlinear.continuation.Family
        The branch's one-parameter family (model, speed, excitation, frequency and the first
        parameter).
    parameter : str
        The second parameter: ``"excitation.amplitude"`` (m or N), ``"excitation.frequency_hz"``
        (Hz), ``"speed"`` (m/s) or a model path ``"element.parameter"`` (its unit).
    """

    def __init__(self, family, parameter) -> None:
        self.first = family
        if not isinstance(parameter, str):
            raise ParameterTypeError(
                f"parameter = {V.short(parameter)!r} ({type(parameter).__name__}): expected a "
                "str such as 'excitation.amplitude' or 'suspension.k3'"
            )
        kind = PARAMETER_ALIASES.get(parameter)
        if kind is None and parameter.startswith("excitation."):
            raise UnknownParameterError(
                f"parameter = {parameter!r}: the excitation has the parameters "
                "'excitation.frequency_hz' (Hz) and 'excitation.amplitude' (m or N)"
            )
        if kind is None:
            self.unit = _model_unit(family.model, parameter)
            kind = "model"
        same = (kind == family.kind and (kind != "model" or parameter == family.parameter))
        if same:
            raise ParameterError(
                f"parameter = {parameter!r}: is the branch's own parameter "
                f"{family.parameter!r}; a bifurcation curve needs a second, different one "
                "(e.g. 'excitation.amplitude' for a frequency branch)"
            )
        if kind == "frequency":
            self.unit = "Hz"
        elif kind == "amplitude":
            self.unit = "N" if isinstance(family.excitation, HarmonicForce) else "m"
        elif kind == "speed":
            self.unit = "m/s"
        self.parameter, self.kind = parameter, kind
        self._systems: dict[tuple, Any] = {}

    def value_of_branch(self) -> float:
        """The second parameter's value on the branch (its fixed value there)."""
        fam = self.first
        if self.kind == "frequency":
            return float(fam.frequency_hz)
        if self.kind == "speed":
            return float(fam.speed)
        if self.kind == "amplitude":
            exc = fam.excitation
            if isinstance(exc, HarmonicForce):
                return float(exc.amplitude_n)
            return float(exc.amplitude)
        return float(fam.model.get(self.parameter))

    def at(self, p1: float, p2: float) -> Forcing:
        """The forced system with the first parameter at ``p1`` and the second at ``p2``."""
        fam = self.first
        model, speed, exc, freq = fam.model, fam.speed, fam.excitation, fam.frequency_hz
        changes: dict[str, float] = {}
        for kind, path, p in ((fam.kind, fam.parameter, float(p1)),
                              (self.kind, self.parameter, float(p2))):  # fmt: skip
            if kind == "frequency":
                freq = p
            elif kind == "amplitude":
                exc = _excitation_at(exc, p)
            elif kind == "speed":
                speed = max(p, 0.0)
            else:
                changes[path] = p
        key = (tuple(sorted(changes.items())), speed)
        system = self._systems.get(key)
        if system is None:
            if len(self._systems) > 16:
                self._systems.clear()
            m = model.replace(changes) if changes else model
            system = assemble(m, speed=speed, require_stable=False)
            self._systems[key] = system
        return Forcing(system, exc, freq)


def _model_unit(model, parameter: str) -> str:
    model.get(parameter)  # UnknownParameterError naming the path and the known ones
    owner, pname = parameter.split(".", 1)
    part = {p.name: p for p in (*model.bodies, *model.elements)}[owner]
    meta = parameter_fields(part).get(pname)
    if meta is None:
        raise UnknownParameterError(
            f"parameter = {parameter!r}: {pname!r} of {owner!r} is a switch, not a real "
            "parameter: a bifurcation curve needs a real one"
        )
    return str(meta.metadata["unit"])


def _excitation_at(exc, p: float):
    """The excitation with amplitude ``p`` (a negative one as a phase shift of π, as
    :meth:`ridelab.nonlinear.continuation.Family.at`)."""
    shift = np.pi if p < 0 else 0.0
    if isinstance(exc, HarmonicForce):
        return HarmonicForce(exc.port, abs(p), exc.phase + shift)
    return HarmonicRoad(abs(p), (exc.phase if exc is not None else 0.0) + shift)


# --- the minimally extended systems ----------------------------------------------------------
class CurveProblem(ContinuationProblem, ABC):
    """A codimension-1 bifurcation of harmonic balance in two parameters as a continuation
    problem: unknowns ``U = [u, p₁]`` (``u`` the HB coefficients ravelled), parameter ``p₂``,
    equations ``[R(u, p₁; p₂), g(u, p₁; p₂)]`` with ``g`` the border of the bordered test
    matrix ``T(u, p₁; p₂)·S_T / ν`` (module docstring).

    Recipe for a kind: ``kind`` (the name), :meth:`test_matrix` ``(u, p1, p2, Ru) -> (T,
    ok)`` (singular exactly at the bifurcation), :meth:`test_scale` (the per-column scale
    ``S_T`` of ``T`` from per-state amplitudes) and :meth:`test_gradient` ``(u, p1, p2, v, w)
    -> ∂g/∂u`` (``v``, ``w`` the bordered system's null vectors, scaled).

    Parameters
    ----------
    family : TwoParameterFamily
        The forced systems ``at(p1, p2)``.
    harmonics, n_time, subharmonic : int
        H, the AFT samples N and the orbit period in forcing periods (the branch's).
    outputs : tuple of str
        Outputs recorded at every point.
    u0 : ndarray
        HB coefficients of the bifurcation (ravelled) at ``p1_0, p2_0``.
    p1_0, p2_0 : float
        The bifurcation's first parameter and the second parameter's value.
    p1_scale : float
        Scale of the first parameter in the engine's scaled variables (its unit).
    critical : complex
        The critical Floquet multiplier of the starting point (sets a Neimark–Sacker
        frequency), -.
    """

    kind: str
    #: auxiliary unknowns between the coefficients and p₁ (a Neimark–Sacker frequency)
    n_aux = 0

    def __init__(self, family: TwoParameterFamily, harmonics: int, n_time: int,
                 subharmonic: int, outputs, u0, p1_0: float, p2_0: float,
                 p1_scale: float, critical: complex = 1.0) -> None:  # fmt: skip
        self.family, self.basis, self.k = family, fourier_basis(harmonics, n_time), subharmonic
        self.outputs, self.critical = outputs, complex(critical)
        self._hbs: dict[float, HBProblem] = {}
        hb = self.hb(p2_0, p1_0)
        self.nx, self.n_hb = hb.nx, hb.n
        self.n = hb.n + self.n_aux + 1
        self.p1_scale = float(p1_scale)
        amp = hb.state_of(u0)
        amp = np.maximum(amp, max(1e-3 * float(amp.max(initial=0.0)), 1e-12))
        self.S = hb.expand(amp)
        self.T = self.test_scale(amp)
        _, Ru, _ = hb.linearize(u0, p1_0)
        self.aux0 = self.start_aux(u0, p1_0, p2_0, Ru)
        Tm, _ = self.test_matrix(u0, self.aux0, p1_0, p2_0, Ru)
        U_, sv, Vt = np.linalg.svd(Tm * self.T)
        self.nu = float(sv[0]) if sv[0] > 0 else 1.0
        self.b, self.c = U_[:, -1].copy(), Vt[-1].copy()

    def start_aux(self, u, p1, p2, Ru) -> np.ndarray:
        """The auxiliary unknowns at the start (none by default)."""
        return np.zeros(0)

    def aux_scale(self) -> np.ndarray:
        """Scales of the auxiliary unknowns (none by default)."""
        return np.zeros(0)

    @abstractmethod
    def test_scale(self, amp) -> np.ndarray:
        """Per-column scale of the test matrix from per-state amplitudes ``amp``."""

    @abstractmethod
    def test_matrix(self, u, aux, p1, p2, Ru) -> tuple[np.ndarray, bool]:
        """``(T, ok)``: the matrix singular at the bifurcation (``Ru`` the HB Jacobian)."""

    @abstractmethod
    def test_gradient(self, u, aux, p1, p2, v, w) -> np.ndarray | None:
        """``∂g/∂[u, aux]`` (complex for a complex test matrix; None when the right-hand side
        fails)."""

    def _cached(self, cache, basis, k, p2, p1) -> HBProblem:
        key = float(p2)
        pb = cache.get(key)
        if pb is None:
            if len(cache) > 12:
                cache.clear()
            pb = HBProblem(lambda q: self.family.at(q, key), basis, p1, k, self.outputs, None,
                           hill=False, floquet=False)  # fmt: skip
            cache[key] = pb
        return pb

    def hb(self, p2: float, p1: float) -> HBProblem:
        """The harmonic-balance problem in ``p₁`` at ``p₂`` (the last few cached; ``p1`` is
        where a new one is first built)."""
        return self._cached(self._hbs, self.basis, self.k, p2, p1)

    def split(self, U):
        """``(u, p₁)`` of the unknowns (``u`` the HB coefficients)."""
        U = np.asarray(U, float)
        return U[: self.n_hb], float(U[-1])

    def aux(self, U) -> np.ndarray:
        """The auxiliary unknowns of ``U``."""
        return np.asarray(U, float)[self.n_hb : self.n_hb + self.n_aux]

    def bordered(self, Tm):
        """``(v, w, g)`` of the bordered system of the test matrix ``Tm`` (``v`` and ``w`` in
        the scaled unknowns, ``wᵀ`` the left null vector; ``g`` dimensionless, complex for a
        complex ``Tm``; ``g = nan`` when the bordered matrix is singular)."""
        n = Tm.shape[0]
        M = np.zeros((n + 1, n + 1), dtype=np.result_type(Tm, self.b, self.c))
        M[:n, :n] = Tm * (self.T / self.nu)
        M[:n, n], M[n, :n] = self.b, self.c
        e = np.zeros(n + 1)
        e[-1] = 1.0
        try:
            lu = sla.lu_factor(M, check_finite=False)
        except (np.linalg.LinAlgError, ValueError):
            return np.zeros(n), np.zeros(n), np.nan
        vg = sla.lu_solve(lu, e, check_finite=False)
        wh = sla.lu_solve(lu, e, trans=1, check_finite=False)
        if not np.all(np.isfinite(vg)) or not np.all(np.isfinite(wh)):
            return np.zeros(n), np.zeros(n), np.nan
        return vg[:n], wh[:n], vg[n]

    def _vwg(self, u, aux, p1, p2, Ru=None):
        if Ru is None:
            _, Ru, ok = self.hb(p2, p1).linearize(u, p1)
            if not ok:
                return None, None, np.nan
        Tm, ok = self.test_matrix(u, aux, p1, p2, Ru)
        return self.bordered(Tm) if ok else (None, None, np.nan)

    def _rows(self, g) -> np.ndarray:
        """The real equations of ``g`` (one, or the real and imaginary parts)."""
        g = np.atleast_1d(g)
        return np.concatenate([g.real, g.imag]) if self.n_aux else g.real.astype(float)

    def _g(self, u, aux, p1, p2) -> np.ndarray:
        return self._rows(self._vwg(u, aux, p1, p2)[2])

    def residual(self, U, p):
        u, p1 = self.split(U)
        R, Ru, ok = self.hb(p, p1).linearize(u, p1)
        g = self._rows(self._vwg(u, self.aux(U), p1, p, Ru)[2] if ok else np.nan)
        return np.concatenate([R, g]), bool(ok and np.all(np.isfinite(g)))

    def linearize(self, U, p):
        u, p1 = self.split(U)
        aux = self.aux(U)
        hb = self.hb(p, p1)
        R, Ru, ok = hb.linearize(u, p1)
        n, m = self.n_hb, self.n_hb + self.n_aux
        J = np.zeros((self.n, self.n))
        v, w, g = self._vwg(u, aux, p1, p, Ru) if ok else (None, None, np.nan)
        rows = self._rows(g)
        if not ok or not np.all(np.isfinite(rows)):
            return np.concatenate([R, rows]), J, False
        J[:n, :n] = Ru
        J[:n, -1] = hb.parameter_derivative(u, p1)
        gu = self.test_gradient(u, aux, p1, p, v, w)
        if gu is None:
            return np.concatenate([R, rows]), J, False
        J[n:, :m] = self._rows(gu).reshape(-1, m) if self.n_aux else np.real(gu)
        k = _H_SECOND * self.p1_scale
        J[n:, -1] = (self._g(u, aux, p1 + k, p) - self._g(u, aux, p1 - k, p)) / (2 * k)
        return np.concatenate([R, rows]), J, bool(np.all(np.isfinite(J)))

    def parameter_derivative(self, U, p, R0=None):
        """``[R_{p₂}, g_{p₂}]``: central differences, ``1e-6·max(|p₂|, 1e-3)`` for ``R`` and
        ``1e-4`` of that scale for ``g`` (the Jacobian's noise)."""
        u, p1 = self.split(U)
        aux = self.aux(U)
        h = 1e-6 * max(abs(p), 1e-3)
        rp, _ = self.hb(p + h, p1).residual(u, p1)
        rm, _ = self.hb(p - h, p1).residual(u, p1)
        k = 100 * h
        gp, gm = self._g(u, aux, p1, p + k), self._g(u, aux, p1, p - k)
        return np.concatenate([(rp - rm) / (2 * h), (gp - gm) / (2 * k)])

    def relative(self, R, U, p):
        u, p1 = self.split(U)
        g = float(np.max(np.abs(R[self.n_hb :])))
        return max(self.hb(p, p1).relative(R[: self.n_hb], u, p1), g * G_WEIGHT)

    def state_of(self, U, p=None):
        u, _ = self.split(U)
        return np.concatenate([self.hb_any.state_of(u), self.aux_scale(), [self.p1_scale]])

    def direction_scale(self, du):
        du = np.asarray(du, float)
        return np.concatenate([self.hb_any.state_of(du[: self.n_hb]),
                               np.abs(du[self.n_hb :])])  # fmt: skip

    def expand(self, s):
        s = np.asarray(s, float)
        k = self.n_aux + 1
        return np.concatenate([self.hb_any.expand(s[:-k]), s[-k:]])

    @property
    def hb_any(self) -> HBProblem:
        """Any cached HB problem (the scaling helpers do not depend on the parameters)."""
        return next(iter(self._hbs.values()))

    def point(self, u, p, iterations, converged, R_u=None, *, hill=True,
              stability=True) -> PointData:  # fmt: skip
        uh, p1 = self.split(u)
        hb = self.hb(p, p1)
        d = hb.point(uh, p1, iterations, converged, None, hill=False, stability=False)
        v, w, g = self._vwg(uh, self.aux(u), p1, p)
        ok = v is not None and np.isfinite(g)
        if converged and ok:
            # renew the borders with the null vectors here (the zero set of g is unchanged)
            self.b, self.c = np.conj(w) / np.linalg.norm(w), np.conj(v) / np.linalg.norm(v)
        res = max(d.residual, abs(g) * G_WEIGHT) if ok else np.inf
        return dataclasses.replace(d, u=np.array(u, float), p=float(p), residual=res)


class FoldCurveProblem(CurveProblem):
    """Folds: ``T = R_u``; ``g_u = −wᵀ (∂R_u/∂u) S v / ν``, the directional derivative of
    the Jacobian along ``S v`` (two Jacobians, by the symmetry of the second derivatives).
    Parameters as :class:`CurveProblem`."""

    kind = "fold"

    def test_scale(self, amp):
        return np.tile(amp, self.basis.m)

    def test_matrix(self, u, aux, p1, p2, Ru):
        return Ru, True

    def test_gradient(self, u, aux, p1, p2, v, w):
        hb, h = self.hb(p2, p1), _H_SECOND
        dv = self.S * v
        _, Jp, okp = hb.linearize(u + h * dv, p1)
        _, Jm, okm = hb.linearize(u - h * dv, p1)
        if not (okp and okm):
            return None
        return -(w @ (Jp - Jm)) / (2 * h * self.nu)


class DoublingCurveProblem(CurveProblem):
    """Period doublings: the orbit written over two periods (``2H`` harmonics of
    ``ω/2``, :func:`~ridelab.nonlinear.aft.embed`) has a Jacobian that splits into the even
    harmonics (``R_u``) and the odd ones; ``T`` is the odd block, singular where a Floquet
    multiplier is −1 (the new branch's direction, as
    :meth:`~ridelab.nonlinear.harmonic_balance.HBProblem.doubling_direction`).
    ``g_u = wᵀ (∂T/∂u) S_T v / ν`` from the sampled tangents: with ``a_t = (Pᵀ W)_t`` and
    ``b_t = (Γ V)_t`` the samples of the two null vectors, ``∂/∂x_t (a_tᵀ J(x_t) b_t) =
    [(J(x_t + h b_t) − J(x_t − h b_t)) / 2h]ᵀ a_t`` (two batched tangent evaluations), then
    back to the coefficients through ``Γᵀ`` and the embedding. Parameters as
    :class:`CurveProblem`."""

    kind = "period-doubling"

    def __init__(self, family, harmonics, n_time, subharmonic, outputs, u0, p1_0, p2_0,
                 p1_scale, critical=-1.0) -> None:  # fmt: skip
        self.basis2 = fourier_basis(2 * harmonics, 2 * n_time)
        self._hb2s: dict[float, HBProblem] = {}
        H = harmonics
        self.rows = np.concatenate([[0], np.ravel([[4 * h - 1, 4 * h] for h in range(1, H + 1)])])
        super().__init__(family, harmonics, n_time, subharmonic, outputs, u0, p1_0, p2_0,
                         p1_scale, critical)  # fmt: skip

    def _odd(self):
        return np.repeat(self.basis2.index % 2 == 1, self.nx)

    def hb2(self, p2, p1) -> HBProblem:
        """The HB problem of the orbit over two periods (cached as :meth:`hb`)."""
        return self._cached(self._hb2s, self.basis2, 2 * self.k, p2, p1)

    def _C2(self, u):
        return embed(np.asarray(u).reshape(self.basis.m, self.nx), 2)

    def test_scale(self, amp):
        return np.tile(amp, self.basis2.m)[self._odd()]

    def test_matrix(self, u, aux, p1, p2, Ru):
        _, J2, ok = self.hb2(p2, p1).linearize(self._C2(u).ravel(), p1)
        odd = self._odd()
        return J2[np.ix_(odd, odd)], ok

    def test_gradient(self, u, aux, p1, p2, v, w):
        aft = self.hb2(p2, p1).aft(p1)
        b2, odd, h = self.basis2, self._odd(), _H_SECOND
        W2, V2 = np.zeros(odd.size), np.zeros(odd.size)
        W2[odd], V2[odd] = w, self.T * v
        a = b2.P.T @ W2.reshape(b2.m, self.nx)
        bt = b2.G @ V2.reshape(b2.m, self.nx)
        X = b2.G @ self._C2(u)
        Jp = aft.kernel.jacobian(X + h * bt, aft.R, aft.RD, aft.LOAD)
        Jm = aft.kernel.jacobian(X - h * bt, aft.R, aft.RD, aft.LOAD)
        gx = np.einsum("tij,ti->tj", (Jp - Jm) / (2 * h), a) / self.nu
        if not np.all(np.isfinite(gx)):
            return None
        return (b2.G.T @ gx)[self.rows].ravel()


class NeimarkSackerCurveProblem(CurveProblem):
    """Neimark–Sacker points: a Floquet exponent ``iκ`` on the imaginary axis, i.e. Hill's
    matrix ``T = R_u + iκ I`` singular (``(R_u + λ I) Y = 0`` for a perturbation
    ``e^{λt} y(t)``); the frequency ``κ`` (rad/s) is an auxiliary unknown and the complex
    border ``g`` gives two real equations. It starts at the Hill eigenvalue nearest
    ``i·|arg μ|/T`` (``μ`` the critical multiplier, T the orbit period);
    ``g_u = −wᵀ (∂R_u/∂u) S v / ν`` from the Jacobians along the real and imaginary parts of
    ``S v``, ``g_κ = −wᵀ (i S v) / ν``. Parameters as :class:`CurveProblem`."""

    kind = "neimark-sacker"
    n_aux = 1

    def start_aux(self, u, p1, p2, Ru):
        omega = self.hb(p2, p1).aft(p1).omega
        self.omega0 = float(omega)
        target = abs(np.angle(self.critical)) * omega / (2 * np.pi)
        lam = -np.linalg.eigvals(Ru)
        return np.array([float(lam[np.argmin(np.abs(lam - 1j * target))].imag)])

    def aux_scale(self):
        return np.array([self.omega0])

    def test_scale(self, amp):
        return np.tile(amp, self.basis.m)

    def test_matrix(self, u, aux, p1, p2, Ru):
        return Ru + 1j * float(aux[0]) * np.eye(Ru.shape[0]), True

    def test_gradient(self, u, aux, p1, p2, v, w):
        hb, h = self.hb(p2, p1), _H_SECOND
        dv = self.S * v
        dJ = []
        for part in (dv.real, dv.imag):
            _, Jp, okp = hb.linearize(u + h * part, p1)
            _, Jm, okm = hb.linearize(u - h * part, p1)
            if not (okp and okm):
                return None
            dJ.append((Jp - Jm) / (2 * h))
        gu = -(w @ (dJ[0] + 1j * dJ[1])) / self.nu
        gk = -(w @ (1j * self.T * v)) / self.nu
        return np.concatenate([gu, [gk]])


_PROBLEMS.update({FoldCurveProblem.kind: FoldCurveProblem,
                  DoublingCurveProblem.kind: DoublingCurveProblem,
                  NeimarkSackerCurveProblem.kind: NeimarkSackerCurveProblem})  # fmt: skip


# --- cusps and extrema -----------------------------------------------------------------------
def _locate_extremum(eng: Engine, a, b, max_iter: int = 60):
    """The extremum of the second parameter between curve points ``a`` and ``b``: Illinois
    regula falsi on the tangent's parameter component along the chord, every trial point
    corrected onto the curve in the hyperplane normal to the chord. ``(z, converged,
    residual, tangent)`` in the engine's scaled variables (None when a correction fails)."""
    za, zb = eng.scale(a.data.u, a.data.p), eng.scale(b.data.u, b.data.p)
    L = float(np.linalg.norm(zb - za))
    e = (zb - za) / L

    def trial(sig):
        z, it, ok, Ru, Rp, r = eng.correct(za + sig * e, e)
        if not ok:
            return None
        t, _, _ = eng.tangent(Ru, Rp, e)
        return z, float(t[-1]), r, t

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


# --- the entry point ----------------------------------------------------------------------------
def _check_start(point, branch):
    """The branch's context after checking ``point`` is a fold or period doubling of a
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
            "parameter is not supported yet (only 'fold' and 'period-doubling')"
        )
    if point.kind not in _PROBLEMS:
        raise ParameterError(f"point.kind = {point.kind!r}: expected a 'fold' or "
                             "'period-doubling' point")  # fmt: skip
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
def continue_bifurcation(point, parameter: str, start: float, stop: float, *, branch,
                         step: StepControl | dict | None = None,
                         progress: Progress = None) -> BifurcationCurve:  # fmt: skip
    """Continue a fold or a period doubling of a harmonic-balance branch in a second
    parameter: the bifurcation curve in the plane of the two parameters, with the cusps of
    fold curves (module docstring).

    Parameters
    ----------
    point : Bifurcation
        A fold or a period doubling of ``branch`` (``kind`` ``"fold"`` or
        ``"period-doubling"``, one of ``branch.bifurcations``).
    parameter : str
        The second parameter: ``"excitation.amplitude"`` (road m, or force N),
        ``"excitation.frequency_hz"`` (Hz), ``"speed"`` (m/s) or a model path
        ``"element.parameter"`` (its unit); not the branch's own parameter.
    start, stop : float
        The range of the second parameter, in its unit (m or N for the amplitude, Hz, m/s, or
        the model parameter's SI unit). The curve starts at ``start`` (when
        it differs from the value on the branch, the point is first carried there) and goes
        towards ``stop``; past a cusp it turns back and ends where it leaves the range.
    branch : Branch
        The branch from :func:`ridelab.continuation` (``method="harmonic-balance"``) that
        holds ``point``: its model, excitation, harmonics and samples are the curve's.
    step : StepControl or dict, optional
        Step control of the curve (default the branch's); its ``tol`` bounds the HB residual
        and ``1e-2·|g|`` (``g`` the relative smallest singular value of the test matrix).
    progress : None, bool or callable
        :mod:`ridelab.progress` (``done``: the distance of the second parameter from
        ``start``, in its unit).

    Returns
    -------
    BifurcationCurve
        ``values[first]`` and ``values[second]`` along the curve, the orbits, cusps and
        extrema of the second parameter in ``special_points``, ``termination`` and
        ``message`` (where and why it stopped).

    Raises
    ------
    ParameterTypeError
        ``point`` not a Bifurcation, ``branch`` not a Branch, ``parameter`` not a str.
    ParameterError
        A point of another kind (Neimark–Sacker and branch points are not supported yet),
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
    ctx = _check_start(point, branch)
    fam2 = TwoParameterFamily(ctx.family, parameter)
    start, stop = _range(fam2, start, stop)
    step = ctx.step if step is None else options_of(StepControl, step, name="step")
    p2b = fam2.value_of_branch()
    pb = _PROBLEMS[point.kind](fam2, ctx.harmonics, ctx.n_time, ctx.subharmonic, ctx.outputs,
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
    return _curve(pb, eng, pts, term, _message(fam2, pts, term, lo, hi, stop))


def _curve(pb: CurveProblem, eng: Engine, pts, term, message) -> BifurcationCurve:
    """The result of the engine's points, cusps located between them."""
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
        U, p2 = eng.unscale(z)
        uh, p1 = pb.split(U)
        C = uh.reshape(pb.basis.m, -1)
        special.append(SpecialPoint(
            kind="cusp" if cusp else "extremum", values={p1n: float(p1), p2n: float(p2)}, index=i,
            coefficients=frozen_array(C), state=frozen_array(C[0] + C[1::2].sum(axis=0)),
            located_by="regula-falsi", converged=bool(conv), residual=float(res)))  # fmt: skip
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
        units=units,
    )  # fmt: skip
