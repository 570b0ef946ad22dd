"""ridelab.model — data only: bodies, ports, elements (one registry), VehicleModel, presets,
and :func:`assemble`, the one seam between a model and every analysis."""

from ridelab.model.bodies import Body, PointMass, RigidBeam, RigidPlate
from ridelab.model.elements import (
    ELEMENT_KINDS,
    ELEMENT_TYPES,
    BoucWenSpring,
    CubicSpringDamper,
    Element,
    ElementKind,
    GaussianStats,
    Linearization,
    LinearSpringDamper,
    PIDActuator,
    PolynomialDamper,
    PolynomialSpring,
    SemiActiveDamper,
    SemiActiveMRDamper,
    SpencerMRDamper,
    Tyre,
    kind_of,
)
from ridelab.model.equilibrium import Equilibrium, static_equilibrium
from ridelab.model.geometry import Geometry, geometry, wheel_offsets
from ridelab.model.linear import reduce_conserved_states
from ridelab.model.outputs import OutputMap, output_map
from ridelab.model.ports import Port, at, dof, road
from ridelab.model.system import AssembledSystem, LinearSystem, assemble, linearize
from ridelab.model.vehicle import OUTPUT_KINDS, Output, RoadInput, VehicleModel, resolve_port

__all__ = [
    "Body",
    "PointMass",
    "RigidBeam",
    "RigidPlate",
    "Port",
    "at",
    "dof",
    "road",
    "Element",
    "GaussianStats",
    "Linearization",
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
    "ELEMENT_TYPES",
    "ELEMENT_KINDS",
    "ElementKind",
    "kind_of",
    "VehicleModel",
    "RoadInput",
    "Output",
    "OUTPUT_KINDS",
    "Equilibrium",
    "static_equilibrium",
    "LinearSystem",
    "linearize",
    "reduce_conserved_states",
    "resolve_port",
    "wheel_offsets",
    "Geometry",
    "geometry",
    "AssembledSystem",
    "OutputMap",
    "assemble",
    "output_map",
]
