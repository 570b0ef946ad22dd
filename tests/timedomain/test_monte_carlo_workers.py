"""One Monte Carlo ensemble on a local pool of worker processes (``workers=``) gives bitwise
the statistics of the run in this process: every realization is seeded by its own child seed
and the chunks are summed in chunk order (ridelab.timedomain.distributed)."""

from __future__ import annotations

import numba
import numpy as np
import pytest

import ridelab as rl
from _ensembles import assert_ensembles_bitwise
from ridelab.errors import ParameterError
from ridelab.sweep.runner import pool_start_method
from ridelab.timedomain import distributed

ARGS = dict(speed=20.0, n=4, duration=3.0, dt=1e-3, seed=2027, chunk=2, fade=2.0,
            psd_outputs=["body_acc", "sws"])  # fmt: skip


@pytest.fixture(scope="module")
def car_road():
    return rl.preset("elantra-quarter-car"), rl.road.iso8608("C")


def test_two_worker_processes_equal_the_local_run_bitwise(car_road):
    car, road = car_road
    local = rl.monte_carlo(car, road, **ARGS)
    events = []
    pooled = rl.monte_carlo(car, road, workers=2, progress=events.append, **ARGS)
    assert_ensembles_bitwise(pooled, local)
    # the chunks ran in the worker processes: no plan was rebuilt here
    assert not distributed._PLANS
    # progress per chunk that came back, counted in realizations
    done = [e.done for e in events if e.done]
    assert done == [2, 4] and events[-1].total == 4
    for k in ARGS["psd_outputs"]:
        assert pooled.psd[k].size > 1 and np.all(np.isfinite(pooled.psd[k]))
    # the local run is not a trivially repeated number: the realizations differ
    assert np.ptp(local.rms_samples["body_acc"]) > 0.01 * local.rms["body_acc"]


@pytest.mark.parametrize("bad", [0, -2, 1.5, 2.0, True, "2"])
def test_bad_worker_counts_are_refused(car_road, bad):
    car, road = car_road
    with pytest.raises(ParameterError, match=r"workers = .*integer >= 1"):
        rl.monte_carlo(car, road, workers=bad, **ARGS)


def bump_road(seed):
    """A profile source of the child seed, defined at module level: it travels pickled."""
    rng = np.random.default_rng(seed)
    x = np.arange(0.0, 80.0, 0.01)
    return rl.road.Profile(x, 0.01 * rng.standard_normal() * np.sin(0.5 * x))


def test_given_profiles_travel_to_the_workers_with_their_seeds(car_road):
    car, _ = car_road
    args = dict(speed=20.0, n=4, duration=3.0, dt=1e-3, seed=5, chunk=2, psd_outputs=[])
    local = rl.monte_carlo(car, None, profiles=bump_road, **args)
    pooled = rl.monte_carlo(car, None, profiles=bump_road, workers=2, **args)
    assert_ensembles_bitwise(pooled, local)
    assert np.ptp(local.rms_samples["body_acc"]) > 0.01 * local.rms["body_acc"]
    # a lambda cannot travel to a process (Dask's cloudpickle takes it; a pool does not)
    with pytest.raises(ParameterError, match=r"workers = 2: .*picklable.*module level"):
        rl.monte_carlo(car, None, profiles=lambda s: bump_road(s), workers=2, **args)


def test_workers_and_scheduler_together_are_refused(car_road):
    car, road = car_road
    with pytest.raises(ParameterError, match=r"workers = 2 and scheduler = 'tcp://h:1'"):
        rl.monte_carlo(car, road, workers=2, scheduler="tcp://h:1", **ARGS)


def test_each_worker_gets_its_share_of_the_cores():
    cap = numba.config.NUMBA_NUM_THREADS
    assert distributed.pool_threads(3, cpus=16) == min(5, cap)
    assert distributed.pool_threads(4, cpus=2) == 1
    assert distributed.pool_threads(1, cpus=1) == 1



def test_a_chunk_runs_on_the_threads_its_task_carries(car_road, monkeypatch):
    from ridelab.timedomain.plan import make_plan

    car, road = car_road
    args = dict(ARGS, model=car, road=road, outputs=None, discard=None, dx=None, segment=None,
                confidence=0.99, coherence=None, integrator=None, profiles=None,
                divergence_limit=1e3, raise_on_failure=True)  # fmt: skip
    plan = make_plan(**args, force=False, threads=1)
    tasks = distributed.chunk_tasks(plan, dict(args, seed=None), threads=1)
    assert [len(t.seeds) for t in tasks] == [2, 2] and {t.threads for t in tasks} == {1}
    seen = []

    def fake_chunk(plan, idx, *, workers, buffers):
        seen.append((idx, workers, numba.get_num_threads()))

    monkeypatch.setattr(distributed, "run_chunk", fake_chunk)
    # the plan this process rebuilds stays out of the module's cache (other tests assert that
    # this process built none)
    monkeypatch.setattr(distributed, "_PLANS", {})
    before = numba.get_num_threads()
    distributed.remote_chunk(tasks[1])
    assert seen == [(range(2, 4), 1, 1)]
    assert numba.get_num_threads() == before  # restored after the chunk


def test_forking_is_avoided_once_gnu_openmp_runs_here(car_road):
    car, road = car_road
    rl.monte_carlo(car, road, **dict(ARGS, n=2, psd_outputs=[]))  # a parallel kernel ran
    method = pool_start_method()
    if numba.threading_layer() == "omp":
        assert method in ("forkserver", "spawn")
    elif numba.threading_layer() == "tbb":
        assert method is None
