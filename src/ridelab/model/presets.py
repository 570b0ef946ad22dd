"""Presets: the seed papers' vehicles as ordinary assembled models.

Every value comes from a seed paper, a public data table or a documented fit; each preset's
docstring gives its source, units, element names and every value that had to be inferred.
``rl.presets()`` lists the names, ``rl.preset(name, **options)`` builds one.
"""

from __future__ import annotations

from collections.abc import Callable

from ridelab.errors import UnknownPresetError
from ridelab.model.bodies import PointMass, RigidBeam, RigidPlate
from ridelab.model.builders import full_car, half_car, half_car_outputs, quarter_car
from ridelab.model.elements import (
    BoucWenSpring,
    CubicSpringDamper,
    Element,
    LinearSpringDamper,
    PIDActuator,
    PolynomialDamper,
    PolynomialSpring,
    SpencerMRDamper,
    Tyre,
)
from ridelab.model.ports import at, road
from ridelab.model.vehicle import RoadInput, VehicleModel

__all__ = ["presets", "preset", "BOUC_WEN_DEFAULTS"]

#: Bouc–Wen shape parameters no seed gives (seed 000 cites its ref. [8], not recovered):
#: A = 1, n = 1, β = γ = 50 1/m, so the hysteretic variable saturates at A/(β+γ) = 10 mm,
#: the order of the RMS suspension stroke of seed 000 (14–20 mm) [inferred].
BOUC_WEN_DEFAULTS = {"A": 1.0, "beta": 50.0, "gamma": 50.0, "n": 1.0}

_REGISTRY: dict[str, Callable[..., VehicleModel]] = {}


def _register(name: str):
    def deco(fn):
        _REGISTRY[name] = fn
        return fn

    return deco


def presets() -> list[str]:
    """Names of all presets, sorted."""
    return sorted(_REGISTRY)


def preset(name: str, **options) -> VehicleModel:
    """Build a preset by name.

    Parameters
    ----------
    name : str
        One of :func:`presets`.
    **options
        Preset-specific options (see each preset's docstring), e.g.
        ``preset("hnes-half-vehicle", printed_stiffness=True)``.

    Raises
    ------
    UnknownPresetError
        When the name is not known; the message lists the known names.
    """
    if not isinstance(name, str) or name not in _REGISTRY:
        raise UnknownPresetError(
            f"preset {name!r} is not known; available presets: {', '.join(presets())}"
        )
    return _REGISTRY[name](**options)


def preset_doc(name: str) -> str:
    """The documentation of a preset (source, units, names, inferred values)."""
    preset(name)  # validates the name
    return (_REGISTRY[name].__doc__ or "").strip()


# --- seed 000 --------------------------------------------------------------------------------
def _bouc_wen_half_car(
    name, *, ms, inertia, muf, mur, kf, kr, cf, cr, ktf, ktr, ctf, ctr, a, b, alpha, doc, meta
):
    bw = BOUC_WEN_DEFAULTS
    ks = {"front": (kf, cf), "rear": (kr, cr)}
    kt = {"front": (ktf, ctf), "rear": (ktr, ctr)}
    return half_car(
        name,
        body=RigidBeam(name="body", mass=ms, inertia=inertia, a=a, b=b),
        front_wheel_mass=muf,
        rear_wheel_mass=mur,
        suspension=lambda axle, n, top, bot: BoucWenSpring(
            name=n, top=top, bottom=bot, k=ks[axle][0], c=ks[axle][1], alpha=alpha, **bw
        ),
        tyre=lambda axle, n, top, bot: Tyre(
            name=n, top=top, bottom=bot, k=kt[axle][0], c=kt[axle][1], lift_off=True
        ),
        description=doc,
        metadata=meta,
    )


