"""ridelab.model — data only: bodies, ports, elements, VehicleModel, assembly, presets."""

from ridelab.model.assembly import (
    ElementTable,
    Equilibrium,
    LinearSystem,
    element_table,
    linearize,
    reduce_conserved_states,
    static_equilibrium,
    wheel_offsets,
)
from ridelab.model.bodies import Body, PointMass, RigidBeam, RigidPlate
from ridelab.model.elements import (
    ELEMENT_TYPES,
    BoucWenSpring,
    CubicSpringDamper,
    Element,
    GaussianStats,
    Linearization,
    LinearSpringDamper,
    PolynomialDamper,
    PolynomialSpring,
    Tyre,
)
from ridelab.model.ports import Port, at, dof, road
from ridelab.model.vehicle import OUTPUT_KINDS, Output, RoadInput, VehicleModel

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
    "ELEMENT_TYPES",
    "VehicleModel",
    "RoadInput",
    "Output",
    "OUTPUT_KINDS",
    "Equilibrium",
    "static_equilibrium",
    "LinearSystem",
    "linearize",
    "reduce_conserved_states",
    "ElementTable",
    "element_table",
    "wheel_offsets",
]
