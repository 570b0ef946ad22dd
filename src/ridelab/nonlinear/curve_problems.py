"""The minimally extended systems of :func:`ridelab.nonlinear.continue_bifurcation`: one
continuation problem per bifurcation kind on the public engine
(:mod:`ridelab.nonlinear.curves` explains the system; :class:`CurveProblem` is the recipe),
and the forced systems of two parameters they are built on (:class:`TwoParameterFamily`).
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from typing import Any

import numpy as np
import scipy.linalg as sla

from ridelab import validation as V
from ridelab.errors import ParameterError, ParameterTypeError, UnknownParameterError
from ridelab.model.params import parameter_fields
from ridelab.model.system import assemble
from ridelab.nonlinear.aft import Forcing, embed, fourier_basis
from ridelab.nonlinear.continuation import PARAMETER_ALIASES
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad
from ridelab.nonlinear.harmonic_balance import HBProblem
from ridelab.nonlinear.problem import ContinuationProblem, PointData

__all__ = ["TwoParameterFamily", "CurveProblem", "FoldCurveProblem", "DoublingCurveProblem",
           "NeimarkSackerCurveProblem", "PROBLEMS", "G_WEIGHT"]  # fmt: skip

#: relative step of the directional derivatives of the Jacobian and of g (scaled units): the
#: Jacobian is itself a central difference (noise ~1e-9), so a smaller step amplifies noise
_H_SECOND = 1e-4
#: weight of |g| (the relative smallest singular value, computed from a central-difference
#: Jacobian) in the convergence measure: the Jacobian's rounding noise (~1e-9 relative) is
#: a floor of |g| that the HB tolerance (1e-10) must not be asked to pass
G_WEIGHT = 1e-2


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
    problem: unknowns ``U = [u, a, p₁]`` (``u`` the HB coefficients ravelled, ``a`` the
    ``n_aux`` auxiliary unknowns), parameter ``p₂``, equations ``[R(u, p₁; p₂), g]`` with
    ``g`` the border of the bordered test matrix ``T(u, a, p₁; p₂)·S_T / ν`` (one real
    equation, or the real and imaginary parts of a complex ``g`` when ``n_aux = 1``; the
    module docstring of :mod:`ridelab.nonlinear.curves`).

    Recipe for a kind: ``kind`` (the name), :meth:`test_matrix` ``(u, aux, p1, p2, Ru) ->
    (T, ok)`` (singular exactly at the bifurcation), :meth:`test_scale` (the per-column
    scale ``S_T`` of ``T`` from per-state amplitudes), :meth:`test_gradient` ``(u, aux, p1,
    p2, v, w) -> ∂g/∂[u, a]`` (``v``, ``w`` the bordered system's null vectors, scaled) and,
    with auxiliary unknowns, ``n_aux``, :meth:`start_aux` and :meth:`aux_scale`.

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


#: the problem of each supported kind
PROBLEMS: dict[str, type[CurveProblem]] = {
    FoldCurveProblem.kind: FoldCurveProblem,
    DoublingCurveProblem.kind: DoublingCurveProblem,
    NeimarkSackerCurveProblem.kind: NeimarkSackerCurveProblem,
}
