"""Deterministic inputs, profiles from arrays and CSV, Welch estimates and class estimates."""

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError, RoadError


def test_cosine_bump_seed003_eq24():
    # q(t) = u_r (1 − cos 8πt)/2 for 0.5 ≤ t ≤ 0.75 s, u_r = 0.11 m
    b = rl.road.bump(0.11, start=0.5, duration=0.25)
    t = np.linspace(0.0, 1.0, 4001)
    ref = np.where((t >= 0.5) & (t <= 0.75), 0.11 * (1 - np.cos(8 * np.pi * t)) / 2, 0.0)
    np.testing.assert_allclose(b.elevation(t), ref, atol=1e-15)
    # (25)-(26): rear wheel q2(t) = q1(t − τ), τ = (L1 + L2)/v; 2.814 m at 1.1256 m/s → 2.5 s
    u = b.at_wheels(t + 2.5, 1.1256, [0.0, 2.814])
    np.testing.assert_allclose(u[:, 1], ref, atol=1e-12)
    # distance-domain bump read at speed v: same as a time bump of duration length/v
    bd = rl.road.bump(0.05, start=10.0, length=2.0)
    np.testing.assert_allclose(
        bd.at_wheels(t * 2, 10.0, [0.0])[:, 0],
        rl.road.bump(0.05, start=1.0, duration=0.2).elevation(t * 2),
        atol=1e-15,
    )


def test_harmonic_step_pothole_arrays():
    h = rl.road.harmonic(0.02, frequency=3.0, phase=0.1)
    t = np.linspace(0, 2, 101)
    np.testing.assert_allclose(h.elevation(t), 0.02 * np.sin(2 * np.pi * 3.0 * t + 0.1))
    hx = rl.road.harmonic(0.02, wavenumber=0.5)
    # a wavenumber n at speed v is a frequency n v
    np.testing.assert_allclose(
        hx.at_wheels(t, 8.0, [0.0])[:, 0], 0.02 * np.sin(2 * np.pi * 4.0 * t), atol=1e-15
    )
    s = rl.road.step(0.05, time=1.0)
    np.testing.assert_array_equal(s.elevation([0.5, 1.0, 2.0]), [0.0, 0.05, 0.05])
    r = rl.road.step(0.05, distance=10.0, rise=1.0)
    np.testing.assert_allclose(r.elevation([9.0, 10.5, 12.0]), [0.0, 0.025, 0.05])
    p = rl.road.pothole(0.03, start=5.0, length=0.5)
    np.testing.assert_array_equal(p.elevation([4.9, 5.2, 5.6]), [0.0, -0.03, 0.0])
    pc = rl.road.pothole(0.03, start=5.0, length=0.5, shape="cosine")
    assert float(pc.elevation(5.25)) == pytest.approx(-0.03)
    arr = rl.road.from_arrays([0.0, 1.0, 2.0], [0.0, 0.1, 0.0])
    assert isinstance(arr, rl.road.Profile)
    assert float(arr.sample(0.5)) == pytest.approx(0.05)
    ts = rl.road.from_arrays([0.0, 1.0], [0.0, 1.0], domain="time")
    np.testing.assert_allclose(ts.at_wheels([0.5, 1.5], 10.0, [0.0, 5.0]), [[0.5, 0.0], [0.0, 1.0]])


def test_deterministic_bad_inputs():
    with pytest.raises(RoadError, match="exactly one of duration"):
        rl.road.bump(0.1, start=0.0)
    with pytest.raises(ParameterError, match=r"width = -0.2: must be finite and > 0 \(s\)"):
        rl.road.bump(0.1, start=0.0, duration=-0.2)
    with pytest.raises(ParameterError, match="depth = -0.1"):
        rl.road.pothole(-0.1, start=0.0, length=1.0)
    with pytest.raises(RoadError, match="shape = 'square'"):
        rl.road.pothole(0.1, start=0.0, length=1.0, shape="square")
    with pytest.raises(RoadError, match=r"x\[2\] = 1.0: distance must be strictly increasing"):
        rl.road.from_arrays([0.0, 1.0, 1.0], [0.0, 0.0, 0.0])


def test_csv_round_trip_and_measured(tmp_path):
    road = rl.road.iso8608("C")
    prof = rl.road.synthesize(road, 4096.0, 0.05, seed=9)
    path = prof.to_csv(tmp_path / "road.csv")
    back = rl.road.read_profile_csv(path)
    np.testing.assert_allclose(back.x, prof.x, rtol=1e-11)
    np.testing.assert_allclose(back.z, prof.z, rtol=1e-11, atol=1e-15)
    # headerless too
    np.savetxt(tmp_path / "bare.csv", np.column_stack([prof.x, prof.z]), delimiter=",")
    assert rl.road.read_profile_csv(tmp_path / "bare.csv").x.size == prof.x.size
    est = rl.road.measured(path)
    assert isinstance(est, rl.road.TabulatedRoad)
    assert est.variance() == pytest.approx(np.var(prof.z), rel=0.05)
    cls = rl.road.estimate_class(back)
    assert cls.road_class == "C" and cls.gd_n0 == pytest.approx(256e-6, rel=0.1)
    assert str(cls) == "C"


def test_csv_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("distance_m,elevation_m\n0,0\n1,0.001\n0.5,0.002\n2,0\n")
    with pytest.raises(RoadError, match=r"bad.csv: distance in data row 3 = 0.5: must be strictly"):
        rl.road.read_profile_csv(bad)
    with pytest.raises(RoadError, match="no such CSV file"):
        rl.road.read_profile_csv(tmp_path / "missing.csv")
    one = tmp_path / "one.csv"
    one.write_text("distance_m\n0\n1\n")
    with pytest.raises(RoadError, match="two numeric columns"):
        rl.road.read_profile_csv(one)
