"""Frequency grids that miss the bands a result needs: a warning and an empty entry, never an
exception from ``summary()``."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ridelab as rl


def test_a_grid_outside_the_iso_band_reports_no_weighted_rms_and_says_so():
    """Found by the API fuzz suite: f = [80, 81] Hz made summary() raise (now 16 points over
    the same band: PEM refuses fewer)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = rl.random_response(rl.preset("elantra-quarter-car"), rl.road.iso8608("C"),
                                 speed=20.0, f=np.linspace(80.0, 81.0, 16))  # fmt: skip
    with pytest.warns(RuntimeWarning, match="does not overlap the ISO 2631-1 band"):
        assert res.weighted_rms == {}
    with pytest.warns(RuntimeWarning):
        assert res.summary()["weighted_rms_m_s2"] == {}


def test_warnings_point_at_the_caller():
    """Past the entry points' decorators: the warning names this file, not ridelab's."""
    import warnings

    import numpy as np

    import ridelab as rl

    car = rl.preset("seed000-calibrated-half-car", alpha=0.5)
    road = rl.road.iso8608("C")
    coarse = np.linspace(0.5, 5.0, 20)  # misses most of the response: the coverage warning
    calls = {
        "random_response": lambda: rl.random_response(car, road, speed=20.0, f=coarse),
        "equivalent_linearization": lambda: rl.equivalent_linearization(
            car, road, speed=20.0, f=coarse, raise_on_failure=False),
    }  # fmt: skip
    for name, call in calls.items():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            call()
        assert caught, name
        assert {w.filename for w in caught} == {__file__}, [(w.filename, str(w.message)[:60])
                                                          for w in caught]  # fmt: skip
