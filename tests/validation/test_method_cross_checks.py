"""Independent methods against each other and against closed forms: PEM and Lyapunov
covariance, the time integrators and scipy's solve_ivp, the ISO 2631-1 weighting and its
digital filter, road synthesis and its target PSD.

Each test records the agreement it achieved (``record_agreement``) for the documentation's
validation matrix; without ``RIDELAB_AGREEMENT_DIR`` the records are not written.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

import ridelab as rl
from _agreement import record_agreement
from ridelab.model import LinearSpringDamper, Output, PointMass, RoadInput, VehicleModel, at, road
from ridelab.spectral import filtered_iso8608

# log grid wide enough that the truncated PSD tails are < 1e-7 of every variance
F_WIDE = np.concatenate([[0.0], np.geomspace(1e-4, 1e5, 40000)])


def _sdof(m: float, k: float, c: float) -> VehicleModel:
    """One mass on a spring-damper to the road, no gravity; output ``rel`` = body − road (m)."""
    r = road("road")
    return VehicleModel(
        name="sdof",
        bodies=(PointMass(name="body", mass=m),),
        elements=(LinearSpringDamper(name="spring", top=at("body"), bottom=r, k=k, c=c),),
        road_inputs=(RoadInput("road"),),
        outputs=(Output("rel", "displacement", at("body") - r, unit="m"),),
        gravity=0.0,
    )


# --- random response -------------------------------------------------------------------------
@pytest.mark.parametrize("method", ["pem", "lyapunov"])
def test_sdof_white_road_velocity_closed_form(method):
    """ISO w = 2 has a white road velocity: σ²(x − r) = G0·m/(4c), G0 = 4π² Gd(n0) n0² v."""
    m, k, c, v = 250.0, 16000.0, 1200.0, 20.0
    if method == "pem":
        road_ = rl.road.iso8608(gd_n0=2.56e-4, n_min=1e-9, n_max=1e6)
        res = rl.random_response(_sdof(m, k, c), road_, speed=v, f=F_WIDE, outputs=["rel"])
    else:  # a roll-off far below the band: nearly white road velocity
        road_ = filtered_iso8608(2.56e-4, n_cut=1e-7)
        res = rl.random_response(
            _sdof(m, k, c), road_, speed=v, f=[0.0, 1.0], outputs=["rel"], method="lyapunov"
        )
    exact = 4 * np.pi**2 * 2.56e-4 * 0.1**2 * v * m / (4 * c)
    rel = abs(res.variance[0] / exact - 1)
    record_agreement(f"SDOF variance on a white-velocity road ({method})", rel, 1e-5, "closed form")
    assert rel <= 1e-5


@pytest.mark.parametrize(
    ("preset", "outputs", "tol"),
    [
        ("elantra-quarter-car", ["body_acc", "sws", "body_disp"], 1e-6),
        ("seed000-calibrated-half-car", ["body_acc_front", "body_acc_rear", "sws_rear"], 1e-3),
        ("granada-full-car", ["body_acc_cg", "pitch_acc", "roll_acc", "sws_fl", "sws_rr"], 1e-6),
    ],
)
def test_pem_equals_lyapunov(preset, outputs, tol):
    """Variances by PEM (frequency integral) and by the Lyapunov equation (shaping filter, Padé
    cascade of the wheelbase delay for the half car, two independent tracks for the full car)."""
    car = rl.preset(preset)
    road_ = filtered_iso8608(5.07e-4, n_cut=0.01)
    a = rl.random_response(car, road_, speed=20.0, f=F_WIDE, outputs=outputs)
    b = rl.random_response(car, road_, speed=20.0, f=F_WIDE, outputs=outputs, method="lyapunov")
    rel = np.abs(a.variance / b.variance - 1).max()
    record_agreement(f"PEM vs Lyapunov variance, {preset}", rel, tol, "Lyapunov covariance")
    assert rel <= tol


# --- time integration ------------------------------------------------------------------------
def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


@pytest.fixture(scope="module")
def bouc_wen_runs():
    """Bouc–Wen half car (α = 0.7) on a class C road at 20 m/s, 2 s, four integrators (the
    python-level solve_ivp run takes most of the ~20 s)."""
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    prof = rl.road.synthesize(rl.road.iso8608("C"), length=200.0, dx=0.05, seed=7)
    kw = dict(speed=20.0, duration=2.0, dt=1e-3)
    return {
        "dopri5": rl.simulate(car, prof, integrator=rl.Dopri5(rtol=1e-10, atol=1e-12), **kw),
        "rk4": rl.simulate(car, prof, **kw),
        "newmark": rl.simulate(car, prof, integrator=rl.Newmark(), **kw),
        "scipy-RK45": rl.simulate(car, prof, integrator=rl.ScipyIVP("RK45", rtol=1e-8, atol=1e-10),
                                  **kw),
    }


@pytest.mark.slow
@pytest.mark.parametrize(
    ("method", "tol"), [("rk4", 1e-4), ("scipy-RK45", 1e-4), ("newmark", 1e-3)]
)
def test_integrators_agree_on_rms(bouc_wen_runs, method, tol):
    """RMS of five outputs after 0.5 s against the tight compiled Dormand–Prince run."""
    outs = ["body_acc_front", "body_acc_rear", "pitch_acc", "sws_front", "dtl_rear"]
    ref, run = bouc_wen_runs["dopri5"], bouc_wen_runs[method]
    rel = max(abs(_rms(run.outputs[o][500:]) / _rms(ref.outputs[o][500:]) - 1) for o in outs)
    record_agreement(f"{method} vs Dormand–Prince RMS, Bouc–Wen half car", rel, tol, "dopri5")
    assert rel <= tol


def test_rk4_order_of_convergence():
    """Errors against a tight Dormand–Prince reference fall by 2⁴ per halving of dt."""
    car = rl.preset("elantra-quarter-car-nl-spring")
    road_ = rl.road.harmonic(0.01, frequency=3.0)
    kw = dict(speed=20.0, duration=1.0)
    ref = rl.simulate(car, road_, dt=2.5e-4, integrator=rl.Dopri5(rtol=1e-13, atol=1e-15),
                      **kw)
    errs = []
    for dt in (4e-3, 2e-3, 1e-3):
        sim = rl.simulate(car, road_, dt=dt, **kw)
        errs.append(np.max(np.abs(sim.states - ref.states[:: int(round(dt / 2.5e-4))])))
    order = np.log2(errs[-2] / errs[-1])
    record_agreement(
        "RK4 order of convergence (nominal 4)", abs(order - 4), 0.4, "theory", metric="|order − 4|"
    )
    assert abs(order - 4) <= 0.4


# --- comfort ---------------------------------------------------------------------------------
def _wk_definition(f: np.ndarray) -> np.ndarray:
    """Wk = Hh·Hl·Ht·Hs written out from ISO 2631-1:1997 Annex A (Table A.2 constants)."""
    s = 2j * np.pi * f
    w1, w2, w3, w4, w5, w6 = 2 * np.pi * np.array([0.4, 100.0, 12.5, 12.5, 2.37, 3.35])
    q = 1 / np.sqrt(2)
    hh = s**2 / (s**2 + w1 * s / q + w1**2)
    hl = w2**2 / (s**2 + w2 * s / q + w2**2)
    ht = (1 + s / w3) / (1 + s / (0.63 * w4) + (s / w4) ** 2)
    hs = (1 + s / (0.91 * w5) + (s / w5) ** 2) / (1 + s / (0.91 * w6) + (s / w6) ** 2)
    return hh * hl * ht * hs * (w5 / w6) ** 2


def test_wk_weighting_equals_annex_a():
    f = np.geomspace(0.01, 1000.0, 1201)
    ref = _wk_definition(f)
    rel = np.max(np.abs(rl.comfort.weighting("Wk").response(f) / ref - 1))
    record_agreement("ISO 2631-1 Wk analog response", rel, 1e-9, "Annex A formula written out")
    assert rel <= 1e-9


def test_wk_digital_filter_matches_analog():
    """Prewarped bilinear SOS at 4096 Hz against the analog modulus on 0.5–80 Hz."""
    w = rl.comfort.weighting("Wk")
    f = np.geomspace(0.5, 80.0, 200)
    _, h = signal.sosfreqz(w.digital(4096.0), worN=f, fs=4096.0)
    rel = np.max(np.abs(np.abs(h) / w.magnitude(f) - 1))
    record_agreement("ISO 2631-1 Wk digital filter (fs = 4096 Hz)", rel, 1e-3, "analog |Wk|")
    assert rel <= 1e-3


def test_weighted_rms_of_a_sine():
    """a_w of a 5 Hz sine in the time domain equals |Wk(5 Hz)|·A/√2 (transient discarded)."""
    fs, amp, f0 = 1000.0, 1.0, 5.0
    t = np.arange(0.0, 60.0, 1.0 / fs)
    filtered = rl.comfort.apply_weighting(amp * np.sin(2 * np.pi * f0 * t), fs, "Wk")
    exact = float(rl.comfort.weighting("Wk").magnitude(f0)) * amp / np.sqrt(2)
    rel = abs(rl.comfort.rms(filtered[int(10 * fs) :]) / exact - 1)
    record_agreement("ISO 2631-1 a_w of a 5 Hz sine (fs = 1 kHz)", rel, 1e-3, "|Wk(5 Hz)|·A/√2")
    assert rel <= 1e-3


# --- roads -----------------------------------------------------------------------------------
def test_synthesized_variance_equals_psd_integral():
    road_ = rl.road.iso8608("C")
    prof = rl.road.synthesize(road_, length=2000.0, dx=0.05, seed=3)
    rel = abs(np.var(prof.z[:-1]) / road_.variance() - 1)
    record_agreement("ISO 8608 synthesis: profile variance", rel, 1e-9, "∫ Gd dn over the band")
    assert rel <= 1e-9


def test_synthesized_welch_psd_in_octave_bands():
    """Welch band powers of 4 profiles of 32768 m (class C) within 10 % of ∫ Gd dn per octave."""
    road_, dx, segment = rl.road.iso8608("C"), 0.1, 4096.0
    edges = road_.n_min * 2.0 ** np.arange(0, 20)
    edges = np.append(edges[edges < road_.n_max], road_.n_max)
    powers = []
    for seed in range(4):
        z = rl.road.synthesize(road_, 32768.0, dx, seed=seed).z[:-1]
        n, g = signal.welch(z, fs=1.0 / dx, nperseg=int(segment / dx))
        band = [
            np.sum(g[(n >= a) & (n < b)]) * (n[1] - n[0])
            for a, b in zip(edges, edges[1:], strict=False)
        ]
        powers.append(band)
    rel = np.max(np.abs(np.mean(powers, axis=0) / road_.integral(edges[:-1], edges[1:]) - 1))
    record_agreement("ISO 8608 synthesis: Welch PSD per octave", rel, 0.1, "target ∫ Gd dn")
    assert rel <= 0.1
