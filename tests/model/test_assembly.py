"""Assembled matrices against hand-written textbook equations; equilibrium; bad input."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import (
    EquilibriumError,
    ModelError,
    ParameterError,
    ParameterTypeError,
    UnknownParameterError,
    UnknownPresetError,
)
from ridelab.model import (
    LinearSpringDamper,
    PointMass,
    RoadInput,
    Tyre,
    VehicleModel,
    assemble,
    at,
    linearize,
    road,
    static_equilibrium,
    wheel_offsets,
)

G = 9.81


def quarter(ms=250.0, mu=40.0, ks=2e4, cs=1500.0, kt=2e5, ct=50.0):
    return VehicleModel(
        name="qc",
        bodies=(PointMass(name="body", mass=ms), PointMass(name="wheel", mass=mu)),
        elements=(
            LinearSpringDamper(name="suspension", top=at("body"), bottom=at("wheel"), k=ks, c=cs),
            Tyre(name="tyre", top=at("wheel"), bottom=road("road"), k=kt, c=ct),
        ),
        road_inputs=(RoadInput("road"),),
    )


def test_quarter_car_matrices_equal_textbook():
    ms, mu, ks, cs, kt, ct = 250.0, 40.0, 2e4, 1500.0, 2e5, 50.0
    sys = linearize(quarter(ms, mu, ks, cs, kt, ct))
    # ms xs'' + cs(xs' - xu') + ks(xs - xu) = 0
    # mu xu'' - cs(xs' - xu') - ks(xs - xu) + kt(xu - r) + ct(xu' - r') = 0
    np.testing.assert_array_equal(sys.M, np.diag([ms, mu]))
    np.testing.assert_allclose(sys.K, [[ks, -ks], [-ks, ks + kt]], rtol=1e-15)
    np.testing.assert_allclose(sys.C, [[cs, -cs], [-cs, cs + ct]], rtol=1e-15)
    np.testing.assert_allclose(sys.Kr, [[0.0], [-kt]], rtol=1e-15)
    np.testing.assert_allclose(sys.Cr, [[0.0], [-ct]], rtol=1e-15)


def test_half_car_matrices_equal_textbook():
    car = rl.preset("seed000-calibrated-half-car")  # alpha = 1: linear Bouc-Wen springs
    ms, I = car.get("body.mass"), car.get("body.inertia")
    a, b = car.get("body.a"), car.get("body.b")
    kf, kr = car.get("front_suspension.k"), car.get("rear_suspension.k")
    cf, cr = car.get("front_suspension.c"), car.get("rear_suspension.c")
    ktf, ktr = car.get("front_tyre.k"), car.get("rear_tyre.k")
    muf, mur = car.get("front_wheel.mass"), car.get("rear_wheel.mass")
    sys = linearize(car)
    assert sys.dof_names == ("body.z", "body.theta", "front_wheel.z", "rear_wheel.z")
    # front body point z - a θ, rear z + b θ (DESIGN §2)
    K = np.array(
        [
            [kf + kr, -a * kf + b * kr, -kf, -kr],
            [-a * kf + b * kr, a * a * kf + b * b * kr, a * kf, -b * kr],
            [-kf, a * kf, kf + ktf, 0.0],
            [-kr, -b * kr, 0.0, kr + ktr],
        ]
    )
    C = np.array(
        [
            [cf + cr, -a * cf + b * cr, -cf, -cr],
            [-a * cf + b * cr, a * a * cf + b * b * cr, a * cf, -b * cr],
            [-cf, a * cf, cf, 0.0],
            [-cr, -b * cr, 0.0, cr],
        ]
    )
    np.testing.assert_allclose(sys.M, np.diag([ms, I, muf, mur]), rtol=1e-15)
    np.testing.assert_allclose(sys.K, K, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(sys.C, C, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(sys.Kr, [[0, 0], [0, 0], [-ktf, 0], [0, -ktr]], rtol=1e-15)
    np.testing.assert_allclose(wheel_offsets(car), [0.0, a + b])


def test_bouc_wen_state_appears_with_equivalent_coefficients():
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    sys = linearize(car)
    assert sys.state_names == ()  # at rest the Bouc-Wen state is z = A·δ, eliminated exactly
    k = car.get("front_suspension.k")
    assert sys.element_coefficients["front_suspension"].k == pytest.approx(k)  # α k + (1-α) k A


def test_static_equilibrium_and_tyre_loads():
    ms, mu, ks, kt = 250.0, 40.0, 2e4, 2e5
    eq = static_equilibrium(quarter(ms, mu, ks, 0.0, kt, 0.0))
    assert eq.tyre_loads["tyre"] == pytest.approx((ms + mu) * G, rel=1e-12)
    assert eq.deflections["suspension"] == pytest.approx(-ms * G / ks, rel=1e-10)
    assert eq.q[1] == pytest.approx(-(ms + mu) * G / kt, rel=1e-10)


def test_half_car_static_loads_follow_lever_rule():
    car = rl.preset("seed000-calibrated-half-car")
    eq = static_equilibrium(car)
    a, b, ms = car.get("body.a"), car.get("body.b"), car.get("body.mass")
    front = ms * G * b / (a + b) + car.get("front_wheel.mass") * G
    assert eq.tyre_loads["front_tyre"] == pytest.approx(front, rel=1e-10)


def test_polynomial_spring_equilibrium_by_root_finding():
    # seed 004 nl spring: k0 + k1 x + k2 x^2 + k3 x^3 = -ms g  (tension-positive)
    car = rl.preset("elantra-quarter-car-nl-spring")
    eq = static_equilibrium(car)
    x = eq.deflections["suspension"]
    f = -2316.4 + 12394 * x - 73696 * x**2 + 3170400 * x**3
    assert f == pytest.approx(-214.65 * G, rel=1e-9)


def test_assembled_system_layout():
    car = rl.preset("seed000-calibrated-half-car", alpha=0.5)
    sys = assemble(car, speed=20.0)
    assert sys.type_codes.tolist() == [5, 5, 4, 4]
    assert sys.state_offset.tolist() == [0, 1, 2, 2] and sys.n_states.tolist() == [1, 1, 0, 0]
    assert sys.G.shape == (4, 4) and sys.H.shape == (4, 2)
    assert sys.state_names == (
        "body.z", "body.theta", "front_wheel.z", "rear_wheel.z",
        "body.z_dot", "body.theta_dot", "front_wheel.z_dot", "rear_wheel.z_dot",
        "front_suspension.z", "rear_suspension.z",
    )  # fmt: skip
    assert sys.state_units[:2] == ("m", "rad") and sys.state_units[5] == "rad/s"
    # static element forces balance gravity: G^T f = F_gravity
    np.testing.assert_allclose(sys.G.T @ sys.static_force, sys.gravity_force, atol=1e-6)
    # the static state is at rest and the reference right-hand side vanishes there
    xd = sys.rhs(0.0, sys.x_static, np.zeros(2), np.zeros(2))
    assert np.max(np.abs(xd)) < 1e-9
    assert assemble(car, speed=20.0) is sys  # cached per (model, speed)


def test_equilibrium_is_not_written_into_parameters():
    car = rl.preset("seed000-calibrated-half-car", alpha=0.5)
    assert not any("d_static" in k for k in car.parameters())
    with pytest.raises(UnknownParameterError):
        car.replace({"front_suspension.d_static": 0.1})
    sys = assemble(car, speed=20.0)
    # the Bouc-Wen parameter row carries the static deflection of the assembled equilibrium
    i = sys.element_names.index("front_suspension")
    assert sys.params[i][7] == pytest.approx(sys.equilibrium.deflections["front_suspension"])


def test_preloaded_spring_without_gravity_is_in_equilibrium():
    # regression (seed 004 reading "static preload without gravity"): the equilibrium is solved
    # whatever the gravity, so a preload k0 moves the body before the run starts
    from ridelab.model import PolynomialSpring

    model = VehicleModel(
        name="preload",
        bodies=(PointMass(name="body", mass=100.0),),
        elements=(PolynomialSpring(name="s", top=at("body"), bottom=road("r"), k0=-500.0, k1=1e4),),
        road_inputs=(RoadInput("r"),),
        gravity=0.0,
    )
    eq = static_equilibrium(model)
    assert eq.q[0] == pytest.approx(0.05, rel=1e-12)
    sys = assemble(model)
    assert np.max(np.abs(sys.rhs(0.0, sys.x_static, [0.0], [0.0]))) < 1e-9


def test_initial_state_by_name_and_array():
    sys = assemble(rl.preset("bifurcation-quarter-car"))
    x = sys.initial_state({"body.z": -0.47, "body.z_dot": -2.29})
    assert x[0] == -0.47 and x[2] == -2.29 and x[1] == sys.x_static[1]
    np.testing.assert_array_equal(sys.initial_state(x), x)
    with pytest.raises(ParameterError, match="no state 'body.y'.*body.z_dot"):
        sys.initial_state({"body.y": 0.0})
    with pytest.raises(ParameterError, match=r"shape \(3,\)"):
        sys.initial_state([0.0, 0.0, 0.0])
    with pytest.raises(ParameterTypeError):
        sys.initial_state({"body.z": "1"})


def test_replace_with_parameter_paths_is_immutable_and_validated():
    car = rl.preset("ford-granada-half-car")
    car7 = car.replace({"front_suspension.alpha": 0.7})
    assert car7.get("front_suspension.alpha") == 0.7
    assert car.get("front_suspension.alpha") == 1.0
    moved = car.replace({"body.a": 1.3})
    assert wheel_offsets(moved)[1] == pytest.approx(1.3 + 1.803)  # wheelbase follows geometry


@pytest.mark.parametrize(
    ("changes", "error", "words"),
    [
        ({"body.mass": -5.0}, ParameterError, ["body.mass", "-5.0", "> 0", "kg"]),
        ({"front_tyre.k": 0.0}, ParameterError, ["front_tyre.k", "> 0"]),
        ({"front_suspension.alpha": 1.5}, ParameterError, ["front_suspension.alpha", "<= 1"]),
        ({"body.mass": "heavy"}, ParameterTypeError, ["body.mass", "'heavy'", "str"]),
        ({"front_tyre.lift_off": 1}, ParameterTypeError, ["front_tyre.lift_off", "True or False"]),
        ({"front_suspension.stiffness": 1.0}, UnknownParameterError, ["stiffness", "k, "]),
        ({"roof.mass": 1.0}, UnknownParameterError, ["roof", "known"]),
        ({"mass": 1.0}, UnknownParameterError, ["'mass'", "element_or_body.parameter"]),
        ({"body.mass": float("nan")}, ParameterError, ["finite"]),
    ],
)
def test_bad_parameters_raise_clear_errors(changes, error, words):
    with pytest.raises(error) as info:
        rl.preset("ford-granada-half-car").replace(changes)
    for w in words:
        assert w in str(info.value)


def test_unknown_preset():
    with pytest.raises(UnknownPresetError, match="available presets: .*ford-granada-half-car"):
        rl.preset("ford-mustang")


def test_bad_model_references():
    with pytest.raises(ModelError, match="only the location 'cg', not 'front'"):
        VehicleModel(
            name="bad",
            bodies=(PointMass(name="body", mass=1.0),),
            elements=(
                LinearSpringDamper(name="s", top=at("body", "front"), bottom=road("r"), k=1.0),
            ),
            road_inputs=(RoadInput("r"),),
        )


def test_unstable_equilibrium_is_an_error():
    # a body on a softening spring that cannot carry its weight
    from ridelab.model import PolynomialSpring

    model = VehicleModel(
        name="soft",
        bodies=(PointMass(name="body", mass=100.0),),
        elements=(PolynomialSpring(name="s", top=at("body"), bottom=road("r"), k1=1e3, k3=-1e5),),
        road_inputs=(RoadInput("r"),),
    )
    with pytest.raises(EquilibriumError):
        static_equilibrium(model)


def test_memoized_equilibrium_returns_independent_copies():
    car = rl.preset("seed000-calibrated-half-car")
    a = static_equilibrium(car, speed=20.0)
    a.q[:] = 0.0
    a.tyre_loads["front_tyre"] = -1.0
    b = static_equilibrium(car, speed=20.0)
    assert np.all(b.q != 0.0) and b.tyre_loads["front_tyre"] > 0


def test_origin_reference_is_an_assembled_system():
    car = rl.preset("bifurcation-quarter-car")
    origin = assemble(car, reference="origin")
    assert origin.reference == "origin" and origin is assemble(car, reference="origin")
    assert origin is not assemble(car)  # cached per (model, speed, reference)
    assert not np.any(origin.equilibrium.q) and not np.any(origin.gravity_force)
    assert not np.any(origin.static_deflection) and not np.any(origin.x_static)
    lin = origin.linear()
    assert lin.assembled is origin and lin.about == "origin" and lin.equilibrium is None
    # the papers' natural frequencies (seed 002) come from this system's linear part
    from scipy.linalg import eigh

    w2 = eigh(lin.K, lin.M, eigvals_only=True)
    assert np.sqrt(w2) / (2 * np.pi) == pytest.approx([4.0132, 25.2471], abs=5e-5)
    assert linearize(car, about="origin") is lin
    assert assemble(car).linear(about="origin") is lin
    assert lin.x_names == origin.state_names == assemble(car).state_names
    with pytest.raises(ParameterError, match="reference"):
        assemble(car, reference="rest")


def test_signals_follow_the_one_layout_of_the_output_map():
    from ridelab.model.outputs import SIGNALS, signal_layout

    sys = assemble(rl.preset("ford-granada-half-car"), speed=10.0)
    n, n_el, nr = sys.n_dof, sys.n_elements, sys.n_road
    at_ = signal_layout(n, n_el, nr)
    assert list(at_) == list(SIGNALS) and at_["rd"].stop == sys.output_map().S.shape[1]
    rng = np.random.default_rng(0)
    pieces = {"dq": rng.normal(size=(3, n)), "df": rng.normal(size=n_el), "rd": rng.normal(size=nr)}
    s = sys.signals(**pieces)
    assert s.shape == (3, at_["rd"].stop)
    for name, sl in at_.items():
        expected = np.broadcast_to(pieces[name], (3, sl.stop - sl.start)) if name in pieces else 0
        np.testing.assert_array_equal(s[:, sl], expected)
    # the linear signal matrices fill the same slots: s = Tx x + Tu u
    lin = sys.linear()
    Tx, Tu = lin.signal_matrices()
    x, u = rng.normal(size=Tx.shape[1]), rng.normal(size=Tu.shape[1])
    A, B = lin.state_space()
    qdd = (A @ x + B @ u)[n : 2 * n]
    np.testing.assert_allclose(
        Tx @ x + Tu @ u,
        sys.signals(dq=x[:n], qd=x[n : 2 * n], qdd=qdd, df=Tx[at_["df"]] @ x + Tu[at_["df"]] @ u,
                    r=u[:nr], rd=u[nr:]),
        rtol=1e-12, atol=1e-12,
    )  # fmt: skip


def test_one_geometry_call_gives_the_assembled_vectors():
    from ridelab.model import geometry

    car = rl.preset("granada-full-car")
    geo, sys = geometry(car), assemble(car, speed=15.0)
    for name in ("G", "H", "GS", "HS", "offsets", "tracks", "mass", "mass_poly", "gravity_force"):
        np.testing.assert_array_equal(getattr(geo, name), getattr(sys, name))
    np.testing.assert_array_equal(geo.offsets, wheel_offsets(car))


def test_no_import_circle_among_the_model_modules():
    """Every import inside ridelab.model counts (module level, lazy and TYPE_CHECKING ones);
    a package ``__init__`` re-exporting its modules is no node of the graph."""
    import ast
    from pathlib import Path

    root = Path(rl.__file__).parent / "model"
    modules = {
        "ridelab." + ".".join(p.relative_to(root.parent).with_suffix("").parts): p
        for p in root.rglob("*.py")
        if p.name != "__init__.py"
    }
    graph: dict[str, set[str]] = {}
    for mod, path in modules.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            deps |= {m for m in names if m in modules and m != mod}
        graph[mod] = deps
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(m, stack):
        state[m] = 1
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                cycles.append([*stack[stack.index(d) :], d])
            elif d not in state:
                visit(d, [*stack, d])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycles, cycles
    # the seam's modules stand on their layers
    assert "ridelab.model.system" not in graph["ridelab.model.vehicle"]
    assert graph["ridelab.model.geometry"] == {"ridelab.model.vehicle"}
