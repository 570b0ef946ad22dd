"""Tyre: linear or cubic radial stiffness, viscous damping, speed dependence, lift-off."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ridelab.errors import ParameterTypeError
from ridelab.model.elements.base import GaussianStats, Linearization, MemorylessElement
from ridelab.model.elements.scalar import minimum, select
from ridelab.model.params import param

__all__ = ["Tyre", "tyre_law"]


def tyre_law(k, k3, c, lift_off, d, v, ys, vs):
    """Compiled law of :class:`Tyre` (row ``[k(V), k_cubic, c(V), lift_off]``): ``(f,)``, N."""
    f = k * d + k3 * d * d * d + c * v
    if lift_off != 0.0:
        f = select(d < 0.0, minimum(f, 0.0), 0.0)
    return (f,)


@dataclass(frozen=True, kw_only=True)
class Tyre(MemorylessElement):
    """Point-contact tyre between the wheel (``top``) and the road (``bottom``).

    With ``δ = x_wheel − r`` (negative when the tyre is compressed) the tension-positive force is
    ``f = k(V)·δ + k_cubic·δ³ + c(V)·δ̇`` where the vehicle speed V (m/s) enters seed 004's
    polynomials ``k(V) = k + k_v1·V + k_v2·V² + k_v3·V³`` and
    ``c(V) = c + c_v1·V + c_v2·V² + c_v3·V³``. The contact force is ``N = −f``. With
    ``lift_off`` the tyre can only push: ``N = max(0, −f)`` while the tyre is compressed
    (``δ < 0``) and ``N = 0`` when it is not, so it neither pulls the wheel nor damps in the air.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The wheel port and the road port; the tyre sees ``δ = x_top − x_bottom``, m.
    k : float
        Radial stiffness at V = 0, N/m (> 0).
    k_cubic : float
        Cubic stiffness, N/m³ (seed 002's hardening tyre; sign: ``f`` gains ``k_cubic·δ³``).
    c : float
        Radial damping at V = 0, N·s/m (>= 0).
    k_v1, k_v2, k_v3 : float
        Speed polynomial of the stiffness, N·s/m², N·s²/m³, N·s³/m⁴.
    c_v1, c_v2, c_v3 : float
        Speed polynomial of the damping, N·s²/m², N·s³/m³, N·s⁴/m⁴.
    lift_off : bool
        Whether the tyre may leave the road (it cannot pull it).
    """

    k: float = param(unit="N/m", rule="positive", doc="radial stiffness")
    k_cubic: float = param(0.0, unit="N/m^3", doc="cubic radial stiffness")
    c: float = param(0.0, unit="N*s/m", rule="nonnegative", doc="radial damping")
    k_v1: float = param(0.0, unit="N*s/m^2", doc="stiffness speed coefficient 1")
    k_v2: float = param(0.0, unit="N*s^2/m^3", doc="stiffness speed coefficient 2")
    k_v3: float = param(0.0, unit="N*s^3/m^4", doc="stiffness speed coefficient 3")
    c_v1: float = param(0.0, unit="N*s^2/m^2", doc="damping speed coefficient 1")
    c_v2: float = param(0.0, unit="N*s^3/m^3", doc="damping speed coefficient 2")
    c_v3: float = param(0.0, unit="N*s^4/m^4", doc="damping speed coefficient 3")
    lift_off: bool = True
    type_code: ClassVar[int] = 4
    contact: ClassVar[bool] = True
    law = staticmethod(tyre_law)

    def _check(self) -> None:
        if not isinstance(self.lift_off, bool):
            raise ParameterTypeError(
                f"{self.name}.lift_off = {self.lift_off!r} ({type(self.lift_off).__name__}): "
                "expected True or False"
            )

    def stiffness_at(self, speed: float) -> float:
        """Radial stiffness at vehicle speed ``speed`` (m/s), N/m."""
        return self.k + speed * (self.k_v1 + speed * (self.k_v2 + speed * self.k_v3))

    def damping_at(self, speed: float) -> float:
        """Radial damping at vehicle speed ``speed`` (m/s), N·s/m."""
        return self.c + speed * (self.c_v1 + speed * (self.c_v2 + speed * self.c_v3))

    def _bilateral(self, d, v, speed):
        return self.stiffness_at(speed) * d + self.k_cubic * d**3 + self.damping_at(speed) * v

    def in_contact(self, d, v, *, speed: float = 0.0):
        """Boolean mask of states where the tyre pushes on the road."""
        return np.asarray(self.force(d, v, speed=speed)) < 0

    def derivatives(self, d, v, *, speed: float = 0.0):
        d = np.asarray(d, float)
        kd = self.stiffness_at(speed) + 3 * self.k_cubic * d**2
        cd = np.full(np.shape(v), self.damping_at(speed))
        if self.lift_off:
            # the contact side of the kink counts at its boundary, so that the linear part of
            # an unloaded tyre (δ = 0, about the origin) is its stiffness, not zero
            on = (d <= 0) & (self._bilateral(d, np.asarray(v, float), speed) <= 0)
            kd, cd = np.where(on, kd, 0.0), np.where(on, cd, 0.0)
        return kd, cd

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """Gaussian equivalent-linear coefficients; in closed form for the linear undamped
        tyre with lift-off (``f = k·δ`` while ``δ < 0``, else 0): with ``δ ~ N(μ, σ²)``,
        ``E[f] = k(μ·Φ(−μ/σ) − σ·φ(μ/σ))`` and ``k_eq = E[∂f/∂δ] = k·Φ(−μ/σ)`` (Stein's lemma
        holds for this continuous, piecewise-linear law); by quadrature otherwise."""
        c = self.damping_at(speed)
        sigma2 = float(np.asarray(stats.cov, float)[0, 0])
        if not (self.lift_off and self.k_cubic == 0.0 and c == 0.0 and sigma2 > 0.0):
            return super().equivalent_linear(stats, speed=speed, static=static)
        from scipy.special import ndtr

        k = self.stiffness_at(speed)
        mu, sigma = float(np.asarray(stats.mean, float)[0]), float(np.sqrt(sigma2))
        u = mu / sigma
        p_contact = float(ndtr(-u))
        pdf = float(np.exp(-0.5 * u * u) / np.sqrt(2.0 * np.pi))
        return Linearization(k=k * p_contact, c=0.0, f0=k * (mu * p_contact - sigma * pdf))

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array(
            [self.stiffness_at(speed), self.k_cubic, self.damping_at(speed), float(self.lift_off)]
        )
