"""Builders of the standard vehicle layouts with the standard element and output names.

Presets and users build quarter cars and half cars with these, so that every model of a layout
has the same names: quarter car ``body``, ``suspension``, ``tyre``, ``wheel``;
half car ``body``, ``front_suspension``, ``rear_suspension``, ``front_tyre``, ``rear_tyre``,
``front_wheel``, ``rear_wheel``; full car ``body``, ``suspension_fl`` …, ``tyre_fl`` …,
``wheel_fl`` … (and, with a driver seat, ``driver`` and ``seat``); outputs from
:func:`quarter_car_outputs`,
:func:`half_car_outputs` and :func:`full_car_outputs` (``body_acc``, ``sws``, ``dtl`` …).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from ridelab.errors import parameter_error
from ridelab.model.bodies import Body, PointMass, RigidBeam, RigidPlate
from ridelab.model.elements.base import Element
from ridelab.model.ports import Port, at, dof, road
from ridelab.model.vehicle import Output, RoadInput, VehicleModel

__all__ = [
    "forced_oscillator",
    "quarter_car",
    "half_car",
    "full_car",
    "quarter_car_outputs",
    "half_car_outputs",
    "full_car_outputs",
    "CORNERS",
]

#: full-car corners: (suffix, body location, axle)
CORNERS = (
    ("fl", "front_left", "front"),
    ("fr", "front_right", "front"),
    ("rl", "rear_left", "rear"),
    ("rr", "rear_right", "rear"),
)

ElementFactory = Callable[[str, Port, Port], Element | Sequence[Element]]


def _as_list(x) -> list[Element]:
    return list(x) if isinstance(x, list | tuple) else [x]


#: outputs every body with pitch has: bounce acceleration at the CG and pitch acceleration
_CG_AND_PITCH = (
    Output(
        "body_acc_cg",
        "acceleration",
        at("body", "cg"),
        unit="m/s^2",
        description="body vertical acceleration at the centre of gravity",
    ),
    Output(
        "pitch_acc",
        "acceleration",
        dof("body.theta"),
        unit="rad/s^2",
        description="body pitch acceleration (positive = nose down)",
    ),
)


def quarter_car_outputs(tyre: str = "tyre") -> tuple[Output, ...]:
    """Standard quarter-car outputs: ``body_acc``, ``sws``, ``dtl``, ``tyre_force``, …"""
    return (
        Output(
            "body_acc",
            "acceleration",
            at("body"),
            unit="m/s^2",
            description="sprung-mass vertical acceleration",
        ),
        Output(
            "wheel_acc",
            "acceleration",
            at("wheel"),
            unit="m/s^2",
            description="unsprung-mass vertical acceleration",
        ),
        Output(
            "body_disp",
            "displacement",
            at("body"),
            unit="m",
            description="sprung-mass displacement from static equilibrium",
        ),
        Output(
            "wheel_disp",
            "displacement",
            at("wheel"),
            unit="m",
            description="unsprung-mass displacement from static equilibrium",
        ),
        Output(
            "sws",
            "displacement",
            at("body") - at("wheel"),
            unit="m",
            description="suspension working space: body minus wheel (positive = extension)",
        ),
        Output(
            "dtl",
            "dynamic_tyre_load",
            element=tyre,
            unit="N",
            description="dynamic tyre load: contact force minus its static value",
        ),
        Output(
            "tyre_force",
            "contact_force",
            element=tyre,
            unit="N",
            description="absolute tyre contact force (>= 0 with lift-off)",
        ),
    )


def half_car_outputs(seat: str | None = None) -> tuple[Output, ...]:
    """Standard half-car outputs; ``seat`` names the driver body if there is one."""
    outs = [
        Output(
            "body_acc_front",
            "acceleration",
            at("body", "front"),
            unit="m/s^2",
            description="body vertical acceleration above the front axle",
        ),
        Output(
            "body_acc_rear",
            "acceleration",
            at("body", "rear"),
            unit="m/s^2",
            description="body vertical acceleration above the rear axle",
        ),
        *_CG_AND_PITCH,
        Output(
            "body_disp_cg",
            "displacement",
            at("body", "cg"),
            unit="m",
            description="body bounce at the CG, from static equilibrium",
        ),
        Output(
            "pitch",
            "displacement",
            dof("body.theta"),
            unit="rad",
            description="body pitch angle from static equilibrium (positive = nose down)",
        ),
        Output(
            "sws_front",
            "displacement",
            at("body", "front") - at("front_wheel"),
            unit="m",
            description="front suspension working space: body minus wheel",
        ),
        Output(
            "sws_rear",
            "displacement",
            at("body", "rear") - at("rear_wheel"),
            unit="m",
            description="rear suspension working space: body minus wheel",
        ),
        Output(
            "dtl_front",
            "dynamic_tyre_load",
            element="front_tyre",
            unit="N",
            description="front dynamic tyre load (contact force minus static)",
        ),
        Output(
            "dtl_rear",
            "dynamic_tyre_load",
            element="rear_tyre",
            unit="N",
            description="rear dynamic tyre load (contact force minus static)",
        ),
        Output(
            "tyre_force_front",
            "contact_force",
            element="front_tyre",
            unit="N",
            description="front tyre contact force",
        ),
        Output(
            "tyre_force_rear",
            "contact_force",
            element="rear_tyre",
            unit="N",
            description="rear tyre contact force",
        ),
    ]
    if seat is not None:
        outs.insert(
            3,
            Output(
                "body_acc_seat",
                "acceleration",
                at(seat),
                unit="m/s^2",
                description="driver (seat mass) vertical acceleration",
            ),
        )
    return tuple(outs)


def quarter_car(
    name: str,
    *,
    body_mass: float,
    wheel_mass: float,
    suspension: ElementFactory,
    tyre: ElementFactory,
    body: Body | None = None,
    wheel: Body | None = None,
    description: str = "",
    gravity: float = 9.81,
    metadata: dict | None = None,
) -> VehicleModel:
    """A 2-DOF quarter car: ``body`` on ``suspension`` on ``wheel`` on ``tyre`` on ``road``.

    ``suspension(name, top, bottom)`` and ``tyre(name, top, bottom)`` return the element(s)
    (the first one of the suspension is named ``suspension``).
    """
    bodies = (
        body or PointMass(name="body", mass=body_mass),
        wheel or PointMass(name="wheel", mass=wheel_mass),
    )
    elements = [
        *_as_list(suspension("suspension", at("body"), at("wheel"))),
        *_as_list(tyre("tyre", at("wheel"), road("road"))),
    ]
    return VehicleModel(
        name=name,
        bodies=bodies,
        elements=tuple(elements),
        road_inputs=(RoadInput("road"),),
        outputs=quarter_car_outputs(),
        gravity=gravity,
        description=description,
        metadata=metadata or {},
    )


def half_car(
    name: str,
    *,
    body: RigidBeam,
    front_wheel_mass: float,
    rear_wheel_mass: float,
    suspension: Callable[[str, str, Port, Port], Element | Sequence[Element]],
    tyre: Callable[[str, str, Port, Port], Element | Sequence[Element]],
    extra_bodies: Sequence[Body] = (),
    extra_elements: Sequence[Element] = (),
    seat: str | None = None,
    description: str = "",
    gravity: float = 9.81,
    metadata: dict | None = None,
) -> VehicleModel:
    """A pitch-plane half car: ``body`` (bounce, pitch) on front and rear suspensions, wheels
    and tyres; the rear wheel follows the front track delayed by the wheelbase.

    ``suspension(axle, name, top, bottom)`` with axle ``"front"``/``"rear"`` returns the
    element(s); the same for ``tyre``.
    """
    bodies = (
        body,
        *extra_bodies,
        PointMass(name="front_wheel", mass=front_wheel_mass),
        PointMass(name="rear_wheel", mass=rear_wheel_mass),
    )
    elements: list[Element] = []
    for axle in ("front", "rear"):
        elements += _as_list(
            suspension(axle, f"{axle}_suspension", at("body", axle), at(f"{axle}_wheel"))
        )
    for axle in ("front", "rear"):
        elements += _as_list(tyre(axle, f"{axle}_tyre", at(f"{axle}_wheel"), road(axle)))
    elements += list(extra_elements)
    return VehicleModel(
        name=name,
        bodies=bodies,
        elements=tuple(elements),
        road_inputs=(RoadInput("front", "body", "front"), RoadInput("rear", "body", "rear")),
        outputs=half_car_outputs(seat),
        gravity=gravity,
        description=description,
        metadata=metadata or {},
    )


def _seat_outputs(seat: str) -> list[Output]:
    """Driver-seat outputs of a car whose ``body`` has a ``seat`` location."""
    return [
        Output(
            "body_acc_seat",
            "acceleration",
            at(seat),
            unit="m/s^2",
            description="driver (seat mass) vertical acceleration",
        ),
        Output(
            "body_acc_seat_base",
            "acceleration",
            at("body", "seat"),
            unit="m/s^2",
            description="body (floor) vertical acceleration at the seat attachment",
        ),
        Output(
            "sws_seat",
            "displacement",
            at(seat) - at("body", "seat"),
            unit="m",
            description="seat relative displacement: driver minus the body seat point",
        ),
    ]


def full_car_outputs(seat: str | None = None) -> tuple[Output, ...]:
    """Standard full-car outputs.

    Parameters
    ----------
    seat : str or None
        Name of the driver body (a point mass on a seat attached at the body location
        ``seat``), or None for a car without a driver seat.

    Returns
    -------
    tuple of Output
        ``body_acc_cg`` (m/s²), ``pitch_acc``, ``roll_acc`` (rad/s²), ``pitch``, ``roll``
        (rad), ``pitch_rate``, ``roll_rate`` (rad/s), ``body_disp_cg`` (m); per corner
        ``body_acc_fl`` … (m/s²), ``sws_fl`` … (m), ``dtl_fl`` … (N); with a seat also
        ``body_acc_seat`` (driver acceleration, m/s²), ``body_acc_seat_base`` (body floor
        under the seat, m/s²) and ``sws_seat`` (driver minus seat point, m). Roll is
        positive when the left side goes up, pitch when the nose goes down.
    """
    outs = [
        *_CG_AND_PITCH,
        Output(
            "roll_acc",
            "acceleration",
            dof("body.phi"),
            unit="rad/s^2",
            description="body roll acceleration (positive = left side up)",
        ),
    ]
    for sfx, loc, _ in CORNERS:
        outs += [
            Output(
                f"body_acc_{sfx}",
                "acceleration",
                at("body", loc),
                unit="m/s^2",
                description=f"body vertical acceleration at the {loc.replace('_', ' ')} corner",
            ),
            Output(
                f"sws_{sfx}",
                "displacement",
                at("body", loc) - at(f"wheel_{sfx}"),
                unit="m",
                description=f"{loc.replace('_', ' ')} suspension working space",
            ),
            Output(
                f"dtl_{sfx}",
                "dynamic_tyre_load",
                element=f"tyre_{sfx}",
                unit="N",
                description=f"{loc.replace('_', ' ')} dynamic tyre load",
            ),
        ]
    if seat is not None:
        outs += _seat_outputs(seat)
    outs += [
        Output(
            "body_disp_cg",
            "displacement",
            at("body", "cg"),
            unit="m",
            description="body bounce at the CG, from static equilibrium",
        ),
        Output(
            "pitch",
            "displacement",
            dof("body.theta"),
            unit="rad",
            description="body pitch angle from static equilibrium (positive = nose down)",
        ),
        Output(
            "roll",
            "displacement",
            dof("body.phi"),
            unit="rad",
            description="body roll angle from static equilibrium (positive = left side up)",
        ),
        Output(
            "pitch_rate",
            "velocity",
            dof("body.theta"),
            unit="rad/s",
            description="body pitch rate (positive = nose going down)",
        ),
        Output(
            "roll_rate",
            "velocity",
            dof("body.phi"),
            unit="rad/s",
            description="body roll rate (positive = left side going up)",
        ),
    ]
    return tuple(outs)


def full_car(
    name: str,
    *,
    body: RigidPlate,
    wheel_mass: Callable[[str], float],
    suspension: Callable[[str, str, Port, Port], Element | Sequence[Element]],
    tyre: Callable[[str, str, Port, Port], Element | Sequence[Element]],
    extra_bodies: Sequence[Body] = (),
    extra_elements: Sequence[Element] = (),
    seat: str | None = None,
    description: str = "",
    gravity: float = 9.81,
    metadata: dict | None = None,
) -> VehicleModel:
    """A 7-DOF full car: ``body`` (bounce, pitch, roll) on four suspensions ``suspension_fl`` …,
    wheels ``wheel_fl`` …, tyres ``tyre_fl`` …; road inputs ``fl``, ``fr`` (tracks 0 = left and
    1 = right), ``rl``, ``rr`` (delayed by the wheelbase). With a driver seat (``seat``) it is
    the 8-DOF full car.

    Parameters
    ----------
    name : str
        Model name.
    body : RigidPlate
        The body, named ``body`` (``mass`` kg, ``inertia`` and ``roll_inertia`` kg·m², ``a``,
        ``b``, ``track_front``, ``track_rear`` m; ``seat_x``, ``seat_y`` m for a seat).
    wheel_mass : callable
        ``wheel_mass(axle)`` → unsprung mass per wheel of the axle ``"front"``/``"rear"``, kg.
    suspension, tyre : callable
        ``suspension(axle, name, top, bottom)`` and ``tyre(axle, name, top, bottom)`` return
        the element(s) of a corner.
    extra_bodies, extra_elements : sequence
        Further bodies (e.g. the driver, a :class:`PointMass`) and elements (e.g. the seat
        spring-damper between ``at(driver)`` and ``at("body", "seat")``); the extra bodies'
        DOFs follow the body's.
    seat : str or None
        Name of the driver body among ``extra_bodies``: adds the seat outputs of
        :func:`full_car_outputs` (``body_acc_seat``, ``body_acc_seat_base``, ``sws_seat``),
        as :func:`half_car` does. The body needs ``seat_x`` (the ``seat`` location).
    description : str
        Free text.
    gravity : float
        Gravity, m/s².
    metadata : dict or None
        Free metadata (source, inferred values).

    Returns
    -------
    VehicleModel
        DOFs ``body.z`` (m), ``body.theta``, ``body.phi`` (rad), the extra bodies' DOFs, then
        ``wheel_fl.z`` … (m); outputs :func:`full_car_outputs`.
    """
    if seat is not None and body.seat_x is None:
        raise parameter_error(
            "body.seat_x", None, f"must be given for a seat ({seat!r}): the seat location"
        )
    wheels = tuple(
        PointMass(name=f"wheel_{sfx}", mass=wheel_mass(axle)) for sfx, _, axle in CORNERS
    )
    elements: list[Element] = []
    for sfx, loc, axle in CORNERS:
        elements += _as_list(
            suspension(axle, f"suspension_{sfx}", at("body", loc), at(f"wheel_{sfx}"))
        )
    for sfx, _, axle in CORNERS:
        elements += _as_list(tyre(axle, f"tyre_{sfx}", at(f"wheel_{sfx}"), road(sfx)))
    elements += list(extra_elements)
    inputs = tuple(
        RoadInput(sfx, "body", loc, track=0 if loc.endswith("left") else 1)
        for sfx, loc, _ in CORNERS
    )
    return VehicleModel(
        name=name,
        bodies=(body, *extra_bodies, *wheels),
        elements=tuple(elements),
        road_inputs=inputs,
        outputs=full_car_outputs(seat),
        gravity=gravity,
        description=description,
        metadata=metadata or {},
    )


def forced_oscillator(
    name: str = "oscillator",
    *,
    mass: float = 1.0,
    k1: float = 1.0,
    k3: float = 0.0,
    c: float = 0.0,
    gravity: float = 0.0,
) -> VehicleModel:
    """A single-DOF oscillator ``m x'' + c x' + k1 x + k3 x³ = F(t)`` built from elements —
    the classic forced oscillators (Duffing, Ueda ``k1 = 0``, Duffing–Holmes ``k1 < 0``) for
    the nonlinear analyses, driven by ``rl.HarmonicForce(at("mass"), …)``.

    Body ``mass`` (DOF ``mass.z``) on a :class:`PolynomialSpring` ``spring`` (``k1``, ``k3``)
    and a :class:`LinearSpringDamper` ``damper`` (``c``) to the ground (road input ``ground``,
    kept at 0). Outputs ``disp`` (m), ``vel`` (m/s), ``acc`` (m/s²), ``spring_force`` (N).

    Parameters
    ----------
    name : str
        Model name.
    mass : float
        Mass, kg (> 0).
    k1 : float
        Linear stiffness, N/m (negative for a bistable oscillator).
    k3 : float
        Cubic stiffness, N/m³.
    c : float
        Viscous damping, N·s/m (>= 0).
    gravity : float
        Gravity, m/s² (0 by default: the oscillators of the literature have none).
    """
    from ridelab.model.elements import LinearSpringDamper, PolynomialSpring

    top, ground = at("mass"), road("ground")
    return VehicleModel(
        name=name,
        bodies=(PointMass(name="mass", mass=mass),),
        elements=(
            PolynomialSpring(name="spring", top=top, bottom=ground, k1=k1, k3=k3),
            LinearSpringDamper(name="damper", top=top, bottom=ground, c=c),
        ),
        road_inputs=(RoadInput("ground"),),
        outputs=(
            Output("disp", "displacement", top, unit="m", description="displacement"),
            Output("vel", "velocity", top, unit="m/s", description="velocity"),
            Output("acc", "acceleration", top, unit="m/s^2", description="acceleration"),
            Output("spring_force", "element_force", element="spring", unit="N",
                   description="spring force (tension positive)"),  # fmt: skip
        ),
        gravity=gravity,
        description="single-DOF forced oscillator m x'' + c x' + k1 x + k3 x^3 = F(t)",
    )