@_register("ford-granada-half-car")
def ford_granada_half_car(alpha: float = 1.0) -> VehicleModel:
    """Seed 000's vehicle as far as public data give it: a Granada-type car halved.

    Source: the full-car table at https://www.hindawi.com/journals/isrn/2015/974020/tab2
    (Granada-type data; the car is not named there): sprung mass 1460 kg, pitch inertia
    2460 kg·m², unsprung 40 / 35.5 kg, suspension 19960 / 17500 N/m and 1290 / 1690 N·s/m,
    tyre 175500 N/m and 14.6 N·s/m, a = 1.011 m, b = 1.803 m. Halved to a half car
    [inferred]: body 730 kg and 1230 kg·m²; the per-wheel values are kept. Suspension springs
    are Bouc–Wen springs with the nonlinear level ``alpha`` (α = 1 linear) and the documented
    defaults :data:`BOUC_WEN_DEFAULTS` (no seed gives A, β, γ). Seed 000 printed its vehicle
    values but they were lost; a fit to its tables shows this geometry cannot produce seed
    000's front/rear pattern — use ``seed000-calibrated-half-car`` to check against its
    tables.

    Units SI. DOFs ``body.z`` (m), ``body.theta`` (rad, nose down positive), ``front_wheel.z``,
    ``rear_wheel.z``; Bouc–Wen states ``front_suspension[0]``, ``rear_suspension[0]`` (m).
    Elements: ``front_suspension``, ``rear_suspension`` (k, c, alpha, A, beta, gamma, n),
    ``front_tyre``, ``rear_tyre`` (k, c, lift_off); bodies ``body`` (mass, inertia, a, b),
    ``front_wheel``, ``rear_wheel`` (mass). Road inputs ``front``, ``rear`` (rear delayed by
    (a + b)/v).
    """
    return _bouc_wen_half_car(
        "ford-granada-half-car",
        ms=730.0,
        inertia=1230.0,
        muf=40.0,
        mur=35.5,
        kf=19960.0,
        kr=17500.0,
        cf=1290.0,
        cr=1690.0,
        ktf=175500.0,
        ktr=175500.0,
        ctf=14.6,
        ctr=14.6,
        a=1.011,
        b=1.803,
        alpha=alpha,
        doc=ford_granada_half_car.__doc__,
        meta={
            "seed": "000",
            "inferred": ["body mass and inertia halved", "Bouc-Wen A, beta, gamma, n"],
        },
    )


@_register("seed000-calibrated-half-car")
def seed000_calibrated_half_car(alpha: float = 1.0) -> VehicleModel:
    """Reproduction set F — a vehicle fitted to seed 000's Tables 1, 2 and 5-linear.

    Seed 000's printed vehicle values were lost in extraction. Set F was *fitted* (4-DOF linear
    half car, PEM with wheelbase delay) to the paper's Table 1 peak frequencies, Table 2 RMS
    values and the linear column of Table 5 — 25 targets — so agreement with those tables checks
    the implementation, not the paper. Use it with the effective road level
    ``Gq(n0) = 5.07e-4 m³`` (n0 = 0.1 cycles/m, w = 2; likely class C's 256e-6 with a
    factor-2 PSD-convention slip in the paper), integrated 0.05–80 Hz.

    Values: ms 694.3 kg, I 1243 kg·m², muf 40.21 kg, mur 40.4 kg, kf 16550 N/m, kr 21130 N/m,
    cf 1533 N·s/m, cr 1507 N·s/m, ktf 190100 N/m, ktr 198400 N/m, a 1.256 m, b 1.517 m; tyre
    damping 0 [inferred: the fit had none]. Springs are Bouc–Wen with nonlinear level ``alpha``
    and :data:`BOUC_WEN_DEFAULTS`. Names as in ``ford-granada-half-car``.
    """
    return _bouc_wen_half_car(
        "seed000-calibrated-half-car",
        ms=694.3,
        inertia=1243.0,
        muf=40.21,
        mur=40.4,
        kf=16550.0,
        kr=21130.0,
        cf=1533.0,
        cr=1507.0,
        ktf=190100.0,
        ktr=198400.0,
        ctf=0.0,
        ctr=0.0,
        a=1.256,
        b=1.517,
        alpha=alpha,
        doc=seed000_calibrated_half_car.__doc__,
        meta={
            "seed": "000",
            "road_gd_n0": 5.07e-4,
            "calibrated": True,
            "inferred": ["all values fitted to seed 000 tables (reference set F)"],
        },
    )


