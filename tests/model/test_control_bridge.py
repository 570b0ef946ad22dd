"""The python-control / scipy.signal bridge of a LinearSystem (ridelab.model.bridge).

Oracles: ridelab's own batched FRF (``spectral.linear.frf_matrices``, which solves the
unfolded ``[r; ṙ]`` form), the closed-form 2-DOF quarter-car FRF, python-control's and
scipy.signal's own frequency-response evaluations, ``numpy.linalg.eigvals`` and the exact delay
``exp(−iωτ)``.
"""

from __future__ import annotations

import math
import sys
import warnings

import numpy as np
import pytest
import scipy.signal as ss

import ridelab as rl
from ridelab.errors import ParameterError
from ridelab.model import bridge
from ridelab.spectral.linear import frf_matrices

control = pytest.importorskip("control")

SPEED = 20.0  # m/s
F = np.logspace(-1, 2, 400)  # Hz, 0.1 … 100
W = 2 * np.pi * F

# measured on this code: max |ΔH| / max_j |H[f, o, j]| over f and outputs (per frequency, per
# output row) — python-control vs ridelab: 8.4e-12 (quarter car), 2.9e-11 (half car)
RTOL_CONTROL = 1e-10
# scipy.signal.freqresp goes through ss2tf/tf2zpk (polynomial coefficients; scipy warns
# "BadCoefficients"): 1.1e-11 (quarter car), 2.9e-8 (half car, 8 states)
RTOL_SCIPY = {"elantra-quarter-car": 1e-10, "ford-granada-half-car": 2e-7}
# both presets have damped tyres, so the ṙ folding is not trivial
PRESETS = ["elantra-quarter-car", "ford-granada-half-car"]


def _linear(name: str):
    return rl.assemble(rl.preset(name), speed=SPEED).linear()


def _control_frf(G, w: np.ndarray) -> np.ndarray:
    """python-control's H[f, output, input]."""
    H = np.asarray(G(1j * w))
    return np.moveaxis(H.reshape(G.noutputs, G.ninputs, len(w)), -1, 0)


def _row_error(H: np.ndarray, H_ref: np.ndarray) -> float:
    """max over (f, output) of max_j |ΔH| / max_j |H_ref| (relative error of each FRF row)."""
    scale = np.abs(H_ref).max(axis=2, keepdims=True)
    assert np.all(scale > 0)
    return float((np.abs(H - H_ref) / scale).max())


@pytest.mark.parametrize("name", PRESETS)
def test_control_frf_equals_ridelab_frf(name):
    lin = _linear(name)
    G = lin.to_control()
    outputs = tuple(G.output_labels)
    H_ref = frf_matrices(lin, F, outputs)
    err = _row_error(_control_frf(G, W), H_ref)
    assert err < RTOL_CONTROL, err


@pytest.mark.parametrize("name", PRESETS)
def test_scipy_lti_frf_equals_ridelab_frf(name):
    lin = _linear(name)
    G, L = lin.to_control(), lin.to_lti()
    for a, b in zip((L.A, L.B, L.C, L.D), (G.A, G.B, G.C, G.D), strict=True):
        np.testing.assert_array_equal(a, b)  # the same realization
    H_ref = frf_matrices(lin, F, tuple(G.output_labels))
    H = np.empty_like(H_ref)
    with warnings.catch_warnings():  # scipy's BadCoefficients of the ss -> tf conversion
        warnings.simplefilter("ignore")
        for i in range(L.B.shape[1]):
            for o in range(L.C.shape[0]):
                siso = ss.StateSpace(L.A, L.B[:, [i]], L.C[[o]], L.D[[o]][:, [i]])
                H[:, o, i] = ss.freqresp(siso, W)[1]
    err = _row_error(H, H_ref)
    assert err < RTOL_SCIPY[name], err


def test_quarter_car_matches_the_closed_form():
    """2-DOF quarter car with a damped tyre, from the preset's parameters (no ridelab FRF)."""
    model = rl.preset("elantra-quarter-car")
    el = {e.name: e for e in model.elements}
    mb, mw = (b.mass for b in model.bodies)
    S = el["suspension"].k1 + 1j * W * el["suspension_damper"].c1
    T = el["tyre"].k + 1j * W * el["tyre"].c
    det = (-(W**2) * mb + S) * (-(W**2) * mw + S + T) - S**2
    zb, zw = S * T / det, (-(W**2) * mb + S) * T / det
    closed = {"body_disp": zb, "wheel_disp": zw, "sws": zb - zw, "body_acc": -(W**2) * zb}
    G = _linear("elantra-quarter-car").to_control(outputs=list(closed))
    H = _control_frf(G, W)[:, :, 0]
    for k, name in enumerate(closed):
        rel = np.abs(H[:, k] - closed[name]) / np.abs(closed[name])
        assert rel.max() < 3e-11, (name, rel.max())  # measured 1.2e-14 … 4.5e-12
    # the static gains of the folded system: body and wheel follow the road, no deflection
    dc = G.D - G.C @ np.linalg.solve(G.A, G.B)
    np.testing.assert_allclose(dc[:, 0], [1.0, 1.0, 0.0, 0.0], atol=1e-10)


