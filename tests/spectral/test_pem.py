"""PEM against closed forms, against Lyapunov, and its three solvers against each other."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.spectral import filtered_iso8608
from ridelab.spectral.lyapunov import pade_cascade
from ridelab.spectral.pem import pseudo_excitations, solve_resolvent

from .conftest import sdof_model

# a log grid wide enough that the truncated tails are < 1e-7 of the variance
F_WIDE = np.concatenate([[0.0], np.geomspace(1e-4, 1e5, 40000)])


def test_sdof_white_velocity_closed_form():
    """Road velocity white (ISO w = 2): σ²(x − r) = G0·m/(4c), G0 = 4π² Gd(n0) n0² v."""
    m, k, c, v = 250.0, 16000.0, 1200.0, 20.0
    car = sdof_model(m, k, c)
    road = rl.road.iso8608(gd_n0=2.56e-4, n_min=1e-9, n_max=1e6)
    res = rl.random_response(car, road, speed=v, f=F_WIDE, outputs=["rel"])
    g0 = 4 * np.pi**2 * 2.56e-4 * 0.1**2 * v
    exact = g0 * m / (4 * c)
    assert res.variance[0] == pytest.approx(exact, rel=1e-5)


def test_sdof_lyapunov_closed_form():
    m, k, c, v = 250.0, 16000.0, 1200.0, 20.0
    car = sdof_model(m, k, c)
    road = filtered_iso8608(2.56e-4, n_cut=1e-7)  # nearly white road velocity
    res = rl.random_response(car, road, speed=v, f=[0.0, 1.0], outputs=["rel"], method="lyapunov")
    g0 = 4 * np.pi**2 * 2.56e-4 * 0.1**2 * v
    assert res.variance[0] == pytest.approx(g0 * m / (4 * c), rel=1e-5)


def test_pem_equals_lyapunov_without_delay(quarter_car):
    road = filtered_iso8608(2.56e-4, n_cut=0.01)
    outs = ["body_acc", "sws", "body_disp"]
    a = rl.random_response(quarter_car, road, speed=20.0, f=F_WIDE, outputs=outs)
    b = rl.random_response(quarter_car, road, speed=20.0, f=F_WIDE, outputs=outs, method="lyapunov")
    rel = np.abs(a.variance / b.variance - 1)
    # achieved 4.0e-7 (the trapezoidal integral of PEM over the geometric grid)
    assert rel.max() <= 2e-6, dict(zip(outs, rel, strict=True))
    assert b.solver == "lyapunov" and b.info["pade_order"] == 0
    np.testing.assert_allclose(a.state_cov, b.state_cov, rtol=1e-5, atol=1e-12)


def test_pem_equals_lyapunov_with_pade_delay(half_car):
    road = filtered_iso8608(5.07e-4, n_cut=0.01)
    outs = ["body_acc_front", "body_acc_rear", "body_acc_cg", "pitch_acc", "sws_front", "sws_rear"]
    a = rl.random_response(half_car, road, speed=20.0, f=F_WIDE, outputs=outs)
    b = rl.random_response(half_car, road, speed=20.0, f=F_WIDE, outputs=outs, method="lyapunov")
    rel = np.abs(a.variance / b.variance - 1)
    assert rel.max() <= 5e-7, dict(zip(outs, rel, strict=True))  # achieved 5.1e-8
    assert b.info["pade_sections"] >= 1
    # the Lyapunov PSDs are those of the approximated delay: equal at low frequency
    i = np.searchsorted(F_WIDE, [0.5, 1.0, 5.0])
    np.testing.assert_allclose(b.psd["body_acc_front"][i], a.psd["body_acc_front"][i], rtol=1e-6)


def test_lyapunov_iso_road_close_to_pem(half_car):
    """ISO road: the first-order filter (roll-off at n_min, no upper cut) is an approximation."""
    road = rl.road.iso8608(gd_n0=5.07e-4, n_min=0.005, n_max=10.0)
    f = np.linspace(0.0, 200.0, 20000)
    a = rl.random_response(half_car, road, speed=20.0, f=f, outputs=["body_acc_front"])
    b = rl.random_response(
        half_car, road, speed=20.0, f=f, outputs=["body_acc_front"], method="lyapunov"
    )
    assert b.rms["body_acc_front"] == pytest.approx(a.rms["body_acc_front"], rel=0.02)


def test_lyapunov_rejects_white_feedthrough(quarter_car):
    road = filtered_iso8608(2.56e-4)
    with pytest.raises(rl.errors.ParameterError, match="white noise"):
        rl.random_response(
            quarter_car, road, speed=20.0, f=[0.0, 1.0], outputs=["wheel_acc"], method="lyapunov"
        )


def test_lyapunov_needs_rational_road(quarter_car):
    with pytest.raises(rl.errors.ParameterError, match="shaping filter"):
        rl.random_response(
            quarter_car, rl.road.two_slope(sg0=1e-5), speed=20.0, f=[0.0, 1.0], method="lyapunov"
        )


@pytest.mark.parametrize("solver", ["modal", "solve", "loop"])
def test_solvers_agree(half_car, seed_road, f_std, solver):
    ref = rl.random_response(half_car, seed_road, speed=20.0, f=f_std, solver="solve")
    res = rl.random_response(half_car, seed_road, speed=20.0, f=f_std, solver=solver)
    assert res.solver == solver
    np.testing.assert_allclose(res.variance, ref.variance, rtol=1e-9)


def test_auto_falls_back_on_defective_matrix():
    # a Jordan block: eigenvectors are (numerically) parallel
    A = np.array([[-1.0, 1.0], [0.0, -1.0]])
    f = np.linspace(0, 3, 7)
    E = np.ones((7, 2, 1), complex)
    X, used = solve_resolvent(A, E, f, solver="auto")
    assert used == "solve"
    ref = np.stack([np.linalg.solve(2j * np.pi * fi * np.eye(2) - A, E[0]) for fi in f])
    np.testing.assert_allclose(X, ref, rtol=1e-12)


def test_pseudo_excitations_rank_one_for_one_track(half_car, seed_road):
    from ridelab.model import wheel_offsets

    f = np.linspace(0.1, 20, 50)
    S = rl.road.input_spectral_matrix(seed_road, f, 20.0, wheel_offsets(half_car))
    P = pseudo_excitations(S)
    assert P.shape == (50, 2, 1)
    np.testing.assert_allclose(P @ np.conj(np.swapaxes(P, 1, 2)), S, rtol=1e-10, atol=1e-20)


def test_independent_tracks_two_pseudo_excitations():
    S = np.zeros((3, 2, 2), complex)
    S[:, 0, 0], S[:, 1, 1] = 1.0, 2.0
    P = pseudo_excitations(S)
    assert P.shape == (3, 2, 2)
    np.testing.assert_allclose(P @ np.conj(np.swapaxes(P, 1, 2)), S, atol=1e-14)


def test_pade_cascade_is_all_pass_and_accurate():
    p = pade_cascade(0.139, 4, 12)
    f = np.array([0.5, 5.0, 15.0])
    h = p.frequency_response(f)
    np.testing.assert_allclose(np.abs(h), 1.0, rtol=1e-10)
    err = np.angle(h * np.exp(2j * np.pi * f * 0.139))
    assert np.abs(err).max() < 1e-5


def test_result_contents(half_car, seed_road, f_std):
    res = rl.random_response(half_car, seed_road, speed=20.0, f=f_std)
    assert res.f is not None and res.psd_matrix.shape == (
        f_std.size,
        len(res.outputs),
        len(res.outputs),
    )
    # Hermitian cross spectra, variance = ∫ G df
    G = res.psd_matrix
    np.testing.assert_allclose(G, np.conj(np.swapaxes(G, 1, 2)), atol=1e-12 * np.abs(G).max())
    v = np.trapezoid(res.psd["sws_front"], f_std)
    assert res.variance[res.outputs.index("sws_front")] == pytest.approx(v, rel=1e-10)
    cx = res.cross_psd("sws_front", "sws_rear")
    assert cx.dtype.kind == "c" and np.any(np.abs(cx.imag) > 0)
    # ISO Wk a_w only for the vertical accelerations
    assert set(res.weighted_rms) == {"body_acc_front", "body_acc_rear", "body_acc_cg"}
    assert 0 < res.weighted_rms["body_acc_cg"] < res.rms["body_acc_cg"]
    assert set(res.dtl_ratio) == {"dtl_front", "dtl_rear"}
    assert 0.1 < res.dtl_ratio["dtl_front"] < 0.5
    assert 0 < res.liftoff_probability["dtl_rear"] < 0.01
    assert 0.9 < res.peak_frequency["sws_front"] < 1.2
    df = res.to_dataframe()
    assert df.shape == (f_std.size, 1 + len(res.outputs))
    assert "sws_front [(m)^2/Hz]" in df.columns and df.columns[0] == "f [Hz]"
    assert res.state_cov.shape == (8, 8)
    assert res.state_names[0] == "body.z"
    s = res.summary()
    assert s["rms"]["sws_front"] == res.rms["sws_front"]
    assert s["std"] == res.std and s["mean"]["sws_front"] == 0.0
    ds = res.to_xarray()
    assert ds["sws_front"].dims == ("f",) and ds.sizes["f"] == f_std.size
    da = res.cross_psd_xarray()
    assert da.dims == ("f", "output", "output2") and da.sizes["f"] == f_std.size


def test_rms_grows_like_sqrt_speed(half_car, seed_road, f_std):
    """Body acceleration under w = 2 grows roughly as √v (seed 000 qualitative claim)."""
    r15 = rl.random_response(half_car, seed_road, speed=15.0, f=f_std)
    r30 = rl.random_response(half_car, seed_road, speed=30.0, f=f_std)
    ratio = r30.rms["body_acc_front"] / r15.rms["body_acc_front"]
    assert ratio == pytest.approx(np.sqrt(2), rel=0.05)


def test_full_car_two_tracks_pem_equals_lyapunov():
    car = rl.preset("granada-full-car")
    road = filtered_iso8608(2.56e-4, n_cut=0.01)
    outs = ["body_acc_cg", "pitch_acc", "roll_acc", "sws_fl", "sws_rr"]
    a = rl.random_response(car, road, speed=20.0, f=F_WIDE, outputs=outs)
    b = rl.random_response(car, road, speed=20.0, f=F_WIDE, outputs=outs, method="lyapunov")
    assert np.abs(a.variance / b.variance - 1).max() <= 1e-6


def test_track_coherence_splits_bounce_and_roll():
    """γ² = 0.5 between tracks: bounce variance × (1 + γ), roll × (1 − γ) for a symmetric car."""
    car = rl.preset("granada-full-car")
    road = rl.road.iso8608("C", n_min=1e-3, n_max=10.0)
    f = np.linspace(0.05, 60.0, 3000)
    outs = ["body_acc_cg", "roll_acc"]
    ind = rl.random_response(car, road, speed=20.0, f=f, outputs=outs)
    coh = rl.random_response(car, road, speed=20.0, f=f, outputs=outs, coherence=0.5)
    g = np.sqrt(0.5)
    np.testing.assert_allclose(coh.variance / ind.variance, [1 + g, 1 - g], rtol=1e-6)
    with pytest.raises(rl.errors.ParameterError, match="independent tracks"):
        rl.random_response(
            car,
            filtered_iso8608(2.56e-4),
            speed=20.0,
            f=f,
            outputs=outs,
            coherence=0.5,
            method="lyapunov",
        )


def test_a_grid_missing_the_response_band_warns(half_car, seed_road):
    """A PEM RMS is the integral over the grid: a grid that cuts off a significant part of
    the road's temporal band warns, naming the outputs; one that covers it does not."""
    import warnings

    with pytest.warns(RuntimeWarning, match=r"dtl_front .*extend f to 200 Hz"):
        rl.random_response(half_car, seed_road, speed=20.0, f=np.linspace(0.1, 30.0, 300))
    with pytest.warns(RuntimeWarning, match="lies outside the frequency grid.*every RMS is 0"):
        rl.random_response(half_car, seed_road, speed=1e-9, f=np.linspace(0.1, 30.0, 300))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rl.random_response(
            half_car, seed_road, speed=20.0, f=np.geomspace(0.01, 400.0, 3000),
            outputs=["body_acc_front", "sws_front", "dtl_front"],
        )  # fmt: skip


