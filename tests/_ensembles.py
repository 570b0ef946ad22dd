"""Comparison of two Monte Carlo ensembles, shared by the tests that run one ensemble in
several places (worker processes, a Dask cluster) against the same ensemble run locally."""

from __future__ import annotations

import numpy as np


def assert_ensembles_bitwise(a, b) -> None:
    """Every statistic, sample and PSD of the ensembles ``a`` and ``b`` is bitwise equal."""
    assert (a.n, a.failed, a.outputs) == (b.n, b.failed, b.outputs)
    for name in ("rms", "mean", "std", "weighted_rms", "rms_ci"):
        assert getattr(a, name) == getattr(b, name), name
    for name in ("rms_samples", "mean_samples", "psd", "psd_ci"):
        da, db = getattr(a, name), getattr(b, name)
        assert da.keys() == db.keys(), name
        for k in da:
            np.testing.assert_array_equal(da[k], db[k], err_msg=f"{name}[{k}]")
    np.testing.assert_array_equal(a.f, b.f)
