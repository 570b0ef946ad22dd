"""One Monte Carlo ensemble spread over a two-worker Dask ``LocalCluster`` (separate
processes) gives bitwise the statistics of the local run: every realization is seeded by its
own child seed and the chunks are summed in chunk order (ridelab.timedomain.distributed)."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from _ensembles import assert_ensembles_bitwise

distributed = pytest.importorskip("distributed")

ARGS = dict(speed=20.0, n=6, duration=3.0, dt=1e-3, seed=2026, chunk=2, fade=2.0,
            psd_outputs=["body_acc"])  # fmt: skip


@pytest.fixture(scope="module")
def cluster():
    # the workers' kernels on two numba threads each: a chunk's numbers do not depend on them
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None,
                                  env={"NUMBA_NUM_THREADS": "2"}) as c:  # fmt: skip
        yield c


@pytest.fixture(scope="module")
def car_road():
    return rl.preset("elantra-quarter-car"), rl.road.iso8608("C")


def test_two_workers_equal_the_local_run_bitwise(cluster, car_road):
    car, road = car_road
    local = rl.monte_carlo(car, road, **ARGS)
    with distributed.Client(cluster) as client:
        remote = rl.monte_carlo(car, road, scheduler=client, **ARGS)
        # the chunks ran in the worker processes, not here
        ran = client.run(lambda: list(__import__("ridelab.timedomain.distributed",
                                                 fromlist=["_PLANS"])._PLANS))  # fmt: skip
        threads = client.run(lambda: __import__("numba").get_num_threads())
    from ridelab.timedomain.distributed import _PLANS

    assert len(ran) == 2 and any(ran.values()) and not _PLANS
    assert set(threads.values()) == {2}
    assert_ensembles_bitwise(remote, local)
    assert remote.psd["body_acc"].size > 1 and np.all(np.isfinite(remote.psd["body_acc"]))
    # the local run is not a trivially repeated number: the realizations differ
    assert np.ptp(local.rms_samples["body_acc"]) > 0.01 * local.rms["body_acc"]


def test_the_cluster_object_and_the_address_are_accepted(cluster, car_road):
    car, road = car_road
    args = dict(ARGS, psd_outputs=[], n=4, seed=7)
    local = rl.monte_carlo(car, road, **args)
    assert_ensembles_bitwise(rl.monte_carlo(car, road, scheduler=cluster, **args), local)
    assert_ensembles_bitwise(rl.monte_carlo(car, road, scheduler=cluster.scheduler_address, **args),
                    local)  # fmt: skip


def test_given_profiles_travel_with_their_seeds(cluster, car_road):
    car, road = car_road

    def bump_road(seed):  # a callable of the child seed, pickled to the workers
        rng = np.random.default_rng(seed)
        x = np.arange(0.0, 80.0, 0.01)
        return rl.road.Profile(x, 0.01 * rng.standard_normal() * np.sin(0.5 * x))

    args = dict(speed=20.0, n=4, duration=3.0, dt=1e-3, seed=5, chunk=1, psd_outputs=[],
                profiles=bump_road, fade=2.0)  # fmt: skip
    local = rl.monte_carlo(car, None, **args)
    assert_ensembles_bitwise(rl.monte_carlo(car, None, scheduler=cluster, **args), local)


def test_a_bad_scheduler_is_refused_naming_it(car_road):
    car, road = car_road
    with pytest.raises(rl.errors.ParameterError, match="scheduler"):
        rl.monte_carlo(car, road, scheduler="http://nowhere", **ARGS)


def test_a_diverged_realization_raises_as_locally(cluster, car_road):
    """The first diverged realization (in realization order) raises the same error, its
    message built from the worker's pickled exception."""
    car, road = car_road
    args = dict(ARGS, psd_outputs=[], divergence_limit=0.3)
    with pytest.raises(rl.errors.DivergenceError) as local:
        rl.monte_carlo(car, road, **args)
    with pytest.raises(rl.errors.DivergenceError) as remote:
        rl.monte_carlo(car, road, scheduler=cluster, **args)
    assert str(remote.value) == str(local.value)
    assert str(local.value).startswith("realization 0:")
