"""Result objects: frozen, labelled, exportable; time-domain metrics from ridelab.comfort."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ridelab as rl
from ridelab.comfort import peak_to_peak, rms, weighted_rms


@pytest.fixture(scope="module")
def sim():
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    prof = rl.road.synthesize(rl.road.iso8608("C"), length=120.0, dx=0.05, seed=2)
    return rl.simulate(car, prof, speed=20.0, duration=4.0, dt=1e-3)


def test_shapes_labels_and_units(sim):
    assert sim.t.shape == (4001,)
    assert sim.t[-1] == pytest.approx(4.0)
    assert set(sim.outputs) == set(rl.preset("seed000-calibrated-half-car").output_names)
    assert sim.states.shape == (4001, len(sim.state_names)) == (4001, 10)
    assert sim.state_names[0] == "body.z" and sim.state_units[0] == "m"
    assert "front_suspension.z" in sim.state_names
    assert sim.units["body_acc_front"] == "m/s^2"
    assert sim.road.shape == (4001, 2)
    assert sim.forces.shape == (4001, 4)
    assert sim.fs == pytest.approx(1000.0)


def test_frozen(sim):
    with pytest.raises(dataclasses.FrozenInstanceError):
        sim.t = np.zeros(3)
    with pytest.raises(ValueError):
        sim.outputs["body_acc_front"][0] = 1.0
    with pytest.raises(TypeError):
        sim.outputs["x"] = np.zeros(3)
    with pytest.raises(KeyError, match="outputs"):
        sim["nope"]


def test_outputs_are_deviations_and_contact_forces_absolute(sim):
    assert sim.outputs["body_disp_cg"][0] == pytest.approx(0.0, abs=1e-12)
    static = sim.static_loads["front_tyre"]
    np.testing.assert_allclose(
        sim.outputs["tyre_force_front"], static + sim.outputs["dtl_front"], rtol=1e-12
    )
    # acceleration output equals the derivative of the velocity state
    i = sim.state_names.index("body.z_dot")
    num = np.gradient(sim.states[:, i], sim.t)
    np.testing.assert_allclose(num[10:-10], sim.outputs["body_acc_cg"][10:-10], atol=0.02)


def test_dataframe_xarray_and_plot(sim, tmp_path):
    df = sim.to_dataframe()
    assert df.index.name == "t [s]"
    assert "body_acc_front [m/s^2]" in df.columns
    assert len(df) == sim.t.size
    df2 = sim.to_dataframe(states=True)
    assert "state.body.z [m]" in df2.columns
    ds = sim.to_xarray()
    assert ds["sws_front"].attrs["units"] == "m"
    import matplotlib

    matplotlib.use("Agg")
    fig = sim.plot(["body_acc_front", "sws_front"])
    axes = fig.axes
    assert axes[-1].get_xlabel() == "time t [s]"
    assert "[m/s^2]" in axes[0].get_ylabel()
    fig.savefig(tmp_path / "x.png")


def test_metrics_use_comfort(sim):
    m = sim.metrics(discard=1.0)
    keep = sim.t >= 1.0
    a = sim.outputs["body_acc_front"][keep]
    assert m["body_acc_front"]["rms"] == pytest.approx(rms(a))
    assert m["body_acc_front"]["peak_to_peak"] == pytest.approx(peak_to_peak(a))
    assert m["body_acc_front"]["weighted_rms_wk"] == pytest.approx(weighted_rms(a, 1000.0, "Wk"))
    assert m["body_acc_front"]["ride_comfort_index"] == pytest.approx(rms(a) / 9.80665)
    d = sim.outputs["dtl_front"][keep]
    load = sim.static_loads["front_tyre"]
    assert m["dtl_front"]["dynamic_load_ratio"] == pytest.approx(rms(d) / load)
    assert m["tyre_force_front"]["liftoff_fraction"] == 0.0
    with pytest.raises(ValueError, match="discard"):
        sim.metrics(discard=10.0)


def test_track_pair_feeds_wheels_by_track():
    prof = rl.road.synthesize_tracks(rl.road.iso8608("C"), length=100.0, dx=0.05, seed=4)
    car = rl.preset("seed000-calibrated-half-car")
    sim = rl.simulate(car, prof, speed=10.0, duration=1.0, dt=1e-3)
    # both wheels of a half car run on track 0 (left)
    left = rl.simulate(car, prof.left, speed=10.0, duration=1.0, dt=1e-3)
    np.testing.assert_array_equal(sim.road, left.road)
