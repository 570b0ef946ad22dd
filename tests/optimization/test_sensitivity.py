"""rl.sensitivity against finite differences of rl.random_response and against closed forms.

The oracles are independent of the adjoint code: the RMS of ``rl.random_response`` at
``p ± h`` (a fourth-order central difference, step 1e-3·p: truncation ~1e-12, rounding ~1e-10
relative), and the classic variance formulas of the 2-DOF quarter car under white road
velocity (derivation in :func:`quarter_car_white_velocity`).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import ridelab as rl
from ridelab.comfort import weighted_rms_from_psd
from ridelab.errors import (
    ParameterError,
    ParameterTypeError,
    UnknownOutputError,
    UnknownParameterError,
)
from ridelab.optimization._adjoint import quadrature_weights
from ridelab.optimization._matrices import SystemDerivatives
from ridelab.spectral import filtered_iso8608

SPEED = 20.0
ROAD = filtered_iso8608(2.56e-4, n_cut=0.01)
F = np.linspace(0.0, 60.0, 1500)
QC_PARAMS = ["suspension.k1", "suspension_damper.c1", "body.mass", "wheel.mass", "tyre.k"]
HC_PARAMS = ["front_suspension.k", "rear_suspension.c", "front_tyre.k", "body.mass",
             "body.inertia", "body.a"]  # fmt: skip
#: fixed Padé cascade: body.a moves the rear wheel, the default section count could jump
HC_OPTIONS = {"pade_sections": 12}


@pytest.fixture(scope="module")
def qc():
    return rl.preset("elantra-quarter-car")


@pytest.fixture(scope="module")
def hc():
    return rl.preset("seed000-calibrated-half-car")


def fd_gradient(model, p, outputs, *, method, f=None, options=None, weighted=False):
    """Fourth-order central difference of rl.random_response RMS (or a_w) in ``p``."""
    v = model.get(p)
    h = 1e-3 * abs(v)

    def rms(x):
        res = rl.random_response(
            model.replace({p: x}), ROAD, speed=SPEED, f=F if f is None else f,
            outputs=outputs, method=method, options=options,
        )  # fmt: skip
        return np.array([(res.weighted_rms if weighted else res.rms)[o] for o in outputs])

    return (8 * (rms(v + h) - rms(v - h)) - (rms(v + 2 * h) - rms(v - 2 * h))) / (12 * h)


def _check(sens, model, params, outputs, *, method, options=None, weighted=False, rtol):
    worst = 0.0
    for p in params:
        ref = fd_gradient(model, p, outputs, method=method, options=options, weighted=weighted)
        got = np.array([(sens.weighted_gradient if weighted else sens.gradient)[o][p]
                        for o in outputs])  # fmt: skip
        # relative to the gradient, with a floor at 1e-2 of the scale RMS/p (a gradient with
        # an elasticity below 1 % is compared on that scale)
        rms = np.array([(sens.weighted_rms if weighted else sens.rms)[o] for o in outputs])
        scale = np.maximum(np.abs(ref), 1e-2 * rms / abs(model.get(p)))
        err = np.abs(got - ref) / scale
        worst = max(worst, float(err.max()))
        assert err.max() <= rtol, (p, dict(zip(outputs, err, strict=True)))
    return worst


def test_lyapunov_quarter_car_against_finite_differences(qc, agreement):
    outs = ["body_acc", "sws", "body_disp"]
    s = rl.sensitivity(qc, ROAD, speed=SPEED, outputs=outs, parameters=QC_PARAMS)
    ref = rl.random_response(qc, ROAD, speed=SPEED, f=[0.0, 1.0], outputs=outs, method="lyapunov")
    for o in outs:
        assert s.rms[o] == pytest.approx(ref.rms[o], rel=1e-13)
    # achieved 5e-9 (the difference's own error)
    err = _check(s, qc, QC_PARAMS, outs, method="lyapunov", rtol=3e-8)
    agreement("sensitivity/lyapunov: quarter car vs FD", err, 3e-8,
              "finite differences of rl.random_response")  # fmt: skip
    assert set(s.routes.values()) == {"element", "mass"}


def test_lyapunov_half_car_against_finite_differences(hc, agreement):
    outs = ["body_acc_front", "sws_rear", "pitch_acc"]
    s = rl.sensitivity(hc, ROAD, speed=SPEED, outputs=outs, parameters=HC_PARAMS,
                       options=HC_OPTIONS)  # fmt: skip
    # achieved 3e-8 (the 53-state Padé system's Lyapunov solves limit the difference)
    err = _check(s, hc, HC_PARAMS, outs, method="lyapunov", options=HC_OPTIONS, rtol=2e-7)
    agreement("sensitivity/lyapunov: half car (Padé delay) vs FD", err, 2e-7,
              "finite differences of rl.random_response")  # fmt: skip
    assert s.routes["body.a"] == "linear"  # a geometry parameter: the wheels move


def test_pem_and_weighted_against_finite_differences(qc, hc, agreement):
    for model, outs, params in (
        (qc, ["body_acc", "sws", "dtl"], QC_PARAMS),
        (hc, ["body_acc_front", "body_acc_cg", "sws_front"], HC_PARAMS),
    ):
        s = rl.sensitivity(model, ROAD, speed=SPEED, outputs=outs, parameters=params,
                           method="pem", f=F)  # fmt: skip
        ref = rl.random_response(model, ROAD, speed=SPEED, f=F, outputs=outs)
        for o in outs:
            assert s.rms[o] == pytest.approx(ref.rms[o], rel=1e-12)
        for o in s.weighted_rms:
            assert s.weighted_rms[o] == pytest.approx(ref.weighted_rms[o], rel=1e-12)
        assert set(s.weighted_rms) == {o for o in outs if "acc" in o}
        # achieved 5e-10
        err = _check(s, model, params, outs, method="pem", rtol=3e-9)
        wout = list(s.weighted_rms)
        err_w = _check(s, model, params, wout, method="pem", weighted=True, rtol=3e-9)
        agreement(f"sensitivity/pem: {model.name} RMS and a_w vs FD", max(err, err_w), 3e-9,
                  "finite differences of rl.random_response")  # fmt: skip


def quarter_car_white_velocity(ms, mu, ks, cs, kt, g0):
    """Variances of body acceleration and suspension deflection of the 2-DOF quarter car
    (no tyre damping) under white road velocity of one-sided PSD ``g0`` (m²/s² per Hz).

    With ``Δ(s) = ms mu s⁴ + cs (ms+mu) s³ + (ks (ms+mu) + kt ms) s² + kt cs s + kt ks``, the
    responses to the road velocity ``ṙ`` are ``z̈s/ṙ = kt (cs s² + ks s)/Δ`` and
    ``(zs − zu)/ṙ = −kt ms s/Δ``. The variance ``σ² = (g0/2)·(1/2π)∫|H(iω)|² dω`` of a
    fourth-order rational ``H`` is the Hurwitz-determinant integral ``I4`` (James, Nichols &
    Phillips 1947); evaluated for these numerators it gives (Gobbi & Mastinu 2001, J. Sound
    Vib. 245(3), eqs. for σ²_z̈ and σ²_Δz)

        σ²(z̈s) = g0/(4 ms²)·((ms + mu) ks²/cs + kt cs),     σ²(zs − zu) = g0 (ms + mu)/(4 cs).

    Returns the two RMS values and their gradients in (ms, mu, ks, cs, kt).
    """
    acc2 = g0 / (4 * ms**2) * ((ms + mu) * ks**2 / cs + kt * cs)
    sws2 = g0 * (ms + mu) / (4 * cs)
    d_acc2 = {
        "ms": -2 * acc2 / ms + g0 / (4 * ms**2) * ks**2 / cs,
        "mu": g0 / (4 * ms**2) * ks**2 / cs,
        "ks": g0 / (4 * ms**2) * 2 * (ms + mu) * ks / cs,
        "cs": g0 / (4 * ms**2) * (kt - (ms + mu) * ks**2 / cs**2),
        "kt": g0 / (4 * ms**2) * cs,
    }
    d_sws2 = {"ms": g0 / (4 * cs), "mu": g0 / (4 * cs), "ks": 0.0,
              "cs": -sws2 / cs, "kt": 0.0}  # fmt: skip
    acc, sws = np.sqrt(acc2), np.sqrt(sws2)
    return (acc, {k: v / (2 * acc) for k, v in d_acc2.items()},
            sws, {k: v / (2 * sws) for k, v in d_sws2.items()})  # fmt: skip


WHITE_PATHS = {"ms": "body.mass", "mu": "wheel.mass", "ks": "suspension.k1",
               "cs": "suspension_damper.c1", "kt": "tyre.k"}  # fmt: skip


@pytest.mark.parametrize("method", ["lyapunov", "pem"])
def test_white_velocity_closed_forms(qc, method, agreement):
    car = qc.replace({"tyre.c": 0.0})
    gd, n0 = 2.56e-4, 0.1
    g0 = 4 * np.pi**2 * gd * n0**2 * SPEED
    if method == "lyapunov":
        road, f = filtered_iso8608(gd, n_cut=1e-7), None  # road velocity white to 1e-10
    else:
        road = rl.road.iso8608(gd_n0=gd, n_min=1e-9, n_max=1e6)
        f = np.concatenate([[0.0], np.geomspace(1e-4, 1e5, 40000)])
    s = rl.sensitivity(car, road, speed=SPEED, outputs=["body_acc", "sws"],
                       parameters=list(WHITE_PATHS.values()), method=method, f=f)  # fmt: skip
    vals = {k: car.get(p) for k, p in WHITE_PATHS.items()}
    acc, dacc, sws, dsws = quarter_car_white_velocity(**vals, g0=g0)
    # achieved: Lyapunov 5e-11 (the roll-off at 1e-7 cycles/m), PEM 2e-8 (the trapezoidal
    # integral on the geometric grid)
    tol = 3e-10 if method == "lyapunov" else 2e-7
    assert s.rms["body_acc"] == pytest.approx(acc, rel=tol)
    assert s.rms["sws"] == pytest.approx(sws, rel=tol)
    worst = 0.0
    for k, p in WHITE_PATHS.items():
        for out, rms, ref in (("body_acc", acc, dacc[k]), ("sws", sws, dsws[k])):
            scale = max(abs(ref), rms / vals[k])  # ks and kt do not move σ(sws) at all
            err = abs(s.gradient[out][p] - ref) / scale
            worst = max(worst, err)
            assert err <= tol, (out, p, s.gradient[out][p], ref)
    agreement(f"sensitivity/{method}: quarter car white velocity gradients", worst, tol,
              "closed form (Gobbi & Mastinu 2001)")  # fmt: skip


def test_matrix_derivatives_chain_rule_equals_reassembly(qc, hc):
    """The element and mass chain rules against central differences of the re-linearized
    model (the generic route)."""
    for model, outs, params in (
        (qc, ["body_acc", "sws", "dtl"], QC_PARAMS + ["tyre.c"]),
        (hc, ["body_acc_front", "pitch_acc", "dtl_rear"], HC_PARAMS),
    ):
        sd = SystemDerivatives(model, SPEED, outs)
        for p in params:
            v = model.get(p)
            dA, dB, dCy, dDy, _, h, route = sd.derivative(p, v)
            plus, minus = sd.at({p: v + h}), sd.at({p: v - h})
            for got, name in ((dA, "A"), (dB, "B"), (dCy, "Cy"), (dDy, "Dy")):
                ref = (getattr(plus, name) - getattr(minus, name)) / (2 * h)
                scale = max(np.abs(ref).max(), np.abs(got).max(), 1e-300)
                # achieved 2e-10 (the reassembled difference's rounding)
                assert np.abs(got - ref).max() <= 2e-9 * scale, (p, name, route)


def test_nonlinear_model_reassembles(agreement):
    """A polynomial spring: the tangent moves with the equilibrium (the mass changes the static
    deflection, so the tangent stiffness), which only the re-assembled route sees."""
    car = rl.preset("elantra-quarter-car-nl-spring")
    s = rl.sensitivity(car, ROAD, speed=SPEED, outputs=["body_acc", "sws"],
                       parameters=["body.mass", "suspension.k1"])  # fmt: skip
    assert set(s.routes.values()) == {"assemble"}
    err = _check(
        s, car, ["body.mass", "suspension.k1"], ["body_acc", "sws"], method="lyapunov", rtol=1e-8
    )  # achieved 2e-9
    agreement("sensitivity: nonlinear quarter car (re-assembled) vs FD", err, 1e-8,
              "finite differences of rl.random_response")  # fmt: skip


def test_one_adjoint_solve_per_output(qc, monkeypatch):
    """Lyapunov: one Schur decomposition, the covariance, then one adjoint per output (each a
    triangular Sylvester solve and its refinement steps): the same number of solves for any
    number of parameters."""
    from scipy.linalg import lapack

    import ridelab.optimization._adjoint as adj

    calls = []
    dtrsyl = lapack.dtrsyl

    def counting(*args, **kw):
        calls.append(kw.get("trana"))
        return dtrsyl(*args, **kw)

    monkeypatch.setattr(lapack, "dtrsyl", counting)
    counts = []
    for params in (QC_PARAMS[:1], QC_PARAMS):
        calls.clear()
        rl.sensitivity(qc, ROAD, speed=SPEED, outputs=["body_acc", "sws"], parameters=params)
        counts.append(len(calls))
        assert 1 <= calls.count("N") <= 1 + adj.REFINE_STEPS  # the covariance
    assert counts[0] == counts[1] <= (1 + 2) * (1 + adj.REFINE_STEPS)


def test_weighted_quadrature_is_the_comfort_rule():
    rng = np.random.default_rng(3)
    for f in (F, np.geomspace(0.1, 100.0, 700), np.linspace(0.7, 50.0, 301)):
        G = rng.random((f.size, 3))
        q = quadrature_weights(f, rl.comfort.weighting("Wk").magnitude, (0.5, 80.0))
        ref = weighted_rms_from_psd(f, G, "Wk") ** 2
        np.testing.assert_allclose(q @ G, ref, rtol=1e-13)
        np.testing.assert_allclose(quadrature_weights(f) @ G, np.trapezoid(G, f, axis=0),
                                   rtol=1e-13)  # fmt: skip


def test_result_protocol(qc):
    import matplotlib.pyplot as plt

    s = rl.sensitivity(qc, ROAD, speed=SPEED, outputs=["body_acc", "sws"],
                       parameters=QC_PARAMS[:3], method="pem", f=F)  # fmt: skip
    df = s.to_dataframe()
    assert len(df) == (2 + 1) * 3  # rms of two outputs, a_w of one, three parameters
    row = df[(df.metric == "rms") & (df.output == "sws") & (df.parameter == "body.mass")]
    assert row["gradient_unit"].item() == "m/(kg)"
    assert row["gradient"].item() == s.gradient["sws"]["body.mass"]
    ds = s.to_xarray()
    assert (
        ds["gradient"].sel(output="body_acc", parameter="suspension.k1").item()
        == (s.gradient["body_acc"]["suspension.k1"])
    )
    assert "weighted_gradient" in ds
    json.dumps(s.summary())
    el = s.elasticity("body_acc", "suspension.k1")
    assert el == pytest.approx(qc.get("suspension.k1") * s.gradient["body_acc"]["suspension.k1"]
                               / s.rms["body_acc"])  # fmt: skip
    fig = s.plot()
    assert "kg" in " ".join(t.get_text() for t in fig.axes[0].get_yticklabels())
    plt.close(fig)
    with pytest.raises(TypeError):
        s.rms["body_acc"] = 1.0  # type: ignore[index]


def test_bad_input(qc, hc):
    kw = dict(speed=SPEED, outputs=["body_acc"], parameters=["suspension.k1"])
    with pytest.raises(UnknownOutputError, match="no_such_output"):
        rl.sensitivity(qc, ROAD, **{**kw, "outputs": ["no_such_output"]})
    with pytest.raises(UnknownParameterError, match="suspension.k9"):
        rl.sensitivity(qc, ROAD, **{**kw, "parameters": ["suspension.k9"]})
    with pytest.raises(ParameterTypeError, match="tyre.lift_off"):
        rl.sensitivity(qc, ROAD, **{**kw, "parameters": ["tyre.lift_off"]})
    with pytest.raises(ParameterTypeError, match="front_suspension.D"):
        rl.sensitivity(hc, ROAD, speed=SPEED, outputs=["sws_front"],
                       parameters=["front_suspension.D"])  # fmt: skip
    with pytest.raises(ParameterError, match="method"):
        rl.sensitivity(qc, ROAD, **kw, method="monte-carlo")
    with pytest.raises(ParameterError, match="f"):
        rl.sensitivity(qc, ROAD, **kw, method="pem")
    with pytest.raises(ParameterError, match="white noise"):
        rl.sensitivity(qc, ROAD, **{**kw, "outputs": ["wheel_acc"]})
    with pytest.raises(ParameterError, match="twice"):
        rl.sensitivity(qc, ROAD, **{**kw, "parameters": ["suspension.k1", "suspension.k1"]})


def test_public_names():
    from ridelab.optimization import optimize, sensitivity

    assert rl.sensitivity is sensitivity and rl.sensitivity is rl.optimization.sensitivity
    assert rl.optimize is optimize and callable(rl.optimize)
    assert {"optimize", "sensitivity", "optimization"} <= set(dir(rl))


def test_control_gain_against_finite_differences(qc, agreement):
    """A control gain: the groundhook gain of a semi-active damper between body and wheel
    (about rest its linear damping is ``clip(c_ground, c_min, c_max)``). And the Bouc-Wen α of
    the seed 000 springs, which the tangent about rest does not see (``k·(α + (1 − α)·A)`` with
    ``A = 1``): its gradient is exactly 0 here, as the finite difference says (α acts through
    the equivalent linearization, which this sensitivity does not differentiate)."""
    import dataclasses

    from ridelab.model import SemiActiveDamper, at

    sa = SemiActiveDamper(name="semi_active", top=at("body"), bottom=at("wheel"), c_min=100.0,
                          c_max=4000.0, c_sky=1000.0, c_ground=600.0)  # fmt: skip
    car = dataclasses.replace(qc, name="elantra-semi-active", elements=(*qc.elements, sa))
    gains = ["semi_active.c_ground", "suspension_damper.c1"]
    s = rl.sensitivity(car, ROAD, speed=SPEED, outputs=["body_acc", "sws"], parameters=gains)
    # achieved 1e-10
    worst = _check(s, car, gains, ["body_acc", "sws"], method="lyapunov", rtol=1e-9)
    assert abs(s.elasticity("body_acc", "semi_active.c_ground")) > 1e-2  # not 0 against 0
    agreement("sensitivity: control gain vs FD", worst, 1e-9,
              "finite differences of rl.random_response")  # fmt: skip
    hc8 = rl.preset("seed000-calibrated-half-car", alpha=0.8)
    p = "front_suspension.alpha"
    s = rl.sensitivity(hc8, ROAD, speed=SPEED, outputs=["body_acc_front"], parameters=[p])
    fd = fd_gradient(hc8, p, ["body_acc_front"], method="lyapunov")[0]
    assert s.gradient["body_acc_front"][p] == 0.0
    assert abs(fd) <= 1e-10 * s.rms["body_acc_front"]


def test_lyapunov_full_car_two_tracks(agreement):
    """Two tracks, each with its wheelbase delay (112 augmented states): the adjoint needs its
    Lyapunov solves refined (a single solve left 5e-7 in the gradients)."""
    car = rl.preset("granada-full-car")
    outs = ["body_acc_fl", "roll_acc", "sws_rr"]
    pars = ["suspension_fl.k", "body.roll_inertia", "body.track_front"]
    s = rl.sensitivity(car, ROAD, speed=SPEED, outputs=outs, parameters=pars, options=HC_OPTIONS)
    # achieved 1.6e-8
    err = _check(s, car, pars, outs, method="lyapunov", options=HC_OPTIONS, rtol=1e-7)
    agreement("sensitivity/lyapunov: full car vs FD", err, 1e-7,
              "finite differences of rl.random_response")  # fmt: skip


def test_control_gains_against_finite_differences(agreement):
    """Issue 22: the gradient with respect to a control gain. A PID actuator between the body
    and the inertial frame (kd: an active skyhook; kp: a spring to the sky) on a quarter car;
    its gains enter the tangent (ks = kp, cs = kd, the integral state through ki) like any
    element parameter."""
    from ridelab.model import (
        LinearSpringDamper,
        PIDActuator,
        PointMass,
        Port,
        RoadInput,
        Tyre,
        VehicleModel,
        at,
        road,
    )
    from ridelab.model.builders import quarter_car_outputs

    car = VehicleModel(
        name="skyhook-qc",
        bodies=(PointMass(name="body", mass=250.0), PointMass(name="wheel", mass=35.0)),
        elements=(
            LinearSpringDamper(name="suspension", top=at("body"), bottom=at("wheel"),
                               k=16000.0, c=500.0),
            PIDActuator(name="actuator", top=at("body"), bottom=Port(()), kp=800.0, ki=50.0,
                        kd=2500.0),
            Tyre(name="tyre", top=at("wheel"), bottom=road("road"), k=160000.0, c=50.0),
        ),
        road_inputs=(RoadInput("road"),),
        outputs=quarter_car_outputs(),
    )  # fmt: skip
    outs = ["body_acc", "sws", "body_disp"]  # dtl: white road velocity through the tyre c
    params = ["actuator.kd", "actuator.kp", "actuator.ki"]
    s = rl.sensitivity(car, ROAD, speed=SPEED, outputs=outs, parameters=params)
    # achieved 2.5e-10 (kd) and 3.4e-9 (kp): the difference's own error
    err = _check(s, car, params, outs, method="lyapunov", rtol=1e-8)
    agreement("sensitivity/lyapunov: PID gains vs FD", err, 1e-8,
              "finite differences of rl.random_response")  # fmt: skip
    # more skyhook damping lowers the body acceleration
    assert s.gradient["body_acc"]["actuator.kd"] < 0
