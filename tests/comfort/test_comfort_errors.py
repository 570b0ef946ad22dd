"""Bad input raises ridelab errors whose message names the parameter, the value and the rule."""

from __future__ import annotations

import numpy as np
import pytest

from ridelab.comfort import (
    comfort_category,
    crest_factor,
    dynamic_load_ratio,
    liftoff_probability,
    mtvv,
    ride_comfort_index,
    vdv,
    weighted_rms,
    weighted_rms_from_psd,
    weighting,
)
from ridelab.errors import ParameterError, ParameterTypeError

F = np.linspace(0.1, 100.0, 500)
G = np.ones_like(F)
X = np.sin(np.linspace(0.0, 100.0, 4000))


def test_unknown_weighting_name():
    with pytest.raises(ParameterError, match=r"weighting = 'Wz'.*one of"):
        weighting("Wz")
    with pytest.raises(ValueError, match="Wz"):  # builtin base class still catches it
        weighted_rms_from_psd(F, G, "Wz")
    with pytest.raises(ParameterTypeError, match="weighting"):
        weighting(3)


@pytest.mark.parametrize("fs", [0.0, -100.0, float("nan"), float("inf")])
def test_bad_fs(fs):
    with pytest.raises(ParameterError, match=r"fs = .*> 0"):
        weighted_rms(X, fs)
    with pytest.raises(ParameterError, match="fs"):
        weighting("Wk").digital(fs)
    with pytest.raises(ParameterError, match="fs"):
        vdv(X, fs)


def test_fs_wrong_type():
    with pytest.raises(ParameterTypeError, match="fs"):
        weighted_rms(X, "1000")


def test_frequency_not_increasing():
    f = F.copy()
    f[10] = f[9]
    with pytest.raises(ParameterError, match=r"f = .*strictly increasing.*f\[9\]"):
        weighted_rms_from_psd(f, G)
    with pytest.raises(ParameterError, match="f = "):
        weighted_rms_from_psd(F[::-1], G)
    with pytest.raises(ParameterError, match=">= 0 Hz"):
        weighted_rms_from_psd(F - 1.0, G)
    with pytest.raises(ParameterError, match="at least 2"):
        weighted_rms_from_psd([1.0], [1.0])


def test_psd_shape_mismatch_and_negative():
    with pytest.raises(ParameterError, match=r"psd = .*len\(f\) = 500"):
        weighted_rms_from_psd(F, G[:-1])
    with pytest.raises(ParameterError, match=r"psd = .*\(499, 2\).*len\(f\)"):
        weighted_rms_from_psd(F, np.ones((2, 500)).T[:-1])
    bad = G.copy()
    bad[7] = -1e-3
    with pytest.raises(ParameterError, match=r"psd = .*psd\[7\].*>= 0"):
        weighted_rms_from_psd(F, bad)
    with pytest.raises(ParameterTypeError, match="psd"):
        weighted_rms_from_psd(F, G.astype(complex))


def test_nan_inputs():
    g = G.copy()
    g[3] = np.nan
    with pytest.raises(ParameterError, match=r"psd = .*finite.*index 3"):
        weighted_rms_from_psd(F, g)
    f = F.copy()
    f[0] = np.nan
    with pytest.raises(ParameterError, match="f = .*finite"):
        weighted_rms_from_psd(f, G)
    x = X.copy()
    x[100] = np.nan
    for func in (weighted_rms, vdv, mtvv, crest_factor):
        with pytest.raises(ParameterError, match=r"signal = .*finite.*index 100"):
            func(x, 100.0)
    with pytest.raises(ParameterError, match="f = "):
        weighting("Wk").response([1.0, np.inf])
    with pytest.raises(ParameterError, match="a_w"):
        comfort_category(float("nan"))


def test_bad_band():
    for band in [(80.0, 0.5), (-1.0, 10.0), (0.5, np.inf)]:
        with pytest.raises(ParameterError, match="band = "):
            weighted_rms_from_psd(F, G, band=band)
    with pytest.raises(ParameterError, match="does not overlap"):
        weighted_rms_from_psd(F, G, band=(200.0, 300.0))
    with pytest.raises(ParameterTypeError, match="band"):
        weighted_rms_from_psd(F, G, band=5.0)


def test_time_domain_rules():
    with pytest.raises(ParameterError, match="window = .*record length"):
        mtvv(X, 100.0, window=100.0)
    with pytest.raises(ParameterError, match="window = "):
        mtvv(X, 100.0, window=0.0)
    with pytest.raises(ParameterError, match="signal = .*at least one sample"):
        weighted_rms([], 100.0)
    with pytest.raises(ParameterError, match="asymptotic.*PSDs only"):
        weighted_rms(X, 100.0, "asymptotic")
    with pytest.raises(ParameterError, match="non-zero"):
        crest_factor(np.zeros(100), 100.0, None)
    with pytest.raises(ParameterTypeError, match="signal"):
        weighted_rms(["a", "b"], 100.0)


def test_scalar_rules():
    with pytest.raises(ParameterError, match=r"a_w = -0.1.*>= 0"):
        comfort_category(-0.1)
    with pytest.raises(ParameterTypeError, match="a_w"):
        comfort_category("0.5")
    with pytest.raises(ParameterError, match="static_load = .*> 0"):
        dynamic_load_ratio(X, 0.0)
    with pytest.raises(ParameterError, match="static_load"):
        liftoff_probability(100.0, -1.0)
    with pytest.raises(ParameterError, match="sigma_dtl = .*>= 0"):
        liftoff_probability(-1.0, 3000.0)
    with pytest.raises(ParameterError, match="g = "):
        ride_comfort_index(X, g=0.0)