@pytest.mark.parametrize("name", PRESETS)
def test_names_and_poles(name):
    lin = _linear(name)
    G = lin.to_control(outputs=["body_acc_front", "sws_rear"] if "half" in name else None)
    assert tuple(G.state_labels) == lin.x_names
    assert tuple(G.input_labels) == bridge.road_input_names(lin)
    expected_inputs = ("road",) if "quarter" in name else ("road_front", "road_rear")
    assert tuple(G.input_labels) == expected_inputs
    if "half" in name:
        assert G.output_labels == ["body_acc_front", "sws_rear"]
    else:  # the default: every output without road-rate feedthrough, in model order
        assert G.output_labels == ["body_acc", "body_disp", "wheel_disp", "sws"]
    A, _ = lin.state_space()
    lam = np.sort_complex(np.linalg.eigvals(A))
    poles = np.sort_complex(control.poles(G))
    np.testing.assert_allclose(poles, lam, rtol=1e-12)


def _pade_error_bound(m: int, x: np.ndarray) -> np.ndarray:
    """Leading term of |exp(−ix) − R_mm(ix)| for the [m/m] Padé approximant (an all-pass
    with phase error (m!)² / ((2m)! (2m+1)!) · x^(2m+1) at small x)."""
    c = math.factorial(m) ** 2 / (math.factorial(2 * m) * math.factorial(2 * m + 1))
    return c * x ** (2 * m + 1)


@pytest.mark.parametrize("order", [4, 6])
def test_pade_half_car_matches_the_exact_delay(order):
    lin = _linear("ford-granada-half-car")
    tau = float(lin.assembled.delays[1])  # s, wheelbase / speed
    outputs = bridge.proper_outputs(lin)
    G = lin.to_control(delay="pade", pade_order=order)
    assert G.input_labels == ["road"]
    assert G.nstates == len(lin.x_names) + order
    assert tuple(G.state_labels[-order:]) == tuple(f"delay.rear.x{k}" for k in range(order))
    # low frequency: ωτ ≤ m/2, where the leading term bounds the Padé error
    x = np.linspace(0.02, order / 2, 300)
    w = x / tau
    H = frf_matrices(lin, w / (2 * np.pi), outputs)
    exact = H[:, :, 0] + H[:, :, 1] * np.exp(-1j * w * tau)[:, None]
    err = np.abs(_control_frf(G, w)[:, :, 0] - exact)
    bound = np.abs(H[:, :, 1]) * _pade_error_bound(order, x)[:, None]
    floor = 1e-10 * np.abs(exact).max(axis=0)  # rounding
    # measured: err / bound ≤ 1.0 (it approaches 1 as ωτ → 0); tolerance 3x
    assert np.all(err <= 3 * bound + floor), (err / (bound + floor)).max()
    # and the test sees the Padé error itself, not rounding: at ωτ = m/2 it is ≥ 0.5 bound
    assert np.all(err[-1] >= 0.5 * bound[-1])


def test_pade_full_car_has_one_input_per_track():
    lin = rl.assemble(rl.preset("granada-full-car"), speed=SPEED).linear()
    order = 6
    G = lin.to_control(outputs=["body_acc_cg", "roll_acc", "sws_fl", "sws_rr"], delay="pade",
                       pade_order=order)  # fmt: skip
    assert G.input_labels == ["road_left", "road_right"]
    assert G.nstates == len(lin.x_names) + 2 * order  # the two rear wheels are delayed
    wheels = lin.assembled.road_names  # fl, fr, rl, rr
    tau = float(lin.assembled.delays[wheels.index("rl")])
    x = np.linspace(0.02, 2.0, 100)
    w = x / tau
    H = frf_matrices(lin, w / (2 * np.pi), tuple(G.output_labels))
    d = np.exp(-1j * w * tau)[:, None]
    exact = np.stack(
        [H[:, :, wheels.index("fl")] + H[:, :, wheels.index("rl")] * d,
         H[:, :, wheels.index("fr")] + H[:, :, wheels.index("rr")] * d],
        axis=2,
    )  # fmt: skip
    err = np.abs(_control_frf(G, w) - exact)
    scale = np.abs(exact).max(axis=(0, 2))[None, :, None]  # per output
    # Padé [6/6] at ωτ ≤ 2: (6!)²/(12!·13!)·2¹³ ≈ 1.4e-9 of |H_rear|; measured 1.5e-9 of the
    # output's largest |H|
    assert (err / scale).max() < 1e-8, (err / scale).max()


