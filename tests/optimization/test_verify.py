"""Optimum.verify: a Monte Carlo ensemble (rl.monte_carlo, time-domain RK4 on synthesized
roads) of the optimal model contains the optimization's PEM prediction on a linear model."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError
from ridelab.spectral import filtered_iso8608

SPEED = 20.0
DAMPER = "suspension_damper.c1"


@pytest.fixture(scope="module")
def opt():
    car = rl.preset("elantra-quarter-car")
    road = rl.road.iso8608("C", n_min=0.011, n_max=2.5)  # 0.22-50 Hz at 20 m/s
    f = np.linspace(0.0, 60.0, 1500)
    o = rl.optimize(car, road, speed=SPEED, objective="body_acc",
                    constraints={"sws": ("<=", 0.011)}, parameters=[DAMPER],
                    bounds={DAMPER: (300.0, 5000.0)}, analysis="pem", f=f)  # fmt: skip
    assert o.status == "converged"
    return o


def test_interval_contains_the_prediction(opt):
    v = opt.verify(n=16, duration=60.0, seed=1)
    assert v.outputs == ("body_acc", "sws")
    assert v.predicted["sws"] == pytest.approx(0.011, rel=1e-8)  # the active constraint
    for m in v.outputs:
        lo, hi = v.interval[m]
        assert lo <= v.predicted[m] <= hi, (m, lo, v.predicted[m], hi)
        assert v.contains[m] is True
        # the 99 % interval is narrow: measured half-widths 0.35 % (body_acc), 0.7 % (sws)
        assert (hi - lo) / v.predicted[m] <= 0.03
        assert v.monte_carlo[m] == pytest.approx(v.predicted[m], rel=0.015)
    assert v.verified
    s = v.summary()
    assert s["n"] == 16 and s["rms_ci"]["sws"] == pytest.approx(list(v.interval["sws"]))
    assert v.result.n == 16
    df = v.to_dataframe()
    assert df["predicted"].to_numpy() == pytest.approx(
        [v.predicted["body_acc"], v.predicted["sws"]]
    )
    assert list(df["unit"]) == [v.units["body_acc"], v.units["sws"]]
    import matplotlib.pyplot as plt

    fig = v.plot()
    assert fig.axes[0].get_ylabel() == "body_acc [m/s^2]"
    plt.close(fig)


def test_unbounded_road_is_refused():
    car = rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})
    o = rl.optimize(car, filtered_iso8608(2.56e-4, n_cut=0.01), speed=SPEED,
                    objective="body_acc", parameters=[DAMPER],
                    bounds={DAMPER: (300.0, 5000.0)})  # fmt: skip
    with pytest.raises(ParameterError, match="n_min"):
        o.verify(n=4, duration=10.0)


def test_default_route_on_iso_road_is_pem_and_verified():
    """``analysis=None`` on an ISO 8608 road takes PEM on the road's band, whose optimum the
    Monte Carlo confirms; forcing the Lyapunov route (its first-order filter only approximates
    the band-limited ISO PSD) gives an optimum the same ensemble contradicts."""
    car = rl.preset("elantra-quarter-car")
    road = rl.road.iso8608("C")
    kw = dict(speed=SPEED, objective="body_acc", constraints={"sws": ("<=", 0.012)},
              parameters=[DAMPER], bounds={DAMPER: (300.0, 5000.0)})  # fmt: skip
    opt = rl.optimize(car, road, **kw)
    assert opt.status == "converged" and opt.route == "pem"
    assert opt.summary()["route"] == "pem" and opt.to_xarray().attrs["route"] == "pem"
    v = opt.verify(n=12, duration=40.0, seed=2)
    for m in ("body_acc", "sws"):
        lo, hi = v.interval[m]
        assert lo <= v.predicted[m] <= hi, (m, lo, v.predicted[m], hi)
    lyap = rl.optimize(car, road, analysis="lyapunov", **kw)
    assert lyap.route == "lyapunov"
    # the biased optimum: a softer damper, whose working space in the ensemble exceeds the
    # limit it was designed to meet (measured: c = 790 against 814 N·s/m)
    assert lyap.parameters[DAMPER] < opt.parameters[DAMPER] * 0.99
    vl = lyap.verify(n=12, duration=40.0, seed=2)
    print("PEM", opt.parameters[DAMPER], dict(v.interval), dict(v.predicted))
    print("Lyapunov", lyap.parameters[DAMPER], dict(vl.interval), dict(vl.predicted))
    lo, hi = vl.interval["sws"]
    assert not lo <= vl.predicted["sws"] <= hi, (lo, vl.predicted["sws"], hi)
