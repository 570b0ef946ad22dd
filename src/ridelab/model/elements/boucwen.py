"""Bouc–Wen hysteretic spring with a parallel viscous damper (seeds 000 and 003)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ridelab.errors import parameter_error
from ridelab.model.elements.base import (
    Element,
    GaussianStats,
    Linearization,
    covariance_condition,
)
from ridelab.model.elements.scalar import scalar_helper
from ridelab.model.params import param

__all__ = ["BoucWenSpring", "bouc_wen_law", "bouc_wen_rate", "bouc_wen_rate_derivatives"]

_SQRT_2_PI = np.sqrt(2.0 / np.pi)


@scalar_helper
def bouc_wen_rate(A, beta, gamma, n, v, u):
    """Bouc–Wen rate ``u̇ = A·δ̇ − β·|δ̇|·|u|^(n−1)·u − γ·δ̇·|u|^n`` (m/s; displacement-form β,
    γ in 1/mⁿ) — written once, for :func:`bouc_wen_law` (scalars, or arrays)."""
    au = abs(u)
    aun1 = 1.0 if n == 1.0 else au ** (n - 1.0)
    return A * v - beta * abs(v) * aun1 * u - gamma * v * aun1 * au


def bouc_wen_rate_derivatives(A, beta, gamma, n, sgn_v, abs_v, v, u):
    """``(∂u̇/∂δ̇, ∂u̇/∂u)`` of :func:`bouc_wen_rate` (-, 1/s) at arrays of ``u``, given
    ``sgn δ̇``, ``|δ̇|`` and ``δ̇``. Both are linear in these three, so their conditional
    expectations given ``u`` in their place give the conditional expectations of the
    derivatives (the Gaussian equivalent linearization)."""
    au = np.abs(u)
    aun1 = au ** (n - 1)
    dv = A - beta * sgn_v * aun1 * u - gamma * au**n
    du = -n * aun1 * (beta * abs_v + gamma * v * np.sign(u))
    return dv, du


def bouc_wen_law(k, c, alpha, A, beta, gamma, n, d_s, f_s, d, v, ys, vs, u):
    """Compiled law of :class:`BoucWenSpring` (row ``[k, c, α, A, β_u, γ_u, n, δ_s, f_s]``,
    displacement-form β, γ): ``(f, u̇)`` in N and m/s."""
    rate = bouc_wen_rate(A, beta, gamma, n, v, u)
    return (f_s + alpha * k * (d - d_s) + (1.0 - alpha) * k * u + c * v, rate)


@dataclass(frozen=True, kw_only=True)
class BoucWenSpring(Element):
    """Bouc–Wen hysteretic spring in parallel with a viscous damper.

    Displacement-unit form (seed 000, ``D`` is None), internal state ``u`` in m (the state
    ``<name>.z`` of the assembled system)::

        f = f_s + α·k·(δ − δ_s) + (1 − α)·k·u + c·δ̇
        u̇ = A·δ̇ − β·|δ̇|·|u|^(n−1)·u − γ·δ̇·|u|^n

    Dimensionless form with yield displacement ``D`` (seed 003, eqs 8–11 and 13–14):
    ``f = … + (1 − α)·k·D·z`` and ``ż = D⁻¹·δ̇·[A − |z|^n·(β·sgn(δ̇·z) + γ)]``. It is the
    displacement form with ``u = D·z`` and ``β/Dⁿ, γ/Dⁿ`` in place of ``β, γ``; the internal
    state is always ``u = D·z`` (m), so both forms share one kernel.

    The hysteresis acts on deviations from static equilibrium (``u = 0`` at rest), as the seeds
    write their equations: the static load ``f_s = k·(α + (1 − α)·A)·δ_s`` is carried by the
    elastic (small-amplitude) stiffness. ``δ_s`` is the ``static`` argument of the laws: the
    static deflection at the assembled system's equilibrium (:func:`ridelab.model.assemble`),
    0 for a model without gravity or preload; it is not a parameter. ``α`` is the "nonlinear
    level": α = 1 is a linear spring; α < 0 (seed 003's negative linear stiffness) is
    allowed.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    k : float
        Initial (elastic) stiffness, N/m (>= 0).
    c : float
        Parallel viscous damping, N·s/m (>= 0).
    alpha : float
        Ratio of post-yield to elastic stiffness, - (<= 1).
    A : float
        Bouc–Wen A, - (> 0).
    beta, gamma : float
        Loop-shape parameters, 1/mⁿ in the displacement form, - in the dimensionless form.
    n : float
        Smoothness exponent, - (>= 1).
    D : float or None
        Yield displacement, m, selecting the dimensionless form; None for the displacement form.
    """

    k: float = param(unit="N/m", rule="nonnegative", doc="elastic stiffness")
    c: float = param(0.0, unit="N*s/m", rule="nonnegative", doc="parallel viscous damping")
    alpha: float = param(1.0, unit="-", rule="at_most_one", doc="nonlinear level (1 = linear)")
    A: float = param(1.0, unit="-", rule="positive", doc="Bouc-Wen A")
    beta: float = param(unit="1/m^n or -", doc="Bouc-Wen beta")
    gamma: float = param(unit="1/m^n or -", doc="Bouc-Wen gamma")
    n: float = param(1.0, unit="-", rule="at_least_one", doc="Bouc-Wen smoothness exponent")
    D: float | None = param(None, unit="m", rule="positive", doc="yield displacement")
    n_states: ClassVar[int] = 1
    type_code: ClassVar[int] = 5
    state_names: ClassVar[tuple[str, ...]] = ("z",)
    state_units: ClassVar[tuple[str, ...]] = ("m",)
    law = staticmethod(bouc_wen_law)

    def _check(self) -> None:
        if self.beta + self.gamma <= 0 and self.alpha < 1:
            raise parameter_error(
                f"{self.name}.beta+gamma",
                self.beta + self.gamma,
                "must be > 0 for a bounded hysteresis loop (|u| ≤ (A/(β+γ))^(1/n))",
            )

    # displacement-form shape parameters
    @property
    def beta_u(self) -> float:
        """β of the displacement-unit form, 1/mⁿ."""
        return self.beta if self.D is None else self.beta / self.D**self.n

    @property
    def gamma_u(self) -> float:
        """γ of the displacement-unit form, 1/mⁿ."""
        return self.gamma if self.D is None else self.gamma / self.D**self.n

    @property
    def elastic_stiffness(self) -> float:
        """Small-amplitude stiffness ``k·(α + (1 − α)·A)``, N/m."""
        return self.k * (self.alpha + (1 - self.alpha) * self.A)

    def static_force(self, d: float, *, speed: float = 0.0) -> float:
        return self.elastic_stiffness * d

    def static_stiffness(self, d: float, *, speed: float = 0.0) -> float:
        return self.elastic_stiffness

    def _rate_derivatives(self, v, u):
        return bouc_wen_rate_derivatives(
            self.A, self.beta_u, self.gamma_u, self.n, np.sign(v), np.abs(v), v, u
        )

    def _linearization(self, rate_v, rate_z, f0=0.0) -> Linearization:
        return Linearization(
            k=self.alpha * self.k,
            c=self.c,
            f0=f0,
            kz=np.array([(1 - self.alpha) * self.k]),
            rate_d=np.zeros(1),
            rate_v=np.array([rate_v]),
            rate_z=np.array([[rate_z]]),
        )

    def tangent(
        self, d: float, v: float = 0.0, z=None, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        u = 0.0 if z is None else float(np.asarray(z, float).ravel()[0])
        dv, du = self._rate_derivatives(np.float64(v), np.float64(u))
        f0 = float(self.force(np.float64(d), np.float64(v), np.array([u]), static=static))
        return self._linearization(float(dv), float(du), f0)

    def wen_coefficients(self, sigma_v: float, sigma_u: float, e_vu: float) -> tuple[float, float]:
        """Wen's closed-form equivalent coefficients for n = 1 and zero means.

        ``u̇ ≈ −c_e·δ̇ − k_e·u`` with ``c_e = √(2/π)(β·E[δ̇u]/σ_δ̇ + γ·σ_u) − A`` and
        ``k_e = √(2/π)(β·σ_δ̇ + γ·E[δ̇u]/σ_u)`` (Wen 1980), β, γ of the displacement form.

        Returns
        -------
        c_e, k_e : float
            -, 1/s.
        """
        b, g = self.beta_u, self.gamma_u
        if sigma_v <= 0 or sigma_u <= 0:
            return -self.A, 0.0
        ce = _SQRT_2_PI * (b * e_vu / sigma_v + g * sigma_u) - self.A
        ke = _SQRT_2_PI * (b * sigma_v + g * e_vu / sigma_u)
        return float(ce), float(ke)

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        mean = np.asarray(stats.mean, float)
        cov = np.asarray(stats.cov, float)
        mv, mu = mean[1], mean[2]
        cvu = cov[np.ix_([1, 2], [1, 2])]
        sv, su = np.sqrt(max(cvu[0, 0], 0.0)), np.sqrt(max(cvu[1, 1], 0.0))
        f0 = float(self.force(mean[0], mv, np.array([mu]), static=static))
        if self.n == 1.0 and abs(mv) <= 1e-12 * max(sv, 1e-300) and abs(mu) <= 1e-12 * max(su, 1):
            ce, ke = self.wen_coefficients(sv, su, cvu[0, 1])
            return self._linearization(-ce, -ke, f0)
        if sv <= 0 or su <= 0 or covariance_condition(cvu) > 1e10:
            dv, du = self._rate_derivatives(np.float64(mv), np.float64(mu))
            return self._linearization(float(dv), float(du), f0)
        dv, du = self._gaussian_rate_derivatives(mv, mu, cvu)
        return self._linearization(dv, du, f0)

    def _gaussian_rate_derivatives(self, mv, mu, cvu) -> tuple[float, float]:
        """``E[∂φ/∂δ̇]`` and ``E[∂φ/∂u]`` for Gaussian ``(δ̇, u)``: the velocity expectation in
        closed form given u (``E[sgn δ̇ | u] = erf(m/(s√2))``, …), then adaptive quadrature over u
        with a breakpoint at the kink u = 0 (Gauss–Hermite converges only as 1/N on the
        kinks)."""
        from scipy.integrate import quad
        from scipy.special import erf

        sv, su = np.sqrt(cvu[0, 0]), np.sqrt(cvu[1, 1])
        rho = float(np.clip(cvu[0, 1] / (sv * su), -1.0, 1.0))
        s = sv * np.sqrt(max(1.0 - rho * rho, 0.0))
        b, g, n, A = self.beta_u, self.gamma_u, self.n, self.A

        def cond(u):
            m = mv + rho * sv * (u - mu) / su
            if s > 0:
                sg = erf(m / (s * np.sqrt(2.0)))
                av = m * sg + s * np.sqrt(2.0 / np.pi) * np.exp(-0.5 * (m / s) ** 2)
            else:
                sg, av = np.sign(m), abs(m)
            pdf = np.exp(-0.5 * ((u - mu) / su) ** 2) / (su * np.sqrt(2 * np.pi))
            dv, du = bouc_wen_rate_derivatives(A, b, g, n, sg, av, m, u)
            return dv * pdf, du * pdf

        lo, hi = mu - 12 * su, mu + 12 * su
        pts = [0.0] if lo < 0 < hi else None
        ev = quad(lambda u: cond(u)[0], lo, hi, points=pts, epsabs=1e-13, epsrel=1e-10, limit=200)
        eu = quad(lambda u: cond(u)[1], lo, hi, points=pts, epsabs=1e-13, epsrel=1e-10, limit=200)
        return float(ev[0]), float(eu[0])

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array(
            [
                self.k,
                self.c,
                self.alpha,
                self.A,
                self.beta_u,
                self.gamma_u,
                self.n,
                static,
                self.elastic_stiffness * static,
            ]
        )