@_register("granada-full-car")
def granada_full_car() -> VehicleModel:
    """A 7-DOF full car with the Granada-type data of ``ford-granada-half-car``, linear.

    Body 1460 kg, pitch inertia 2460 kg·m², roll inertia 460 kg·m², a = 1.011 m,
    b = 1.803 m, track 1.51 m front and rear (``body``: mass, inertia, roll_inertia, a, b,
    track_front, track_rear); unsprung 40 kg front, 35.5 kg rear (``wheel_fl`` …); suspension
    19960 / 17500 N/m and 1290 / 1690 N·s/m (``suspension_fl`` …, linear spring–dampers);
    tyres 175500 N/m and 14.6 N·s/m with lift-off (``tyre_fl`` …). Road inputs ``fl``, ``fr``,
    ``rl``, ``rr``: left/right tracks 0/1, rear delayed by (a + b)/v. The source table does not
    name the car; it is the full-car counterpart of ``ford-granada-half-car``.
    """
    return _granada_full_car(
        "granada-full-car",
        doc=granada_full_car.__doc__,
        meta={"seed": None, "source": "reference 1.2 candidate G"},
    )


def _granada_full_car(name, *, doc, meta, seat=None) -> VehicleModel:
    """The Granada-type full car; ``seat = (x, y, mass, k, c)`` adds the driver seat."""
    ks = {"front": (19960.0, 1290.0), "rear": (17500.0, 1690.0)}
    x, y, mass, k, c = seat if seat is not None else (None, None, 0.0, 0.0, 0.0)
    extra_bodies = [PointMass(name="driver", mass=mass)] if seat is not None else []
    extra: list[Element] = []
    if seat is not None:
        extra.append(
            LinearSpringDamper(name="seat", top=at("driver"), bottom=at("body", "seat"), k=k, c=c)
        )
    return full_car(
        name,
        body=RigidPlate(
            name="body",
            mass=1460.0,
            inertia=2460.0,
            roll_inertia=460.0,
            a=1.011,
            b=1.803,
            track_front=1.51,
            track_rear=1.51,
            seat_x=x,
            seat_y=y,
        ),
        wheel_mass=lambda axle: 40.0 if axle == "front" else 35.5,
        suspension=lambda axle, n, top, bot: LinearSpringDamper(
            name=n, top=top, bottom=bot, k=ks[axle][0], c=ks[axle][1]
        ),
        tyre=lambda axle, n, top, bot: Tyre(name=n, top=top, bottom=bot, k=175500.0, c=14.6),
        extra_bodies=extra_bodies,
        extra_elements=extra,
        seat="driver" if seat is not None else None,
        description=doc,
        metadata=meta,
    )


#: driver seat of ``granada-full-car-seat``: seed 003 Table 2 (driver 65 kg, seat 23071 N/m,
#: 1500 N·s/m, L3 = 0.779 m) on the same L1/L2 geometry as the Granada-type data
GRANADA_SEAT: dict[str, float] = {
    "mass": 65.0,
    "k": 23071.0,
    "c": 1500.0,
    "x": -0.779,
    "y": 0.37,
}