def test_pade_order_one_and_standstill():
    lin = _linear("ford-granada-half-car")
    G1 = lin.to_control(outputs=["pitch_acc"], delay="pade", pade_order=1)
    assert G1.nstates == len(lin.x_names) + 1
    # at standstill the delays vanish: the track input drives both wheels directly
    lin0 = rl.assemble(rl.preset("ford-granada-half-car"), speed=0.0).linear()
    G0 = lin0.to_control(outputs=["pitch_acc", "sws_front"], delay="pade")
    Gw = lin0.to_control(outputs=["pitch_acc", "sws_front"])
    assert G0.nstates == len(lin0.x_names)
    np.testing.assert_allclose(G0.B, Gw.B.sum(axis=1, keepdims=True), rtol=0, atol=0)


def test_lti_with_delay_equals_control_with_delay():
    lin = _linear("ford-granada-half-car")
    G = lin.to_control(outputs=["body_acc_cg"], delay="pade", pade_order=3)
    L = lin.to_lti(outputs=["body_acc_cg"], delay="pade", pade_order=3)
    for a, b in zip((L.A, L.B, L.C, L.D), (G.A, G.B, G.C, G.D), strict=True):
        np.testing.assert_array_equal(a, b)


def test_an_output_reading_the_road_rate_is_refused_by_name():
    lin = _linear("elantra-quarter-car")  # damped tyre: dtl reads ṙ
    with pytest.raises(ParameterError, match=r"outputs = .*dtl.*road rate"):
        lin.to_control(outputs=["sws", "dtl"])
    with pytest.raises(ParameterError, match="dtl"):
        lin.to_lti(outputs=["dtl"])
    # without tyre damping the dynamic tyre load is proper and allowed
    stiff = rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})
    G = rl.assemble(stiff, speed=SPEED).linear().to_control(outputs=["dtl"])
    assert G.output_labels == ["dtl"]


def test_bad_arguments_raise_ridelab_errors():
    lin = _linear("elantra-quarter-car")
    with pytest.raises(ParameterError, match="inputs"):
        lin.to_control(inputs="wheels")
    with pytest.raises(ParameterError, match="delay"):
        lin.to_control(delay="exact")
    with pytest.raises(ParameterError, match="pade_order"):
        lin.to_control(delay="pade", pade_order=0)
    with pytest.raises(ParameterError, match="road_input"):
        lin.to_lti(road_input="velocity")
    with pytest.raises(KeyError, match="nope"):  # UnknownOutputError names the outputs
        lin.to_control(outputs=["nope"])
    with pytest.raises(ParameterError, match="no actuator"):
        lin.to_control(inputs="actuators")
    assert lin.to_control(inputs="all").ninputs == 1  # all the inputs it has: the road


def test_missing_python_control_names_the_extra(monkeypatch):
    lin = _linear("elantra-quarter-car")
    monkeypatch.setitem(sys.modules, "control", None)  # import control -> ImportError
    with pytest.raises(bridge.MissingDependencyError, match=r"ridelab\[control\]"):
        lin.to_control()
    lin.to_lti()  # scipy only: still works without python-control


@pytest.mark.parametrize("name", PRESETS)
def test_road_rate_input_gives_every_output(name):
    """From the road rate every output is proper, the tyre forces included: H_rate = H/(iω)."""
    lin = _linear(name)
    G = lin.to_control(road_input="rate")
    outputs = lin.assembled.outputs(None)
    assert tuple(G.output_labels) == outputs  # dtl, tyre_force … included
    wheels = lin.assembled.road_names
    assert tuple(G.state_labels) == (*lin.x_names, *(f"road.{w}" for w in wheels))
    expected = ("road_rate",) if "quarter" in name else ("road_rate_front", "road_rate_rear")
    assert tuple(G.input_labels) == expected
    H_ref = frf_matrices(lin, F, outputs) / (1j * W)[:, None, None]
    err = _row_error(_control_frf(G, W), H_ref)
    assert err < RTOL_CONTROL, err  # measured 8.8e-12 (quarter car), 1.8e-11 (half car)
    lam = np.concatenate([np.linalg.eigvals(lin.state_space()[0]), np.zeros(len(wheels))])
    np.testing.assert_allclose(np.sort_complex(control.poles(G)), np.sort_complex(lam),
                               rtol=1e-12, atol=1e-12)  # fmt: skip


