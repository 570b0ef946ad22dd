"""Linear spring–damper (a spring, a damper, or both in parallel)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ridelab.model.elements.base import MemorylessElement
from ridelab.model.params import param

__all__ = ["LinearSpringDamper", "linear_law"]


def linear_law(k, c, d, v, ys, vs):
    """Compiled law of :class:`LinearSpringDamper` (row ``[k, c]``): ``(f,)``, N."""
    return (k * d + c * v,)


@dataclass(frozen=True, kw_only=True)
class LinearSpringDamper(MemorylessElement):
    """Linear spring and viscous damper in parallel: ``f = k·δ + c·δ̇``.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    k : float
        Stiffness, N/m (>= 0).
    c : float
        Viscous damping, N·s/m (>= 0).
    """

    k: float = param(0.0, unit="N/m", rule="nonnegative", doc="stiffness")
    c: float = param(0.0, unit="N*s/m", rule="nonnegative", doc="viscous damping")
    type_code: ClassVar[int] = 1
    is_linear: ClassVar[bool] = True
    law = staticmethod(linear_law)

    def derivatives(self, d, v, *, speed: float = 0.0):
        return np.full(np.shape(d), self.k), np.full(np.shape(v), self.c)

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array([self.k, self.c])
