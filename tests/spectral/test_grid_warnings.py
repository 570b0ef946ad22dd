"""Frequency grids that miss the bands a result needs: a warning and an empty entry, never an
exception from ``summary()``."""

from __future__ import annotations

import warnings

import pytest

import ridelab as rl


def test_a_grid_outside_the_iso_band_reports_no_weighted_rms_and_says_so():
    """Found by the API fuzz suite: f = [80, 81] Hz made summary() raise."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = rl.random_response(rl.preset("elantra-quarter-car"), rl.road.iso8608("C"),
                                 speed=20.0, f=[80.0, 81.0])  # fmt: skip
    with pytest.warns(RuntimeWarning, match="does not overlap the ISO 2631-1 band"):
        assert res.weighted_rms == {}
    with pytest.warns(RuntimeWarning):
        assert res.summary()["weighted_rms_m_s2"] == {}