def test_road_rate_input_with_pade_delay():
    lin = _linear("ford-granada-half-car")
    tau = float(lin.assembled.delays[1])
    G = lin.to_control(outputs=["dtl_front", "dtl_rear"], delay="pade", road_input="rate")
    assert G.input_labels == ["road_rate"]
    x = np.linspace(0.02, 3.0, 200)  # ωτ
    w = x / tau
    H = frf_matrices(lin, w / (2 * np.pi), ("dtl_front", "dtl_rear")) / (1j * w)[:, None, None]
    exact = H[:, :, 0] + H[:, :, 1] * np.exp(-1j * w * tau)[:, None]
    err = np.abs(_control_frf(G, w)[:, :, 0] - exact)
    bound = np.abs(H[:, :, 1]) * _pade_error_bound(6, x)[:, None]
    floor = 1e-10 * np.abs(exact).max(axis=0)
    assert np.all(err <= 3 * bound + floor), (err / (bound + floor)).max()


def test_actuator_channels_equal_the_quarter_car_closed_form():
    """From the actuator force (pushing the body up, the wheel down): the body and wheel
    displacements Z⁻¹·[1, −1]·F with Z = M s² + C s + K written from the preset's
    parameters, the body acceleration s²·x_b (with its feedthrough 1/ms), the dynamic tyre
    load −(kt + ct·s)·x_w (positive = more load: the tyre compressed)."""
    car = rl.preset("elantra-quarter-car").with_actuator("actuator", across="suspension")
    lin = rl.assemble(car, speed=20.0).linear()
    G = lin.to_control(inputs="actuators", outputs=["body_disp", "wheel_disp", "body_acc", "dtl"])
    assert G.input_labels == ["actuator"]
    ms, mu = car.get("body.mass"), car.get("wheel.mass")
    ks, cs = car.get("suspension.k1"), car.get("suspension_damper.c1")
    kt, ct = car.get("tyre.k"), car.get("tyre.c")
    M = np.diag([ms, mu])
    C = np.array([[cs, -cs], [-cs, cs + ct]])
    K = np.array([[ks, -ks], [-ks, ks + kt]])
    f = np.geomspace(0.1, 100.0, 200)
    H = G(2j * np.pi * f, squeeze=False)  # (n_out, n_in, n_f)
    for i, fi in enumerate(f):
        s_ = 2j * np.pi * fi
        x = np.linalg.solve(M * s_**2 + C * s_ + K, [1.0, -1.0])
        ref = [x[0], x[1], s_**2 * x[0], -(kt + ct * s_) * x[1]]  # dtl: more load +
        np.testing.assert_allclose(H[:, 0, i], ref, rtol=1e-10)
    # "all": the road inputs, then the actuator, whose columns are the same system's
    both = lin.to_control(inputs="all", outputs=["body_disp", "body_acc"])
    assert both.input_labels == ["road", "actuator"]
    act = lin.to_control(inputs="actuators", outputs=["body_disp", "body_acc"])
    w = 2j * np.pi * f
    np.testing.assert_allclose(
        both(w, squeeze=False)[:, 1], act(w, squeeze=False)[:, 0], rtol=1e-12
    )


def test_all_inputs_with_pade_delay_keep_the_actuators():
    car = rl.preset("seed000-calibrated-half-car").with_actuator(
        "front_act", across="front_suspension"
    )
    lin = rl.assemble(car, speed=20.0).linear()
    G = lin.to_control(inputs="all", outputs=["body_acc_front"], delay="pade")
    assert G.input_labels == ["road", "front_act"]
    act = lin.to_control(inputs="actuators", outputs=["body_acc_front"])
    w = 2j * np.pi * np.geomspace(0.1, 50.0, 50)
    np.testing.assert_allclose(G(w, squeeze=False)[0, 1], act(w, squeeze=False)[0, 0], rtol=1e-10)
    with pytest.raises(ParameterError, match="delay"):
        lin.to_control(inputs="actuators", delay="pade")
