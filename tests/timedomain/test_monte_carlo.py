"""Monte Carlo against closed forms: the ensemble RMS of a linear quarter car contains the
frequency-domain and Lyapunov values within its 99 % confidence interval."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

import ridelab as rl
from ridelab.model import linearize

OUTS = ["body_acc", "wheel_acc", "sws", "dtl", "body_disp"]
V = 20.0


def _closed_form(car, road, outputs):
    """σ² = ∫ |H(f)|² G(f) df over the road band (model-layer FRF, road-layer PSD)."""
    sys = linearize(car, speed=V)
    A, B = sys.state_space()
    Cy, Dy = sys.output_matrices(outputs)
    f = np.linspace(road.n_min * V, road.n_max * V, 100001)
    w = 2 * np.pi * f
    X = np.linalg.solve(
        1j * w[:, None, None] * np.eye(A.shape[0]) - A,
        (B[:, 0][None, :] + 1j * w[:, None] * B[:, 1][None, :])[..., None],
    )
    H = (Cy @ X)[..., 0] + (Dy[:, 0][None, :] + 1j * w[:, None] * Dy[:, 1][None, :])
    G = road.temporal_psd(f, V)
    return np.sqrt(np.trapezoid(np.abs(H) ** 2 * G[:, None], f, axis=0))


@pytest.fixture(scope="module")
def ensemble():
    car = rl.preset("elantra-quarter-car")
    road = rl.road.iso8608("C")
    mc = rl.monte_carlo(car, road, speed=V, n=40, duration=16.0, dt=2e-3, seed=11, outputs=OUTS)
    return car, road, mc


def test_monte_carlo_rms_contains_closed_form(ensemble):
    car, road, mc = ensemble
    ref = _closed_form(car, road, OUTS)
    for o, r in zip(OUTS, ref, strict=True):
        lo, hi = mc.rms_ci[o]
        assert lo <= r <= hi, (o, r, mc.rms[o], (lo, hi))
        assert lo < mc.rms[o] < hi


def _lyapunov_rms(car, road, outputs):
    """White-noise road: the ISO w = 2 road's velocity ṙ is white with one-sided PSD
    ``S = 4π² Gd(n0) n0² v`` (m²/s² per Hz). In road-relative displacements
    ``y = q − 1·r`` (a rigid translation with the road produces no force) and absolute
    velocities, an undamped tyre makes ``[y, q̇]`` a linear system driven by ṙ only:
    ``A P + P Aᵀ + B (S/2) Bᵀ = 0`` (scipy.linalg.solve_continuous_lyapunov)."""
    sys = linearize(car, speed=V)
    n = sys.n_dof
    Minv = np.linalg.inv(sys.M)
    one = np.ones(n)
    np.testing.assert_allclose(sys.K @ one, -sys.Kr[:, 0], atol=1e-6)
    assert not np.any(sys.Cr)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ sys.K, -Minv @ sys.C]])
    B = np.concatenate([-one, np.zeros(n)])[:, None]
    Cy, Dy = sys.output_matrices(outputs)
    np.testing.assert_allclose(Cy[:, :n] @ one + Dy[:, 0], 0.0, atol=1e-6)
    assert not np.any(Dy[:, 1])
    S = 4 * np.pi**2 * road.gd_n0 * road.n0**2 * V
    P = solve_continuous_lyapunov(A, -(S / 2) * (B @ B.T))
    return np.sqrt(np.diag(Cy @ P @ Cy.T))


def test_monte_carlo_rms_contains_lyapunov_value():
    """Undamped tyre, class C road synthesized on a wide band (0.005–10 cycles/m, i.e.
    0.1–200 Hz at 20 m/s) so that the band-limited road is white in velocity where the
    quarter car responds. (Wheel acceleration and tyre load fall only as 1/f above the wheel
    hop, so their white-noise variance keeps ~3 % above 200 Hz: they are checked against the
    band-limited closed form instead.)"""
    car = rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})
    road = rl.road.iso8608("C", n_min=0.005, n_max=10.0)
    outs = ["body_acc", "sws", "body_disp"][:2]
    mc = rl.monte_carlo(car, road, speed=V, n=40, duration=16.0, dt=1e-3, seed=2, outputs=outs)
    ref = _lyapunov_rms(car, road, outs)
    for o, r in zip(outs, ref, strict=True):
        lo, hi = mc.rms_ci[o]
        assert lo <= r <= hi, (o, r, mc.rms[o], (lo, hi))


def test_seeds_do_not_depend_on_chunking():
    car = rl.preset("elantra-quarter-car")
    road = rl.road.iso8608("C")
    kw = dict(speed=V, n=6, duration=4.0, dt=2e-3, seed=5, outputs=["body_acc"], discard=1.0)
    a = rl.monte_carlo(car, road, chunk=1, **kw)
    b = rl.monte_carlo(car, road, chunk=4, **kw)
    np.testing.assert_array_equal(a.rms_samples["body_acc"], b.rms_samples["body_acc"])
    c = rl.monte_carlo(car, road, **{**kw, "seed": 6})
    assert not np.allclose(a.rms_samples["body_acc"], c.rms_samples["body_acc"])


def test_psd_integrates_to_mean_square_and_has_bands(ensemble):
    _, _, mc = ensemble
    df = mc.f[1] - mc.f[0]
    for o in ("body_acc", "sws"):
        ms = np.sum(mc.psd[o]) * df
        assert ms == pytest.approx(mc.rms[o] ** 2, rel=0.05)
        lo, hi = mc.psd_ci[o][:, 0], mc.psd_ci[o][:, 1]
        assert np.all(lo <= mc.psd[o]) and np.all(mc.psd[o] <= hi)
    assert mc.weighted_rms["body_acc"] < mc.rms["body_acc"]
    assert mc.discard > 0
    df_ = mc.statistics_dataframe()
    assert set(OUTS) <= set(df_.index)
    for o in OUTS:  # rms² = mean² + std²
        assert mc.rms[o] ** 2 == pytest.approx(mc.mean[o] ** 2 + mc.std[o] ** 2, rel=1e-9)
    assert f"{OUTS[0]} [({mc.units[OUTS[0]]})^2/Hz]" in mc.to_dataframe().columns


def test_bad_ensemble_input():
    car = rl.preset("elantra-quarter-car")
    road = rl.road.iso8608("C")
    with pytest.raises(ValueError, match="n"):
        rl.monte_carlo(car, road, speed=V, n=1, duration=2.0, dt=2e-3, seed=1)
    with pytest.raises(TypeError, match="spectral road"):
        rl.monte_carlo(
            car, rl.road.bump(0.1, start=0, duration=0.1), speed=V, n=2, duration=2.0, dt=2e-3
        )
    with pytest.raises(ValueError, match="discard"):
        rl.monte_carlo(car, road, speed=V, n=2, duration=2.0, dt=2e-3, discard=3.0)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"speed": 2.3e17}, r"profile of .* samples .* check the speed"),  # found by the fuzz suite
        ({"speed": 1e-4}, r"profile of .* samples"),
        ({"speed": 20.0, "n": 10**9}, r"state-steps"),
    ],
)
def test_requests_that_would_take_hours_are_refused_with_the_estimate(kw, match):
    args = {"speed": 20.0, "n": 4, "duration": 2.0, "dt": 2e-3, "seed": 1} | kw
    car = rl.preset("elantra-quarter-car")
    with pytest.raises(rl.errors.ParameterError, match=match) as err:
        rl.monte_carlo(car, rl.road.iso8608("C"), **args)
    assert "pass force=True" in str(err.value)


def test_psds_only_of_the_outputs_asked_for(ensemble):
    car, road, full = ensemble
    kw = dict(speed=V, n=40, duration=16.0, dt=2e-3, seed=11, outputs=OUTS)
    part = rl.monte_carlo(car, road, psd_outputs=["sws", "body_acc"], **kw)
    assert list(part.psd) == ["body_acc", "sws"]  # in the order of the outputs
    assert part.rms == full.rms and part.rms_ci == full.rms_ci  # statistics untouched
    for o in part.psd:
        np.testing.assert_array_equal(part.psd[o], full.psd[o])
        np.testing.assert_array_equal(part.psd_ci[o], full.psd_ci[o])
    assert set(part.to_xarray().data_vars) == {"body_acc", "body_acc.lo", "body_acc.hi", "sws",
                                               "sws.lo", "sws.hi"}  # fmt: skip
    with pytest.raises(rl.errors.UnknownOutputError, match="no ensemble PSD of dtl"):
        part.plot(["dtl"])
    none = rl.monte_carlo(car, road, psd_outputs=[], **kw)
    assert dict(none.psd) == {} and none.rms == full.rms
    with pytest.raises(rl.errors.ParameterError, match="psd_outputs"):
        rl.monte_carlo(car, road, psd_outputs=["wheel_disp"], **(kw | {"outputs": ["sws"]}))


def test_welch_of_no_records_is_empty_not_an_error():
    """A chunk whose realizations all diverged (raise_on_failure=False) has no records."""
    from ridelab.timedomain.ensemble import welch

    f, p = welch(np.zeros((0, 3, 400)), 100.0, 64)
    assert f.shape == (33,) and p.shape == (0, 3, 33)


def test_runs_on_a_threading_layer_that_is_not_threadsafe():
    """numba's workqueue layer (no OpenMP or TBB, e.g. some macOS installs) aborts when
    parallel kernels start from several threads at once: the chunks then run one at a time,
    with the same numbers."""
    import json
    import os
    import subprocess
    import sys

    code = (
        "import json, numba, ridelab as rl\n"
        "mc = rl.monte_carlo(rl.preset('elantra-quarter-car'), rl.road.iso8608('C'), speed=20.0,"
        " n=12, duration=4.0, dt=2e-3, seed=3, outputs=['body_acc'])\n"
        "print(json.dumps([numba.threading_layer(), mc.rms['body_acc']]))"
    )
    env = {**os.environ, "NUMBA_THREADING_LAYER": "workqueue", "NUMBA_NUM_THREADS": "2"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    layer, rms = json.loads(out.stdout.strip().splitlines()[-1])
    ref = rl.monte_carlo(rl.preset("elantra-quarter-car"), rl.road.iso8608("C"), speed=20.0,
                         n=12, duration=4.0, dt=2e-3, seed=3, outputs=["body_acc"])  # fmt: skip
    assert layer == "workqueue" and rms == ref.rms["body_acc"]
