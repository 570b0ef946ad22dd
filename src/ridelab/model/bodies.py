"""Bodies: the owners of degrees of freedom.

Coordinates are vertical displacements (m, positive up) and rotations (rad) measured from the
reference configuration in which every element has zero deflection; gravity acts downwards.
The pitch angle θ is positive when the front goes down: a point at longitudinal position x
(m, positive forward of the CG) moves as ``z − x·θ`` (the front axle ``z − a·θ``, the rear
``z + b·θ``). The roll angle φ of a plate is positive when the left side goes up: a point at
lateral position y (m, positive to the left) moves as ``z − x·θ + y·φ``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

from ridelab.errors import ModelError
from ridelab.model.params import param, validate_fields

__all__ = ["Body", "PointMass", "RigidBeam", "RigidPlate"]


@dataclass(frozen=True, kw_only=True)
class Body(ABC):
    """Abstract body. Subclasses declare their DOFs, inertias and named locations.

    Parameters
    ----------
    name : str
        Body name: its DOFs are ``"name.z"`` … and its points ``"name:location"``; parameter
        paths are ``"name.parameter"``.
    """

    name: str
    dof_kinds: ClassVar[tuple[str, ...]]

    def __post_init__(self) -> None:
        validate_fields(self)

    @property
    def dofs(self) -> tuple[str, ...]:
        """Names of the DOFs, ``"NAME.z"`` (m) and ``"NAME.theta"`` (rad)."""
        return tuple(f"{self.name}.{k}" for k in self.dof_kinds)

    @abstractmethod
    def inertias(self) -> tuple[float, ...]:
        """Mass (kg) or moment of inertia (kg·m²) of each DOF, at the reference state."""

    @abstractmethod
    def location(self, name: str) -> dict[str, float]:
        """Coefficients of the DOFs giving the vertical displacement of a named point."""

    def weight(self, g: float) -> tuple[float, ...]:
        """Gravity generalized force on each DOF (N or N·m); only bounce DOFs carry weight."""
        return tuple(-self.inertias()[0] * g if k == "z" else 0.0 for k in self.dof_kinds)

    def mass_polynomials(self) -> tuple[tuple[float, float], ...]:
        """Per DOF, ``(m1, m2)`` of a displacement-dependent inertia
        ``m(r) = m + m1·r + m2·r²`` (r the DOF's deviation from static equilibrium); zeros for a
        constant inertia."""
        return tuple((0.0, 0.0) for _ in self.dof_kinds)

    def dof_units(self) -> tuple[str, ...]:
        """SI unit of each DOF: ``"m"`` for bounce, ``"rad"`` for rotations."""
        return tuple("m" if k == "z" else "rad" for k in self.dof_kinds)


@dataclass(frozen=True, kw_only=True)
class PointMass(Body):
    """A mass moving vertically (one DOF ``z``).

    The mass may be a polynomial in the body's own displacement ``r`` from static equilibrium
    (seed 004's nonlinear sprung/unsprung mass): ``m(r) = mass + mass_r1·r + mass_r2·r²``.
    Linear analyses use ``m(0) = mass``.

    Parameters
    ----------
    name : str
        Body name: its DOFs are ``"name.z"`` … and its points ``"name:location"``; parameter
        paths are ``"name.parameter"``.
    mass : float
        Mass at the static equilibrium, kg (> 0).
    mass_r1, mass_r2 : float
        Polynomial coefficients of the mass, kg/m and kg/m² (0 for a constant mass).
    """

    mass: float = param(unit="kg", rule="positive", doc="mass")
    mass_r1: float = param(0.0, unit="kg/m", doc="mass polynomial, linear coefficient")
    mass_r2: float = param(0.0, unit="kg/m^2", doc="mass polynomial, quadratic coefficient")
    dof_kinds: ClassVar[tuple[str, ...]] = ("z",)

    def inertias(self) -> tuple[float, ...]:
        return (self.mass,)

    def location(self, name: str) -> dict[str, float]:
        if name != "cg":
            raise ModelError(f"point mass {self.name!r} has only the location 'cg', not {name!r}")
        return {f"{self.name}.z": 1.0}

    @property
    def has_variable_mass(self) -> bool:
        """True when the mass depends on the displacement."""
        return self.mass_r1 != 0.0 or self.mass_r2 != 0.0

    def mass_polynomials(self) -> tuple[tuple[float, float], ...]:
        return ((self.mass_r1, self.mass_r2),)


@dataclass(frozen=True, kw_only=True)
class RigidBeam(Body):
    """A rigid body in bounce ``z`` (m) and pitch ``theta`` (rad) — the half-car body.

    Named locations: ``cg``, ``front`` (a ahead of the CG), ``rear`` (b behind it) and,
    when ``seat_x`` is given, ``seat`` (at ``seat_x`` ahead of the CG; negative behind).

    Parameters
    ----------
    name : str
        Body name: its DOFs are ``"name.z"`` … and its points ``"name:location"``; parameter
        paths are ``"name.parameter"``.
    mass : float
        Body mass, kg.
    inertia : float
        Pitch moment of inertia about the CG, kg·m².
    a, b : float
        CG to front and rear axle, m.
    seat_x : float or None
        Longitudinal position of the seat attachment, m, positive forward of the CG.
    mass_r1, mass_r2 : float
        Polynomial coefficients of a bounce mass that depends on the bounce ``r`` from static
        equilibrium, ``m(r) = mass + mass_r1·r + mass_r2·r²`` (seed 001's nonlinear mass;
        the pitch inertia stays constant), kg/m and kg/m².
    """

    mass: float = param(unit="kg", rule="positive", doc="body mass")
    inertia: float = param(unit="kg*m^2", rule="positive", doc="pitch inertia about the CG")
    a: float = param(unit="m", rule="positive", doc="CG to front axle")
    b: float = param(unit="m", rule="positive", doc="CG to rear axle")
    seat_x: float | None = param(None, unit="m", doc="seat position, positive forward of CG")
    mass_r1: float = param(0.0, unit="kg/m", doc="bounce mass polynomial, linear coefficient")
    mass_r2: float = param(0.0, unit="kg/m^2", doc="bounce mass polynomial, quadratic coeff.")
    dof_kinds: ClassVar[tuple[str, ...]] = ("z", "theta")

    def inertias(self) -> tuple[float, ...]:
        return (self.mass, self.inertia)

    def mass_polynomials(self) -> tuple[tuple[float, float], ...]:
        return ((self.mass_r1, self.mass_r2), (0.0, 0.0))

    def location(self, name: str) -> dict[str, float]:
        x = {"cg": 0.0, "front": self.a, "rear": -self.b}.get(name)
        if name == "seat" and self.seat_x is not None:
            x = self.seat_x
        if x is None:
            known = "cg, front, rear" + (", seat" if self.seat_x is not None else "")
            raise ModelError(f"body {self.name!r} has no location {name!r} (known: {known})")
        return {f"{self.name}.z": 1.0, f"{self.name}.theta": -x}

    def x_of(self, name: str) -> float:
        """Longitudinal position of a named location, m, positive forward of the CG."""
        return -self.location(name)[f"{self.name}.theta"]


@dataclass(frozen=True, kw_only=True)
class RigidPlate(Body):
    """A rigid body in bounce ``z`` (m), pitch ``theta`` and roll ``phi`` (rad) — the full-car
    body.

    Named locations: ``cg``, ``front_left``, ``front_right``, ``rear_left``, ``rear_right``
    (the suspension points, at ``a`` ahead / ``b`` behind the CG and half the track to each
    side), ``front``/``rear`` (axle centres) and ``seat`` when ``seat_x`` is given.

    Parameters
    ----------
    name : str
        Body name: its DOFs are ``"name.z"`` … and its points ``"name:location"``; parameter
        paths are ``"name.parameter"``.
    mass : float
        Body mass, kg.
    inertia : float
        Pitch moment of inertia about the CG, kg·m².
    roll_inertia : float
        Roll moment of inertia about the CG, kg·m².
    a, b : float
        CG to front and rear axle, m.
    track_front, track_rear : float
        Track widths, m.
    seat_x, seat_y : float or None
        Seat position, m (forward of the CG, to the left of the centre line).
    """

    mass: float = param(unit="kg", rule="positive", doc="body mass")
    inertia: float = param(unit="kg*m^2", rule="positive", doc="pitch inertia about the CG")
    roll_inertia: float = param(unit="kg*m^2", rule="positive", doc="roll inertia about the CG")
    a: float = param(unit="m", rule="positive", doc="CG to front axle")
    b: float = param(unit="m", rule="positive", doc="CG to rear axle")
    track_front: float = param(unit="m", rule="positive", doc="front track width")
    track_rear: float = param(unit="m", rule="positive", doc="rear track width")
    seat_x: float | None = param(None, unit="m", doc="seat position, positive forward of CG")
    seat_y: float | None = param(None, unit="m", doc="seat position, positive to the left")
    dof_kinds: ClassVar[tuple[str, ...]] = ("z", "theta", "phi")

    def inertias(self) -> tuple[float, ...]:
        return (self.mass, self.inertia, self.roll_inertia)

    def _xy(self, name: str) -> tuple[float, float] | None:
        tf, tr = self.track_front / 2, self.track_rear / 2
        table = {
            "cg": (0.0, 0.0),
            "front": (self.a, 0.0),
            "rear": (-self.b, 0.0),
            "front_left": (self.a, tf),
            "front_right": (self.a, -tf),
            "rear_left": (-self.b, tr),
            "rear_right": (-self.b, -tr),
        }
        if name == "seat" and self.seat_x is not None:
            return (self.seat_x, self.seat_y or 0.0)
        return table.get(name)

    def location(self, name: str) -> dict[str, float]:
        xy = self._xy(name)
        if xy is None:
            raise ModelError(
                f"body {self.name!r} has no location {name!r} (known: cg, front, rear, "
                "front_left, front_right, rear_left, rear_right"
                + (", seat)" if self.seat_x is not None else ")")
            )
        x, y = xy
        return {f"{self.name}.z": 1.0, f"{self.name}.theta": -x, f"{self.name}.phi": y}
