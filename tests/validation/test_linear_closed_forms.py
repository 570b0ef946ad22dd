"""Modes and FRFs against closed forms and seed 002's published natural frequencies."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from _agreement import record_agreement
from ridelab.errors import ParameterError, UnknownOutputError


def test_seed002_natural_frequencies_of_the_linear_part():
    # seed 002: 4.0132 Hz and 25.2471 Hz (M = diag(m2, m1), K from ks1 and kH1 only)
    m = rl.modes(rl.preset("bifurcation-quarter-car"), about="origin")
    assert m.about == "origin"
    np.testing.assert_allclose(m.frequencies_hz, [4.0132, 25.2471], atol=5e-5)
    record_agreement(
        "seed 002 natural frequencies",
        max(abs(m.frequencies_hz - [4.0132, 25.2471])),
        5e-5,
        "seed 002's printed 4.0132 / 25.2471 Hz",
        metric="max abs. difference, Hz",
    )


def test_seed002_frequencies_about_gravity_equilibrium_with_cubic_terms():
    car = rl.preset("bifurcation-quarter-car")
    m = rl.modes(car)
    assert m.about == "equilibrium"
    # independent: tangent stiffness k1 + 3 k3 δ² at the static deflections δ = −W/k (first order)
    g, m2, m1 = 9.81, 250.0, 40.0
    from scipy.optimize import brentq

    ds = brentq(lambda d: 2e5 * d - 3e5 * d**3 + m2 * g, -0.1, 0.0)
    dt = brentq(lambda d: 8e5 * d + 1.6e5 * d**3 + (m1 + m2) * g, -0.1, 0.0)
    ks, kt = 2e5 - 9e5 * ds**2, 8e5 + 4.8e5 * dt**2
    K = np.array([[ks, -ks], [-ks, ks + kt]])
    w2 = np.linalg.eigvals(np.linalg.solve(np.diag([m2, m1]), K))
    np.testing.assert_allclose(m.frequencies_hz, np.sort(np.sqrt(w2)) / (2 * np.pi), rtol=1e-9)
    np.testing.assert_allclose(m.frequencies_hz, [4.0121, 25.2454], atol=1e-4)
    # negative linear damping: both modes self-excited in the linear part
    assert np.all(m.damping_ratios < 0)


def test_damped_modes_of_sdof_like_quarter_car():
    car = rl.preset("elantra-quarter-car")
    m = rl.modes(car)
    # independent: eigenvalues of the first-order system built by hand
    ms, mu, ks, cs, kt, ct = 214.65, 21.46, 12394.0, 1385.4, 123940.0, 138.54
    M = np.diag([ms, mu])
    K = np.array([[ks, -ks], [-ks, ks + kt]])
    C = np.array([[cs, -cs], [-cs, cs + ct]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    np.testing.assert_allclose(m.damped_frequencies_hz, lam.imag / (2 * np.pi), rtol=1e-10)
    np.testing.assert_allclose(m.damping_ratios, -lam.real / np.abs(lam), rtol=1e-10)
    record_agreement(
        "quarter-car damped modes",
        max(abs(m.damping_ratios / (-lam.real / abs(lam)) - 1)),
        1e-10,
        "eigenvalues of hand-built matrices",
    )


def test_quarter_car_body_acceleration_transmissibility_closed_form():
    car = rl.preset("elantra-quarter-car")
    f = np.linspace(0.05, 60.0, 997)
    res = rl.frequency_response(car, f, ["body_acc", "sws", "dtl"])
    ms, mu, ks, cs, kt, ct = 214.65, 21.46, 12394.0, 1385.4, 123940.0, 138.54
    w = 2 * np.pi * f
    zs, zt = ks + 1j * w * cs, kt + 1j * w * ct
    xu = zt / (-(w**2) * mu + zt + zs - zs**2 / (zs - w**2 * ms))
    xs = zs * xu / (zs - w**2 * ms)
    np.testing.assert_allclose(res["body_acc"][:, 0], -(w**2) * xs, rtol=1e-10)
    record_agreement(
        "quarter-car body-acceleration FRF",
        max(abs(res["body_acc"][:, 0] / (-(w**2) * xs) - 1)),
        1e-10,
        "2-DOF closed form",
    )
    np.testing.assert_allclose(res["sws"][:, 0], xs - xu, rtol=1e-10)
    np.testing.assert_allclose(res["dtl"][:, 0], -zt * (xu - 1.0), rtol=1e-10)
    assert res.H.shape == (f.size, 3, 1)


def test_half_car_frf_satisfies_equations_of_motion():
    car = rl.preset("seed000-calibrated-half-car")
    f = np.array([0.5, 1.0, 3.0, 10.0])
    res = rl.frequency_response(car, f, ["body_acc_cg", "pitch_acc", "sws_front", "sws_rear"])
    # independent check: with only the front input, build the 4-DOF dynamic stiffness by hand
    ms, I, a, b = 694.3, 1243.0, 1.256, 1.517
    kf, kr, cf, cr, ktf, ktr = 16550.0, 21130.0, 1533.0, 1507.0, 190100.0, 198400.0
    muf, mur = 40.21, 40.4
    for i, fi in enumerate(f):
        w = 2 * np.pi * fi
        zf, zr = kf + 1j * w * cf, kr + 1j * w * cr
        D = np.array(
            [
                [zf + zr, -a * zf + b * zr, -zf, -zr],
                [-a * zf + b * zr, a * a * zf + b * b * zr, a * zf, -b * zr],
                [-zf, a * zf, zf + ktf, 0],
                [-zr, -b * zr, 0, zr + ktr],
            ]
        ) - w**2 * np.diag([ms, I, muf, mur])
        X = np.linalg.solve(D, np.array([0, 0, ktf, 0]))
        assert res["body_acc_cg"][i, 0] == pytest.approx(-(w**2) * X[0], rel=1e-9)
        assert res["pitch_acc"][i, 0] == pytest.approx(-(w**2) * X[1], rel=1e-9)
        assert res["sws_front"][i, 0] == pytest.approx(X[0] - a * X[1] - X[2], rel=1e-9)


def test_frf_bad_input():
    car = rl.preset("elantra-quarter-car")
    with pytest.raises(UnknownOutputError, match="body_acc_front.*available: body_acc"):
        rl.frequency_response(car, [1.0, 2.0], ["body_acc_front"])
    with pytest.raises(ParameterError, match="strictly increasing"):
        rl.frequency_response(car, [2.0, 1.0])
    with pytest.raises(ParameterError, match="at least 1 frequency"):
        rl.frequency_response(car, [])
    with pytest.raises(ParameterError, match="speed"):
        rl.modes(car, speed=-1.0)


def test_every_preset_builds_documents_itself_and_has_stable_modes():
    from ridelab.model.presets import preset_doc

    names = rl.presets()
    assert len(names) == 15  # granada-full-car-seat is the 15th
    for name in names:
        car = rl.preset(name)
        assert car.name == name
        doc = preset_doc(name)
        assert len(doc) > 80, name
        m = rl.modes(car, speed=20.0)
        assert np.all(m.frequencies_hz > 0), name
        assert np.all(np.isfinite(m.damping_ratios)), name


def test_hnes_printed_stiffness_is_one_option_away():
    a = rl.preset("hnes-half-vehicle")
    b = rl.preset("hnes-half-vehicle", printed_stiffness=True)
    assert a.get("front_suspension.k") == 16000.0 and a.get("front_tyre.k") == 160000.0
    assert b.get("front_suspension.k") == 1600.0 and b.get("front_tyre.k") == 16000.0
    assert len(a.dof_names) == 7 and len(linear_states(a)) == 2  # + 2 Bouc-Wen states = 9


def linear_states(model):
    return [e.name for e in model.elements if e.n_states]


def test_lift_off_tyre_counts_in_the_linear_part_about_the_origin():
    a = rl.modes(rl.preset("ford-granada-half-car"), about="origin").frequencies_hz
    b = rl.modes(
        rl.preset("ford-granada-half-car").replace(
            {"front_tyre.lift_off": False, "rear_tyre.lift_off": False}
        ),
        about="origin",
    ).frequencies_hz
    np.testing.assert_allclose(a, b, rtol=1e-12)
    assert a[0] > 0.5
