"""Polynomial springs and dampers (seeds 001, 002, 003, 004)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ridelab.model.elements.base import MemorylessElement
from ridelab.model.elements.scalar import select
from ridelab.model.params import param

__all__ = [
    "PolynomialSpring",
    "PolynomialDamper",
    "CubicSpringDamper",
    "polynomial_spring_law",
    "polynomial_damper_law",
    "cubic_spring_damper_law",
]


def polynomial_spring_law(k0, k1, k2, k3, d, v, ys, vs):
    """Compiled law of :class:`PolynomialSpring` (row ``[k0, k1, k2, k3]``): ``(f,)``, N."""
    return (k0 + d * (k1 + d * (k2 + d * k3)),)


def polynomial_damper_law(c1, c2, c3, b1, b2, b3, d, v, ys, vs):
    """Compiled law of :class:`PolynomialDamper` (row ``[c1, c2, c3, c1_bump, c2_bump,
    c3_bump]``): rebound coefficients for ``v > 0``, bump ones otherwise; ``(f,)``, N."""
    reb = v > 0.0
    a1, a2, a3 = select(reb, c1, b1), select(reb, c2, b2), select(reb, c3, b3)
    return (v * (a1 + v * (a2 + v * a3)),)


def cubic_spring_damper_law(k3, c, d, v, ys, vs):
    """Compiled law of :class:`CubicSpringDamper` (row ``[k3, c]``): ``(f,)``, N."""
    return (k3 * d * d * d + c * v,)


@dataclass(frozen=True, kw_only=True)
class PolynomialSpring(MemorylessElement):
    """Polynomial spring ``f = k0 + k1·δ + k2·δ² + k3·δ³`` (tension-positive, δ in m).

    Softening (``k3 < 0``), asymmetric (``k2 ≠ 0``) and negative-stiffness (``k1 < 0``, a
    bistable oscillator) laws are allowed; ``k0`` is a preload (seed 004: −2316.4 N). Seed
    002's softening spring ``ks1·d − ks3·d³`` is ``k1 = ks1``, ``k3 = −ks3``.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    k0 : float
        Force at zero deflection, N.
    k1 : float
        Linear stiffness, N/m (negative for a bistable spring; the static equilibrium must
        then be stable for the linear analyses).
    k2 : float
        Quadratic coefficient, N/m².
    k3 : float
        Cubic coefficient, N/m³.
    """

    k0: float = param(0.0, unit="N", doc="preload at zero deflection")
    k1: float = param(0.0, unit="N/m", doc="linear stiffness")
    k2: float = param(0.0, unit="N/m^2", doc="quadratic coefficient")
    k3: float = param(0.0, unit="N/m^3", doc="cubic coefficient")
    type_code: ClassVar[int] = 2
    law = staticmethod(polynomial_spring_law)
    passive: ClassVar[bool] = True

    def derivatives(self, d, v, *, speed: float = 0.0):
        d = np.asarray(d, float)
        return self.k1 + d * (2 * self.k2 + 3 * self.k3 * d), np.zeros(np.shape(v))

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array([self.k0, self.k1, self.k2, self.k3])


@dataclass(frozen=True, kw_only=True)
class PolynomialDamper(MemorylessElement):
    """Polynomial, possibly asymmetric damper.

    ``f = c1·δ̇ + c2·δ̇² + c3·δ̇³`` in rebound (extension, ``δ̇ > 0``) and
    ``f = c1_bump·δ̇ + c2_bump·δ̇² + c3_bump·δ̇³`` in bump (compression, ``δ̇ < 0``); the bump
    coefficients default to the rebound ones. Negative coefficients are allowed: seed 002's
    "hysteretic" (van der Pol) damper ``−cs1·v + cs3·v³`` is ``c1 = −cs1, c3 = cs3``; seed 004's
    ``c1·ẋ + c2·ẋ²`` with ẋ the compression velocity is ``c1, c2 = −c2_paper`` here.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    c1, c2, c3 : float
        Rebound coefficients, N·s/m, N·s²/m², N·s³/m³.
    c1_bump, c2_bump, c3_bump : float or None
        Bump coefficients, N·s/m, N·s²/m², N·s³/m³; None = same as rebound.
    """

    c1: float = param(0.0, unit="N*s/m", doc="linear coefficient (rebound)")
    c2: float = param(0.0, unit="N*s^2/m^2", doc="quadratic coefficient (rebound)")
    c3: float = param(0.0, unit="N*s^3/m^3", doc="cubic coefficient (rebound)")
    c1_bump: float | None = param(None, unit="N*s/m", doc="linear coefficient (bump)")
    c2_bump: float | None = param(None, unit="N*s^2/m^2", doc="quadratic coefficient (bump)")
    c3_bump: float | None = param(None, unit="N*s^3/m^3", doc="cubic coefficient (bump)")
    type_code: ClassVar[int] = 3
    law = staticmethod(polynomial_damper_law)

    @property
    def passive(self) -> bool:  # type: ignore[override]
        return min(self.c1, self._bump()[0]) >= 0 and min(self.c3, self._bump()[2]) >= 0

    def _bump(self) -> tuple[float, float, float]:
        return (
            self.c1 if self.c1_bump is None else self.c1_bump,
            self.c2 if self.c2_bump is None else self.c2_bump,
            self.c3 if self.c3_bump is None else self.c3_bump,
        )

    def _coeffs(self, v):
        b1, b2, b3 = self._bump()
        reb = v > 0
        return np.where(reb, self.c1, b1), np.where(reb, self.c2, b2), np.where(reb, self.c3, b3)

    def derivatives(self, d, v, *, speed: float = 0.0):
        v = np.asarray(v, float)
        a1, a2, a3 = self._coeffs(v)
        return np.zeros(np.shape(d)), a1 + v * (2 * a2 + 3 * a3 * v)

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array([self.c1, self.c2, self.c3, *self._bump()])


@dataclass(frozen=True, kw_only=True)
class CubicSpringDamper(MemorylessElement):
    """Purely cubic spring with a viscous damper: ``f = k3·δ³ + c·δ̇`` — the coupling of a
    nonlinear energy sink (seed 003: ``KNL·e³ + C2·ė``).

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    k3 : float
        Cubic stiffness, N/m³ (>= 0).
    c : float
        Viscous damping, N·s/m (>= 0).
    """

    k3: float = param(unit="N/m^3", rule="nonnegative", doc="cubic stiffness")
    c: float = param(0.0, unit="N*s/m", rule="nonnegative", doc="viscous damping")
    type_code: ClassVar[int] = 6
    law = staticmethod(cubic_spring_damper_law)

    def derivatives(self, d, v, *, speed: float = 0.0):
        d = np.asarray(d, float)
        return 3 * self.k3 * d**2, np.full(np.shape(v), self.c)

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array([self.k3, self.c])
