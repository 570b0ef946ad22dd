"""``sweep_response`` names the second frequency of its quasi-periodic points
(``SweepBranch.second_frequency_hz``), on seed 002's quarter car at A = 0.01 m over 3.4–3.7 Hz,
below its Neimark–Sacker point (tests/nonlinear/test_quasi_periodic.py). Oracle: the torus of
two-frequency harmonic balance, ``rl.nonlinear.quasi_periodic``, at the same frequency (f₂ an
unknown of the equations, not a spectral estimate)."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import ridelab as rl

A = 0.01


@pytest.fixture(scope="module")
def sweep(qc):
    # backward: every value starts from the last one's torus (the first from rest)
    return rl.sweep_response(qc, "excitation.frequency_hz", np.linspace(3.4, 3.7, 4),
                             amplitude=A, direction="backward")  # fmt: skip


def test_second_frequency_is_the_torus_frequency(qc, sweep):
    b = sweep.backward
    assert b.regime == ("quasi-periodic",) * 4
    assert all(f2 is not None for f2 in b.second_frequency_hz) and b.second_frequency_mask.all()
    n_rec = sweep.options["record_periods"]
    for f in (3.5, 3.7):
        i = int(np.argmin(np.abs(b.values - f)))
        qp = rl.nonlinear.quasi_periodic(qc, f, A, harmonics=(4, 4))
        err = abs(b.second_frequency_hz[i] - qp.second_frequency_hz)
        # the record's FFT resolution f/record_periods is 0.035 / 0.037 Hz; the parabola-
        # refined peak is much closer: measured 1.3e-4 / 5.9e-4 Hz
        assert err < f / n_rec
        assert err < 0.1 * f / n_rec
    # the first value ran from rest, as periodic_response does: the same record, the same f₂
    one = rl.periodic_response(qc, 3.7, A)
    assert b.second_frequency_hz[-1] == pytest.approx(one.second_frequency_hz, abs=1e-8)


def test_second_frequency_in_xarray_summary_and_pickle(sweep):
    b = sweep.backward
    ds = sweep.to_xarray()
    np.testing.assert_array_equal(ds["second_frequency"].sel(direction="backward").values,
                                  b.second_frequency_array())  # fmt: skip
    assert ds["second_frequency"].attrs["units"] == "Hz"
    assert ds["second_frequency_valid"].values.all()
    assert not np.isnan(ds["second_frequency"].values).any()
    s = sweep.summary()
    json.dumps(s)
    assert s["backward"]["second_frequency_hz"] == [
        [float(v), f2] for v, f2 in zip(b.values, b.second_frequency_hz, strict=True)]
    again = pickle.loads(pickle.dumps(sweep))
    assert again.backward.second_frequency_hz == b.second_frequency_hz


def test_no_second_frequency_on_a_periodic_point(qc):
    sw = rl.sweep_response(qc, "excitation.frequency_hz", [4.0], amplitude=0.2,
                           direction="forward")  # fmt: skip
    b = sw.forward
    assert b.regime == ("period-1",)
    assert b.second_frequency_hz == (None,) and not b.second_frequency_mask.any()
    ds = sw.to_xarray()
    assert ds["second_frequency"].values.tolist() == [[0.0]]
    assert not ds["second_frequency_valid"].values.any()
    assert sw.summary()["forward"]["second_frequency_hz"] == []