@_register("granada-full-car-seat")
def granada_full_car_seat(seat_y: float = GRANADA_SEAT["y"]) -> VehicleModel:
    """The 8-DOF full car: ``granada-full-car`` plus a driver on a seat spring-damper.

    Body, suspensions, wheels and tyres as ``granada-full-car`` (1460 kg, 2460 / 460 kg·m²,
    a = 1.011 m, b = 1.803 m, track 1.51 m; 40 / 35.5 kg wheels; 19960 / 17500 N/m and
    1290 / 1690 N·s/m; tyres 175500 N/m, 14.6 N·s/m). The driver seat is seed 003's (Table 2,
    the same L1 = 1.011 m / L2 = 1.803 m geometry, see ``hnes-half-vehicle``): driver 65 kg
    (``driver``, ``driver.mass``), seat 23071 N/m and 1500 N·s/m (``seat``: ``k``, ``c``, a
    :class:`LinearSpringDamper` from ``driver`` to the body point ``seat``; seat natural
    frequency on a fixed floor √(k/m)/2π = 3.0 Hz), attached L3 = 0.779 m behind the CG
    (``body.seat_x = −0.779``, as ``hnes-half-vehicle``) and ``seat_y`` = 0.37 m to the left of
    the centre line (``body.seat_y``) [chosen: a left-hand-drive driver about a quarter
    track off-centre; seed 003 is a half car]. ``seat_y=0`` gives the left-right symmetric car
    (roll then decouples from bounce and pitch).

    Units SI. DOFs ``body.z`` (m), ``body.theta`` (rad, nose down positive), ``body.phi``
    (rad, left side up positive), ``driver.z`` (m), ``wheel_fl.z`` … ``wheel_rr.z`` (m).
    Elements ``suspension_fl`` …, ``tyre_fl`` … (as ``granada-full-car``) and ``seat``;
    bodies ``body`` (mass, inertia, roll_inertia, a, b, track_front, track_rear, seat_x,
    seat_y), ``driver``, ``wheel_fl`` … (mass). Road inputs ``fl``, ``fr``, ``rl``, ``rr``
    (left/right tracks 0/1, rear delayed by (a + b)/v). Outputs those of ``granada-full-car``
    plus ``body_acc_seat`` (driver, m/s²), ``body_acc_seat_base`` (floor under the seat,
    m/s²), ``sws_seat`` (driver minus seat point, m), and ``roll``, ``roll_rate``,
    ``roll_acc``, ``pitch``, ``pitch_rate``, ``pitch_acc`` for the ISO 2631-1 seat comfort
    over z, r_x and r_y (:func:`ridelab.comfort.seat_comfort`).
    """
    g = GRANADA_SEAT
    return _granada_full_car(
        "granada-full-car-seat",
        doc=granada_full_car_seat.__doc__,
        meta={
            "seed": None,
            "source": "reference 1.2 candidate G; driver seat of seed 003 Table 2",
            "chosen": ["seat lateral position 0.37 m"],
        },
        seat=(g["x"], seat_y, g["mass"], g["k"], g["c"]),
    )


# --- seed 001 --------------------------------------------------------------------------------
#: seed 001's nonlinear variants of the front suspension [inferred: seed 004's laws; the mass
#: polynomial doubled for the half car]
_BOUNCE_PITCH_VARIANTS = {
    "nl-spring": {
        "front_spring.k0": -2316.4,
        "front_spring.k1": 12394.0,
        "front_spring.k2": -73696.0,
        "front_spring.k3": 3170400.0,
    },
    "nl-damper": {"front_damper.c1": 1385.4, "front_damper.c2": -524.28},
    "nl-mass": {"body.mass": 440.4, "body.mass_r1": -27.42, "body.mass_r2": 20.22},
}
#: PID gains of the active variant [chosen: the paper prints none]: kp N/m, ki N/(m·s),
#: kd N·s/m, f_max N per actuator
BOUNCE_PITCH_PID: dict[str, float] = {"kp": 4000.0, "ki": 2000.0, "kd": 3000.0, "f_max": 1500.0}


