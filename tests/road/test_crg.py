"""OpenCRG and CSV road files: written, read back and driven over (issue 21, item 1)."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import RoadError

pycrg = pytest.importorskip("pycrg")
from ridelab.road.crg import read_crg, read_profile, write_crg  # noqa: E402


def _tracks():
    road = rl.road.iso8608("C")
    return rl.road.synthesize_tracks(road, length=120.0, dx=0.05, seed=3)


def test_crg_round_trip_equals_the_arrays(tmp_path):
    pair = _tracks()
    path = write_crg(tmp_path / "two_lane.crg", pair, lanes=(0.755, -0.755))
    back = read_crg(path, (0.755, -0.755))
    # written in double precision; OpenCRG keeps the grid in single precision when loading
    scale = np.max(np.abs(pair.left.z))
    assert np.array_equal(back.x, pair.x - pair.x[0])
    assert np.max(np.abs(back.left.z - pair.left.z)) < 1e-6 * scale
    assert np.max(np.abs(back.right.z - pair.right.z)) < 1e-6 * scale
    # read through OpenCRG independently of ridelab's sampling, at the same points
    surface = pycrg.RoadSurface.open(str(path))
    try:
        z = surface.uv_to_z_many(back.x[::97], np.full(back.x[::97].size, -0.755))
    finally:
        surface.close()
    assert np.allclose(z, back.right.z[::97], rtol=0, atol=1e-12)


def test_full_car_over_a_crg_file_equals_the_same_arrays(tmp_path):
    car = rl.preset("granada-full-car")
    pair = _tracks()
    direct = rl.simulate(car, pair, speed=15.0, duration=4.0)
    path = write_crg(tmp_path / "road.crg", pair, lanes=(0.755, -0.755))
    from_file = rl.simulate(car, read_profile(path, lanes=(0.755, -0.755)), speed=15.0,
                            duration=4.0)
    for out in ("body_acc_cg", "dtl_fl", "sws_rr"):
        a, b = direct[out], from_file[out]
        # single-precision grid: 1.2e-7 achieved
        assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(a)), out


def test_three_column_csv_gives_two_tracks(tmp_path):
    pair = _tracks()
    path = tmp_path / "road.csv"
    np.savetxt(path, np.column_stack([pair.x, pair.left.z, pair.right.z]), delimiter=",",
               header="distance_m,left_m,right_m", comments="")
    back = read_profile(path)
    assert isinstance(back, rl.road.TrackPair)
    assert np.allclose(back.left.z, pair.left.z, rtol=0, atol=1e-15)
    assert np.allclose(back.right.z, pair.right.z, rtol=0, atol=1e-15)
    one = tmp_path / "one.csv"
    pair.left.to_csv(one)
    assert isinstance(read_profile(one), rl.road.Profile)


def test_bad_crg_input_names_the_thing(tmp_path):
    pair = _tracks()
    path = write_crg(tmp_path / "r.crg", pair, lanes=(0.755, -0.755))
    with pytest.raises(RoadError, match="lanes.*outside the road"):
        read_crg(path, (3.0, -0.755))
    with pytest.raises(RoadError, match="left track's offset"):
        read_crg(path, (-0.755, 0.755))
    with pytest.raises(RoadError, match="no such OpenCRG file"):
        read_crg(tmp_path / "missing.crg")
    junk = tmp_path / "junk.crg"
    junk.write_text("not a crg file\n")
    with pytest.raises(RoadError, match="not a readable OpenCRG file"):
        read_crg(junk)
    with pytest.raises(RoadError, match=r"\.csv or \.crg"):
        read_profile(tmp_path / "road.txt")
    with pytest.raises(RoadError, match="lanes"):
        read_profile(tmp_path / "road.csv", lanes=0.5)
