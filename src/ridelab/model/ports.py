"""Ports: points whose vertical motion is a linear combination of DOFs and road inputs.

A port is symbolic: it names body locations (``"body:front"``), degrees of freedom
(``"body.theta"``) and road inputs (``"road:front"``) with coefficients, and is resolved against
the model at assembly. So ``model.replace({"body.a": 1.3})`` moves every port on the body's front.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Port", "at", "dof", "road"]


@dataclass(frozen=True)
class Port:
    """Linear combination ``Σ c_i · ref_i`` of body locations, DOFs and road inputs.

    Parameters
    ----------
    terms : tuple of (str, float)
        ``(reference, coefficient)`` pairs. A reference is ``"BODY:LOCATION"`` (vertical
        displacement of a named point of a body, m), ``"BODY.DOF"`` (a degree of freedom, m or
        rad) or ``"road:INPUT"`` (the road elevation under a wheel, m).
    """

    terms: tuple[tuple[str, float], ...]

    def __sub__(self, other: Port) -> Port:
        return Port(self.terms + tuple((r, -c) for r, c in other.terms))

    def __add__(self, other: Port) -> Port:
        return Port(self.terms + other.terms)

    def __neg__(self) -> Port:
        return Port(tuple((r, -c) for r, c in self.terms))

    def __mul__(self, factor: float) -> Port:
        return Port(tuple((r, c * factor) for r, c in self.terms))

    __rmul__ = __mul__

    def __str__(self) -> str:
        return " + ".join(f"{c:g}*{r}" for r, c in self.terms)


def at(body: str, location: str = "cg") -> Port:
    """Port at a named location of a body (``"cg"``, ``"front"``, ``"rear"``, ``"seat"``, ...).

    Parameters
    ----------
    body : str
        Body name.
    location : str
        Named location of the body (default ``"cg"``); its vertical displacement, m.
    """
    return Port(((f"{body}:{location}", 1.0),))


def dof(name: str) -> Port:
    """Port equal to one degree of freedom, e.g. ``dof("body.theta")``.

    Parameters
    ----------
    name : str
        DOF name ``"BODY.DOF"`` (``z`` in m, rotations in rad).
    """
    return Port(((name, 1.0),))


def road(name: str) -> Port:
    """Port equal to the road elevation under the wheel input ``name``.

    Parameters
    ----------
    name : str
        Name of the model's road input (wheel); its road elevation, m.
    """
    return Port(((f"road:{name}", 1.0),))