@_register("bounce-pitch-half-car")
def bounce_pitch_half_car(variant: str | None = None, active: bool = False) -> VehicleModel:
    """Seed 001's 2-DOF bounce–pitch half car (no unsprung masses, no wheelbase delay).

    The paper prints no numbers. Values [inferred]: the left half of seed 004's Hyundai Elantra
    1992 — body 429.3 kg (2 × 214.65), pitch inertia 519.5 kg·m² (radius of gyration 1.1 m),
    a = 1.1 m, b = 1.4 m; front and rear suspension 12394 N/m and 1385.4 N·s/m (seed 004
    Table 1). The front spring and damper are polynomial so seed 001's nonlinear variants are
    one parameter away: ``front_spring.k0, k1, k2, k3`` (seed 004: −2316.4 N, 12394 N/m,
    −73696 N/m², 3170400 N/m³) and ``front_damper.c1, c2`` (1385.4 N·s/m, −524.28 N·s²/m² for
    bump-stiffer damping); the "added mass" variant is ``body.mass`` with the bounce-mass
    polynomial ``body.mass_r1``, ``body.mass_r2``. Both axles see the same road input ``road``
    (as printed). Outputs: ``body_acc_front``, ``body_acc_rear``, ``body_acc_cg``,
    ``pitch_acc``, ``body_disp_cg``, ``pitch``, ``sws_front``, ``sws_rear`` (body point minus
    road). Elements ``front_spring``, ``front_damper``, ``rear_suspension``; body ``body``.

    Parameters
    ----------
    variant : {None, "nl-spring", "nl-damper", "nl-mass"}
        One of seed 001's nonlinear variants (the preset name gets the suffix):

        - ``nl-spring``: the front spring is seed 004's cubic with its preload (−2316.4 N;
          the front static load is 2358 N, so the equilibrium is solved by root finding);
        - ``nl-damper``: the front damper is seed 004's c1·ẋ + c2·ẋ², bump stiffer;
        - ``nl-mass``: the bounce mass is 2 × seed 004's m(r) = 440.4 − 27.42 r + 20.22 r² kg,
          r the bounce displacement from equilibrium [inferred: doubled for the half car].
    active : bool
        The HAVSS of the paper's literature (its conclusion: active beats passive): a PID
        actuator between each body point and the road (``front_actuator``,
        ``rear_actuator``, :class:`PIDActuator` on the body point's displacement and
        velocity) with the gains :data:`BOUNCE_PITCH_PID` (kp 4000 N/m, ki 2000 N/(m·s),
        kd 3000 N·s/m, ±1500 N) [chosen: the paper prints none; change them with
        ``front_actuator.kp`` …], and the outputs ``actuator_force_front``,
        ``actuator_force_rear`` (N).
    """
    body = RigidBeam(name="body", mass=429.3, inertia=429.3 * 1.1**2, a=1.1, b=1.4)
    r = road("road")
    elements: tuple[Element, ...] = (
        PolynomialSpring(name="front_spring", top=at("body", "front"), bottom=r, k1=12394.0),
        PolynomialDamper(name="front_damper", top=at("body", "front"), bottom=r, c1=1385.4),
        LinearSpringDamper(
            name="rear_suspension", top=at("body", "rear"), bottom=r, k=12394.0, c=1385.4
        ),
    )
    from ridelab.model.vehicle import Output

    outs = tuple(
        o
        for o in half_car_outputs()
        if o.name
        in ("body_acc_front", "body_acc_rear", "body_acc_cg", "pitch_acc", "body_disp_cg", "pitch")
    )
    outs += (
        Output(
            "sws_front",
            "displacement",
            at("body", "front") - r,
            unit="m",
            description="front suspension deflection: body point minus road",
        ),
        Output(
            "sws_rear",
            "displacement",
            at("body", "rear") - r,
            unit="m",
            description="rear suspension deflection: body point minus road",
        ),
    )
    name = "bounce-pitch-half-car"
    if active:
        pid = BOUNCE_PITCH_PID
        actuators = tuple(
            PIDActuator(name=f"{axle}_actuator", top=at("body", axle), bottom=r, kp=pid["kp"],
                        ki=pid["ki"], kd=pid["kd"], f_max=pid["f_max"])
            for axle in ("front", "rear")
        )  # fmt: skip
        elements = (*elements, *actuators)
        outs += tuple(
            Output(f"actuator_force_{axle}", "element_force", element=f"{axle}_actuator",
                   unit="N", description=f"{axle} actuator force (tension positive)")
            for axle in ("front", "rear")
        )  # fmt: skip
        name += "-active"
    model = VehicleModel(
        name=name,
        bodies=(body,),
        elements=elements,
        road_inputs=(RoadInput("road"),),
        outputs=outs,
        description=bounce_pitch_half_car.__doc__,
        metadata={"seed": "001", "inferred": ["all numeric values"],
                  **({"chosen": ["PID gains"]} if active else {})},
    )  # fmt: skip
    if variant is None:
        return model
    if variant not in _BOUNCE_PITCH_VARIANTS:
        raise UnknownPresetError(
            f"bounce-pitch-half-car variant {variant!r} is not known; variants: "
            f"{', '.join(_BOUNCE_PITCH_VARIANTS)}"
        )
    return model.replace(_BOUNCE_PITCH_VARIANTS[variant], name=f"{name}-{variant}")


