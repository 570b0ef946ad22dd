"""The executor-based runner: order, completion callbacks, errors, bad settings."""

from __future__ import annotations

import pytest

from ridelab.errors import ParameterError
from ridelab.sweep import execute, executor_for, parameter_grid


def _square(x):
    if x == 13:
        raise ValueError("unlucky")
    return x * x


def test_results_in_task_order_on_a_pool_and_sequentially():
    seen = []
    with executor_for(workers=2) as ex:
        out = execute(_square, list(range(8)), executor=ex, on_done=lambda i, r: seen.append(i))
    assert out == [x * x for x in range(8)] and sorted(seen) == list(range(8))
    assert execute(_square, [3, 4]) == [9, 16]


def test_a_failing_task_raises_after_the_others_are_reported():
    seen = []
    with executor_for(workers=2) as ex, pytest.raises(ValueError, match="unlucky"):
        execute(_square, [1, 13, 2], executor=ex, on_done=lambda i, r: seen.append(r))
    assert sorted(seen) == [1, 4]


def test_bad_worker_count_and_empty_grid():
    with pytest.raises(ParameterError, match="workers = 0"), executor_for(workers=0):
        pass
    with pytest.raises(ParameterError, match="empty"):
        parameter_grid({"body.mass": []})
    assert len(parameter_grid({"a.x": [1, 2], "b.y": [3, 4, 5]})) == 6


def test_dask_scheduler_runs_the_same_tasks():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cl:
        with executor_for(scheduler=cl.scheduler_address) as ex:
            assert execute(_square, [2, 3, 5], executor=ex) == [4, 9, 25]


def _slow(x):
    import time

    time.sleep(0.3)
    return x


def test_an_interrupt_cancels_the_queue_and_ends_the_workers():
    import time

    started = time.monotonic()

    def stop(i, result):
        raise KeyboardInterrupt("stop")

    with pytest.raises(KeyboardInterrupt, match="stop"):
        with executor_for(workers=2) as ex:
            procs = ex._processes  # private: the test checks that the workers really end
            execute(_slow, list(range(40)), executor=ex, on_done=stop)
    assert time.monotonic() - started < 5, "the queued tasks ran after the interrupt"
    assert procs and not any(p.is_alive() for p in procs.values())


def test_sigterm_raises_keyboard_interrupt_inside_the_block_only():
    import os
    import signal

    from ridelab.sweep import sigterm_as_interrupt

    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt, match="SIGTERM"), sigterm_as_interrupt():
        os.kill(os.getpid(), signal.SIGTERM)  # the handler raises on the next bytecode
    assert signal.getsignal(signal.SIGTERM) is before


def test_duplicate_sweep_values_are_rejected_by_the_grid():
    with pytest.raises(ParameterError, match="'a.x': value 2 \\(1.0\\) repeats value 0"):
        parameter_grid({"a.x": [1.0, 2.0, 1.0]})
    assert len(parameter_grid({"a.x": [1.0, True]})) == 2  # a number and a switch differ


# --- issue 24 item 5 and issue 21 item 5: scheduler addresses, Client and cluster objects --
@pytest.mark.parametrize(
    "address",
    ["tcp://10.0.0.5:8786", "tls://sched.example.org:8786", "tcp://[::1]:8786", "tcp://host",
     "ws://h-1.lan:1", "tcp://h:65535"],
)  # fmt: skip
def test_good_scheduler_addresses_pass(address):
    from ridelab.sweep.runner import check_scheduler_address

    assert check_scheduler_address(address) == address


@pytest.mark.parametrize(
    "address",
    ["tcp://h:0", "tcp://h:65536", "tcp://h:", "http://h:8786", "h:8786", "tcp://a b:1",
     "tcp://-h:1", "tcp://h:80:90", "tcp://" + "a" * 300, "", 8786, None, "file:///etc/passwd"],
)  # fmt: skip
def test_bad_scheduler_addresses_are_refused_with_a_short_message(address):
    from ridelab.sweep.runner import check_scheduler_address

    with pytest.raises(ParameterError, match="must be a Dask scheduler address") as err:
        check_scheduler_address(address, name="sweep.scheduler")
    assert str(err.value).startswith("sweep.scheduler = ") and len(str(err.value)) < 260


def test_a_dask_client_or_cluster_object_is_a_scheduler(tmp_path):
    """``scheduler=`` takes a Client (used, left open) or a cluster (a client is made and
    closed); the results equal the sequential run's."""
    distributed = pytest.importorskip("dask.distributed")
    from ridelab.io.run import run_scenario
    from ridelab.io.scenario import parse_scenario

    sc = parse_scenario({"speeds": [15.0, 20.0], "vehicle": {"preset": "elantra-quarter-car"},
                         "modes": {}})  # fmt: skip
    reference = run_scenario(sc, tmp_path / "seq")["results"]
    with distributed.LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cl:
        with executor_for(scheduler=cl) as ex:
            assert execute(_square, [2, 3], executor=ex) == [4, 9]
        with distributed.Client(cl) as client:
            got = run_scenario(sc, tmp_path / "client", scheduler=client)["results"]
            assert client.status == "running"  # the caller's client is left open
    assert got == reference
    with pytest.raises(ParameterError, match="must be an address"), executor_for(scheduler=3.5):
        pass
