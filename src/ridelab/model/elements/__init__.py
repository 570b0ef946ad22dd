"""Element types. Each implements the contract of :mod:`ridelab.model.elements.base`."""

from ridelab.model.elements.actuator import (
    ACTUATOR_TYPES,
    Actuator,
    ClippedOptimalDamper,
    LaggedActuator,
    actuator,
)
from ridelab.model.elements.base import Element, GaussianStats, Linearization, MemorylessElement
from ridelab.model.elements.boucwen import BoucWenSpring
from ridelab.model.elements.control import PIDActuator, SemiActiveDamper, SemiActiveMRDamper
from ridelab.model.elements.linear import LinearSpringDamper
from ridelab.model.elements.mr import SpencerMRDamper
from ridelab.model.elements.polynomial import CubicSpringDamper, PolynomialDamper, PolynomialSpring
from ridelab.model.elements.registry import ELEMENT_KINDS, ElementKind, kind_of
from ridelab.model.elements.tyre import Tyre

__all__ = [
    "Element",
    "GaussianStats",
    "Linearization",
    "MemorylessElement",
    "LinearSpringDamper",
    "PolynomialSpring",
    "PolynomialDamper",
    "CubicSpringDamper",
    "Tyre",
    "BoucWenSpring",
    "SpencerMRDamper",
    "SemiActiveDamper",
    "PIDActuator",
    "SemiActiveMRDamper",
    "Actuator",
    "LaggedActuator",
    "ClippedOptimalDamper",
    "ACTUATOR_TYPES",
    "actuator",
    "ELEMENT_TYPES",
    "ELEMENT_KINDS",
    "ElementKind",
    "kind_of",
]

#: every concrete element type, from the registry (the contract tests run each of them)
ELEMENT_TYPES = tuple(k.cls for k in ELEMENT_KINDS)