# --- seed 002 --------------------------------------------------------------------------------
@_register("bifurcation-quarter-car")
def bifurcation_quarter_car(tyre_damping: float = 100.0) -> VehicleModel:
    """Seed 002's nonlinear quarter car under harmonic road input (Table 1).

    m2 = 250 kg (``body``), m1 = 40 kg (``wheel``); softening suspension spring
    ``ks1·d − ks3·d³`` with ks1 = 200000 N/m, ks3 = 300000 N/m³ (``suspension``:
    k1 = 2e5, k3 = −3e5); "hysteretic" van der Pol damper ``−cs1·v + cs3·v³`` with
    cs1 = 250 N·s/m, cs3 = 25 N·s³/m³ (``suspension_damper``: c1 = −250, c3 = 25 — negative
    linear damping, so the linear part is self-exciting); hardening tyre
    ``kH1·d + kH3·d³`` with kH1 = 800000 N/m, kH3 = 160000 N/m³ (``tyre``: k, k_cubic), the
    paper's bilateral law (no lift-off). Gravity included as in its eqs (6)–(8).

    Tyre damping is ambiguous: Table 1 prints cH = 400 N·s/m, the figure captions use 100 for
    the baseline (and 0/100/200 in Figs 8–9). The default is 100 [inferred, the figures'
    baseline]; ``tyre_damping=400`` (or ``tyre.c``) gives Table 1's value.

    Natural frequencies of the linear part about the origin: 4.0132 and 25.2471 Hz (seed 002).
    """
    return quarter_car(
        "bifurcation-quarter-car",
        body_mass=250.0,
        wheel_mass=40.0,
        suspension=lambda n, top, bot: (
            PolynomialSpring(name=n, top=top, bottom=bot, k1=200000.0, k3=-300000.0),
            PolynomialDamper(name="suspension_damper", top=top, bottom=bot, c1=-250.0, c3=25.0),
        ),
        tyre=lambda n, top, bot: Tyre(
            name=n,
            top=top,
            bottom=bot,
            k=800000.0,
            k_cubic=160000.0,
            c=tyre_damping,
            lift_off=False,
        ),
        description=bifurcation_quarter_car.__doc__,
        metadata={"seed": "002", "inferred": ["tyre damping 100 N*s/m (captions) vs 400"]},
    )


# --- seed 003 --------------------------------------------------------------------------------
def _seed003_vehicle(
    name, *, printed_stiffness: bool, hnes: bool, doc: str, mr: bool | None = None
) -> VehicleModel:
    mr = (not hnes) if mr is None else mr
    ks, kt = (1600.0, 16000.0) if printed_stiffness else (16000.0, 160000.0)
    L1, L2, L3 = 1.011, 1.803, 0.779
    body = RigidBeam(name="body", mass=708.0, inertia=2700.0, a=L1, b=L2, seat_x=-L3)
    extra_bodies = [PointMass(name="driver", mass=65.0)]
    extra: list[Element] = [
        LinearSpringDamper(
            name="seat", top=at("driver"), bottom=at("body", "seat"), k=23071.0, c=1500.0
        )
    ]
    if hnes:
        for axle in ("front", "rear"):
            mass = f"{axle}_hnes_mass"
            extra_bodies.append(PointMass(name=mass, mass=1.0))
            extra += [
                BoucWenSpring(
                    name=f"{axle}_hnes",
                    top=at("body", axle),
                    bottom=at(mass),
                    k=1.0,
                    alpha=-0.3,
                    A=1.0,
                    beta=0.5,
                    gamma=0.5,
                    n=1.0,
                    D=0.1,
                ),
                CubicSpringDamper(
                    name=f"{axle}_hnes_coupling",
                    top=at("body", axle),
                    bottom=at(mass),
                    k3=1.0,
                    c=0.01,
                ),
                LinearSpringDamper(
                    name=f"{axle}_hnes_link",
                    top=at(mass),
                    bottom=at(f"{axle}_wheel"),
                    k=1.0,
                    c=0.001,
                ),
            ]

    def suspension(axle, n, top, bot):
        if not mr:
            return LinearSpringDamper(name=n, top=top, bottom=bot, k=ks, c=980.0)
        return (
            LinearSpringDamper(name=n, top=top, bottom=bot, k=ks, c=0.0),
            SpencerMRDamper(name=f"{axle}_mr_damper", top=top, bottom=bot),
        )

    return half_car(
        name,
        body=body,
        front_wheel_mass=80.0,
        rear_wheel_mass=80.0,
        suspension=suspension,
        tyre=lambda axle, n, top, bot: Tyre(name=n, top=top, bottom=bot, k=kt, lift_off=False),
        extra_bodies=extra_bodies,
        extra_elements=extra,
        seat="driver",
        description=doc,
        metadata={"seed": "003", "printed_stiffness": printed_stiffness},
    )


