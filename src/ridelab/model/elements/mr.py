"""Magnetorheological damper: Spencer's phenomenological (modified Bouc–Wen) model."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ridelab.model.elements.base import (
    Element,
    GaussianStats,
    Linearization,
    covariance_condition,
    standard_gauss_hermite,
)
from ridelab.model.elements.scalar import scalar_helper
from ridelab.model.params import param

__all__ = ["SpencerMRDamper", "SpencerParameters", "spencer_core", "spencer_law"]


@scalar_helper
def spencer_core(al, c0, c1, k0, beta, gamma, A, n, d, v, zz, y):
    """The Spencer et al. (1997) MR-damper law at given coefficients — written once, for
    :func:`spencer_law` and the semi-active MR law (scalars, or arrays of equal shapes):
    ``(f_d, ż, ẏ)``, the damping force ``c1·ẏ`` (N) and the rates of the Bouc–Wen state
    ``z`` (m/s) and of the internal displacement ``y`` (m/s), with ``x = d``::

        ẏ = (α·z + c0·ẋ + k0·(x − y)) / (c0 + c1)
        ż = −γ·|ẋ − ẏ|·z·|z|^(n−1) − β·(ẋ − ẏ)·|z|^n + A·(ẋ − ẏ)
    """
    yd = (al * zz + c0 * v + k0 * (d - y)) / (c0 + c1)
    r = v - yd
    az = abs(zz)
    azn1 = 1.0 if n == 1.0 else az ** (n - 1.0)
    zd = -gamma * abs(r) * zz * azn1 - beta * r * azn1 * az + A * r
    return (c1 * yd, zd, yd)


def spencer_law(al, c0, c1, k0, k1, x0, beta, gamma, A, n, d, v, ys, vs, zz, y):
    """Compiled law of :class:`SpencerMRDamper` (row ``[α, c0, c1, k0, k1, x0, β, γ, A, n]``,
    scaled, at the command voltage): ``(f, ż, ẏ)`` in N, m/s, m/s."""
    fd, zd, yd = spencer_core(al, c0, c1, k0, beta, gamma, A, n, d, v, zz, y)
    return (fd + k1 * (d - x0), zd, yd)


@dataclass(frozen=True, kw_only=True)
class SpencerParameters(Element):
    """Abstract: the parameters of Spencer's phenomenological MR-damper model, shared by the
    passive-command :class:`SpencerMRDamper` and the semi-active
    :class:`~ridelab.model.elements.SemiActiveMRDamper` (SI values of Spencer et al. 1997)."""

    c0a: float = param(2100.0, unit="N*s/m", rule="nonnegative")
    c0b: float = param(350.0, unit="N*s/(m*V)", rule="nonnegative")
    k0: float = param(4690.0, unit="N/m", rule="nonnegative")
    c1a: float = param(28300.0, unit="N*s/m", rule="positive")
    c1b: float = param(295.0, unit="N*s/(m*V)", rule="nonnegative")
    k1: float = param(500.0, unit="N/m", rule="nonnegative")
    x0: float = param(0.0, unit="m")
    alpha_a: float = param(14000.0, unit="N/m", rule="nonnegative")
    alpha_b: float = param(69500.0, unit="N/(m*V)", rule="nonnegative")
    beta: float = param(3.63e6, unit="1/m^n", rule="nonnegative")
    gamma: float = param(3.63e6, unit="1/m^n", rule="nonnegative")
    A: float = param(301.0, unit="-", rule="positive")
    n: float = param(2.0, unit="-", rule="at_least_one")
    scale: float = param(1.0, unit="-", rule="positive")

    def tangent(
        self, d: float, v: float = 0.0, z=None, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """Central-difference Jacobians of force and state rate over ``(δ, δ̇, z…)``."""
        z = self.rest_states(d) if z is None else np.asarray(z, float)
        x = np.array([d, v, *z])
        m = x.size
        jf, jz = np.zeros(m), np.zeros((m - 2, m))
        for i in range(m):
            h = 1e-7 * max(1.0, abs(x[i]))
            xp, xm = x.copy(), x.copy()
            xp[i] += h
            xm[i] -= h
            jf[i] = (self.force(xp[0], xp[1], xp[2:]) - self.force(xm[0], xm[1], xm[2:])) / (2 * h)
            jz[:, i] = (
                self.state_rate(xp[0], xp[1], xp[2:]) - self.state_rate(xm[0], xm[1], xm[2:])
            ) / (2 * h)
        return Linearization(
            k=float(jf[0]),
            c=float(jf[1]),
            f0=float(self.force(d, v, z)),
            kz=jf[2:],
            rate_d=jz[:, 0],
            rate_v=jz[:, 1],
            rate_z=jz[:, 2:],
        )


@dataclass(frozen=True, kw_only=True)
class SpencerMRDamper(SpencerParameters):
    """MR damper, phenomenological model of Spencer, Dyke, Sain & Carlson (1997).

    With ``x = δ`` and internal states ``z`` (m) and ``y`` (m, the internal displacement)::

        f = c1·ẏ + k1·(x − x0)                         (tension positive; x0 the accumulator offset)
        ż = −γ·|ẋ − ẏ|·z·|z|^(n−1) − β·(ẋ − ẏ)·|z|^n + A·(ẋ − ẏ)
        ẏ = (α·z + c0·ẋ + k0·(x − y)) / (c0 + c1)

    with the command voltage ``u`` (V) entering ``α = αa + αb·u``, ``c1 = c1a + c1b·u``,
    ``c0 = c0a + c0b·u``. The force is written about the static deflection (``x0`` contributes a
    constant preload ``−k1·x0`` that the equilibrium solver sees). Defaults are the SI values of
    Spencer et al. (1997, J. Eng. Mech. 123(3)), identified on a small 1.5 kN damper: scale
    ``scale`` multiplies every force coefficient for a vehicle-size damper.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    c0a, c0b : float
        Viscous coefficients, N·s/m and N·s/(m·V).
    k0 : float
        Stiffness of the Bouc–Wen branch, N/m.
    c1a, c1b : float
        Low-velocity roll-off damping, N·s/m and N·s/(m·V).
    k1 : float
        Accumulator stiffness, N/m.
    x0 : float
        Accumulator initial displacement, m.
    alpha_a, alpha_b : float
        Bouc–Wen force coefficient, N/m and N/(m·V).
    beta, gamma : float
        Loop shape, 1/mⁿ.
    A : float
        Bouc–Wen A, -.
    n : float
        Exponent, -.
    voltage : float
        Command voltage, V (constant; semi-active laws change it in time).
    scale : float
        Force scale factor applied to c0, c1, k0, k1, α, -.
    """

    voltage: float = param(0.0, unit="V", rule="nonnegative")
    n_states: ClassVar[int] = 2
    type_code: ClassVar[int] = 7
    state_names: ClassVar[tuple[str, ...]] = ("z", "y")
    state_units: ClassVar[tuple[str, ...]] = ("m", "m")

    def coefficients(self, voltage: float | None = None):
        """``(α, c0, c1, k0, k1)`` at a command voltage (V), SI units, scaled."""
        u = self.voltage if voltage is None else voltage
        s = self.scale
        return (
            s * (self.alpha_a + self.alpha_b * u),
            s * (self.c0a + self.c0b * u),
            s * (self.c1a + self.c1b * u),
            s * self.k0,
            s * self.k1,
        )

    law = staticmethod(spencer_law)

    def rest_states(self, d) -> np.ndarray:
        d = np.asarray(d, float)
        return np.stack([np.zeros(d.shape), d], axis=-1)

    def static_force(self, d: float, *, speed: float = 0.0) -> float:
        return float(self.scale * self.k1 * (d - self.x0))

    def static_stiffness(self, d: float, *, speed: float = 0.0) -> float:
        return float(self.scale * self.k1)

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """Gaussian equivalent coefficients by Stein's lemma on a 4-D Gauss–Hermite rule
        (order 7, 2401 nodes) over ``(δ, δ̇, z, y)``; the tangent when the covariance is
        singular."""
        mean = np.asarray(stats.mean, float)
        cov = np.asarray(stats.cov, float)
        if covariance_condition(cov) > 1e10:
            return self.tangent(mean[0], mean[1], mean[2:])
        u, w = standard_gauss_hermite(7, 4)
        L = np.linalg.cholesky(cov)
        x = mean[:, None] + L @ u
        f = self.force(x[0], x[1], x[2:].T)
        r = self.state_rate(x[0], x[1], x[2:].T)
        dev = x - mean[:, None]
        gf = np.linalg.solve(cov, dev @ (w * (f - w @ f)))
        gz = np.linalg.solve(cov, dev @ (w[:, None] * (r - w @ r))).T
        return Linearization(
            k=gf[0],
            c=gf[1],
            f0=float(w @ f),
            kz=gf[2:],
            rate_d=gz[:, 0],
            rate_v=gz[:, 1],
            rate_z=gz[:, 2:],
        )

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        al, c0, c1, k0, k1 = self.coefficients()
        return np.array([al, c0, c1, k0, k1, self.x0, self.beta, self.gamma, self.A, self.n])
