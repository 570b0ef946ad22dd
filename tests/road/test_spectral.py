"""Spectral roads: ISO 8608 table, two-slope of seed 001, tabulated PSDs, class estimates."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import ridelab as rl
from ridelab.errors import ParameterError, RoadError

# ISO 8608 Table 1 as printed in reference §0.1 (1e-6 m³): lower, geometric mean, upper, and
# the mean of Gd(Ω0 = 1 rad/m) in the angular form.
ISO_TABLE = {
    "A": (None, 16, 32, 1),
    "B": (32, 64, 128, 4),
    "C": (128, 256, 512, 16),
    "D": (512, 1024, 2048, 64),
    "E": (2048, 4096, 8192, 256),
    "F": (8192, 16384, 32768, 1024),
    "G": (32768, 65536, 131072, 4096),
    "H": (131072, 262144, None, 16384),
}


@pytest.mark.parametrize("letter", list(ISO_TABLE))
def test_iso_class_table(letter):
    lo, mean, hi, angular = ISO_TABLE[letter]
    road = rl.road.iso8608(letter)
    assert road.gd_n0 == pytest.approx(mean * 1e-6, rel=1e-15)
    assert road.w == 2.0 and road.n0 == 0.1
    assert (road.n_min, road.n_max) == (0.011, 2.83)
    # angular form: Gd(Ω) = Gd(n)/(2π) at Ω = 1 rad/m, i.e. n = 1/(2π); table rounded to ~1 %
    assert float(road.psd(1 / (2 * math.pi))) / (2 * math.pi) == pytest.approx(
        angular * 1e-6, rel=0.01
    )
    for bound, value in (("lower", lo), ("upper", hi)):
        if value is None:
            with pytest.raises(RoadError, match=f"class {letter} has no {bound} bound"):
                rl.road.iso8608(letter, bound=bound)
        else:
            assert rl.road.iso8608(letter, bound=bound).gd_n0 == pytest.approx(value * 1e-6)


def test_iso_by_value_and_formula():
    road = rl.road.iso8608(gd_n0=5.07e-4, w=2.0)
    n = np.array([0.011, 0.05, 0.1, 1.0, 2.83])
    np.testing.assert_allclose(road.psd(n), 5.07e-4 * (n / 0.1) ** -2, rtol=1e-14)
    # zero outside the band, documented
    np.testing.assert_array_equal(road.psd([0.0, 0.01, 2.84, 10.0]), 0.0)
    # w adjustable, band adjustable
    r3 = rl.road.iso8608("C", w=3.0, n_min=0.02, n_max=1.0)
    assert float(r3.psd(0.2)) == pytest.approx(256e-6 * 2.0**-3)
    assert float(r3.psd(0.015)) == 0.0


def test_temporal_psd_closed_form():
    # reference §0.1: with w = 2, G(f) = Gd(n0) n0² v / f² per Hz (one-sided)
    road = rl.road.iso8608("C")
    v = 20.0
    f = np.geomspace(0.011 * v, 2.83 * v, 50)
    np.testing.assert_allclose(road.temporal_psd(f, v), 256e-6 * 0.01 * v / f**2, rtol=1e-12)
    np.testing.assert_allclose(rl.road.temporal_psd(road, f, v), road.temporal_psd(f, v))
    # ∫ G df = ∫ Gd dn
    val, _ = quad(lambda x: float(road.temporal_psd(x, v)), 0.011 * v, 2.83 * v, limit=200)
    assert val == pytest.approx(road.variance(), rel=1e-9)


@pytest.mark.parametrize(
    "road",
    [
        rl.road.iso8608("C"),
        rl.road.iso8608("B", w=1.0),
        rl.road.iso8608("E", w=2.5, n_min=0.05, n_max=10.0),
        rl.road.two_slope("B"),
        rl.road.two_slope(sg0=1e-5, w1=2.2, w2=1.0),
    ],
    ids=repr,
)
def test_variance_against_quadrature(road):
    brk = [1 / (2 * math.pi)]
    val, _ = quad(road.psd, road.n_min, road.n_max, points=brk, limit=400, epsrel=1e-12)
    assert road.variance() == pytest.approx(val, rel=1e-9)
    assert road.rms() == pytest.approx(math.sqrt(val), rel=1e-9)
    a, b = 0.03, 0.7
    pts = [p for p in (*brk, road.n_min, road.n_max) if a < p < b]
    val_ab, _ = quad(road.psd, a, b, points=pts, limit=400, epsrel=1e-12)
    assert road.integral(a, b) == pytest.approx(val_ab, rel=1e-9)


def test_two_slope_seed001_class_b_lower_bound():
    # seed 001: class B lower bound Sg = 8e-6 (2πΩ)^-2 below Ω0 = 1/(2π), 8e-6 (2πΩ)^-1.5 above
    road = rl.road.two_slope("B", bound="lower")
    low = np.geomspace(0.011, 1 / (2 * math.pi), 20)
    high = np.geomspace(1 / (2 * math.pi) * 1.0001, 2.83, 20)
    np.testing.assert_allclose(road.psd(low), 8e-6 * (2 * math.pi * low) ** -2.0, rtol=1e-12)
    np.testing.assert_allclose(road.psd(high), 8e-6 * (2 * math.pi * high) ** -1.5, rtol=1e-12)
    # Wong's table: geometric means ×4 per class, B = 16e-6, bounds 8e-6 ... 32e-6
    means = [rl.road.two_slope(c).sg0 for c in "ABCDEFG"]
    np.testing.assert_allclose(means, 4e-6 * 4.0 ** np.arange(7), rtol=1e-15)
    assert rl.road.two_slope("B", bound="upper").sg0 == pytest.approx(32e-6)


def test_tabulated_reproduces_power_law_exactly():
    iso = rl.road.iso8608("D")
    n = np.geomspace(0.011, 2.83, 9)
    tab = rl.road.tabulated(n, iso.psd(n))
    m = np.geomspace(0.011, 2.83, 101)
    np.testing.assert_allclose(tab.psd(m), iso.psd(m), rtol=1e-12)
    assert tab.variance() == pytest.approx(iso.variance(), rel=1e-12)
    lin = rl.road.tabulated([0.1, 0.2, 0.4], [1.0, 3.0, 1.0], interpolation="linear")
    assert lin.variance() == pytest.approx(0.1 * 2.0 + 0.2 * 2.0)  # trapezoids
    assert float(lin.psd(0.15)) == pytest.approx(2.0)
    assert "TabulatedRoad(3 points" in repr(lin)


def test_reprs_are_readable():
    r = repr(rl.road.iso8608("C"))
    assert "class C" in r and "0.000256 m^3" in r and "0.011-2.83 cycles/m" in r
    assert "class B" in repr(rl.road.two_slope("B"))


@pytest.mark.parametrize("letter", list(ISO_TABLE))
def test_estimate_class_of_roads(letter):
    for bound in ("mean", "lower", "upper"):
        if ISO_TABLE[letter][{"lower": 0, "upper": 2, "mean": 1}[bound]] is None:
            continue
        est = rl.road.estimate_class(rl.road.iso8608(letter, bound=bound))
        # a value on a bound belongs to the class above it; the upper bound is the next class
        expected = letter if bound != "upper" else chr(ord(letter) + 1)
        assert est.road_class == expected
        assert est.gd_n0 == pytest.approx(rl.road.iso8608(letter, bound=bound).gd_n0, rel=1e-9)


def test_estimate_class_of_table():
    n = np.linspace(0.01, 3.0, 400)
    est = rl.road.estimate_class((n, 1000e-6 * (n / 0.1) ** -2))
    assert est.road_class == "D" and est.gd_n0 == pytest.approx(1000e-6, rel=0.01)


def test_bad_inputs():
    with pytest.raises(RoadError, match=r"road_class = 'Z': must be one of A, B"):
        rl.road.iso8608("Z")
    with pytest.raises(RoadError, match="exactly one"):
        rl.road.iso8608()
    with pytest.raises(RoadError, match="exactly one"):
        rl.road.iso8608("C", gd_n0=1e-4)
    with pytest.raises(RoadError, match="bound = 'median'"):
        rl.road.iso8608("C", bound="median")
    with pytest.raises(ParameterError, match=r"gd_n0 = -1e-05: must be finite and > 0"):
        rl.road.iso8608(gd_n0=-1e-5)
    with pytest.raises(RoadError, match="n_max = 0.01: must be > n_min"):
        rl.road.iso8608("C", n_max=0.01)
    with pytest.raises(RoadError, match=r"n\[2\] = 0.1: must be > n\[1\]"):
        rl.road.tabulated([0.05, 0.1, 0.1], [1.0, 1.0, 1.0])
    with pytest.raises(RoadError, match="must be > 0 m\\^3 for loglog"):
        rl.road.tabulated([0.05, 0.1], [1.0, 0.0])
    with pytest.raises(ParameterError, match=r"speed = -3.0: must be finite and > 0 \(m/s\)"):
        rl.road.iso8608("C").temporal_psd(1.0, -3.0)
