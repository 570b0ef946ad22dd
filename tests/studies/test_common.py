"""Helpers shared by the studies: settings, intervals, faded profiles."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError
from ridelab.intervals import rms_interval
from ridelab.studies.common import faded, run_with_settings
from ridelab.studies.seed004 import run_seed004


def test_unknown_setting_is_named():
    with pytest.raises(ParameterError, match="realisations.*expected some of n, duration"):
        run_seed004(quick=True, realisations=3)


def test_run_with_settings_records_warnings():
    import dataclasses
    import warnings

    @dataclasses.dataclass(frozen=True)
    class S:
        settings: dict
        warnings: tuple = ()

    def run(mode, settings, say):
        warnings.warn("coarse grid", RuntimeWarning, stacklevel=1)
        return S(settings)

    s = run_with_settings(run, {"quick": {"a": 1}, "full": {"a": 2}}, quick=True, progress=None,
                          overrides={})  # fmt: skip
    assert s.settings == {"a": 1} and s.warnings == ("coarse grid",)


def test_rms_interval_holds_the_rms():
    rms, (lo, hi) = rms_interval(np.square([1.0, 1.1, 0.9, 1.05]))
    assert lo < rms < hi and rms == pytest.approx(np.sqrt(np.mean(np.square([1, 1.1, 0.9, 1.05]))))
    assert rms_interval([4.0])[1][1] == np.inf


def test_faded_profile_starts_flat():
    p = rl.road.synthesize(rl.road.iso8608("C"), length=200.0, dx=0.05, seed=1)
    q = faded(p, 20.0)
    assert q.z[0] == 0.0 and abs(q.z[1]) < 1e-4
    np.testing.assert_array_equal(q.z[q.x >= 20.0], p.z[p.x >= 20.0])