@_register("hnes-half-vehicle")
def hnes_half_vehicle(printed_stiffness: bool = False, hnes: bool = True) -> VehicleModel:
    """Seed 003's 9-DOF half vehicle with driver seat and hysteretic nonlinear energy sinks.

    Table 2: driver 65 kg (``driver``), chassis 708 kg and 2700 kg·m² (``body``), axles 80 kg
    (``front_wheel``, ``rear_wheel``), L1 = 1.011 m, L2 = 1.803 m (``body.a``, ``body.b``),
    seat at L3 = 0.779 m behind the CG (``body.seat_x = −0.779``), seat 23071 N/m and
    1500 N·s/m (``seat``), suspension damping 980 N·s/m. Suspension and tyre stiffness are
    printed as 1600 and 16000 N/m, which look like factor-10 misprints (16000 / 160000 N/m
    reproduce the paper's pitch peak): the corrected values are the default,
    ``printed_stiffness=True`` gives the printed ones. Tyre damping is not given: 0.

    Each axle carries an HNES (Table 1 and 2): a 1 kg mass (``front_hnes_mass``) joined to the
    body by a Bouc–Wen spring in the dimensionless form (``front_hnes``: α = −0.3, A = 1,
    β = γ = 0.5, n = 1, D = 0.1 m; its initial stiffness κ is not given anywhere — 1 N/m is a
    placeholder [inferred]) and a cubic spring KNL = 1 N/m³ with damping C2 = 0.01 N·s/m
    (``front_hnes_coupling``), and to the axle by KEL = 1 N/m, C1 = 0.001 N·s/m
    (``front_hnes_link``). The equations are derived from element deflections, not from the
    printed (sign-inconsistent) matrices. Tyres are bilateral, as printed.

    DOFs: ``body.z``, ``body.theta``, ``driver.z``, ``front_hnes_mass.z``,
    ``rear_hnes_mass.z``, ``front_wheel.z``, ``rear_wheel.z`` and the two Bouc–Wen states:
    9 states of the paper's U vector. Outputs include ``body_acc_seat`` (driver).

    ``hnes=False`` gives the same vehicle without the energy sinks (passive springs and
    980 N·s/m dampers only, named ``hnes-half-vehicle-passive``): the baseline that shows what
    the HNES adds.
    """
    return _seed003_vehicle(
        "hnes-half-vehicle" if hnes else "hnes-half-vehicle-passive",
        printed_stiffness=printed_stiffness,
        hnes=hnes,
        mr=False,
        doc=hnes_half_vehicle.__doc__,
    )


@_register("mr-half-vehicle")
def mr_half_vehicle(printed_stiffness: bool = False) -> VehicleModel:
    """Seed 003's comparison vehicle (its ref. [23]): the same half vehicle with driver seat,
    with magnetorheological dampers instead of the passive dampers and without HNES.

    Ref. [23]'s MR model is not given: each axle has a Spencer phenomenological MR damper
    (``front_mr_damper``, ``rear_mr_damper``, :class:`SpencerMRDamper` defaults — Spencer
    et al. 1997's identified values, command ``voltage`` 0 V) in parallel with the suspension
    spring (``front_suspension``, c = 0) [inferred]. Everything else as
    ``hnes-half-vehicle`` (including ``printed_stiffness``).
    """
    return _seed003_vehicle(
        "mr-half-vehicle",
        printed_stiffness=printed_stiffness,
        hnes=False,
        doc=mr_half_vehicle.__doc__,
    )


# --- seed 004 --------------------------------------------------------------------------------
_ELANTRA_VARIANTS = {
    "nl-sprung-mass": {"body.mass": 220.2, "body.mass_r1": -13.71, "body.mass_r2": 10.11},
    "nl-unsprung-mass": {"wheel.mass": 22.09, "wheel.mass_r1": -1.523, "wheel.mass_r2": 1.123},
    "nl-spring": {
        "suspension.k0": -2316.4,
        "suspension.k1": 12394.0,
        "suspension.k2": -73696.0,
        "suspension.k3": 3170400.0,
    },
    "nl-tyre-spring": {
        "tyre.k": 199987.71,
        "tyre.k_v1": -5501.6,
        "tyre.k_v2": 520.3612,
        "tyre.k_v3": -19.12,
        "tyre.lift_off": True,
    },
    "nl-damper": {"suspension_damper.c1": 1385.4, "suspension_damper.c2": -524.28},
    "nl-tyre-damper": {
        "tyre.c": 15863.0,
        "tyre.c_v1": -30.11,
        "tyre.c_v2": 0.896,
        "tyre.c_v3": 0.011,
        "tyre.lift_off": True,
    },
}