@pytest.mark.parametrize(
    ("preset", "solver"),
    [
        ("seed000-calibrated-half-car", "auto"),
        ("seed000-calibrated-half-car", "solve"),
        ("granada-full-car", "auto"),
    ],  # fmt: skip
)
def test_gram_covariance_equals_the_pseudo_responses_covariance(preset, solver):
    """The equivalent linearization's covariances (Gram blocks of the modal responses, no
    per-row pseudo-response) against the covariance of the rows' pseudo-responses."""
    from ridelab.results.random import covariance_from_pseudo
    from ridelab.spectral.response import PEMCovariance, pem_rows, road_pseudo_excitations

    car = rl.preset(preset)
    system = rl.assemble(car, speed=20.0)
    lin = system.linear()
    road = filtered_iso8608(2.56e-4, n_cut=0.01)
    f = np.linspace(0.0, 40.0, 801)
    U = road_pseudo_excitations(lin, road, f, 20.0)
    names = [o.name for o in car.outputs if o.kind != "contact_force"]
    C, D = lin.output_matrices(names)
    rng = np.random.default_rng(3)  # extra rows of every kind of coefficient
    C, D = (
        np.vstack([C, rng.normal(size=(3, C.shape[1]))]),
        np.vstack([D, rng.normal(size=(3, D.shape[1]))]),
    )
    ref = covariance_from_pseudo(pem_rows(lin, U, f, C, D, solver="solve").Y, f)
    gram = PEMCovariance(U, f)
    for _ in range(2):  # the reused buffers give the same answer again
        cov = gram(lin, C, D, solver=solver)
        scale = np.sqrt(np.outer(np.diag(ref), np.diag(ref)))
        assert np.abs((cov - ref) / scale).max() < 1e-11


def test_state_pseudo_responses_are_formed_on_demand(half_car, seed_road, f_std):
    res = rl.random_response(half_car, seed_road, speed=20.0, f=f_std)
    assert callable(res.state_pseudo)  # not formed by the call
    ref = rl.random_response(half_car, seed_road, speed=20.0, f=f_std, solver="solve")
    np.testing.assert_allclose(
        res.state_cov, ref.state_cov, rtol=1e-8, atol=1e-12 * abs(ref.state_cov).max()
    )
