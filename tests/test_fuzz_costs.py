"""Fuzz shapes of issue 24 items 6 and 8 (hypothesis; bounded, in the fast suite): sizes,
extreme magnitudes and booleans for the frequency grids, the periodic records, the harmonic
balance, the grids of basins, the inertias and the bump windows.

Whatever the values, a call ends in a ``ridelab.errors`` exception (or pydantic's
``ValueError`` for an option object built directly) that names the argument, in a
:class:`~ridelab.errors.CostError` raised before the allocation (the traced memory stays far
below the estimate), or in a valid object — never another exception.
"""

from __future__ import annotations

import tracemalloc
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ridelab as rl
from ridelab import guards as G
from ridelab.errors import CostError, RidelabError

QC = rl.preset("bifurcation-quarter-car")
CAR = rl.preset("elantra-quarter-car")
ROAD = rl.road.iso8608("C")

magnitudes = st.one_of(
    st.booleans(),
    st.sampled_from([0.0, -1.0, 1e-300, 5e-324, 1e-7, 1e300, float("nan"), float("inf")]),
    st.floats(1e-12, 1e12),
    st.integers(-10, 10**9),
)
counts = st.one_of(st.booleans(), st.integers(-5, 10**12), st.sampled_from([2.5, "7", None]))
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _ok_error(exc: BaseException, *names: str) -> bool:
    return isinstance(exc, RidelabError | ValueError) and any(n in str(exc) for n in names)


@FAST
@given(fmin=magnitudes, fmax=magnitudes, n=counts)
def test_frequency_grid_fields(fmin, fmax, n):
    from ridelab.options import FrequencyGrid

    try:
        g = FrequencyGrid(fmin=fmin, fmax=fmax, n=n)
    except ValueError as exc:
        assert _ok_error(exc, "fmin", "fmax", "n")
        return
    assert not any(isinstance(v, bool) for v in (fmin, fmax, n))
    assert g.fmin >= 1e-6 and g.fmax > g.fmin and g.n >= 2


@FAST
@given(record=counts, steps=counts, spp=st.one_of(st.none(), counts))
def test_periodic_records_refused_before_allocation(record, steps, spp):
    opts = {"transient_periods": 0, "record_periods": record, "steps_per_period": steps,
            "samples_per_period": spp}  # fmt: skip
    def call():
        rl.basins(QC, 4.0, 0.2, grid={"body.z": [0.0, 0.1], "body.z_dot": [0.0]}, options=opts)

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RIDELAB_MEMORY_LIMIT", "256K")
        try:  # once untraced: first-use caches (imports, pydantic, numba) are not the request
            call()
        except RidelabError:
            pass
        tracemalloc.start()
        try:
            call()
        except CostError:
            assert tracemalloc.get_traced_memory()[1] < 8 * 2**20  # before the sections
        except RidelabError as exc:
            assert any(k in str(exc) for k in ("record_periods", "steps_per_period",
                                               "samples_per_period", "RK4", "steps"))
        finally:
            tracemalloc.stop()


@FAST
@given(n1=st.integers(0, 10**5), n2=st.integers(0, 10**5), record=st.integers(2, 10**6))
def test_basins_grid_sizes(n1, n2, record):
    est = G.basins_bytes(n1 * n2, 4, record)
    assert est >= 8.0 * n1 * n2 * record * 4  # never below the sections array
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RIDELAB_MEMORY_LIMIT", "1M")
        if est > 2**20:
            with pytest.raises(CostError):
                G.check_cost("basins", est)


@FAST
@given(h=st.integers(1, 5000), nx=st.integers(1, 60), n_time=st.one_of(st.none(), counts))
def test_harmonic_balance_sizes(h, nx, n_time):
    try:
        opts = rl.nonlinear.HBOptions(n_time=n_time)
    except ValueError as exc:
        assert "n_time" in str(exc)
        return
    nbytes, seconds = opts.cost(nx, h)
    n = (2 * h + 1) * nx
    assert nbytes >= 8.0 * n * n and seconds > 0
    try:
        opts.check_cost(nx, h)
    except CostError as exc:
        assert f"harmonics = {h}" in str(exc) and "--force" in str(exc)


@FAST
@given(value=magnitudes, path=st.sampled_from(["body.mass", "wheel.mass"]))
def test_inertias(value, path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            model = CAR.replace({path: value})
        except RidelabError as exc:
            assert path in str(exc)
            return
    assert 1e-9 <= model.get(path) <= 1e9


@FAST
@given(start=magnitudes, duration=st.floats(1e-3, 100.0), speed=st.floats(0.0, 100.0))
def test_bump_windows(start, duration, speed):
    from ridelab.road.deterministic import check_event_in_run

    try:
        b = rl.road.bump(0.05, start=start, duration=0.1)
    except RidelabError as exc:
        assert "start" in str(exc)
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            check_event_in_run(b, duration=duration, speed=speed, wheel_offsets=(0.0, 2.5))
        except RidelabError as exc:
            assert "start" in str(exc)
            assert b.start >= duration or b.start + b.width < 0
            return
    assert b.start < duration and b.start + b.width + (2.5 / speed if speed else 0) >= 0


@settings(max_examples=25, deadline=None)
@given(n_f=st.one_of(st.integers(0, 40), st.integers(10**6, 10**8)))
def test_random_response_grid_sizes(n_f):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RIDELAB_MEMORY_LIMIT", "8M")
        f = np.arange(1, n_f + 1) * (80.0 / max(n_f, 1)) if n_f <= 10**6 else None
        if f is None:  # a huge grid is never built: its estimate alone must refuse it
            system = rl.assemble(CAR, speed=20.0)
            with pytest.raises(CostError):
                G.check_cost("random_response", G.frequency_response_bytes(
                    n_f, system.n_x, 8, 1, 1))  # fmt: skip
            return
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            try:
                res = rl.random_response(CAR, ROAD, speed=20.0, f=f)
            except RidelabError as exc:
                assert "f" in str(exc)
                assert n_f < 16 or isinstance(exc, CostError)
                return
        assert n_f >= 16 and all(np.isfinite(v) for v in res.rms.values())