@_register("elantra-quarter-car")
def elantra_quarter_car(variant: str | None = None) -> VehicleModel:
    """Seed 004's quarter car of the Hyundai Elantra 1992 (Table 1) and its nonlinear variants.

    Linear passive model: ``body`` 214.65 kg, ``wheel`` 21.46 kg, ``suspension``
    (:class:`PolynomialSpring`, k1 = 12394 N/m), ``suspension_damper``
    (:class:`PolynomialDamper`, c1 = 1385.4 N·s/m), ``tyre`` 123940 N/m and 138.54 N·s/m,
    bilateral. The semi-active damping css = 35441 N·s/m is unused by the paper's tables.

    ``variant`` (or the preset ``elantra-quarter-car-<variant>``) switches on one nonlinearity:

    - ``nl-sprung-mass``: m(r) = 10.11 r² − 13.71 r + 220.2 kg, r the body displacement from
      equilibrium [inferred: the reported ×0.975 acceleration change equals 214.65/220.2];
    - ``nl-unsprung-mass``: m(r) = 1.123 r² − 1.523 r + 22.09 kg;
    - ``nl-spring``: f = k0 + k1 x + k2 x² + k3 x³, k0 = −2316.4 N, k1 = 12394 N/m,
      k2 = −73696 N/m², k3 = 3170400 N/m³, x = body − wheel (the preload nearly carries the
      weight: the equilibrium is found by root finding);
    - ``nl-tyre-spring``: k(V) = 199987.71 − 5501.6 V + 520.3612 V² − 19.12 V³ N/m (V the
      vehicle speed in m/s [inferred]) with lift-off;
    - ``nl-damper``: f = c1 ẋ + c2 ẋ² with ẋ the compression velocity, c1 = 1385.4 N·s/m,
      c2 = 524.28 N·s²/m² (bump force above rebound, as the paper states), i.e.
      ``suspension_damper.c2 = −524.28`` in ridelab's tension-positive convention [inferred];
    - ``nl-tyre-damper``: c(V) = 15863 − 30.11 V + 0.896 V² + 0.011 V³ N·s/m with lift-off.
      c0 = 15863 N·s/m is about 5× critical wheel damping against the linear 138.54 — probably
      a units or scale problem in the paper; kept as printed and flagged.

    The road is not given by the paper ("actual random road excitation").
    """
    model = quarter_car(
        "elantra-quarter-car",
        body_mass=214.65,
        wheel_mass=21.46,
        suspension=lambda n, top, bot: (
            PolynomialSpring(name=n, top=top, bottom=bot, k1=12394.0),
            PolynomialDamper(name="suspension_damper", top=top, bottom=bot, c1=1385.4),
        ),
        tyre=lambda n, top, bot: Tyre(
            name=n, top=top, bottom=bot, k=123940.0, c=138.54, lift_off=False
        ),
        description=elantra_quarter_car.__doc__,
        metadata={"seed": "004"},
    )
    if variant is None:
        return model
    if variant not in _ELANTRA_VARIANTS:
        raise UnknownPresetError(
            f"elantra-quarter-car variant {variant!r} is not known; variants: "
            f"{', '.join(_ELANTRA_VARIANTS)}"
        )
    return model.replace(_ELANTRA_VARIANTS[variant], name=f"elantra-quarter-car-{variant}")


for _v in _ELANTRA_VARIANTS:
    _register(f"elantra-quarter-car-{_v}")(
        lambda _variant=_v: elantra_quarter_car(variant=_variant)
    )
    _REGISTRY[f"elantra-quarter-car-{_v}"].__doc__ = (
        f"Seed 004's Elantra quarter car with the {_v} nonlinearity "
        f"(see ``elantra-quarter-car``): {_ELANTRA_VARIANTS[_v]}."
    )
